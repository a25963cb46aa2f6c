//! Exact first derivatives of the dynamics (docs/model.md §13): ∂τ/∂q,
//! ∂τ/∂q̇, ∂τ/∂q̈ = M̄ of inverse dynamics, and ∂q̈/∂q, ∂q̈/∂q̇,
//! ∂q̈/∂τ = M̄⁻¹ of forward dynamics — for model-predictive and optimal
//! control, linearisation and stiff integration.
//!
//! They come from the real-time pass itself, run once over dual numbers
//! (`scalar::Dual`) seeded in the 2K + 1 directions d, ḋ and θ̇1:
//! no second model, no step size, exact to rounding. ∂τ/∂θ1 = 0 (the arm
//! turns as a whole about the slew axis); M̄ comes from the `f64` pass of
//! [`Arm::mass_matrix`]. Forward dynamics differentiates M̄(q) q̈ = τ − b(q, q̇)
//! at the q̈ that [`Arm::forward_dynamics`] solves for (its own pass and
//! solve, so the same q̈ to the bit): ∂q̈/∂x = −M̄⁻¹ ∂τ_ID/∂x for x = q, q̇,
//! ∂τ_ID/∂x = ∂b/∂x + (∂M̄/∂x) q̈ being inverse dynamics' derivatives at
//! (q, q̇, q̈).

use crate::model::arm::Arm;
use crate::algorithms::closure::with_links;
use crate::algorithms::dynamics::{cholesky_apply, cholesky_factor, solve_projected, Kane};
use crate::algorithms::rnea::{rnea, Rnea};
use crate::fixed::{AsCoords, CoordMatrix, Coords};
use crate::pass::kane::sweep;
use crate::error::{check_input, Error, Result};
use crate::scalar::{Dual, Real};

/// The first derivatives of inverse dynamics τ(q, q̇, q̈) at one state
/// (docs/model.md §13). Matrices are n × n in q's order (slew first where
/// the arm has one): row i is τ_i, column j the coordinate q_j.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseDynamicsDerivatives {
    /// τq (N·m for the slew, N per cylinder), as [`Arm::inverse_dynamics`]
    /// gives it.
    pub tau: Coords,
    /// ∂τ/∂q (N/m, N/rad, N·m/m, N·m/rad). Its slew column is zero.
    pub dtau_dq: CoordMatrix,
    /// ∂τ/∂q̇ (N·s/m, …): the velocity terms' Jacobian.
    pub dtau_dqd: CoordMatrix,
    /// ∂τ/∂q̈ = M̄(q), the projected mass matrix (kg, kg·m²).
    pub dtau_dqdd: CoordMatrix,
}

/// The first derivatives of forward dynamics q̈(q, q̇, τ) at one state
/// (docs/model.md §13), n × n in q's order: row i is q̈_i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForwardDynamicsDerivatives {
    /// q̈ (rad/s², m/s²), as [`Arm::forward_dynamics`] gives it.
    pub qdd: Coords,
    /// ∂q̈/∂q (1/s², …). Its slew column is zero.
    pub dqdd_dq: CoordMatrix,
    /// ∂q̈/∂q̇ (1/s).
    pub dqdd_dqd: CoordMatrix,
    /// ∂q̈/∂τ = M̄⁻¹ (1/kg, 1/(kg·m²)).
    pub dqdd_dtau: CoordMatrix,
}

/// The most links the Kane route over dual numbers is compiled for (arms
/// with non-local loops; local ones take the Newton–Euler pass for every
/// size). Its frames carry K partials of 2K + 1 lanes each, so its code
/// grows as K²: the sizes 5 and 6 would be two thirds of the derivatives'
/// compile time.
const MAX_KANE_LINKS: usize = 4;

/// Lane of ∂/∂ḋ_i in a pass over K links (after the K lanes of ∂/∂d).
const fn rate_lane<const K: usize>(i: usize) -> usize {
    K + i
}

impl Arm {
    /// The dual pass at strokes d, rates ḋ, d̈ and slew rates (θ̇1, θ̈1):
    /// τ with its tangents in d (lanes 0..K),
    /// ḋ (K..2K) and θ̇1 (2K): by the Newton–Euler route where the arm's
    /// loops are local and `kane` is false, else by the Kane sweep.
    #[inline(always)]
    fn dual_pass<const K: usize, const N: usize>(&self, d: &[f64], dd: &[f64], ddd: &[f64], w1: f64, al1: f64, kane: bool) -> Result<Rnea<K, Dual<N>>> {
        let mut x = [Dual::<N>::cst(0.0); K];
        let mut v = x;
        let mut a = x;
        for i in 0..K {
            x[i] = Dual::seeded(d[i], i);
            v[i] = Dual::seeded(dd[i], rate_lane::<K>(i));
            a[i] = Dual::cst(ddd[i]);
        }
        let w1 = if self.m.slew { Dual::seeded(w1, 2 * K) } else { Dual::cst(0.0) };
        let al1 = Dual::cst(al1);
        if self.m.local && !kane {
            self.dual_rnea(&x, &v, &a, w1, al1)
        } else if K <= MAX_KANE_LINKS {
            self.dual_kane(&x, &v, &a, w1, al1)
        } else {
            Err(Error::InvalidOption { name: "links", value: K as f64, requirement: "derivatives of an arm with non-local loops (the Kane route) are compiled for up to 4 links" })
        }
    }

    /// The Newton–Euler pass over dual numbers. Each route is a function
    /// of its own so that an unoptimised build keeps one route's
    /// temporaries on the stack at a time.
    #[inline(never)]
    fn dual_rnea<const K: usize, const N: usize>(&self, x: &[Dual<N>; K], v: &[Dual<N>; K], a: &[Dual<N>; K], w1: Dual<N>, al1: Dual<N>) -> Result<Rnea<K, Dual<N>>> {
        rnea::<K, false, Dual<N>>(&self.m, x, v, a, w1, al1, self.m.g)
    }

    /// The Kane sweep over dual numbers.
    #[inline(never)]
    fn dual_kane<const K: usize, const N: usize>(&self, x: &[Dual<N>; K], v: &[Dual<N>; K], a: &[Dual<N>; K], w1: Dual<N>, al1: Dual<N>) -> Result<Rnea<K, Dual<N>>> {
        let mut acc = Kane::<K, false, Dual<N>>::new(&self.m, w1, al1, self.m.g);
        sweep::<K, K, true, _, _>(&self.m, x, v, a, &mut acc)?;
        Ok(Rnea { tau1: acc.tau1, tau: acc.tau, m11: acc.m11, mbar: acc.mbar })
    }

    /// ∂τ/∂q, ∂τ/∂q̇ and ∂τ/∂q̈ = M̄ of inverse dynamics at (q, q̇, q̈), with
    /// τ itself (docs/model.md §13): one pass of the real-time code over
    /// dual numbers, exact to rounding. Allocation-free.
    ///
    /// Errors: as [`Arm::inverse_dynamics`] (lengths, non-finite inputs, a
    /// stroke outside its loop's domain, a dead point), the same error for
    /// the same state; a non-finite derivative.
    pub fn inverse_dynamics_derivatives(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized), qdd: &(impl AsCoords + ?Sized)) -> Result<InverseDynamicsDerivatives> {
        self.id_derivatives(q.coords(), qd.coords(), qdd.coords(), false)
    }

    /// [`Arm::inverse_dynamics_derivatives`] through the Kane sweep on any
    /// arm (the route of arms with non-local loops): the tests' second
    /// exact route for arms whose loops are local.
    #[doc(hidden)]
    pub fn inverse_dynamics_derivatives_by_kane(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized), qdd: &(impl AsCoords + ?Sized)) -> Result<InverseDynamicsDerivatives> {
        self.id_derivatives(q.coords(), qd.coords(), qdd.coords(), true)
    }

    #[inline(always)]
    fn id_derivatives(&self, q: &[f64], qd: &[f64], qdd: &[f64], kane: bool) -> Result<InverseDynamicsDerivatives> {
        let d = self.strokes("q", q)?;
        let dd = self.strokes("qd", qd)?;
        let ddd = self.strokes("qdd", qdd)?;
        let (w1, al1) = if self.m.slew { (qd[0], qdd[0]) } else { (0.0, 0.0) };
        let out = with_links!(self.m.k, K => {
            const N: usize = 2 * K + 1;
            self.id_k::<K, N>(q, qd, d, dd, ddd, w1, al1, kane)?
        });
        if !(out.tau.iter().all(|x| x.is_finite()) && out.dtau_dq.all_finite() && out.dtau_dqd.all_finite() && out.dtau_dqdd.all_finite()) {
            return Err(Error::NonFiniteResult { what: "inverse-dynamics derivatives" });
        }
        Ok(out)
    }

    /// [`Arm::id_derivatives`] for K links, N = 2K + 1 lanes. Not inlined:
    /// one arm size's dual pass on the stack at a time (an unoptimised
    /// build would otherwise give every size's temporaries a slot at once).
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn id_k<const K: usize, const N: usize>(&self, q: &[f64], qd: &[f64], d: &[f64], dd: &[f64], ddd: &[f64], w1: f64, al1: f64, kane: bool) -> Result<InverseDynamicsDerivatives> {
        let s = self.m.slew as usize;
        let n = self.m.n();
        let mut out = InverseDynamicsDerivatives { tau: Coords::zeros(n), dtau_dq: CoordMatrix::zeros(n, n), dtau_dqd: CoordMatrix::zeros(n, n), dtau_dqdd: CoordMatrix::zeros(n, n) };
        let r = self.dual_pass::<K, N>(d, dd, ddd, w1, al1, kane)?;
        // M̄ from the f64 pass of `mass_matrix` (its tangents are not needed).
        let (_, _, m11, mbar) = self.bias_and_mass::<K>(q, qd)?;
        if self.m.slew {
            out.tau[0] = r.tau1.re;
            out.dtau_dqdd[(0, 0)] = m11;
            for j in 0..K {
                out.dtau_dq[(0, s + j)] = r.tau1.eps[j];
                out.dtau_dqd[(0, s + j)] = r.tau1.eps[rate_lane::<K>(j)];
            }
            out.dtau_dqd[(0, 0)] = r.tau1.eps[2 * K];
        }
        for i in 0..K {
            let t = &r.tau[i];
            out.tau[s + i] = t.re;
            for j in 0..K {
                out.dtau_dq[(s + i, s + j)] = t.eps[j];
                out.dtau_dqd[(s + i, s + j)] = t.eps[rate_lane::<K>(j)];
                out.dtau_dqdd[(s + i, s + j)] = mbar[i.min(j)][i.max(j)];
            }
            if self.m.slew {
                out.dtau_dqd[(s + i, 0)] = t.eps[2 * K];
            }
        }
        Ok(out)
    }

    /// ∂q̈/∂q, ∂q̈/∂q̇ and ∂q̈/∂τ = M̄⁻¹ of forward dynamics at (q, q̇, τ),
    /// with q̈ itself (docs/model.md §13): forward dynamics itself (its
    /// pass and solve, so the same q̈ and errors), then M̄(q) q̈ = τ − b
    /// differentiated at that q̈, ∂q̈/∂x = −M̄⁻¹ ∂τ_ID/∂x for x = q, q̇ with
    /// ∂τ_ID/∂x = ∂b/∂x + (∂M̄/∂x) q̈ the inverse-dynamics derivatives at
    /// (q, q̇, q̈), one dual pass. Allocation-free.
    ///
    /// Errors: as [`Arm::forward_dynamics`], the same error for the same
    /// state; a non-finite derivative.
    pub fn forward_dynamics_derivatives(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized), tau: &(impl AsCoords + ?Sized)) -> Result<ForwardDynamicsDerivatives> {
        let (q, qd, tau) = (q.coords(), qd.coords(), tau.coords());
        check_input("tau", tau, self.m.n())?;
        let d = self.strokes("q", q)?;
        let dd = self.strokes("qd", qd)?;
        let out = with_links!(self.m.k, K => {
            const N: usize = 2 * K + 1;
            self.fd_k::<K, N>(q, qd, d, dd, tau)?
        });
        if !(out.dqdd_dq.all_finite() && out.dqdd_dqd.all_finite() && out.dqdd_dtau.all_finite()) {
            return Err(Error::NonFiniteResult { what: "forward-dynamics derivatives" });
        }
        Ok(out)
    }

    /// [`Arm::forward_dynamics_derivatives`] for K links, N = 2K + 1 lanes
    /// (not inlined, as [`Arm::id_k`]).
    #[inline(never)]
    fn fd_k<const K: usize, const N: usize>(&self, q: &[f64], qd: &[f64], d: &[f64], dd: &[f64], tau: &[f64]) -> Result<ForwardDynamicsDerivatives> {
        let s = self.m.slew as usize;
        let n = self.m.n();
        let mut out = ForwardDynamicsDerivatives { qdd: Coords::zeros(n), dqdd_dq: CoordMatrix::zeros(n, n), dqdd_dqd: CoordMatrix::zeros(n, n), dqdd_dtau: CoordMatrix::zeros(n, n) };
        // Forward dynamics exactly as `forward_dynamics` runs it.
        let (tau1, bias, m11, mbar) = self.bias_and_mass::<K>(q, qd)?;
        let qdd = solve_projected(tau, self.m.slew, tau1, &bias, m11, &mbar)?;
        let l = cholesky_factor(&mbar).ok_or(Error::NotPositiveDefinite { what: "projected mass matrix M̄" })?;
        let (w1, al1) = if self.m.slew { (qd[0], qdd[0]) } else { (0.0, 0.0) };
        let r = self.dual_pass::<K, N>(d, dd, &qdd[s..], w1, al1, false)?;
        // Column by column: −M̄⁻¹ ∂τ_ID/∂(lane).
        for lane in 0..N {
            let (target, c) = if lane < K {
                (&mut out.dqdd_dq, s + lane)
            } else if lane < 2 * K {
                (&mut out.dqdd_dqd, s + lane - K)
            } else if self.m.slew {
                (&mut out.dqdd_dqd, 0)
            } else {
                break;
            };
            let mut rhs = [0.0; K];
            for i in 0..K {
                rhs[i] = -r.tau[i].eps[lane];
            }
            let col = cholesky_apply(&l, &rhs);
            for i in 0..K {
                target[(s + i, c)] = col[i];
            }
            if self.m.slew {
                target[(0, c)] = -r.tau1.eps[lane] / m11;
            }
        }
        for j in 0..K {
            let mut e = [0.0; K];
            e[j] = 1.0;
            let col = cholesky_apply(&l, &e);
            for i in 0..K {
                out.dqdd_dtau[(s + i, s + j)] = col[i];
            }
        }
        if self.m.slew {
            out.dqdd_dtau[(0, 0)] = 1.0 / m11;
        }
        out.qdd = qdd;
        Ok(out)
    }
}
