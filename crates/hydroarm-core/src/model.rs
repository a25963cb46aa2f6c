//! The full model in the redundant coordinates s (MODEL.md §4–5, paper
//! eqs. (10)–(14)): M(s) (7×7), C(s, ṡ)ṡ and g(s), as matrices; and the
//! projection of paper eqs. (16)–(22) built from them: R, Ṙq̇, M̄ = RᵀMR,
//! C̄q̇ = Rᵀ(MṘq̇ + Cṡ), Ḡ = Rᵀg.
//!
//! This is the "matrix route". The real-time route of [`crate::dynamics`]
//! never forms these matrices; both exist so that each checks the other.

use crate::arm::Arm;
use crate::bodies::{bodies, generalized_forces, Config};
use crate::error::{check_finite, check_result, Result};
use crate::{Matrix3, Matrix7, Matrix7x3, Vector3, Vector7};

/// The projected equations of motion at one state (paper eq. (22)):
/// M̄ q̈ + C̄ q̇ + Ḡ = τq.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projected {
    /// R = [I₃; −Φz⁻¹Φq] (7×3), ṡ = R q̇.
    pub r: Matrix7x3,
    /// Ṙ q̇ (7), s̈ = R q̈ + Ṙ q̇.
    pub r_dot_qd: Vector7,
    /// M̄ = RᵀMR (3×3; kg, kg·m, kg·m²).
    pub mass: Matrix3,
    /// C̄ q̇ = Rᵀ(MṘq̇ + Cṡ) (N·m, N, N).
    pub coriolis: Vector3,
    /// Ḡ = Rᵀg (N·m, N, N).
    pub gravity: Vector3,
}

impl Projected {
    /// τq = M̄ q̈ + C̄ q̇ + Ḡ (N·m, N, N).
    pub fn tau(&self, qdd: &Vector3) -> Vector3 {
        self.mass * qdd + self.coriolis + self.gravity
    }
}

impl Arm {
    /// Mass matrix M(s) = ∂²T/∂ṡ² (7×7, paper eq. (12)) at any s, closed or
    /// not: Σ over bodies of m PᵀP + J pφ pφᵀ with P = ∂(ρ, h)/∂s and
    /// pφ = ∂φ/∂s, plus Σ(mρ² + J cos²φ) in the θ1 entry.
    pub fn mass_matrix_full(&self, s: &Vector7) -> Matrix7 {
        let k = Config::from_s(s);
        let z = Vector7::zeros();
        let mut m = Matrix7::zeros();
        for b in &bodies(self, &k, &z, &z) {
            m[(0, 0)] += b.m * b.x[0] * b.x[0] + b.j * b.dir.c * b.dir.c;
            for &(i, di, pi) in &b.cols[..b.ncols] {
                for &(j, dj, pj) in &b.cols[..b.ncols] {
                    m[(i, j)] += b.m * di.dot(&dj) + b.j * pi * pj;
                }
            }
        }
        m
    }

    /// C(s, ṡ) ṡ (7): the Coriolis and centrifugal terms of Lagrange's
    /// equations, d/dt(∂T/∂ṡ) − ∂T/∂s − M s̈, at any (s, ṡ).
    pub fn coriolis_full(&self, s: &Vector7, sd: &Vector7) -> Vector7 {
        let k = Config::from_s(s);
        let z = Vector7::zeros();
        let with_gravity = generalized_forces(self, &bodies(self, &k, sd, &z), sd[0], 0.0);
        with_gravity - self.gravity_full(s)
    }

    /// g(s) = ∂Π/∂s (7, paper eq. (14)), Π = g Σ m_i h_i.
    pub fn gravity_full(&self, s: &Vector7) -> Vector7 {
        let k = Config::from_s(s);
        let z = Vector7::zeros();
        generalized_forces(self, &bodies(self, &k, &z, &z), 0.0, 0.0)
    }

    /// The projected equations at (q, q̇) by the matrix route: forms M(s),
    /// C(s, ṡ)ṡ, g(s), R and Ṙq̇ and multiplies them out (paper eq. (22)).
    /// Errors at a dead point or for non-finite input.
    pub fn projected(&self, q: &Vector3, qd: &Vector3) -> Result<Projected> {
        check_finite("qd", qd.as_slice())?;
        let cl = self.closure(q)?;
        let r = cl.r_matrix()?;
        let r_dot_qd = cl.r_dot_qd(qd)?;
        let s = cl.s();
        let sd = r * qd;
        let m = self.mass_matrix_full(&s);
        let rt = r.transpose();
        let pr = Projected {
            r,
            r_dot_qd,
            mass: rt * m * r,
            coriolis: rt * (m * r_dot_qd + self.coriolis_full(&s, &sd)),
            gravity: rt * self.gravity_full(&s),
        };
        for part in [pr.r.as_slice(), pr.r_dot_qd.as_slice(), pr.mass.as_slice(), pr.coriolis.as_slice(), pr.gravity.as_slice()] {
            check_result("projected equations", part)?;
        }
        Ok(pr)
    }
}
