//! The regressor form τq = Y π and identification (docs/model.md §12).
//!
//! - Y π = τq (Arm::inverse_dynamics) to 1e-12 of |τq| at 1000 random
//!   states of every preset and at states of every random arm (both
//!   dynamics routes);
//! - columns against the arm rebuilt through its description with one
//!   body's mass, zz, yy or xy (or the base's yy) changed by Δ: the
//!   difference of the two inverse dynamics is Δ times the columns of the
//!   parameters that change (derived here from the description's numbers),
//!   to 1e-9 of |Δτ| (or of 1e-5 |τ| where Δτ is smaller);
//! - identification from τ with 1 % Gaussian noise: the identifiable
//!   combinations and the payload mass within bounds from the least-squares
//!   standard errors;
//! - errors: the same as inverse dynamics' at the same bad state.

use crate::arms::{all_cases, full, random_q, random_qd, random_qdd, rel_err, Rng, Worst};
use hydroarm::description::Inertia;
use hydroarm::{presets, Arm, Coords, Error, IdentifyOptions, Payload, Sample, Unknowns, Vector3};

/// Y π − τ over random states.
#[test]
fn y_pi_is_inverse_dynamics() {
    let mut worst = Worst::new("regressor: Y pi vs inverse dynamics (rel. |tau|)", 1e-12);
    for case in all_cases() {
        let arm = &case.arm;
        let pi = arm.inertial_parameters();
        assert_eq!(pi.len(), arm.inertial_parameter_names().len(), "{}", case.name);
        let count = if case.preset || full() { 1000 } else { 8 };
        let mut rng = Rng::new(0x5eed ^ case.name.len() as u64);
        let mut done = 0;
        for _ in 0..count {
            let Some(q) = random_q(arm, &mut rng, 0.05) else { continue };
            let (qd, qdd) = (random_qd(arm, &mut rng, 1.0), random_qdd(arm, &mut rng));
            let tau = arm.inverse_dynamics(&q, &qd, &qdd).unwrap();
            let y = arm.regressor(&q, &qd, &qdd).unwrap();
            assert_eq!((y.y.nrows(), y.y.ncols()), (arm.n(), pi.len()));
            let ypi = y.forces(&pi).unwrap();
            worst.add(rel_err(&ypi, &tau, 1e-300), || format!("{} at q = {:?}", case.name, q.as_slice()));
            done += 1;
        }
        assert!(done * 2 >= count, "{}: only {done} states drawn", case.name);
    }
    worst.finish();
}

/// The index of a parameter by name.
fn index(arm: &Arm, name: &str) -> usize {
    arm.inertial_parameter_names().iter().position(|n| n == name).unwrap_or_else(|| panic!("no parameter {name}"))
}

/// Δτ of the arm rebuilt with the description changed by `edit` against
/// Y·dπ, dπ given as (name, value) pairs; returns the error relative to |Δτ|.
fn column_check(arm: &Arm, edit: &dyn Fn(&mut hydroarm::Description), dpi: &[(String, f64)], rng: &mut Rng) -> f64 {
    let mut d = arm.description().clone();
    edit(&mut d);
    let other = Arm::from_description(d).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        let Some(q) = random_q(arm, rng, 0.05) else { continue };
        let (qd, qdd) = (random_qd(arm, rng, 1.0), random_qdd(arm, rng));
        let dt: Vec<f64> = {
            let (a, b) = (arm.inverse_dynamics(&q, &qd, &qdd).unwrap(), other.inverse_dynamics(&q, &qd, &qdd).unwrap());
            (0..arm.n()).map(|i| b[i] - a[i]).collect()
        };
        let y = arm.regressor(&q, &qd, &qdd).unwrap().y;
        let mut pi = vec![0.0; y.ncols()];
        for (name, v) in dpi {
            pi[index(arm, name)] += v;
        }
        let pred: Vec<f64> = (0..arm.n()).map(|i| (0..y.ncols()).map(|j| y[(i, j)] * pi[j]).sum()).collect();
        // Relative to |Δτ|, or to 1e-5 |τ| where Δτ is smaller: the
        // difference of two inverse dynamics carries the rounding of τ
        // itself (a few 1e-16 |τ|).
        let tau = arm.inverse_dynamics(&q, &qd, &qdd).unwrap();
        worst = worst.max(rel_err(&pred, &dt, 1e-5 * tau.iter().fold(0.0f64, |m, x| m.max(x.abs()))));
    }
    worst
}

/// Columns against the description route: per preset, link and cylinder
/// barrel, the body set to a centre c and an inertia (zz, xx, yy, xy), then
/// Δm at that centre (dπ = Δ(1, c_x, c_y, |c|², ½|c|², −½(c_x² − c_y²),
/// −c_x c_y)), Δzz (izz_o alone), Δyy (S0 by ½, SA by −½), Δxy (SB); and
/// the base's yy (its slew moment).
#[test]
fn columns_match_the_rebuilt_arm() {
    let mut worst = Worst::new("regressor: columns vs the rebuilt arm (rel. |d tau|)", 1e-9);
    let mut rng = Rng::new(77);
    let (c, zz, xx, yy, xy) = ([0.31, -0.12], 200.0, 80.0, 140.0, 0.1);
    let inertia = |zz: f64, yy: f64, xy: f64| Some(Inertia { zz, xx: Some(xx), yy: Some(yy), xy });
    // Δm (kg) and Δ of a moment (kg·m², small enough that the tensor
    // stays a rigid body's).
    let (delta, di) = (10.0, 10.0);
    for name in presets::NAMES {
        let base_arm = Arm::preset(name).unwrap();
        let slew = base_arm.slews();
        for k in 0..base_arm.links() {
            for part in ["link", "barrel"] {
                // The body as a centre and an inertia, mass 40 kg.
                let set = move |d: &mut hydroarm::Description, m: f64, zz: f64, yy: f64, xy: f64| {
                    let l = &mut d.links[k];
                    if part == "link" {
                        (l.mass, l.length, l.com, l.inertia) = (m, None, Some(c), inertia(zz, yy, xy));
                    } else {
                        let b = &mut l.cylinder.barrel;
                        (b.mass, b.length, b.com, b.inertia) = (m, None, Some(c), inertia(zz, yy, xy));
                    }
                };
                let mut d = base_arm.description().clone();
                set(&mut d, 40.0, zz, yy, xy);
                let arm = Arm::from_description(d).unwrap();
                let body = if part == "link" {
                    arm.link_names()[k].clone()
                } else {
                    format!("{}.barrel", arm.cylinder_names()[k])
                };
                if part == "link" && k + 1 == arm.links() && arm.description().payload.mass > 0.0 {
                    // The payload is merged in: the centre moves with Δm.
                    continue;
                }
                let p = |s: &str, v: f64| (format!("{body}.{s}"), v);
                let (cx, cy) = (c[0], c[1]);
                let cc = cx * cx + cy * cy;
                let mut dm = vec![p("m", delta), p("mcx", delta * cx), p("mcy", delta * cy), p("izz_o", delta * cc)];
                if slew {
                    dm.extend([p("s0_o", 0.5 * delta * cc), p("sa_o", -0.5 * delta * (cx * cx - cy * cy)), p("sb_o", -delta * cx * cy)]);
                }
                let cases: Vec<(Box<dyn Fn(&mut hydroarm::Description)>, Vec<(String, f64)>)> = vec![
                    (Box::new(move |d| set(d, 40.0 + delta, zz, yy, xy)), dm),
                    (Box::new(move |d| set(d, 40.0, zz + di, yy, xy)), vec![p("izz_o", di)]),
                    (Box::new(move |d| set(d, 40.0, zz, yy + di, xy)), if slew { vec![p("s0_o", 0.5 * di), p("sa_o", -0.5 * di)] } else { vec![] }),
                    (Box::new(move |d| set(d, 40.0, zz, yy, xy + di)), if slew { vec![p("sb_o", di)] } else { vec![] }),
                ];
                for (i, (edit, dpi)) in cases.iter().enumerate() {
                    if dpi.is_empty() {
                        continue;
                    }
                    let err = column_check(&arm, edit.as_ref(), dpi, &mut rng);
                    worst.add(err, || format!("{name}: {body}, change {i}"));
                }
            }
        }
        if slew {
            let set = |d: &mut hydroarm::Description, yy: f64| d.base.inertia = Some(Inertia { zz: 50.0, xx: Some(50.0), yy: Some(yy), xy: 0.0 });
            let mut d = base_arm.description().clone();
            set(&mut d, 5.0);
            let arm = Arm::from_description(d).unwrap();
            let err = column_check(&arm, &|d| set(d, 15.0), &[("base.slew_moment".into(), 10.0)], &mut rng);
            worst.add(err, || format!("{name}: base slew moment"));
        }
    }
    worst.finish();
}

/// A standard normal draw (Box–Muller).
fn gauss(rng: &mut Rng) -> f64 {
    let (u1, u2) = (rng.unit().max(1e-300), rng.unit());
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// Samples of `truth` with τ plus Gaussian noise of 1 % of each
/// coordinate's RMS τ; returns (states, noisy τ, σ per coordinate).
#[allow(clippy::type_complexity)]
fn noisy_samples(truth: &Arm, count: usize, rng: &mut Rng) -> (Vec<[Coords; 3]>, Vec<Vec<f64>>, Vec<f64>) {
    let n = truth.n();
    let mut states = Vec::new();
    let mut taus = Vec::new();
    while states.len() < count {
        let Some(q) = random_q(truth, rng, 0.05) else { continue };
        let (qd, qdd) = (random_qd(truth, rng, 1.0), random_qdd(truth, rng));
        taus.push(truth.inverse_dynamics(&q, &qd, &qdd).unwrap().as_slice().to_vec());
        states.push([q, qd, qdd]);
    }
    let sigma: Vec<f64> = (0..n).map(|i| 0.01 * (taus.iter().map(|t: &Vec<f64>| t[i] * t[i]).sum::<f64>() / count as f64).sqrt()).collect();
    for t in &mut taus {
        for i in 0..n {
            t[i] += sigma[i] * gauss(rng);
        }
    }
    (states, taus, sigma)
}

fn samples<'a>(states: &'a [[Coords; 3]], taus: &'a [Vec<f64>]) -> Vec<Sample<'a>> {
    states.iter().zip(taus).map(|(s, t)| Sample { q: s[0].as_slice(), qd: s[1].as_slice(), qdd: s[2].as_slice(), tau: t }).collect()
}

/// The full identification on every preset: 400 samples, 1 % noise,
/// weights 1/σ_i. Bounds from the estimate's own standard errors: each
/// combination within 5 s.e. of its true value, Σ (error/s.e.)² ≤ r +
/// 6 √(2r) (a χ²_r variable's mean + 6 standard deviations), σ̂ within 10 %
/// of 1; and the structure: a barrel's and its rod's I_zz,O are not
/// identifiable apart (they turn together), their sum is.
#[test]
fn identification_recovers_the_identifiable_combinations() {
    for name in presets::NAMES {
        let arm = Arm::preset(name).unwrap();
        let mut rng = Rng::new(4242);
        let (states, taus, sigma) = noisy_samples(&arm, 400, &mut rng);
        let opts = IdentifyOptions { weights: Some(sigma.iter().map(|s| 1.0 / s).collect()), ..IdentifyOptions::default() };
        let id = arm.identify(&samples(&states, &taus), &opts).unwrap();
        let truth = arm.inertial_parameters();
        let p = truth.len();
        assert!(id.rank > 0 && id.rank < p, "{name}: rank {} of {p}", id.rank);
        let mut chi2 = 0.0;
        let mut worst: f64 = 0.0;
        for i in 0..id.rank {
            let true_value: f64 = (0..p).map(|j| id.combinations[(i, j)] * truth[j]).sum();
            let z = (id.values[i] - true_value) / id.standard_errors[i];
            chi2 += z * z;
            worst = worst.max(z.abs());
            assert!(z.abs() <= 5.0, "{name}: combination {i}: {} vs {true_value} (s.e. {})", id.values[i], id.standard_errors[i]);
        }
        let r = id.rank as f64;
        assert!(chi2 <= r + 6.0 * (2.0 * r).sqrt(), "{name}: chi2 {chi2} for rank {r}");
        assert!((id.sigma - 1.0).abs() < 0.1, "{name}: sigma {}", id.sigma);
        let names = arm.inertial_parameter_names();
        let cyl = &arm.cylinder_names()[0];
        let (b, rd) = (index(&arm, &format!("{cyl}.barrel.izz_o")), index(&arm, &format!("{cyl}.rod.izz_o")));
        assert!(!id.identifiable[b] && !id.identifiable[rd], "{name}: {} alone identifiable", names[b]);
        let mut sum = vec![0.0; p];
        (sum[b], sum[rd]) = (1.0, 1.0);
        assert!(id.identifies(&sum), "{name}: barrel + rod izz_o");
        eprintln!("{name}: P {p}, rank {}, worst |error|/s.e. {worst:.2}, chi2 {chi2:.1} (bound {:.1}), sigma {:.3}", id.rank, r + 6.0 * (2.0 * r).sqrt(), id.sigma);
    }
}

/// "Known arm, unknown payload": every preset with 250 kg simulated, the
/// payload mass identified on the arm without it from 200 samples with
/// 1 % noise: within 4 s.e. of 250 kg, the s.e. within 10 % of the true
/// one, 1/|W ∂τ/∂m_p| (weights 1/σ_i).
#[test]
fn identification_recovers_the_payload_mass() {
    for name in presets::NAMES {
        let arm = Arm::preset(name).unwrap();
        let loaded = arm.with_payload(Payload { mass: arm.description().payload.mass + 250.0, inertia: arm.description().payload.inertia.clone() }).unwrap();
        let mut rng = Rng::new(99);
        let (states, taus, sigma) = noisy_samples(&loaded, 200, &mut rng);
        let w: Vec<f64> = sigma.iter().map(|s| 1.0 / s).collect();
        let opts = IdentifyOptions { unknowns: Unknowns::Payload, weights: Some(w.clone()), ..IdentifyOptions::default() };
        let id = arm.identify(&samples(&states, &taus), &opts).unwrap();
        let (m, se) = (id.estimate[0], id.standard_errors[0]);
        let a2: f64 = states.iter().map(|s| {
            let a = arm.payload_derivative(&s[0], &s[1], &s[2]).unwrap();
            (0..arm.n()).map(|i| (w[i] * a[i]).powi(2)).sum::<f64>()
        }).sum();
        let true_se = 1.0 / a2.sqrt();
        eprintln!("{name}: m_p {m:.3} kg, s.e. {se:.3} (true {true_se:.3}), error {:.2} s.e.", (m - 250.0) / se);
        assert!((m - 250.0).abs() <= 4.0 * se, "{name}: m_p {m} vs 250 (s.e. {se})");
        assert!((se / true_se - 1.0).abs() < 0.1, "{name}: s.e. {se} vs {true_se}");
        assert_eq!((id.names.as_slice(), id.rank), (&["payload.m".to_string()][..], 1));
    }
}

/// Noise-free: the payload mass exactly (to rounding), and the full
/// identification reproduces τ (the residual at rounding).
#[test]
fn noise_free_identification_is_exact() {
    let arm = Arm::preset("compact-excavator").unwrap();
    let loaded = arm.with_payload(Payload { mass: 300.0, inertia: None }).unwrap();
    let mut rng = Rng::new(5);
    let mut states = Vec::new();
    let mut taus = Vec::new();
    while states.len() < 50 {
        let Some(q) = random_q(&arm, &mut rng, 0.05) else { continue };
        let (qd, qdd) = (random_qd(&arm, &mut rng, 1.0), random_qdd(&arm, &mut rng));
        taus.push(loaded.inverse_dynamics(&q, &qd, &qdd).unwrap().as_slice().to_vec());
        states.push([q, qd, qdd]);
    }
    let s = samples(&states, &taus);
    let id = arm.identify(&s, &IdentifyOptions { unknowns: Unknowns::Payload, ..IdentifyOptions::default() }).unwrap();
    assert!((id.estimate[0] - 300.0).abs() < 1e-9 * 300.0, "{}", id.estimate[0]);
    let full = loaded.identify(&s, &IdentifyOptions { reference: Some(arm.inertial_parameters()), ..IdentifyOptions::default() }).unwrap();
    let scale = taus.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(full.residual < 1e-9 * scale, "residual {} of {scale}", full.residual);
    // The loaded arm's own π is a least-squares solution: its combinations
    // are the estimate's.
    let truth = loaded.inertial_parameters();
    for i in 0..full.rank {
        let v: f64 = (0..truth.len()).map(|j| full.combinations[(i, j)] * truth[j]).sum();
        assert!((v - full.values[i]).abs() <= 1e-6 * (1.0 + v.abs()), "combination {i}: {} vs {v}", full.values[i]);
    }
}

/// Bad inputs: the errors of inverse dynamics at the same state, naming
/// the value.
#[test]
fn errors_are_those_of_inverse_dynamics() {
    let arm = Arm::default();
    let z = Vector3::zeros();
    let ok = Vector3::new(0.0, 0.1, 0.1);
    let dead = Vector3::new(0.0, 0.3, 0.2);
    let nan = Vector3::new(0.0, f64::NAN, 0.0);
    let far = Vector3::new(0.0, 5.0, 0.1);
    let cases: [(&[f64], &[f64], &[f64]); 5] = [(&ok.as_slice()[..2], z.as_slice(), z.as_slice()), (ok.as_slice(), nan.as_slice(), z.as_slice()), (dead.as_slice(), z.as_slice(), z.as_slice()), (far.as_slice(), z.as_slice(), z.as_slice()), (ok.as_slice(), z.as_slice(), &[0.0; 4])];
    for (q, qd, qdd) in cases {
        let want = arm.inverse_dynamics(q, qd, qdd).unwrap_err();
        // (Debug text: a NaN in an error is not equal to itself.)
        let got = arm.regressor(q, qd, qdd).unwrap_err();
        assert_eq!(format!("{got:?}"), format!("{want:?}"));
        let tau = [0.0; 3];
        let got = arm.identify(&[Sample { q, qd, qdd, tau: &tau }], &IdentifyOptions::default()).unwrap_err();
        assert_eq!(format!("{got:?}"), format!("{want:?}"));
    }
    assert!(matches!(arm.regressor(&dead, &z, &z), Err(Error::DeadPoint { lp, .. }) if lp.number == 1));
    assert!(matches!(arm.regressor(&ok, &nan, &z), Err(Error::NonFinite { name: "qd", index: 1, .. })));
    let bad_tau = [0.0, f64::INFINITY, 0.0];
    let s = Sample { q: ok.as_slice(), qd: z.as_slice(), qdd: z.as_slice(), tau: &bad_tau };
    assert!(matches!(arm.identify(&[s], &IdentifyOptions::default()), Err(Error::NonFinite { name: "tau", index: 1, .. })));
    let s = Sample { tau: &[0.0; 2], ..s };
    assert!(matches!(arm.identify(&[s], &IdentifyOptions::default()), Err(Error::WrongLength { name: "tau", len: 2, expected: 3 })));
    assert!(matches!(arm.identify(&[], &IdentifyOptions::default()), Err(Error::InvalidOption { name: "samples", .. })));
    for w in [vec![1.0, -1.0, 1.0], vec![1.0, 0.0, 1.0]] {
        let e = arm.identifier(IdentifyOptions { weights: Some(w.clone()), ..IdentifyOptions::default() }).unwrap_err();
        assert_eq!(e, Error::InvalidOption { name: "weights", value: w[1], requirement: "every weight must be > 0 (1/sigma of its coordinate's tau)" });
    }
    assert!(matches!(arm.identifier(IdentifyOptions { weights: Some(vec![1.0; 2]), ..IdentifyOptions::default() }), Err(Error::WrongLength { name: "weights", .. })));
    assert!(matches!(arm.identifier(IdentifyOptions { rank_tolerance: 1.0, ..IdentifyOptions::default() }), Err(Error::InvalidOption { name: "rank_tolerance", .. })));
    assert!(matches!(arm.identifier(IdentifyOptions { reference: Some(vec![0.0; 2]), ..IdentifyOptions::default() }), Err(Error::WrongLength { name: "reference", .. })));
    // A payload that nothing excites: g = 0, at rest.
    let mut d = arm.description().clone();
    d.g = 0.0;
    let still = Arm::from_description(d).unwrap();
    let s = Sample { q: ok.as_slice(), qd: z.as_slice(), qdd: z.as_slice(), tau: &[0.0; 3] };
    assert!(matches!(still.identify(&[s], &IdentifyOptions { unknowns: Unknowns::Payload, ..IdentifyOptions::default() }), Err(Error::NotPositiveDefinite { .. })));
}

/// The parameters' names and the paper's arm's values, by hand: link
/// `link2` is a slender rod (docs/model.md §2.4), so m c_x = m ℓ/2,
/// I_zz,O = m ℓ²/3.
#[test]
fn names_and_values() {
    let arm = Arm::default();
    let names = arm.inertial_parameter_names();
    assert_eq!(names.len(), 6 * 7 + 1);
    assert_eq!(names.last().map(String::as_str), Some("base.slew_moment"));
    let l = &arm.description().links[0];
    let body = &l.name;
    let (m, len) = (l.mass, l.length.expect("the paper's links are slender rods"));
    let pi = arm.inertial_parameters();
    let at = |s: &str| pi[index(&arm, &format!("{body}.{s}"))];
    assert!((at("m") - m).abs() <= 1e-15 * m);
    assert!((at("mcx") - m * len / 2.0).abs() <= 1e-14 * m * len);
    assert_eq!(at("mcy"), 0.0);
    assert!((at("izz_o") - m * len * len / 3.0).abs() <= 1e-14 * m * len * len);
    // The slew sees a rod along x at angle φ as (m ℓ²/3) cos²φ about its
    // end: S0 = m ℓ²/6, SA = −m ℓ²/6, SB = 0.
    assert!((at("s0_o") - m * len * len / 6.0).abs() <= 1e-14 * m * len * len);
    assert!((at("sa_o") + m * len * len / 6.0).abs() <= 1e-14 * m * len * len);
    assert_eq!(at("sb_o"), 0.0);
    assert!(names.contains(&format!("{}.barrel.m", arm.cylinder_names()[0])));
    let exc = Arm::preset("compact-excavator").unwrap();
    let loop_name = exc.loop_names().last().unwrap().clone();
    assert!(exc.inertial_parameter_names().contains(&format!("{loop_name}.rocker.izz_o")));
}
