//! Loop closure (docs/model.md §3): the dependent coordinates z from the
//! active ones q, in closed form, and their rates ż = ∂z/∂q q̇,
//! z̈ = ∂z/∂q q̈ + (∂z/∂q)˙ q̇.
//!
//! z lists, loop by loop (link order), the joint angle θ_k of link k
//! relative to link k−1 and the cylinder's angle ψ_k relative to link k−1;
//! a four-bar adds the rocker's and the coupler's angles relative to link
//! k−1. For the paper's arm z = (θ2, θ3, θ5, θ6).

use crate::prelude::*;
use crate::model::arm::Arm;
use crate::fixed::{AsCoords, Coords, Dependent, FixedMat, FixedVec, MAX_COORDS, MAX_DEPENDENT, MAX_LINKS};
use crate::error::{check_input, check_result, Error, LoopRef, Result, Triangle};
use crate::model::Mechanism;
use crate::planar::Rot;
use crate::pass::kane::{sweep, Frame, NoBodies, Part, Swept, Visit};

/// Largest number of triangles: two per loop.
pub const MAX_TRIANGLES: usize = 2 * MAX_LINKS;
/// Largest length of s = (q, z).
pub const MAX_S: usize = MAX_COORDS + MAX_DEPENDENT;

/// A vector in s-space, s = (q, z).
pub type SVec = FixedVec<MAX_S>;
/// One entry per triangle (transmission angles).
pub type PerTriangle = FixedVec<MAX_TRIANGLES>;
/// ∂z/∂q (nz × n).
pub type DzDq = FixedMat<MAX_DEPENDENT, MAX_COORDS>;
/// R = ∂s/∂q (ns × n).
pub type RMatrix = FixedMat<MAX_S, MAX_COORDS>;

/// The loops closed at one q: z, the transmission angles, a dead-point
/// flag. Position-level results are defined at a dead point too; the rate
/// methods refuse it.
#[derive(Debug, Clone, Copy)]
pub struct Closure {
    /// The active coordinates it was closed at.
    pub q: Coords,
    /// The dependent angles, rad, each in (−π, π] (module docs).
    pub z: Dependent,
    /// Transmission angles μ, rad in (−π, π], one per triangle in loop
    /// order: the cylinder's (angle from the cylinder to the arm it drives:
    /// the link's for a direct drive, the rocker's for a four-bar), then a
    /// four-bar's coupler triangle (from the coupler to link k's arm).
    pub mu: PerTriangle,
    /// sin μ of each triangle; the constraint Jacobian is singular where
    /// one is 0.
    pub sin_mu: PerTriangle,
    /// The first loop (and triangle) whose |sin μ| is below the dead-point
    /// margin, if any.
    pub dead_point: Option<(LoopRef, Triangle)>,
    pub(crate) swept: Swept<0, MAX_LINKS>,
    pub(crate) nloops: usize,
}

impl Closure {
    /// s = (q, z).
    pub fn s(&self) -> SVec {
        let mut s = SVec::zeros(0);
        for &x in self.q.iter().chain(self.z.iter()) {
            s.push(x);
        }
        s
    }

    /// The smallest |sin μ| of loop `k`'s triangles (0-based), or `None`.
    pub fn loop_sin_mu(&self, k: usize) -> Option<f64> {
        self.swept.loops[..self.nloops].get(k).map(|l| l.min_sin_mu().0)
    }
}

/// Index of each loop's first entry in z, and z's length.
pub(crate) fn z_layout(m: &Mechanism) -> ([usize; MAX_LINKS], usize) {
    let mut at = [0; MAX_LINKS];
    let mut n = 0;
    for (k, j) in m.joints().iter().enumerate() {
        at[k] = n;
        n += if matches!(j.drive, crate::model::Drive::FourBar { .. }) { 4 } else { 2 };
    }
    (at, n)
}

/// Dispatches on the arm's number of links K: runs `$body` with the
/// constant `$K` bound to it, so each arm size gets its own monomorphised
/// code.
macro_rules! with_links {
    ($k:expr, $K:ident => $body:expr) => {
        match $k {
            1 => {
                const $K: usize = 1;
                $body
            }
            2 => {
                const $K: usize = 2;
                $body
            }
            3 => {
                const $K: usize = 3;
                $body
            }
            4 => {
                const $K: usize = 4;
                $body
            }
            5 => {
                const $K: usize = 5;
                $body
            }
            _ => {
                const $K: usize = 6;
                $body
            }
        }
    };
}
pub(crate) use with_links;

/// Records the loops' frames of a rates sweep: the joint, cylinder,
/// rocker and coupler angular rates and accelerations, and their partials.
pub(crate) struct LoopRates<const K: usize> {
    /// Per loop: (frame of the cylinder, rocker, coupler).
    pub cyl: [Frame<K>; K],
    pub rocker: [Frame<K>; K],
    pub coupler: [Frame<K>; K],
}

impl<const K: usize> Visit<K> for LoopRates<K> {
    const BODIES: bool = false;
    const LOOPS: bool = true;
    const STATES: bool = false;
    #[inline(always)]
    fn body(&mut self, _k: usize, _part: Part, _f: &Frame<K>, _mp: &crate::model::MassProps) {}
    #[inline(always)]
    fn loop_frames(&mut self, k: usize, cylinder: &Frame<K>, rc: Option<(&Frame<K>, &Frame<K>)>) {
        if k < K {
            self.cyl[k] = *cylinder;
            if let Some((r, c)) = rc {
                self.rocker[k] = *r;
                self.coupler[k] = *c;
            }
        }
    }
}

impl Arm {
    /// Splits q into (slew, strokes) after checking its length and values.
    #[inline(always)]
    pub(crate) fn strokes<'a>(&self, name: &'static str, q: &'a [f64]) -> Result<&'a [f64]> {
        check_input(name, q, self.m.n())?;
        Ok(&q[self.m.slew as usize..])
    }

    /// Closes every loop in closed form (docs/model.md §3) in its
    /// configured assembly mode. q = (θ1 rad, d_1 … d_K m).
    ///
    /// Errors: q of the wrong length or not finite; a stroke outside its
    /// loop's assembly domain ([`Error::OutOfAssembly`]). A dead point is
    /// not an error here: it is flagged in [`Closure::dead_point`].
    pub fn closure(&self, q: &(impl AsCoords + ?Sized)) -> Result<Closure> {
        let q = q.coords();
        let d = self.strokes("q", q)?;
        let swept = sweep::<0, MAX_LINKS, false, _, _>(&self.m, d, &[], &[], &mut NoBodies)?;
        Ok(self.closure_of(q, swept))
    }

    /// The closure at q from a pass's frames and loop states.
    pub(crate) fn closure_of(&self, q: &[f64], swept: Swept<0, MAX_LINKS>) -> Closure {
        let mut z = Dependent::zeros(0);
        let (mut mu, mut sin_mu) = (PerTriangle::zeros(0), PerTriangle::zeros(0));
        let mut dead_point = None;
        for (k, j) in self.m.joints().iter().enumerate() {
            let l = &swept.loops[k];
            z.push(l.theta.angle());
            z.push(l.psi.angle());
            mu.push(Rot { c: l.mu.1, s: l.mu.0 }.angle());
            sin_mu.push(l.mu.0);
            if l.four_bar {
                z.push(l.rocker.angle());
                z.push(l.coupler.angle());
                mu.push(Rot { c: l.mu_coupler.1, s: l.mu_coupler.0 }.angle());
                sin_mu.push(l.mu_coupler.0);
            }
            let (s, tri) = l.min_sin_mu();
            if dead_point.is_none() && !(s >= self.m.margin) {
                dead_point = Some((j.loop_ref, tri));
            }
        }
        Closure { q: Coords::from_slice(q).unwrap_or(Coords::zeros(0)), z, mu, sin_mu, dead_point, swept, nloops: self.m.k }
    }

    /// The names of the triangles, the entries of [`Closure::mu`]: each
    /// loop's name, and `{loop}_coupler` after a four-bar's.
    pub fn triangle_names(&self) -> Vec<String> {
        let mut v = Vec::new();
        for (k, j) in self.m.joints().iter().enumerate() {
            v.push(self.names.loops[k].clone());
            if matches!(j.drive, crate::model::Drive::FourBar { .. }) {
                v.push(format!("{}_coupler", self.names.loops[k]));
            }
        }
        v
    }

    /// The names of z's entries: per loop `{loop}.joint`, `{loop}.cylinder`
    /// and, for a four-bar, `{loop}.rocker`, `{loop}.coupler`.
    pub fn dependent_names(&self) -> Vec<String> {
        let mut v = Vec::new();
        for (k, j) in self.m.joints().iter().enumerate() {
            let l = &self.names.loops[k];
            v.push(format!("{l}.joint"));
            v.push(format!("{l}.cylinder"));
            if matches!(j.drive, crate::model::Drive::FourBar { .. }) {
                v.push(format!("{l}.rocker"));
                v.push(format!("{l}.coupler"));
            }
        }
        v
    }

    /// The rates sweep for dependent coordinates: each loop's frames.
    fn z_rates<const K: usize>(&self, d: &[f64], dd: &[f64], ddd: &[f64]) -> Result<(Swept<K, K>, LoopRates<K>)> {
        let mut lr = LoopRates { cyl: [Frame::ZERO; K], rocker: [Frame::ZERO; K], coupler: [Frame::ZERO; K] };
        let s = sweep::<K, K, true, _, _>(&self.m, d, dd, ddd, &mut lr)?;
        Ok((s, lr))
    }

    /// Fills z-space values from per-frame (parent, child) quantities:
    /// `f(child) − f(parent)` for each z entry.
    fn z_from<const K: usize>(&self, s: &Swept<K, K>, lr: &LoopRates<K>, f: impl Fn(&Frame<K>) -> f64) -> Dependent {
        let base = Frame::<K>::fixed(self.m.base_origin);
        let mut z = Dependent::zeros(0);
        for (k, j) in self.m.joints().iter().enumerate().take(K) {
            let parent = f(&s.link(&base, k));
            z.push(f(&s.links[k]) - parent);
            z.push(f(&lr.cyl[k]) - parent);
            if matches!(j.drive, crate::model::Drive::FourBar { .. }) {
                z.push(f(&lr.rocker[k]) - parent);
                z.push(f(&lr.coupler[k]) - parent);
            }
        }
        z
    }

    /// ż = ∂z/∂q q̇ (rad/s) at q. Errors as [`Arm::closure`], at a dead
    /// point, and for q̇ of the wrong length or not finite.
    pub fn z_velocity(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized)) -> Result<Dependent> {
        let d = self.strokes("q", q.coords())?;
        let dd = self.strokes("qd", qd.coords())?;
        let zero = [0.0; MAX_LINKS];
        let zd = with_links!(self.m.k, K => {
            let (s, lr) = self.z_rates::<K>(d, dd, &zero[..K])?;
            self.z_from(&s, &lr, |f| f.w)
        });
        check_result("dependent velocities", &zd)?;
        Ok(zd)
    }

    /// z̈ = ∂z/∂q q̈ + (∂z/∂q)˙ q̇ (rad/s²), from differentiating the loop
    /// closures twice. Errors as [`Arm::z_velocity`].
    pub fn z_acceleration(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized), qdd: &(impl AsCoords + ?Sized)) -> Result<Dependent> {
        let d = self.strokes("q", q.coords())?;
        let dd = self.strokes("qd", qd.coords())?;
        let ddd = self.strokes("qdd", qdd.coords())?;
        let zdd = with_links!(self.m.k, K => {
            let (s, lr) = self.z_rates::<K>(d, dd, ddd)?;
            self.z_from(&s, &lr, |f| f.al)
        });
        check_result("dependent accelerations", &zdd)?;
        Ok(zdd)
    }

    /// ∂z/∂q (nz × n): the lower block of R = [I; ∂z/∂q] (paper eq. (16)).
    /// The slew's column is zero (nothing in the plane depends on it).
    /// Errors at a dead point.
    pub fn dz_dq(&self, q: &(impl AsCoords + ?Sized)) -> Result<DzDq> {
        let d = self.strokes("q", q.coords())?;
        let (_, nz) = z_layout(&self.m);
        let n = self.m.n();
        let off = self.m.slew as usize;
        let mut out = DzDq::zeros(nz, n);
        with_links!(self.m.k, K => {
            let zero = [0.0; K];
            let (s, lr) = self.z_rates::<K>(d, &zero, &zero)?;
            for i in 0..K {
                let col = self.z_from(&s, &lr, |f| f.d_phi[i]);
                for (r, v) in col.iter().enumerate() {
                    out[(r, off + i)] = *v;
                }
            }
        });
        if !out.all_finite() {
            return Err(Error::NonFiniteResult { what: "dz/dq" });
        }
        Ok(out)
    }

    /// R = ∂s/∂q = [I; ∂z/∂q] (ns × n), so that ṡ = R q̇ (docs/model.md §5).
    pub fn r_matrix(&self, q: &(impl AsCoords + ?Sized)) -> Result<RMatrix> {
        let dz = self.dz_dq(q)?;
        let n = self.m.n();
        let mut r = RMatrix::zeros(n + dz.nrows(), n);
        for i in 0..n {
            r[(i, i)] = 1.0;
        }
        for i in 0..dz.nrows() {
            for j in 0..n {
                r[(n + i, j)] = dz[(i, j)];
            }
        }
        Ok(r)
    }

    /// Ṙ q̇ (ns), so that s̈ = R q̈ + Ṙ q̇ (paper eq. (21)).
    pub fn r_dot_qd(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized)) -> Result<SVec> {
        let zero = Coords::zeros(self.m.n());
        let zdd = self.z_acceleration(q, qd, &zero)?;
        let mut out = SVec::zeros(self.m.n());
        for &v in zdd.iter() {
            out.push(v);
        }
        Ok(out)
    }
}
