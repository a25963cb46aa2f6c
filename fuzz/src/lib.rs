//! Byte-decoded inputs for hydroarm's public API, shared by the libFuzzer
//! target (`fuzz_targets/core.rs`) and the stable soak runner
//! (`src/bin/soak.rs`).
//!
//! [`exercise`] reads an operation from the first byte and decodes the rest
//! into its arguments: parameter sets (the paper's, edited field by field),
//! states (inside the assembly domain, near or on its edges, outside it, or
//! any f64 at all), rates, forces, targets, force laws, integrator options,
//! parameter-file text. It then checks the library's contract and panics
//! where it is broken, so that the fuzzer (or the soak runner) reports the
//! input:
//!
//! - no call panics (a panic inside the library propagates as one);
//! - every `Ok` result is finite; a simulation's output is finite and well
//!   formed, and its status names what ended it;
//! - a parameter file that parses is valid.
//!
//! Functions with a known, pinned bug (see `tests/rust/found_bugs.rs` of the
//! repository) are exempt from the finiteness check unless the `strict`
//! feature is on.
use hydroarm::integrate::{solve_ivp, Atol, Options};
use hydroarm::nalgebra::SVector;
use hydroarm::simulate::{SimOptions, SimStatus};
use hydroarm::{AssemblyMode, Arm, Error, Loop, Params, Vector3, Vector4, Vector7};

/// Functions allowed to hand out non-finite `Ok` values: none (the bugs
/// pinned in tests/rust/found_bugs.rs are fixed). A newly found one goes
/// here, behind `#[cfg(not(feature = "strict"))]`, until its fix lands.
const KNOWN_NONFINITE: &[&str] = &[];

/// A reader of fuzz bytes that never fails: past the end it reads zeros.
pub struct Bytes<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Bytes<'a> {
    /// Reads from `data`.
    pub fn new(data: &'a [u8]) -> Self {
        Bytes { data, pos: 0 }
    }

    /// One byte (0 past the end).
    pub fn u8(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }

    /// A little-endian u32.
    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }

    /// A little-endian u64.
    pub fn u64(&mut self) -> u64 {
        (self.u32() as u64) | ((self.u32() as u64) << 32)
    }

    /// A bool.
    pub fn bool(&mut self) -> bool {
        self.u8() & 1 == 1
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.u32() as f64 / 4_294_967_296.0
    }

    /// What is left, as text (lossy UTF-8).
    pub fn rest_text(&mut self) -> String {
        let rest = self.data.get(self.pos..).unwrap_or(&[]);
        self.pos = self.data.len();
        String::from_utf8_lossy(rest).into_owned()
    }

    /// An f64: mostly in [lo, hi), sometimes a value that breaks code
    /// (NaN, ±inf, extremes, values whose square over- or underflows,
    /// signed zeros), sometimes any bit pattern.
    pub fn f64(&mut self, lo: f64, hi: f64) -> f64 {
        match self.u8() % 16 {
            0..=10 => lo + (hi - lo) * self.unit(),
            11 | 12 => {
                const SPECIAL: [f64; 16] = [
                    f64::NAN,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    f64::MAX,
                    f64::MIN,
                    1e300,
                    -1e300,
                    1e160,
                    -1e160,
                    1e-300,
                    f64::MIN_POSITIVE,
                    5e-324,
                    0.0,
                    -0.0,
                    1.0,
                    -1.0,
                ];
                SPECIAL[(self.u8() % 16) as usize]
            }
            13 => f64::from_bits(self.u64()),
            // Near an end of the range, by a tiny amount either side.
            14 => {
                let e = 10f64.powi(-((self.u8() % 17) as i32));
                if self.bool() { lo - e * (hi - lo) } else { hi + e * (hi - lo) }
            }
            _ => lo + (hi - lo) * self.unit() * 1e3,
        }
    }

    /// Like [`Bytes::f64`] but in range 15 times out of 16 (for options,
    /// so that most runs get past their validation).
    pub fn f64_mostly(&mut self, lo: f64, hi: f64) -> f64 {
        if self.u8().is_multiple_of(16) { self.f64(lo, hi) } else { lo + (hi - lo) * self.unit() }
    }

    /// A 3-vector of [`Bytes::f64`] values.
    pub fn vec3(&mut self, lo: f64, hi: f64) -> Vector3 {
        Vector3::new(self.f64(lo, hi), self.f64(lo, hi), self.f64(lo, hi))
    }
}

/// Numbers a result can carry.
trait Finite {
    fn finite(&self) -> bool;
}
impl Finite for f64 {
    fn finite(&self) -> bool {
        self.is_finite()
    }
}
impl<const R: usize, const C: usize> Finite for hydroarm::nalgebra::SMatrix<f64, R, C> {
    fn finite(&self) -> bool {
        self.iter().all(|x| x.is_finite())
    }
}
impl Finite for hydroarm::Points {
    fn finite(&self) -> bool {
        self.named().iter().all(|(_, p)| p.finite())
    }
}
impl Finite for hydroarm::Closure {
    fn finite(&self) -> bool {
        self.q.finite() && self.z.finite() && self.mu.finite() && self.sin_mu.finite()
    }
}
impl Finite for hydroarm::NewtonSolve {
    fn finite(&self) -> bool {
        self.z.finite() && self.residual.is_finite()
    }
}
impl Finite for hydroarm::Energy {
    fn finite(&self) -> bool {
        self.kinetic.is_finite() && self.potential.is_finite() && self.total.is_finite()
    }
}
impl Finite for hydroarm::PinForces {
    fn finite(&self) -> bool {
        self.c.finite() && self.g.finite()
    }
}
impl Finite for hydroarm::Projected {
    fn finite(&self) -> bool {
        self.r.finite() && self.r_dot_qd.finite() && self.mass.finite() && self.coriolis.finite() && self.gravity.finite()
    }
}
impl Finite for hydroarm::IkSolution {
    fn finite(&self) -> bool {
        self.q.finite() && self.z.finite() && self.closure.finite()
    }
}
impl Finite for hydroarm::IkSolutions {
    fn finite(&self) -> bool {
        self.iter().all(|s| s.finite())
    }
}

/// Panics if `r` is `Ok` with a non-finite number (unless `name` has a
/// known bug), naming the call.
fn check<T: Finite + std::fmt::Debug>(name: &str, r: &hydroarm::Result<T>) {
    if let Ok(v) = r
        && !v.finite()
        && !KNOWN_NONFINITE.contains(&name)
    {
        panic!("{name} returned Ok with a non-finite number: {v:?}");
    }
}

/// Whether the closure at `cl` has link directions that are unit vectors:
/// the fixed link lengths |BC| = l22, |BF| = l2, |FG| = l51, |FE| = l5 hold
/// in the points (relative 1e-9). False is known bug 8
/// (found_bugs::closure_direction_is_a_unit_vector_for_a_tiny_side).
fn rigid(arm: &Arm, cl: &hydroarm::Closure) -> bool {
    let p = arm.params();
    let pts = arm.points_at(cl);
    let ok = |a: Vector3, b: Vector3, len: f64| ((a - b).norm() - len).abs() <= 1e-9 * len.max(1.0);
    ok(pts.b, pts.c, p.l22) && ok(pts.b, pts.f, p.l2) && ok(pts.f, pts.g, p.l51) && ok(pts.f, pts.e, p.l5)
}

/// A parameter set: the paper's, with a few fields edited (scaled, or set
/// to a decoded value), geometry kept consistent or not, modes chosen.
pub fn params(b: &mut Bytes) -> Params {
    let mut p = Params::default();
    let edits = b.u8() % 6;
    for _ in 0..edits {
        let field = (b.u8() % 28) as usize;
        let old = p.numeric()[field].1;
        let value = match b.u8() % 4 {
            // A factor near 1: mostly a valid arm of another size.
            0 | 1 => old * (0.5 + b.unit()),
            2 => b.f64(-1.0, 2.0),
            _ => b.f64(-1e3, 1e3),
        };
        set_field(&mut p, field, value);
    }
    // Keep l10 + l11 = l1 and l23 + l21 = l2 most of the time.
    if !b.u8().is_multiple_of(4) {
        p.l1 = p.l10 + p.l11;
        p.l2 = p.l23 + p.l21;
    }
    let mode = |f: bool| if f { AssemblyMode::Flipped } else { AssemblyMode::Reference };
    let flags = b.u8();
    p.loop1_mode = mode(flags & 1 == 1);
    p.loop2_mode = mode(flags & 2 == 2);
    p
}

/// Sets numeric parameter `i` in the order of [`Params::numeric`].
pub fn set_field(p: &mut Params, i: usize, v: f64) {
    let fields: [&mut f64; 28] = [
        &mut p.l1,
        &mut p.l10,
        &mut p.l11,
        &mut p.l2,
        &mut p.l21,
        &mut p.l22,
        &mut p.l23,
        &mut p.l3,
        &mut p.l4,
        &mut p.l5,
        &mut p.l51,
        &mut p.l6,
        &mut p.l7,
        &mut p.m1,
        &mut p.m2,
        &mut p.m3,
        &mut p.m4,
        &mut p.m5,
        &mut p.m6,
        &mut p.m7,
        &mut p.g,
        &mut p.theta1_min,
        &mut p.theta1_max,
        &mut p.d4_min,
        &mut p.d4_max,
        &mut p.d7_min,
        &mut p.d7_max,
        &mut p.dead_point_margin,
    ];
    if let Some(slot) = fields.into_iter().nth(i) {
        *slot = v;
    }
}

/// An arm: the paper's most of the time, else a decoded parameter set
/// (`None` when it is invalid, after checking that `Arm::new` refuses it
/// with a parameter error).
pub fn arm(b: &mut Bytes) -> Option<Arm> {
    if b.u8().is_multiple_of(3) {
        return Some(Arm::default());
    }
    let p = params(b);
    let valid = p.validate();
    match Arm::new(p) {
        Ok(arm) => {
            assert!(valid.is_ok(), "Arm::new accepted what validate refused");
            for i in 0..8 {
                if !arm.rod_inertia(i).is_finite() && !KNOWN_NONFINITE.contains(&"rod_inertia") {
                    panic!("Arm::new accepted an arm with rod_inertia({i}) = {}", arm.rod_inertia(i));
                }
            }
            Some(arm)
        }
        Err(e) => {
            assert!(
                matches!(e, Error::InvalidParameter { .. } | Error::InconsistentParameters { .. }),
                "Arm::new refused with a non-parameter error: {e}"
            );
            assert_eq!(Some(e.to_string()), valid.err().map(|v| v.to_string()));
            None
        }
    }
}

/// A stroke for loop `lp`: inside the part of the domain within the
/// limits, near or on the domain's edges, outside it, or any value.
pub fn stroke(b: &mut Bytes, arm: &Arm, lp: Loop) -> f64 {
    let p = arm.params();
    let (lo, hi) = arm.assembly_domain(lp);
    let (min, max) = match lp {
        Loop::One => (p.d4_min, p.d4_max),
        Loop::Two => (p.d7_min, p.d7_max),
    };
    let (ulo, uhi) = (min.max(lo), max.min(hi));
    match b.u8() % 8 {
        0..=3 => ulo + b.unit() * (uhi - ulo),
        4 => {
            let e = 10f64.powi(-((b.u8() % 17) as i32)) * (hi - lo);
            if b.bool() { hi - e } else { lo + e }
        }
        5 => {
            if b.bool() { hi } else { lo }
        }
        6 => {
            let e = 10f64.powi((b.u8() % 20) as i32 - 16);
            if b.bool() { hi + e } else { lo - e }
        }
        _ => b.f64(lo, hi),
    }
}

/// q = (θ1, d4, d7) for `arm`.
pub fn q(b: &mut Bytes, arm: &Arm) -> Vector3 {
    let p = arm.params();
    let th = b.f64(p.theta1_min, p.theta1_max);
    Vector3::new(th, stroke(b, arm, Loop::One), stroke(b, arm, Loop::Two))
}

/// Decodes and runs one input. Panics where the library's contract is
/// broken (or where the library itself panics).
pub fn exercise(data: &[u8]) {
    let mut b = Bytes::new(data);
    let op = b.u8();
    match op % 10 {
        0 => parameter_text(&mut b),
        1 | 2 => {
            let Some(arm) = arm(&mut b) else { return };
            dynamics(&mut b, &arm);
        }
        3 => {
            let Some(arm) = arm(&mut b) else { return };
            kinematics(&mut b, &arm);
        }
        4 | 5 => {
            let Some(arm) = arm(&mut b) else { return };
            inverse_kinematics(&mut b, &arm);
        }
        6 | 7 => {
            let Some(arm) = arm(&mut b) else { return };
            simulation(&mut b, &arm);
        }
        8 => integrator(&mut b),
        _ => {
            let Some(arm) = arm(&mut b) else { return };
            everything(&mut b, &arm);
        }
    }
}

/// Inverse and forward dynamics, multipliers, pin forces, M̄, C̄q̇, Ḡ,
/// energy, and the round trip q̈ → τ → q̈ where both succeed.
fn dynamics(b: &mut Bytes, arm: &Arm) {
    let q = q(b, arm);
    let qd = b.vec3(-2.0, 2.0);
    let qdd = b.vec3(-5.0, 5.0);
    let tau = b.vec3(-3000.0, 3000.0);
    let id = arm.inverse_dynamics(&q, &qd, &qdd);
    check("inverse_dynamics", &id);
    let fd = arm.forward_dynamics(&q, &qd, &tau);
    check("forward_dynamics", &fd);
    check("constraint_forces", &arm.constraint_forces(&q, &qd, &qdd));
    check("pin_forces", &arm.pin_forces(&q, &qd, &qdd));
    check("mass_matrix", &arm.mass_matrix(&q));
    check("coriolis", &arm.coriolis(&q, &qd));
    check("gravity", &arm.gravity(&q));
    check("energy", &arm.energy(&q, &qd));
    check("projected", &arm.projected(&q, &qd));
    if let Ok(t) = id {
        let back = arm.forward_dynamics(&q, &qd, &t);
        check("forward_dynamics", &back);
    }
    // A dead point is refused by everything that inverts Φz.
    if let Ok(cl) = arm.closure(&q)
        && let Some(lp) = cl.dead_point
    {
        let e = arm.inverse_dynamics(&q, &Vector3::zeros(), &Vector3::zeros());
        assert!(matches!(e, Err(Error::DeadPoint { lp: l, .. }) if l == lp), "dead point of {lp} not refused: {e:?}");
    }
}

/// Closures in every mode, Newton, points, pose, Jacobians and rates.
fn kinematics(b: &mut Bytes, arm: &Arm) {
    let q = q(b, arm);
    let qd = b.vec3(-2.0, 2.0);
    let qdd = b.vec3(-5.0, 5.0);
    let cl = arm.closure(&q);
    check("closure", &cl);
    for m1 in [AssemblyMode::Reference, AssemblyMode::Flipped] {
        for m2 in [AssemblyMode::Reference, AssemblyMode::Flipped] {
            check("closure_in_modes", &arm.closure_in_modes(&q, m1, m2));
        }
    }
    let z0 = Vector4::new(b.f64(-3.2, 3.2), b.f64(-3.2, 3.2), b.f64(-3.2, 3.2), b.f64(-3.2, 3.2));
    let tol = if b.bool() { 1e-12 } else { b.f64(1e-15, 1e-6) };
    check("closure_newton", &arm.closure_newton(&q, &z0, tol, (b.u8() % 64) as usize));
    check("points", &arm.points(&q));
    check("ee_position", &arm.ee_position(&q));
    check("pose", &arm.pose(&q));
    check("ee_jacobian", &arm.ee_jacobian(&q));
    check("ee_velocity", &arm.ee_velocity(&q, &qd));
    check("ee_jacobian_dot", &arm.ee_jacobian_dot(&q, &qd));
    check("ee_acceleration", &arm.ee_acceleration(&q, &qd, &qdd));
    if let Ok(cl) = cl {
        check("z_velocity", &cl.z_velocity(&qd));
        check("z_acceleration", &cl.z_acceleration(&qd, &qdd));
        check("dz_dq", &cl.dz_dq());
        check("r_matrix", &cl.r_matrix());
        check("r_dot_qd", &cl.r_dot_qd(&qd));
        check("ee_jacobian_at", &arm.ee_jacobian_at(&cl));
        let pts = arm.points_at(&cl);
        assert!(pts.finite(), "points_at of a closure that succeeded: {pts:?}");
        // Links keep their lengths (bug 8 breaks this for degenerate sides).
        let finite_geometry = arm.params().numeric()[..13].iter().all(|(_, v)| v.abs() < 1e100);
        if cfg!(feature = "strict") && finite_geometry {
            assert!(rigid(arm, &cl), "closure at {q} gives links of the wrong length: {pts:?}");
        }
        let f = arm.residual(&cl.s());
        let lengths = arm.params().numeric()[..13].iter().fold(0.0f64, |m, (_, v)| m.max(v.abs()));
        let scale = 1f64.max(q[1].abs()).max(q[2].abs()).max(lengths);
        assert!(f.amax() <= 1e-9 * scale || !f.iter().all(|x| x.is_finite()) || cl.dead_point.is_some(), "closure residual {f}");
    }
    // The infallible matrix route: no panic.
    let s = Vector7::from([q[0], q[1], q[2], z0[0], z0[1], z0[2], z0[3]]);
    let sd = Vector7::from([qd[0], qd[1], qd[2], qdd[0], qdd[1], qdd[2], 0.0]);
    let _ = (arm.residual(&s), arm.phi_s(&s), arm.phi_s_dot_sd(&s, &sd));
    let _ = (arm.mass_matrix_full(&s), arm.coriolis_full(&s, &sd), arm.gravity_full(&s));
}

/// ik, ik_near and ik_path of targets: the end effector at a decoded q
/// (perturbed or not), or any point.
fn inverse_kinematics(b: &mut Bytes, arm: &Arm) {
    let q = q(b, arm);
    let target = match b.u8() % 3 {
        0 => b.vec3(-2.5, 2.5),
        _ => match arm.ee_position(&q) {
            Ok(e) => e + b.vec3(-1e-6, 1e-6) * (b.u8() % 2) as f64,
            Err(_) => b.vec3(-2.5, 2.5),
        },
    };
    let sols = arm.ik(&target);
    check("ik", &sols);
    if let Ok(sols) = &sols {
        assert!(!sols.is_empty(), "ik returned Ok with no solution");
        for s in sols.iter() {
            if !rigid(arm, &s.closure) && !cfg!(feature = "strict") {
                continue; // known bug 8
            }
            if let Ok(e) = arm.ee_position(&s.q) {
                // Near a dead point z(q) is ill-conditioned (the stroke is
                // flat in the angle): the FK of the returned q can then
                // miss by up to ~sqrt(eps).
                let sin_min = s.closure.sin_mu.abs().min().max(1e-300);
                let lengths = arm.params().numeric()[..13].iter().fold(0.0f64, |m, (_, v)| m.max(v.abs()));
                let scale = 1f64.max(target.amax()).max(lengths);
                let tol = scale * (1e-9 + (4e-15 / sin_min).min(1e-6));
                assert!((e - target).amax() <= tol, "ik solution {} puts E at {e}, target {target} (|sin mu| = {sin_min:e})", s.q);
            }
        }
    }
    check("ik_near", &arm.ik_near(&target, &q));
    let n = (b.u8() % 8) as usize;
    let mut path = Vec::with_capacity(n);
    for _ in 0..n {
        let qk = self::q(b, arm);
        path.push(arm.ee_position(&qk).unwrap_or_else(|_| b.vec3(-2.5, 2.5)));
    }
    let mut out = vec![Vector3::zeros(); if b.u8().is_multiple_of(8) { n + 1 } else { n }];
    let q0 = if b.bool() { Some(q) } else { None };
    match arm.ik_path(&path, q0.as_ref(), &mut out) {
        Ok(()) => assert!(out.iter().all(|v| v.finite()), "ik_path output {out:?}"),
        Err(e) => {
            assert!(e.index <= n, "ik_path error index {} > {n}", e.index);
            if out.len() == n {
                assert!(out[..e.index].iter().all(|v| v.finite()), "ik_path output before the failure {out:?}");
            }
        }
    }
}

/// A simulation under a decoded force law and options; bounded by its step
/// budget.
fn simulation(b: &mut Bytes, arm: &Arm) {
    let q0 = if b.u8().is_multiple_of(4) {
        q(b, arm)
    } else {
        // Inside the limits and the domain: a run that gets going.
        let p = arm.params();
        let (lo4, hi4) = arm.assembly_domain(Loop::One);
        let (lo7, hi7) = arm.assembly_domain(Loop::Two);
        let (a4, b4) = (p.d4_min.max(lo4), p.d4_max.min(hi4));
        let (a7, b7) = (p.d7_min.max(lo7), p.d7_max.min(hi7));
        Vector3::new(
            p.theta1_min + b.unit() * (p.theta1_max - p.theta1_min),
            a4 + (0.1 + 0.8 * b.unit()) * (b4 - a4),
            a7 + (0.1 + 0.8 * b.unit()) * (b7 - a7),
        )
    };
    let qd0 = Vector3::new(b.f64_mostly(-1.0, 1.0), b.f64_mostly(-0.2, 0.2), b.f64_mostly(-0.2, 0.2));
    let t0 = if b.bool() { 0.0 } else { b.f64_mostly(-1.0, 1.0) };
    let t_span = (t0, t0 + b.f64_mostly(-0.5, 0.5));
    let base = arm.gravity(&q0).unwrap_or_else(|_| Vector3::new(0.0, 1000.0, 1000.0));
    let tau0 = base + Vector3::new(b.f64_mostly(-50.0, 50.0), b.f64_mostly(-500.0, 500.0), b.f64_mostly(-500.0, 500.0));
    let gain = b.f64_mostly(0.0, 2000.0);
    let fail = b.u8() % 5;
    let t_fail = b.f64(t_span.0.min(t_span.1), t_span.0.max(t_span.1));
    let law = |t: f64, q: &Vector3, qd: &Vector3| -> Result<Vector3, &'static str> {
        if fail > 0 && t >= t_fail {
            return match fail {
                1 => Ok(Vector3::repeat(f64::NAN)),
                2 => Ok(Vector3::new(0.0, f64::INFINITY, 0.0)),
                3 => Err("force law failed"),
                _ => Ok(tau0 * 1e300),
            };
        }
        Ok(tau0 - (q - q0) * gain - qd * gain.abs().sqrt())
    };
    let mut opts = SimOptions::with_tolerances(b.f64_mostly(1e-10, 1e-3), b.f64_mostly(1e-12, 1e-6));
    opts.integrator.max_steps = 1 + (b.u32() % 600) as usize;
    if b.bool() {
        opts.integrator.min_step = b.f64_mostly(0.0, 1e-3);
    }
    if b.bool() {
        opts.integrator.max_step = b.f64_mostly(1e-4, 1.0);
    }
    if b.bool() {
        opts.integrator.first_step = Some(b.f64_mostly(1e-6, 1e-2));
    }
    if b.bool() {
        opts.integrator.event_tol = b.f64_mostly(1e-14, 1e-6);
    }
    for k in 0..6 {
        opts.terminal_limits[k] = b.u8().is_multiple_of(4);
    }
    let every_step = !b.u8().is_multiple_of(4);
    if !every_step {
        let n = (b.u8() % 6) as usize;
        let mut te: Vec<f64> = (0..n).map(|_| t_span.0 + (t_span.1 - t_span.0) * b.unit()).collect();
        if !b.u8().is_multiple_of(4) {
            te.sort_by(|a, c| if t_span.1 >= t_span.0 { a.total_cmp(c) } else { c.total_cmp(a) });
        }
        opts.t_eval = Some(te);
    }
    let max_steps = opts.integrator.max_steps;
    match arm.simulate(law, t_span, q0, qd0, &opts) {
        Ok(sim) => {
            let dir = if t_span.1 >= t_span.0 { 1.0 } else { -1.0 };
            assert!(sim.n_accepted <= max_steps, "{} accepted steps > max_steps {max_steps}", sim.n_accepted);
            assert!(sim.t.iter().all(|t| t.is_finite()), "non-finite output time");
            assert!(sim.q.iter().chain(&sim.qd).all(|v| v.finite()), "non-finite output state, status {}", sim.status);
            assert!(sim.energy.iter().all(|e| e.finite()), "non-finite energy");
            assert!(sim.residual.iter().all(|r| r.is_finite() && *r <= 1e-9), "loop residual {:?}", sim.residual);
            assert!(sim.q_final.finite() && sim.qd_final.finite() && sim.t_final.is_finite(), "non-finite final state");
            assert!(sim.crossings.iter().all(|c| c.q.finite() && c.qd.finite() && c.t.is_finite()));
            assert!(sim.t.windows(2).all(|w| dir * (w[1] - w[0]) >= 0.0), "output times out of order");
            assert!(dir * (sim.t_final - t_span.0) >= 0.0 && dir * (t_span.1 - sim.t_final) >= 0.0, "t_final outside t_span");
            match &sim.status {
                SimStatus::Completed => assert_eq!(sim.t_final, t_span.1),
                // (the decoded law may itself overflow, or start from NaN)
                SimStatus::NonFiniteForce { value, .. } => assert!(!value.is_finite()),
                SimStatus::ForceLawFailed { .. } => assert_eq!(fail, 3),
                SimStatus::Stopped { .. }
                | SimStatus::ModelFailed { .. }
                | SimStatus::NonFiniteDerivative { .. }
                | SimStatus::StepUnderflow { .. }
                | SimStatus::MaxStepsExceeded { .. } => {}
            }
        }
        // Known bug (found_bugs::simulate_with_a_tiny_dead_point_margin):
        // a subnormal margin halves to 0 inside simulate.
        Err(Error::InvalidParameter { name: "dead_point_margin", value, .. })
            if !cfg!(feature = "strict") && value == 0.0 && arm.params().dead_point_margin > 0.0 => {}
        Err(e) => assert!(
            matches!(
                e,
                Error::NonFinite { .. }
                    | Error::InvalidOption { .. }
                    | Error::OutOfAssembly { .. }
                    | Error::DeadPoint { .. }
                    | Error::NonFiniteResult { .. }
                    | Error::NotPositiveDefinite { .. }
            ),
            "simulate refused with {e}"
        ),
    }
}

/// The bare integrator on a linear system whose right-hand side may turn
/// NaN, huge or failing, with decoded options.
fn integrator(b: &mut Bytes) {
    let y0 = SVector::<f64, 2>::new(b.f64(-10.0, 10.0), b.f64(-10.0, 10.0));
    let k = b.f64(-100.0, 100.0);
    let how = b.u8() % 5;
    let t_fail = b.f64(0.0, 2.0);
    let rhs = |t: f64, y: &SVector<f64, 2>| -> Result<SVector<f64, 2>, ()> {
        if t.abs() >= t_fail.abs() {
            match how {
                0 => return Ok(SVector::repeat(f64::NAN)),
                1 => return Ok(y * 1e300),
                2 => return Err(()),
                _ => {}
            }
        }
        Ok(SVector::<f64, 2>::new(y[1], -k * y[0]))
    };
    let mut opts = Options::<2>::with_tolerances(b.f64_mostly(1e-12, 1e-2), 1e-8);
    opts.atol = Atol::Scalar(b.f64_mostly(1e-14, 1e-4));
    opts.max_steps = 1 + (b.u32() % 2000) as usize;
    if b.bool() {
        opts.fixed_step = Some(b.f64_mostly(1e-4, 0.5));
    }
    if b.bool() {
        opts.min_step = b.f64_mostly(0.0, 1e-2);
    }
    let t1 = b.f64(-3.0, 3.0);
    match solve_ivp(rhs, (0.0, t1), y0, &opts) {
        Ok(sol) => {
            assert!(sol.n_accepted <= opts.max_steps);
            assert!(sol.t.iter().all(|t| t.is_finite()) && sol.t_final.is_finite());
            assert!(sol.y.iter().all(|y| y.finite()) && sol.y_final.finite(), "non-finite y with status {:?}", sol.status);
        }
        Err(e) => assert!(matches!(e, Error::InvalidOption { .. } | Error::NonFinite { .. }), "solve_ivp refused with {e}"),
    }
}

/// Every function once, on decoded arguments.
fn everything(b: &mut Bytes, arm: &Arm) {
    let mut copy = Bytes { data: b.data, pos: b.pos };
    dynamics(b, arm);
    kinematics(&mut copy, arm);
}

/// Parameter-file text: raw bytes, or the paper's file in TOML or JSON with
/// one value replaced by decoded bytes.
fn parameter_text(b: &mut Bytes) {
    let kind = b.u8() % 4;
    let text = if kind < 2 {
        b.rest_text()
    } else {
        let p = Params::default();
        let json = kind == 3;
        let base = if json { p.to_json_string().expect("serialize") } else { p.to_toml_string().expect("serialize") };
        let line = b.u8() as usize;
        const WORDS: [&str; 24] = [
            "nan", "inf", "-inf", "+inf", "NaN", "1e400", "-1e400", "1e-400", "-0.0", "0", "-1", "\"0.7\"", "true", "[0.7]",
            "{}", "null", "0x10", "1_000.5", ".5", "", "\"reference\"", "\"flipped\"", "reference", "\"sideways\"",
        ];
        let token = match b.u8() % 4 {
            0 => WORDS[(b.u8() % 24) as usize].to_string(),
            1 => format!("{:?}", b.f64(-1.0, 2.0)),
            2 => format!("{:e}", b.f64(-1e3, 1e3)),
            _ => b.rest_text(),
        };
        let sep = if json { ':' } else { '=' };
        let mut lines: Vec<String> = base.lines().map(str::to_string).collect();
        let with_value: Vec<usize> = (0..lines.len()).filter(|&i| lines[i].contains(sep)).collect();
        if !with_value.is_empty() {
            let i = with_value[line % with_value.len()];
            let key = lines[i].split(sep).next().unwrap_or("").to_string();
            let comma = if json && lines[i].trim_end().ends_with(',') { "," } else { "" };
            lines[i] = format!("{key}{sep} {token}{comma}");
        }
        lines.join("\n")
    };
    for r in [Params::from_toml_str(&text), Params::from_json_str(&text)] {
        match r {
            Ok(p) => {
                assert!(p.validate().is_ok(), "a file parsed into invalid parameters: {text:?}");
                // What loads also saves and loads back (TOML exactly).
                let again = Params::from_toml_str(&p.to_toml_string().expect("serialize")).expect("reload");
                assert_eq!(again, p, "TOML round trip of a loaded file");
            }
            Err(e) => assert!(
                matches!(e, Error::ParameterFile(_) | Error::InvalidParameter { .. } | Error::InconsistentParameters { .. }),
                "parsing refused with {e}"
            ),
        }
    }
}
