//! Inverse kinematics (docs/model.md §7): the active coordinates q that put
//! the tool point at a target E (and, for arms of three or more links, the
//! tool at a pitch).
//!
//! # The computation
//!
//! A target E = (x, y, z) (world, m) fixes, for a slewing arm, its distance
//! from the slew axis |ρ| = √(x² + y²) and its height h = z; the arm plane
//! reaches it from either side ([`Reach`]): in front (ρ > 0,
//! θ1 = atan2(y, x)) or behind (ρ < 0, θ1 = atan2(y, x) ± π). A fixed-base
//! arm's plane is the world's x–z plane: y must be 0.
//!
//! In the plane the links form a chain of vectors v_k (pivot to next pivot,
//! the last to the tool point), each turned by its link's angle φ_k:
//! E = B + Σ R(φ_k) v_k, B the first pivot. In closed form:
//!
//! - one link: E on the circle about B of radius |v_1|;
//! - two links: the two-link cosine law, both elbows ([`Elbow`]);
//! - three links with a pitch φ_3: the wrist W = E − R(φ_3) v_3, then two
//!   links to W.
//!
//! Longer chains, and three links without a pitch, have no closed form:
//! damped least squares on the strokes, from a start, finds one solution
//! ([`Method::DampedLeastSquares`]).
//!
//! The joint angles then fix the strokes loop by loop: a direct loop's
//! stroke is its pins' distance; a four-bar's linkage pin lies where the
//! rocker's and the coupler's circles meet (each of those points that
//! keeps the configured assembly modes is a branch). Every candidate is
//! kept only if its strokes and slew lie within their limits (closed
//! intervals, rounding allowed: [`STROKE_TOL`], [`SLEW_TOL`]) and if closing
//! the loops at it ([`Arm::closure`]) gives back its joint angles (so it is
//! in the configured assembly modes).
//!
//! # Why not the paper's formula
//!
//! The paper's §2.3, eq. (8), computes θ1 = arcsin(A/√(1 + A²)) with
//! A = yE/xE: that is atan(yE/xE), only valid for |θ1| < π/2 and blind to
//! which side of the slew axis E is on. On the paper's own path ρE < 0 and
//! θ1 passes π/2 at t = 9 s, from where the formula returns θ1 − π, a pose
//! that needs d4 below its limit. Here both sides are solved with atan2.

#[cfg(not(feature = "std"))]
use crate::prelude::Float;
use core::f64::consts::PI;

use crate::model::arm::Arm;
use crate::fixed::{AsCoords, Coords, Dependent, MAX_LINKS};
use crate::error::{check_finite, Error, Result, Unreachable};
use crate::model::Drive;
use crate::planar::{cross, Rot, V2};
use crate::Vector3;

/// A stroke within this distance (m) outside a stroke limit counts as on the
/// limit, and so inside.
pub const STROKE_TOL: f64 = 1e-9;
/// A slew angle within this distance (rad) outside a slew limit counts as on
/// the limit, and so inside.
pub const SLEW_TOL: f64 = 1e-9;
/// A target closer than this (m) to the slew axis is on it: θ1 is taken as
/// undetermined there.
pub const AXIS_TOL: f64 = 1e-12;
/// A one-link arm's target this close (m, relative to the link's length)
/// to its circle is on it; a fixed-base arm's target this close to its
/// plane is in it.
pub const ON_TOL: f64 = 1e-9;
/// Rounding allowance of the two-link reach test, on the cosine law.
const REACH_TOL: f64 = 1e-12;
/// Joint angles of a candidate and of the closure at its q must agree to
/// this (rad).
const ANGLE_TOL: f64 = 1e-7;

/// Which side of the slew axis the arm plane reaches the target from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Reach {
    /// ρ ≥ 0: θ1 = atan2(y, x), the target in front of the slew axis (the
    /// only side of a fixed-base arm).
    Front,
    /// ρ < 0: θ1 = atan2(y, x) ± π, the target behind the slew axis.
    Behind,
}

/// Which elbow of the two-link problem: the sign of v_1 × v_2, the turn
/// from the first link's vector to the second's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Elbow {
    /// v_1 × v_2 ≥ 0 (for the paper's arm sin θ5 ≥ 0, loop 2's reference
    /// mode).
    Positive,
    /// v_1 × v_2 < 0.
    Negative,
}

/// How a solution was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// In closed form.
    ClosedForm,
    /// By damped least squares from a start (chains with no closed form),
    /// in this many iterations.
    DampedLeastSquares {
        /// Iterations taken.
        iterations: usize,
    },
}

/// One inverse-kinematics solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolution {
    /// Active coordinates q (rad, m).
    pub q: Coords,
    /// Dependent coordinates z, equal to `arm.closure(&q).z`.
    pub z: Dependent,
    /// The side of the slew axis.
    pub reach: Reach,
    /// The elbow of the two-link problem (`None` for one link).
    pub elbow: Option<Elbow>,
    /// Which of a four-bar's linkage-pin points each loop took (bit k set:
    /// the second point of loop k); 0 without four-bars.
    pub linkage_branch: u32,
    /// How it was found.
    pub method: Method,
}

impl IkSolution {
    const PLACEHOLDER: IkSolution = IkSolution {
        q: Coords::zeros(0),
        z: Dependent::zeros(0),
        reach: Reach::Front,
        elbow: None,
        linkage_branch: 0,
        method: Method::ClosedForm,
    };
}

/// All inverse-kinematics solutions of one target: a fixed-capacity list (no
/// heap). Dereferences to `[IkSolution]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolutions {
    items: [IkSolution; IkSolutions::CAPACITY],
    len: usize,
}

impl IkSolutions {
    /// Most solutions kept: two sides × two elbows × two linkage-pin points
    /// for up to two four-bars (further branches, which need three or more
    /// four-bars, are dropped).
    pub const CAPACITY: usize = 16;

    const fn new() -> Self {
        IkSolutions { items: [IkSolution::PLACEHOLDER; Self::CAPACITY], len: 0 }
    }

    fn push(&mut self, s: IkSolution) {
        if let Some(slot) = self.items.get_mut(self.len) {
            *slot = s;
            self.len += 1;
        }
    }

    /// The solutions as a slice.
    #[inline]
    pub fn as_slice(&self) -> &[IkSolution] {
        &self.items[..self.len]
    }

    /// The solution nearest `q` in q-space (slew compared modulo 2π).
    pub fn nearest(&self, q: &[f64], slews: bool) -> Option<&IkSolution> {
        let mut best: Option<(&IkSolution, f64)> = None;
        for s in self.as_slice() {
            let d = q_distance2(&s.q, q, slews);
            if best.is_none_or(|(_, bd)| d < bd) {
                best = Some((s, d));
            }
        }
        best.map(|(s, _)| s)
    }

    /// The solution with the smallest |θ1| (the first for a fixed base).
    pub fn smallest_slew(&self) -> Option<&IkSolution> {
        let mut best: Option<&IkSolution> = None;
        for s in self.as_slice() {
            if best.is_none_or(|b| s.q.first().map(|x| x.abs()) < b.q.first().map(|x| x.abs())) {
                best = Some(s);
            }
        }
        best
    }
}

impl core::ops::Deref for IkSolutions {
    type Target = [IkSolution];
    #[inline]
    fn deref(&self) -> &[IkSolution] {
        self.as_slice()
    }
}

/// Failure of [`Arm::ik_path`]: the index of the first target that could not
/// be solved, and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("inverse kinematics of path point {index}: {error}")]
pub struct IkPathError {
    /// Index into `targets` of the point that failed.
    pub index: usize,
    /// Why it failed.
    #[source]
    pub error: Error,
}

/// Squared distance in q with the slew compared modulo 2π.
fn q_distance2(a: &[f64], b: &[f64], slews: bool) -> f64 {
    a.iter()
        .zip(b)
        .enumerate()
        .map(|(i, (x, y))| {
            let d = if slews && i == 0 { crate::algorithms::check_route::wrap_angle(x - y) } else { x - y };
            d * d
        })
        .sum()
}

/// The largest |θ1| (rad) [`Arm::ik_near`] continues from: its ulp is
/// about 1.2e-10 rad, so the solution's slew angle keeps the tool on the
/// target to well within the IK tolerance.
pub const MAX_PREVIOUS_SLEW: f64 = 1e6;

/// How the slew angle is chosen.
#[derive(Clone, Copy)]
enum Slew {
    /// Off the axis: from atan2, shifted by 2kπ into the limits nearest this.
    Near(f64),
    /// On the axis, continuing a path: this θ1.
    Fixed(f64),
    /// On the axis without a previous θ1: only classifies.
    Any,
}

/// What happened to the candidates, for the error's reason.
#[derive(Default)]
struct Tally {
    slew_only: bool,
    mode_only: bool,
    in_mode: bool,
    strokes_bad: bool,
    passes: bool,
}

/// In-plane joint angles of a candidate (absolute link angles φ_k), with
/// its elbow.
#[derive(Clone, Copy)]
struct Chain {
    phi: [f64; MAX_LINKS],
    elbow: Option<Elbow>,
}

impl Arm {
    /// The chain's link vectors v_k (pivot to next pivot, the last to the
    /// tool), each in its link's frame, and the first pivot B in the plane.
    fn chain_vectors(&self) -> ([V2; MAX_LINKS], V2) {
        let m = &self.m;
        let mut v = [V2::zeros(); MAX_LINKS];
        for k in 0..m.k {
            v[k] = if k + 1 < m.k { m.joints[k + 1].pivot() } else { m.tool };
        }
        (v, m.base_origin + m.joints[0].pivot())
    }

    /// θ + 2kπ inside the slew limits (± [`SLEW_TOL`]) nearest `near`.
    fn slew_representative(&self, theta: f64, near: f64) -> Option<f64> {
        let (lo, hi) = (self.m.slew_limits.0 - SLEW_TOL, self.m.slew_limits.1 + SLEW_TOL);
        if (lo..=hi).contains(&theta) && (theta - near).abs() <= PI {
            return Some(theta);
        }
        let tau = 2.0 * PI;
        let kmin = if lo.is_finite() { ((lo - theta) / tau).ceil() } else { f64::NEG_INFINITY };
        let kmax = if hi.is_finite() { ((hi - theta) / tau).floor() } else { f64::INFINITY };
        if kmin > kmax {
            return None;
        }
        let k = ((near - theta) / tau).round().clamp(kmin, kmax);
        let t = theta + k * tau;
        (lo..=hi).contains(&t).then_some(t)
    }

    /// Closed-form in-plane solutions for a target (ρ, h) and an optional
    /// pitch: up to two chains (the elbows). `Err` = out of reach.
    fn plane_closed_form(&self, t: V2, pitch: Option<f64>, out: &mut [Option<Chain>; 2]) -> core::result::Result<(), Unreachable> {
        let (v, b) = self.chain_vectors();
        let k = self.m.k;
        let angle = |p: &V2| p.y.atan2(p.x);
        // Two links from `origin` to `target`: (φ_1, φ_2) per elbow.
        let two = |target: V2, v1: V2, v2: V2| -> core::result::Result<[Option<(f64, f64, Elbow)>; 2], Unreachable> {
            let w = target;
            let (a1, a2) = (v1.norm(), v2.norm());
            let cb = (w.norm_squared() - a1 * a1 - a2 * a2) / (2.0 * a1 * a2);
            if cb.is_nan() || cb.abs() > 1.0 + REACH_TOL {
                return Err(Unreachable::OutOfReach);
            }
            let cb = cb.clamp(-1.0, 1.0);
            let sb_abs = (1.0 - cb * cb).max(0.0).sqrt();
            let mut res = [None, None];
            for (i, (sb, elbow)) in [(sb_abs, Elbow::Positive), (-sb_abs, Elbow::Negative)].into_iter().enumerate() {
                if i == 1 && sb_abs == 0.0 {
                    break;
                }
                // β: angle from v_1's world direction to v_2's.
                let g1 = angle(&w) - (a2 * sb).atan2(a1 + a2 * cb);
                let phi1 = g1 - angle(&v1);
                let phi2 = g1 + sb.atan2(cb) - angle(&v2);
                res[i] = Some((phi1, phi2, elbow));
            }
            Ok(res)
        };
        match (k, pitch) {
            (1, None) => {
                let w = t - b;
                let a = v[0].norm();
                if (w.norm() - a).abs() > ON_TOL * a.max(1.0) {
                    return Err(Unreachable::OutOfReach);
                }
                let mut phi = [0.0; MAX_LINKS];
                phi[0] = angle(&w) - angle(&v[0]);
                out[0] = Some(Chain { phi, elbow: None });
            }
            (2, None) => {
                for (slot, s) in out.iter_mut().zip(two(t - b, v[0], v[1])?) {
                    *slot = s.map(|(p1, p2, elbow)| {
                        let mut phi = [0.0; MAX_LINKS];
                        (phi[0], phi[1]) = (p1, p2);
                        Chain { phi, elbow: Some(elbow) }
                    });
                }
            }
            (3, Some(p)) => {
                let (s3, c3) = p.sin_cos();
                let wrist = t - Rot { c: c3, s: s3 }.apply(&v[2]) - b;
                for (slot, s) in out.iter_mut().zip(two(wrist, v[0], v[1])?) {
                    *slot = s.map(|(p1, p2, elbow)| {
                        let mut phi = [0.0; MAX_LINKS];
                        (phi[0], phi[1], phi[2]) = (p1, p2, p);
                        Chain { phi, elbow: Some(elbow) }
                    });
                }
            }
            _ => return Err(Unreachable::NotConverged),
        }
        Ok(())
    }

    /// Whether the chain has a closed form for this kind of target.
    fn has_closed_form(&self, pitch: Option<f64>) -> bool {
        matches!((self.m.k, pitch.is_some()), (1, false) | (2, false) | (3, true))
    }

    /// The strokes of every branch for absolute link angles `phi`: per loop
    /// the pins' distance (direct), or per linkage-pin point (four-bar).
    /// Each branch checks the assembly modes; `push` gets (strokes, branch
    /// bits). Returns whether any branch kept the modes.
    fn strokes_of(&self, phi: &[f64; MAX_LINKS], mut push: impl FnMut(&[f64; MAX_LINKS], u32)) -> bool {
        let m = &self.m;
        let k = m.k;
        // Frames from the absolute angles.
        let mut o = [V2::zeros(); MAX_LINKS + 1];
        let mut r = [Rot::IDENTITY; MAX_LINKS + 1];
        o[0] = m.base_origin;
        for i in 0..k {
            let (s, c) = phi[i].sin_cos();
            o[i + 1] = o[i] + r[i].apply(&m.joints[i].pivot());
            r[i + 1] = Rot { c, s };
        }
        let at = |f: usize, p: &V2| o[f] + r[f].apply(p);
        // Per loop its one (direct) or up to two (four-bar) strokes.
        let mut options = [[f64::NAN; 2]; MAX_LINKS];
        for (i, j) in m.joints().iter().enumerate() {
            let p = at(j.p_link, &j.p);
            let side = |o: V2, a: V2, b: V2| cross(&(a - o), &(b - o));
            match &j.drive {
                Drive::Direct(t) => {
                    let x = at(i + 1, &t.x);
                    let piv = o[i + 1];
                    if side(piv, p, x) * t.sigma >= -1e-12 {
                        options[i][0] = (x - p).norm() - j.l0;
                    }
                }
                Drive::FourBar { rocker, coupler, coupler_len, .. } => {
                    let jp = at(i, &rocker.pivot);
                    let kp = at(i + 1, &coupler.x);
                    let piv = o[i + 1];
                    let (ra, rc) = (rocker.a, *coupler_len);
                    let w = kp - jp;
                    let dist = w.norm();
                    if !(dist > 0.0) {
                        continue;
                    }
                    let ca = (ra * ra + dist * dist - rc * rc) / (2.0 * ra * dist);
                    if !(ca.abs() <= 1.0 + REACH_TOL) {
                        continue;
                    }
                    let ca = ca.clamp(-1.0, 1.0);
                    let sa = (1.0 - ca * ca).max(0.0).sqrt();
                    let wh = w * (1.0 / dist);
                    for (bi, s) in [sa, -sa].into_iter().enumerate() {
                        let h = jp + (wh * ca + crate::planar::perp(&wh) * s) * ra;
                        let rocker_ok = side(jp, p, h) * rocker.sigma >= -1e-12;
                        let coupler_ok = side(piv, h, kp) * coupler.sigma >= -1e-12;
                        if rocker_ok && coupler_ok {
                            options[i][bi] = (h - p).norm() - j.l0;
                        }
                        if sa == 0.0 {
                            break;
                        }
                    }
                }
            }
        }
        // Every combination of the options.
        let mut any = false;
        let combos = 1u32 << k;
        for bits in 0..combos {
            let mut d = [0.0; MAX_LINKS];
            let mut ok = true;
            for i in 0..k {
                let b = ((bits >> i) & 1) as usize;
                let x = options[i][b];
                if x.is_nan() {
                    ok = false;
                    break;
                }
                d[i] = x;
            }
            // A second option only for four-bars that have one.
            let redundant = (0..k).any(|i| (bits >> i) & 1 == 1 && matches!(m.joints[i].drive, Drive::Direct(_)));
            if ok && !redundant {
                any = true;
                push(&d, bits);
            }
        }
        any
    }

    /// Solves the target (all branches); the heart of [`Arm::ik`].
    fn ik_solve(&self, target: &Vector3, pitch: Option<f64>, slew: Slew, start: Option<&[f64]>) -> Result<IkSolutions> {
        check_finite("target", target.as_slice())?;
        if let Some(p) = pitch {
            check_finite("pitch", &[p])?;
        }
        let k = self.m.k;
        if pitch.is_some() && k < 3 {
            return Err(Error::InvalidOption {
                name: "pitch",
                value: pitch.unwrap_or(f64::NAN),
                requirement: "is fixed by the tool point for arms of 1 or 2 links: give the point only",
            });
        }
        let (x, y, ze) = (target[0], target[1], target[2]);
        let unreachable = |why| Error::Unreachable { x, y, z: ze, why };
        let slews = self.m.slew;
        let rho_abs = if slews { x.hypot(y) } else { x.abs() };
        if !slews && y.abs() > ON_TOL * (1.0 + x.abs() + ze.abs()) {
            return Err(unreachable(Unreachable::OffPlane));
        }
        let on_axis = slews && rho_abs <= AXIS_TOL;
        let slew = match slew {
            Slew::Near(_) | Slew::Any if on_axis => Slew::Any,
            Slew::Fixed(t) if !on_axis => Slew::Near(t),
            other => other,
        };
        let sides: &[Reach] = if !slews { &[Reach::Front] } else if on_axis { &[Reach::Front] } else { &[Reach::Front, Reach::Behind] };
        let closed = self.has_closed_form(pitch);
        let mut out = IkSolutions::new();
        let mut tally = Tally::default();
        let mut reached = false;
        let mut not_converged = false;
        for &reach in sides {
            let (rho, theta_raw) = if !slews {
                (x, 0.0)
            } else {
                match reach {
                    Reach::Front => (rho_abs, y.atan2(x)),
                    Reach::Behind => {
                        let t = (-y).atan2(-x);
                        (-rho_abs, if t <= -PI { PI } else { t })
                    }
                }
            };
            let theta1 = if !slews {
                Some(0.0)
            } else {
                match slew {
                    Slew::Near(near) => self.slew_representative(theta_raw, near),
                    Slew::Fixed(t) => (t >= self.m.slew_limits.0 - SLEW_TOL && t <= self.m.slew_limits.1 + SLEW_TOL).then_some(t),
                    Slew::Any => Some(if self.m.slew_limits.0.is_finite() && self.m.slew_limits.1.is_finite() {
                        0.5 * (self.m.slew_limits.0 + self.m.slew_limits.1)
                    } else {
                        0.0
                    }),
                }
            };
            let plane_target = V2::new(rho, ze);
            let mut candidates: [Option<(Chain, Method)>; 2] = [None, None];
            if closed {
                let mut chains = [None, None];
                match self.plane_closed_form(plane_target, pitch, &mut chains) {
                    Ok(()) => reached = true,
                    Err(_) => continue,
                }
                for (c, ch) in candidates.iter_mut().zip(chains) {
                    *c = ch.map(|ch| (ch, Method::ClosedForm));
                }
            } else {
                match self.dls(plane_target, pitch, start) {
                    Some((ch, it)) => {
                        reached = true;
                        candidates[0] = Some((ch, Method::DampedLeastSquares { iterations: it }));
                    }
                    None => {
                        not_converged = true;
                        continue;
                    }
                }
            }
            for (chain, method) in candidates.iter().flatten() {
                let in_mode = self.strokes_of(&chain.phi, |d, bits| {
                    let strokes_ok = (0..k).all(|i| {
                        let (lo, hi) = self.m.joints[i].stroke;
                        d[i] >= lo - STROKE_TOL && d[i] <= hi + STROKE_TOL
                    });
                    if !strokes_ok {
                        tally.strokes_bad = true;
                        return;
                    }
                    let Some(t1) = theta1 else {
                        tally.slew_only = true;
                        return;
                    };
                    let mut q = Coords::zeros(0);
                    if slews {
                        q.push(t1);
                    }
                    for &di in &d[..k] {
                        q.push(di);
                    }
                    // The closure at q must give back these link angles: the
                    // candidate is then in the configured assembly modes.
                    let Ok(cl) = self.closure(&q) else {
                        tally.strokes_bad = true;
                        return;
                    };
                    let mut phi = 0.0;
                    let mut ok = true;
                    let (zat, _) = crate::algorithms::closure::z_layout(&self.m);
                    for i in 0..k {
                        phi += cl.z[zat[i]];
                        if crate::algorithms::check_route::wrap_angle(phi - chain.phi[i]).abs() > ANGLE_TOL {
                            ok = false;
                        }
                    }
                    if !ok {
                        tally.mode_only = true;
                        return;
                    }
                    tally.passes = true;
                    if !matches!(slew, Slew::Any) {
                        out.push(IkSolution { q, z: cl.z, reach, elbow: chain.elbow, linkage_branch: bits, method: *method });
                    }
                });
                tally.in_mode |= in_mode;
                if !in_mode {
                    tally.mode_only = true;
                }
            }
        }
        if !out.as_slice().is_empty() {
            return Ok(out);
        }
        let why = if !reached {
            if not_converged { Unreachable::NotConverged } else { Unreachable::OutOfReach }
        } else if tally.passes {
            Unreachable::OnSlewAxis
        } else if tally.slew_only {
            Unreachable::SlewRange
        } else if tally.strokes_bad {
            Unreachable::StrokeLimits
        } else {
            Unreachable::AssemblyMode
        };
        Err(unreachable(why))
    }

    /// Damped least squares on the strokes for an in-plane target (and
    /// pitch), from `start` (q, or mid-travel): (ρ, h, pitch) − target
    /// driven to ≤ 1e-12 m (rad) by Δd = Jᵀ(JJᵀ + λ²I)⁻¹e, strokes kept
    /// inside their travel. Returns the link angles and the iterations.
    fn dls(&self, target: V2, pitch: Option<f64>, start: Option<&[f64]>) -> Option<(Chain, usize)> {
        let k = self.m.k;
        let off = self.m.slew as usize;
        let mut d = [0.0; MAX_LINKS];
        for i in 0..k {
            let (lo, hi) = self.m.joints[i].stroke;
            d[i] = match start {
                Some(q) if q.len() == self.m.n() => q[off + i].clamp(lo, hi),
                _ => 0.5 * (lo + hi),
            };
        }
        let rows = if pitch.is_some() { 3 } else { 2 };
        let mut lambda = 1e-3;
        let scale = {
            let (v, _) = self.chain_vectors();
            v[..k].iter().map(|x| x.norm()).sum::<f64>().max(1e-3)
        };
        for it in 0..500 {
            let (x, p, jac) = self.plane_tool_jacobian(&d[..k]).ok()?;
            let mut e = [target.x - x.x, target.y - x.y, 0.0];
            if let Some(pt) = pitch {
                e[2] = crate::algorithms::check_route::wrap_angle(pt - p) * scale;
            }
            let err = e[..rows].iter().map(|v| v * v).sum::<f64>().sqrt();
            if err <= 1e-12 * scale {
                let mut phi = [0.0; MAX_LINKS];
                let mut q = Coords::zeros(0);
                if self.m.slew {
                    q.push(0.0);
                }
                for &di in &d[..k] {
                    q.push(di);
                }
                let cl = self.closure(&q).ok()?;
                let (zat, _) = crate::algorithms::closure::z_layout(&self.m);
                let mut acc = 0.0;
                for i in 0..k {
                    acc += cl.z[zat[i]];
                    phi[i] = acc;
                }
                let (v, _) = self.chain_vectors();
                let elbow = if k >= 2 {
                    let (s0, c0) = phi[0].sin_cos();
                    let (s1, c1) = phi[1].sin_cos();
                    let w1 = Rot { c: c0, s: s0 }.apply(&v[0]);
                    let w2 = Rot { c: c1, s: s1 }.apply(&v[1]);
                    Some(if cross(&w1, &w2) >= 0.0 { Elbow::Positive } else { Elbow::Negative })
                } else {
                    None
                };
                return Some((Chain { phi, elbow }, it));
            }
            // J (rows × k), pitch row scaled like a length.
            let mut jm = [[0.0; MAX_LINKS]; 3];
            jm[0] = jac[0];
            jm[1] = jac[1];
            for i in 0..k {
                jm[2][i] = jac[2][i] * scale;
            }
            // A = J Jᵀ + λ² I (rows × rows), solve A y = e, Δd = Jᵀ y.
            let mut a = [[0.0; 3]; 3];
            for r in 0..rows {
                for c in 0..rows {
                    a[r][c] = (0..k).map(|i| jm[r][i] * jm[c][i]).sum::<f64>() + if r == c { lambda * lambda * scale * scale } else { 0.0 };
                }
            }
            let yv = solve3(&a, &e, rows)?;
            let mut trial = d;
            for i in 0..k {
                let step: f64 = (0..rows).map(|r| jm[r][i] * yv[r]).sum();
                let (lo, hi) = self.m.joints[i].stroke;
                trial[i] = (d[i] + step).clamp(lo, hi);
            }
            // Accept if the error falls; else damp more.
            let new_err = self.plane_tool_jacobian(&trial[..k]).ok().map(|(x2, p2, _)| {
                let mut e2 = [target.x - x2.x, target.y - x2.y, 0.0];
                if let Some(pt) = pitch {
                    e2[2] = crate::algorithms::check_route::wrap_angle(pt - p2) * scale;
                }
                e2[..rows].iter().map(|v| v * v).sum::<f64>().sqrt()
            });
            match new_err {
                Some(ne) if ne < err => {
                    d = trial;
                    lambda = (lambda * 0.3).max(1e-9);
                }
                _ => {
                    lambda *= 4.0;
                    if lambda > 1e6 {
                        return None;
                    }
                }
            }
        }
        None
    }

    /// All inverse-kinematics solutions for the tool point `target`
    /// (world, m) — closed form where the chain has one, every branch —
    /// as described in the [module docs](crate::algorithms::ik). Arms of three or more
    /// links are also positioned by the tool's pitch: use
    /// [`Arm::ik_with_pitch`]; without it their chain has no closed form and
    /// damped least squares from mid-travel finds one solution.
    ///
    /// Errors: [`Error::NonFinite`] for a non-finite target;
    /// [`Error::Unreachable`] when no candidate survives, with the reason in
    /// this order: out of reach (or, for damped least squares, not
    /// converged), on the slew axis, slew range, stroke limits, assembly
    /// mode.
    ///
    /// ```
    /// use hydroarm::Arm;
    /// let arm = Arm::default();
    /// let q = [2.5, 0.15, 0.25];
    /// let e = arm.ee_position(&q).unwrap();
    /// let sols = arm.ik(&e).unwrap();
    /// assert!(sols.iter().any(|s| s.q.max_abs_diff(&q) < 1e-9));
    /// ```
    pub fn ik(&self, target: &Vector3) -> Result<IkSolutions> {
        self.ik_solve(target, None, Slew::Near(0.0), None)
    }

    /// As [`Arm::ik`], with the tool's pitch (rad, the last link's x axis
    /// above the horizontal, [`Arm::tool_pitch`]) for arms of three or more
    /// links: closed form for three links, damped least squares beyond.
    pub fn ik_with_pitch(&self, target: &Vector3, pitch: f64) -> Result<IkSolutions> {
        self.ik_solve(target, Some(pitch), Slew::Near(0.0), None)
    }

    /// The solution for `target` (and `pitch`) that continues the branch of
    /// `previous_q`: the nearest in q (slew modulo 2π); its slew angle is
    /// the representative nearest the previous one. Damped least squares
    /// starts from `previous_q`. On the slew axis the previous slew angle
    /// is kept. A previous slew angle beyond ±[`MAX_PREVIOUS_SLEW`] rad is
    /// refused ([`Error::InvalidOption`]): there a turn of 2π is below the
    /// angle's rounding, and no nearby representative puts the tool on the
    /// target.
    pub fn ik_near(&self, target: &Vector3, pitch: Option<f64>, previous_q: &(impl AsCoords + ?Sized)) -> Result<IkSolution> {
        let prev = previous_q.coords();
        crate::error::check_input("previous_q", prev, self.m.n())?;
        if self.m.slew && prev[0].abs() > MAX_PREVIOUS_SLEW {
            return Err(Error::InvalidOption {
                name: "previous_q[0]",
                value: prev[0],
                requirement: "a previous slew angle must lie within [-1e6, 1e6] rad (beyond, its rounding exceeds 1e-10 rad)",
            });
        }
        let slew = if self.m.slew { Slew::Fixed(prev[0]) } else { Slew::Near(0.0) };
        let sols = self.ik_solve(target, pitch, slew, Some(prev))?;
        sols.nearest(prev, self.m.slew)
            .copied()
            .ok_or(Error::Unreachable { x: target[0], y: target[1], z: target[2], why: Unreachable::OutOfReach })
    }

    /// Solves a path of targets point by point, calling `f(index, &solution)`
    /// for each: the first by [`Arm::ik_near`] from `q0`, or, without `q0`,
    /// the solution of [`Arm::ik`] with the smallest |θ1|; every later point
    /// from the one before. `pitches`, if given, must be as long as
    /// `targets`. Allocation-free. Stops at the first point that fails.
    pub fn ik_path_each<F>(&self, targets: &[Vector3], pitches: Option<&[f64]>, q0: Option<&[f64]>, mut f: F) -> Result<(), IkPathError>
    where
        F: FnMut(usize, &IkSolution),
    {
        if let Some(p) = pitches
            && p.len() != targets.len()
        {
            return Err(IkPathError {
                index: p.len().min(targets.len()),
                error: Error::InvalidOption { name: "pitches.len()", value: p.len() as f64, requirement: "must equal targets.len()" },
            });
        }
        let mut prev: Option<Coords> = q0.and_then(Coords::from_slice);
        for (index, target) in targets.iter().enumerate() {
            let pitch = pitches.map(|p| p[index]);
            let sol = match prev {
                Some(ref q) => self.ik_near(target, pitch, q),
                None => self.ik_solve(target, pitch, Slew::Near(0.0), None).and_then(|s| {
                    s.smallest_slew().copied().ok_or(Error::Unreachable { x: target[0], y: target[1], z: target[2], why: Unreachable::OutOfReach })
                }),
            }
            .map_err(|error| IkPathError { index, error })?;
            f(index, &sol);
            prev = Some(sol.q);
        }
        Ok(())
    }

    /// As [`Arm::ik_path_each`], writing each point's q into `out[i]`
    /// (`out` as long as `targets`).
    pub fn ik_path(&self, targets: &[Vector3], pitches: Option<&[f64]>, q0: Option<&[f64]>, out: &mut [Coords]) -> Result<(), IkPathError> {
        if out.len() != targets.len() {
            return Err(IkPathError {
                index: out.len().min(targets.len()),
                error: Error::InvalidOption { name: "out.len()", value: out.len() as f64, requirement: "must equal targets.len()" },
            });
        }
        self.ik_path_each(targets, pitches, q0, |i, s| {
            if let Some(slot) = out.get_mut(i) {
                *slot = s.q;
            }
        })
    }
}

/// Solves the leading `n` × `n` block of A y = b (n ≤ 3) by Gaussian
/// elimination with partial pivoting.
fn solve3(a: &[[f64; 3]; 3], b: &[f64; 3], n: usize) -> Option<[f64; 3]> {
    let mut m = *a;
    let mut y = *b;
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))?;
        if !(m[p][c].abs() > 0.0) {
            return None;
        }
        m.swap(c, p);
        y.swap(c, p);
        for r in c + 1..n {
            let f = m[r][c] / m[c][c];
            for cc in c..n {
                m[r][cc] -= f * m[c][cc];
            }
            y[r] -= f * y[c];
        }
    }
    let mut x = [0.0; 3];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|cc| m[r][cc] * x[cc]).sum();
        x[r] = (y[r] - s) / m[r][r];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}
