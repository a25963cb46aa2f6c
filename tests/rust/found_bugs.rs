//! Bugs found by the property tests, each pinned at its minimal input.
//!
//! Each test states what the library must do; all eight bugs are fixed and
//! the tests run by default, as regression tests. A newly found bug goes
//! here `#[ignore]`d with the bug named until its fix lands.
use hydroarm::{Arm, Params, Vector3, Vector4};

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
    let cl = arm.closure(&Q).unwrap();
    assert_all(vec![
        err_or_finite("coriolis(q, (0, 1e160, 0))", &arm.coriolis(&Q, &big)),
        err_or_finite("projected(q, (0, 1e160, 0))", &arm.projected(&Q, &big)),
        err_or_finite("ee_velocity(q, (0, MAX, 0))", &arm.ee_velocity(&Q, &max)),
        err_or_finite("ee_jacobian_dot(q, (MAX, 0, 0))", &arm.ee_jacobian_dot(&Q, &Vector3::new(f64::MAX, 0.0, 0.0))),
        err_or_finite("ee_acceleration(q, (1e160, 0, 0), 0)", &arm.ee_acceleration(&Q, &slew, &z)),
        err_or_finite("Closure::z_velocity((0, MAX, 0))", &cl.z_velocity(&max)),
        err_or_finite("Closure::z_acceleration((0, 1e160, 0), 0)", &cl.z_acceleration(&big, &z)),
        err_or_finite("Closure::r_dot_qd((0, 1e160, 0))", &cl.r_dot_qd(&big)),
    ]);
}

/// Bug 2: `Arm::new` accepts finite parameters whose derived constants
/// overflow (J5 = m5·l5²/12 = inf for l5 = 1e200), and `mass_matrix`,
/// `coriolis`, `projected`, `ee_jacobian` then hand out inf/NaN as `Ok`
/// (huge masses do the same to M̄ without any inertia overflowing).
#[test]
fn arm_new_accepts_overflowing_inertia() {
    let qd = Vector3::new(0.1, 0.1, 0.1);
    let mut bad = Vec::new();
    match Arm::new(Params { l5: 1e200, ..Params::default() }) {
        Err(_) => {}
        Ok(arm) => {
            if !arm.rod_inertia(5).is_finite() {
                bad.push(Some(format!("Arm::new(l5 = 1e200) accepted with rod_inertia(5) = {}", arm.rod_inertia(5))));
            }
            bad.push(err_or_finite("l5 = 1e200: mass_matrix", &arm.mass_matrix(&Q)));
            bad.push(err_or_finite("l5 = 1e200: coriolis", &arm.coriolis(&Q, &qd)));
            bad.push(err_or_finite("l5 = 1e200: projected", &arm.projected(&Q, &qd)));
        }
    }
    if let Ok(arm) = Arm::new(Params { l5: f64::MAX, ..Params::default() }) {
        bad.push(err_or_finite("l5 = MAX: ee_jacobian", &arm.ee_jacobian(&Q)));
    }
    if let Ok(arm) = Arm::new(Params { m2: f64::MAX, ..Params::default() }) {
        bad.push(err_or_finite("m2 = MAX: mass_matrix", &arm.mass_matrix(&Q)));
    }
    assert_all(bad);
}

/// Bug 3: `energy` checks kinetic and potential but not their sum.
#[test]
fn energy_total_overflows() {
    let arm = Arm::new(Params { m3: 1e308, g: 0.5, ..Params::default() }).unwrap();
    let r = arm.energy(&Q, &Vector3::new(0.0, 2.25, 0.0));
    assert_all(vec![err_or_finite("energy (m3 = 1e308, g = 0.5, ḋ4 = 2.25)", &r)]);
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
/// no accurate digits), and the smallest valid margin simulates.
#[test]
fn simulate_with_a_tiny_dead_point_margin() {
    let err = Arm::new(Params { dead_point_margin: 5e-324, ..Params::default() }).unwrap_err();
    assert!(err.to_string().contains("dead_point_margin") && err.to_string().contains("1e-9"), "{err}");
    let arm = Arm::new(Params { dead_point_margin: 1e-9, ..Params::default() }).unwrap();
    let r = arm.simulate(
        hydroarm::simulate::paper_forces,
        (0.0, 0.1),
        Vector3::new(0.0, 0.2, 0.2),
        Vector3::zeros(),
        &hydroarm::simulate::SimOptions::default(),
    );
    assert!(r.is_ok(), "{:?}", r.err());
}

/// Bug 8 (fixed by validation): a loop side below about eps times the other
/// (l21 = 1e-17 m) used to be accepted, and the closed form then gave a
/// non-unit direction (the arm folded to nothing, E = F, with no error). A
/// loop's shorter pin distance must now be at least 1e-6 times its longer
/// one; at that ratio the closure is still exact.
#[test]
fn closure_direction_is_a_unit_vector_for_a_tiny_side() {
    for l21 in [1e-17, 1e-300] {
        let err = Arm::new(Params { l21, l2: 0.2 + l21, l23: 0.2, ..Params::default() }).unwrap_err();
        assert!(err.to_string().contains("l21"), "{err}");
    }
    // The smallest accepted side still closes with unit directions.
    let l21 = 1e-6 * 0.8;
    let arm = Arm::new(Params { l21, l2: 0.2 + l21, l23: 0.2, ..Params::default() }).unwrap();
    let q = Vector3::new(0.0, 0.2, 0.4);
    let pts = arm.points(&q).unwrap();
    let fe = (pts.e - pts.f).norm();
    assert!((fe - 1.2).abs() < 1e-9, "|FE| = {fe}, want l5 = 1.2");
    assert!(arm.residual(&arm.closure(&q).unwrap().s()).amax() < 1e-12);
}
