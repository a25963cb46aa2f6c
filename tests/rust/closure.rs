//! Loop closure and kinematics of the paper's arm: the closed form against
//! the residual, Newton–Raphson and finite differences, the paper's eq. (1),
//! and the errors of bad strokes, dead points and bad parameters.
use crate::common::{deriv, deriv2, dm, dv, min_sin_mu, paper_points, random_q, sm, v4, Rng};
use hydroarm::check_route::wrap_angle;
use hydroarm::nalgebra::{DMatrix, Matrix3, SVector};
use hydroarm::{Arm, AssemblyMode, Error, Params, Vector3};

type Vector4 = SVector<f64, 4>;
type Vector7 = SVector<f64, 7>;

#[test]
fn model_check_values() {
    let arm = Arm::default();
    let cl = arm.closure(&Vector3::new(0.0, 0.1, 0.1)).unwrap();
    let deg = v4(&cl.z).map(f64::to_degrees);
    assert!(deg[0].abs() < 1e-12, "{deg}");
    assert!((deg[1] - 36.869_897_645_844_02).abs() < 1e-9, "{deg}");
    assert!((deg[2] - 149.246).abs() < 5e-4, "{deg}");
    assert!((deg[3] - 125.100).abs() < 5e-4, "{deg}");
    let e = arm.ee_position(&Vector3::new(0.0, 0.1, 0.1)).unwrap();
    let ep = hydroarm::paper::ik_path(0.0);
    assert!((e - ep).norm() < 1e-12, "{e} vs {ep}");
}

#[test]
fn fk_of_paper_inputs_is_the_papers_closed_form_path() {
    let arm = Arm::default();
    let mut worst: f64 = 0.0;
    for k in 0..=1000 {
        let t = k as f64 * 0.01;
        let (q, _, _) = hydroarm::paper::fk_inputs(t);
        let e = arm.ee_position(&q).unwrap();
        worst = worst.max((e - hydroarm::paper::ik_path(t)).norm());
    }
    assert!(worst < 1e-12, "worst |E_fk - E_paper| = {worst}");
}

fn all_modes() -> [(AssemblyMode, AssemblyMode); 4] {
    use AssemblyMode::*;
    [(Reference, Reference), (Reference, Flipped), (Flipped, Reference), (Flipped, Flipped)]
}

/// The paper's arm closed in the assembly modes (m1, m2). The general core
/// has no `closure_in_modes`: a mode is part of the arm's description (each
/// triangle's side), so the other modes are the same arm built with them.
fn arm_in_modes(m1: AssemblyMode, m2: AssemblyMode) -> Arm {
    hydroarm::paper::arm(&Params { loop1_mode: m1, loop2_mode: m2, ..Params::default() }).unwrap()
}

/// f(s) of a closure, |f|∞.
fn residual_of(arm: &Arm, cl: &hydroarm::Closure) -> f64 {
    arm.residual(&cl.s()).unwrap().amax()
}

#[test]
fn residual_vanishes_over_the_whole_assembly_domain_in_every_mode() {
    let (a4, b4) = Arm::default().assembly_domain(0).unwrap();
    let (a7, b7) = Arm::default().assembly_domain(1).unwrap();
    let mut worst: f64 = 0.0;
    for (m1, m2) in all_modes() {
        let arm = arm_in_modes(m1, m2);
        assert_eq!(arm.assembly_domain(0), Some((a4, b4)));
        assert_eq!(arm.assembly_domain(1), Some((a7, b7)));
        for i in 0..=200 {
            for j in 0..=50 {
                let q = Vector3::new(0.2, a4 + (b4 - a4) * i as f64 / 200.0, a7 + (b7 - a7) * j as f64 / 50.0);
                let cl = arm.closure(&q).unwrap();
                worst = worst.max(residual_of(&arm, &cl));
                // The mode is the one asked for.
                if cl.dead_point.is_none() {
                    assert_eq!(cl.z[0].cos() > 0.0, m1 == AssemblyMode::Reference);
                    assert_eq!(cl.z[2].sin() > 0.0, m2 == AssemblyMode::Reference);
                }
            }
        }
    }
    assert!(worst <= 1e-12, "worst |f(s)| = {worst}");
}

#[test]
fn newton_agrees_with_the_closed_form() {
    let arm = Arm::default();
    let moded: Vec<Arm> = all_modes().iter().map(|&(a, b)| arm_in_modes(a, b)).collect();
    let mut rng = Rng::new(1);
    for m in &moded {
        for _ in 0..500 {
            let q = random_q(&arm, &mut rng, 0.05);
            let cl = m.closure(&q).unwrap();
            // Keep the two assembly modes of each loop well apart, so that
            // the guess lies in the basin of the one asked for.
            if min_sin_mu(&cl) < 0.05 || cl.z[0].cos().abs() < 0.3 || cl.z[2].sin().abs() < 0.3 {
                continue;
            }
            let z = v4(&cl.z);
            let guess = z + Vector4::new(rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02));
            let sol = arm.closure_newton(&q, &guess, 1e-14, 50).unwrap();
            let zn = Vector4::from_column_slice(&sol.z);
            assert!((zn - z).amax() <= 1e-12, "{zn} vs {z}");
            assert!(sol.iterations <= 6, "{} iterations", sol.iterations);
            // From a far guess Newton may land in any mode, but always on
            // one of the closed-form solutions.
            let far = Vector4::new(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0));
            if let Ok(sol) = arm.closure_newton(&q, &far, 1e-14, 100) {
                let zn = Vector4::from_column_slice(&sol.z);
                let nearest = moded
                    .iter()
                    .map(|a| (v4(&a.closure(&q).unwrap().z) - zn).map(wrap_angle).amax())
                    .fold(f64::INFINITY, f64::min);
                assert!(nearest <= 1e-12, "Newton from {far} found {zn} on no closed-form branch");
            }
        }
    }
}

#[test]
fn newton_converges_quadratically() {
    // Quadratic: each residual is at most C · (previous)², once close.
    let arm = Arm::default();
    let q = Vector3::new(0.0, 0.15, 0.2);
    let z = v4(&arm.closure(&q).unwrap().z);
    let guess = z + Vector4::new(0.05, -0.05, 0.05, -0.05);
    let res: Vec<f64> = (0..5).map(|k| arm.closure_newton(&q, &guess, 0.0, k).map(|s| s.residual).unwrap_or_else(|e| match e {
        Error::NotConverged { residual, .. } => residual,
        e => panic!("{e}"),
    })).collect();
    for k in 1..4 {
        if res[k] > 1e-14 {
            assert!(res[k] <= 10.0 * res[k - 1] * res[k - 1], "residuals {res:?}");
        }
    }
    assert!(res[4] < 1e-13, "{res:?}");
}

#[test]
fn newton_reports_non_convergence() {
    let arm = Arm::default();
    let q = Vector3::new(0.0, 0.15, 0.2);
    let err = arm.closure_newton(&q, &Vector4::new(1.0, 2.0, 3.0, 1.0), 1e-14, 1).unwrap_err();
    assert!(matches!(err, Error::NotConverged { iterations: 1, .. }), "{err}");
    assert!(matches!(arm.closure_newton(&q, &Vector4::new(f64::NAN, 0.0, 0.0, 0.0), 1e-14, 5), Err(Error::NonFinite { name: "z0", .. })));
    let z = Vector4::zeros();
    assert!(matches!(arm.closure_newton(&q, &z, f64::NAN, 5), Err(Error::InvalidOption { name: "tol", .. })));
    assert!(matches!(arm.closure_newton(&q, &z, -1.0, 5), Err(Error::InvalidOption { name: "tol", .. })));
    assert!(matches!(arm.closure_newton(&q, &z, 1e-12, usize::MAX), Err(Error::InvalidOption { name: "max_iter", .. })));
    // Out of the assembly domain no z closes: it ends, and says how far it got.
    match arm.closure_newton(&Vector3::new(0.0, 5.0, 0.2), &z, 1e-12, 1000) {
        Err(Error::NotConverged { iterations, residual }) => assert!(iterations <= 1000 && !(residual <= 1e-12)),
        other => panic!("{other:?}"),
    }
}

#[test]
fn rates_match_finite_differences_of_the_closure() {
    let arm = Arm::default();
    let mut rng = Rng::new(2);
    for _ in 0..300 {
        let q0 = random_q(&arm, &mut rng, 0.1);
        let qd = Vector3::new(rng.uniform(-1.0, 1.0), rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05));
        let qdd = Vector3::new(rng.uniform(-1.0, 1.0), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
        let path = |t: f64| q0 + qd * t + qdd * (t * t / 2.0);
        let z = |t: f64| v4(&arm.closure(&path(t)).unwrap().z);
        let zd_fd = deriv(z, 1e-4);
        let zdd_fd = deriv2(z, 2e-3);
        let cl = arm.closure(&q0).unwrap();
        let zd = v4(&arm.z_velocity(&q0, &qd).unwrap());
        let zdd = v4(&arm.z_acceleration(&q0, &qd, &qdd).unwrap());
        assert!((zd - zd_fd).amax() <= 1e-9 * zd.amax().max(0.1), "{zd} vs {zd_fd}");
        assert!((zdd - zdd_fd).amax() <= 1e-7 * zdd.amax().max(0.1), "{zdd} vs {zdd_fd}");
        // The general route: ż = −Φz⁻¹Φq q̇, z̈ = −Φz⁻¹(Φq q̈ + Φ̇s ṡ).
        let s = cl.s();
        let phi = arm.phi_s(&s).unwrap();
        let phi_z = phi.columns(3, 4).into_owned();
        let phi_q = phi.columns(0, 3).into_owned();
        let lu = phi_z.lu();
        let zd_gen = -lu.solve(&(&phi_q * dv(qd.as_slice()))).unwrap();
        let sd: Vec<f64> = qd.iter().chain(zd_gen.iter()).copied().collect();
        let zdd_gen = -lu.solve(&(&phi_q * dv(qdd.as_slice()) + arm.phi_s_dot_sd(&s, &sd).unwrap())).unwrap();
        let (zd_gen, zdd_gen) = (Vector4::from_column_slice(zd_gen.as_slice()), Vector4::from_column_slice(zdd_gen.as_slice()));
        assert!((zd - zd_gen).amax() <= 1e-12 * zd.amax().max(1.0));
        assert!((zdd - zdd_gen).amax() <= 1e-11 * zdd.amax().max(1.0), "{zdd} vs {zdd_gen}");
        // Φs ṡ = 0 for ṡ = R q̇.
        let r = dm(&arm.r_matrix(&q0).unwrap());
        assert!((&phi * (r * dv(qd.as_slice()))).amax() <= 1e-14);
    }
}

#[test]
fn phi_s_is_the_jacobian_of_the_residual() {
    let arm = Arm::default();
    let mut rng = Rng::new(6);
    for _ in 0..50 {
        let s = Vector7::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        let phi: DMatrix<f64> = arm.phi_s(&s).unwrap();
        let h = 1e-6;
        for k in 0..7 {
            let e = Vector7::from_fn(|i, _| if i == k { h } else { 0.0 });
            let col = (arm.residual(&(s + e)).unwrap() - arm.residual(&(s - e)).unwrap()) / (2.0 * h);
            assert!((col - phi.column(k)).amax() < 1e-9);
        }
        // Φ̇s ṡ = d/dt(Φs) ṡ along s + ṡ t.
        let sd = Vector7::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        let dphi = (arm.phi_s(&(s + sd * h)).unwrap() - arm.phi_s(&(s - sd * h)).unwrap()) / (2.0 * h);
        assert!((dphi * dv(sd.as_slice()) - arm.phi_s_dot_sd(&s, &sd).unwrap()).amax() < 1e-8);
    }
}

#[test]
fn ee_velocity_jacobian_and_its_rate_match_finite_differences() {
    let arm = Arm::default();
    let mut rng = Rng::new(10);
    for _ in 0..300 {
        let q0 = random_q(&arm, &mut rng, 0.1);
        let qd = Vector3::new(rng.uniform(-1.0, 1.0), rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05));
        let j: Matrix3<f64> = sm(&arm.ee_jacobian(&q0).unwrap());
        for k in 0..3 {
            let e = Vector3::from_fn(|i, _| if i == k { 1.0 } else { 0.0 });
            let col = deriv(|t| arm.ee_position(&(q0 + e * t)).unwrap(), 1e-5);
            assert!((col - j.column(k)).amax() <= 1e-9 * j.amax(), "column {k}: {col} vs {}", j.column(k));
        }
        let ed = arm.ee_velocity(&q0, &qd).unwrap();
        let ed_fd = deriv(|t| arm.ee_position(&(q0 + qd * t)).unwrap(), 1e-4);
        assert!((ed - j * qd).amax() <= 1e-15 * ed.amax().max(1.0));
        assert!((ed - ed_fd).amax() <= 1e-9 * ed.amax().max(0.1));
        let jd: Matrix3<f64> = sm(&arm.ee_jacobian_dot(&q0, &qd).unwrap());
        let jd_fd = deriv(|t| sm::<3, 3, 3, 7>(&arm.ee_jacobian(&(q0 + qd * t)).unwrap()), 1e-4);
        assert!((jd - jd_fd).amax() <= 1e-8 * jd.amax().max(1e-3), "{jd} vs {jd_fd}");
        let edd = arm.ee_acceleration(&q0, &qd, &Vector3::zeros()).unwrap();
        let edd_fd = deriv2(|t| arm.ee_position(&(q0 + qd * t)).unwrap(), 2e-3);
        assert!((edd - edd_fd).amax() <= 1e-7 * edd.amax().max(0.1), "{edd} vs {edd_fd}");
    }
}

#[test]
fn pose_is_papers_eq_1() {
    let arm = Arm::default();
    let mut rng = Rng::new(12);
    for _ in 0..100 {
        let q = random_q(&arm, &mut rng, 0.0);
        let z = arm.closure(&q).unwrap().z;
        let (t1, t2, t5) = (q[0], z[0], z[2]);
        let p = hydroarm::paper::Params::of(&arm).unwrap();
        let h = arm.pose(&q).unwrap();
        // Translation column as the paper prints it in eq. (1).
        let k = p.l5 * t2.sin() * t5.sin() - p.l5 * t5.cos() * t2.cos() - p.l2 * t2.cos();
        let tx = -t1.cos() * k;
        let ty = -t1.sin() * k;
        let tz = p.l5 * t2.sin() * t5.cos() + p.l5 * t2.cos() * t5.sin() + p.l2 * t2.sin() + p.l1;
        assert!((h[(0, 3)] - tx).abs() < 1e-14 && (h[(1, 3)] - ty).abs() < 1e-14 && (h[(2, 3)] - tz).abs() < 1e-14);
        let rot = h.fixed_view::<3, 3>(0, 0).into_owned();
        assert!((rot.transpose() * rot - Matrix3::identity()).amax() < 1e-14);
        assert!((rot.determinant() - 1.0).abs() < 1e-14);
        let pts = paper_points(&arm, &q);
        assert!((pts.e - h.fixed_view::<3, 1>(0, 3)).amax() < 1e-15);
        assert_eq!(pts.e, arm.point(&q, "E").unwrap());
        // Named points keep their distances (rigid links, cylinder lengths).
        assert!(((pts.c - pts.a).norm() - (p.l3 + q[1])).abs() < 1e-12);
        assert!(((pts.g - pts.h).norm() - (p.l6 + q[2])).abs() < 1e-12);
        assert!(((pts.b - pts.a).norm() - p.l11).abs() < 1e-12);
        assert!(((pts.f - pts.b).norm() - p.l2).abs() < 1e-12);
        assert!(((pts.e - pts.f).norm() - p.l5).abs() < 1e-12);
        assert!(((pts.g - pts.f).norm() - p.l51).abs() < 1e-12);
    }
}

#[test]
fn closure_errors_name_the_loop_and_the_range() {
    let arm = Arm::default();
    let err = arm.closure(&Vector3::new(0.0, 0.31, 0.1)).unwrap_err();
    match &err {
        Error::OutOfAssembly { lp, value, min, max, stroke, .. } if lp.number == 1 => {
            assert_eq!(lp.name, "loop1");
            assert_eq!(*stroke, "d4");
            assert_eq!(*value, 0.31);
            assert!((min + 0.3).abs() < 1e-15 && (max - 0.3).abs() < 1e-15);
        }
        e => panic!("{e}"),
    }
    assert!(err.to_string().contains("loop 1") && err.to_string().contains("0.31"), "{err}");
    let err = arm.closure(&Vector3::new(0.0, 0.1, 0.9)).unwrap_err();
    assert!(matches!(err, Error::OutOfAssembly { lp, .. } if lp.number == 2), "{err}");
    // Loop 2 closes for d7 in [l51 − l21 − l6, l51 + l21 − l6] = [0, 0.8].
    // The general core takes l21 as the distance of the points H = (l23, 0)
    // and F = (l2, 0) on the boom, |0.2 − 0.6| = 0.4 − 1 ulp: so the ends
    // are 0.8 − 1 ulp and 0 + 1 ulp (5.6e-17) rather than 0 and 0.8 exactly.
    match &err {
        Error::OutOfAssembly { min, max, .. } => {
            assert!(min.abs() < 1e-15 && (max - 0.8).abs() < 1e-15, "{err}");
            assert!(err.to_string().contains("d7 = 0.9") && err.to_string().contains(&format!("d7 in [{min}, {max}]")), "{err}");
        }
        e => panic!("{e}"),
    }
    let err = arm.closure(&Vector3::new(0.0, 0.1, -0.01)).unwrap_err();
    assert!(matches!(err, Error::OutOfAssembly { lp, .. } if lp.number == 2), "{err}");
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for k in 0..3 {
            let mut q = Vector3::new(0.0, 0.1, 0.1);
            q[k] = bad;
            assert!(matches!(arm.closure(&q), Err(Error::NonFinite { name: "q", index, .. }) if index == k));
        }
    }
}

#[test]
fn dead_points_are_flagged_at_position_level_and_refused_for_rates() {
    let arm = Arm::default();
    let loop_of = |cl: &hydroarm::Closure| cl.dead_point.map(|(lp, _)| lp.number);
    // Loop 1 stretched straight at d4 = 0.3; loop 2 folded at d7 = 0.
    for (q, lp) in [(Vector3::new(0.0, 0.3, 0.2), 1), (Vector3::new(0.0, 0.1, 0.0), 2)] {
        let cl = arm.closure(&q).unwrap();
        assert_eq!(loop_of(&cl), Some(lp));
        assert!(residual_of(&arm, &cl) < 1e-12);
        assert!(arm.ee_position(&q).unwrap().iter().all(|x| x.is_finite()));
        let err = arm.z_velocity(&q, &Vector3::new(0.0, 0.01, 0.01)).unwrap_err();
        assert!(matches!(err, Error::DeadPoint { lp: l, .. } if l.number == lp), "{err}");
        assert!(err.to_string().contains("dead point"), "{err}");
        assert!(arm.r_matrix(&q).is_err() && arm.ee_jacobian(&q).is_err());
    }
    // Just inside the margin, and just outside it.
    let margin = arm.dead_point_margin();
    assert_eq!(margin, hydroarm::paper::Params::of(&arm).unwrap().dead_point_margin);
    let mut lo = 0.29;
    let mut hi = 0.3;
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if arm.closure(&Vector3::new(0.0, mid, 0.2)).unwrap().sin_mu[0].abs() > margin { lo = mid } else { hi = mid }
    }
    assert!(arm.closure(&Vector3::new(0.0, lo, 0.2)).unwrap().dead_point.is_none());
    assert_eq!(loop_of(&arm.closure(&Vector3::new(0.0, hi + 1e-12, 0.2)).unwrap()), Some(1));
    println!("loop 1 reaches |sin mu1| = {margin} at d4 = {lo:.12}");
}

#[test]
fn parameters_validate_and_round_trip_through_files() {
    let p = Params::default();
    p.validate().unwrap();
    let dir = std::env::temp_dir().join(format!("hydroarm-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let changed = Params { l11: 0.32, l10: 0.38, m3: 0.0, g: 9.80665, loop2_mode: AssemblyMode::Flipped, ..p };
    for ext in ["toml", "json"] {
        let path = dir.join(format!("arm.{ext}"));
        changed.save(&path).unwrap();
        assert_eq!(Params::load(&path).unwrap(), changed);
    }
    // A partial file fills in the paper's values.
    assert_eq!(Params::from_toml_str("m3 = 0.0\n").unwrap(), Params { m3: 0.0, ..Params::default() });
    assert_eq!(Params::from_json_str("{\"g\": 1.62}").unwrap(), Params { g: 1.62, ..Params::default() });
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn each_kind_of_bad_parameter_is_named() {
    let d = Params::default;
    let cases: Vec<(Params, &str)> = vec![
        (Params { l22: 0.0, ..d() }, "l22"),
        (Params { l5: -1.2, ..d() }, "l5"),
        (Params { m4: -10.0, ..d() }, "m4"),
        (Params { g: -9.81, ..d() }, "g"),
        (Params { l51: f64::NAN, ..d() }, "l51"),
        (Params { m2: f64::INFINITY, ..d() }, "m2"),
        (Params { l11: 0.32, ..d() }, "l10 + l11 = l1"),
        (Params { l23: 0.25, ..d() }, "l23 + l21 = l2"),
        (Params { d4_min: 0.3, d4_max: 0.2, ..d() }, "d4_min < d4_max"),
        (Params { theta1_min: 1.0, theta1_max: -1.0, ..d() }, "theta1_min < theta1_max"),
        (Params { dead_point_margin: 0.0, ..d() }, "dead_point_margin"),
        (Params { dead_point_margin: 1.5, ..d() }, "dead_point_margin"),
        (Params { m2: 0.0, m5: 0.0, ..d() }, "m2 + m5"),
    ];
    for (p, name) in cases {
        let err = p.validate().unwrap_err();
        assert!(err.to_string().contains(name), "{name}: {err}");
        // (compared as text: a NaN value never equals itself)
        assert_eq!(hydroarm::paper::arm(&p).unwrap_err().to_string(), err.to_string());
    }
}

#[test]
fn malformed_parameter_files_are_errors() {
    for (text, needle) in [("l1 = \"tall\"", "TOML"), ("l1 = 0.7\nbogus = 1", "bogus"), ("l1 = ", "TOML")] {
        let err = Params::from_toml_str(text).unwrap_err();
        assert!(matches!(err, Error::ParameterFile(_)) && err.to_string().contains(needle), "{err}");
    }
    for text in ["{", "{\"l1\": \"x\"}", "{\"lll\": 1}", "[true]"] {
        assert!(matches!(Params::from_json_str(text), Err(Error::ParameterFile(_))), "{text}");
    }
    // Parsed but invalid: the validation error, not a parse error.
    assert!(matches!(Params::from_toml_str("l22 = -0.4"), Err(Error::InvalidParameter { name: "l22", .. })));
    let err = Params::load("no/such/file.toml").unwrap_err();
    assert!(err.to_string().contains("no/such/file.toml"), "{err}");
    let err = Params::load("arm.yaml").unwrap_err();
    assert!(err.to_string().contains(".toml or .json"), "{err}");
}

/// The closure, forward kinematics and derivatives of every preset and
/// random arm of the class ([`crate::arms`]).
mod general {
    //! The closed-form closure against the general Newton–Raphson route, and
    //! the forward kinematics against the independent geometry of
    //! [`crate::arms::geometry`].
    //!
    //! Analytic derivatives against central differences refined by Richardson
    //! extrapolation (error O(h⁴)): ∂z/∂q, z̈, the Jacobian J = ∂E/∂q and J̇,
    //! each to 1e-6 relative to the largest entry of the analytic value.

    use crate::arms::geometry;
    use crate::arms::{all_cases, arm_size, full, random_q, random_qd, random_qdd, rel_err, richardson, wrap, Rng, Worst};
    use hydroarm::Coords;

    /// States per preset and per random arm.
    fn counts() -> (usize, usize) {
        (1000, if full() { 1000 } else { 40 })
    }

    /// `closure_newton` from a start up to 0.05 rad off in every dependent
    /// angle, stopped at |f|∞ ≤ 1e-15 of the arm's reach (m), converges to the
    /// closed form's z, to 1e-12 rad; the closed form's
    /// loop-closure residual is below 1e-12 m (relative to the arm's size).
    #[test]
    fn closed_form_equals_newton() {
        let (np, nr) = counts();
        let mut wz = Worst::new("closure: closed form vs Newton, |Δz|∞ (rad)", 1e-12);
        let mut wf = Worst::new("closure: residual |f(s)|∞ of the closed form / size", 1e-13);
        let mut wi = Worst::new("closure: Newton iterations", 12.0);
        for (ci, c) in all_cases().iter().enumerate() {
            let mut rng = Rng::new(1000 + ci as u64);
            let count = if c.preset { np } else { nr };
            let size = arm_size(&c.arm);
            for _ in 0..count {
                let Some(q) = random_q(&c.arm, &mut rng, 0.05) else { panic!("{}: no state found", c.name) };
                let cl = c.arm.closure(&q).unwrap();
                let mut z0 = cl.z.to_vec();
                for z in &mut z0 {
                    *z += rng.uniform(-0.05, 0.05);
                }
                // Stop at a residual of a few roundings of the points'
                // coordinates: looser, the last step's error would show in z.
                let reach = c.arm.points(&q).unwrap().iter().fold(1.0f64, |m, p| m.max(p.norm()));
                let nw = c.arm.closure_newton(&q, &z0, 1e-15 * reach, 100).unwrap_or_else(|e| panic!("{} at q = {q:?}: {e}", c.name));
                let dz = nw.z.iter().zip(cl.z.iter()).map(|(a, b)| crate::arms::wrap(a - b).abs()).fold(0.0, f64::max);
                wz.add(dz, || format!("{} q = {q:?}", c.name));
                wi.add(nw.iterations as f64, || format!("{} q = {q:?}", c.name));
                let f = c.arm.residual(&cl.s().to_vec()).unwrap();
                // The simulations' allocation-free form: the same number.
                assert_eq!(c.arm.residual_max(&cl.s()).unwrap().to_bits(), f.amax().to_bits(), "{} q = {q:?}", c.name);
                wf.add(f.amax() / size, || format!("{} q = {q:?}", c.name));
            }
        }
        wz.finish();
        wf.finish();
        wi.finish();
    }

    /// Every named point of the base and links, and the tool's pitch, from
    /// `points`/`point`/`ee_position`/`tool_pitch` equal the independent
    /// law-of-cosines geometry, to 1e-12 of the arm's size.
    #[test]
    fn kinematics_match_independent_geometry() {
        let (np, nr) = counts();
        let mut wp = Worst::new("points vs independent geometry / size", 1e-12);
        let mut wa = Worst::new("tool pitch vs independent geometry (rad)", 1e-12);
        for (ci, c) in all_cases().iter().enumerate() {
            let mut rng = Rng::new(2000 + ci as u64);
            let count = if c.preset { np / 4 } else { nr / 4 };
            let desc = c.arm.description();
            let table = geometry::point_table(desc);
            let size = arm_size(&c.arm);
            let names: Vec<String> = c.arm.point_names().map(String::from).collect();
            for _ in 0..count {
                let q = random_q(&c.arm, &mut rng, 0.05).unwrap();
                let d = &q[c.arm.slews() as usize..];
                let pose = geometry::solve(desc, d).unwrap_or_else(|| panic!("{}: the geometry does not close at {q:?}", c.name));
                let th = if c.arm.slews() { q[0] } else { 0.0 };
                let world = |p: geometry::P2| {
                    if c.arm.slews() { [p[0] * th.cos(), p[0] * th.sin(), p[1]] } else { [p[0], 0.0, p[1]] }
                };
                let pts = c.arm.points(&q).unwrap();
                for (name, got) in names.iter().zip(pts.iter()) {
                    let Some((f, local)) = table.get(name) else { continue }; // the linkage pins
                    let want = world(pose.frames[*f].at(*local));
                    let single = c.arm.point(&q, name).unwrap();
                    let err = (0..3).map(|r| (got[r] - want[r]).abs().max((single[r] - want[r]).abs())).fold(0.0, f64::max);
                    wp.add(err / size, || format!("{} point {name} q = {q:?}", c.name));
                }
                let (tool, pitch) = geometry::tool(desc, d).unwrap();
                let e = c.arm.ee_position(&q).unwrap();
                let want = world(tool);
                wp.add((0..3).map(|r| (e[r] - want[r]).abs()).fold(0.0, f64::max) / size, || format!("{} tool q = {q:?}", c.name));
                wa.add(crate::arms::wrap(c.arm.tool_pitch(&q).unwrap() - pitch).abs(), || format!("{} q = {q:?}", c.name));
            }
        }
        wp.finish();
        wa.finish();
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let (np, nr) = (300, if full() { 1000 } else { 15 });
        let mut wz = Worst::new("dz/dq vs differences of closure z (relative)", 1e-6);
        let mut wa = Worst::new("z_acceleration vs d/dt z_velocity (relative)", 1e-6);
        let mut wj = Worst::new("ee_jacobian vs differences of ee_position (relative)", 1e-6);
        let mut wd = Worst::new("ee_jacobian_dot vs d/dt ee_jacobian (relative)", 1e-6);
        let mut wv = Worst::new("ee_velocity = J q̇, ee_acceleration = J q̈ + J̇ q̇", 1e-12);
        for (ci, c) in all_cases().iter().enumerate() {
            let arm = &c.arm;
            let n = arm.n();
            let mut rng = Rng::new(8000 + ci as u64);
            let count = if c.preset { np } else { nr };
            for _ in 0..count {
                let q = random_q(arm, &mut rng, 0.05).unwrap();
                let qd = random_qd(arm, &mut rng, 1.0);
                let qdd = random_qdd(arm, &mut rng);
                // A small step: a state may lie within 1e-4 of its loop's
                // assembly edge, where z has a square-root singularity.
                let h = 2e-6;
                let at = |t: f64, v: &[f64]| -> Coords {
                    let mut x = q;
                    for i in 0..n {
                        x[i] += t * v[i];
                    }
                    x
                };
                // ∂z/∂q, column by column (z wrapped about the centre value).
                let z0 = arm.closure(&q).unwrap().z;
                let dz = arm.dz_dq(&q).unwrap();
                let mut fd = vec![0.0; dz.nrows() * n];
                let mut an = vec![0.0; dz.nrows() * n];
                for j in 0..n {
                    let mut e = vec![0.0; n];
                    e[j] = 1.0;
                    let col = richardson(&mut |t| arm.closure(&at(t, &e)).unwrap().z.iter().zip(z0.iter()).map(|(a, b)| wrap(a - b)).collect(), h);
                    for i in 0..dz.nrows() {
                        fd[j * dz.nrows() + i] = col[i];
                        an[j * dz.nrows() + i] = dz[(i, j)];
                    }
                }
                wz.add(rel_err(&an, &fd, 1e-9), || format!("{} q = {q:?}", c.name));
                // z̈ = d/dt ż along q(t) = q + q̇t + ½q̈t², q̇(t) = q̇ + q̈t.
                let zdd = arm.z_acceleration(&q, &qd, &qdd).unwrap();
                // Time steps that move q by about h (q̇ may be small).
                let (vmax, amax) = (qd.iter().fold(0.0f64, |m, x| m.max(x.abs())), qdd.iter().fold(0.0f64, |m, x| m.max(x.abs())));
                let ht = h / vmax.max((amax * h).sqrt());
                let fd = richardson(
                    &mut |t| {
                        let mut x = q;
                        let mut v = qd;
                        for i in 0..n {
                            x[i] += qd[i] * t + 0.5 * qdd[i] * t * t;
                            v[i] += qdd[i] * t;
                        }
                        arm.z_velocity(&x, &v).unwrap().to_vec()
                    },
                    ht,
                );
                wa.add(rel_err(&zdd, &fd, 1e-9), || format!("{} q = {q:?} qd = {qd:?} qdd = {qdd:?}", c.name));
                // J = ∂E/∂q.
                let jac = arm.ee_jacobian(&q).unwrap();
                let (mut an, mut fd) = (Vec::new(), Vec::new());
                for j in 0..n {
                    let mut e = vec![0.0; n];
                    e[j] = 1.0;
                    let col = richardson(&mut |t| arm.ee_position(&at(t, &e)).unwrap().as_slice().to_vec(), h);
                    for r in 0..3 {
                        an.push(jac[(r, j)]);
                        fd.push(col[r]);
                    }
                }
                wj.add(rel_err(&an, &fd, 1e-9), || format!("{} q = {q:?}", c.name));
                // J̇ = d/dt J along q(t) = q + q̇t.
                let jd = arm.ee_jacobian_dot(&q, &qd).unwrap();
                let fd = richardson(
                    &mut |t| {
                        let j = arm.ee_jacobian(&at(t, &qd)).unwrap();
                        (0..n).flat_map(|c| (0..3).map(move |r| (r, c))).map(|(r, c)| j[(r, c)]).collect()
                    },
                    h / vmax,
                );
                let an: Vec<f64> = (0..n).flat_map(|c| (0..3).map(move |r| (r, c))).map(|(r, c)| jd[(r, c)]).collect();
                wd.add(rel_err(&an, &fd, 1e-9), || format!("{} q = {q:?} qd = {qd:?}", c.name));
                // Ė = J q̇ and Ë = J q̈ + J̇ q̇.
                let v = arm.ee_velocity(&q, &qd).unwrap();
                let a = arm.ee_acceleration(&q, &qd, &qdd).unwrap();
                let (mut jv, mut ja) = ([0.0; 3], [0.0; 3]);
                for r in 0..3 {
                    for j in 0..n {
                        jv[r] += jac[(r, j)] * qd[j];
                        ja[r] += jac[(r, j)] * qdd[j] + jd[(r, j)] * qd[j];
                    }
                }
                wv.add(rel_err(v.as_slice(), &jv, 1e-9).max(rel_err(a.as_slice(), &ja, 1e-9)), || format!("{} q = {q:?}", c.name));
            }
        }
        wz.finish();
        wa.finish();
        wj.finish();
        wd.finish();
        wv.finish();
    }
}
