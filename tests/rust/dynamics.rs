//! Dynamics checked by independent routes: the full DAE as one KKT system,
//! the matrix route of paper eq. (22), energies from the paper's body
//! centres (tests/rust/reference.rs), finite differences, and physics that
//! needs no model at all (massless cylinders are two-force members).
use crate::common::{close, dm, dv, paper_points, pin_force, random_q, s7, sm, v3, Rng};
use crate::reference;
use hydroarm::nalgebra::{DMatrix, DVector, Matrix3};
use hydroarm::{Arm, Error, Params, Vector3};

type Vector7 = hydroarm::nalgebra::SVector<f64, 7>;

/// A parameter set unlike the paper's in every group: lengths, masses, g.
fn changed_params() -> Params {
    Params {
        l1: 0.9,
        l10: 0.55,
        l11: 0.35,
        l2: 0.8,
        l21: 0.5,
        l22: 0.45,
        l23: 0.3,
        l3: 0.45,
        l4: 0.35,
        l5: 1.0,
        l51: 0.7,
        l6: 0.45,
        l7: 0.35,
        m1: 95.0,
        m2: 45.0,
        m3: 12.0,
        m4: 7.5,
        m5: 38.0,
        m6: 14.0,
        m7: 6.0,
        g: 9.80665,
        d4_min: 0.05,
        d4_max: 0.35,
        d7_min: 0.05,
        d7_max: 0.35,
        ..Params::default()
    }
}

fn random_rates(rng: &mut Rng, scale: f64) -> Vector3 {
    Vector3::new(rng.uniform(-scale, scale), rng.uniform(-0.2 * scale, 0.2 * scale), rng.uniform(-0.2 * scale, 0.2 * scale))
}

/// The full DAE of paper eqs. (10)–(11) at (s, ṡ) as one KKT system:
/// [[M, Φsᵀ], [Φs, 0]] (s̈, λ) = (τ − Cṡ − g, −Φ̇s ṡ).
fn kkt(arm: &Arm, s: &Vector7, sd: &Vector7, tau_q: &Vector3) -> (DVector<f64>, DVector<f64>) {
    let m = arm.mass_matrix_full(s).unwrap();
    let phi = arm.phi_s(s).unwrap();
    let mut a = DMatrix::<f64>::zeros(11, 11);
    a.view_mut((0, 0), (7, 7)).copy_from(&m);
    a.view_mut((0, 7), (7, 4)).copy_from(&phi.transpose());
    a.view_mut((7, 0), (4, 7)).copy_from(&phi);
    let mut tau = DVector::<f64>::zeros(7);
    tau.rows_mut(0, 3).copy_from(tau_q);
    let rhs7 = tau - arm.coriolis_full(s, sd).unwrap() - arm.gravity_full(s).unwrap();
    let rhs4 = -arm.phi_s_dot_sd(s, sd).unwrap();
    let mut b = DVector::<f64>::zeros(11);
    b.rows_mut(0, 7).copy_from(&rhs7);
    b.rows_mut(7, 4).copy_from(&rhs4);
    let x = a.lu().solve(&b).expect("KKT matrix is regular away from dead points");
    (x.rows(0, 7).into_owned(), x.rows(7, 4).into_owned())
}

/// ṡ = R q̇ of the paper's arm at q.
fn s_dot(arm: &Arm, q: &Vector3, qd: &Vector3) -> Vector7 {
    s7((dm(&arm.r_matrix(q).unwrap()) * dv(qd.as_slice())).as_slice())
}

/// Relative agreement of two vectors: |a − b|∞ ≤ tol · max(|a|∞, |b|∞, floor).
fn rel(a: &[f64], b: &[f64], floor: f64) -> f64 {
    let scale = a.iter().chain(b).fold(floor, |m, x| m.max(x.abs()));
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

fn kkt_agrees_for(params: Params, seed: u64) {
    let arm = hydroarm::paper::arm(&params).unwrap();
    let mut rng = Rng::new(seed);
    let mut worst = [0.0f64; 4];
    for _ in 0..1000 {
        let q = random_q(&arm, &mut rng, 0.05);
        let qd = random_rates(&mut rng, 1.0);
        let qdd = random_rates(&mut rng, 3.0);
        let cl = arm.closure(&q).unwrap();
        let s = s7(&cl.s());
        let sd = s_dot(&arm, &q, &qd);
        // Inverse dynamics, then the DAE driven by those forces.
        let tau = v3(&arm.inverse_dynamics(&q, &qd, &qdd).unwrap());
        let (sdd, lambda) = kkt(&arm, &s, &sd, &tau);
        worst[0] = worst[0].max(rel(&sdd.as_slice()[..3], qdd.as_slice(), 1e-3));
        let lam = arm.constraint_forces(&q, &qd, &qdd).unwrap();
        worst[1] = worst[1].max(rel(lambda.as_slice(), lam.as_slice(), 1.0));
        // The DAE's dependent accelerations are those of the closure.
        let zdd = arm.z_acceleration(&q, &qd, &qdd).unwrap();
        worst[2] = worst[2].max(rel(&sdd.as_slice()[3..], zdd.as_slice(), 1e-3));
        // Forward dynamics under random forces against the DAE.
        let tau_r = tau + Vector3::new(rng.uniform(-50.0, 50.0), rng.uniform(-500.0, 500.0), rng.uniform(-500.0, 500.0));
        let (sdd_r, _) = kkt(&arm, &s, &sd, &tau_r);
        let qdd_r = arm.forward_dynamics(&q, &qd, &tau_r).unwrap();
        worst[3] = worst[3].max(rel(&sdd_r.as_slice()[..3], qdd_r.as_slice(), 1e-3));
    }
    println!("KKT vs projected, worst relative: q̈(ID) {:.2e}, λ {:.2e}, z̈ {:.2e}, q̈(FD) {:.2e}", worst[0], worst[1], worst[2], worst[3]);
    for w in worst {
        assert!(w < 1e-9, "{worst:?}");
    }
}

#[test]
fn projected_equations_agree_with_the_full_dae_paper_arm() {
    kkt_agrees_for(Params::default(), 11);
}

#[test]
fn projected_equations_agree_with_the_full_dae_changed_arm() {
    kkt_agrees_for(changed_params(), 12);
}

/// The real-time route (for the paper's arm, whose loops are local, the
/// recursive Newton–Euler pass; the test keeps its name from the Kane
/// route it checked before) against the matrix route of eq. (22).
#[test]
fn kane_route_agrees_with_matrix_route() {
    for params in [Params::default(), changed_params(), Params::paper_massless_cylinders()] {
        let arm = hydroarm::paper::arm(&params).unwrap();
        let mut rng = Rng::new(5);
        for _ in 0..1000 {
            let q = random_q(&arm, &mut rng, 0.05);
            let qd = random_rates(&mut rng, 1.0);
            let qdd = random_rates(&mut rng, 3.0);
            let pr = arm.projected(&q, &qd).unwrap();
            let tau = arm.inverse_dynamics(&q, &qd, &qdd).unwrap();
            assert!(rel(tau.as_slice(), pr.tau(qdd.as_slice()).as_slice(), 1.0) < 1e-12, "{tau:?} vs {}", pr.tau(qdd.as_slice()));
            let m: Matrix3<f64> = sm(&arm.mass_matrix(&q).unwrap());
            assert!(rel(m.as_slice(), pr.mass.as_slice(), 1e-6) < 1e-12);
            let c = arm.coriolis(&q, &qd).unwrap();
            assert!(rel(c.as_slice(), pr.coriolis.as_slice(), 1.0) < 1e-10);
            let g = arm.gravity(&q).unwrap();
            assert!(rel(g.as_slice(), pr.gravity.as_slice(), 1.0) < 1e-12);
        }
    }
}

#[test]
fn forward_of_inverse_is_identity() {
    for params in [Params::default(), changed_params()] {
        let arm = hydroarm::paper::arm(&params).unwrap();
        let mut rng = Rng::new(7);
        let mut worst = 0.0f64;
        for _ in 0..2000 {
            let q = random_q(&arm, &mut rng, 0.02);
            let qd = random_rates(&mut rng, 1.0);
            let qdd = random_rates(&mut rng, 3.0);
            let tau = arm.inverse_dynamics(&q, &qd, &qdd).unwrap();
            let back = arm.forward_dynamics(&q, &qd, &tau).unwrap();
            worst = worst.max(rel(back.as_slice(), qdd.as_slice(), 1e-3));
        }
        println!("FD(ID(q̈)) worst relative error {worst:.2e}");
        assert!(worst < 1e-9);
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_over_the_stroke_range() {
    let arm = Arm::default();
    let p = hydroarm::paper::Params::of(&arm).unwrap().clone();
    let mut min_eig = f64::INFINITY;
    for i in 0..=40 {
        for j in 0..=40 {
            let d4 = p.d4_min + (0.2999 - p.d4_min) * i as f64 / 40.0;
            let d7 = p.d7_min + (p.d7_max - 1e-9 - p.d7_min) * j as f64 / 40.0;
            let q = Vector3::new(0.3, d4, d7);
            match arm.mass_matrix(&q).map(|m| sm::<3, 3, 7, 7>(&m)) {
                Ok(m) => {
                    assert!((m - m.transpose()).amax() <= 1e-14 * m.amax());
                    let e = m.symmetric_eigenvalues();
                    min_eig = min_eig.min(e.min());
                }
                Err(Error::DeadPoint { .. }) => {}
                Err(e) => panic!("{e}"),
            }
        }
    }
    println!("smallest eigenvalue of M̄ over the stroke grid: {min_eig:.4e}");
    assert!(min_eig > 0.0);
}

#[test]
fn mass_matrix_is_the_hessian_of_the_papers_kinetic_energy() {
    // M_ij = T(e_i + e_j) − T(e_i) − T(e_j) for a quadratic form; T from the
    // paper's r_Ci and ω_i with velocities by finite differences.
    for params in [Params::default(), changed_params()] {
        let arm = hydroarm::paper::arm(&params.clone()).unwrap();
        let mut rng = Rng::new(3);
        for _ in 0..20 {
            let q = random_q(&arm, &mut rng, 0.05);
            let s = s7(&arm.closure(&q).unwrap().s());
            // Off the constraint manifold too: M(s) is defined for any s.
            let s = s + Vector7::from_fn(|i, _| if i >= 3 { rng.uniform(-0.1, 0.1) } else { 0.0 });
            let m = arm.mass_matrix_full(&s).unwrap();
            let e = |i: usize| Vector7::from_fn(|k, _| if k == i { 1.0 } else { 0.0 });
            for i in 0..7 {
                for j in 0..7 {
                    let t = |v: Vector7| reference::kinetic_energy(&params, &s, &v);
                    let mij = if i == j { 2.0 * t(e(i)) } else { t(e(i) + e(j)) - t(e(i)) - t(e(j)) };
                    assert!((m[(i, j)] - mij).abs() <= 1e-7 * m.amax(), "M[{i},{j}] = {} vs {mij}", m[(i, j)]);
                }
            }
        }
    }
}

#[test]
fn coriolis_terms_match_christoffel_symbols_of_m() {
    // (Cṡ)_k = Σ_ij (∂M_ki/∂s_j − ½ ∂M_ij/∂s_k) ṡ_i ṡ_j, ∂M by central differences.
    let arm = hydroarm::paper::arm(&changed_params()).unwrap();
    let mut rng = Rng::new(9);
    for _ in 0..20 {
        let q = random_q(&arm, &mut rng, 0.05);
        let s = s7(&arm.closure(&q).unwrap().s());
        let sd = Vector7::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        let h = 1e-5;
        let dm: Vec<_> = (0..7)
            .map(|k| {
                let e = Vector7::from_fn(|i, _| if i == k { h } else { 0.0 });
                (arm.mass_matrix_full(&(s + e)).unwrap() - arm.mass_matrix_full(&(s - e)).unwrap()) / (2.0 * h)
            })
            .collect();
        let mut c = Vector7::zeros();
        for k in 0..7 {
            for i in 0..7 {
                for j in 0..7 {
                    c[k] += (dm[j][(k, i)] - 0.5 * dm[k][(i, j)]) * sd[i] * sd[j];
                }
            }
        }
        let got = arm.coriolis_full(&s, &sd).unwrap();
        assert!(rel(got.as_slice(), c.as_slice(), 1.0) < 1e-8, "{got} vs {c}");
    }
}

#[test]
fn gravity_is_the_gradient_of_the_papers_potential() {
    let params = changed_params();
    let arm = hydroarm::paper::arm(&params.clone()).unwrap();
    let mut rng = Rng::new(4);
    for _ in 0..50 {
        let q = random_q(&arm, &mut rng, 0.05);
        let s = s7(&arm.closure(&q).unwrap().s());
        let h = 1e-6;
        let fd = Vector7::from_fn(|k, _| {
            let e = Vector7::from_fn(|i, _| if i == k { h } else { 0.0 });
            (reference::potential_energy(&params, &(s + e)) - reference::potential_energy(&params, &(s - e))) / (2.0 * h)
        });
        let g = arm.gravity_full(&s).unwrap();
        assert!(rel(g.as_slice(), fd.as_slice(), 1.0) < 1e-8, "{g} vs {fd}");
        let e = arm.energy(&q, &Vector3::zeros()).unwrap();
        assert!((e.potential - reference::potential_energy(&params, &s)).abs() < 1e-12 * e.potential.abs());
        assert_eq!(e.kinetic, 0.0);
    }
}

#[test]
fn kinetic_energy_matches_the_papers_bodies() {
    let params = changed_params();
    let arm = hydroarm::paper::arm(&params.clone()).unwrap();
    let mut rng = Rng::new(14);
    for _ in 0..100 {
        let q = random_q(&arm, &mut rng, 0.05);
        let qd = random_rates(&mut rng, 1.0);
        let cl = arm.closure(&q).unwrap();
        let sd = s_dot(&arm, &q, &qd);
        let t_ref = reference::kinetic_energy(&params, &s7(&cl.s()), &sd);
        let e = arm.energy(&q, &qd).unwrap();
        assert!((e.kinetic - t_ref).abs() <= 1e-8 * t_ref, "{} vs {t_ref}", e.kinetic);
        assert!((e.total - e.kinetic - e.potential).abs() <= 1e-12 * e.total.abs());
    }
}

#[test]
fn power_balance_along_the_papers_path() {
    // d(T + Π)/dt = τq · q̇ along q(t) = fk_inputs(t), by central differences.
    let arm = Arm::default();
    let h = 1e-4;
    for k in 0..=50 {
        let t = 0.01 + k as f64 * 0.19;
        let (q, qd, qdd) = hydroarm::paper::fk_inputs(t);
        let tau = v3(&arm.inverse_dynamics(&q, &qd, &qdd).unwrap());
        let energy = |t: f64| {
            let (q, qd, _) = hydroarm::paper::fk_inputs(t);
            arm.energy(&q, &qd).unwrap().total
        };
        let de = (energy(t + h) - energy(t - h)) / (2.0 * h);
        let power = tau.dot(&qd);
        assert!((de - power).abs() <= 1e-7 * power.abs().max(1.0), "t = {t}: dE/dt = {de}, τ·q̇ = {power}");
    }
}

#[test]
fn power_balance_at_random_states() {
    // dE/dt = τq·q̇ for any motion (q, q̇, q̈): differentiate along q + q̇ h + q̈ h²/2.
    let arm = hydroarm::paper::arm(&changed_params()).unwrap();
    let mut rng = Rng::new(21);
    for _ in 0..200 {
        let q = random_q(&arm, &mut rng, 0.05);
        let qd = random_rates(&mut rng, 1.0);
        let qdd = random_rates(&mut rng, 3.0);
        let h = 1e-5;
        let e = |h: f64| arm.energy(&(q + qd * h + qdd * (h * h / 2.0)), &(qd + qdd * h)).unwrap().total;
        let de = (e(h) - e(-h)) / (2.0 * h);
        let power = v3(&arm.inverse_dynamics(&q, &qd, &qdd).unwrap()).dot(&qd);
        assert!((de - power).abs() <= 1e-6 * power.abs().max(10.0), "{de} vs {power}");
    }
}

#[test]
fn holding_forces_of_model_md() {
    let arm = Arm::default();
    let q = Vector3::new(0.0, 0.1, 0.1);
    let tau = v3(&arm.gravity(&q).unwrap());
    assert!(close(tau.as_slice(), &[0.0, 1194.2755, 1029.2349], 1e-7), "{tau}");
    // And the paper's forces cannot hold it: both strokes fall at once.
    let qdd = v3(&arm.forward_dynamics(&q, &Vector3::zeros(), &hydroarm::paper::forces(0.0)).unwrap());
    assert!(qdd[0].abs() < 1e-15);
    assert!((qdd[1] + 1.243).abs() < 1e-3 && (qdd[2] + 2.123).abs() < 1e-3, "{qdd}");
    // Holding still takes the same forces at any slew angle.
    let tau_turned = v3(&arm.gravity(&Vector3::new(1.0, 0.1, 0.1)).unwrap());
    assert!((tau_turned - tau).amax() < 1e-10);
}

#[test]
fn massless_cylinders_are_two_force_members() {
    // With m3 = m4 = m6 = m7 = 0 each cylinder carries only its axial force:
    // the pin force on the boom at C is F4 along the cylinder, away from A;
    // on the arm at G it is F7 along cylinder 2, away from H.
    let arm = hydroarm::paper::arm(&Params::paper_massless_cylinders()).unwrap();
    let mut rng = Rng::new(8);
    for _ in 0..500 {
        let q = random_q(&arm, &mut rng, 0.05);
        let qd = random_rates(&mut rng, 1.0);
        let qdd = random_rates(&mut rng, 3.0);
        let tau = arm.inverse_dynamics(&q, &qd, &qdd).unwrap();
        let pins = arm.pin_forces(&q, &qd, &qdd).unwrap();
        let (pin_c, pin_g) = (pin_force(&arm, &pins, "C"), pin_force(&arm, &pins, "G"));
        let pts = paper_points(&arm, &q);
        let axis1 = (pts.c - pts.a).normalize();
        let axis2 = (pts.g - pts.h).normalize();
        assert!((pin_c - axis1 * tau[1]).amax() <= 1e-9 * tau[1].abs().max(1.0), "{} vs {}", pin_c, axis1 * tau[1]);
        assert!((pin_g - axis2 * tau[2]).amax() <= 1e-9 * tau[2].abs().max(1.0), "{} vs {}", pin_g, axis2 * tau[2]);
        // A massless cylinder is a two-force member: its barrel's pin
        // carries the opposite force (on the base at A, on the boom at H).
        let (pin_a, pin_h) = (pin_force(&arm, &pins, "A"), pin_force(&arm, &pins, "H"));
        assert!((pin_a + pin_c).amax() <= 1e-9 * tau[1].abs().max(1.0), "{pin_a} vs {pin_c}");
        assert!((pin_h + pin_g).amax() <= 1e-9 * tau[2].abs().max(1.0), "{pin_h} vs {pin_g}");
    }
}

#[test]
fn pin_forces_balance_the_boom_statically() {
    // Massive cylinders, arm held still: the pin forces are no longer along
    // the cylinders, but the arm (body 5) alone must be in equilibrium about
    // F under gravity and the pin force at G.
    let arm = Arm::default();
    let p = hydroarm::paper::Params::of(&arm).unwrap();
    let q = Vector3::new(0.4, 0.15, 0.2);
    let pins = arm.pin_forces(&q, &Vector3::zeros(), &Vector3::zeros()).unwrap();
    assert_eq!(arm.pin_names().collect::<Vec<_>>(), ["C", "A", "G", "H"]);
    let pts = paper_points(&arm, &q);
    let centre5 = (pts.f + pts.e) / 2.0;
    let weight = Vector3::new(0.0, 0.0, -p.m5 * p.g);
    let moment = (pts.g - pts.f).cross(&pin_force(&arm, &pins, "G")) + (centre5 - pts.f).cross(&weight);
    assert!(moment.amax() < 1e-9 * p.m5 * p.g, "moment about F = {moment}");
}

#[test]
fn dynamics_refuses_dead_points_and_bad_input() {
    let arm = Arm::default();
    let z = Vector3::zeros();
    // Loop 1 is fully stretched at d4 = 0.3 (l3 + d4 = l11 + l22).
    let q_dead = Vector3::new(0.0, 0.3, 0.2);
    for r in [
        arm.inverse_dynamics(&q_dead, &z, &z).map(|_| ()),
        arm.forward_dynamics(&q_dead, &z, &z).map(|_| ()),
        arm.constraint_forces(&q_dead, &z, &z).map(|_| ()),
        arm.mass_matrix(&q_dead).map(|_| ()),
        arm.energy(&q_dead, &z).map(|_| ()),
        arm.projected(&q_dead, &z).map(|_| ()),
    ] {
        match r {
            Err(Error::DeadPoint { lp, sin_mu_abs, margin, .. }) => {
                assert_eq!((lp.number, lp.name.as_str()), (1, "loop1"));
                assert!(sin_mu_abs < margin);
            }
            other => panic!("expected a dead point, got {other:?}"),
        }
    }
    let q = Vector3::new(0.0, 0.1, 0.1);
    let nan = Vector3::new(0.0, f64::NAN, 0.0);
    assert!(matches!(arm.inverse_dynamics(&nan, &z, &z), Err(Error::NonFinite { name: "q", index: 1, .. })));
    assert!(matches!(arm.inverse_dynamics(&q, &nan, &z), Err(Error::NonFinite { name: "qd", .. })));
    assert!(matches!(arm.inverse_dynamics(&q, &z, &nan), Err(Error::NonFinite { name: "qdd", .. })));
    let inf = Vector3::new(f64::INFINITY, 0.0, 0.0);
    assert!(matches!(arm.forward_dynamics(&q, &z, &inf), Err(Error::NonFinite { name: "tau", index: 0, .. })));
    // Out of the assembly domain: loop 1 closes only for d4 in [−0.3, 0.3].
    let err = arm.inverse_dynamics(&Vector3::new(0.0, 0.35, 0.1), &z, &z).unwrap_err();
    assert!(matches!(err, Error::OutOfAssembly { lp, .. } if lp.number == 1), "{err}");
    assert!(err.to_string().contains("0.35"), "{err}");
    // Huge rates overflow to a clear error, not an infinite force.
    let huge = Vector3::new(1e200, 1e200, 1e200);
    assert!(matches!(arm.inverse_dynamics(&q, &huge, &z), Err(Error::NonFiniteResult { .. })));
}

#[test]
fn papers_inverse_dynamics_case_both_mass_cases() {
    // Figs. 10–12: τq along the forward-kinematics path; the cylinders'
    // masses must raise both cylinder forces, and τ1 ≡ … from slewing only.
    let full = Arm::default();
    let light = hydroarm::paper::arm(&Params::paper_massless_cylinders()).unwrap();
    let mut peak = [[0.0f64; 3]; 2];
    for k in 0..=1000 {
        let t = k as f64 * 0.01;
        let (q, qd, qdd) = hydroarm::paper::fk_inputs(t);
        for (c, arm) in [&light, &full].into_iter().enumerate() {
            let tau = arm.inverse_dynamics(&q, &qd, &qdd).unwrap();
            for i in 0..3 {
                peak[c][i] = peak[c][i].max(tau[i].abs());
            }
        }
    }
    println!("peak |τ1|, |F4|, |F7| massless cylinders: {:?}; with cylinder masses: {:?}", peak[0], peak[1]);
    assert!(peak[1][1] > peak[0][1] && peak[1][2] > peak[0][2]);
    assert!(peak[0][0] > 0.0 && peak[1][0] > 0.0);
}

/// The dynamics of every preset and random arm of the class
/// ([`crate::arms`]).
mod general {
    //! The real-time dynamics against the full DAE in s = (q, z) solved as one
    //! KKT system with nalgebra,
    //!
    //! ```text
    //! [ M(s)  Φsᵀ ] [ s̈ ]   [ τs − C(s, ṡ)ṡ − g(s) ]
    //! [ Φs    0   ] [ λ  ] = [ −Φ̇s ṡ               ]
    //! ```
    //!
    //! built from the check route (`mass_matrix_full`, `coriolis_full`,
    //! `gravity_full`, `phi_s`, `phi_s_dot_sd`), with ṡ = (q̇, −Φz⁻¹Φq q̇) and τs
    //! the actuator forces on q's entries (zero on z's).
    //!
    //! Holding forces by virtual work: with the arm at rest, the cylinder
    //! forces that hold it are F_k = ∂Π/∂d_k (and the slew torque is 0, Π not
    //! depending on the slew). Π(d) = g Σ m h over every body — links,
    //! payload, barrels, rods, rockers, couplers — comes from the independent
    //! geometry of [`crate::arms::geometry`] (the law of cosines on each loop, from
    //! the description's numbers only), its derivative from central
    //! differences refined by Richardson extrapolation; the core's answer is
    //! `gravity(q)`.

    use crate::arms::geometry;
    use crate::arms::random::random_arms;
    use crate::arms::{all_cases, full, random_q, random_qd, random_qdd, random_tau, rel_err, richardson, Rng, Worst};
    use hydroarm::nalgebra::{DMatrix, DVector};
    use hydroarm::{Arm, Payload};

    /// States per preset and per random arm.
    fn counts() -> (usize, usize) {
        (1000, if full() { 1000 } else { 60 })
    }

    /// (q̈, λ) of the KKT system at (q, q̇) under τ.
    pub fn kkt(arm: &Arm, q: &[f64], qd: &[f64], tau: &[f64]) -> (DVector<f64>, DVector<f64>) {
        let n = arm.n();
        let s = arm.closure(q).unwrap().s().to_vec();
        let ns = s.len();
        let nc = ns - n;
        let phi = arm.phi_s(&s).unwrap();
        assert_eq!(phi.shape(), (nc, ns));
        let phi_z = phi.columns(n, nc).into_owned();
        let zd = phi_z.full_piv_lu().solve(&(-(phi.columns(0, n) * DVector::from_column_slice(qd)))).expect("Φz singular");
        let sd: Vec<f64> = qd.iter().copied().chain(zd.iter().copied()).collect();
        let m = arm.mass_matrix_full(&s).unwrap();
        let c = arm.coriolis_full(&s, &sd).unwrap();
        let g = arm.gravity_full(&s).unwrap();
        let pd = arm.phi_s_dot_sd(&s, &sd).unwrap();
        let mut a = DMatrix::zeros(ns + nc, ns + nc);
        a.view_mut((0, 0), (ns, ns)).copy_from(&m);
        a.view_mut((0, ns), (ns, nc)).copy_from(&phi.transpose());
        a.view_mut((ns, 0), (nc, ns)).copy_from(&phi);
        let mut b = DVector::zeros(ns + nc);
        for i in 0..ns {
            b[i] = if i < n { tau[i] } else { 0.0 } - c[i] - g[i];
        }
        for i in 0..nc {
            b[ns + i] = -pd[i];
        }
        let x = a.full_piv_lu().solve(&b).expect("KKT matrix singular");
        (x.rows(0, n).into_owned(), x.rows(ns, nc).into_owned())
    }

    /// q̈ of `forward_dynamics` and λ of `constraint_forces` equal the KKT
    /// solution (relative 1e-9: q̈ to max(|q̈|∞, 1e-3), λ to max(|λ|∞, 1 N)).
    #[test]
    fn dynamics_equal_the_kkt_system() {
        let (np, nr) = counts();
        let mut wq = Worst::new("forward_dynamics vs KKT q̈ (relative)", 1e-9);
        let mut wl = Worst::new("constraint_forces vs KKT λ (relative)", 1e-9);
        let mut total = 0;
        for (ci, c) in all_cases().iter().enumerate() {
            let mut rng = Rng::new(3000 + ci as u64);
            let count = if c.preset { np } else { nr };
            for _ in 0..count {
                let q = random_q(&c.arm, &mut rng, 0.05).unwrap();
                let qd = random_qd(&c.arm, &mut rng, 1.0);
                let tau = random_tau(&c.arm, &q, &mut rng);
                let (qdd_k, lam_k) = kkt(&c.arm, &q, &qd, &tau);
                let qdd = c.arm.forward_dynamics(&q, &qd, &tau).unwrap();
                let lam = c.arm.constraint_forces(&q, &qd, &qdd).unwrap();
                wq.add(rel_err(&qdd, qdd_k.as_slice(), 1e-3), || format!("{} q = {q:?} qd = {qd:?} tau = {tau:?}", c.name));
                wl.add(rel_err(&lam, lam_k.as_slice(), 1.0), || format!("{} q = {q:?} qd = {qd:?} tau = {tau:?}", c.name));
                total += 1;
            }
        }
        println!("[general] KKT states: {total}");
        wq.finish();
        wl.finish();
    }

    /// forward ∘ inverse and inverse ∘ forward are the identity (relative
    /// 1e-9); M̄ is symmetric (exactly), positive definite (Cholesky) and equal
    /// to RᵀMR of the matrix route (`projected`), whose C̄q̇ and Ḡ equal
    /// `coriolis` and `gravity` (relative 1e-9 of the largest entry; C̄q̇
    /// relative to max(|C̄q̇|∞, |Ḡ|∞), the size of what `coriolis` subtracts).
    #[test]
    fn inverse_forward_and_mass_matrix() {
        let (np, nr) = counts();
        let mut wfi = Worst::new("forward(inverse(q̈)) = q̈ (relative)", 1e-9);
        let mut wif = Worst::new("inverse(forward(τ)) = τ (relative)", 1e-9);
        let mut wm = Worst::new("mass_matrix vs projected M̄ = RᵀMR (relative)", 1e-9);
        let mut wc = Worst::new("coriolis, gravity vs projected C̄q̇, Ḡ (relative)", 1e-9);
        for (ci, c) in all_cases().iter().enumerate() {
            let mut rng = Rng::new(4000 + ci as u64);
            let count = if c.preset { np } else { nr };
            let n = c.arm.n();
            for _ in 0..count {
                let q = random_q(&c.arm, &mut rng, 0.05).unwrap();
                let qd = random_qd(&c.arm, &mut rng, 1.0);
                let qdd = random_qdd(&c.arm, &mut rng);
                let tau = c.arm.inverse_dynamics(&q, &qd, &qdd).unwrap();
                let back = c.arm.forward_dynamics(&q, &qd, &tau).unwrap();
                wfi.add(rel_err(&back, &qdd, 1e-3), || format!("{} q = {q:?} qd = {qd:?} qdd = {qdd:?}", c.name));
                let tau2 = random_tau(&c.arm, &q, &mut rng);
                let a = c.arm.forward_dynamics(&q, &qd, &tau2).unwrap();
                let tau_back = c.arm.inverse_dynamics(&q, &qd, &a).unwrap();
                wif.add(rel_err(&tau_back, &tau2, 1.0), || format!("{} q = {q:?} qd = {qd:?} tau = {tau2:?}", c.name));

                let m = c.arm.mass_matrix(&q).unwrap();
                assert_eq!((m.nrows(), m.ncols()), (n, n));
                let dm = DMatrix::from_fn(n, n, |i, j| m[(i, j)]);
                for i in 0..n {
                    for j in 0..n {
                        assert_eq!(m[(i, j)].to_bits(), m[(j, i)].to_bits(), "{}: M̄ not symmetric at {q:?}", c.name);
                    }
                }
                assert!(dm.clone().cholesky().is_some(), "{}: M̄ not positive definite at {q:?}", c.name);
                let pr = c.arm.projected(&q, &qd).unwrap();
                wm.add(rel_err(dm.as_slice(), pr.mass.as_slice(), 1e-12), || format!("{} q = {q:?}", c.name));
                let cor = c.arm.coriolis(&q, &qd).unwrap();
                let gra = c.arm.gravity(&q).unwrap();
                // `coriolis` is inverse dynamics with q̇ minus without: its
                // rounding is that of Ḡ, so it is measured against |Ḡ| too.
                let gscale = pr.gravity.amax().max(1.0);
                wc.add(rel_err(&cor, pr.coriolis.as_slice(), gscale).max(rel_err(&gra, pr.gravity.as_slice(), 1.0)), || {
                    format!("{} q = {q:?} qd = {qd:?}", c.name)
                });
            }
        }
        wfi.finish();
        wif.finish();
        wm.finish();
        wc.finish();
    }

    /// (∂Π/∂d by differences, the core's holding forces) at q.
    fn forces(arm: &Arm, q: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let desc = arm.description();
        let s = arm.slews() as usize;
        let d: Vec<f64> = q[s..].to_vec();
        let mut fd = Vec::new();
        for k in 0..d.len() {
            let col = richardson(
                &mut |t| {
                    let mut x = d.clone();
                    x[k] += t;
                    vec![geometry::potential(desc, &x).expect("the geometry closes")]
                },
                // Small: a random arm's stroke range may end 1e-3 m from its
                // loop's assembly edge, where Π has a square-root singularity.
                1e-5,
            );
            fd.push(col[0]);
        }
        let g = arm.gravity(q).unwrap();
        if s == 1 {
            // Π does not depend on the slew: no torque holds it.
            assert!(g[0].abs() <= 1e-9 * g.iter().fold(1.0f64, |m, x| m.max(x.abs())), "slew holding torque {}", g[0]);
        }
        (fd, g[s..].to_vec())
    }

    /// The compact excavator with a 200 kg payload at its bucket tip: the
    /// holding forces of the boom, stick and bucket cylinders at three poses
    /// (mid-travel, boom raised with the stick out and the bucket curled, boom
    /// low with the stick in) equal ∂Π/∂d to 1e-6 relative.
    #[test]
    fn compact_excavator_holding_forces() {
        let arm = Arm::preset("compact-excavator").unwrap().with_payload(Payload { mass: 200.0, inertia: None }).unwrap();
        assert_eq!(arm.description().payload.mass, 200.0);
        let mut w = Worst::new("compact-excavator + 200 kg: gravity vs ∂Π/∂d (relative)", 1e-6);
        let poses = [[0.7, 0.2, 0.255, 0.21], [0.0, 0.35, 0.1, 0.35], [-1.2, 0.05, 0.45, 0.08]];
        for q in poses {
            let (fd, core) = forces(&arm, &q);
            println!("[general] compact-excavator + 200 kg at q = {q:?}: holding forces {core:.6?} N, by virtual work {fd:.6?} N");
            w.add(rel_err(&core, &fd, 1.0), || format!("q = {q:?}: {core:?} vs {fd:?}"));
        }
        w.finish();
    }

    /// The PATU 655 crane with the source's heaviest load case (278 kg at the
    /// tip) and without a payload: lift and tilt cylinder holding forces equal
    /// ∂Π/∂d to 1e-6 relative at three poses.
    #[test]
    fn patu_crane_holding_forces() {
        let mut w = Worst::new("patu-655-crane (0 and 278 kg): gravity vs ∂Π/∂d (relative)", 1e-6);
        for mass in [0.0, 278.0] {
            let arm = Arm::preset("patu-655-crane").unwrap().with_payload(Payload { mass, inertia: None }).unwrap();
            for q in [[0.0, 0.27, 0.39], [1.0, 0.1, 0.7], [-2.0, 0.5, 0.05]] {
                let (fd, core) = forces(&arm, &q);
                println!("[general] patu-655-crane + {mass} kg at q = {q:?}: holding forces {core:.6?} N, by virtual work {fd:.6?} N");
                w.add(rel_err(&core, &fd, 1.0), || format!("{mass} kg, q = {q:?}: {core:?} vs {fd:?}"));
            }
        }
        w.finish();
    }

    /// The same check on the paper's arm and on every random arm (both dynamics
    /// routes, every body kind), at random states.
    #[test]
    fn holding_forces_of_every_arm() {
        let mut w = Worst::new("paper + random arms: gravity vs ∂Π/∂d (relative)", 1e-6);
        let paper = Arm::default();
        let mut rng = Rng::new(11);
        for _ in 0..50 {
            let q = random_q(&paper, &mut rng, 0.1).unwrap();
            let (fd, core) = forces(&paper, &q);
            w.add(rel_err(&core, &fd, 1.0), || format!("paper q = {q:?}"));
        }
        for r in random_arms() {
            for _ in 0..3 {
                let q = random_q(&r.arm, &mut rng, 0.1).unwrap();
                let (fd, core) = forces(&r.arm, &q);
                w.add(rel_err(&core, &fd, 1.0), || format!("{} q = {q:?}: {core:?} vs {fd:?}", r.summary));
            }
        }
        w.finish();
    }
}
