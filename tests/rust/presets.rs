//! The shipped presets and the file formats.

use crate::arms::random::random_arms;
use crate::arms::{presets, random_q, random_qd, random_qdd, Rng};
use hydroarm::{presets as p, Arm, Description, Params};

/// The my-hoan-2019 file is, field for field, the paper's flat parameters
/// written as a description.
#[test]
fn my_hoan_file_is_the_default_params() {
    let file = p::description("my-hoan-2019").unwrap();
    assert_eq!(file, Params::default().to_description());
    // And as text: nothing differs in a way `==` on f64 would hide (−0.0).
    assert_eq!(file.to_json_string().unwrap(), Params::default().to_description().to_json_string().unwrap());
}

/// Every preset parses, validates and compiles; its name is its file's;
/// the built preset is the arm of its file; only my-hoan-2019 warns (its
/// d4 range reaches past loop 1's assembly domain, as in the paper).
#[test]
fn every_preset_compiles() {
    assert_eq!(p::NAMES[0], "my-hoan-2019");
    for name in p::NAMES {
        let text = p::text(name).unwrap();
        let desc = p::description(name).unwrap();
        assert_eq!(desc.name, name);
        assert_eq!(Description::from_toml_str(text).unwrap(), desc);
        let arm = Arm::preset(name).unwrap();
        let from_file = Arm::from_description(desc.clone()).unwrap();
        assert_eq!(arm.description(), &desc);
        assert_eq!(Arm::from_toml_str(text).unwrap(), from_file);
        if name == "my-hoan-2019" {
            assert_eq!(hydroarm::paper::Params::of(&arm), Some(Params::default()));
            assert_eq!(arm.warnings().len(), 1, "{:?}", arm.warnings());
            assert_eq!(arm.warnings()[0].field, "links[0].cylinder.stroke");
        } else {
            assert_eq!(arm, from_file);
            assert!(arm.warnings().is_empty(), "{name}: {:?}", arm.warnings());
        }
    }
    assert!(p::text("no-such-arm").is_none());
    match Arm::preset("no-such-arm") {
        Err(hydroarm::Error::InvalidDescription { field, .. }) => assert_eq!(field, "preset"),
        other => panic!("{other:?}"),
    }
}

/// description → TOML → description and → JSON → description are exact
/// (`==`, and the re-serialised text is the same, so not even a signed
/// zero changes), and `Arm::save` then `Arm::load` gives the same arm, for
/// every preset and every random arm.
#[test]
fn round_trips_are_exact() {
    let dir = std::env::temp_dir().join(format!("hydroarm-general-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut arms: Vec<(String, Arm)> = presets().into_iter().map(|c| (c.name, c.arm)).collect();
    arms.extend(random_arms().iter().map(|r| (r.summary.clone(), r.arm.clone())));
    let mut checked = 0;
    for (i, (name, arm)) in arms.iter().enumerate() {
        let d = arm.description();
        let toml = d.to_toml_string().unwrap();
        let back = Description::from_toml_str(&toml).unwrap_or_else(|e| panic!("{name}: {e}\n{toml}"));
        assert_eq!(&back, d, "{name}: TOML round trip\n{toml}");
        assert_eq!(back.to_toml_string().unwrap(), toml, "{name}");
        let json = d.to_json_string().unwrap();
        let back = Description::from_json_str(&json).unwrap();
        assert_eq!(&back, d, "{name}: JSON round trip\n{json}");
        assert_eq!(back.to_json_string().unwrap(), json, "{name}");
        // The arm the description compiles to (the paper's preset also
        // keeps its flat parameters, which a description file does not).
        let plain = Arm::from_description(d.clone()).unwrap();
        for ext in ["toml", "json"] {
            let path = dir.join(format!("arm{i}.{ext}"));
            arm.save(&path).unwrap();
            let loaded = Arm::load(&path).unwrap_or_else(|e| panic!("{name} ({ext}): {e}"));
            assert_eq!(loaded, plain, "{name}: save/load as {ext}");
            if hydroarm::paper::Params::of(&arm).is_none() {
                assert_eq!(&loaded, arm, "{name}: save/load as {ext}");
            }
            std::fs::remove_file(&path).unwrap();
        }
        checked += 1;
    }
    std::fs::remove_dir(&dir).ok();
    println!("[general] round trips: {checked} arms, TOML and JSON, save/load both");
    assert!(checked >= 200 + p::NAMES.len());
}

/// `Arm::preset("my-hoan-2019")`, `Arm::default()` and the arm compiled
/// from the shipped file give the same numbers, bit for bit; and the
/// paper's holding forces at q = (0, 0.1, 0.1) are the reference values
/// (0, 1194.2755312, 1029.2348567) N to 1e-7 N.
#[test]
fn paper_preset_is_the_default_bit_for_bit() {
    let a = Arm::preset("my-hoan-2019").unwrap();
    let b = Arm::default();
    let c = Arm::from_toml_str(p::text("my-hoan-2019").unwrap()).unwrap();
    assert_eq!(a, b);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    let mut rng = Rng::new(9);
    for _ in 0..20 {
        let q = random_q(&a, &mut rng, 0.05).unwrap();
        let qd = random_qd(&a, &mut rng, 1.0);
        let qdd = random_qdd(&a, &mut rng);
        for other in [&b, &c] {
            let f = |arm: &Arm| -> Vec<u64> {
                let mut v = Vec::new();
                v.extend(bits(&arm.closure(&q).unwrap().z));
                v.extend(bits(arm.ee_position(&q).unwrap().as_slice()));
                let tau = arm.inverse_dynamics(&q, &qd, &qdd).unwrap();
                v.extend(bits(&tau));
                v.extend(bits(&arm.forward_dynamics(&q, &qd, &tau).unwrap()));
                let m = arm.mass_matrix(&q).unwrap();
                v.extend(bits(&m.view().iter().copied().collect::<Vec<_>>()));
                let e = arm.energy(&q, &qd).unwrap();
                v.extend(bits(&[e.kinetic, e.potential]));
                v.extend(bits(&arm.constraint_forces(&q, &qd, &qdd).unwrap()));
                for (_, f) in arm.pin_forces(&q, &qd, &qdd).unwrap().iter() {
                    v.extend(bits(f.as_slice()));
                }
                let j = arm.ee_jacobian(&q).unwrap();
                v.extend(bits(&j.view().iter().copied().collect::<Vec<_>>()));
                v
            };
            assert_eq!(f(&a), f(other), "at q = {q:?}");
        }
    }
    let g = a.gravity(&[0.0, 0.1, 0.1]).unwrap();
    let want = [0.0, 1194.2755312, 1029.2348567];
    for i in 0..3 {
        assert!((g[i] - want[i]).abs() < 1e-7, "holding force {i}: {} vs {}", g[i], want[i]);
    }
}
