//! Bugs found by the property tests, each pinned at its minimal input.
//!
//! Each test states what the library must do; all eight bugs are fixed and
//! the tests run by default, as regression tests. A newly found bug goes
//! here `#[ignore]`d with the bug named until its fix lands.
//!
//! The general core replaced the code some of them guarded; each such test
//! now pins the same failure on the code path that took its place (said in
//! the test).
use crate::common::point;
use hydroarm::{Arm, Error, Params, Vector3};

type Vector4 = hydroarm::nalgebra::SVector<f64, 4>;

/// Err, or Ok with every number finite (compared through Debug output, so
/// any result type will do).
fn err_or_finite<T: std::fmt::Debug>(what: &str, r: &hydroarm::Result<T>) -> Option<String> {
    match r {
        Ok(v) => {
            let text = format!("{v:?}");
            (text.contains("inf") || text.contains("NaN")).then(|| format!("{what} -> Ok({text})"))
        }
        Err(_) => None,
    }
}

fn assert_all(bad: Vec<Option<String>>) {
    let bad: Vec<String> = bad.into_iter().flatten().collect();
    assert!(bad.is_empty(), "non-finite results handed out as Ok:\n{}", bad.join("\n"));
}

const Q: Vector3 = Vector3::new(0.0, 0.2, 0.2);

/// Bug 1: the rate functions do not check their results. A finite but huge
/// rate overflows (v² or J·v) and the NaN/inf comes back as `Ok`, where
/// `inverse_dynamics` and `energy` return `Error::NonFiniteResult`.
#[test]
fn rates_overflow_to_nonfinite_ok() {
    let arm = Arm::default();
    let z = Vector3::zeros();
    let big = Vector3::new(0.0, 1e160, 0.0); // ḋ4² overflows
    let max = Vector3::new(0.0, f64::MAX, 0.0); // J·q̇ overflows
    let slew = Vector3::new(1e160, 0.0, 0.0); // θ̇1² overflows
    // The rates of z were methods of `Closure`; they are the arm's now.
    assert_all(vec![
        err_or_finite("coriolis(q, (0, 1e160, 0))", &arm.coriolis(&Q, &big)),
        err_or_finite("projected(q, (0, 1e160, 0))", &arm.projected(&Q, &big)),
        err_or_finite("ee_velocity(q, (0, MAX, 0))", &arm.ee_velocity(&Q, &max)),
        err_or_finite("ee_jacobian_dot(q, (MAX, 0, 0))", &arm.ee_jacobian_dot(&Q, &Vector3::new(f64::MAX, 0.0, 0.0))),
        err_or_finite("ee_acceleration(q, (1e160, 0, 0), 0)", &arm.ee_acceleration(&Q, &slew, &z)),
        err_or_finite("z_velocity(q, (0, MAX, 0))", &arm.z_velocity(&Q, &max)),
        err_or_finite("z_acceleration(q, (0, 1e160, 0), 0)", &arm.z_acceleration(&Q, &big, &z)),
        err_or_finite("r_dot_qd(q, (0, 1e160, 0))", &arm.r_dot_qd(&Q, &big)),
        err_or_finite("energy(q, (0, 1e160, 0))", &arm.energy(&Q, &big)),
        err_or_finite("inverse_dynamics(q, (0, 1e160, 0), 0)", &arm.inverse_dynamics(&Q, &big, &z)),
    ]);
}

/// Bug 2: `Arm::new` accepts finite parameters whose derived constants
/// overflow (J5 = m5·l5²/12 = inf for l5 = 1e200), and `mass_matrix`,
/// `coriolis`, `projected`, `ee_jacobian` then hand out inf/NaN as `Ok`
/// (huge masses do the same to M̄ without any inertia overflowing).
/// (`Arm::rod_inertia` is gone: the general core derives each body's
/// inertia from its description, here m5·l5²/12.)
#[test]
fn arm_new_accepts_overflowing_inertia() {
    let qd = Vector3::new(0.1, 0.1, 0.1);
    let mut bad = Vec::new();
    match hydroarm::paper::arm(&Params { l5: 1e200, ..Params::default() }) {
        Err(_) => {}
        Ok(arm) => {
            let p = hydroarm::paper::Params::of(&arm).unwrap();
            let j5 = p.m5 * p.l5 * p.l5 / 12.0;
            if !j5.is_finite() {
                bad.push(Some(format!("hydroarm::paper::arm(&l5 = 1e200) accepted with m5·l5²/12 = {j5}")));
            }
            bad.push(err_or_finite("l5 = 1e200: mass_matrix", &arm.mass_matrix(&Q)));
            bad.push(err_or_finite("l5 = 1e200: coriolis", &arm.coriolis(&Q, &qd)));
            bad.push(err_or_finite("l5 = 1e200: projected", &arm.projected(&Q, &qd)));
        }
    }
    if let Ok(arm) = hydroarm::paper::arm(&Params { l5: f64::MAX, ..Params::default() }) {
        bad.push(err_or_finite("l5 = MAX: ee_jacobian", &arm.ee_jacobian(&Q)));
    }
    if let Ok(arm) = hydroarm::paper::arm(&Params { m2: f64::MAX, ..Params::default() }) {
        bad.push(err_or_finite("m2 = MAX: mass_matrix", &arm.mass_matrix(&Q)));
    }
    // The same through a description: the largest accepted mass and length.
    let mut d = Params::default().to_description();
    d.links[1].mass = 9.9e99;
    d.links[1].length = Some(0.99e60);
    if let Ok(arm) = Arm::from_description(d) {
        bad.push(err_or_finite("description m = 9.9e99, length = 0.99e60: mass_matrix", &arm.mass_matrix(&Q)));
        bad.push(err_or_finite("description m = 9.9e99, length = 0.99e60: coriolis", &arm.coriolis(&Q, &qd)));
    }
    assert_all(bad);
}

/// Bug 3: `energy` checks kinetic and potential but not their sum.
///
/// The original cases are no longer arms: a description's masses must be
/// below 1e100 kg (m3 = 1e308 is refused, naming m3) and g at most 1e6 m/s²
/// (so Π ≤ 1e100 · 1e6 · 1e60, far below f64::MAX, and T + Π cannot
/// overflow where T does not). What remains: with T pushed towards
/// f64::MAX by q̇, the total is finite while T is, and an overflowing T is
/// an error, not an infinity.
#[test]
fn energy_total_overflows() {
    let err = hydroarm::paper::arm(&Params { m3: 1e308, g: 0.5, ..Params::default() }).unwrap_err();
    assert!(matches!(&err, Error::InvalidDescription { field, .. } if field == "m3"), "{err}");
    let p = Params { m3: 9e99, ..Params::default() };
    let total_mass = p.m1 + p.m2 + p.m3 + p.m4 + p.m5 + p.m6 + p.m7;
    let err = hydroarm::paper::arm(&Params { g: 0.9 * f64::MAX / total_mass, ..p.clone() }).unwrap_err();
    assert!(matches!(&err, Error::InvalidParameter { name: "g", .. }), "{err}");
    let arm = hydroarm::paper::arm(&Params { g: 1e6, ..p }).unwrap();
    let e0 = arm.energy(&Q, &Vector3::zeros()).unwrap();
    assert!(e0.potential > 1e105 && e0.potential.is_finite(), "{e0:?}");
    let t1 = arm.energy(&Q, &Vector3::new(0.0, 1.0, 0.0)).unwrap().kinetic - e0.kinetic;
    let qd = Vector3::new(0.0, (0.99 * f64::MAX / t1).sqrt(), 0.0);
    let near = arm.energy(&Q, &qd).unwrap();
    assert!(near.kinetic > 0.9 * f64::MAX && near.total.is_finite(), "{near:?}");
    let r = arm.energy(&Q, &(qd * 1.1));
    assert!(matches!(r, Err(Error::NonFiniteResult { .. })), "{r:?}");
}

/// Bug 4: `closure_newton` reports convergence (residual 0) with θ2 = NaN.
/// Its residual is `f.amax()`, and nalgebra's `amax` (f64::max) skips NaN,
/// so a loop whose iterate has blown up to NaN drops out of the test.
#[test]
fn newton_reports_convergence_with_nan() {
    let arm = Arm::default();
    let q = Vector3::new(0.0, 1e300, 0.792);
    let z0 = Vector4::new(f64::MAX, 0.20954924989677357, 0.0, -0.48616908765719363);
    let r = arm.closure_newton(&q, &z0, 1e-12, 50);
    assert_all(vec![err_or_finite("closure_newton", &r)]);
    // d4 = 1e300 is far outside loop 1's assembly domain: no z can close it.
    assert!(r.is_err(), "{r:?}");
}

/// Bug 5: `Params::validate` accepts l10 + l11 = l1 when l10 + l11 overflows:
/// the relative tolerance is then infinite too.
#[test]
fn validate_accepts_overflowing_sum() {
    let p = Params { l10: 1e308, l11: 1e308, l1: f64::MAX, ..Params::default() };
    assert!(p.validate().is_err(), "l10 + l11 = inf accepted as equal to l1 = MAX");
    let p = Params { l23: 1e308, l21: 1e308, l2: f64::MAX, ..Params::default() };
    assert!(p.validate().is_err(), "l23 + l21 = inf accepted as equal to l2 = MAX");
}

/// Bug 6: a parameter set saved as JSON does not load back exactly:
/// serde_json's default float parser is not correctly rounded (1 ulp off).
#[test]
fn json_round_trip_is_exact() {
    let p = Params { m7: 13.928984302984297, d4_min: 0.030891564058130046, ..Params::default() };
    let back = Params::from_json_str(&p.to_json_string().unwrap()).unwrap();
    assert_eq!(back, p);
}

/// Bug 7 (fixed by validation): `simulate` used to refuse a valid arm with
/// a subnormal dead-point margin (its inner arm's half margin underflowed
/// to 0). A margin below 1e-9 is now itself invalid (R ~ 1/sin μ would carry
/// no accurate digits), and the smallest valid margin simulates. The same
/// holds for an arm description (the margin of every arm).
#[test]
fn simulate_with_a_tiny_dead_point_margin() {
    let err = hydroarm::paper::arm(&Params { dead_point_margin: 5e-324, ..Params::default() }).unwrap_err();
    assert!(err.to_string().contains("dead_point_margin") && err.to_string().contains("1e-9"), "{err}");
    for name in hydroarm::presets::NAMES {
        let mut d = hydroarm::presets::description(name).unwrap();
        d.dead_point_margin = 5e-324;
        let err = Arm::from_description(d.clone()).unwrap_err();
        assert!(matches!(&err, Error::InvalidDescription { field, .. } if field == "dead_point_margin"), "{name}: {err}");
        assert!(err.to_string().contains("1e-9"), "{err}");
        d.dead_point_margin = 1e-9;
        let arm = Arm::from_description(d).unwrap();
        assert_eq!(arm.dead_point_margin(), 1e-9);
    }
    let arm = hydroarm::paper::arm(&Params { dead_point_margin: 1e-9, ..Params::default() }).unwrap();
    let r = arm.simulate(
        hydroarm::paper::force_law,
        (0.0, 0.1),
        &Vector3::new(0.0, 0.2, 0.2),
        &Vector3::zeros(),
        // Without end stops, as the paper's model.
        &hydroarm::simulate::SimOptions { end_stops: false, ..Default::default() },
    );
    assert!(r.is_ok(), "{:?}", r.err());
    assert!(r.unwrap().status.is_success());
}

/// Bug 8 (fixed by validation): a loop side below about eps times the other
/// (l21 = 1e-17 m) used to be accepted, and the closed form then gave a
/// non-unit direction (the arm folded to nothing, E = F, with no error). A
/// loop's shorter pin distance must now be at least 1e-6 times its longer
/// one; at that ratio the closure is still exact. For any arm this is a
/// rule of the description: a triangle's two fixed sides within a factor
/// 1e6 (`InvalidDescription` naming the cylinder).
#[test]
fn closure_direction_is_a_unit_vector_for_a_tiny_side() {
    for l21 in [1e-17, 1e-300] {
        let err = hydroarm::paper::arm(&Params { l21, l2: 0.2 + l21, l23: 0.2, ..Params::default() }).unwrap_err();
        assert!(err.to_string().contains("l21"), "{err}");
        // The same arm as a description: H a hair before F on the boom
        // (0.6 − l21 rounds to 0.6 here: H is at the pivot F).
        let mut d = Params::default().to_description();
        d.links[0].points.insert("H".into(), [0.6 - l21, 0.0]);
        let err = Arm::from_description(d).unwrap_err();
        assert!(matches!(&err, Error::InvalidDescription { field, .. } if field.starts_with("links[1].cylinder")), "{err}");
    }
    // A side 1e-7 m against 0.8 m: within rounding, but below the ratio.
    let mut d = Params::default().to_description();
    d.links[0].points.insert("H".into(), [0.6 - 1e-7, 0.0]);
    let err = Arm::from_description(d).unwrap_err();
    assert!(matches!(&err, Error::InvalidDescription { field, requirement, .. } if field == "links[1].cylinder" && requirement.contains("1e6")), "{err}");
    // The smallest accepted side still closes with unit directions. (The
    // flat parameters accept l21 = 1e-6 · l51 exactly; the description
    // measures |HF| = (0.2 + l21) − 0.2, which rounds 5e-18 below it and is
    // refused: so the smallest side both accept is a hair longer.)
    // An arm must also be usable somewhere in its stroke range: with a side
    // ratio of 1e-6, loop 2's |sin μ2| never exceeds about 1e-6, so the arm
    // needs a dead-point margin below that (1e-9, the smallest) and a
    // stroke range within loop 2's assembly domain 0.4 ± l21 (and a rod
    // that fits it, l7 ≥ d7_max).
    let l21 = 1e-6 * 0.8 * (1.0 + 1e-9);
    let tiny = Params {
        l21,
        l2: 0.2 + l21,
        l23: 0.2,
        d7_min: 0.4 - 0.5 * l21,
        d7_max: 0.4 + 0.5 * l21,
        l7: 0.41,
        dead_point_margin: 1e-9,
        ..Params::default()
    };
    let arm = hydroarm::paper::arm(&tiny).unwrap();
    let q = Vector3::new(0.0, 0.2, 0.4);
    let pts = arm.points(&q).unwrap();
    let fe = (point(&arm, &pts, "E") - point(&arm, &pts, "F")).norm();
    assert!((fe - 1.2).abs() < 1e-9, "|FE| = {fe}, want l5 = 1.2");
    assert!(arm.residual(&arm.closure(&q).unwrap().s()).unwrap().amax() < 1e-12);
}
