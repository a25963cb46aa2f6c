//! Inverse kinematics (MODEL.md §2, §3, §6): the active coordinates
//! q = (θ1, d4, d7) that put the end effector at a given point E.
//!
//! # The computation
//!
//! A target E = (x, y, z) (world, m) fixes its distance from the slew axis,
//! |ρE| = √(x² + y²), and its height hE = z; the arm plane through E can be
//! entered from either side:
//!
//! - *front* ([`Reach::Front`]): ρE = +√(x² + y²), θ1 = atan2(y, x);
//! - *behind* ([`Reach::Behind`]): ρE = −√(x² + y²), θ1 = atan2(y, x) ± π,
//!   wrapped into (−π, π].
//!
//! In the arm plane boom and arm are a two-link chain from B = (0, l1)
//! (MODEL.md §2):
//!
//! ```text
//! (ρE, hE − l1) = l2 u(θ2) + l5 u(θ2 + θ5)
//! cos θ5 = (ρE² + (hE − l1)² − l2² − l5²) / (2 l2 l5)
//! sin θ5 = ±√(1 − cos² θ5)                          (the elbow, [`Elbow`])
//! θ2 = atan2(hE − l1, ρE) − atan2(l5 sin θ5, l2 + l5 cos θ5)
//! ```
//!
//! and the strokes follow from the loops' cosine laws (MODEL.md §3):
//!
//! ```text
//! (l3 + d4)² = l11² + l22² + 2 l11 l22 sin θ2
//! (l6 + d7)² = l51² + l21² + 2 l51 l21 cos θ5
//! ```
//!
//! That gives up to four candidates (two sides × two elbows). Each is kept
//! only if it lies in the configured assembly modes ([`Params::loop1_mode`]:
//! sign · cos θ2 ≥ 0; [`Params::loop2_mode`]: sign · sin θ5 ≥ 0, the sign
//! being [`AssemblyMode::sign`]), its strokes lie in the closed intervals
//! [`d4_min`, `d4_max`] and [`d7_min`, `d7_max`] and its θ1 in
//! [`theta1_min`, `theta1_max`]. A value on a limit up to rounding counts as
//! inside: [`STROKE_TOL`] (m) for strokes, [`SLEW_TOL`] (rad) for θ1 — at
//! t = 0 of the paper's path d4 = d7 = 0.1 lie exactly on their lower limits.
//! The dependent coordinates z of each solution come from
//! [`Arm::closure`] at its q, so they agree with it exactly.
//!
//! Since loop 2's assembly mode is the sign of sin θ5, it fixes the elbow: of
//! the four candidates at most two (front and behind) survive the mode
//! filter, and usually the stroke limits leave one.
//!
//! # Why not the paper's formula
//!
//! The paper's §2.3, eq. (8), computes θ1 = arcsin(A/√(1 + A²)) with
//! A = yE/xE. That is atan(yE/xE), which only takes values in (−π/2, π/2)
//! and is undefined at xE = 0; it cannot tell E in front of the slew axis
//! from E behind it. On the paper's own path ρE < 0 and θ1 = πt/18 passes
//! π/2 at t = 9 s (MODEL.md §6): from there on the formula returns θ1 − π,
//! which with ρE > 0 is a different pose of the arm (one that needs
//! d4 ≈ 0.05 < d4_min at t = 10 s). Its eq. (9) has the right magnitude
//! (yE²/B² = xE² + yE² = ρE², so cos θ5 is the two-link cosine law) but is
//! 0/0 wherever yE = 0 (t = 0 on the paper's path), fixes
//! sin θ5 = +√(1 − C²) (p > 0: only the reference mode of loop 2) and
//! leaves the ± of sin θ2 unchosen; that ± is exactly the front/behind
//! choice above. Here both sides are solved with atan2, and the limits and
//! assembly modes choose.
//!
//! [`Params::loop1_mode`]: crate::Params::loop1_mode
//! [`Params::loop2_mode`]: crate::Params::loop2_mode
//! [`AssemblyMode::sign`]: crate::AssemblyMode::sign
//! [`d4_min`]: crate::Params::d4_min
//! [`d4_max`]: crate::Params::d4_max
//! [`d7_min`]: crate::Params::d7_min
//! [`d7_max`]: crate::Params::d7_max
//! [`theta1_min`]: crate::Params::theta1_min
//! [`theta1_max`]: crate::Params::theta1_max

use core::f64::consts::PI;

use crate::arm::Arm;
use crate::closure::{wrap_angle, Closure, Triangle};
use crate::error::{check_finite, Error, Result, Unreachable};
use crate::{Vector2, Vector3, Vector4};

/// A stroke within this distance (m) outside a stroke limit counts as on the
/// limit, and so inside.
pub const STROKE_TOL: f64 = 1e-9;
/// A slew angle within this distance (rad) outside a slew limit counts as on
/// the limit, and so inside.
pub const SLEW_TOL: f64 = 1e-9;
/// A target closer than this (m) to the slew axis is on it: θ1 is taken as
/// undetermined there.
pub const AXIS_TOL: f64 = 1e-12;
/// Rounding allowance of the two-link reach test, on cos θ5 (dimensionless):
/// a target this little beyond full stretch or full fold is still reached.
const REACH_TOL: f64 = 1e-12;
/// Rounding allowance of loop 1's assembly-mode test, on cos θ2. At
/// cos θ2 = 0 the loop is at its dead point and both modes coincide.
const MODE1_TOL: f64 = 1e-12;

/// Which side of the slew axis the arm plane reaches E from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Reach {
    /// ρE ≥ 0: θ1 = atan2(y, x), E in front of the slew axis.
    Front,
    /// ρE < 0: θ1 = atan2(y, x) ± π, E behind the slew axis (the paper's
    /// path, MODEL.md §6).
    Behind,
}

/// Which elbow of the planar two-link problem (boom l2, arm l5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Elbow {
    /// sin θ5 ≥ 0: the elbow of loop 2's reference assembly mode.
    Positive,
    /// sin θ5 < 0: the elbow of loop 2's flipped assembly mode.
    Negative,
}

/// One inverse-kinematics solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolution {
    /// Active coordinates q = (θ1 rad, d4 m, d7 m).
    pub q: Vector3,
    /// Dependent coordinates z = (θ2, θ3, θ5, θ6), rad, equal to
    /// `arm.closure(&q).z`.
    pub z: Vector4,
    /// The side of the slew axis (sign of ρE).
    pub reach: Reach,
    /// The elbow (sign of sin θ5).
    pub elbow: Elbow,
    /// The loops closed at q, as [`Arm::closure`] gives them: transmission
    /// angles, dead-point flag, and the rate methods.
    pub closure: Closure,
}

impl IkSolution {
    /// A zeroed value to fill unused slots of [`IkSolutions`]; never handed
    /// out.
    const PLACEHOLDER: IkSolution = {
        let t = Triangle { ell: 0.0, len: 0.0, ca: 0.0, sa: 0.0, cc: 0.0, sc: 0.0, sin_mu: 0.0, cos_mu: 0.0 };
        let v3 = Vector3::new(0.0, 0.0, 0.0);
        let v2 = Vector2::new(0.0, 0.0);
        let v4 = Vector4::new(0.0, 0.0, 0.0, 0.0);
        IkSolution {
            q: v3,
            z: v4,
            reach: Reach::Front,
            elbow: Elbow::Positive,
            closure: Closure { q: v3, z: v4, mu: v2, sin_mu: v2, dead_point: None, margin: 0.0, tri: [t, t] },
        }
    };
}

/// All inverse-kinematics solutions of one target: a fixed-capacity list
/// (at most 4, no heap) in the order (front, +elbow), (front, −elbow),
/// (behind, +elbow), (behind, −elbow), those that survive the filters.
///
/// Dereferences to `[IkSolution]`, so `len`, `iter`, indexing and slice
/// methods all work.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolutions {
    items: [IkSolution; 4],
    len: usize,
}

impl IkSolutions {
    /// Largest number of solutions: two sides of the slew axis × two elbows.
    pub const CAPACITY: usize = 4;

    const fn new() -> Self {
        IkSolutions { items: [IkSolution::PLACEHOLDER; 4], len: 0 }
    }

    fn push(&mut self, s: IkSolution) {
        if let Some(slot) = self.items.get_mut(self.len) {
            *slot = s;
            self.len += 1;
        }
    }

    /// Number of solutions (1 to 4 when returned by [`Arm::ik`]).
    #[inline]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there is none (never, when returned by [`Arm::ik`]).
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The solutions as a slice.
    #[inline]
    pub fn as_slice(&self) -> &[IkSolution] {
        &self.items[..self.len]
    }

    /// Iterates over the solutions.
    #[inline]
    pub fn iter(&self) -> core::slice::Iter<'_, IkSolution> {
        self.as_slice().iter()
    }

    /// The solution nearest to `q` in q-space (θ1 compared modulo 2π; see
    /// [`Arm::ik_near`]), or `None` if there is none.
    pub fn nearest(&self, q: &Vector3) -> Option<&IkSolution> {
        let mut best: Option<(&IkSolution, f64)> = None;
        for s in self.iter() {
            let d = q_distance2(&s.q, q);
            if best.is_none_or(|(_, bd)| d < bd) {
                best = Some((s, d));
            }
        }
        best.map(|(s, _)| s)
    }

    /// The solution with the smallest |θ1| (the first of equals), or `None`.
    pub fn smallest_slew(&self) -> Option<&IkSolution> {
        let mut best: Option<&IkSolution> = None;
        for s in self.iter() {
            if best.is_none_or(|b| s.q[0].abs() < b.q[0].abs()) {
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

impl<'a> IntoIterator for &'a IkSolutions {
    type Item = &'a IkSolution;
    type IntoIter = core::slice::Iter<'a, IkSolution>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

/// Failure of [`Arm::ik_path`]: the index of the first target that could
/// not be solved, and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("inverse kinematics of path point {index}: {error}")]
pub struct IkPathError {
    /// Index into `targets` of the point that failed.
    pub index: usize,
    /// Why it failed (usually [`Error::Unreachable`] or [`Error::NonFinite`]).
    #[source]
    pub error: Error,
}

/// Squared distance in q with θ1 compared modulo 2π (rad² + m²).
#[inline]
fn q_distance2(a: &Vector3, b: &Vector3) -> f64 {
    let d1 = wrap_angle(a[0] - b[0]);
    let (d4, d7) = (a[1] - b[1], a[2] - b[2]);
    d1 * d1 + d4 * d4 + d7 * d7
}

/// How the solver picks θ1.
#[derive(Clone, Copy)]
enum Slew {
    /// Off the axis: θ1 from atan2, shifted by 2kπ to the representative
    /// inside the slew limits nearest `near`.
    Near(f64),
    /// On the axis, continuing a path: this θ1.
    Fixed(f64),
    /// On the axis without a previous θ1: any θ1 in the slew range would do;
    /// only classifies (no solution is returned).
    Any,
}

/// What happened to the candidates, for the error's reason.
#[derive(Default)]
struct Tally {
    /// In the configured modes, strokes inside, θ1 outside.
    slew_only: bool,
    /// Strokes and θ1 inside, other assembly mode.
    mode_only: bool,
    /// Some candidate in the configured modes exists.
    in_mode: bool,
    /// Some candidate passes everything.
    passes: bool,
}

impl Arm {
    /// θ1 + 2kπ inside [theta1_min, theta1_max] (± [`SLEW_TOL`]) nearest
    /// `near`, or `None` if no k puts it inside.
    fn slew_representative(&self, theta: f64, near: f64) -> Option<f64> {
        let (lo, hi) = (self.p.theta1_min - SLEW_TOL, self.p.theta1_max + SLEW_TOL);
        if (lo..=hi).contains(&theta) && (theta - near).abs() <= PI {
            return Some(theta); // the common case, exact
        }
        let tau = 2.0 * PI;
        let kmin = ((lo - theta) / tau).ceil();
        let kmax = ((hi - theta) / tau).floor();
        if kmin > kmax {
            return None;
        }
        let k = ((near - theta) / tau).round().clamp(kmin, kmax);
        let t = theta + k * tau;
        (lo..=hi).contains(&t).then_some(t)
    }

    /// Solves the target, collecting the solutions and tallying why
    /// candidates fail.
    fn ik_solve(&self, target: &Vector3, slew: Slew) -> Result<IkSolutions> {
        check_finite("target", target.as_slice())?;
        let p = &self.p;
        let (x, y, ze) = (target[0], target[1], target[2]);
        let unreachable = |why| Error::Unreachable { x, y, z: ze, why };

        // Two-link reach, independent of θ1 and of the side.
        let rho_abs = x.hypot(y);
        let hp = ze - p.l1;
        let r2 = rho_abs * rho_abs + hp * hp;
        let c5_raw = (r2 - p.l2 * p.l2 - p.l5 * p.l5) / (2.0 * p.l2 * p.l5);
        if c5_raw.is_nan() || c5_raw.abs() > 1.0 + REACH_TOL {
            return Err(unreachable(Unreachable::OutOfReach));
        }
        let c5 = c5_raw.clamp(-1.0, 1.0);
        let s5_abs = (1.0 - c5 * c5).max(0.0).sqrt();
        let on_axis = rho_abs <= AXIS_TOL;
        let slew = match slew {
            Slew::Near(_) | Slew::Any if on_axis => Slew::Any,
            Slew::Fixed(t) if !on_axis => Slew::Near(t),
            other => other,
        };

        let (m1, m2) = (p.loop1_mode, p.loop2_mode);
        let (k11, k22) = (p.l11 * p.l11 + p.l22 * p.l22, 2.0 * p.l11 * p.l22);
        let (k51, k21) = (p.l51 * p.l51 + p.l21 * p.l21, 2.0 * p.l51 * p.l21);
        // Strokes depend only on (θ2, θ5); d7 only on θ5.
        let d7 = (k51 + k21 * c5).max(0.0).sqrt() - p.l6;
        let in_stroke = |v: f64, lo: f64, hi: f64| v >= lo - STROKE_TOL && v <= hi + STROKE_TOL;

        let mut out = IkSolutions::new();
        let mut tally = Tally::default();
        let sides: &[Reach] = if on_axis { &[Reach::Front] } else { &[Reach::Front, Reach::Behind] };
        let elbows: &[Elbow] = if s5_abs == 0.0 { &[Elbow::Positive] } else { &[Elbow::Positive, Elbow::Negative] };
        for &reach in sides {
            let (rho, theta_raw) = match reach {
                Reach::Front => (rho_abs, y.atan2(x)),
                Reach::Behind => {
                    let t = (-y).atan2(-x);
                    (-rho_abs, if t <= -PI { PI } else { t })
                }
            };
            let theta1 = match slew {
                Slew::Near(near) => self.slew_representative(theta_raw, near),
                Slew::Fixed(t) => {
                    (t >= p.theta1_min - SLEW_TOL && t <= p.theta1_max + SLEW_TOL).then_some(t)
                }
                // Any θ1 in the (non-empty) range would do.
                Slew::Any => Some(0.5 * (p.theta1_min + p.theta1_max)),
            };
            for &elbow in elbows {
                let s5 = match elbow {
                    Elbow::Positive => s5_abs,
                    Elbow::Negative => -s5_abs,
                };
                let theta2 = hp.atan2(rho) - (p.l5 * s5).atan2(p.l2 + p.l5 * c5);
                let (s2, c2) = theta2.sin_cos();
                let d4 = (k11 + k22 * s2).max(0.0).sqrt() - p.l3;

                let mode_ok = m1.sign() * c2 >= -MODE1_TOL && m2.sign() * s5 >= 0.0;
                let strokes_ok = in_stroke(d4, p.d4_min, p.d4_max) && in_stroke(d7, p.d7_min, p.d7_max);
                tally.in_mode |= mode_ok;
                match (mode_ok, strokes_ok, theta1) {
                    (true, true, Some(t1)) => {
                        let q = Vector3::new(t1, d4, d7);
                        // The closure can only refuse a stroke a hair
                        // outside its loop's assembly domain: count it
                        // with the stroke failures.
                        if let Ok(cl) = self.closure(&q) {
                            tally.passes = true;
                            if !matches!(slew, Slew::Any) {
                                out.push(IkSolution { q, z: cl.z, reach, elbow, closure: cl });
                            }
                        }
                    }
                    (true, true, None) => tally.slew_only = true,
                    (false, true, Some(_)) => tally.mode_only = true,
                    _ => {}
                }
            }
        }

        if !out.is_empty() {
            return Ok(out);
        }
        let why = if tally.passes {
            // Only with Slew::Any: solvable for every θ1.
            Unreachable::OnSlewAxis
        } else if tally.slew_only {
            Unreachable::SlewRange
        } else if tally.mode_only || !tally.in_mode {
            Unreachable::AssemblyMode
        } else {
            Unreachable::StrokeLimits
        };
        Err(unreachable(why))
    }

    /// All inverse-kinematics solutions for the end-effector position
    /// `target` = E (world, m), as described in the [module docs](crate::ik)
    /// (MODEL.md §2, §3, §6): both sides of the slew axis (ρE ≷ 0), both
    /// elbows (sin θ5 ≷ 0), each kept only in the configured assembly modes
    /// and inside the stroke and slew limits (closed intervals, rounding
    /// allowed: [`STROKE_TOL`], [`SLEW_TOL`]). Each solution's θ1 is the one
    /// inside the slew limits nearest 0 (in (−π, π] for the default limits).
    ///
    /// Unlike the paper's eq. (8), θ1 = arcsin(A/√(1+A²)) = atan(yE/xE), this
    /// is right for |θ1| > π/2 and ρE < 0 (MODEL.md §6).
    ///
    /// Errors: [`Error::NonFinite`] for a NaN or infinite target;
    /// [`Error::Unreachable`] when no candidate survives, with the reason
    /// in this order: [`Unreachable::OutOfReach`] (no angles of boom and arm
    /// span the distance from B), [`Unreachable::OnSlewAxis`] (√(x²+y²) ≤
    /// [`AXIS_TOL`] and solvable: θ1 undetermined; use [`Arm::ik_near`]),
    /// [`Unreachable::SlewRange`] (a candidate in the configured modes has
    /// its strokes inside the limits, but no θ1 + 2kπ is inside the slew
    /// limits), [`Unreachable::AssemblyMode`] (a candidate inside all limits
    /// exists in the other assembly mode of a loop, or no candidate is in the
    /// configured modes at all), [`Unreachable::StrokeLimits`] (the candidates
    /// in the configured modes need strokes outside the limits).
    ///
    /// ```
    /// use hydroarm::{Arm, Vector3};
    /// let arm = Arm::default();
    /// let q = Vector3::new(2.5, 0.15, 0.25);
    /// let e = arm.ee_position(&q).unwrap();
    /// let sols = arm.ik(&e).unwrap();
    /// assert!(sols.iter().any(|s| (s.q - q).norm() < 1e-9));
    /// ```
    pub fn ik(&self, target: &Vector3) -> Result<IkSolutions> {
        self.ik_solve(target, Slew::Near(0.0))
    }

    /// The inverse-kinematics solution for `target` (m) that continues the
    /// branch of `previous_q` = (θ1 rad, d4 m, d7 m): among the solutions of
    /// [`Arm::ik`], the one nearest `previous_q` in the plain Euclidean
    /// distance of q (rad² + m²) with θ1 compared modulo 2π; its θ1 is the
    /// representative inside the slew limits nearest the previous θ1, so a
    /// path that winds on does not jump by 2π.
    ///
    /// On the slew axis (√(x²+y²) ≤ [`AXIS_TOL`]) θ1 is undetermined and the
    /// previous θ1 is kept. If the previous branch has ended (e.g. it hit a
    /// stroke limit) the nearest surviving solution is returned; its
    /// [`IkSolution::reach`] and [`IkSolution::elbow`] show the switch.
    ///
    /// Errors: as [`Arm::ik`] (never [`Unreachable::OnSlewAxis`]), and
    /// [`Error::NonFinite`] for a non-finite `previous_q`.
    pub fn ik_near(&self, target: &Vector3, previous_q: &Vector3) -> Result<IkSolution> {
        check_finite("previous_q", previous_q.as_slice())?;
        let sols = self.ik_solve(target, Slew::Fixed(previous_q[0]))?;
        // ik_solve returns at least one solution or an error.
        sols.nearest(previous_q).copied().ok_or(Error::Unreachable {
            x: target[0],
            y: target[1],
            z: target[2],
            why: Unreachable::OutOfReach,
        })
    }

    /// Solves a path of end-effector targets (m) point by point, calling
    /// `f(index, &solution)` for each: the first point by
    /// [`Arm::ik_near`] from `q0`, or, without `q0`, the solution of
    /// [`Arm::ik`] with the smallest |θ1| (the first point must then be off
    /// the slew axis); every later point by [`Arm::ik_near`] from the one
    /// before. Allocation-free.
    ///
    /// Stops at the first point that fails: [`IkPathError`] says which index
    /// and why.
    pub fn ik_path_each<F>(&self, targets: &[Vector3], q0: Option<&Vector3>, mut f: F) -> Result<(), IkPathError>
    where
        F: FnMut(usize, &IkSolution),
    {
        let mut prev: Option<Vector3> = q0.copied();
        for (index, target) in targets.iter().enumerate() {
            let sol = match prev {
                Some(ref q) => self.ik_near(target, q),
                None => self.ik(target).and_then(|s| {
                    s.smallest_slew().copied().ok_or(Error::Unreachable {
                        x: target[0],
                        y: target[1],
                        z: target[2],
                        why: Unreachable::OutOfReach,
                    })
                }),
            }
            .map_err(|error| IkPathError { index, error })?;
            f(index, &sol);
            prev = Some(sol.q);
        }
        Ok(())
    }

    /// As [`Arm::ik_path_each`], writing each point's q = (θ1, d4, d7) into
    /// `out[i]`. `out` must be exactly as long as `targets` (else an
    /// [`Error::InvalidOption`] named `"out.len()"` at the index of the first
    /// unmatched entry, before anything is solved). On failure at index i,
    /// `out[..i]` holds the points solved so far.
    ///
    /// ```
    /// use hydroarm::{paper, Arm, Vector3};
    /// let arm = Arm::default();
    /// let targets: Vec<Vector3> = (0..=100).map(|k| paper::ik_path(0.1 * k as f64)).collect();
    /// let mut q = vec![Vector3::zeros(); targets.len()];
    /// arm.ik_path(&targets, None, &mut q).unwrap();
    /// assert!((q[100] - paper::fk_inputs(10.0).0).norm() < 1e-9);
    /// ```
    pub fn ik_path(&self, targets: &[Vector3], q0: Option<&Vector3>, out: &mut [Vector3]) -> Result<(), IkPathError> {
        if out.len() != targets.len() {
            return Err(IkPathError {
                index: out.len().min(targets.len()),
                error: Error::InvalidOption {
                    name: "out.len()",
                    value: out.len() as f64,
                    requirement: "must equal targets.len()",
                },
            });
        }
        self.ik_path_each(targets, q0, |i, s| {
            if let Some(slot) = out.get_mut(i) {
                *slot = s.q;
            }
        })
    }
}
