//! Real-time dynamics (docs/model.md §5, paper eq. (22)) by the Kane
//! projection: one sweep over the bodies gives τq = Rᵀ(M s̈ + C ṡ + g) as
//! Σ_bodies (∂x_b/∂q)ᵀ Q_b, each body's Lagrange operator Q_b pulled back
//! through its partial velocities; M̄ = RᵀMR comes from the same partials.
//! M, C, R themselves are never formed.
//!
//! Per body (mass m, centre (ρ, h), angle φ, moments I_zz and the slew's
//! I_s(φ) = xx sin²φ + yy cos²φ + 2 xy sin φ cos φ), with
//! L = ½m(ρ̇² + ḣ² + ρ²θ̇1²) + ½I_zz φ̇² + ½I_s θ̇1² − m g h:
//!
//! ```text
//! Q_θ1 = (mρ² + I_s) θ̈1 + (2mρρ̇ + I_s′ φ̇) θ̇1
//! Q_ρ  = m(ρ̈ − ρ θ̇1²),   Q_h = m(ḧ + g),   Q_φ = I_zz φ̈ − ½ I_s′ θ̇1²
//! ```
//!
//! Everything here is fixed-size and allocation-free, and refuses (with an
//! error, not a NaN) a state inside a loop's dead-point margin.

use crate::model::arm::Arm;
use crate::algorithms::closure::with_links;
use crate::fixed::{AsCoords, CoordMatrix, Coords, Dependent, MAX_LINKS};
use crate::error::{check_input, check_result, Error, Result};
use crate::model::{Drive, MassProps, Mechanism};
use crate::planar::{cross, perp, V2};
use crate::pass::kane::{sweep, Frame, Part, Swept, Visit};
use crate::scalar::Real;
use crate::Vector3;

/// Kinetic, potential and total energy of a state (J), docs/model.md §4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// T.
    pub kinetic: f64,
    /// Π = g Σ m_i h_i (heights above the world origin: the foot of the slew
    /// axis, or a fixed base's origin).
    pub potential: f64,
    /// T + Π.
    pub total: f64,
}

/// Largest number of pins of all loops: four per four-bar.
pub const MAX_PINS: usize = 4 * MAX_LINKS;

/// The in-plane forces at every pin of every loop (N, world axes), for a
/// motion (docs/model.md §5): what the loop's actuating parts (cylinder,
/// rocker, coupler) exert on the part the pin joins them to.
///
/// Per direct loop: at the rod's pin, the force on the driven link; at the
/// barrel's pin, the force on the link that carries it. Per four-bar: at
/// the coupler pin, the force on the driven link; at the barrel's pin, the
/// force on its link; at the linkage pin, the force the cylinder's rod
/// exerts on the rocker; at the rocker pivot, the force on the link that
/// carries it. Dereferences to `[(point index, force)]`, the index into
/// [`Arm::point_names`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinForces {
    items: [(usize, Vector3); MAX_PINS],
    len: usize,
}

impl PinForces {
    /// The pins as (point index, force) pairs, loop by loop.
    pub fn as_slice(&self) -> &[(usize, Vector3)] {
        &self.items[..self.len]
    }
    fn push(&mut self, point: usize, f: Vector3) {
        if let Some(slot) = self.items.get_mut(self.len) {
            *slot = (point, f);
            self.len += 1;
        }
    }
}

impl core::ops::Deref for PinForces {
    type Target = [(usize, Vector3)];
    fn deref(&self) -> &[(usize, Vector3)] {
        self.as_slice()
    }
}

/// The Kane accumulator: τ = Σ (∂x/∂q)ᵀ Q over the bodies, and with `MASS`
/// the projected mass matrix from the same partials.
pub(crate) struct Kane<const K: usize, const MASS: bool, T = f64> {
    pub g: f64,
    pub w1: T,
    pub al1: T,
    pub tau1: T,
    pub tau: [T; K],
    pub m11: T,
    pub mbar: [[T; K]; K],
}

impl<const K: usize, const MASS: bool, T: Real> Kane<K, MASS, T> {
    #[inline(always)]
    pub fn new(m: &Mechanism, w1: T, al1: T, g: f64) -> Self {
        let z = T::cst(0.0);
        Kane { g, w1, al1, tau1: al1 * m.base_slew_moment, tau: [z; K], m11: T::cst(m.base_slew_moment), mbar: [[z; K]; K] }
    }

    /// One body's Lagrange operator (module docs), with its centre's state.
    /// Returns (Q_ρ, Q_h), Q_φ and the centre.
    #[inline(always)]
    pub fn add(&mut self, f: &Frame<K, T>, mp: &MassProps) -> (V2<T>, T, V2<T>) {
        let c = f.point(&mp.com);
        let (rho, rd) = (c.x[0], c.v[0]);
        let (is, dis) = mp.slew_moment(&f.rot);
        let (w1, w1sq) = (self.w1, self.w1 * self.w1);
        self.tau1 += (rho * mp.m * rho + is) * self.al1 + (rho * (mp.m * 2.0) * rd + dis * f.w) * w1;
        let q = V2::new((c.a[0] - rho * w1sq) * mp.m, (c.a[1] + self.g) * mp.m);
        let q_phi = f.al * mp.izz - w1sq * 0.5 * dis;
        for i in 0..K {
            self.tau[i] += c.d[i].dot(&q) + f.d_phi[i] * q_phi;
        }
        if MASS {
            self.m11 += rho * mp.m * rho + is;
            for i in 0..K {
                for j in i..K {
                    let v = c.d[i].dot(&c.d[j]) * mp.m + f.d_phi[i] * mp.izz * f.d_phi[j];
                    self.mbar[i][j] += v;
                }
            }
        }
        (q, q_phi, c.x)
    }
}

impl<const K: usize, const MASS: bool, T: Real> Visit<K, T> for Kane<K, MASS, T> {
    const BODIES: bool = true;
    const STATES: bool = false;
    #[inline(always)]
    fn body(&mut self, _k: usize, _part: Part, f: &Frame<K, T>, mp: &MassProps) {
        self.add(f, mp);
    }
}

/// The energy visitor (docs/model.md §4): T and V summed over the bodies;
/// with `STATES` the pass also keeps the loop states (for a closure).
struct EnergySums<const STATES: bool> {
    w1: f64,
    g: f64,
    t: f64,
    v: f64,
}

impl<const STATES: bool> EnergySums<STATES> {
    /// The base's share, at slew rate q̇[0] (0 for a fixed base).
    #[inline(always)]
    fn new(m: &Mechanism, qd: &[f64]) -> Self {
        let w1 = if m.slew { qd[0] } else { 0.0 };
        let b = &m.base_body;
        EnergySums { w1, g: m.g, t: 0.5 * m.base_slew_moment * w1 * w1, v: m.g * b.m * (m.base_origin[1] + b.com[1]) }
    }

    /// The sums, checked for finiteness.
    #[inline(always)]
    fn energy(&self) -> Result<Energy> {
        let e = Energy { kinetic: self.t, potential: self.v, total: self.t + self.v };
        check_result("energy", &[e.kinetic, e.potential, e.total])?;
        Ok(e)
    }
}

impl<const K: usize, const STATES: bool> Visit<K> for EnergySums<STATES> {
    const BODIES: bool = true;
    const STATES: bool = STATES;
    #[inline(always)]
    fn body(&mut self, _k: usize, _p: Part, f: &Frame<K>, mp: &MassProps) {
        let c = f.point(&mp.com);
        let (is, _) = mp.slew_moment(&f.rot);
        let rho = c.x[0];
        self.t += 0.5 * mp.m * (c.v.norm_squared() + rho * rho * self.w1 * self.w1) + 0.5 * (mp.izz * f.w * f.w + is * self.w1 * self.w1);
        self.v += self.g * mp.m * c.x[1];
    }
}

/// The Cholesky factor L (L Lᵀ = A, lower triangle) of a symmetric positive
/// definite A (upper triangle given); `None` where a pivot is not positive
/// (NaN included).
#[inline(always)]
pub(crate) fn cholesky_factor<const K: usize>(a: &[[f64; K]; K]) -> Option<[[f64; K]; K]> {
    let mut l = [[0.0; K]; K];
    for j in 0..K {
        let mut d = a[j][j];
        for p in 0..j {
            d -= l[j][p] * l[j][p];
        }
        if !(d > 0.0) {
            return None;
        }
        let ljj = Real::sqrt(d);
        l[j][j] = ljj;
        let inv = 1.0 / ljj;
        for i in j + 1..K {
            let mut s = a[j][i];
            for p in 0..j {
                s -= l[i][p] * l[j][p];
            }
            l[i][j] = s * inv;
        }
    }
    Some(l)
}

/// x = A⁻¹ b from A's Cholesky factor L ([`cholesky_factor`]).
#[inline(always)]
pub(crate) fn cholesky_apply<const K: usize>(l: &[[f64; K]; K], b: &[f64; K]) -> [f64; K] {
    let mut y = [0.0; K];
    for i in 0..K {
        let mut s = b[i];
        for p in 0..i {
            s -= l[i][p] * y[p];
        }
        y[i] = s / l[i][i];
    }
    let mut x = [0.0; K];
    for i in (0..K).rev() {
        let mut s = y[i];
        for p in i + 1..K {
            s -= l[p][i] * x[p];
        }
        x[i] = s / l[i][i];
    }
    x
}

/// Solves A x = b for a symmetric positive definite A (upper triangle
/// given) by Cholesky; `None` where a pivot is not positive (NaN included).
#[inline(always)]
pub(crate) fn cholesky_solve<const K: usize>(a: &[[f64; K]; K], b: &[f64; K]) -> Option<[f64; K]> {
    cholesky_factor(a).map(|l| cholesky_apply(&l, b))
}

/// q̈ from M̄ q̈ = τq − (C̄q̇ + Ḡ) (paper eq. (22)): the slew's row by its
/// entry m11 (bias τ1), the strokes' block `mbar` (upper triangle, bias
/// `bias`) by Cholesky; `tau` has the slew first where `slew`. The one
/// solve of [`Arm::forward_dynamics`] and `State::forward_dynamics`.
#[inline(always)]
pub(crate) fn solve_projected<const K: usize>(tau: &[f64], slew: bool, tau1: f64, bias: &[f64; K], m11: f64, mbar: &[[f64; K]; K]) -> Result<Coords> {
    let s = slew as usize;
    let mut b = [0.0; K];
    for i in 0..K {
        b[i] = tau[s + i] - bias[i];
    }
    let x = cholesky_solve(mbar, &b).ok_or(Error::NotPositiveDefinite { what: "projected mass matrix M̄" })?;
    let mut out = Coords::zeros(0);
    if slew {
        if !(m11 > 0.0) {
            return Err(Error::NotPositiveDefinite { what: "projected mass matrix M̄ (slew)" });
        }
        out.push((tau[0] - tau1) / m11);
    }
    for v in x {
        out.push(v);
    }
    check_result("forward dynamics", &out)?;
    Ok(out)
}

impl Arm {
    /// (θ̇1, θ̈1) of a state, 0 for a fixed base.
    #[inline(always)]
    fn slew_rates(&self, qd: &[f64], qdd: &[f64]) -> (f64, f64) {
        if self.m.slew { (qd[0], qdd[0]) } else { (0.0, 0.0) }
    }

    /// One Kane pass at (q, q̇, q̈) under gravity g (m/s²).
    #[inline(always)]
    fn kane<const K: usize, const MASS: bool>(&self, q: &[f64], qd: &[f64], qdd: &[f64], g: f64) -> Result<Kane<K, MASS>> {
        let d = self.strokes("q", q)?;
        let dd = self.strokes("qd", qd)?;
        let ddd = self.strokes("qdd", qdd)?;
        let (w1, al1) = self.slew_rates(qd, qdd);
        let mut acc = Kane::<K, MASS>::new(&self.m, w1, al1, g);
        sweep::<K, K, true, _, _>(&self.m, d, dd, ddd, &mut acc)?;
        Ok(acc)
    }

    /// One Newton–Euler pass at (q, q̇, q̈) under gravity g (m/s²), for
    /// local arms.
    #[inline(always)]
    fn newton_euler<const K: usize, const MASS: bool>(&self, q: &[f64], qd: &[f64], qdd: &[f64], g: f64) -> Result<crate::algorithms::rnea::Rnea<K>> {
        let d = self.strokes("q", q)?;
        let dd = self.strokes("qd", qd)?;
        let ddd = self.strokes("qdd", qdd)?;
        let (w1, al1) = self.slew_rates(qd, qdd);
        crate::algorithms::rnea::rnea::<K, MASS, f64>(&self.m, d, dd, ddd, w1, al1, g)
    }

    /// (τ1, F) in q's order.
    #[inline(always)]
    fn coords_of<const K: usize>(&self, tau1: f64, f: &[f64; K]) -> Coords {
        let mut tau = Coords::zeros(0);
        if self.m.slew {
            tau.push(tau1);
        }
        for &t in f {
            tau.push(t);
        }
        tau
    }

    /// (τ1 bias, F bias, M̄ slew entry, M̄ strokes block) at (q, q̇), q̈ = 0.
    #[inline(always)]
    pub(crate) fn bias_and_mass<const K: usize>(&self, q: &[f64], qd: &[f64]) -> Result<(f64, [f64; K], f64, [[f64; K]; K])> {
        let zero = [0.0; MAX_LINKS + 1];
        let z = &zero[..q.len().min(MAX_LINKS + 1)];
        if self.m.local {
            let r = self.newton_euler::<K, true>(q, qd, z, self.m.g)?;
            Ok((r.tau1, r.tau, r.m11, r.mbar))
        } else {
            let a = self.kane::<K, true>(q, qd, z, self.m.g)?;
            Ok((a.tau1, a.tau, a.m11, a.mbar))
        }
    }

    /// Inverse dynamics: the actuator forces τq = (τ1 N·m, F_1 … F_K N) that
    /// give the motion (q, q̇, q̈) — the left side of paper eq. (22),
    /// M̄ q̈ + C̄ q̇ + Ḡ, computed as Rᵀ(M s̈ + C ṡ + g) in one sweep. A
    /// cylinder force is positive where it extends the stroke.
    ///
    /// Errors: inputs of the wrong length or not finite; a stroke outside
    /// its loop's assembly domain; a loop inside its dead-point margin; a
    /// non-finite result (overflow).
    ///
    /// ```
    /// use hydroarm::Arm;
    /// let tau = Arm::default().inverse_dynamics(&[0.0, 0.1, 0.1], &[0.0; 3], &[0.0; 3]).unwrap();
    /// assert!((tau[1] - 1194.2755).abs() < 1e-3); // holding force of cylinder 1
    /// ```
    pub fn inverse_dynamics(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized), qdd: &(impl AsCoords + ?Sized)) -> Result<Coords> {
        self.inverse_dynamics_under(q.coords(), qd.coords(), qdd.coords(), self.m.g, "inverse dynamics")
    }

    /// Inverse dynamics under gravity g (m/s²): the arm's own for
    /// [`Arm::inverse_dynamics`], 0 for the velocity terms alone.
    #[inline(always)]
    fn inverse_dynamics_under(&self, q: &[f64], qd: &[f64], qdd: &[f64], g: f64, what: &'static str) -> Result<Coords> {
        let tau = if self.m.local {
            with_links!(self.m.k, K => {
                let r = self.newton_euler::<K, false>(q, qd, qdd, g)?;
                self.coords_of(r.tau1, &r.tau)
            })
        } else {
            with_links!(self.m.k, K => {
                let acc = self.kane::<K, false>(q, qd, qdd, g)?;
                self.coords_of(acc.tau1, &acc.tau)
            })
        };
        check_result(what, &tau)?;
        Ok(tau)
    }

    /// Forward dynamics: q̈ from (q, q̇) and the actuator forces τq, by
    /// solving M̄ q̈ = τq − C̄q̇ − Ḡ (paper eq. (22)); the slew decouples
    /// (M̄ is block-diagonal 1 + K), the strokes' K × K block is solved by
    /// Cholesky.
    ///
    /// Errors: as [`Arm::inverse_dynamics`], τq of the wrong length or not
    /// finite, and [`Error::NotPositiveDefinite`] where M̄ is not positive
    /// definite.
    pub fn forward_dynamics(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized), tau: &(impl AsCoords + ?Sized)) -> Result<Coords> {
        let (q, qd, tau) = (q.coords(), qd.coords(), tau.coords());
        check_input("tau", tau, self.m.n())?;
        with_links!(self.m.k, K => {
            let (tau1, bias, m11, mbar) = self.bias_and_mass::<K>(q, qd)?;
            solve_projected(tau, self.m.slew, tau1, &bias, m11, &mbar)
        })
    }

    /// The projected mass matrix M̄ = RᵀMR (n × n) at q, from the bodies'
    /// partial velocities. The slew decouples: M̄ is block-diagonal (1 + K).
    pub fn mass_matrix(&self, q: &(impl AsCoords + ?Sized)) -> Result<CoordMatrix> {
        let q = q.coords();
        let zero = [0.0; MAX_LINKS + 1];
        let n = self.m.n();
        let z = &zero[..q.len().min(MAX_LINKS + 1)];
        let s = self.m.slew as usize;
        let mut out = CoordMatrix::zeros(n, n);
        with_links!(self.m.k, K => {
            let (_, _, m11, mbar) = self.bias_and_mass::<K>(q, z)?;
            if self.m.slew {
                out[(0, 0)] = m11;
            }
            for i in 0..K {
                for j in i..K {
                    out[(s + i, s + j)] = mbar[i][j];
                    out[(s + j, s + i)] = mbar[i][j];
                }
            }
        });
        if !out.all_finite() {
            return Err(Error::NonFiniteResult { what: "projected mass matrix" });
        }
        Ok(out)
    }

    /// The velocity terms C̄ q̇ of paper eq. (22) (N·m, N): inverse dynamics
    /// at q̈ = 0 with gravity off — one pass.
    pub fn coriolis(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized)) -> Result<Coords> {
        let zero = [0.0; MAX_LINKS + 1];
        let q = q.coords();
        self.inverse_dynamics_under(q, qd.coords(), &zero[..q.len().min(MAX_LINKS + 1)], 0.0, "velocity terms")
    }

    /// The gravity terms Ḡ = Rᵀ g(s) of paper eq. (22) (N·m, N): the
    /// actuator forces that hold the arm still at q.
    pub fn gravity(&self, q: &(impl AsCoords + ?Sized)) -> Result<Coords> {
        let zero = Coords::zeros(self.m.n());
        self.inverse_dynamics(q, &zero, &zero)
    }

    /// Kinetic, potential and total energy at (q, q̇) (J), docs/model.md §4.
    pub fn energy(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized)) -> Result<Energy> {
        let (q, qd) = (q.coords(), qd.coords());
        let d = self.strokes("q", q)?;
        let dd = self.strokes("qd", qd)?;
        let mut en = EnergySums::<false>::new(&self.m, qd);
        let zero = [0.0; MAX_LINKS];
        // Velocities only (no partials: T and V need none), over exactly K
        // slots so the pass unrolls.
        with_links!(self.m.k, K => {
            sweep::<0, K, true, _, _>(&self.m, d, dd, &zero[..K], &mut en)?;
        });
        en.energy()
    }

    /// One velocity pass at (q, q̇) (no partials): the energies, and the
    /// frames and loop states it closed (for [`crate::State`]).
    pub(crate) fn energy_pass(&self, q: &[f64], qd: &[f64]) -> Result<(Energy, Swept<0, MAX_LINKS>)> {
        let d = self.strokes("q", q)?;
        let dd = self.strokes("qd", qd)?;
        let mut en = EnergySums::<true>::new(&self.m, qd);
        let zero = [0.0; MAX_LINKS];
        let swept = sweep::<0, MAX_LINKS, true, _, _>(&self.m, d, dd, &zero[..d.len()], &mut en)?;
        Ok((en.energy()?, swept))
    }

    /// The loop-closure multipliers λ of M s̈ + C ṡ + g + Φsᵀλ = τ (paper
    /// eq. (10)) for the motion (q, q̇, q̈), loop by loop: two per direct
    /// loop (the cut at the rod's pin), four per four-bar (the cuts at the
    /// linkage pin and at the coupler pin), each pair in link k−1's axes
    /// (docs/model.md §5). Solved from the rows of the cylinder's, rocker's
    /// and coupler's coordinates, which involve only the loop's own bodies.
    pub fn constraint_forces(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized), qdd: &(impl AsCoords + ?Sized)) -> Result<Dependent> {
        let (lambda, _) = self.lambda_and_pins(q.coords(), qd.coords(), qdd.coords(), false)?;
        Ok(lambda)
    }

    /// The forces at every pin of every loop for the motion (q, q̇, q̈);
    /// see [`PinForces`] for which force each entry is.
    pub fn pin_forces(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized), qdd: &(impl AsCoords + ?Sized)) -> Result<PinForces> {
        let (_, pins) = self.lambda_and_pins(q.coords(), qd.coords(), qdd.coords(), true)?;
        Ok(pins)
    }

    /// The names of the pins of [`Arm::pin_forces`], in its order.
    pub fn pin_names(&self) -> impl ExactSizeIterator<Item = &str> {
        self.names.pins.iter().map(|(n, _)| n.as_str())
    }

    fn lambda_and_pins(&self, q: &[f64], qd: &[f64], qdd: &[f64], pins: bool) -> Result<(Dependent, PinForces)> {
        let d = self.strokes("q", q)?;
        let dd = self.strokes("qd", qd)?;
        let ddd = self.strokes("qdd", qdd)?;
        let (w1, al1) = self.slew_rates(qd, qdd);
        let (c1, s1) = self.slew_cs(q);
        let (lambda, out) = with_links!(self.m.k, K => {
            let mut acc = LoopSums::<K> { kane: Kane::new(&self.m, w1, al1, self.m.g), parts: [[Sums::ZERO; 4]; K], frames: [[Frame::ZERO; 3]; K] };
            let swept = sweep::<K, K, true, _, _>(&self.m, d, dd, ddd, &mut acc)?;
            self.solve_lambda(d, &swept, &acc, pins, c1, s1)
        });
        check_result("constraint forces", &lambda)?;
        Ok((lambda, out))
    }

    fn solve_lambda<const K: usize>(&self, d: &[f64], swept: &Swept<K, K>, acc: &LoopSums<K>, want_pins: bool, c1: f64, s1: f64) -> (Dependent, PinForces) {
        let mut lambda = Dependent::zeros(0);
        let mut pins = PinForces { items: [(0, Vector3::zeros()); MAX_PINS], len: 0 };
        let base = Frame::<K>::fixed(self.m.base_origin);
        let mut at = 0;
        let mut pin = |pins: &mut PinForces, f: V2| {
            if want_pins {
                let idx = self.names.pins.get(at).map(|(_, i)| *i).unwrap_or(0);
                pins.push(idx, self.world(&f, c1, s1));
            }
            at += 1;
        };
        for (k, j) in self.m.joints().iter().enumerate().take(K) {
            let rp = swept.link(&base, k).rot;
            let [cyl, rod, rocker, coupler] = &acc.parts[k];
            let [fc, fr, fk] = &acc.frames[k];
            let (p, uw) = (fc.o, V2::new(fc.rot.c, fc.rot.s));
            let l = j.l0 + d[k];
            // Rows ψ and d: (J u)·λ1 = F_ψ / L, u·λ1 = F_d − F.
            let f_psi = cyl.moment - cross(&p, &cyl.q) + cyl.q_phi;
            let f_d = uw.dot(&rod.q);
            let l1w = uw * (f_d - acc.kane.tau[k]) + perp(&uw) * (f_psi / l);
            let l1 = rp.apply_inv(&l1w);
            lambda.push(l1[0]);
            lambda.push(l1[1]);
            match &j.drive {
                Drive::Direct(_) => {
                    pin(&mut pins, -l1w);
                    pin(&mut pins, l1w - cyl.q);
                }
                Drive::FourBar { coupler_len, rocker: rt, .. } => {
                    // Rows χ and ρ: (J u_χ)·λ2 = F_χ / ℓ_c,
                    // (J u_ρ)·λ2 = F_ρ / a_r + (J u_ρ)·λ1.
                    let (jp, h) = (fr.o, fk.o);
                    let (urw, ucw) = (V2::new(fr.rot.c, fr.rot.s), V2::new(fk.rot.c, fk.rot.s));
                    let f_rho = rocker.moment - cross(&jp, &rocker.q) + rocker.q_phi + cross(&(h - jp), &coupler.q);
                    let f_chi = coupler.moment - cross(&h, &coupler.q) + coupler.q_phi;
                    let (n1, n2) = (perp(&ucw), perp(&urw));
                    let (b1, b2) = (f_chi / coupler_len, f_rho / rt.a + n2.dot(&l1w));
                    let det = cross(&n1, &n2);
                    let l2w = V2::new((b1 * n2[1] - n1[1] * b2) / det, (n1[0] * b2 - b1 * n2[0]) / det);
                    let l2 = rp.apply_inv(&l2w);
                    lambda.push(l2[0]);
                    lambda.push(l2[1]);
                    pin(&mut pins, -l2w);
                    pin(&mut pins, l1w - cyl.q);
                    pin(&mut pins, -l1w);
                    // The rocker: ΣQ_r = F_J + F_H(rod) + F_H(coupler).
                    let on_rocker_from_coupler = l2w - coupler.q;
                    pin(&mut pins, -(rocker.q + l1w - on_rocker_from_coupler));
                }
            }
        }
        (lambda, pins)
    }
}

/// Sums of a group of bodies' Lagrange operators: ΣQ (in-plane force), Σ
/// x_c × Q (its moment about the origin), ΣQ_φ.
#[derive(Debug, Clone, Copy)]
struct Sums {
    q: V2,
    moment: f64,
    q_phi: f64,
}

impl Sums {
    const ZERO: Sums = Sums { q: V2::new(0.0, 0.0), moment: 0.0, q_phi: 0.0 };
    #[inline(always)]
    fn add(&mut self, q: V2, q_phi: f64, x: V2) {
        self.q += q;
        self.moment += cross(&x, &q);
        self.q_phi += q_phi;
    }
}

/// The Kane pass plus, per loop, the sums of the cylinder (barrel + rod),
/// the rod alone, the rocker and the coupler, and the loop's frames
/// (cylinder, rocker, coupler).
struct LoopSums<const K: usize> {
    kane: Kane<K, false>,
    parts: [[Sums; 4]; K],
    frames: [[Frame<K>; 3]; K],
}

impl<const K: usize> Visit<K> for LoopSums<K> {
    const BODIES: bool = true;
    const LOOPS: bool = true;
    const STATES: bool = false;
    #[inline(always)]
    fn body(&mut self, k: usize, part: Part, f: &Frame<K>, mp: &MassProps) {
        let (q, q_phi, x) = self.kane.add(f, mp);
        if k < K {
            let s = &mut self.parts[k];
            match part {
                Part::Link => {}
                Part::Barrel => s[0].add(q, q_phi, x),
                Part::Rod => {
                    s[0].add(q, q_phi, x);
                    s[1].add(q, q_phi, x);
                }
                Part::Rocker => s[2].add(q, q_phi, x),
                Part::Coupler => s[3].add(q, q_phi, x),
            }
        }
    }
    #[inline(always)]
    fn loop_frames(&mut self, k: usize, cylinder: &Frame<K>, rc: Option<(&Frame<K>, &Frame<K>)>) {
        if k < K {
            self.frames[k][0] = *cylinder;
            if let Some((r, c)) = rc {
                self.frames[k][1] = *r;
                self.frames[k][2] = *c;
            }
        }
    }
}
