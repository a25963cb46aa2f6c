//! Property tests (proptest, with shrinking) over random valid parameter sets
//! and states, and over random invalid input.
//!
//! Valid side: closure and kinematics round trips, inverse ∘ forward
//! dynamics, M̄ symmetric positive definite, energy = ½ q̇ᵀM̄q̇, Kane route =
//! matrix route, parameter files round trip exactly.
//!
//! Invalid side (NaN, ±inf, huge and tiny values, strokes outside the
//! assembly domain, dead points, bad parameters, garbage files): every public
//! function returns an error or a documented flag, never panics, and never
//! hands out a non-finite number as a result; an error names the bad input.
//!
//! Each property runs [`DEFAULT_CASES`] cases by default (a few seconds in
//! all); `PROPTEST_CASES=N` runs N instead, e.g.
//! `PROPTEST_CASES=20000 cargo test -q --test core properties`.
//! Failures print the shrunk input; a bug found this way is pinned as a named
//! test in `tests/rust/found_bugs.rs`.
use crate::common::{dm, dv, min_sin_mu, paper_points, sm, usable_range, v3, v4};
use hydroarm::check_route::wrap_angle;
use hydroarm::nalgebra::{self, Matrix3, SVector};
use hydroarm::{AssemblyMode, Arm, Coords, Error, LoopRef, Name, Params, Triangle, Vector3};
use proptest::prelude::*;

type Vector4 = SVector<f64, 4>;
type Vector7 = SVector<f64, 7>;
use proptest::test_runner::{Config, TestCaseError};

/// Cases per property when `PROPTEST_CASES` is not set.
const DEFAULT_CASES: u32 = 96;

pub(crate) fn config() -> Config {
    // Config::default() reads PROPTEST_CASES; only override when it is unset.
    let mut c = Config::default();
    if std::env::var_os("PROPTEST_CASES").is_none() {
        c.cases = DEFAULT_CASES;
    }
    // Failures are pinned as named tests instead of regression files.
    c.failure_persistence = None;
    c.max_global_rejects = 100_000;
    c
}

// ---------------------------------------------------------------- finiteness

pub use crate::finite::Finite;

/// Fails the case if `r` is `Ok` with a non-finite number in it.
fn ok_finite<T: Finite + std::fmt::Debug>(what: &str, r: &hydroarm::Result<T>) -> Result<(), TestCaseError> {
    if let Ok(v) = r {
        prop_assert!(v.finite(), "{what} returned Ok with a non-finite number: {v:?}");
    }
    Ok(())
}

/// Functions known to hand out non-finite numbers as `Ok` (bugs pinned in
/// tests/rust/found_bugs.rs). The default properties check them only for
/// panics; the `*_strict` properties (ignored until the fixes land) check
/// them fully. Remove a name here once its bug is fixed.
const KNOWN_NONFINITE: &[&str] = &[];

/// Runs `f`, turning a panic into a test failure that names the call.
fn no_panic<T>(what: &str, f: impl FnOnce() -> T) -> Result<T, TestCaseError> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
        .map_err(|e| {
            let msg = e.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| e.downcast_ref::<String>().cloned());
            TestCaseError::fail(format!("{what} panicked: {}", msg.unwrap_or_default()))
        })
}

/// The same arm in other assembly modes: the general core has no
/// `closure_in_modes`, a mode being part of the description (each
/// triangle's side), so the other modes are the arm rebuilt with them.
pub(crate) fn in_modes(arm: &Arm, m1: AssemblyMode, m2: AssemblyMode) -> Arm {
    let p = hydroarm::paper::Params::of(&arm).expect("an arm of the paper's parameters").clone();
    hydroarm::paper::arm(&Params { loop1_mode: m1, loop2_mode: m2, ..p }).expect("the mirror image of a valid arm is valid")
}

/// The paper's rods (mass, length): boom, barrels, rods and arm.
fn rods(p: &Params) -> [(&'static str, f64, f64); 6] {
    [("2", p.m2, p.l2), ("3", p.m3, p.l3), ("4", p.m4, p.l4), ("5", p.m5, p.l5), ("6", p.m6, p.l6), ("7", p.m7, p.l7)]
}

/// s = (q, z) of the paper's arm.
fn s_from(q: &Vector3, z: &[f64]) -> Vector7 {
    Vector7::from_iterator(q.iter().chain(z).copied())
}

/// Every public function of an arm on one set of inputs: none panics, each
/// result is an error or finite. The matrix-route functions of an arbitrary
/// s (`residual`, `phi_s`, `*_full`) are only required not to panic here
/// (they check only the length and finiteness of s; see
/// `infallible_functions_are_finite_for_finite_input`).
#[allow(unused_must_use, clippy::too_many_arguments)]
pub(crate) fn exercise_everything(
    arm: &Arm,
    q: &Vector3,
    qd: &Vector3,
    qdd: &Vector3,
    tau: &Vector3,
    z0: &Vector4,
    target: &Vector3,
    strict: bool,
) -> Result<(), TestCaseError> {
    let checked = |name: &str| strict || !KNOWN_NONFINITE.contains(&name);
    // Every offending function is reported, not just the first.
    let mut bad: Vec<String> = Vec::new();
    macro_rules! check {
        ($name:literal, $e:expr) => {{
            let r = no_panic($name, || $e)?;
            if checked($name) {
                if let Err(e) = ok_finite($name, &r) {
                    bad.push(e.to_string());
                }
            }
            r
        }};
    }
    let cl = check!("closure", arm.closure(q));
    for m1 in [AssemblyMode::Reference, AssemblyMode::Flipped] {
        for m2 in [AssemblyMode::Reference, AssemblyMode::Flipped] {
            let other = no_panic("Arm::new in other modes", || in_modes(arm, m1, m2))?;
            check!("closure in other modes", other.closure(q));
        }
    }
    check!("closure_newton", arm.closure_newton(q, z0, 1e-12, 50));
    check!("points", arm.points(q));
    check!("point", arm.point(q, "E"));
    check!("ee_position", arm.ee_position(q));
    check!("tool_pitch", arm.tool_pitch(q));
    check!("pose", arm.pose(q));
    check!("ee_jacobian", arm.ee_jacobian(q));
    check!("ee_velocity", arm.ee_velocity(q, qd));
    check!("ee_jacobian_dot", arm.ee_jacobian_dot(q, qd));
    check!("ee_acceleration", arm.ee_acceleration(q, qd, qdd));
    check!("inverse_dynamics", arm.inverse_dynamics(q, qd, qdd));
    check!("forward_dynamics", arm.forward_dynamics(q, qd, tau));
    check!("constraint_forces", arm.constraint_forces(q, qd, qdd));
    check!("pin_forces", arm.pin_forces(q, qd, qdd));
    check!("mass_matrix", arm.mass_matrix(q));
    check!("coriolis", arm.coriolis(q, qd));
    check!("gravity", arm.gravity(q));
    check!("energy", arm.energy(q, qd));
    check!("projected", arm.projected(q, qd));
    check!("z_velocity", arm.z_velocity(q, qd));
    check!("z_acceleration", arm.z_acceleration(q, qd, qdd));
    check!("dz_dq", arm.dz_dq(q));
    check!("r_matrix", arm.r_matrix(q));
    check!("r_dot_qd", arm.r_dot_qd(q, qd));
    if let Ok(cl) = cl {
        let pts = no_panic("points_at", || arm.points_at(&cl))?;
        if !pts.finite() && checked("points_at") {
            bad.push(format!("points_at of a closure that succeeded is not finite: {pts:?}"));
        }
        let s = cl.s();
        no_panic("residual", || arm.residual(&s))?;
        no_panic("phi_s", || arm.phi_s(&s))?;
    }
    // Inverse kinematics of an arbitrary target, of the end effector at q,
    // and along a path through both.
    let e = arm.ee_position(q).unwrap_or(*target);
    for t in [target, &e] {
        check!("ik", arm.ik(t));
        check!("ik_near", arm.ik_near(t, None, q));
        check!("ik_near", arm.ik_near(t, None, &Vector3::new(z0[0], z0[1], z0[2])));
        // Two links: the pitch is not free, an error.
        let r = no_panic("ik_with_pitch", || arm.ik_with_pitch(t, z0[3]))?;
        prop_assert!(matches!(r, Err(Error::InvalidOption { name: "pitch", .. }) | Err(Error::NonFinite { .. })), "{r:?}");
    }
    let path = [e, *target, e, Vector3::new(target[0], e[1], e[2])];
    let mut out = [Coords::zeros(3); 4];
    for q0 in [None, Some(q.as_slice())] {
        let r = no_panic("ik_path", || arm.ik_path(&path, None, q0, &mut out))?;
        let solved = match &r {
            Ok(()) => path.len(),
            Err(e) => e.index,
        };
        if solved > out.len() || out[..solved].iter().any(|v| !v.finite()) {
            bad.push(format!("ik_path solved {solved} points, out = {out:?}"));
        }
    }
    let r = no_panic("ik_path", || arm.ik_path(&path, None, None, &mut out[..3]))?;
    prop_assert!(matches!(&r, Err(e) if matches!(e.error, Error::InvalidOption { .. })), "{r:?}");

    let s = s_from(q, z0.as_slice());
    let sd = Vector7::from([qd[0], qd[1], qd[2], qdd[0], qdd[1], qdd[2], tau[0]]);
    no_panic("residual", || arm.residual(&s))?;
    no_panic("phi_s", || arm.phi_s(&s))?;
    no_panic("phi_s_dot_sd", || arm.phi_s_dot_sd(&s, &sd))?;
    no_panic("mass_matrix_full", || arm.mass_matrix_full(&s))?;
    no_panic("coriolis_full", || arm.coriolis_full(&s, &sd))?;
    no_panic("gravity_full", || arm.gravity_full(&s))?;
    for k in 0..3 {
        no_panic("assembly_domain", || arm.assembly_domain(k))?;
    }
    // The rods' inertias m·l²/12 of an accepted arm are finite (the old
    // `Arm::rod_inertia`; the general core derives them from each body).
    if let Some(p) = hydroarm::paper::Params::of(&arm) {
        for (i, m, l) in rods(&p) {
            let j = m * l * l / 12.0;
            if !j.is_finite() && checked("rod_inertia") {
                bad.push(format!("rod inertia m{i}·l{i}²/12 = {j} for an arm that Arm::new accepted"));
            }
        }
    }
    prop_assert!(bad.is_empty(), "{}", bad.join("\n"));
    Ok(())
}

// ---------------------------------------------------------------- strategies

/// A random parameter set well inside the model's sensible range: lengths
/// from a few cm to a metre or so, masses 0..150 kg (boom and arm ≥ 5 kg),
/// g in [0, 25], both assembly modes, random margins; l10 + l11 = l1 and
/// l23 + l21 = l2 hold by construction, and each stroke range overlaps its
/// loop's assembly domain by at least a third of the domain.
///
/// The general core adds a rule of the arm description that the paper's
/// flat parameters did not have: a cylinder's barrel and rod (slender rods
/// of lengths l3, l4 and l6, l7) must fit its travel, each no longer than
/// the shortest pin-to-pin length (l4 ≤ l3 + d4_min) and together at least
/// the longest (l4 ≥ d4_max). So the rods' lengths are drawn inside that
/// interval, and sets whose interval is empty (a stroke range longer than
/// its barrel, l3 < d4_max − d4_min) are left out (about a third).
pub(crate) fn valid_params() -> impl Strategy<Value = Params> {
    let loop1 = (0.15f64..0.6, 0.1f64..0.45, 0.15f64..0.6, 0.35f64..0.85, 0.0f64..1.0);
    let loop2 = (0.1f64..0.4, 0.25f64..0.6, 0.3f64..1.0, 0.0f64..0.6, 0.35f64..0.85, 0.0f64..1.0);
    let masses = (5.0f64..150.0, 5.0f64..150.0, prop::array::uniform5(0.0f64..40.0), 0.0f64..25.0);
    let limits = (prop::array::uniform4(0.0f64..1.0), 0.3f64..3.1, 0.3f64..3.1, 1e-4f64..0.05, any::<(bool, bool)>());
    (loop1, loop2, masses, limits).prop_map(
        |(
            (l10, l11, l22, f3, f4),
            (l23, l21, l51, l52, f6, f7),
            (m2, m5, [m1, m3, m4, m6, m7], g),
            ([a4, b4, a7, b7], th_lo, th_hi, margin, (flip1, flip2)),
        )| {
            // Cylinder barrels as a fraction of the longest triangle side,
            // so that each loop closes for some positive cylinder length.
            let l3 = f3 * (l11 + l22);
            let l6 = f6 * (l51 + l21);
            let (lo1, hi1) = ((l11 - l22).abs() - l3, l11 + l22 - l3);
            let (lo2, hi2) = ((l51 - l21).abs() - l6, l51 + l21 - l6);
            // Stroke limits: the lower one inside the domain's lower part
            // (never below 0), the upper one around the domain's upper end
            // (on either side of it, as in the paper).
            let stroke = |lo: f64, hi: f64, a: f64, b: f64| {
                let lo0 = lo.max(0.0);
                let w = hi - lo0;
                (lo0 + 0.3 * a * w, hi + (b - 0.5) * 0.4 * w)
            };
            let (d4_min, d4_max) = stroke(lo1, hi1, a4, b4);
            let (d7_min, d7_max) = stroke(lo2, hi2, a7, b7);
            // The rods: between the longest stroke and the shortest
            // pin-to-pin length (empty intervals are filtered out below).
            let l4 = d4_max + f4 * (l3 + d4_min - d4_max);
            let l7 = d7_max + f7 * (l6 + d7_min - d7_max);
            let mode = |f| if f { AssemblyMode::Flipped } else { AssemblyMode::Reference };
            Params {
                l1: l10 + l11,
                l10,
                l11,
                l2: l23 + l21,
                l21,
                l22,
                l23,
                l3,
                l4,
                l5: l51 + l52,
                l51,
                l6,
                l7,
                m1: m1 * 3.0,
                m2,
                m3,
                m4,
                m5,
                m6,
                m7,
                g,
                theta1_min: -th_lo,
                theta1_max: th_hi,
                d4_min,
                d4_max,
                d7_min,
                d7_max,
                dead_point_margin: margin,
                loop1_mode: mode(flip1),
                loop2_mode: mode(flip2),
            }
        },
    )
    .prop_filter("a cylinder's rod must fit its travel (l3 >= d4_max - d4_min, l6 >= d7_max - d7_min)", |p| {
        p.l4 <= p.l3 + p.d4_min && p.l4 >= p.d4_max && p.l7 <= p.l6 + p.d7_min && p.l7 >= p.d7_max
    })
}

/// The stroke interval where loop `k` (0-based) both closes and is inside
/// its limits.
fn usable(arm: &Arm, k: usize) -> (f64, f64) {
    usable_range(arm, 1 + k)
}

/// q inside the limits at fractions (a, b, c) of the usable ranges.
pub(crate) fn state_at(arm: &Arm, a: f64, b: f64, c: f64) -> Vector3 {
    let (th_lo, th_hi) = arm.coordinate_limits(0).unwrap();
    let (d4lo, d4hi) = usable(arm, 0);
    let (d7lo, d7hi) = usable(arm, 1);
    Vector3::new(th_lo + a * (th_hi - th_lo), d4lo + b * (d4hi - d4lo), d7lo + c * (d7hi - d7lo))
}

/// |sin μ| of both loops at least this far from a dead point in the valid
/// properties: the round trips are then well conditioned.
const SAFE_SIN_MU: f64 = 0.05;

/// A random valid arm and a q inside its limits, assembly domain and
/// |sin μ| ≥ [`SAFE_SIN_MU`].
pub(crate) fn arm_and_state() -> impl Strategy<Value = (Arm, Vector3)> {
    (valid_params(), 0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0).prop_filter_map(
        "state near a dead point",
        |(p, a, b, c)| {
            let arm = hydroarm::paper::arm(&p).expect("valid_params() gives valid parameters");
            let q = state_at(&arm, a, b, c);
            let cl = arm.closure(&q).ok()?;
            (min_sin_mu(&cl) >= SAFE_SIN_MU).then_some((arm, q))
        },
    )
}

/// Rates of moderate size: θ̇1 in ±2 rad/s, stroke rates in ±0.5 m/s.
fn rates() -> impl Strategy<Value = Vector3> {
    (-2.0f64..2.0, -0.5f64..0.5, -0.5f64..0.5).prop_map(|(a, b, c)| Vector3::new(a, b, c))
}

/// Accelerations of moderate size.
fn accelerations() -> impl Strategy<Value = Vector3> {
    (-5.0f64..5.0, -2.0f64..2.0, -2.0f64..2.0).prop_map(|(a, b, c)| Vector3::new(a, b, c))
}

/// Values that break code: NaN, ±inf, the extremes of f64, values whose
/// square overflows or underflows, signed zeros, and any bit pattern.
pub(crate) fn nasty() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(f64::MAX),
        Just(f64::MIN),
        Just(1e300),
        Just(-1e300),
        Just(1e160),
        Just(-1e160),
        Just(1e-300),
        Just(-1e-300),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        Just(0.0),
        Just(-0.0),
        proptest::num::f64::ANY,
    ]
}

/// A value in [lo, hi) most of the time, a nasty one otherwise.
pub(crate) fn mostly(lo: f64, hi: f64) -> impl Strategy<Value = f64> + Clone {
    prop_oneof![3 => lo..hi, 1 => nasty()]
}

pub(crate) fn vec3(s: impl Strategy<Value = f64> + Clone) -> impl Strategy<Value = Vector3> {
    (s.clone(), s.clone(), s).prop_map(|(a, b, c)| Vector3::new(a, b, c))
}

/// Where to put a stroke relative to its loop's assembly domain.
#[derive(Debug, Clone, Copy)]
pub(crate) enum StrokeAt {
    /// At fraction f of the usable range.
    Inside(f64),
    /// `10^-k` inside the lower or upper end of the domain (near or at a dead point).
    NearEdge(bool, f64),
    /// Exactly on the lower or upper end.
    OnEdge(bool),
    /// `10^k` (k in [-13, 3]) outside the lower or upper end.
    Outside(bool, f64),
    /// A nasty value.
    Nasty(f64),
}

pub(crate) fn stroke_at() -> impl Strategy<Value = StrokeAt> {
    prop_oneof![
        3 => (0.0f64..1.0).prop_map(StrokeAt::Inside),
        2 => (any::<bool>(), 2.0f64..16.0).prop_map(|(u, k)| StrokeAt::NearEdge(u, k)),
        1 => any::<bool>().prop_map(StrokeAt::OnEdge),
        2 => (any::<bool>(), -13.0f64..3.0).prop_map(|(u, k)| StrokeAt::Outside(u, k)),
        1 => nasty().prop_map(StrokeAt::Nasty),
    ]
}

pub(crate) fn place(arm: &Arm, k: usize, at: StrokeAt) -> f64 {
    let (lo, hi) = arm.assembly_domain(k).unwrap();
    let (ulo, uhi) = usable(arm, k);
    match at {
        StrokeAt::Inside(f) => ulo + f * (uhi - ulo),
        StrokeAt::NearEdge(upper, k) => {
            let e = 10f64.powf(-k) * (hi - lo);
            if upper { hi - e } else { lo + e }
        }
        StrokeAt::OnEdge(upper) => {
            if upper { hi } else { lo }
        }
        StrokeAt::Outside(upper, k) => {
            let e = 10f64.powf(k);
            if upper { hi + e } else { lo - e }
        }
        StrokeAt::Nasty(x) => x,
    }
}

/// Any arm the model accepts: the paper's, or a random valid one.
pub(crate) fn any_valid_arm() -> impl Strategy<Value = Arm> {
    prop_oneof![1 => Just(Params::default()), 3 => valid_params()].prop_map(|p| hydroarm::paper::arm(&p).unwrap())
}

// ---------------------------------------------------------------- valid side

proptest! {
    #![proptest_config(config())]

    /// The generator of valid parameter sets only makes valid ones, and they
    /// always leave a usable stroke range on both loops.
    #[test]
    fn random_parameter_sets_are_valid(p in valid_params()) {
        prop_assert!(p.validate().is_ok(), "{:?}", p.validate());
        let arm = hydroarm::paper::arm(&p).unwrap();
        for k in 0..2 {
            let (lo, hi) = usable(&arm, k);
            let (dlo, dhi) = arm.assembly_domain(k).unwrap();
            prop_assert!(hi - lo >= 0.3 * (dhi - dlo.max(0.0)) - 1e-12, "loop {}: usable [{lo}, {hi}]", k + 1);
        }
    }

    /// Closed form: f(s) = 0 to 1e-12 in every assembly mode, the modes have
    /// the signs docs/model.md §6.2 gives them, μ and sin μ are consistent, and
    /// Newton–Raphson from a nearby guess lands on the closed form.
    #[test]
    fn closure_round_trips((arm, q) in arm_and_state(), dz in prop::array::uniform4(-0.1f64..0.1)) {
        for m1 in [AssemblyMode::Reference, AssemblyMode::Flipped] {
            for m2 in [AssemblyMode::Reference, AssemblyMode::Flipped] {
                let moded = in_modes(&arm, m1, m2);
                let cl = moded.closure(&q).unwrap();
                let f = moded.residual(&cl.s()).unwrap();
                prop_assert!(f.amax() <= 1e-12, "|f| = {:e} in modes {m1:?}/{m2:?}", f.amax());
                prop_assert!(cl.z[0].cos() * m1.sign() >= 0.0 && cl.z[2].sin() * m2.sign() >= 0.0);
                prop_assert!((cl.mu[0].sin() - cl.sin_mu[0]).abs() < 1e-12);
                prop_assert!((cl.mu[1].sin() - cl.sin_mu[1]).abs() < 1e-12);
                prop_assert!((cl.mu[0] - wrap_angle(cl.z[0] - cl.z[1])).abs() < 1e-12);
            }
        }
        let cl = arm.closure(&q).unwrap();
        prop_assert_eq!(cl.dead_point, None);
        // A guess well inside Newton's basin: the two assembly modes of a
        // loop lie about 2|μ| apart, so stay a small fraction of |sin μ| away.
        let z0 = v4(&cl.z) + Vector4::from(dz) * (2.0 * min_sin_mu(&cl));
        let nt = arm.closure_newton(&q, &z0, 1e-14, 50).unwrap();
        for k in 0..4 {
            let d = wrap_angle(nt.z[k] - cl.z[k]);
            prop_assert!(d.abs() <= 1e-10, "Newton z[{k}] = {} vs closed form {} (after {} its)", nt.z[k], cl.z[k], nt.iterations);
        }
    }

    /// Forward kinematics against the geometry of docs/model.md §6.2: link and
    /// cylinder lengths, E from its formula, the pose a rigid transform
    /// whose translation is E, J = ∂E/∂q by central differences, Ė = J q̇,
    /// and the Closure's ż matching ∂z/∂q q̇.
    #[test]
    fn kinematics_round_trips((arm, q) in arm_and_state(), qd in rates(), qdd in accelerations()) {
        let p = hydroarm::paper::Params::of(&arm).unwrap().clone();
        let pts = paper_points(&arm, &q);
        let d = |a: Vector3, b: Vector3| (a - b).norm();
        for (name, got, want) in [
            ("|AB|", d(pts.a, pts.b), p.l11),
            ("|BC|", d(pts.b, pts.c), p.l22),
            ("|AC|", d(pts.a, pts.c), p.l3 + q[1]),
            ("|BF|", d(pts.b, pts.f), p.l2),
            ("|BH|", d(pts.b, pts.h), p.l23),
            ("|HF|", d(pts.h, pts.f), p.l21),
            ("|FG|", d(pts.f, pts.g), p.l51),
            ("|HG|", d(pts.h, pts.g), p.l6 + q[2]),
            ("|FE|", d(pts.f, pts.e), p.l5),
        ] {
            prop_assert!((got - want).abs() <= 1e-12, "{name} = {got}, want {want}");
        }
        let cl = arm.closure(&q).unwrap();
        let (t2, t5) = (cl.z[0], cl.z[2]);
        let rho = p.l2 * t2.cos() + p.l5 * (t2 + t5).cos();
        let e = Vector3::new(rho * q[0].cos(), rho * q[0].sin(), p.l1 + p.l2 * t2.sin() + p.l5 * (t2 + t5).sin());
        prop_assert!((arm.ee_position(&q).unwrap() - e).amax() <= 1e-12);
        let h = arm.pose(&q).unwrap();
        let rot = h.fixed_view::<3, 3>(0, 0).into_owned();
        prop_assert!((rot.transpose() * rot - nalgebra::Matrix3::identity()).amax() <= 1e-12);
        prop_assert!((rot.determinant() - 1.0).abs() <= 1e-12);
        prop_assert!((h.fixed_view::<3, 1>(0, 3).into_owned() - e).amax() <= 1e-12);
        let j: Matrix3<f64> = sm(&arm.ee_jacobian(&q).unwrap());
        let step = 1e-6;
        for k in 0..3 {
            let mut qp = q;
            let mut qm = q;
            qp[k] += step;
            qm[k] -= step;
            let fd = (arm.ee_position(&qp).unwrap() - arm.ee_position(&qm).unwrap()) / (2.0 * step);
            let scale = 1f64.max(j.column(k).amax());
            prop_assert!((fd - j.column(k)).amax() <= 1e-5 * scale, "column {k}: {fd} vs {}", j.column(k));
        }
        prop_assert!((arm.ee_velocity(&q, &qd).unwrap() - j * qd).amax() <= 1e-12 * 1f64.max((j * qd).amax()));
        let zd = v4(&arm.z_velocity(&q, &qd).unwrap());
        prop_assert!((zd - sm::<4, 3, 24, 7>(&arm.dz_dq(&q).unwrap()) * qd).amax() <= 1e-12 * 1f64.max(zd.amax()));
        // Φs ṡ = 0 and Φs s̈ + Φ̇s ṡ = 0 along the closed-loop motion.
        let r = dm(&arm.r_matrix(&q).unwrap());
        let s = cl.s();
        let sd = &r * dv(qd.as_slice());
        let sdd = &r * dv(qdd.as_slice()) + dv(&arm.r_dot_qd(&q, &qd).unwrap());
        let phi = arm.phi_s(&s).unwrap();
        prop_assert!((&phi * &sd).amax() <= 1e-10 * 1f64.max(sd.amax()));
        prop_assert!((&phi * &sdd + arm.phi_s_dot_sd(&s, sd.as_slice()).unwrap()).amax() <= 1e-9 * 1f64.max(sdd.amax()).max(sd.amax().powi(2)));
    }

    /// IK ∘ FK: the end effector at q solves back to q (to 1e-9), every
    /// solution puts the end effector on the target (to 1e-10) inside the
    /// limits and the configured modes, and `ik_near` from q gives q.
    #[test]
    fn inverse_kinematics_of_forward_kinematics((arm, q) in arm_and_state()) {
        let p = hydroarm::paper::Params::of(&arm).unwrap().clone();
        let e = arm.ee_position(&q).unwrap();
        // Off the slew axis, where θ1 is determined and well conditioned.
        prop_assume!(e[0].hypot(e[1]) >= 0.05);
        let sols = arm.ik(&e).unwrap();
        prop_assert!(!sols.is_empty() && sols.len() <= hydroarm::IkSolutions::CAPACITY);
        let dist = |a: &[f64]| {
            Vector3::new(wrap_angle(a[0] - q[0]), a[1] - q[1], a[2] - q[2]).amax()
        };
        let best = sols.iter().map(|s| dist(&s.q)).fold(f64::INFINITY, f64::min);
        prop_assert!(best <= 1e-9, "no IK solution within 1e-9 of q = {q}: nearest at {best:e}, {sols:?}");
        for s in sols.iter() {
            let back = arm.ee_position(&s.q).unwrap();
            prop_assert!((back - e).amax() <= 1e-10, "solution {:?} puts E at {back}, target {e}", s.q);
            prop_assert_eq!(s.z, arm.closure(&s.q).unwrap().z);
            let tol = 1e-9;
            prop_assert!(s.q[0] >= p.theta1_min - tol && s.q[0] <= p.theta1_max + tol);
            prop_assert!(s.q[1] >= p.d4_min - tol && s.q[1] <= p.d4_max + tol);
            prop_assert!(s.q[2] >= p.d7_min - tol && s.q[2] <= p.d7_max + tol);
            prop_assert!(s.z[0].cos() * p.loop1_mode.sign() >= -1e-12 && s.z[2].sin() * p.loop2_mode.sign() >= -1e-12);
        }
        let near = arm.ik_near(&e, None, &q).unwrap();
        prop_assert!(dist(&near.q) <= 1e-9, "ik_near from q = {q} gave {:?}", near.q);
    }

    /// ik_path over the forward kinematics of a straight line in q gives
    /// the line back.
    #[test]
    fn ik_path_of_a_fk_path_gives_it_back((arm, q) in arm_and_state(), (_, q2) in arm_and_state()) {
        // q2's fractions reused on this arm: a second state of it.
        let p = hydroarm::paper::Params::of(&arm).unwrap().clone();
        let (lo4, hi4) = usable(&arm, 0);
        let (lo7, hi7) = usable(&arm, 1);
        let frac = |x: f64| x.fract().abs();
        let q_end = Vector3::new(
            p.theta1_min + frac(q2[0] * 7.3) * (p.theta1_max - p.theta1_min),
            lo4 + frac(q2[1] * 13.1) * (hi4 - lo4),
            lo7 + frac(q2[2] * 17.7) * (hi7 - lo7),
        );
        let n = 40;
        let qs: Vec<Vector3> = (0..=n).map(|k| q + (q_end - q) * (k as f64 / n as f64)).collect();
        // Only paths that stay clear of dead points and of the slew axis.
        for qk in &qs {
            let cl = arm.closure(qk).unwrap();
            prop_assume!(min_sin_mu(&cl) >= SAFE_SIN_MU);
            let e = arm.ee_position(qk).unwrap();
            prop_assume!(e[0].hypot(e[1]) >= 0.05);
        }
        let targets: Vec<Vector3> = qs.iter().map(|qk| arm.ee_position(qk).unwrap()).collect();
        let mut out = vec![Coords::zeros(3); targets.len()];
        arm.ik_path(&targets, None, Some(q.as_slice()), &mut out).unwrap();
        for (k, (a, b)) in out.iter().zip(&qs).enumerate() {
            prop_assert!(a.max_abs_diff(b) <= 1e-8, "point {k}: {a:?} vs {b}");
        }
    }

    /// q̈ = FD(q, q̇, ID(q, q̇, q̈)) and τ = ID(q, q̇, FD(q, q̇, τ)) to 1e-9
    /// (relative to the larger of the vectors and 1).
    #[test]
    fn inverse_and_forward_dynamics_round_trip(
        (arm, q) in arm_and_state(),
        qd in rates(),
        qdd in accelerations(),
        tau in vec3(-2000.0f64..2000.0),
    ) {
        let t = v3(&arm.inverse_dynamics(&q, &qd, &qdd).unwrap());
        let back = v3(&arm.forward_dynamics(&q, &qd, &t).unwrap());
        let scale = 1f64.max(qdd.amax()).max(back.amax());
        prop_assert!((back - qdd).amax() <= 1e-9 * scale, "q̈ {qdd} -> τ {t} -> q̈ {back}");
        let a = v3(&arm.forward_dynamics(&q, &qd, &tau).unwrap());
        let t2 = v3(&arm.inverse_dynamics(&q, &qd, &a).unwrap());
        let scale = 1f64.max(tau.amax()).max(t2.amax());
        prop_assert!((t2 - tau).amax() <= 1e-9 * scale, "τ {tau} -> q̈ {a} -> τ {t2}");
        // The split of eq. (22): M̄ q̈ + C̄ q̇ + Ḡ = τq.
        let split = sm::<3, 3, 7, 7>(&arm.mass_matrix(&q).unwrap()) * qdd + v3(&arm.coriolis(&q, &qd).unwrap()) + v3(&arm.gravity(&q).unwrap());
        prop_assert!((split - t).amax() <= 1e-9 * 1f64.max(t.amax()));
    }

    /// M̄ is symmetric positive definite, agrees with RᵀMR of the matrix
    /// route, and gives the kinetic energy T = ½ q̇ᵀM̄q̇.
    #[test]
    fn mass_matrix_is_symmetric_positive_definite((arm, q) in arm_and_state(), qd in rates()) {
        let m: Matrix3<f64> = sm(&arm.mass_matrix(&q).unwrap());
        prop_assert!((m - m.transpose()).amax() <= 1e-12 * m.amax());
        let eig = m.symmetric_eigenvalues();
        prop_assert!(eig.min() > 0.0, "eigenvalues {eig}");
        prop_assert!(m.cholesky().is_some());
        let pr = arm.projected(&q, &qd).unwrap();
        let pr_mass = Matrix3::from_column_slice(pr.mass.as_slice());
        prop_assert!((pr_mass - m).amax() <= 1e-9 * m.amax(), "real-time route {m} vs matrix route {}", pr.mass);
        let t = v3(&arm.inverse_dynamics(&q, &qd, &Vector3::zeros()).unwrap());
        prop_assert!((Vector3::from_column_slice((&pr.coriolis + &pr.gravity).as_slice()) - t).amax() <= 1e-9 * 1f64.max(t.amax()));
        let e = arm.energy(&q, &qd).unwrap();
        let half = 0.5 * qd.dot(&(m * qd));
        prop_assert!((e.kinetic - half).abs() <= 1e-9 * 1f64.max(half), "T = {} vs ½q̇ᵀM̄q̇ = {half}", e.kinetic);
        prop_assert!(e.kinetic >= 0.0);
    }

    /// Files: any valid parameter set survives TOML exactly, and JSON to
    /// within an ulp (exactly: found_bugs::json_round_trip_is_exact).
    #[test]
    fn parameter_files_round_trip(p in valid_params()) {
        let toml = p.to_toml_string().unwrap();
        prop_assert_eq!(&Params::from_toml_str(&toml).unwrap(), &p);
        let back = Params::from_json_str(&p.to_json_string().unwrap()).unwrap();
        prop_assert_eq!((back.loop1_mode, back.loop2_mode), (p.loop1_mode, p.loop2_mode));
        for ((name, a), (_, b)) in back.numeric().into_iter().zip(p.numeric()) {
            prop_assert!((a - b).abs() <= 2.0 * f64::EPSILON * b.abs(), "JSON {name}: {a} vs {b}");
        }
    }

    /// The infallible matrix-route functions give finite numbers for finite
    /// input of any sensible size (|s|, |ṡ| ≤ 1e6).
    #[test]
    fn infallible_functions_are_finite_for_finite_input(
        arm in any_valid_arm(),
        s in prop::array::uniform7(-1e6f64..1e6),
        sd in prop::array::uniform7(-1e6f64..1e6),
    ) {
        let (s, sd) = (Vector7::from(s), Vector7::from(sd));
        // Ok (s has the arm's length and is finite) and finite.
        prop_assert!(arm.residual(&s).unwrap().finite());
        prop_assert!(arm.phi_s(&s).unwrap().finite());
        prop_assert!(arm.phi_s_dot_sd(&s, &sd).unwrap().finite());
        prop_assert!(arm.mass_matrix_full(&s).unwrap().finite());
        prop_assert!(arm.coriolis_full(&s, &sd).unwrap().finite());
        prop_assert!(arm.gravity_full(&s).unwrap().finite());
        prop_assert!(wrap_angle(s[0]).abs() <= std::f64::consts::PI);
    }
}

// -------------------------------------------------------------- invalid side

proptest! {
    #![proptest_config(config())]

    /// Any mix of good and nasty input on any valid arm: no panic, every
    /// result an error or finite (functions in [`KNOWN_NONFINITE`]: no panic).
    #[test]
    fn no_panic_and_no_nonfinite_result(
        arm in any_valid_arm(), th in mostly(-3.0, 3.0), d4 in stroke_at(), d7 in stroke_at(),
        qd in vec3(mostly(-2.0, 2.0)), qdd in vec3(mostly(-5.0, 5.0)), tau in vec3(mostly(-3000.0, 3000.0)),
        z0 in prop::array::uniform4(mostly(-3.2, 3.2)), target in vec3(mostly(-2.5, 2.5)),
    ) {
        let q = Vector3::new(th, place(&arm, 0, d4), place(&arm, 1, d7));
        exercise_everything(&arm, &q, &qd, &qdd, &tau, &Vector4::from(z0), &target, false)?;
    }

    /// As `no_panic_and_no_nonfinite_result`, every function checked.
    #[test]
    fn no_panic_and_no_nonfinite_result_strict(
        arm in any_valid_arm(), th in mostly(-3.0, 3.0), d4 in stroke_at(), d7 in stroke_at(),
        qd in vec3(mostly(-2.0, 2.0)), qdd in vec3(mostly(-5.0, 5.0)), tau in vec3(mostly(-3000.0, 3000.0)),
        z0 in prop::array::uniform4(mostly(-3.2, 3.2)), target in vec3(mostly(-2.5, 2.5)),
    ) {
        let q = Vector3::new(th, place(&arm, 0, d4), place(&arm, 1, d7));
        exercise_everything(&arm, &q, &qd, &qdd, &tau, &Vector4::from(z0), &target, true)?;
    }

    /// Newton–Raphson on any input: when it reports success, z is finite
    /// and f(q, z) really is within the tolerance.
    #[test]
    fn newton_success_is_real(
        arm in any_valid_arm(), th in mostly(-3.0, 3.0), d4 in stroke_at(), d7 in stroke_at(),
        z0 in prop::array::uniform4(mostly(-3.2, 3.2)),
        tol in prop_oneof![3 => 1e-14f64..1e-6, 1 => nasty()], iters in 0usize..60,
    ) {
        let q = Vector3::new(th, place(&arm, 0, d4), place(&arm, 1, d7));
        let r = no_panic("closure_newton", || arm.closure_newton(&q, &Vector4::from(z0), tol, iters))?;
        if let Ok(nt) = r {
            prop_assert!(nt.z.finite(), "z = {:?}", nt.z);
            let f = arm.residual(&s_from(&q, &nt.z)).unwrap();
            prop_assert!(f.iter().all(|x| x.abs() <= tol), "reported |f| = {:e} <= {tol:e} but f = {f}", nt.residual);
            prop_assert!(nt.iterations <= iters);
        }
    }

    /// A stroke outside its loop's assembly domain is `OutOfAssembly` for
    /// that loop, naming the stroke and the domain, from every function that
    /// takes q.
    #[test]
    fn strokes_outside_the_assembly_domain_are_refused(
        (arm, q) in arm_and_state(),
        which in any::<bool>(),
        upper in any::<bool>(),
        k in -6.0f64..3.0,
    ) {
        let lp = which as usize;
        let i = lp + 1;
        let mut q = q;
        q[i] = place(&arm, lp, StrokeAt::Outside(upper, k));
        let (min, max) = arm.assembly_domain(lp).unwrap();
        let z = Vector3::zeros();
        let errs = [
            arm.closure(&q).err(),
            arm.points(&q).err(),
            arm.ee_position(&q).err(),
            arm.pose(&q).err(),
            arm.ee_jacobian(&q).err(),
            arm.ee_velocity(&q, &z).err(),
            arm.ee_acceleration(&q, &z, &z).err(),
            arm.inverse_dynamics(&q, &z, &z).err(),
            arm.forward_dynamics(&q, &z, &z).err(),
            arm.constraint_forces(&q, &z, &z).err(),
            arm.pin_forces(&q, &z, &z).err(),
            arm.mass_matrix(&q).err(),
            arm.coriolis(&q, &z).err(),
            arm.gravity(&q).err(),
            arm.energy(&q, &z).err(),
            arm.projected(&q, &z).err(),
            arm.tool_pitch(&q).err(),
            arm.z_velocity(&q, &z).err(),
            arm.z_acceleration(&q, &z, &z).err(),
            arm.dz_dq(&q).err(),
        ];
        let lp = LoopRef { number: lp + 1, name: Name::new(&arm.loop_names()[lp]) };
        for e in errs {
            let expected = Error::OutOfAssembly { lp, triangle: Triangle::Cylinder, stroke: Name::new(&arm.coordinate_names()[i]), value: q[i], min, max };
            prop_assert_eq!(e, Some(expected));
        }
    }

    /// A hair (≤ 1 µm) outside the assembly domain: either refused, or
    /// (rounding at the edge) closed at the dead point with the flag set and
    /// a residual no larger than the distance outside.
    #[test]
    fn strokes_a_hair_outside_the_domain_are_refused_or_flagged(
        (arm, q) in arm_and_state(),
        which in any::<bool>(),
        upper in any::<bool>(),
        k in -16.0f64..-6.0,
    ) {
        let lp = which as usize;
        let i = lp + 1;
        let mut q = q;
        q[i] = place(&arm, lp, StrokeAt::Outside(upper, k));
        match arm.closure(&q) {
            Err(e) => prop_assert!(matches!(e, Error::OutOfAssembly { lp: l, .. } if l.number == lp + 1), "{e}"),
            Ok(cl) => {
                prop_assert_eq!(cl.dead_point.map(|(l, _)| l.number == lp + 1 || l.number == 1), Some(true));
                let f = arm.residual(&cl.s()).unwrap().amax();
                prop_assert!(f <= 1e-12 + 2.0 * 10f64.powf(k), "|f| = {f:e} at 10^{k} m outside");
            }
        }
    }

    /// At or near a dead point: position-level work succeeds with the flag
    /// set and f(s) = 0; everything that inverts Φz refuses with `DeadPoint`
    /// for the flagged loop. Outside the margin the same calls succeed.
    #[test]
    fn dead_points_are_flagged_and_refused(
        (arm, q) in arm_and_state(),
        which in any::<bool>(),
        upper in any::<bool>(),
        k in 2.0f64..17.0,
        on_edge in any::<bool>(),
        qd in rates(),
    ) {
        let lp = which as usize;
        let i = lp + 1;
        let mut q = q;
        q[i] = place(&arm, lp, if on_edge { StrokeAt::OnEdge(upper) } else { StrokeAt::NearEdge(upper, k) });
        let cl = arm.closure(&q).unwrap();
        prop_assert!(cl.finite());
        let f = arm.residual(&cl.s()).unwrap().amax();
        prop_assert!(f <= 1e-12, "|f| = {f:e}");
        prop_assert!(arm.points(&q).unwrap().finite());
        prop_assert!(arm.pose(&q).unwrap().finite());
        let margin = arm.dead_point_margin();
        prop_assert_eq!(margin, hydroarm::paper::Params::of(&arm).unwrap().dead_point_margin);
        let sm = [cl.sin_mu[0].abs(), cl.sin_mu[1].abs()];
        match cl.dead_point {
            Some((flagged, triangle)) => {
                prop_assert_eq!(triangle, Triangle::Cylinder);
                let idx = flagged.number - 1;
                prop_assert!(sm[idx] < margin);
                if flagged.number == 2 { prop_assert!(sm[0] >= margin); }
                let is_dead = |e: Option<Error>| matches!(e, Some(Error::DeadPoint { lp: l, .. }) if l == flagged);
                let z = Vector3::zeros();
                prop_assert!(is_dead(arm.z_velocity(&q, &qd).err()));
                prop_assert!(is_dead(arm.z_acceleration(&q, &qd, &z).err()));
                prop_assert!(is_dead(arm.dz_dq(&q).err()));
                prop_assert!(is_dead(arm.r_matrix(&q).err()));
                prop_assert!(is_dead(arm.r_dot_qd(&q, &qd).err()));
                prop_assert!(is_dead(arm.ee_jacobian(&q).err()));
                prop_assert!(is_dead(arm.ee_velocity(&q, &qd).err()));
                prop_assert!(is_dead(arm.ee_jacobian_dot(&q, &qd).err()));
                prop_assert!(is_dead(arm.ee_acceleration(&q, &qd, &z).err()));
                prop_assert!(is_dead(arm.inverse_dynamics(&q, &qd, &z).err()));
                prop_assert!(is_dead(arm.forward_dynamics(&q, &qd, &z).err()));
                prop_assert!(is_dead(arm.constraint_forces(&q, &qd, &z).err()));
                prop_assert!(is_dead(arm.pin_forces(&q, &qd, &z).err()));
                prop_assert!(is_dead(arm.mass_matrix(&q).err()));
                prop_assert!(is_dead(arm.coriolis(&q, &qd).err()));
                prop_assert!(is_dead(arm.gravity(&q).err()));
                prop_assert!(is_dead(arm.energy(&q, &qd).err()));
                prop_assert!(is_dead(arm.projected(&q, &qd).err()));
            }
            None => {
                prop_assert!(sm[0].min(sm[1]) >= margin);
                // Not flagged: then the rates exist and are finite.
                prop_assert!(arm.z_velocity(&q, &qd).unwrap().finite());
                prop_assert!(arm.inverse_dynamics(&q, &qd, &Vector3::zeros()).unwrap().finite());
            }
        }
    }

    /// Exactly one non-finite entry in one argument: the error is
    /// `NonFinite` naming that argument and entry, from every function that
    /// takes it.
    #[test]
    fn a_nonfinite_input_is_named(
        (arm, q) in arm_and_state(),
        qd in rates(),
        qdd in accelerations(),
        arg in 0usize..4,
        index in 0usize..3,
        bad in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)],
    ) {
        let mut v = [q, qd, qdd, Vector3::new(1.0, 500.0, 300.0)];
        v[arg][index] = bad;
        let [q, qd, qdd, tau] = v;
        let name = ["q", "qd", "qdd", "tau"][arg];
        let ok = |e: Option<Error>| matches!(e, Some(Error::NonFinite { name: n, index: i, .. }) if n == name && i == index);
        let mut results: Vec<(&str, Option<Error>)> = Vec::new();
        if arg == 0 {
            results.push(("closure", arm.closure(&q).err()));
            results.push(("points", arm.points(&q).err()));
            results.push(("ee_position", arm.ee_position(&q).err()));
            results.push(("pose", arm.pose(&q).err()));
            results.push(("ee_jacobian", arm.ee_jacobian(&q).err()));
            results.push(("mass_matrix", arm.mass_matrix(&q).err()));
            results.push(("gravity", arm.gravity(&q).err()));
            results.push(("closure_newton", arm.closure_newton(&q, &Vector4::zeros(), 1e-12, 20).err()));
            results.push(("tool_pitch", arm.tool_pitch(&q).err()));
            results.push(("dz_dq", arm.dz_dq(&q).err()));
            results.push(("r_matrix", arm.r_matrix(&q).err()));
        }
        if arg <= 1 {
            results.push(("ee_velocity", arm.ee_velocity(&q, &qd).err()));
            results.push(("ee_jacobian_dot", arm.ee_jacobian_dot(&q, &qd).err()));
            results.push(("coriolis", arm.coriolis(&q, &qd).err()));
            results.push(("energy", arm.energy(&q, &qd).err()));
            results.push(("projected", arm.projected(&q, &qd).err()));
            results.push(("forward_dynamics", arm.forward_dynamics(&q, &qd, &tau).err()).clone());
        }
        if arg <= 2 {
            results.push(("ee_acceleration", arm.ee_acceleration(&q, &qd, &qdd).err()));
            results.push(("inverse_dynamics", arm.inverse_dynamics(&q, &qd, &qdd).err()));
            results.push(("constraint_forces", arm.constraint_forces(&q, &qd, &qdd).err()));
            results.push(("pin_forces", arm.pin_forces(&q, &qd, &qdd).err()));
        }
        if arg == 3 {
            results.push(("forward_dynamics", arm.forward_dynamics(&q, &qd, &tau).err()));
        }
        // The rates of z (the old `Closure` methods, now of the arm).
        if arg <= 2 {
            results.push(("z_acceleration", arm.z_acceleration(&q, &qd, &qdd).err()));
            if arg <= 1 {
                results.push(("z_velocity", arm.z_velocity(&q, &qd).err()));
                results.push(("r_dot_qd", arm.r_dot_qd(&q, &qd).err()));
            }
        }
        for (what, e) in results {
            prop_assert!(ok(e.clone()), "{what} with {name}[{index}] = {bad}: {e:?}");
            if let Some(e) = e {
                prop_assert!(e.to_string().contains(name), "{what}: message does not name {name}: {e}");
            }
        }
    }

    /// A parameter replaced by a non-finite, negative or zero value is
    /// refused with an error that names it; a finite replacement that keeps
    /// every rule gives an arm on which every function is still safe.
    #[test]
    fn bad_parameters_are_named_and_accepted_ones_are_safe(
        p in valid_params(), field in 0usize..28, value in nasty(),
        qd in vec3(mostly(-2.0, 2.0)), f in prop::array::uniform3(0.0f64..1.0),
    ) {
        bad_parameter_case(p, field, value, &qd, f, false)?;
    }

    /// As `bad_parameters_are_named_and_accepted_ones_are_safe`, every
    /// function checked.
    #[test]
    fn bad_parameters_are_named_and_accepted_ones_are_safe_strict(
        p in valid_params(), field in 0usize..28, value in nasty(),
        qd in vec3(mostly(-2.0, 2.0)), f in prop::array::uniform3(0.0f64..1.0),
    ) {
        bad_parameter_case(p, field, value, &qd, f, true)?;
    }

    /// Garbage and near-valid parameter files: no panic; whatever parses is
    /// valid.
    #[test]
    fn parameter_files_never_panic(
        text in parameter_text(),
    ) {
        for (what, r) in [
            ("from_toml_str", no_panic("from_toml_str", || Params::from_toml_str(&text))?),
            ("from_json_str", no_panic("from_json_str", || Params::from_json_str(&text))?),
        ] {
            match r {
                Ok(p) => prop_assert!(p.validate().is_ok(), "{what} accepted an invalid set: {text:?}"),
                Err(e) => prop_assert!(!e.to_string().is_empty()),
            }
        }
    }
}

/// One case of the bad-parameter properties.
pub(crate) fn bad_parameter_case(mut p: Params, field: usize, value: f64, qd: &Vector3, f: [f64; 3], strict: bool) -> Result<(), TestCaseError> {
    let name = set_field(&mut p, field, value);
    let r = no_panic("Params::validate", || p.validate())?;
    let arm = no_panic("Arm::new", || hydroarm::paper::arm(&p.clone()))?;
    // Arm::new validates the parameters first (the same error), then the
    // arm description they make, whose rules are stricter (docs/model.md
    // §6.2: "the description they produce must then pass §2.5 too"):
    // masses below 1e100 kg, lengths below 1e60 m, a positive pin-to-pin
    // length over the stroke range, barrel and rod fitting the travel, a
    // stroke range where the loop closes. What only the description refuses
    // is an `InvalidDescription` naming its field.
    match (&r, &arm) {
        (Err(e), Err(a)) => prop_assert_eq!(e.to_string(), a.to_string()),
        (Err(e), Ok(_)) => prop_assert!(false, "{name} = {value}: validate refused ({e}) but Arm::new accepted"),
        (Ok(()), Err(a)) => prop_assert!(
            matches!(a, Error::InvalidDescription { field, .. } if !field.is_empty()),
            "{name} = {value}: validate accepted but Arm::new refused with {a}"
        ),
        (Ok(()), Ok(_)) => {}
    }
    if !value.is_finite() {
        prop_assert!(
            matches!(&r, Err(Error::InvalidParameter { name: n, .. }) if *n == name),
            "{name} = {value}: {r:?}"
        );
    }
    let is_length = field < 13;
    let is_mass = (13..20).contains(&field);
    if (is_length && value <= 0.0) || (is_mass && value < 0.0) || (name == "g" && value < 0.0) {
        prop_assert!(
            matches!(&r, Err(Error::InvalidParameter { name: n, .. }) if *n == name),
            "{name} = {value}: {r:?}"
        );
    }
    if let Err(e) = &r {
        prop_assert!(e.to_string().contains(name) || matches!(e, Error::InconsistentParameters { .. }) || name == "m5",
            "{name} = {value}: message does not name it: {e}");
    }
    if let Ok(arm) = arm {
        // The rules hold for what was accepted.
        let p = hydroarm::paper::Params::of(&arm).unwrap();
        let rel = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()) && (a - b).is_finite();
        prop_assert!(rel(p.l10 + p.l11, p.l1), "accepted l10 + l11 = {} vs l1 = {}", p.l10 + p.l11, p.l1);
        prop_assert!(rel(p.l23 + p.l21, p.l2), "accepted l23 + l21 = {} vs l2 = {}", p.l23 + p.l21, p.l2);
        let q = state_at(&arm, f[0], f[1], f[2]);
        exercise_everything(&arm, &q, qd, &Vector3::new(0.1, -0.2, 0.3), &Vector3::new(1.0, 500.0, 300.0), &Vector4::zeros(), &Vector3::new(-0.4, 0.1, 1.3), strict)?;
    }
    Ok(())
}

/// Sets numeric parameter number `i` (the order of [`Params::numeric`]) and
/// returns its name.
fn set_field(p: &mut Params, i: usize, v: f64) -> &'static str {
    let fields: [(&'static str, &mut f64); 28] = [
        ("l1", &mut p.l1),
        ("l10", &mut p.l10),
        ("l11", &mut p.l11),
        ("l2", &mut p.l2),
        ("l21", &mut p.l21),
        ("l22", &mut p.l22),
        ("l23", &mut p.l23),
        ("l3", &mut p.l3),
        ("l4", &mut p.l4),
        ("l5", &mut p.l5),
        ("l51", &mut p.l51),
        ("l6", &mut p.l6),
        ("l7", &mut p.l7),
        ("m1", &mut p.m1),
        ("m2", &mut p.m2),
        ("m3", &mut p.m3),
        ("m4", &mut p.m4),
        ("m5", &mut p.m5),
        ("m6", &mut p.m6),
        ("m7", &mut p.m7),
        ("g", &mut p.g),
        ("theta1_min", &mut p.theta1_min),
        ("theta1_max", &mut p.theta1_max),
        ("d4_min", &mut p.d4_min),
        ("d4_max", &mut p.d4_max),
        ("d7_min", &mut p.d7_min),
        ("d7_max", &mut p.d7_max),
        ("dead_point_margin", &mut p.dead_point_margin),
    ];
    let (name, slot) = fields.into_iter().nth(i).expect("28 fields");
    *slot = v;
    name
}

/// Text for the parameter parsers: random bytes, or the paper's parameters
/// in TOML or JSON with one value replaced by a token that parsers and
/// validation must cope with (non-numbers, overflowing numbers, nesting,
/// unknown keys, duplicates, truncation).
fn parameter_text() -> impl Strategy<Value = String> {
    let tokens = prop::sample::select(vec![
        "nan", "inf", "-inf", "+inf", "NaN", "1e400", "-1e400", "1e-400", "-0.0", "0", "-1", "\"0.7\"", "true",
        "[0.7]", "{}", "[[[[[[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]]]]", "0x10", "1_000.5", "7e", ".5", "", "null",
        "9999999999999999999999999999", "\"\\u0000\"", "reference", "\"flipped\"", "\"sideways\"",
        "0.7\nl1 = 0.8", "0.7, \"bogus\": 1", "0.7\nbogus = 1",
    ]);
    let template = (any::<bool>(), 0usize..30, tokens, 0usize..2000).prop_map(|(json, field, tok, cut)| {
        let p = Params::default();
        let text = if json { p.to_json_string().unwrap() } else { p.to_toml_string().unwrap() };
        // Replace the value of the field-th line that has one.
        let sep = if json { ':' } else { '=' };
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let with_value: Vec<usize> = (0..lines.len()).filter(|&i| lines[i].contains(sep)).collect();
        if !with_value.is_empty() {
            let i = with_value[field % with_value.len()];
            let key = lines[i].split(sep).next().unwrap().to_string();
            let comma = if json && lines[i].trim_end().ends_with(',') { "," } else { "" };
            lines[i] = format!("{key}{sep} {tok}{comma}");
        }
        let mut out = lines.join("\n");
        if cut < out.len() && cut % 7 == 0 {
            let mut c = cut;
            while !out.is_char_boundary(c) {
                c -= 1;
            }
            out.truncate(c);
        }
        out
    });
    let deep = (1usize..5000, any::<bool>()).prop_map(|(n, json)| {
        if json {
            format!("{{\"l1\": {}0.7{}}}", "[".repeat(n), "]".repeat(n))
        } else {
            format!("l1 = {}0.7{}\n", "[".repeat(n), "]".repeat(n))
        }
    });
    prop_oneof![
        2 => prop::collection::vec(any::<u8>(), 0..200).prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
        5 => template,
        1 => deep,
    ]
}
