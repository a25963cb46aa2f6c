//! Simulation of the arm: the paper's forward-dynamics case, energy
//! conservation and the work–energy balance, the inverse → forward round
//! trip, limit crossings and every way a run can end.

use crate::common::{c3, v3};
use hydroarm::paper::force_law;
use hydroarm::simulate::{SimOptions, SimStatus, Simulation};
use hydroarm::{paper, Arm, Coords, Error, Vector3};
use std::convert::Infallible;
use std::f64::consts::PI;

/// The options of the force-driven model of these tests: the paper's
/// model has no end stops (its forward-dynamics case falls into loop 2's
/// dead point), so the cylinders' end-stop cushions, on by default since
/// the arms carry hydraulic data, are switched off.
fn defaults() -> SimOptions {
    SimOptions { end_stops: false, ..SimOptions::default() }
}

/// [`defaults`] with tolerances rtol and (scalar) atol.
fn tolerances(rtol: f64, atol: f64) -> SimOptions {
    SimOptions { end_stops: false, ..SimOptions::with_tolerances(rtol, atol) }
}


fn max_residual<E>(sim: &Simulation<E>) -> f64 {
    sim.residual.iter().copied().fold(0.0, f64::max)
}

fn paper_case(rtol: f64, atol: f64, t_eval: Option<Vec<f64>>) -> Simulation<Infallible> {
    let (q0, qd0) = paper::fd_initial_state();
    let opts = SimOptions { t_eval, ..tolerances(rtol, atol) };
    Arm::default().simulate(force_law, (0.0, 1.0), &q0, &qd0, &opts).unwrap()
}

/// The name of the limit a run stopped at, and when.
fn stopped<E: std::fmt::Debug>(sim: &Simulation<E>) -> (&str, f64) {
    match &sim.status {
        SimStatus::Stopped { name, t, limit } => {
            assert_eq!(Arm::default().limit_names()[*limit], *name);
            (name.as_str(), *t)
        }
        other => panic!("not stopped: {other:?}"),
    }
}

#[test]
fn paper_forward_dynamics_case() {
    // docs/model.md §9.2: both strokes start on their (closed) lower limits and
    // fall at once; loop 2 reaches its dead-point margin at t ≈ 0.386 s.
    let a = paper_case(1e-10, 1e-12, None);
    let b = paper_case(1e-12, 1e-14, None);
    let ((la, ta), (lb, tb)) = (stopped(&a), stopped(&b));
    assert_eq!((la, lb), ("loop2_dead_point", "loop2_dead_point"));
    eprintln!(
        "paper case: loop2_dead_point at {ta:.12} s (rtol 1e-10, nfev {}) and {tb:.12} s (rtol 1e-12, nfev {}): |diff| = {:.1e} s",
        a.nfev,
        b.nfev,
        (ta - tb).abs()
    );
    assert!((ta - 0.386).abs() < 5e-4, "{ta}");
    // Converged: a 100-fold tighter tolerance moves it by far less than 1e-9 s.
    assert!((ta - tb).abs() < 1e-10, "{ta} vs {tb}");

    for sim in [&a, &b] {
        let names: Vec<(&str, f64, i8)> = sim.crossings.iter().map(|c| (c.name.as_str(), c.t, c.direction)).collect();
        assert_eq!(names.len(), 3, "{names:?}");
        // Both released at rest on their lower limits: crossed at t = 0, going down.
        let mut starts: Vec<&str> = names[..2].iter().map(|c| c.0).collect();
        starts.sort();
        assert_eq!(starts, ["d4_min", "d7_min"]);
        assert!(names[..2].iter().all(|c| c.1 == 0.0 && c.2 == -1), "{names:?}");
        assert_eq!(names[2].0, "loop2_dead_point");
        assert_eq!(names[2].2, -1);
        assert_eq!(sim.t_final, names[2].1);
        // It ends on the last state outside the margin: still usable.
        let cl = Arm::default().closure(&sim.q_final).unwrap();
        let margin = Arm::default().dead_point_margin();
        assert!(cl.dead_point.is_none());
        assert!(cl.sin_mu[1].abs() >= margin && cl.sin_mu[1].abs() < margin * (1.0 + 1e-8), "{}", cl.sin_mu[1]);
        assert!(Arm::default().forward_dynamics(&sim.q_final, &sim.qd_final, &paper::forces(sim.t_final)).is_ok());
        assert!(max_residual(sim) <= 1e-12, "{}", max_residual(sim));
        assert_eq!(*sim.t.last().unwrap(), sim.t_final);
    }
    eprintln!("  final q = {:?}, |f(s)| ≤ {:.1e}", b.q_final.as_slice(), max_residual(&b));

    // A first step of 0.5 s lands its trial stages past the dead point, out
    // of loop 2's assembly domain: the step shrinks instead of failing, and
    // the run ends at the same event.
    let (q0, qd0) = paper::fd_initial_state();
    let mut opts = tolerances(1e-10, 1e-12);
    opts.integrator.first_step = Some(0.5);
    let c = Arm::default().simulate(force_law, (0.0, 1.0), &q0, &qd0, &opts).unwrap();
    let (lc, tc) = stopped(&c);
    assert_eq!(lc, "loop2_dead_point");
    eprintln!("  with a first step of 0.5 s: {} rejected attempts, dead point at {tc:.12} s", c.n_rejected);
    assert!(c.n_rejected >= 2 && (tc - tb).abs() < 1e-10, "{} {tc}", c.n_rejected);
    // q̈(0) ≈ (0, −1.243, −2.123) (docs/model.md §9.2): d(t) ≈ d(0) + q̈ t²/2 early on.
    let t1 = b.t[1];
    let early = (v3(&b.q[1]) - Vector3::new(0.0, 0.1, 0.1)) * (2.0 / (t1 * t1));
    assert!((early[1] + 1.243).abs() < 2e-3 && (early[2] + 2.123).abs() < 2e-3, "{early:?} at t = {t1}");
}

#[test]
fn paper_case_obeys_the_work_energy_balance() {
    // d(T + Π)/dt = τq · q̇: the energy change equals the work of the
    // applied forces, here by Simpson's rule on 760 intervals of the dense
    // output over [0, 0.38] s (the run ends at 0.386 s).
    let n = 760;
    let h = 0.38 / n as f64;
    let sim = paper_case(1e-12, 1e-14, Some((0..=n).map(|k| k as f64 * h).collect()));
    assert_eq!(sim.t.len(), n + 1);
    let p: Vec<f64> = sim.t.iter().zip(&sim.qd).map(|(&t, qd)| paper::forces(t).dot(&v3(qd))).collect();
    let mut work = p[0] + p[n];
    for (k, pk) in p.iter().enumerate().take(n).skip(1) {
        work += if k % 2 == 1 { 4.0 } else { 2.0 } * pk;
    }
    work *= h / 3.0;
    let de = sim.energy[n].total - sim.energy[0].total;
    eprintln!("work {work:.9} J, energy change {de:.9} J, relative difference {:.1e}", ((work - de) / de).abs());
    assert!(((work - de) / de).abs() < 1e-9);
    assert!(max_residual(&sim) <= 1e-12);
}

#[test]
fn constant_forces_conserve_energy() {
    // τq constant is the gradient of −τq·q, so H = T + Π − τq·q is
    // conserved. The arm is held at q0 by its gravity forces plus a slew
    // torque while it slews at 0.5 rad/s; the centrifugal forces move the
    // strokes off their (unstable) equilibrium. All limits are terminal, so
    // `Completed` shows it stayed inside them.
    let arm = Arm::default();
    let q0 = Vector3::new(-1.0, 0.2, 0.2);
    let tau = v3(&arm.gravity(&q0).unwrap()) + Vector3::new(2.0, 0.0, 0.0);
    let law = |_t: f64, _q: &Coords, _qd: &Coords| Ok::<_, Infallible>(c3(&tau));
    let mut opts = tolerances(1e-10, 1e-12);
    // Every slew and stroke limit (the old Limit::STROKES).
    for l in ["theta1_min", "theta1_max", "d4_min", "d4_max", "d7_min", "d7_max"] {
        opts = opts.terminal(l);
    }
    let sim = arm.simulate(law, (0.0, 1.5), &q0, &Vector3::new(0.5, 0.0, 0.0), &opts).unwrap();
    assert_eq!(sim.status, SimStatus::Completed);
    assert!(sim.crossings.is_empty());
    let h: Vec<f64> = sim.energy.iter().zip(&sim.q).map(|(e, q)| e.total - tau.dot(&v3(q))).collect();
    let drift = h.iter().map(|x| (x - h[0]).abs()).fold(0.0, f64::max) / h[0].abs();
    let moved = (v3(&sim.q_final) - q0).abs();
    let kinetic = sim.energy.iter().map(|e| e.kinetic).fold(0.0, f64::max);
    eprintln!("constant τq: relative drift of T + Π − τq·q {drift:.1e} over {} steps; strokes moved by {:.3} m, {:.3} m; T up to {kinetic:.1} J", sim.n_accepted, moved[1], moved[2]);
    assert!(drift < 1e-8, "{drift}");
    // A real motion, not a standstill.
    assert!(moved[1] > 0.01 && moved[2] > 0.05 && kinetic > 5.0);
    assert!(max_residual(&sim) <= 1e-12);

    // Same law from another start, until it runs into loop 1's dead point:
    // still conserved up to the stop.
    let q0 = Vector3::new(-1.0, 0.2, 0.2);
    let sim = arm
        .simulate(law, (0.0, 5.0), &q0, &Vector3::new(0.5, 0.02, -0.02), &tolerances(1e-10, 1e-12))
        .unwrap();
    assert_eq!(stopped(&sim).0, "loop1_dead_point", "{:?}", sim.status);
    let h: Vec<f64> = sim.energy.iter().zip(&sim.q).map(|(e, q)| e.total - tau.dot(&v3(q))).collect();
    let drift = h.iter().map(|x| (x - h[0]).abs()).fold(0.0, f64::max) / h[0].abs();
    assert!(drift < 1e-8, "{drift}");
}

/// Inverse dynamics along a path, as a force law of time alone.
fn feedforward<'a>(arm: &'a Arm, path: &'a dyn Fn(f64) -> (Vector3, Vector3, Vector3)) -> impl FnMut(f64, &Coords, &Coords) -> Result<Coords, Error> + 'a {
    move |t, _q, _qd| {
        let (q, qd, qdd) = path(t);
        arm.inverse_dynamics(&q, &qd, &qdd)
    }
}

#[test]
fn inverse_then_forward_dynamics_reproduces_the_path() {
    let arm = Arm::default();
    let t_eval: Vec<f64> = (0..=1000).map(|k| k as f64 * 0.01).collect();
    let run = |path: &dyn Fn(f64) -> (Vector3, Vector3, Vector3), t1: f64, rtol: f64| {
        let (q0, qd0, _) = path(0.0);
        let ts: Vec<f64> = t_eval.iter().copied().filter(|&t| t <= t1).collect();
        let sim = arm.simulate(feedforward(&arm, path), (0.0, t1), &q0, &qd0, &tolerances(rtol, rtol * 1e-2).t_eval(ts)).unwrap();
        assert_eq!(sim.status, SimStatus::Completed);
        assert!(max_residual(&sim) <= 1e-12);
        let err = sim.t.iter().zip(&sim.q).map(|(&t, q)| q.max_abs_diff(&path(t).0)).fold(0.0, f64::max);
        (err, sim)
    };
    // The paper's forward-kinematics path over [0, 10] s. It starts on the
    // lower stroke limits moving up (into the range): no crossing.
    let (err, sim) = run(&paper::fk_inputs, 10.0, 1e-10);
    eprintln!("round trip on the paper's path: max |q − q_path| = {err:.1e} over [0, 10] s (nfev {})", sim.nfev);
    assert!(sim.crossings.is_empty(), "{:?}", sim.crossings);
    // The open-loop motion is unstable (below): over 10 s a rounding error
    // grows by ~1e20, and the 10-s result only measures how the step sizes
    // happen to fall. On this linear path the local error estimates are
    // rounding noise (~1e-17), so the integrator takes steps of seconds,
    // chosen by that noise: the one-crate arm of 796253e met 1.8e-10 at
    // rtol 1e-10 (56 evaluations) but 5e-6 at rtol 1e-9 and 1e-3 at rtol
    // 1e-11; the general core, whose forces differ from it by an ulp,
    // meets 1.6e-8 at rtol 1e-10 (86 evaluations). So the round trip is
    // checked, to the same 1e-8, over [0, 4] s, where it is well posed: there
    // both cores stay below 1e-11 for every rtol from 1e-9 to 1e-12.
    let (err, sim) = run(&paper::fk_inputs, 4.0, 1e-10);
    eprintln!("round trip on the paper's path: max |q − q_path| = {err:.1e} over [0, 4] s (nfev {})", sim.nfev);
    assert!(err < 1e-8, "{err}");
    // That path is linear in t (q̈ = 0), which the method follows almost
    // exactly; a path with accelerations in every coordinate tests more. The
    // open-loop motion is unstable (an error grows ~100-fold per second),
    // so over 2 s.
    let wavy = |t: f64| {
        let (s1, c1) = t.sin_cos();
        let (s2, c2) = (2.0 * t).sin_cos();
        let (s3, c3) = (3.0 * t).sin_cos();
        (
            Vector3::new(0.5 * s1, 0.2 + 0.05 * s2, 0.2 + 0.05 * c3),
            Vector3::new(0.5 * c1, 0.1 * c2, -0.15 * s3),
            Vector3::new(-0.5 * s1, -0.2 * s2, -0.45 * c3),
        )
    };
    let (err, sim) = run(&wavy, 2.0, 1e-10);
    eprintln!("round trip on a wavy path: max |q − q_path| = {err:.1e} over [0, 2] s (nfev {})", sim.nfev);
    assert!(err < 1e-8, "{err}");
}

#[test]
fn slew_limit_crossed_out_and_back() {
    // Slewing at 1 rad/s from θ1 = 2.5 towards θ1_max = 5π/6 ≈ 2.618 while
    // a constant braking torque turns it round: it leaves the slew range
    // (+1) and re-enters it (−1). Both crossings are recorded; the run goes
    // on (recorded only, the default).
    let arm = Arm::default();
    let q0 = Vector3::new(2.5, 0.2, 0.2);
    let inertia = 2.0 * arm.energy(&q0, &Vector3::new(1.0, 0.0, 0.0)).unwrap().kinetic;
    let tau = c3(&(v3(&arm.gravity(&q0).unwrap()) + Vector3::new(-inertia / 0.4, 0.0, 0.0)));
    let law = |_t: f64, _q: &Coords, _qd: &Coords| Ok::<_, Infallible>(tau);
    let qd0 = Vector3::new(1.0, 0.0, 0.0);
    let sim = arm.simulate(law, (0.0, 1.0), &q0, &qd0, &defaults()).unwrap();
    assert_eq!(sim.status, SimStatus::Completed);
    let c: Vec<_> = sim.crossings_of("theta1_max").collect();
    assert!(c.iter().all(|x| x.limit == 1));
    assert_eq!(c.len(), 2, "{:?}", sim.crossings);
    assert_eq!((c[0].direction, c[1].direction), (1, -1));
    for x in &c {
        assert!((x.q[0] - 5.0 * PI / 6.0).abs() < 1e-12, "{}", x.q[0]);
    }
    eprintln!("theta1_max crossed at {:.6} s (+1) and {:.6} s (-1)", c[0].t, c[1].t);
    assert!(0.1 < c[0].t && c[0].t < c[1].t && c[1].t < 1.0);

    // Made terminal, the first crossing ends the run there.
    let sim = arm
        .simulate(law, (0.0, 1.0), &q0, &qd0, &defaults().terminal("theta1_max"))
        .unwrap();
    assert_eq!(sim.status, SimStatus::Stopped { limit: 1, name: "theta1_max".into(), t: c[0].t });
    assert!(sim.q_final[0] <= 5.0 * PI / 6.0, "ends inside the closed limit");
}

#[test]
fn terminal_limit_at_the_start() {
    // The paper case with d4_min terminal: it ends at t = 0.
    let (q0, qd0) = paper::fd_initial_state();
    let sim = Arm::default().simulate(force_law, (0.0, 1.0), &q0, &qd0, &defaults().terminal("d4_min")).unwrap();
    assert_eq!(sim.status, SimStatus::Stopped { limit: 2, name: "d4_min".into(), t: 0.0 });
    assert_eq!(sim.t, [0.0]);
    assert_eq!(sim.q_final.as_slice(), q0.as_slice());
}

#[test]
fn output_at_requested_times() {
    let ts: Vec<f64> = vec![0.0, 0.05, 0.1, 0.2, 0.3, 0.5, 0.9];
    let sim = paper_case(1e-10, 1e-12, Some(ts.clone()));
    // Up to the dead point at 0.386 s, then nothing more.
    assert_eq!(sim.t, ts[..5]);
    assert_eq!(sim.energy.len(), 5);
    // The dense output agrees with runs that end (on a step) at those times.
    let (q0, qd0) = paper::fd_initial_state();
    for (&t, q) in sim.t.iter().zip(&sim.q).skip(1) {
        let end = Arm::default().simulate(force_law, (0.0, t), &q0, &qd0, &tolerances(1e-12, 1e-14)).unwrap();
        assert_eq!((end.status, end.t_final), (SimStatus::Completed, t));
        assert!(q.max_abs_diff(&end.q_final) < 1e-9, "t = {t}: {:e}", q.max_abs_diff(&end.q_final));
    }
}

#[test]
fn failing_force_laws_end_with_a_named_status() {
    let arm = Arm::default();
    let (q0, qd0) = paper::fd_initial_state();
    let opts = tolerances(1e-10, 1e-12);
    // NaN from t = 0.2 s on.
    let nan_law = |t: f64, _q: &Coords, _qd: &Coords| Ok::<_, Infallible>(c3(&if t < 0.2 { paper::forces(t) } else { Vector3::new(0.0, f64::NAN, 0.0) }));
    let sim = arm.simulate(nan_law, (0.0, 1.0), &q0, &qd0, &opts).unwrap();
    let SimStatus::NonFiniteForce { t, index: 1, value } = sim.status else { panic!("{:?}", sim.status) };
    assert!(value.is_nan() && t >= 0.2 && sim.t_final < 0.2 && sim.t_final > 0.1, "{t} {}", sim.t_final);
    assert!(!sim.status.is_success());
    assert!(sim.q.iter().chain(&sim.qd).all(|v| v.iter().all(|x| x.is_finite())));
    assert!(sim.status.to_string().contains("tau_q[1] = NaN"), "{}", sim.status);
    // The solution so far is the good law's, step for step.
    let good = arm.simulate(force_law, (0.0, 1.0), &q0, &qd0, &opts).unwrap();
    assert_eq!(sim.t[..], good.t[..sim.t.len()]);
    assert_eq!(sim.q[..], good.q[..sim.q.len()]);

    // NaN at once: the initial point only.
    let sim = arm.simulate(|_t, _q: &Coords, _qd: &Coords| Ok::<_, Infallible>(Coords::from([f64::INFINITY; 3])), (0.0, 1.0), &q0, &qd0, &opts).unwrap();
    assert!(matches!(sim.status, SimStatus::NonFiniteForce { t: 0.0, index: 0, .. }));
    assert_eq!(sim.t, [0.0]);

    // A force law's own error comes back unchanged.
    #[derive(Debug, Clone, PartialEq)]
    struct SensorLost(f64);
    let sim = arm
        .simulate(|t, _q: &Coords, _qd: &Coords| if t > 0.1 { Err(SensorLost(t)) } else { Ok(c3(&paper::forces(t))) }, (0.0, 1.0), &q0, &qd0, &opts)
        .unwrap();
    let SimStatus::ForceLawFailed { t, error: SensorLost(te) } = sim.status else { panic!("{:?}", sim.status) };
    assert_eq!(t, te);
    assert!(sim.t_final <= 0.1);

    // A step budget that runs out.
    let tight = SimOptions { integrator: hydroarm::integrate::Options { max_steps: 5, ..opts.integrator }, ..opts.clone() };
    let sim = arm.simulate(force_law, (0.0, 1.0), &q0, &qd0, &tight).unwrap();
    assert!(matches!(sim.status, SimStatus::MaxStepsExceeded { max_steps: 5, .. }));
    assert_eq!(sim.t.len(), 6);

    // A tolerance that cannot be met. From t = 0 the automatic step floor
    // (10 ulp of t, as scipy and Hairer) is no floor at all, and steps of
    // ~1e-280 s, whose error rounds to nothing, pass the test: the step
    // budget catches the crawl.
    let impossible = hydroarm::integrate::Options { rtol: 0.0, atol: hydroarm::integrate::Atol::Scalar(1e-300), max_steps: 2000, ..opts.integrator };
    let sim = arm.simulate(force_law, (0.0, 1.0), &q0, &qd0, &SimOptions { integrator: impossible, ..opts.clone() }).unwrap();
    assert!(matches!(sim.status, SimStatus::MaxStepsExceeded { max_steps: 2000, t } if t < 1e-200), "{:?}", sim.status);
    // Away from t = 0 the floor is 10 ulp of t, and it underflows.
    let sim = arm.simulate(force_law, (1.0, 2.0), &q0, &qd0, &SimOptions { integrator: impossible, ..opts.clone() }).unwrap();
    assert!(matches!(sim.status, SimStatus::StepUnderflow { t: 1.0, .. }), "{:?}", sim.status);
    // A minimum step too large for the approach to the dead point.
    let coarse = hydroarm::integrate::Options { min_step: 1e-3, ..opts.integrator };
    let sim = arm.simulate(force_law, (0.0, 1.0), &q0, &qd0, &SimOptions { integrator: coarse, ..opts }).unwrap();
    assert!(matches!(sim.status, SimStatus::StepUnderflow { .. }), "{:?}", sim.status);
    eprintln!("min_step 1e-3: {} at t = {:.4} s", sim.status, sim.t_final);
}

#[test]
fn invalid_starts_and_options_are_errors() {
    let arm = Arm::default();
    let z = Vector3::zeros();
    let run = |q0: Vector3, qd0: Vector3, opts: &SimOptions| arm.simulate(force_law, (0.0, 1.0), &q0, &qd0, opts).map(|_| ());
    let d = defaults();
    // Loop 1 closes only up to d4 = 0.3 (its dead point).
    assert!(matches!(run(Vector3::new(0.0, 0.35, 0.1), z, &d), Err(Error::OutOfAssembly { lp, .. }) if lp.number == 1));
    // At d7 = 1e-5, |sin μ2| < 0.01: inside loop 2's dead-point margin.
    assert!(matches!(run(Vector3::new(0.0, 0.1, 1e-5), z, &d), Err(Error::DeadPoint { lp, .. }) if lp.number == 2));
    assert!(matches!(run(Vector3::new(0.0, 0.1, 0.1), Vector3::new(f64::NAN, 0.0, 0.0), &d), Err(Error::NonFinite { name: "qd0", .. })));
    let bad = tolerances(-1.0, 1e-9);
    assert!(matches!(run(Vector3::new(0.0, 0.1, 0.1), z, &bad), Err(Error::InvalidOption { name: "rtol", .. })));
    let bad = defaults().t_eval(vec![0.5, 2.0]);
    assert!(matches!(run(Vector3::new(0.0, 0.1, 0.1), z, &bad), Err(Error::InvalidOption { name: "t_eval", .. })));
    assert!(matches!(
        arm.simulate(force_law, (0.0, f64::NAN), &Vector3::new(0.0, 0.1, 0.1), &z, &d),
        Err(Error::NonFinite { name: "t_span", .. })
    ));
}

#[test]
fn computed_torque_at_1_khz_converges_onto_the_path() {
    // The loop of examples/computed_torque.rs over 1 s: inverse-dynamics
    // feedforward with PD feedback (ωn = 20 rad/s, critically damped),
    // zero-order hold at 1 kHz, the plant integrated by the stepper between
    // ticks. From 5 cm / 0.05 rad off the path, the error ~ e0 (1 + ωn t)
    // e^(−ωn t) falls below 1e-6 within 1 s.
    use hydroarm::integrate::{Dopri5, Options};
    use hydroarm::simulate::{split, state, State};
    let arm = Arm::default();
    let n = arm.n();
    let (dt, wn) = (1e-3, 20.0);
    let (q_path0, _, _) = paper::fk_inputs(0.0);
    // The state vector has room for any arm; only its first 2n entries are
    // the paper's (q, q̇), and only they enter the error norm.
    let opts = Options { state_len: Some(2 * n), ..Options::with_tolerances(1e-10, 1e-12) };
    let mut plant = Dopri5::new(0.0, state((q_path0 + Vector3::new(0.05, 0.02, 0.03)).as_slice(), &[0.0; 3]), dt, &opts).unwrap();
    let mut err = Vec::new();
    for k in 0..1000 {
        let t = k as f64 * dt;
        let (q, qd) = split(plant.y(), n);
        let (q, qd) = (v3(&q), v3(&qd));
        let (q_d, qd_d, qdd_d) = paper::fk_inputs(t);
        let (e, ed) = (q_d - q, qd_d - qd);
        err.push(e.amax());
        let tau = arm.inverse_dynamics(&q, &qd, &(qdd_d + e * (wn * wn) + ed * (2.0 * wn))).unwrap();
        let y = *plant.y();
        plant.restart(t, y, (k + 1) as f64 * dt).unwrap();
        let mut rhs = |_t: f64, y: &State| {
            let (q, qd) = split(y, n);
            arm.forward_dynamics(&q, &qd, &tau).map(|qdd| state(&qd, &qdd))
        };
        while !plant.is_finished() {
            plant.step(&mut rhs).unwrap();
        }
    }
    let final_err = split(plant.y(), n).0.max_abs_diff(&paper::fk_inputs(1.0).0);
    // The continuous-time law at t = 0.5 s for the largest offset, 0.05 rad:
    // 2.5e-5; the 1 ms hold changes it by ~10 %.
    let predicted = 0.05 * (1.0 + wn * 0.5) * (-wn * 0.5f64).exp();
    eprintln!("computed torque: error {:.2e} at 0.5 s (continuous-time law {predicted:.2e}), {final_err:.2e} at 1 s", err[500]);
    assert!((err[500] / predicted - 1.0).abs() < 0.2, "{} vs {predicted}", err[500]);
    assert!(final_err < 1e-6, "{final_err}");
}

/// Simulations of every preset and random arm of the class
/// ([`crate::arms`]).
mod general {
    //! The power balance along simulated motions: under constant actuator
    //! forces τ, d/dt (T + Π) = τ·q̇, so H(t) = T + Π − τ·(q(t) − q(0)) is
    //! conserved. The simulation integrates the real-time forward dynamics;
    //! T and Π come from `energy`, an independent sum over the bodies.

    use crate::arms::{all_cases, full, random_q_inside, random_qd, random_tau, Rng, Worst};
    use hydroarm::simulate::{SimOptions, SimStatus};
    use hydroarm::Coords;

    /// |H(t) − H(0)| relative to the energy exchanged (the largest of T, |ΔΠ|
    /// and |τ·Δq| along the run), at rtol 1e-10, atol 1e-12: at most 1e-6.
    #[test]
    fn power_balance_under_constant_forces() {
        let (runs_preset, runs_random) = (10, if full() { 5 } else { 1 });
        let mut w = Worst::new("power balance |ΔH| / energy exchanged (rtol 1e-10)", 1e-6);
        let mut wr = Worst::new("simulation: loop-closure residual (m)", 1e-11);
        let (mut completed, mut stopped, mut points) = (0, 0, 0);
        for (ci, c) in all_cases().iter().enumerate() {
            let mut rng = Rng::new(5000 + ci as u64);
            let runs = if c.preset { runs_preset } else { runs_random };
            for _ in 0..runs {
                let q0 = random_q_inside(&c.arm, &mut rng, 0.1, 0.2).unwrap();
                let qd0 = random_qd(&c.arm, &mut rng, 0.2);
                let tau: Coords = random_tau(&c.arm, &q0, &mut rng);
                // Every slew and stroke limit ends the run: past them the
                // motion is not the machine's (a barrel pin off the parent link
                // can even let the pin-to-pin length fall to zero).
                let mut opts = SimOptions::with_tolerances(1e-10, 1e-12);
                let dead = c.arm.loop_names().len();
                let names = c.arm.limit_names();
                opts.terminal = names[..names.len() - dead].to_vec();
                let sim = c
                    .arm
                    .simulate(|_, _, _| Ok::<_, core::convert::Infallible>(tau), (0.0, 0.3), &q0, &qd0, &opts)
                    .unwrap_or_else(|e| panic!("{}: {e}", c.name));
                match &sim.status {
                    SimStatus::Completed => completed += 1,
                    SimStatus::Stopped { name, .. } => {
                        assert!(c.arm.limit_names().contains(name), "{}: stopped at {name}", c.name);
                        stopped += 1
                    }
                    other => panic!("{}: the run from q0 = {q0:?}, qd0 = {qd0:?} under {tau:?} ended with {other}", c.name),
                }
                assert!(sim.t.len() >= 2, "{}: only {} output points", c.name, sim.t.len());
                let h = |i: usize| sim.energy[i].total - tau.iter().zip(sim.q[i].iter().zip(q0.iter())).map(|(t, (q, q0))| t * (q - q0)).sum::<f64>();
                let h0 = h(0);
                let mut scale = 1e-9f64;
                for i in 0..sim.t.len() {
                    let work: f64 = tau.iter().zip(sim.q[i].iter().zip(q0.iter())).map(|(t, (q, q0))| t * (q - q0)).sum();
                    scale = scale.max(sim.energy[i].kinetic).max((sim.energy[i].potential - sim.energy[0].potential).abs()).max(work.abs());
                }
                let drift = (0..sim.t.len()).map(|i| (h(i) - h0).abs()).fold(0.0, f64::max);
                w.add(drift / scale, || format!("{} q0 = {q0:?} qd0 = {qd0:?} tau = {tau:?}", c.name));
                wr.add(sim.residual.iter().copied().fold(0.0, f64::max), || format!("{} q0 = {q0:?}", c.name));
                points += sim.t.len();
            }
        }
        println!("[general] simulations: {completed} completed, {stopped} stopped at a limit, {points} output points");
        w.finish();
        wr.finish();
    }
}
