//! The Dormand–Prince 5(4) integrator on problems with known answers
//! (exact solutions, a periodic orbit, scipy's solvers as references) and
//! on every way a solve can fail.

use hydroarm::integrate::{solve_ivp, Atol, Direction, Dopri5, Event, Ivp, Options, StepError, Status};
use hydroarm::nalgebra::{SVector, Vector1, Vector2, Vector4};
use hydroarm::Error;
use std::convert::Infallible;
use std::f64::consts::PI;

type V2 = Vector2<f64>;
type V4 = Vector4<f64>;

fn oscillator(_t: f64, y: &V2) -> Result<V2, Infallible> {
    Ok(V2::new(y[1], -y[0]))
}

/// The restricted three-body problem of HNW I, §II.0 (Arenstorf orbit).
const MU: f64 = 0.012277471;
fn arenstorf(_t: f64, y: &V4) -> Result<V4, Infallible> {
    let mup = 1.0 - MU;
    let d1 = ((y[0] + MU).powi(2) + y[1] * y[1]).powf(1.5);
    let d2 = ((y[0] - mup).powi(2) + y[1] * y[1]).powf(1.5);
    Ok(V4::new(
        y[2],
        y[3],
        y[0] + 2.0 * y[3] - mup * (y[0] + MU) / d1 - MU * (y[0] - mup) / d2,
        y[1] - 2.0 * y[2] - mup * y[1] / d1 - MU * y[1] / d2,
    ))
}
// Hairer's published digits, kept as printed.
#[allow(clippy::excessive_precision)]
const ARENSTORF_T: f64 = 17.0652165601579625588917206249;
#[allow(clippy::excessive_precision)]
fn arenstorf_y0() -> V4 {
    V4::new(0.994, 0.0, 0.0, -2.00158510637908252240537862224)
}

fn sci(v: &[f64]) -> String {
    v.iter().map(|x| format!("{x:.2e}")).collect::<Vec<_>>().join(", ")
}

fn max_abs_diff<const N: usize>(a: &SVector<f64, N>, b: &SVector<f64, N>) -> f64 {
    (a - b).amax()
}

// ---------------------------------------------------------------- order

/// A smooth nonlinear problem with an exact solution: the logistic equation
/// y' = y(1 − y), y(0) = 0.1, y = 1/(1 + 9e^(−t)), paired with the
/// oscillator so the state is 3-dimensional and not all linear.
fn logistic_osc(_t: f64, y: &SVector<f64, 3>) -> Result<SVector<f64, 3>, Infallible> {
    Ok(SVector::<f64, 3>::new(y[0] * (1.0 - y[0]), y[2], -y[1]))
}
fn logistic_osc_exact(t: f64) -> SVector<f64, 3> {
    SVector::<f64, 3>::new(1.0 / (1.0 + 9.0 * (-t).exp()), t.cos(), -t.sin())
}

#[test]
fn fixed_step_global_error_is_fifth_order() {
    let y0 = logistic_osc_exact(0.0);
    let t1 = 4.0;
    let errs: Vec<f64> = [0.2, 0.1, 0.05, 0.025, 0.0125]
        .iter()
        .map(|&h| {
            let sol = solve_ivp(logistic_osc, (0.0, t1), y0, &Options::fixed(h)).unwrap();
            assert_eq!(sol.status, Status::Completed);
            assert_eq!(sol.n_accepted, (t1 / h).round() as usize);
            assert_eq!(sol.n_rejected, 0);
            // FSAL: one evaluation at t0, six per step.
            assert_eq!(sol.nfev, 1 + 6 * sol.n_accepted);
            assert_eq!(sol.t_final, t1);
            max_abs_diff(&sol.y_final, &logistic_osc_exact(t1))
        })
        .collect();
    let ratios: Vec<f64> = errs.windows(2).map(|w| w[0] / w[1]).collect();
    eprintln!("fixed-step errors {}, ratios {ratios:.2?}", sci(&errs));
    // 2^5 = 32 for a fifth-order method, approached from above as the
    // higher-order error terms die out.
    for r in &ratios[2..] {
        assert!((30.0..34.0).contains(r), "ratio {r}: {ratios:?}");
    }
}

// --------------------------------------------------- adaptive accuracy

#[test]
fn harmonic_oscillator_matches_exact_solution() {
    let opts = Options::with_tolerances(1e-10, 1e-12);
    let sol = solve_ivp(oscillator, (0.0, 20.0), V2::new(1.0, 0.0), &opts).unwrap();
    assert_eq!(sol.status, Status::Completed);
    let err = sol.t.iter().zip(&sol.y).map(|(&t, y)| max_abs_diff(y, &V2::new(t.cos(), -t.sin()))).fold(0.0, f64::max);
    eprintln!("oscillator: max error {err:.2e} over {} steps, nfev {}", sol.n_accepted, sol.nfev);
    assert!(err < 2e-9, "max error {err}");
    // And backwards from t = 20 to 0 onto the start.
    let back = solve_ivp(oscillator, (20.0, 0.0), V2::new(20f64.cos(), -20f64.sin()), &opts).unwrap();
    assert_eq!(back.status, Status::Completed);
    assert_eq!(back.t_final, 0.0);
    assert!(max_abs_diff(&back.y_final, &V2::new(1.0, 0.0)) < 2e-9);
    assert!(back.t.windows(2).all(|w| w[1] < w[0]));
}

#[test]
fn arenstorf_orbit_closes_to_the_tolerance() {
    // The orbit is periodic with period T; its end point lands back on
    // y0. The global error of a tolerance-proportional method shrinks with
    // the tolerance: check both the size and the proportionality.
    let mut errs = Vec::new();
    for tol in [1e-7, 1e-9, 1e-11] {
        let sol = solve_ivp(arenstorf, (0.0, ARENSTORF_T), arenstorf_y0(), &Options::with_tolerances(tol, tol)).unwrap();
        assert_eq!(sol.status, Status::Completed);
        let pos = ((sol.y_final[0] - 0.994).powi(2) + sol.y_final[1].powi(2)).sqrt();
        eprintln!("arenstorf tol {tol:e}: |r(T) - r0| = {pos:.2e}, {} steps, {} rejected, nfev {}", sol.n_accepted, sol.n_rejected, sol.nfev);
        errs.push(pos);
    }
    // The orbit's close approaches to the moon amplify the local errors:
    // the global error is (40-250)·tol here. Bound it by 500·tol, and ask
    // that a 10⁴ times tighter tolerance buy a 10³ times smaller error.
    for (e, tol) in errs.iter().zip([1e-7, 1e-9, 1e-11]) {
        assert!(*e < 500.0 * tol, "{e} at tol {tol}");
    }
    assert!(errs[0] / errs[2] > 1e3, "{errs:?}");
}

/// Reference values of the Arenstorf orbit from scipy 1.17.1's DOP853 (an
/// eighth-order Dormand–Prince method) at rtol = atol = 1e-13, produced by
///
/// ```text
/// python3 -c "
/// from scipy.integrate import solve_ivp
/// mu = 0.012277471; mup = 1 - mu
/// def f(t, y):
///     y1, y2, v1, v2 = y
///     d1 = ((y1 + mu)**2 + y2**2)**1.5; d2 = ((y1 - mup)**2 + y2**2)**1.5
///     return [v1, v2, y1 + 2*v2 - mup*(y1+mu)/d1 - mu*(y1-mup)/d2, y2 - 2*v1 - mup*y2/d1 - mu*y2/d2]
/// s = solve_ivp(f, (0, 17.0652165601579625588917206249), [0.994, 0.0, 0.0, -2.00158510637908252240537862224],
///               method='DOP853', rtol=1e-13, atol=1e-13, t_eval=[1.0, 5.0, 10.0, 15.0])
/// for t, y in zip(s.t, s.y.T): print(t, list(y))"
/// ```
///
/// The same run at rtol = atol = 1e-14 differs from these by ≤ 6e-12.
const ARENSTORF_DOP853: [(f64, [f64; 4]); 4] = [
    (1.0, [0.3132845955558025, 0.3480089746754946, -1.0426165112777086, 0.6733841140979572]),
    (5.0, [0.022688783649320504, 0.8665401401716795, -0.11773647864054373, -0.4217858041633385]),
    (10.0, [-0.8398071663391298, 0.44683141710222374, 0.37374253561487986, -0.14966964466453048]),
    (15.0, [-0.6055754904448887, -0.6258670291277925, 0.3659144638742483, 0.2704436108043094]),
];

#[test]
fn agrees_with_scipy_dop853_at_rtol_1e_10() {
    let ts: Vec<f64> = ARENSTORF_DOP853.iter().map(|r| r.0).collect();
    let sol = Ivp::new(arenstorf, (0.0, ARENSTORF_T), arenstorf_y0())
        .options(Options::with_tolerances(1e-10, 1e-10))
        .t_eval(&ts)
        .solve()
        .unwrap();
    assert_eq!(sol.t, ts);
    let mut worst = 0.0f64;
    for ((_, r), y) in ARENSTORF_DOP853.iter().zip(&sol.y) {
        worst = worst.max(max_abs_diff(y, &V4::from_row_slice(r)));
    }
    eprintln!("arenstorf vs DOP853 at rtol 1e-10: max difference {worst:.2e}");
    assert!(worst < 1e-7, "{worst}");
}

/// scipy 1.17.1's RK45 on the Arenstorf orbit at rtol = 1e-6, atol = 1e-9:
///
/// ```text
/// s = solve_ivp(f, (0, T), y0, method='RK45', rtol=1e-6, atol=1e-9)   # f, T, y0 as above
/// print(s.nfev, len(s.t) - 1, list(s.t[1:4]), list(s.y[:, -1]))
/// ```
///
/// gives nfev = 1310, 179 steps, first step ends 4.478379540643611e-06,
/// 4.926217494707972e-05, 0.0004228013502379919, y(T) = (0.9940357806345067,
/// 0.00010603468143803834, 0.01716508009657241, -1.9958278610031974). The
/// same algorithm (starting step, controller, FSAL) must take the same steps.
#[test]
fn takes_the_same_steps_as_scipy_rk45() {
    let sol = solve_ivp(arenstorf, (0.0, ARENSTORF_T), arenstorf_y0(), &Options::with_tolerances(1e-6, 1e-9)).unwrap();
    eprintln!("vs scipy RK45: nfev {} (1310), steps {} (179), rejected {}", sol.nfev, sol.n_accepted, sol.n_rejected);
    // The starting step and the first step-size update are pure algorithm:
    // equal to rounding.
    for (t, r) in sol.t[1..3].iter().zip([4.478379540643611e-06, 4.926217494707972e-05]) {
        assert!((t - r).abs() <= 1e-15 * r, "{t} vs {r}");
    }
    // From the third step on, the error estimates are differences of stage
    // derivatives of size ~300 (near the moon) that cancel to ~3e-7, so the
    // last bits of the right-hand side (powf here, ** in numpy) move them
    // by ~1e-7 relative and the step sizes by ~3e-8.
    assert!((sol.t[3] - 0.0004228013502379919).abs() < 1e-6 * 0.0004228013502379919);
    // The same decisions over the whole orbit, to within a step or two.
    assert!(sol.n_accepted.abs_diff(179) <= 2, "{}", sol.n_accepted);
    assert!(sol.nfev.abs_diff(1310) <= 12, "{}", sol.nfev);
    let y_ref = V4::new(0.9940357806345067, 0.00010603468143803834, 0.01716508009657241, -1.9958278610031974);
    let d = max_abs_diff(&sol.y_final, &y_ref);
    eprintln!("y(T) vs scipy RK45: {d:.2e}");
    // Both carry a global error ~2e-2 here; they agree to rounding.
    assert!(d < 1e-9, "{:?}", sol.y_final);
}

// ------------------------------------------------------------ dense output

#[test]
fn dense_output_is_as_accurate_as_the_steps() {
    let opts = Options::with_tolerances(1e-8, 1e-10);
    let t_eval: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.01).collect();
    let dense = Ivp::new(oscillator, (0.0, 10.0), V2::new(1.0, 0.0)).options(opts).t_eval(&t_eval).solve().unwrap();
    let steps = solve_ivp(oscillator, (0.0, 10.0), V2::new(1.0, 0.0), &opts).unwrap();
    assert_eq!(dense.t.len(), 1001);
    assert_eq!(dense.n_accepted, steps.n_accepted, "t_eval must not change the steps");
    let exact = |t: f64| V2::new(t.cos(), -t.sin());
    let e_dense = dense.t.iter().zip(&dense.y).map(|(&t, y)| max_abs_diff(y, &exact(t))).fold(0.0, f64::max);
    let e_steps = steps.t.iter().zip(&steps.y).map(|(&t, y)| max_abs_diff(y, &exact(t))).fold(0.0, f64::max);
    eprintln!("dense output error {e_dense:.2e}, step-end error {e_steps:.2e}, {} steps", steps.n_accepted);
    // The interpolant is fourth order but its error per step is of the
    // size of the local error: no worse than a few times the step ends.
    assert!(e_dense < 3.0 * e_steps.max(1e-9), "{e_dense} vs {e_steps}");

    // Within one step, the stepper's dense output converges at order 5 in h
    // (local error of a quartic interpolant of a fifth-order step).
    let mut errs = Vec::new();
    for h in [0.2, 0.1, 0.05] {
        let mut st = Dopri5::new(0.0, V2::new(1.0, 0.0), 1.0, &Options::fixed(h)).unwrap();
        st.step(&mut oscillator).unwrap();
        let e = (1..10).map(|i| i as f64 * h / 10.0).map(|t| max_abs_diff(&st.dense(t).unwrap(), &exact(t))).fold(0.0, f64::max);
        errs.push(e);
        assert!(st.dense(-0.01).is_none() && st.dense(h * 1.01).is_none());
        assert_eq!(st.dense(0.0).unwrap(), V2::new(1.0, 0.0));
        assert_eq!(st.dense(h).unwrap(), *st.y());
    }
    let r: Vec<f64> = errs.windows(2).map(|w| w[0] / w[1]).collect();
    eprintln!("dense local errors {}, ratios {r:.1?}", sci(&errs));
    assert!(r.iter().all(|&x| x > 24.0), "{r:?}");
}

// ----------------------------------------------------------------- events

#[test]
fn event_time_of_cos_crossing_zero() {
    // y = cos t crosses 0 downwards at π/2, upwards at 3π/2, downwards at
    // 5π/2 (within [0, 9]).
    let opts = Options::with_tolerances(1e-12, 1e-14);
    let sol = Ivp::new(oscillator, (0.0, 9.0), V2::new(1.0, 0.0))
        .options(opts)
        .event(Event::new(|_t, y: &V2| y[0]))
        .event(Event::new(|_t, y: &V2| y[0]).direction(Direction::Rising))
        .solve()
        .unwrap();
    assert_eq!(sol.status, Status::Completed);
    let t0 = sol.t_events(0);
    assert_eq!(t0.len(), 3);
    for (t, k) in t0.iter().zip([0.5, 1.5, 2.5]) {
        assert!((t - k * PI).abs() < 1e-10, "{t} vs {}", k * PI);
    }
    let signs: Vec<i8> = sol.events.iter().filter(|e| e.index == 0).map(|e| e.sign).collect();
    assert_eq!(signs, [-1, 1, -1]);
    let t1 = sol.t_events(1);
    assert_eq!(t1.len(), 1);
    assert!((t1[0] - 1.5 * PI).abs() < 1e-10);
    eprintln!("cos event errors {}", sci(&t0.iter().zip([0.5, 1.5, 2.5]).map(|(t, k)| t - k * PI).collect::<Vec<_>>()));

    // Terminal: the solve ends at the event, the last output is the event.
    let sol = Ivp::new(oscillator, (0.0, 9.0), V2::new(1.0, 0.0))
        .options(opts)
        .event(Event::new(|_t, y: &V2| y[0]).terminal(true).direction(Direction::Falling))
        .solve()
        .unwrap();
    assert!(matches!(sol.status, Status::TerminalEvent { index: 0, t } if (t - PI / 2.0).abs() < 1e-10));
    assert_eq!(*sol.t.last().unwrap(), sol.t_final);
    assert!(sol.y_final[0] >= 0.0 && sol.y_final[0] < 1e-11, "still on the old side: {}", sol.y_final[0]);
    assert!((sol.y_final[1] + 1.0).abs() < 1e-10);
}

#[test]
fn falling_body_hits_the_ground_on_time() {
    // h'' = −g from 10 m: ground at t = sqrt(2·10/g). The solution is a
    // quadratic, which the method and its dense output reproduce exactly, so
    // the event time is limited only by the root finder.
    let g: f64 = 9.81;
    let t_hit = (20.0 / g).sqrt();
    for fixed in [None, Some(0.5)] {
        let opts = Options { fixed_step: fixed, ..Options::default() };
        let sol = Ivp::new(|_t, y: &V2| Ok::<_, Infallible>(V2::new(y[1], -g)), (0.0, 5.0), V2::new(10.0, 0.0))
            .options(opts)
            .event(Event::new(|_t, y: &V2| y[0]).terminal(true))
            .solve()
            .unwrap();
        let Status::TerminalEvent { index: 0, t } = sol.status else { panic!("{:?}", sol.status) };
        assert!((t - t_hit).abs() < 1e-12, "{fixed:?}: {t} vs {t_hit}");
        assert!((sol.y_final[1] + g * t_hit).abs() < 1e-10);
        assert_eq!(sol.events.len(), 1);
        assert_eq!(sol.events[0].sign, -1);
    }
}

#[test]
fn event_starting_on_zero_counts_only_when_leaving_the_non_negative_side() {
    // g = y starts at exactly 0. Moving down: a falling crossing at t0.
    // Moving up: no crossing at all (0 belongs to the non-negative side).
    let down = Ivp::new(|_t, _y: &Vector1<f64>| Ok::<_, Infallible>(Vector1::new(-1.0)), (0.0, 1.0), Vector1::new(0.0))
        .event(Event::new(|_t, y: &Vector1<f64>| y[0]))
        .solve()
        .unwrap();
    assert_eq!(down.events.len(), 1);
    assert_eq!((down.events[0].t, down.events[0].sign), (0.0, -1));
    let up = Ivp::new(|_t, _y: &Vector1<f64>| Ok::<_, Infallible>(Vector1::new(1.0)), (0.0, 1.0), Vector1::new(0.0))
        .event(Event::new(|_t, y: &Vector1<f64>| y[0]))
        .solve()
        .unwrap();
    assert!(up.events.is_empty());

    // Released at rest on the level (y = 1, y' = 0, y'' = −1): y − 1 ≈ −t²/2
    // is lost in the digits of y for t < ~1e-8. A function event sees the
    // crossing only there; a component event, evaluated on the increment,
    // puts it at t0.
    let fall = |_t: f64, y: &V2| Ok::<_, Infallible>(V2::new(y[1], -1.0));
    let run = |ev: Event<'static, 2>| Ivp::new(fall, (0.0, 1.0), V2::new(1.0, 0.0)).event(ev).solve().unwrap().events;
    let by_function = run(Event::new(|_t, y: &V2| y[0] - 1.0));
    let by_component = run(Event::component(0, 1.0));
    eprintln!("tangential departure located at {:.1e} (function) and {:.1e} (component)", by_function[0].t, by_component[0].t);
    assert!(by_function[0].t > 1e-9 && by_function[0].t < 1e-7);
    assert_eq!((by_component[0].t, by_component[0].sign), (0.0, -1));
    // And the mirror event: value − y ≥ 0 on the side y ≤ value.
    let mirrored = run(Event::component_below(0, 1.0));
    assert!(mirrored.is_empty(), "y ≤ 1 throughout: no crossing");
}

#[test]
fn recoverable_rhs_errors_shrink_the_step_up_to_the_event() {
    // A falling body whose right-hand side is undefined below the ground:
    // a big step lands a trial stage there. Declared recoverable, the step
    // shrinks and the terminal event at the ground ends the solve exactly.
    let g = 9.81;
    let rhs = |_t: f64, y: &V2| if y[0] < -1e-3 { Err("below ground") } else { Ok(V2::new(y[1], -g)) };
    let run = |recover: bool| {
        let ivp = Ivp::new(rhs, (0.0, 5.0), V2::new(10.0, 0.0))
            .options(Options { first_step: Some(1.0), max_factor: 10.0, ..Options::default() })
            .event(Event::new(|_t, y: &V2| y[0]).terminal(true));
        if recover { ivp.recoverable(|e: &&str| *e == "below ground").solve() } else { ivp.solve() }.unwrap()
    };
    let failed = run(false);
    assert!(matches!(failed.status, Status::RhsFailed { error: "below ground", .. }), "{:?}", failed.status);
    let ok = run(true);
    let Status::TerminalEvent { t, .. } = ok.status else { panic!("{:?}", ok.status) };
    assert!((t - (20.0 / g).sqrt()).abs() < 1e-12);
    assert!(ok.n_rejected > 0);
}

// ------------------------------------------------------- failure statuses

#[test]
fn rhs_error_ends_with_the_error_and_the_solution_so_far() {
    #[derive(Debug, PartialEq)]
    struct Boom(f64);
    let rhs = |t: f64, y: &V2| if t > 1.0 { Err(Boom(t)) } else { Ok(V2::new(y[1], -y[0])) };
    let sol = solve_ivp(rhs, (0.0, 5.0), V2::new(1.0, 0.0), &Options::with_tolerances(1e-8, 1e-10)).unwrap();
    let Status::RhsFailed { t, error: Boom(te) } = sol.status else { panic!("{:?}", sol.status) };
    assert_eq!(t, te, "the error comes back unchanged");
    assert!(t > 1.0);
    assert!(sol.t_final <= 1.0 && sol.t_final > 0.5, "{}", sol.t_final);
    assert_eq!(*sol.t.last().unwrap(), sol.t_final);
    assert!(sol.y.iter().all(|y| y.iter().all(|x| x.is_finite())));
    assert!(max_abs_diff(&sol.y_final, &V2::new(sol.t_final.cos(), -sol.t_final.sin())) < 1e-7);
    assert_eq!(sol.status.code(), -1);
}

#[test]
fn nan_derivative_ends_with_a_named_status() {
    // NaN from t = 1 on: trial steps are halved until the step underflows
    // just before t = 1.
    let rhs = |t: f64, y: &V2| Ok::<_, Infallible>(if t >= 1.0 { V2::new(f64::NAN, 0.0) } else { V2::new(y[1], -y[0]) });
    let sol = solve_ivp(rhs, (0.0, 5.0), V2::new(1.0, 0.0), &Options::with_tolerances(1e-8, 1e-10)).unwrap();
    let Status::NonFiniteDerivative { t, index: 0 } = sol.status else { panic!("{:?}", sol.status) };
    assert!(t >= 1.0 && sol.t_final < 1.0 && sol.t_final > 1.0 - 1e-12, "{t} {}", sol.t_final);
    assert!(sol.y.iter().all(|y| y.iter().all(|x| x.is_finite())));
    assert!(sol.message().contains("non-finite"));
    // NaN at the start: nothing but the initial point.
    let sol = solve_ivp(|_t, _y: &V2| Ok::<_, Infallible>(V2::new(1.0, f64::INFINITY)), (0.0, 1.0), V2::zeros(), &Options::default()).unwrap();
    assert_eq!(sol.status, Status::NonFiniteDerivative { t: 0.0, index: 1 });
    assert_eq!(sol.t, [0.0]);
}

#[test]
fn tolerance_that_cannot_be_met_underflows() {
    // rtol = 0 and atol = 1e-300: rounding alone exceeds the tolerance.
    let opts = Options { rtol: 0.0, atol: Atol::Scalar(1e-300), ..Options::default() };
    let sol = solve_ivp(oscillator, (0.0, 1.0), V2::new(1.0, 0.0), &opts).unwrap();
    assert!(matches!(sol.status, Status::StepUnderflow { .. }), "{:?}", sol.status);
    assert!(sol.message().contains("tolerance cannot be met"));
    // A solution that blows up at t = 1 (y' = y², y(0) = 1).
    let sol = solve_ivp(|_t, y: &Vector1<f64>| Ok::<_, Infallible>(Vector1::new(y[0] * y[0])), (0.0, 2.0), Vector1::new(1.0), &Options::default()).unwrap();
    assert!(!sol.success(), "{:?}", sol.status);
    assert!(sol.t_final < 1.0 && sol.t_final > 0.999, "{}", sol.t_final);
    // A minimum step the problem cannot live with.
    let opts = Options { min_step: 0.5, rtol: 1e-10, atol: Atol::Scalar(1e-12), ..Options::default() };
    let sol = solve_ivp(oscillator, (0.0, 10.0), V2::new(1.0, 0.0), &opts).unwrap();
    assert!(matches!(sol.status, Status::StepUnderflow { min_step: 0.5, .. }), "{:?}", sol.status);
}

#[test]
fn max_steps_ends_the_solve() {
    let opts = Options { max_steps: 10, ..Options::with_tolerances(1e-10, 1e-12) };
    let sol = solve_ivp(oscillator, (0.0, 100.0), V2::new(1.0, 0.0), &opts).unwrap();
    assert!(matches!(sol.status, Status::MaxStepsExceeded { max_steps: 10, t } if t == sol.t_final));
    assert_eq!(sol.n_accepted, 10);
    assert_eq!(sol.t.len(), 11);
    assert!(sol.t_final < 100.0);
}

#[test]
fn invalid_options_are_errors() {
    let d = Options::<2>::default();
    let cases: Vec<(&str, Options<2>)> = vec![
        ("rtol", Options { rtol: -1e-6, ..d }),
        ("rtol", Options { rtol: f64::NAN, ..d }),
        ("atol", Options { atol: Atol::Scalar(-1.0), ..d }),
        ("atol", Options { atol: Atol::PerComponent(V2::new(1e-6, f64::INFINITY)), ..d }),
        ("atol", Options { rtol: 0.0, atol: Atol::PerComponent(V2::new(1e-6, 0.0)), ..d }),
        ("first_step", Options { first_step: Some(0.0), ..d }),
        ("max_step", Options { max_step: -1.0, ..d }),
        ("min_step", Options { min_step: f64::NAN, ..d }),
        ("min_step", Options { min_step: 2.0, max_step: 1.0, ..d }),
        ("max_steps", Options { max_steps: 0, ..d }),
        ("safety", Options { safety: 1.0, ..d }),
        ("min_factor", Options { min_factor: 0.0, ..d }),
        ("max_factor", Options { max_factor: 1.0, ..d }),
        ("fixed_step", Options { fixed_step: Some(-0.1), ..d }),
        ("event_tol", Options { event_tol: 0.0, ..d }),
    ];
    for (name, opts) in cases {
        match solve_ivp(oscillator, (0.0, 1.0), V2::new(1.0, 0.0), &opts) {
            Err(Error::InvalidOption { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
    }
    let e = solve_ivp(oscillator, (0.0, 1.0), V2::new(1.0, 0.0), &Options { rtol: -1e-6, ..d }).unwrap_err();
    assert!(e.to_string().contains("rtol = -0.000001"), "{e}");
    let t_eval_err = |ts: &[f64]| Ivp::new(oscillator, (0.0, 1.0), V2::new(1.0, 0.0)).t_eval(ts).solve().unwrap_err();
    assert!(matches!(t_eval_err(&[0.5, 1.5]), Error::InvalidOption { name: "t_eval", value: 1.5, .. }));
    assert!(matches!(t_eval_err(&[0.5, 0.2]), Error::InvalidOption { name: "t_eval", value: 0.2, .. }));
    assert!(matches!(
        solve_ivp(oscillator, (0.0, 1.0), V2::new(f64::NAN, 0.0), &d),
        Err(Error::NonFinite { name: "y0", index: 0, .. })
    ));
    assert!(matches!(solve_ivp(oscillator, (0.0, f64::INFINITY), V2::zeros(), &d), Err(Error::NonFinite { name: "t_bound", .. })));
    let e = Ivp::new(oscillator, (0.0, 1.0), V2::new(1.0, 0.0)).event(Event::component(2, 0.0)).solve().unwrap_err();
    assert!(matches!(e, Error::InvalidOption { name: "event component", value: 2.0, .. }), "{e}");
}

// ------------------------------------------------------------- the stepper

#[test]
fn stepper_restart_and_bounds() {
    // Integrate the oscillator to t = 1, change the right-hand side (a
    // constant force, as a controller's zero-order hold would) and go on.
    let opts = Options::with_tolerances(1e-10, 1e-12);
    let mut st = Dopri5::new(0.0, V2::new(1.0, 0.0), 1.0, &opts).unwrap();
    assert!(st.derivative().is_none() && st.last_step().is_none() && st.dense(0.0).is_none());
    while !st.is_finished() {
        st.step(&mut oscillator).unwrap();
    }
    assert!(matches!(st.step(&mut oscillator), Err(StepError::Finished { t: 1.0 })));
    let y1 = *st.y();
    let h = st.step_size().unwrap();
    st.restart(1.0, y1, 2.0).unwrap();
    assert_eq!(st.step_size(), Some(h), "warm start keeps the step size");
    let mut forced = |_t: f64, y: &V2| Ok::<_, Infallible>(V2::new(y[1], -y[0] + 1.0));
    while !st.is_finished() {
        st.step(&mut forced).unwrap();
    }
    // Exact: x − 1 = A cos(t − 1) + B sin(t − 1) with A = x(1) − 1, B = v(1).
    let (a, b) = (y1[0] - 1.0, y1[1]);
    let (s1, c1) = 1f64.sin_cos();
    let exact = V2::new(1.0 + a * c1 + b * s1, -a * s1 + b * c1);
    assert!(max_abs_diff(st.y(), &exact) < 1e-9, "{:?} vs {exact:?}", st.y());
    // f(t0) and the starting-step probe, f after the restart, 6 per attempt.
    let s = st.stats();
    assert_eq!(s.nfev, 3 + 6 * (s.n_accepted + s.n_rejected), "{s:?}");
    assert!(st.set_t_bound(1.5).is_err());
    st.set_t_bound(3.0).unwrap();
    st.step(&mut forced).unwrap();
    assert!(st.t() > 2.0);
}
