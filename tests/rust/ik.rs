//! Inverse kinematics (docs/model.md §7, §9): the paper's path, IK ∘ FK round
//! trips in both assembly modes, path continuation, and every error reason.
use crate::common::{random_q, Rng};
use core::f64::consts::PI;
use hydroarm::{paper, Arm, AssemblyMode, Coords, Elbow, Error, IkSolution, Params, Reach, Unreachable, Vector3};

/// Recovery tolerance of q on the paper's path (rad, m).
const PATH_TOL: f64 = 1e-9;
/// FK of every returned solution must hit the target to this (m).
const FK_TOL: f64 = 1e-12;
/// The original q must be among the solutions to this (rad, m); the random
/// states keep |sin μ| ≥ 0.05, so the inverse is well conditioned.
const Q_TOL: f64 = 1e-12;

fn paper_times() -> impl Iterator<Item = f64> {
    (0..=1000).map(|k| k as f64 * 0.01)
}

/// Largest entry of |a − b|, θ1 compared modulo 2π.
fn q_err(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!((a.len(), b.len()), (3, 3));
    let d1 = (a[0] - b[0]).sin().atan2((a[0] - b[0]).cos()).abs();
    d1.max((a[1] - b[1]).abs()).max((a[2] - b[2]).abs())
}

fn nearest<'a>(sols: &'a [IkSolution], q: &[f64]) -> (&'a IkSolution, f64) {
    let mut best = (&sols[0], q_err(&sols[0].q, q));
    for s in sols {
        let e = q_err(&s.q, q);
        if e < best.1 {
            best = (s, e);
        }
    }
    best
}

fn unreachable_reason(r: hydroarm::Result<impl core::fmt::Debug>) -> (Unreachable, String) {
    match r {
        Err(e @ Error::Unreachable { why, .. }) => (why, e.to_string()),
        other => panic!("expected Error::Unreachable, got {other:?}"),
    }
}

/// The message names the target's coordinates and the reason.
fn assert_names_target(msg: &str, e: &Vector3, why: Unreachable) {
    for v in e.iter() {
        assert!(msg.contains(&format!("{v}")), "message {msg:?} does not name {v}");
    }
    assert!(msg.contains(&why.to_string()), "message {msg:?} does not give the reason {why}");
}

/// Checks every solution of `arm.ik(e)`: FK gives back e, z is the
/// closure's, strokes, slew and assembly modes are as configured. Returns the
/// worst FK error (m).
fn check_solutions(arm: &Arm, e: &Vector3, sols: &[IkSolution]) -> f64 {
    let p = hydroarm::paper::Params::of(&arm).unwrap();
    let mut worst: f64 = 0.0;
    for s in sols {
        let ee = arm.ee_position(&s.q).unwrap();
        let err = (ee - e).amax();
        assert!(err <= FK_TOL, "FK of IK: |E - target| = {err} at q = {:?}", s.q);
        worst = worst.max(err);
        let cl = arm.closure(&s.q).unwrap();
        assert_eq!(s.z, cl.z, "z of the solution is not the closure's at q = {:?}", s.q);
        assert!(arm.residual(&cl.s()).unwrap().amax() <= 1e-12);
        assert_eq!(s.method, hydroarm::Method::ClosedForm);
        assert!(s.q[0] >= p.theta1_min - 1e-9 && s.q[0] <= p.theta1_max + 1e-9, "{:?}", s.q);
        assert!(s.q[1] >= p.d4_min - 1e-9 && s.q[1] <= p.d4_max + 1e-9, "{:?}", s.q);
        assert!(s.q[2] >= p.d7_min - 1e-9 && s.q[2] <= p.d7_max + 1e-9, "{:?}", s.q);
        let (th2, th5) = (s.z[0], s.z[2]);
        assert!(p.loop1_mode.sign() * th2.cos() >= 0.0, "loop 1 mode: theta2 = {th2}");
        assert!(p.loop2_mode.sign() * th5.sin() >= 0.0, "loop 2 mode: theta5 = {th5}");
        // The branch labels say what the solution is.
        let rho = p.l2 * th2.cos() + p.l5 * (th2 + th5).cos();
        assert_eq!(s.reach == Reach::Behind, rho < 0.0, "reach {:?} but rho_E = {rho}", s.reach);
        assert!(s.elbow.is_some(), "a two-link chain has an elbow");
        assert_eq!(s.elbow == Some(Elbow::Negative), th5.sin() < 0.0, "elbow {:?} but theta5 = {th5}", s.elbow);
    }
    for (i, a) in sols.iter().enumerate() {
        for b in &sols[i + 1..] {
            assert!(q_err(&a.q, &b.q) > 1e-6, "duplicate solutions {:?} and {:?}", a.q, b.q);
        }
    }
    worst
}

#[test]
fn paper_path_via_ik_gives_back_the_fk_inputs() {
    let arm = Arm::default();
    let (mut worst, mut worst_past_9): (f64, f64) = (0.0, 0.0);
    for t in paper_times() {
        let e = paper::ik_path(t);
        let sols = arm.ik(&e).unwrap_or_else(|err| panic!("t = {t}: {err}"));
        check_solutions(&arm, &e, &sols);
        let q_true = paper::fk_inputs(t).0;
        let (s, err) = nearest(&sols, q_true.as_slice());
        assert!(err <= PATH_TOL, "t = {t}: nearest solution {:?} vs {q_true}, error {err}", s.q);
        // E is behind the slew axis all along the path (docs/model.md §9.1).
        assert_eq!(s.reach, Reach::Behind, "t = {t}");
        worst = worst.max(err);
        if t > 9.0 {
            worst_past_9 = worst_past_9.max(err);
            assert!(s.q[0] > PI / 2.0);
        }
    }
    eprintln!("paper path via ik: worst |q - q_true|_inf = {worst:e} (t > 9 s: {worst_past_9:e})");
}

#[test]
fn papers_arcsin_formula_is_off_by_pi_past_nine_seconds() {
    // The reason for the two-sided solve: the paper's eq. (8) gives
    // atan(yE/xE), which lands on θ1 − π once θ1 passes π/2, and the pose
    // on that side of the axis is outside the stroke limits.
    let arm = Arm::default();
    for t in paper_times().filter(|&t| t > 0.0 && (t - 9.0).abs() > 1e-9) {
        let e = paper::ik_path(t);
        let a = e[1] / e[0];
        let paper_theta1 = (a / (1.0 + a * a).sqrt()).asin();
        let theta1 = paper::fk_inputs(t).0[0];
        let expected = if t < 9.0 { theta1 } else { theta1 - PI };
        assert!((paper_theta1 - expected).abs() < 1e-9, "t = {t}: {paper_theta1} vs {expected}");
        let sols = arm.ik(&e).unwrap();
        assert_eq!(sols.len(), 1, "t = {t}: {sols:?}");
        if t > 9.0 {
            assert!(sols.iter().all(|s| (s.q[0] - paper_theta1).abs() > 3.0), "t = {t}");
        }
    }
}

#[test]
fn paper_path_via_ik_path_gives_back_the_fk_inputs() {
    let arm = Arm::default();
    let targets: Vec<Vector3> = paper_times().map(paper::ik_path).collect();
    let q0 = paper::fk_inputs(0.0).0;
    for start in [None, Some(q0.as_slice())] {
        let mut out = vec![Coords::from([f64::NAN; 3]); targets.len()];
        arm.ik_path(&targets, None, start, &mut out).unwrap();
        let mut worst: f64 = 0.0;
        for (k, (q, t)) in out.iter().zip(paper_times()).enumerate() {
            let err = q_err(q, paper::fk_inputs(t).0.as_slice());
            assert!(err <= PATH_TOL, "k = {k}, t = {t}: {q:?} error {err}");
            worst = worst.max(err);
        }
        eprintln!("paper path via ik_path (q0 given: {}): worst error {worst:e}", start.is_some());
    }
}

#[test]
fn ik_of_fk_round_trip_reference_modes() {
    let arm = Arm::default();
    let mut rng = Rng::new(0x1b2c_3d4e);
    let (mut worst_fk, mut worst_q): (f64, f64) = (0.0, 0.0);
    let mut n_two = 0;
    for _ in 0..2000 {
        let q = random_q(&arm, &mut rng, 0.05);
        let e = arm.ee_position(&q).unwrap();
        let sols = arm.ik(&e).unwrap_or_else(|err| panic!("q = {q}: {err}"));
        worst_fk = worst_fk.max(check_solutions(&arm, &e, &sols));
        let (s, err) = nearest(&sols, q.as_slice());
        assert!(err <= Q_TOL, "q = {q} not among the solutions (nearest {:?} at {err})", s.q);
        worst_q = worst_q.max(err);
        n_two += (sols.len() > 1) as usize;
    }
    eprintln!("round trip (reference): worst FK {worst_fk:e} m, worst q {worst_q:e}; {n_two} of 2000 with two solutions");
}

#[test]
fn ik_of_fk_round_trip_flipped_modes() {
    use AssemblyMode::*;
    for (m1, m2) in [(Flipped, Reference), (Reference, Flipped), (Flipped, Flipped)] {
        let arm = hydroarm::paper::arm(&Params { loop1_mode: m1, loop2_mode: m2, ..Params::default() }).unwrap();
        let mut rng = Rng::new(0x5eed_0001);
        let (mut worst_fk, mut worst_q): (f64, f64) = (0.0, 0.0);
        for _ in 0..1000 {
            let q = random_q(&arm, &mut rng, 0.05);
            let e = arm.ee_position(&q).unwrap();
            let sols = arm.ik(&e).unwrap_or_else(|err| panic!("{m1:?}/{m2:?} q = {q}: {err}"));
            worst_fk = worst_fk.max(check_solutions(&arm, &e, &sols));
            let (s, err) = nearest(&sols, q.as_slice());
            assert!(err <= Q_TOL, "{m1:?}/{m2:?}: q = {q} not among the solutions (nearest {:?} at {err})", s.q);
            worst_q = worst_q.max(err);
            let want = Some(if m2 == Flipped { Elbow::Negative } else { Elbow::Positive });
            assert_eq!(s.elbow, want);
        }
        eprintln!("round trip ({m1:?}, {m2:?}): worst FK {worst_fk:e} m, worst q {worst_q:e}");
    }
}

#[test]
fn ik_path_follows_theta1_past_pi_when_the_limits_allow() {
    // Slew limits wider than a turn: the path θ1 = 0 → 6 rad must come back
    // unwrapped (no 2π jump), while plain ik picks the representative nearest 0.
    let arm = hydroarm::paper::arm(&Params { theta1_min: -7.0, theta1_max: 7.0, ..Params::default() }).unwrap();
    let qs: Vec<Vector3> = (0..=600).map(|k| Vector3::new(0.01 * k as f64, 0.15 + 1e-4 * k as f64, 0.3 - 2e-4 * k as f64)).collect();
    let targets: Vec<Vector3> = qs.iter().map(|q| arm.ee_position(q).unwrap()).collect();
    let mut out = vec![Coords::zeros(3); qs.len()];
    arm.ik_path(&targets, None, None, &mut out).unwrap();
    let worst = qs.iter().zip(&out).map(|(a, b)| b.max_abs_diff(a)).fold(0.0, f64::max);
    assert!(worst <= Q_TOL, "worst |q - q_true| = {worst}");
    let last = arm.ik(targets.last().unwrap()).unwrap();
    assert!(last.iter().all(|s| s.q[0].abs() <= PI), "{last:?}");
    assert!(last.iter().any(|s| (s.q[0] - (6.0 - 2.0 * PI)).abs() < Q_TOL), "{last:?}");
}

/// A configuration of the paper's arm with E on the slew axis (ρE = 0),
/// found by bisection on d7 at d4 = 0.12.
fn on_axis_q() -> Vector3 {
    let arm = Arm::default();
    let rho = |d7: f64| arm.ee_position(&Vector3::new(0.0, 0.12, d7)).unwrap()[0];
    let (mut lo, mut hi) = (0.1, 0.4);
    assert!(rho(lo) * rho(hi) < 0.0, "rho_E({lo}) = {}, rho_E({hi}) = {}", rho(lo), rho(hi));
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if rho(mid) * rho(lo) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Vector3::new(0.0, 0.12, 0.5 * (lo + hi))
}

#[test]
fn limits_are_closed_intervals() {
    // States exactly on the stroke and slew limits are solutions (rounding
    // may put the recomputed value a hair outside); a state 1e-6 beyond a
    // limit is not.
    let arm = Arm::default();
    let p = hydroarm::paper::Params::of(&arm).unwrap().clone();
    for q in [
        Vector3::new(p.theta1_max, p.d4_min, p.d7_max),
        Vector3::new(p.theta1_min, p.d4_min, p.d7_min),
        Vector3::new(p.theta1_max, 0.2, p.d7_min),
    ] {
        let e = arm.ee_position(&q).unwrap();
        let sols = arm.ik(&e).unwrap_or_else(|err| panic!("q = {q}: {err}"));
        check_solutions(&arm, &e, &sols);
        assert!(sols.iter().any(|s| s.q.max_abs_diff(&q) <= Q_TOL), "q = {q}: {sols:?}");
    }
    let beyond = [
        (Vector3::new(p.theta1_max + 1e-6, 0.2, 0.2), Unreachable::SlewRange),
        (Vector3::new(p.theta1_min - 1e-6, 0.2, 0.2), Unreachable::SlewRange),
        (Vector3::new(0.3, p.d4_min - 1e-6, 0.2), Unreachable::StrokeLimits),
        (Vector3::new(0.3, 0.2, p.d7_min - 1e-6), Unreachable::StrokeLimits),
        (Vector3::new(0.3, 0.2, p.d7_max + 1e-6), Unreachable::StrokeLimits),
    ];
    for (q, want) in beyond {
        let e = arm.ee_position(&q).unwrap();
        let (why, msg) = unreachable_reason(arm.ik(&e));
        assert_eq!(why, want, "q = {q}: {msg}");
    }
}

#[test]
fn ik_near_keeps_the_previous_theta1_on_the_slew_axis() {
    let arm = Arm::default();
    let q = on_axis_q();
    let e = arm.ee_position(&q).unwrap();
    let e_axis = Vector3::new(0.0, 0.0, e[2]);
    assert!(e[0].abs() < 1e-15, "rho_E = {}", e[0]);
    for theta1 in [-2.0, 0.3, 1.7] {
        let prev = Vector3::new(theta1, 0.13, q[2] - 0.01);
        let s = arm.ik_near(&e_axis, None, &prev).unwrap();
        assert_eq!(s.q[0], theta1);
        assert!((s.q[1] - q[1]).abs() < 1e-9 && (s.q[2] - q[2]).abs() < 1e-9, "{:?} vs {q}", s.q);
        assert!((arm.ee_position(&s.q).unwrap() - e_axis).amax() < 1e-12);
    }
}

#[test]
fn ik_near_continues_the_branch() {
    // Two solutions exist where both sides of the slew axis are inside the
    // limits; ik_near must stay on the side it came from.
    let arm = Arm::default();
    let mut rng = Rng::new(42);
    let mut seen = 0;
    for _ in 0..4000 {
        let q = random_q(&arm, &mut rng, 0.05);
        let e = arm.ee_position(&q).unwrap();
        let sols = arm.ik(&e).unwrap();
        if sols.len() < 2 {
            continue;
        }
        seen += 1;
        for s in sols.iter() {
            let prev = Vector3::new(s.q[0] + 0.01, s.q[1] - 0.002, s.q[2] + 0.003);
            let n = arm.ik_near(&e, None, &prev).unwrap();
            assert_eq!(n.q, s.q);
            assert_eq!((n.reach, n.elbow), (s.reach, s.elbow));
        }
    }
    assert!(seen > 0, "no target with two solutions sampled");
}

#[test]
fn error_out_of_reach() {
    let arm = Arm::default();
    // Farther from B than l2 + l5 = 1.8 m, and nearer than |l5 - l2| = 0.6 m.
    for e in [Vector3::new(1.5, -1.25, 0.2), Vector3::new(0.1, 0.2, 0.9)] {
        let (why, msg) = unreachable_reason(arm.ik(&e));
        assert_eq!(why, Unreachable::OutOfReach, "{msg}");
        assert_names_target(&msg, &e, why);
        let (why, _) = unreachable_reason(arm.ik_near(&e, None, &Vector3::new(0.0, 0.1, 0.1)));
        assert_eq!(why, Unreachable::OutOfReach);
    }
}

#[test]
fn error_stroke_limits() {
    let arm = Arm::default();
    // d7 = 0.6 is inside loop 2's assembly domain [0, 0.8] but beyond
    // d7_max = 0.4; d7 = 0.05 is below d7_min = 0.1.
    for q in [Vector3::new(0.4, 0.2, 0.6), Vector3::new(-0.4, 0.15, 0.05)] {
        let e = arm.ee_position(&q).unwrap();
        let (why, msg) = unreachable_reason(arm.ik(&e));
        assert_eq!(why, Unreachable::StrokeLimits, "{msg}");
        assert_names_target(&msg, &e, why);
    }
}

#[test]
fn error_slew_range() {
    let arm = Arm::default();
    // θ1 = 3.0 > theta1_max = 5π/6; the other side of the axis would need
    // strokes outside the limits.
    let q = Vector3::new(3.0, 0.15, 0.2);
    let e = arm.ee_position(&q).unwrap();
    let (why, msg) = unreachable_reason(arm.ik(&e));
    assert_eq!(why, Unreachable::SlewRange, "{msg}");
    assert_names_target(&msg, &e, why);
    // The same target is reachable once the limits allow θ1 = 3.
    let wide = hydroarm::paper::arm(&Params { theta1_max: 3.1, ..Params::default() }).unwrap();
    assert!(wide.ik(&e).unwrap().iter().any(|s| s.q.max_abs_diff(&q) < Q_TOL));
}

#[test]
fn error_assembly_mode() {
    let arm = Arm::default();
    for p in [
        Params { loop1_mode: AssemblyMode::Flipped, ..Params::default() },
        Params { loop2_mode: AssemblyMode::Flipped, ..Params::default() },
    ] {
        let flipped = hydroarm::paper::arm(&p).unwrap();
        let q = Vector3::new(0.5, 0.15, 0.25);
        let e = flipped.ee_position(&q).unwrap();
        let (why, msg) = unreachable_reason(arm.ik(&e));
        assert_eq!(why, Unreachable::AssemblyMode, "{msg}");
        assert_names_target(&msg, &e, why);
        assert!(flipped.ik(&e).unwrap().iter().any(|s| s.q.max_abs_diff(&q) < Q_TOL));
    }
}

#[test]
fn error_on_slew_axis() {
    let arm = Arm::default();
    let q = on_axis_q();
    let e = Vector3::new(0.0, 0.0, arm.ee_position(&q).unwrap()[2]);
    let (why, msg) = unreachable_reason(arm.ik(&e));
    assert_eq!(why, Unreachable::OnSlewAxis, "{msg}");
    assert_names_target(&msg, &e, why);
    // A path cannot start there without q0.
    let mut out = [Coords::zeros(3); 1];
    let err = arm.ik_path(&[e], None, None, &mut out).unwrap_err();
    assert_eq!(err.index, 0);
    assert!(matches!(err.error, Error::Unreachable { why: Unreachable::OnSlewAxis, .. }), "{err}");
}

#[test]
fn error_non_finite_target() {
    let arm = Arm::default();
    for (i, v) in [(0, f64::NAN), (1, f64::INFINITY), (2, f64::NEG_INFINITY)] {
        let mut e = Vector3::new(-0.4, 0.1, 1.3);
        e[i] = v;
        let err = arm.ik(&e).unwrap_err();
        assert!(
            matches!(err, Error::NonFinite { name: "target", index, value } if index == i && value.to_bits() == v.to_bits()),
            "{err:?}"
        );
        let msg = err.to_string();
        assert!(msg.contains(&format!("target[{i}]")) && msg.contains(&format!("{v}")), "{msg}");
        assert!(matches!(arm.ik_near(&e, None, &Vector3::new(0.0, 0.1, 0.1)), Err(Error::NonFinite { name: "target", .. })));
    }
    let err = arm.ik_near(&paper::ik_path(1.0), None, &Vector3::new(0.0, f64::NAN, 0.1)).unwrap_err();
    assert!(matches!(err, Error::NonFinite { name: "previous_q", index: 1, .. }), "{err:?}");
}

#[test]
fn ik_path_error_names_the_failing_index() {
    let arm = Arm::default();
    let mut targets: Vec<Vector3> = (0..10).map(|k| paper::ik_path(k as f64)).collect();
    targets[6] = Vector3::new(3.0, 0.0, 0.7);
    let mut out = vec![Coords::zeros(3); targets.len()];
    let err = arm.ik_path(&targets, None, None, &mut out).unwrap_err();
    assert_eq!(err.index, 6);
    assert!(matches!(err.error, Error::Unreachable { why: Unreachable::OutOfReach, .. }), "{err}");
    assert!(err.to_string().contains("path point 6"), "{err}");
    // The points before it are solved.
    for (k, q) in out.iter().enumerate().take(6) {
        assert!(q_err(q, paper::fk_inputs(k as f64).0.as_slice()) <= PATH_TOL, "k = {k}: {q:?}");
    }
    targets[6] = Vector3::new(f64::NAN, 0.0, 0.7);
    let err = arm.ik_path(&targets, None, None, &mut out).unwrap_err();
    assert_eq!(err.index, 6);
    assert!(matches!(err.error, Error::NonFinite { name: "target", index: 0, .. }), "{err}");
    // An output slice of the wrong length is refused before anything is solved.
    let err = arm.ik_path(&targets, None, None, &mut out[..4]).unwrap_err();
    assert_eq!(err.index, 4);
    assert!(matches!(err.error, Error::InvalidOption { name: "out.len()", .. }), "{err}");
}

/// Inverse kinematics of every preset and random arm of the class
/// ([`crate::arms`]).
mod general {
    //! Inverse kinematics against forward kinematics.

    use crate::arms::{all_cases, arm_size, draw_range, full, random_q, random_q_inside, wrap, Rng, Worst};
    use hydroarm::{Arm, Method};

    /// |a − b|∞ in q, the slew compared modulo 2π.
    /// Euclidean distance in q, the slew modulo 2π: the metric `ik_near`
    /// promises ("the nearest in q"); near an elbow's straight pose two
    /// branches lie close and the max-norm may order them otherwise.
    fn q_dist_l2(arm: &Arm, a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).enumerate().map(|(i, (x, y))| if arm.slews() && i == 0 { wrap(x - y) } else { x - y }).map(|d| d * d).sum::<f64>().sqrt()
    }

    fn q_dist(arm: &Arm, a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).enumerate().map(|(i, (x, y))| if arm.slews() && i == 0 { wrap(x - y).abs() } else { (x - y).abs() }).fold(0.0, f64::max)
    }

    /// For the chains with a closed form (one or two links by `ik`, three
    /// links by `ik_with_pitch`): the q that FK maps to the target is among the
    /// solutions (1e-9), and every branch returned maps back onto the target
    /// (1e-9 of the arm's size, and the pitch to 1e-9 rad), within the limits,
    /// with z equal to the closure's.
    #[test]
    fn ik_of_fk_every_branch() {
        let (np, nr) = (1000, if full() { 1000 } else { 25 });
        let mut wq = Worst::new("IK ∘ FK: nearest solution to the original q", 1e-9);
        let mut we = Worst::new("FK of every IK branch vs target / size", 1e-9);
        let mut branches = 0;
        for (ci, c) in all_cases().iter().enumerate() {
            let k = c.arm.links();
            if k > 3 {
                continue;
            }
            let mut rng = Rng::new(6000 + ci as u64);
            let count = if c.preset { np } else { nr };
            let size = arm_size(&c.arm);
            for _ in 0..count {
                let q = random_q(&c.arm, &mut rng, 0.05).unwrap();
                let e = c.arm.ee_position(&q).unwrap();
                let pitch = c.arm.tool_pitch(&q).unwrap();
                let sols = if k == 3 { c.arm.ik_with_pitch(&e, pitch) } else { c.arm.ik(&e) }.unwrap_or_else(|err| panic!("{}: IK of FK({q:?}) failed: {err}", c.name));
                let best = sols.iter().map(|s| q_dist(&c.arm, &s.q, &q)).fold(f64::INFINITY, f64::min);
                wq.add(best, || format!("{} q = {q:?}: {} solutions", c.name, sols.len()));
                for s in sols.iter() {
                    branches += 1;
                    assert_eq!(s.method, Method::ClosedForm);
                    let e2 = c.arm.ee_position(&s.q).unwrap();
                    let mut err = (e2 - e).amax() / size;
                    if k == 3 {
                        err = err.max(wrap(c.arm.tool_pitch(&s.q).unwrap() - pitch).abs());
                    }
                    we.add(err, || format!("{} q = {q:?} branch {:?}", c.name, s.q));
                    for i in 0..c.arm.n() {
                        let (lo, hi) = c.arm.coordinate_limits(i).unwrap();
                        assert!(s.q[i] >= lo - 1e-9 && s.q[i] <= hi + 1e-9, "{}: branch {:?} outside the limits", c.name, s.q);
                    }
                    let z = c.arm.closure(&s.q).unwrap().z;
                    assert_eq!(z.as_slice(), s.z.as_slice(), "{}: IkSolution.z is not the closure's", c.name);
                }
            }
        }
        println!("[general] IK branches checked: {branches}");
        wq.finish();
        we.finish();
    }

    /// `ik_near` from a start 1 % of each range off (inside the limits) the q
    /// that FK maps to the target (q at least 5 % of each range inside its
    /// limits): for chains with a closed form it returns that q (1e-9); for the
    /// damped-least-squares chains (three links without a pitch, four links
    /// with or without) it converges onto the target (1e-9 of the size, pitch
    /// 1e-9 rad) to a q near the start (within 50 times the offset; the chain
    /// is redundant, so not necessarily the original q).
    #[test]
    fn ik_near_from_a_nearby_start() {
        let (np, nr) = (300, if full() { 1000 } else { 25 });
        let mut wc = Worst::new("ik_near (closed form) vs original q", 1e-9);
        let mut wd = Worst::new("ik_near (damped least squares): FK vs target / size", 1e-9);
        let mut wn = Worst::new("ik_near (damped least squares): |q − q_orig| / offset", 50.0);
        let mut other_branch = 0;
        for (ci, c) in all_cases().iter().enumerate() {
            let k = c.arm.links();
            let mut rng = Rng::new(7000 + ci as u64);
            let count = if c.preset { np } else { nr };
            let size = arm_size(&c.arm);
            for _ in 0..count {
                // 5 % inside the limits: a damped least-squares path that runs into
                // a stroke limit stalls (found_bugs.rs, bug 2).
                let q = random_q_inside(&c.arm, &mut rng, 0.05, 0.05).unwrap();
                let e = c.arm.ee_position(&q).unwrap();
                let pitch = c.arm.tool_pitch(&q).unwrap();
                let mut start = q;
                let mut offset = 0.0f64;
                for i in 0..c.arm.n() {
                    let (lo, hi) = draw_range(&c.arm, i);
                    let mut d = 0.01 * (hi - lo) * rng.sign();
                    // The start stays inside the limits.
                    if !(lo..=hi).contains(&(start[i] + d)) {
                        d = -d;
                    }
                    start[i] += d;
                    offset = offset.max(d.abs());
                }
                let cases: &[Option<f64>] = match k {
                    1 | 2 => &[None],
                    3 => &[Some(pitch), None],
                    _ => &[Some(pitch), None],
                };
                for &p in cases {
                    let s = c.arm.ik_near(&e, p, &start).unwrap_or_else(|err| panic!("{}: ik_near({e:?}, {p:?}) from {start:?} (q = {q:?}) failed: {err}", c.name));
                    match s.method {
                        Method::ClosedForm => {
                            // The nearest branch to the start: q itself, unless
                            // another branch is nearer (two strokes can give the
                            // same joint angle near a four-bar's toggle).
                            let (ds, dq) = (q_dist_l2(&c.arm, &s.q, &start), q_dist_l2(&c.arm, &q, &start));
                            if q_dist(&c.arm, &s.q, &q) > 1e-9 {
                                assert!(ds <= dq + 1e-12, "{}: ik_near returned {:?}, farther from the start than q = {q:?}", c.name, s.q);
                                let e2 = c.arm.ee_position(&s.q).unwrap();
                                assert!((e2 - e).amax() <= 1e-9 * size, "{}: ik_near's other branch is off the target", c.name);
                                other_branch += 1;
                            } else {
                                wc.add(q_dist(&c.arm, &s.q, &q), || format!("{} q = {q:?}", c.name));
                            }
                        }
                        Method::DampedLeastSquares { .. } => {
                            let mut err = (c.arm.ee_position(&s.q).unwrap() - e).amax() / size;
                            if let Some(p) = p {
                                err = err.max(wrap(c.arm.tool_pitch(&s.q).unwrap() - p).abs());
                            }
                            wd.add(err, || format!("{} q = {q:?} pitch {p:?} from {start:?}", c.name));
                            wn.add(q_dist(&c.arm, &s.q, &q) / offset, || format!("{} q = {q:?} pitch {p:?} from {start:?}", c.name));
                        }
                    }
                }
            }
        }
        println!("[general] ik_near (closed form): {other_branch} starts were nearer another branch than the original q");
        wc.finish();
        wd.finish();
        wn.finish();
    }
}
