//! Property tests of the simulation and the integrator (see properties.rs
//! for the conventions: PROPTEST_CASES, shrinking, pinned bugs).
//!
//! Valid side: a run from a random state under random constant forces obeys
//! the work–energy balance E(t) − E(0) = τq·(q(t) − q(0)), keeps the loops
//! closed, records crossings on their limits and stops on the dead-point
//! margin. Fault side: force laws that return NaN, ±inf or an error at a
//! random time, tolerances that cannot be met, step floors, tiny step
//! budgets, nasty options, spans and starts: always `Err` for bad input or a
//! named status with the finite solution up to there; never a panic or a
//! hang (every run here is bounded by its step budget).
use crate::common::{c3, v3};
use crate::properties::{mostly, nasty, vec3, Finite};
use hydroarm::integrate::{solve_ivp, Atol, Options, Status};
use hydroarm::nalgebra::SVector;
use hydroarm::simulate::{SimOptions, SimStatus, Simulation};
use hydroarm::{Arm, Coords, Error, Vector3};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use std::convert::Infallible;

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


fn config() -> proptest::test_runner::Config {
    let mut c = crate::properties::config();
    // A simulation is a few hundred model evaluations: fewer cases.
    if std::env::var_os("PROPTEST_CASES").is_none() {
        c.cases = 32;
    }
    c
}

/// Every number a simulation hands out is finite, the output times run
/// from t0 in the direction of integration and end at t_final, and the
/// loops stay closed.
fn well_formed<E: std::fmt::Debug>(sim: &Simulation<E>, t_span: (f64, f64), every_step: bool) -> Result<(), TestCaseError> {
    let dir = if t_span.1 >= t_span.0 { 1.0 } else { -1.0 };
    prop_assert!(sim.t.iter().all(|t| t.is_finite()));
    prop_assert!(sim.q.iter().chain(&sim.qd).all(|v| v.finite()), "non-finite q or q̇ in the output");
    prop_assert!(sim.energy.iter().all(|e| e.finite()));
    prop_assert!(sim.residual.iter().all(|r| r.is_finite() && *r <= 1e-11), "loop residual {:?}", sim.residual.iter().copied().fold(0.0, f64::max));
    prop_assert!(sim.t_final.is_finite() && sim.q_final.finite() && sim.qd_final.finite(), "final state not finite");
    prop_assert!(sim.crossings.iter().all(|c| c.t.is_finite() && c.q.finite() && c.qd.finite()));
    prop_assert_eq!(sim.t.len(), sim.q.len());
    prop_assert_eq!(sim.t.len(), sim.energy.len());
    for w in sim.t.windows(2) {
        prop_assert!(dir * (w[1] - w[0]) >= 0.0, "output times out of order: {w:?}");
    }
    for c in sim.crossings.windows(2) {
        prop_assert!(dir * (c[1].t - c[0].t) >= 0.0, "crossings out of order");
    }
    prop_assert!(dir * (sim.t_final - t_span.0) >= 0.0 && dir * (t_span.1 - sim.t_final) >= 0.0, "t_final {} outside {t_span:?}", sim.t_final);
    if every_step {
        // Output at every step: from t0 to t_final.
        prop_assert_eq!(sim.t.first().copied(), Some(t_span.0));
        prop_assert_eq!(sim.t.last().copied(), Some(sim.t_final));
    }
    if let SimStatus::Completed = sim.status {
        prop_assert_eq!(sim.t_final, t_span.1);
    }
    Ok(())
}

fn run<T>(what: &str, f: impl FnOnce() -> T) -> Result<T, TestCaseError> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).map_err(|_| TestCaseError::fail(format!("{what} panicked")))
}

/// A random arm and a start state (q0 inside the limits and away from dead
/// points), with a moderate start velocity.
fn start() -> impl Strategy<Value = (Arm, Vector3, Vector3)> {
    (crate::properties::arm_and_state(), -1.0f64..1.0, -0.1f64..0.1, -0.1f64..0.1)
        .prop_map(|((arm, q), a, b, c)| (arm, q, Vector3::new(a, b, c)))
}

proptest! {
    #![proptest_config(config())]

    /// Constant forces: the run is well formed and obeys the work–energy
    /// balance E(t) − E(0) = τq·(q(t) − q(0)) at every output point;
    /// crossings lie on their limits; a dead-point stop is on the margin.
    #[test]
    fn constant_force_runs_balance_work_and_energy(
        (arm, q0, qd0) in start(),
        tau in vec3(-1500.0f64..1500.0),
        t1 in 0.01f64..0.6,
    ) {
        let tau = tau + v3(&arm.gravity(&q0).unwrap()); // roughly hold the arm up
        let opts = tolerances(1e-9, 1e-11);
        let sim = run("simulate", || arm.simulate(|_t, _q: &Coords, _qd: &Coords| Ok::<_, Infallible>(c3(&tau)), (0.0, t1), &q0, &qd0, &opts))?.unwrap();
        well_formed(&sim, (0.0, t1), true)?;
        prop_assert!(sim.status.is_success(), "{}", sim.status);
        let e0 = sim.energy[0].total;
        let scale = sim.energy.iter().map(|e| e.kinetic.abs() + e.potential.abs()).fold(1.0, f64::max);
        for (k, (q, e)) in sim.q.iter().zip(&sim.energy).enumerate() {
            let work = tau.dot(&(v3(q) - q0));
            let gap = (e.total - e0 - work).abs();
            prop_assert!(gap <= 1e-6 * scale, "point {k} at t = {}: E − E0 = {}, work = {work}", sim.t[k], e.total - e0);
        }
        let p = hydroarm::paper::Params::of(&arm).unwrap();
        // Limits 0..6 are theta1_min, theta1_max, d4_min, d4_max, d7_min,
        // d7_max (coordinate limit / 2, lower then upper); 6 and 7 the dead
        // points of loops 1 and 2.
        let names = arm.limit_names();
        prop_assert_eq!(names, ["theta1_min", "theta1_max", "d4_min", "d4_max", "d7_min", "d7_max", "loop1_dead_point", "loop2_dead_point"]);
        let value = |l: usize| match l {
            0 => p.theta1_min,
            1 => p.theta1_max,
            2 => p.d4_min,
            3 => p.d4_max,
            4 => p.d7_min,
            5 => p.d7_max,
            _ => f64::NAN,
        };
        for c in &sim.crossings {
            prop_assert_eq!(&names[c.limit], &c.name);
            let i = c.limit / 2;
            if i < 3 {
                let rate = c.qd[i].abs().max(1e-3);
                prop_assert!((c.q[i] - value(c.limit)).abs() <= 1e-9 + 1e-9 * rate, "{} crossed at {} = {}", c.name, i, c.q[i]);
                prop_assert!(c.direction == 1 || c.direction == -1);
            }
        }
        if let SimStatus::Stopped { limit, name, t } = &sim.status {
            prop_assert!(name.ends_with("_dead_point"), "no terminal stroke limits were set: {name}");
            prop_assert_eq!(*t, sim.t_final);
            let cl = arm.closure(&sim.q_final).unwrap();
            let i = limit - 6;
            let m = p.dead_point_margin;
            prop_assert!(cl.sin_mu[i].abs() >= m && cl.sin_mu[i].abs() <= m * (1.0 + 1e-6), "stopped at |sin μ| = {}", cl.sin_mu[i].abs());
        }
    }

    /// A force law that fails at a random time (NaN, ±inf or an error):
    /// the run ends there with the status that names the failure, and the
    /// solution up to there is well formed.
    #[test]
    fn failing_force_laws_end_with_a_named_status(
        (arm, q0, qd0) in start(),
        t_fail in 0.0f64..0.2,
        how in 0usize..4,
        index in 0usize..3,
    ) {
        let hold = arm.gravity(&q0).unwrap();
        let law = |t: f64, _q: &Coords, _qd: &Coords| -> Result<Coords, String> {
            if t < t_fail {
                return Ok(hold);
            }
            let mut v = hold;
            match how {
                0 => v[index] = f64::NAN,
                1 => v[index] = f64::INFINITY,
                2 => v[index] = f64::NEG_INFINITY,
                _ => return Err(format!("sensor lost at {t}")),
            }
            Ok(v)
        };
        let t_span = (0.0, 0.3);
        let sim = run("simulate", || arm.simulate(law, t_span, &q0, &qd0, &defaults()))?.unwrap();
        well_formed(&sim, t_span, true)?;
        match &sim.status {
            SimStatus::NonFiniteForce { t, index: i, value } => {
                prop_assert!(how < 3 && *i == index && !value.is_finite() && *t >= t_fail);
            }
            SimStatus::ForceLawFailed { t, error } => prop_assert!(how == 3 && *t >= t_fail && error.contains("sensor lost")),
            // The run may end at a dead point before the failure.
            SimStatus::Stopped { name, t, .. } => prop_assert!(name.ends_with("_dead_point") && *t <= t_fail + 1e-9, "{}", sim.status),
            other => prop_assert!(false, "unexpected status {other}"),
        }
        prop_assert!(sim.t_final <= t_fail + 1e-9 || !sim.status.is_success(), "ran on to {} past the failure at {t_fail}", sim.t_final);
    }

    /// Tolerances that cannot be met, step floors above the needed step and
    /// tiny step budgets end the run with StepUnderflow or MaxStepsExceeded
    /// (or reach the end), within the budget.
    #[test]
    fn unmeetable_tolerances_and_budgets_end_with_a_named_status(
        (arm, q0, qd0) in start(),
        rtol in prop_oneof![Just(0.0), 1e-16f64..1e-13],
        atol in prop_oneof![Just(1e-300), 1e-30f64..1e-20],
        min_step in prop_oneof![Just(0.0), 1e-6f64..1e-2],
        max_steps in 1usize..300,
    ) {
        let mut opts = tolerances(rtol, atol);
        opts.integrator.min_step = min_step;
        opts.integrator.max_steps = max_steps;
        let t_span = (0.0, 0.2);
        let sim = run("simulate", || arm.simulate(hydroarm::paper::force_law, t_span, &q0, &qd0, &opts))?.unwrap();
        well_formed(&sim, t_span, true)?;
        prop_assert!(sim.n_accepted <= max_steps, "{} accepted steps > budget {max_steps}", sim.n_accepted);
        match &sim.status {
            SimStatus::StepUnderflow { t, h } => prop_assert!(t.is_finite() && h.is_finite()),
            SimStatus::MaxStepsExceeded { max_steps: m, .. } => prop_assert_eq!(*m, max_steps),
            SimStatus::Completed | SimStatus::Stopped { .. } => {}
            other => prop_assert!(false, "unexpected status {other}"),
        }
    }

    /// Nasty spans, starts, options and output times: `Err` (naming the bad
    /// input) or a well-formed run; never a panic.
    #[test]
    fn nasty_simulation_inputs_are_refused_or_run(
        (arm, q0, qd0) in start(),
        t0 in mostly(-1.0, 1.0),
        len in mostly(-0.2, 0.2),
        dq in vec3(mostly(-0.01, 0.01)),
        qd_bad in vec3(mostly(-1.0, 1.0)),
        rtol in mostly(1e-10, 1e-3),
        atol in mostly(1e-12, 1e-6),
        first_step in prop::option::of(mostly(1e-6, 1e-2)),
        max_step in mostly(1e-3, 1.0),
        event_tol in mostly(1e-14, 1e-9),
        t_eval in prop::option::of(prop::collection::vec(mostly(-1.0, 1.0), 0..6)),
        terminal in any::<[bool; 6]>(),
    ) {
        let t_span = (t0, t0 + len);
        let q = q0 + dq;
        let qd = qd0 + qd_bad * 0.1;
        let mut opts = tolerances(rtol, atol);
        opts.integrator.first_step = first_step;
        opts.integrator.max_step = max_step;
        opts.integrator.event_tol = event_tol;
        opts.integrator.max_steps = 400;
        // The slew and stroke limits (the old `terminal_limits` flags).
        opts.terminal = arm.limit_names()[..6].iter().zip(terminal).filter(|(_, on)| *on).map(|(n, _)| n.clone()).collect();
        let every_step = t_eval.is_none();
        opts.t_eval = t_eval;
        let r = run("simulate", || arm.simulate(hydroarm::paper::force_law, t_span, &q, &qd, &opts))?;
        match r {
            Ok(sim) => {
                if t_span.0.is_finite() && t_span.1.is_finite() {
                    well_formed(&sim, t_span, every_step)?;
                }
                prop_assert!(sim.n_accepted <= 400);
            }
            Err(e) => prop_assert!(matches!(e, Error::NonFinite { .. } | Error::InvalidOption { .. } | Error::OutOfAssembly { .. } | Error::DeadPoint { .. } | Error::NonFiniteResult { .. }), "{e}"),
        }
    }

    /// The bare integrator with a right-hand side that misbehaves: NaN or
    /// huge derivatives, errors, and nasty options. Err for bad options, a
    /// named status otherwise, finite output, the budget respected.
    #[test]
    fn integrator_survives_a_misbehaving_rhs(
        y0 in prop::array::uniform3(mostly(-10.0, 10.0)),
        k in mostly(-50.0, 50.0),
        fail_at in mostly(0.0, 2.0),
        how in 0usize..5,
        rtol in mostly(1e-12, 1e-2),
        atol in prop_oneof![3 => 1e-14f64..1e-4, 1 => nasty()],
        t1 in mostly(-3.0, 3.0),
        fixed in prop::option::of(mostly(1e-4, 0.5)),
    ) {
        let y0 = SVector::<f64, 3>::from(y0);
        let rhs = |t: f64, y: &SVector<f64, 3>| -> Result<SVector<f64, 3>, &'static str> {
            if t.abs() >= fail_at.abs() {
                match how {
                    0 => return Ok(SVector::repeat(f64::NAN)),
                    1 => return Ok(SVector::repeat(f64::MAX)),
                    2 => return Err("rhs failed"),
                    3 => return Ok(y * 1e200),
                    _ => {}
                }
            }
            Ok(SVector::<f64, 3>::new(y[1], -k * y[0], -y[2] * k.abs().min(1e3)))
        };
        let mut opts = Options::<3>::with_tolerances(rtol, 1e-8);
        opts.atol = Atol::Scalar(atol);
        opts.max_steps = 2000;
        opts.fixed_step = fixed;
        let r = run("solve_ivp", || solve_ivp(rhs, (0.0, t1), y0, &opts))?;
        match r {
            Ok(sol) => {
                prop_assert!(sol.t.iter().all(|t| t.is_finite()));
                prop_assert!(sol.y.iter().all(|y| y.iter().all(|x| x.is_finite())), "non-finite y in the output, status {:?}", sol.status);
                prop_assert!(sol.y_final.iter().all(|x| x.is_finite()) && sol.t_final.is_finite());
                prop_assert!(sol.n_accepted <= 2000);
                if sol.status == Status::Completed {
                    prop_assert_eq!(sol.t_final, t1);
                }
            }
            Err(e) => prop_assert!(matches!(e, Error::InvalidOption { .. } | Error::NonFinite { .. }), "{e}"),
        }
    }
}
