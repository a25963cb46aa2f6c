//! The check route (docs/model.md §5): the full model in the redundant
//! coordinates s = (q, z) as matrices, built on an *open tree* that knows
//! nothing of the closed-form loop closures:
//!
//! - link k turns about its pivot on link k−1 by θ_k;
//! - a cylinder's barrel turns about its pin by ψ_k (measured from link
//!   k−1), its rod slides along it by the stroke d_k;
//! - a four-bar's rocker turns about its pivot by ρ_k, and its coupler
//!   about the rocker's pin by χ_k (both measured from link k−1);
//!
//! and the loops are cut at the rod's pin (and at the coupler pin), where
//! the constraint f(s) = 0 — the gap between the two sides of each cut, in
//! link k−1's axes — closes them. From this: f, Φs = ∂f/∂s, Φ̇s ṡ, the mass
//! matrix M(s), the velocity terms C(s, ṡ)ṡ, the gravity terms g(s), a
//! Newton–Raphson closure, and the projection of paper eqs. (16)–(22),
//! R = [I; −Φz⁻¹Φq], M̄ = RᵀMR, C̄q̇ = Rᵀ(MṘq̇ + Cṡ), Ḡ = Rᵀg.
//!
//! The real-time route ([`crate::algorithms::dynamics`]) never forms these; both exist
//! so that each checks the other. This route uses heap matrices
//! (`nalgebra::DMatrix`): it is not for control loops.

use crate::prelude::*;
use crate::model::arm::Arm;
use crate::algorithms::closure::z_layout;
use crate::fixed::{AsCoords, MAX_LINKS};
use crate::error::{check_finite, check_input, Error, Result};
use crate::model::{Drive, MassProps};
use crate::planar::{perp, Rot, V2};
use nalgebra::{DMatrix, DVector};

/// One frame of the open tree at (s, ṡ, s̈): origin and rotation, their
/// partials in s, velocity and acceleration.
#[derive(Debug, Clone)]
struct TreeFrame {
    o: V2,
    rot: Rot,
    d_o: Vec<V2>,
    d_phi: Vec<f64>,
    v: V2,
    w: f64,
    a: V2,
    al: f64,
}

/// A point of a tree frame.
#[derive(Debug, Clone)]
struct TreePoint {
    x: V2,
    d: Vec<V2>,
    v: V2,
    a: V2,
}

impl TreeFrame {
    fn fixed(o: V2, ns: usize) -> Self {
        TreeFrame { o, rot: Rot::IDENTITY, d_o: vec![V2::zeros(); ns], d_phi: vec![0.0; ns], v: V2::zeros(), w: 0.0, a: V2::zeros(), al: 0.0 }
    }

    fn point(&self, local: &V2) -> TreePoint {
        let r = self.rot.apply(local);
        let jr = perp(&r);
        TreePoint {
            x: self.o + r,
            d: self.d_o.iter().zip(&self.d_phi).map(|(d, p)| *d + jr * *p).collect(),
            v: self.v + jr * self.w,
            a: self.a + jr * self.al - r * (self.w * self.w),
        }
    }

    /// A frame at `at`, turned from `from`'s rotation by the coordinate
    /// s_i (a revolute joint of the tree).
    fn revolute(at: TreePoint, from: &TreeFrame, i: usize, s: &[f64], sd: &[f64], sdd: &[f64]) -> TreeFrame {
        let (si, ci) = s[i].sin_cos();
        let rel = Rot { c: ci, s: si };
        let rot = Rot { c: from.rot.c * rel.c - from.rot.s * rel.s, s: from.rot.s * rel.c + from.rot.c * rel.s };
        let mut d_phi = from.d_phi.clone();
        d_phi[i] += 1.0;
        TreeFrame { o: at.x, rot, d_o: at.d, d_phi, v: at.v, w: from.w + sd[i], a: at.a, al: from.al + sdd[i] }
    }

    /// A rod: `barrel`'s frame slid out by L = l0 + s_i along its x axis,
    /// turned half round.
    fn prismatic(barrel: &TreeFrame, l0: f64, i: usize, s: &[f64], sd: &[f64], sdd: &[f64]) -> TreeFrame {
        let u = V2::new(barrel.rot.c, barrel.rot.s);
        let ju = perp(&u);
        let (l, ld, ldd) = (l0 + s[i], sd[i], sdd[i]);
        let mut d_o: Vec<V2> = barrel.d_o.iter().zip(&barrel.d_phi).map(|(d, p)| *d + ju * (l * p)).collect();
        d_o[i] += u;
        let w = barrel.w;
        TreeFrame {
            o: barrel.o + u * l,
            rot: barrel.rot.reversed(),
            d_o,
            d_phi: barrel.d_phi.clone(),
            v: barrel.v + u * ld + ju * (l * w),
            w,
            a: barrel.a + u * ldd + ju * (2.0 * ld * w + l * barrel.al) - u * (l * w * w),
            al: barrel.al,
        }
    }
}

/// A constraint cut: the gap between two points in a frame's axes.
struct Cut {
    rot: Rot,
    w: f64,
    al: f64,
    d_phi: Vec<f64>,
    e: V2,
    d_e: Vec<V2>,
    ed: V2,
    edd: V2,
}

impl Cut {
    fn new(frame: &TreeFrame, a: &TreePoint, b: &TreePoint) -> Cut {
        Cut {
            rot: frame.rot,
            w: frame.w,
            al: frame.al,
            d_phi: frame.d_phi.clone(),
            e: a.x - b.x,
            d_e: a.d.iter().zip(&b.d).map(|(x, y)| *x - *y).collect(),
            ed: a.v - b.v,
            edd: a.a - b.a,
        }
    }
}

/// The whole open tree at (s, ṡ, s̈): every body with its frame, and every
/// cut.
struct Tree {
    bodies: Vec<(TreeFrame, MassProps)>,
    cuts: Vec<Cut>,
}

/// The projected equations of motion at one state (paper eq. (22)),
/// M̄ q̈ + C̄ q̇ + Ḡ = τq, by the matrix route.
#[derive(Debug, Clone, PartialEq)]
pub struct Projected {
    /// R = [I; −Φz⁻¹Φq] (ns × n), ṡ = R q̇.
    pub r: DMatrix<f64>,
    /// Ṙ q̇ (ns), s̈ = R q̈ + Ṙ q̇.
    pub r_dot_qd: DVector<f64>,
    /// M̄ = RᵀMR (n × n).
    pub mass: DMatrix<f64>,
    /// C̄ q̇ = Rᵀ(MṘq̇ + Cṡ) (n).
    pub coriolis: DVector<f64>,
    /// Ḡ = Rᵀg (n).
    pub gravity: DVector<f64>,
}

impl Projected {
    /// τq = M̄ q̈ + C̄ q̇ + Ḡ.
    pub fn tau(&self, qdd: &[f64]) -> DVector<f64> {
        &self.mass * DVector::from_column_slice(qdd) + &self.coriolis + &self.gravity
    }
}

/// Result of [`Arm::closure_newton`].
#[derive(Debug, Clone, PartialEq)]
pub struct NewtonSolve {
    /// z, rad, wrapped into (−π, π].
    pub z: Vec<f64>,
    /// Newton iterations taken.
    pub iterations: usize,
    /// |f(s)|∞ at the end, m.
    pub residual: f64,
}

/// Upper bound on [`Arm::closure_newton`]'s `max_iter`.
pub const MAX_NEWTON_ITERATIONS: usize = 1000;

/// `Ok(m)` if every entry of m is finite; huge but finite s or ṡ can
/// overflow the squares, and the check route must not hand out NaN.
fn finite<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    what: &'static str,
    m: nalgebra::Matrix<f64, R, C, S>,
) -> Result<nalgebra::Matrix<f64, R, C, S>> {
    if m.iter().all(|x| x.is_finite()) { Ok(m) } else { Err(Error::NonFiniteResult { what }) }
}

/// Wraps an angle into (−π, π].
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    let (s, c) = a.sin_cos();
    s.atan2(c)
}

impl Arm {
    /// The length of s = (q, z).
    pub fn s_len(&self) -> usize {
        self.m.n() + z_layout(&self.m).1
    }

    /// Builds the open tree at (s, ṡ, s̈).
    fn tree(&self, s: &[f64], sd: &[f64], sdd: &[f64]) -> Tree {
        let m = &self.m;
        let ns = s.len();
        let n = m.n();
        let off = m.slew as usize;
        let (zat, _) = z_layout(m);
        let mut links: Vec<TreeFrame> = vec![TreeFrame::fixed(m.base_origin, ns)];
        let mut bodies = Vec::new();
        let mut cuts = Vec::new();
        for (k, j) in m.joints().iter().enumerate() {
            let parent = links[k].clone();
            let (it, ipsi) = (n + zat[k], n + zat[k] + 1);
            let id = off + k;
            let barrel = TreeFrame::revolute(links[j.p_link].point(&j.p), &parent, ipsi, s, sd, sdd);
            let rod = TreeFrame::prismatic(&barrel, j.l0, id, s, sd, sdd);
            match &j.drive {
                Drive::Direct(t) => {
                    let link = TreeFrame::revolute(parent.point(&t.pivot), &parent, it, s, sd, sdd);
                    cuts.push(Cut::new(&parent, &link.point(&t.x), &rod.point(&V2::zeros())));
                    links.push(link);
                }
                Drive::FourBar { rocker, coupler, coupler_len, rocker_body, coupler_body, .. } => {
                    let (irho, ichi) = (ipsi + 1, ipsi + 2);
                    let link = TreeFrame::revolute(parent.point(&coupler.pivot), &parent, it, s, sd, sdd);
                    let rk = TreeFrame::revolute(parent.point(&rocker.pivot), &parent, irho, s, sd, sdd);
                    let h = rk.point(&rocker.x);
                    let cp = TreeFrame::revolute(h.clone(), &parent, ichi, s, sd, sdd);
                    cuts.push(Cut::new(&parent, &h, &rod.point(&V2::zeros())));
                    cuts.push(Cut::new(&parent, &link.point(&coupler.x), &cp.point(&V2::new(*coupler_len, 0.0))));
                    bodies.push((rk, *rocker_body));
                    bodies.push((cp, *coupler_body));
                    links.push(link);
                }
            }
            bodies.push((barrel, j.barrel));
            bodies.push((rod, j.rod));
        }
        for (k, j) in m.joints().iter().enumerate() {
            bodies.push((links[k + 1].clone(), j.body));
        }
        Tree { bodies, cuts }
    }

    /// Checks s (and ṡ) for length and finiteness.
    fn check_s(&self, name: &'static str, s: &[f64]) -> Result<()> {
        check_input(name, s, self.s_len())
    }

    /// The loop-closure residual f(s) (m): per cut, the gap between its two
    /// sides in link k−1's axes (paper eqs. (4), (6) for the paper's arm).
    pub fn residual(&self, s: &(impl AsCoords + ?Sized)) -> Result<DVector<f64>> {
        let s = s.coords();
        self.check_s("s", s)?;
        let z = vec![0.0; s.len()];
        let t = self.tree(s, &z, &z);
        let mut f = DVector::zeros(2 * t.cuts.len());
        for (c, cut) in t.cuts.iter().enumerate() {
            let g = cut.rot.apply_inv(&cut.e);
            f[2 * c] = g[0];
            f[2 * c + 1] = g[1];
        }
        finite("loop-closure residual", f)
    }

    /// |f(s)|∞ (m), the largest entry of [`Arm::residual`], from the same
    /// tree's positions only and without the heap (a simulation checks it
    /// at every output sample). Equal to `residual(s)?.amax()` to the bit.
    pub fn residual_max(&self, s: &(impl AsCoords + ?Sized)) -> Result<f64> {
        let s = s.coords();
        self.check_s("s", s)?;
        let m = &self.m;
        let (n, off) = (m.n(), m.slew as usize);
        let (zat, _) = z_layout(m);
        // A tree frame's origin and rotation; a revolute joint turns its
        // parent's rotation by the coordinate s_i.
        let turn = |from: &Rot, i: usize| {
            let (si, ci) = s[i].sin_cos();
            Rot { c: from.c * ci - from.s * si, s: from.s * ci + from.c * si }
        };
        let at = |f: &(V2, Rot), local: &V2| f.0 + f.1.apply(local);
        let mut links = [(m.base_origin, Rot::IDENTITY); MAX_LINKS + 1];
        let mut worst = 0.0f64;
        let mut gap = |frame: &Rot, a: V2, b: V2| -> Result<()> {
            let g = frame.apply_inv(&(a - b));
            if !(g.x.is_finite() && g.y.is_finite()) {
                return Err(Error::NonFiniteResult { what: "loop-closure residual" });
            }
            worst = worst.max(g.x.abs()).max(g.y.abs());
            Ok(())
        };
        for (k, j) in m.joints().iter().enumerate() {
            let parent = links[k];
            let (it, ipsi) = (n + zat[k], n + zat[k] + 1);
            // The rod's end: the barrel at P, turned by ψ, slid out by l0 + d.
            let barrel = turn(&parent.1, ipsi);
            let rod_end = at(&links[j.p_link], &j.p) + V2::new(barrel.c, barrel.s) * (j.l0 + s[off + k]);
            links[k + 1] = match &j.drive {
                Drive::Direct(t) => {
                    let link = (at(&parent, &t.pivot), turn(&parent.1, it));
                    gap(&parent.1, at(&link, &t.x), rod_end)?;
                    link
                }
                Drive::FourBar { rocker, coupler, coupler_len, .. } => {
                    let link = (at(&parent, &coupler.pivot), turn(&parent.1, it));
                    let h = at(&(at(&parent, &rocker.pivot), turn(&parent.1, ipsi + 1)), &rocker.x);
                    gap(&parent.1, h, rod_end)?;
                    let coupler_end = at(&(h, turn(&parent.1, ipsi + 2)), &V2::new(*coupler_len, 0.0));
                    gap(&parent.1, at(&link, &coupler.x), coupler_end)?;
                    link
                }
            };
        }
        Ok(worst)
    }

    /// The constraint Jacobian Φs = ∂f/∂s (nz × ns):
    /// ∂(Rᵀe)/∂s_i = Rᵀ(∂e/∂s_i − ∂φ/∂s_i J e).
    pub fn phi_s(&self, s: &(impl AsCoords + ?Sized)) -> Result<DMatrix<f64>> {
        let s = s.coords();
        self.check_s("s", s)?;
        let z = vec![0.0; s.len()];
        let t = self.tree(s, &z, &z);
        let mut j = DMatrix::zeros(2 * t.cuts.len(), s.len());
        for (c, cut) in t.cuts.iter().enumerate() {
            let je = perp(&cut.e);
            for i in 0..s.len() {
                let g = cut.rot.apply_inv(&(cut.d_e[i] - je * cut.d_phi[i]));
                j[(2 * c, i)] = g[0];
                j[(2 * c + 1, i)] = g[1];
            }
        }
        finite("constraint Jacobian", j)
    }

    /// Φ̇s ṡ (nz), the velocity-product part of f̈ = Φs s̈ + Φ̇s ṡ (m/s²):
    /// with f = Rᵀe, f̈ = Rᵀ(ë − φ̈ J e − 2φ̇ J ė − φ̇² e), at s̈ = 0.
    pub fn phi_s_dot_sd(&self, s: &(impl AsCoords + ?Sized), sd: &(impl AsCoords + ?Sized)) -> Result<DVector<f64>> {
        let (s, sd) = (s.coords(), sd.coords());
        self.check_s("s", s)?;
        self.check_s("sd", sd)?;
        let z = vec![0.0; s.len()];
        let t = self.tree(s, sd, &z);
        let mut f = DVector::zeros(2 * t.cuts.len());
        for (c, cut) in t.cuts.iter().enumerate() {
            let g = cut.rot.apply_inv(&(cut.edd - perp(&cut.e) * cut.al - perp(&cut.ed) * (2.0 * cut.w) - cut.e * (cut.w * cut.w)));
            f[2 * c] = g[0];
            f[2 * c + 1] = g[1];
        }
        finite("constraint velocity product", f)
    }

    /// M(s) = ∂²T/∂ṡ² (ns × ns, paper eq. (12)) at any s, closed or not:
    /// Σ over bodies of m PᵀP + I_zz pφ pφᵀ with P = ∂(ρ, h)/∂s and
    /// pφ = ∂φ/∂s, plus Σ(mρ² + I_s(φ)) in the slew's entry.
    pub fn mass_matrix_full(&self, s: &(impl AsCoords + ?Sized)) -> Result<DMatrix<f64>> {
        let s = s.coords();
        self.check_s("s", s)?;
        let ns = s.len();
        let z = vec![0.0; ns];
        let t = self.tree(s, &z, &z);
        let mut m = DMatrix::zeros(ns, ns);
        if self.m.slew {
            m[(0, 0)] += self.m.base_slew_moment;
        }
        for (f, mp) in &t.bodies {
            let c = f.point(&mp.com);
            if self.m.slew {
                let (c2, s2) = (f.rot.c, f.rot.s);
                m[(0, 0)] += mp.m * c.x[0] * c.x[0] + mp.ixx * s2 * s2 + mp.iyy * c2 * c2 + 2.0 * mp.ixy * s2 * c2;
            }
            for i in 0..ns {
                for j in 0..ns {
                    m[(i, j)] += mp.m * c.d[i].dot(&c.d[j]) + mp.izz * f.d_phi[i] * f.d_phi[j];
                }
            }
        }
        finite("full mass matrix", m)
    }

    /// The generalized forces Σ (∂x/∂s)ᵀ Q of Lagrange's equations in s at
    /// (s, ṡ, s̈): M s̈ + C ṡ + g.
    fn lagrange_full(&self, s: &[f64], sd: &[f64], sdd: &[f64]) -> DVector<f64> {
        let ns = s.len();
        let t = self.tree(s, sd, sdd);
        let (w1, al1) = if self.m.slew { (sd[0], sdd[0]) } else { (0.0, 0.0) };
        let g = self.m.g;
        let mut f = DVector::zeros(ns);
        if self.m.slew {
            f[0] += self.m.base_slew_moment * al1;
        }
        for (fr, mp) in &t.bodies {
            let c = fr.point(&mp.com);
            let (co, si) = (fr.rot.c, fr.rot.s);
            let is = mp.ixx * si * si + mp.iyy * co * co + 2.0 * mp.ixy * si * co;
            // d I_s/dφ
            let dis = 2.0 * (mp.ixx - mp.iyy) * si * co + 2.0 * mp.ixy * (co * co - si * si);
            let (rho, rd) = (c.x[0], c.v[0]);
            if self.m.slew {
                f[0] += (mp.m * rho * rho + is) * al1 + (2.0 * mp.m * rho * rd + dis * fr.w) * w1;
            }
            let qr = mp.m * (c.a[0] - rho * w1 * w1);
            let qh = mp.m * (c.a[1] + g);
            let qp = mp.izz * fr.al - 0.5 * w1 * w1 * dis;
            for i in 0..ns {
                f[i] += c.d[i][0] * qr + c.d[i][1] * qh + fr.d_phi[i] * qp;
            }
        }
        f
    }

    /// C(s, ṡ) ṡ (ns): the Coriolis and centrifugal terms of Lagrange's
    /// equations at any (s, ṡ).
    pub fn coriolis_full(&self, s: &(impl AsCoords + ?Sized), sd: &(impl AsCoords + ?Sized)) -> Result<DVector<f64>> {
        let (s, sd) = (s.coords(), sd.coords());
        self.check_s("s", s)?;
        self.check_s("sd", sd)?;
        let z = vec![0.0; s.len()];
        finite("full Coriolis vector", self.lagrange_full(s, sd, &z) - self.lagrange_full(s, &z, &z))
    }

    /// g(s) = ∂Π/∂s (ns, paper eq. (14)), Π = g Σ m_i h_i.
    pub fn gravity_full(&self, s: &(impl AsCoords + ?Sized)) -> Result<DVector<f64>> {
        let s = s.coords();
        self.check_s("s", s)?;
        let z = vec![0.0; s.len()];
        finite("full gravity vector", self.lagrange_full(s, &z, &z))
    }

    /// The projected equations at (q, q̇) by the matrix route: closes the
    /// loops, forms M(s), C(s, ṡ)ṡ, g(s), Φs and Φ̇sṡ, R = [I; −Φz⁻¹Φq],
    /// Ṙq̇ = [0; −Φz⁻¹Φ̇sṡ] and multiplies them out (paper eq. (22)).
    /// Errors at a dead point or for bad input.
    pub fn projected(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized)) -> Result<Projected> {
        let (q, qd) = (q.coords(), qd.coords());
        check_input("qd", qd, self.m.n())?;
        let cl = self.closure(q)?;
        if let Some((lp, triangle)) = cl.dead_point {
            let k = lp.number - 1;
            let (s, _) = cl.swept.loops[k].min_sin_mu();
            let j = &self.m.joints[k];
            return Err(Error::DeadPoint { lp, triangle, sin_mu_abs: s, margin: self.m.margin, stroke: j.coordinate, stroke_value: q[self.m.stroke_index(k)] });
        }
        let s: Vec<f64> = cl.s().to_vec();
        let n = self.m.n();
        let ns = s.len();
        let phi = self.phi_s(&s)?;
        let phi_q = phi.columns(0, n).into_owned();
        let phi_z = phi.columns(n, ns - n).into_owned();
        let lu = phi_z.lu();
        let dz = lu.solve(&(-phi_q)).ok_or(Error::NotPositiveDefinite { what: "constraint Jacobian Φz (singular)" })?;
        let mut r = DMatrix::zeros(ns, n);
        r.view_mut((0, 0), (n, n)).fill_with_identity();
        r.view_mut((n, 0), (ns - n, n)).copy_from(&dz);
        let qdv = DVector::from_column_slice(qd);
        let sd = &r * &qdv;
        let pdot = self.phi_s_dot_sd(&s, sd.as_slice())?;
        let zdd = lu.solve(&(-pdot)).ok_or(Error::NotPositiveDefinite { what: "constraint Jacobian Φz (singular)" })?;
        let mut r_dot_qd = DVector::zeros(ns);
        r_dot_qd.rows_mut(n, ns - n).copy_from(&zdd);
        let m = self.mass_matrix_full(&s)?;
        let rt = r.transpose();
        let pr = Projected {
            mass: &rt * &m * &r,
            coriolis: &rt * (&m * &r_dot_qd + self.coriolis_full(&s, sd.as_slice())?),
            gravity: &rt * self.gravity_full(&s)?,
            r,
            r_dot_qd,
        };
        for part in [pr.r.as_slice(), pr.r_dot_qd.as_slice(), pr.mass.as_slice(), pr.coriolis.as_slice(), pr.gravity.as_slice()] {
            crate::error::check_result("projected equations", part)?;
        }
        Ok(pr)
    }

    /// Solves f(s) = 0 for z at fixed q by Newton–Raphson from `z0`, the
    /// general route that needs no closed form; converges to the assembly
    /// mode nearest the guess.
    ///
    /// Stops when |f|∞ ≤ `tol` (m); errors after `max_iter` iterations
    /// (at most [`MAX_NEWTON_ITERATIONS`]), where Φz is singular or where
    /// an iterate is no longer finite; [`Error::NotConverged`] then reports
    /// the iterations taken and the last residual.
    pub fn closure_newton(&self, q: &(impl AsCoords + ?Sized), z0: &(impl AsCoords + ?Sized), tol: f64, max_iter: usize) -> Result<NewtonSolve> {
        let (q, z0) = (q.coords(), z0.coords());
        check_input("q", q, self.m.n())?;
        check_input("z0", z0, self.s_len() - self.m.n())?;
        if !(tol >= 0.0 && tol.is_finite()) {
            return Err(Error::InvalidOption { name: "tol", value: tol, requirement: "must be finite and >= 0 (m)" });
        }
        if max_iter > MAX_NEWTON_ITERATIONS {
            return Err(Error::InvalidOption {
                name: "max_iter",
                value: max_iter as f64,
                requirement: "must be <= 1000 (Newton converges in a handful of iterations or not at all)",
            });
        }
        let n = q.len();
        let mut s: Vec<f64> = q.iter().chain(z0).copied().collect();
        let (mut residual, mut iterations) = (f64::INFINITY, 0);
        for it in 0..=max_iter {
            iterations = it;
            // z wrapped before f is evaluated, so the residual reported is
            // that of the z returned (wrapping afterwards moves z by 2πk
            // and f by a rounding, which a tolerance near 0 would see).
            for a in &mut s[n..] {
                *a = wrap_angle(*a);
            }
            let f = self.residual(&s)?;
            if check_finite("s", &s).is_err() || f.iter().any(|x| !x.is_finite()) {
                residual = f64::NAN;
                break;
            }
            residual = f.amax();
            if residual <= tol {
                return Ok(NewtonSolve { z: s[n..].to_vec(), iterations: it, residual });
            }
            if it == max_iter {
                break;
            }
            let phi = self.phi_s(&s)?;
            let phi_z = phi.columns(n, s.len() - n).into_owned();
            match phi_z.lu().solve(&f) {
                Some(dz) => {
                    for (x, d) in s[n..].iter_mut().zip(dz.iter()) {
                        *x -= d;
                    }
                }
                None => break,
            }
        }
        Err(Error::NotConverged { iterations, residual })
    }
}
