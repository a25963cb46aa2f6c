//! RK45's stiffness test (Hairer's, `Options::stiffness_test`) and the
//! `auto` method that switches to RODAS where it fires: a stiff problem
//! ends in a bounded number of steps with a status that names RODAS, auto
//! solves it, and a problem that is not stiff is stepped exactly as before.

use core::convert::Infallible;
use hydroarm::integrate::{Ivp, Method, Options, Status};
use hydroarm::nalgebra::Vector2;
use hydroarm::simulate::SimStatus;
use hydroarm::{Arm, Command, Coords, Error, ValveSimOptions};

/// y₁' = −y₁, y₂' = −λ (y₂ − cos y₁), λ = 10⁶: RK45's steps are held at
/// h ≈ 3.3/λ by stability once the transient is over.
fn stiff(t_end: f64, method: Method) -> hydroarm::integrate::Solution<2, Infallible> {
    let lam = 1e6;
    let rhs = |_t: f64, y: &Vector2<f64>| Ok::<_, Infallible>(Vector2::new(-y[0], -lam * (y[1] - y[0].cos())));
    let opts = Options { method, ..Options::with_tolerances(1e-8, 1e-10) };
    Ivp::new(rhs, (0.0, t_end), Vector2::new(1.0, 1.0)).options(opts).solve().unwrap()
}

#[test]
fn rk45_stops_on_a_stiff_problem_and_auto_switches_to_rodas() {
    let rk = stiff(2.0, Method::Rk45);
    let Status::Stiff { t, h_lambda } = rk.status else { panic!("{}", rk.message()) };
    assert!(h_lambda > 3.25 && t < 2.0 && t == rk.t_final, "t = {t}, hλ = {h_lambda}");
    // Tested at the 1000th accepted step, then every step: declared at the
    // 15th estimate in a row, not after the ~6·10⁵ steps to the end.
    assert!((1014..1100).contains(&rk.n_accepted), "{} steps", rk.n_accepted);
    assert!(rk.message().contains("method RODAS"), "{}", rk.message());
    assert_eq!(rk.status.name(), "stiff");
    assert!(!rk.success());

    let auto = stiff(2.0, Method::Auto);
    assert_eq!(auto.status, Status::Completed, "{}", auto.message());
    assert_eq!(auto.switched_at, Some(t));
    assert!((auto.y_final[0] - (-2f64).exp()).abs() < 1e-7, "{}", auto.y_final[0]);
    assert!((auto.y_final[1] - (-2f64).exp().cos()).abs() < 1e-5);
    assert!(auto.n_accepted < rk.n_accepted + 200, "{} steps", auto.n_accepted);
    // Up to the switch, auto's steps are RK45's, bit for bit.
    let before = rk.t.len();
    assert_eq!(auto.t[..before], rk.t[..]);
    assert_eq!(auto.y[..before], rk.y[..]);
    assert!(auto.t[before] > t);
    // RK45 without the test on the same problem takes its ~6·10⁵ steps
    // (not run here: seconds unoptimised); RODAS alone a few dozen.
    assert!(stiff(2.0, Method::Rodas4).n_accepted < 200);
}

/// A problem that is not stiff (an oscillator over 1000 s, ~10⁴ steps, so
/// tested ten times): the test never fires, the steps are those without
/// it, and auto takes the same steps.
#[test]
fn the_test_changes_nothing_where_the_problem_is_not_stiff() {
    let rhs = |_t: f64, y: &Vector2<f64>| Ok::<_, Infallible>(Vector2::new(y[1], -y[0]));
    let run = |method, test| {
        let opts = Options { method, stiffness_test: test, ..Options::with_tolerances(1e-9, 1e-11) };
        Ivp::new(rhs, (0.0, 1000.0), Vector2::new(1.0, 0.0)).options(opts).solve().unwrap()
    };
    let tested = run(Method::Rk45, Some(1000));
    assert_eq!(tested.status, Status::Completed);
    assert!(tested.n_accepted > 5000, "{} steps", tested.n_accepted);
    let untested = run(Method::Rk45, None);
    assert_eq!(tested.t, untested.t);
    assert_eq!(tested.y, untested.y);
    let auto = run(Method::Auto, Some(1));
    assert_eq!(auto.switched_at, None);
    assert_eq!(auto.t, tested.t);
    assert_eq!(auto.y, tested.y);
}

#[test]
fn stiffness_options_are_checked() {
    let rhs = |_t: f64, y: &Vector2<f64>| Ok::<_, ()>(-y);
    let solve = |opts: Options<2>| Ivp::new(rhs, (0.0, 1.0), Vector2::new(1.0, 1.0)).options(opts).solve();
    let e = solve(Options { stiffness_test: Some(0), ..Options::default() }).unwrap_err();
    assert!(matches!(e, Error::InvalidOption { name: "stiffness_test", .. }), "{e}");
    assert!(e.to_string().contains(">= 1"), "{e}");
    let e = solve(Options { method: Method::Auto, fixed_step: Some(0.1), ..Options::default() }).unwrap_err();
    assert!(matches!(e, Error::InvalidOption { name: "fixed_step", .. }), "{e}");
}

/// A typo in a description: viscous friction of 2e9 N·s/m in every
/// cylinder (for 2e3) makes the valve-driven excavator stiff (a strongly
/// damped mode, real eigenvalues ~ −c/m far out). RK45 says so after two
/// thousand steps at t ≈ 0.5 ms (without the test it creeps through
/// millions of steps, tens of seconds, to 0.2 s); auto switches there and
/// finishes in a few dozen RODAS steps, as RODAS alone does (37 steps).
/// (A bulk modulus of 1.4e15 Pa is not like this: its oil-column modes are
/// barely damped oscillations that a spool opening excites, and RODAS,
/// like any method, must resolve them: ~12 000 steps for 5 ms.)
#[test]
fn a_stiff_valve_driven_arm_is_named_and_auto_solves_it() {
    let mut d = hydroarm::presets::description("compact-excavator").unwrap();
    for l in &mut d.links {
        l.cylinder.hydraulics.as_mut().unwrap().friction.viscous = 2e9;
    }
    let arm = Arm::from_description(d).unwrap();
    let q = [0.0, 0.2, 0.25, 0.2];
    let hold = arm.hydraulic_inverse_dynamics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
    let y0 = arm.hydraulic_state(&q, &[0.0; 4], hold.p_a(), hold.p_b(), None).unwrap();
    let ctrl = |_t: f64, _q: &Coords, _qd: &Coords, _pa: &[f64], _pb: &[f64]| -> Result<Command, Infallible> {
        let mut cmd = Command::closed(3);
        cmd.spool[0] = 0.3;
        Ok(cmd)
    };
    let run = |method| {
        let o = ValveSimOptions { t_eval: Some(vec![0.1, 0.2]), ..ValveSimOptions::default().method(method) };
        arm.simulate_valves(ctrl, (0.0, 0.2), &y0, &o).unwrap()
    };
    let rk = run(Method::Rk45);
    assert!(matches!(rk.status, SimStatus::Stiff { .. }), "{}", rk.status);
    assert!(rk.status.to_string().contains("method RODAS"), "{}", rk.status);
    assert!(rk.n_accepted < 5000, "{} steps", rk.n_accepted);
    assert!(rk.t_final < 0.01, "t = {}", rk.t_final);
    let auto = run(Method::Auto);
    assert!(matches!(auto.status, SimStatus::Completed), "{}", auto.status);
    assert_eq!(auto.switched_at, Some(rk.t_final));
    assert!(auto.n_accepted < rk.n_accepted + 200, "{} steps", auto.n_accepted);
    // What it reaches is RODAS's answer on its own, to the tolerance.
    let rodas = run(Method::Rodas4);
    assert!(matches!(rodas.status, SimStatus::Completed), "{}", rodas.status);
    let j = rodas.t.len() - 1;
    for i in 0..4 {
        let (a, b) = (auto.q[j][i], rodas.q[j][i]);
        assert!((a - b).abs() <= 1e-4 * b.abs().max(0.01), "q[{i}]: auto {a} vs RODAS {b}");
    }
}

/// The excavator's 10 s valve-driven digging cycle (the benchmark's: every
/// spool along half sines, a slew out and back) is not stiff for RK45 at
/// default tolerances: the test, run every 1000 steps, never fires, and
/// auto takes RK45's steps.
#[test]
fn the_digging_cycle_is_not_flagged_stiff() {
    let arm = Arm::preset("compact-excavator").unwrap();
    let q0 = [0.0, 0.2, 0.25, 0.2];
    let hold = arm.hydraulic_inverse_dynamics(&q0, &[0.0; 4], &[0.0; 4]).unwrap();
    let y0 = arm.hydraulic_state(&q0, &[0.0; 4], hold.p_a(), hold.p_b(), None).unwrap();
    let slew_inertia = arm.mass_matrix(&q0).unwrap()[(0, 0)];
    let cycle = move |t: f64, _q: &Coords, _qd: &Coords, _pa: &[f64], _pb: &[f64]| {
        let pulse = |a: f64, b: f64| if t > a && t < b { (core::f64::consts::PI * (t - a) / (b - a)).sin() } else { 0.0 };
        let mut c = Command::closed(3);
        c.spool[0] = -0.3 * pulse(0.0, 2.5) + 0.5 * pulse(4.0, 6.0);
        c.spool[1] = 0.4 * pulse(0.0, 2.5) - 0.2 * pulse(8.0, 10.0);
        c.spool[2] = 0.5 * pulse(2.5, 4.0) - 0.5 * pulse(8.0, 10.0);
        c.slew_torque = 0.5 * slew_inertia * (pulse(6.0, 7.0) - pulse(7.0, 8.0));
        Ok::<_, Infallible>(c)
    };
    let run = |method| arm.simulate_valves(cycle, (0.0, 10.0), &y0, &ValveSimOptions::default().method(method)).unwrap();
    let rk = run(Method::Rk45);
    assert!(matches!(rk.status, SimStatus::Completed), "{}", rk.status);
    let auto = run(Method::Auto);
    assert_eq!(auto.switched_at, None);
    assert_eq!(auto.q, rk.q);
}
