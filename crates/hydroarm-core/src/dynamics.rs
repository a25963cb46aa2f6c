//! Real-time dynamics (MODEL.md §5, paper eq. (22)) by the Kane projection:
//! one pass over the bodies gives the generalized forces F = M s̈ + C ṡ + g
//! in s for the closed-loop motion, and τq = Rᵀ F, λ = −Φz⁻ᵀ F_z follow
//! from R's and Φz's sparse structure. M̄ and C̄ are never formed for inverse
//! dynamics; forward dynamics forms only the 3×3 M̄ from the bodies' partial
//! velocities.
//!
//! Everything here is fixed-size and allocation-free, and refuses (with an
//! error, not a NaN) a state inside a loop's dead-point margin.

use crate::arm::Arm;
use crate::bodies::{
    add_generalized_force, bodies, for_each_body, kinetic_energy, potential_energy, Body, Config, Dir, VisitBody, D4, D7, T2, T3, T5,
    T6,
};
use crate::closure::{dead_point_error, dead_point_of, Triangle};
use crate::error::{check_finite, check_result, Error, Result};
use crate::{Matrix3, Vector2, Vector3, Vector4, Vector7};

/// Kinetic, potential and total energy of a state (J), MODEL.md §4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// T.
    pub kinetic: f64,
    /// Π = g Σ m_i h_i (heights from the base).
    pub potential: f64,
    /// T + Π.
    pub total: f64,
}

/// Forces that the cylinders put on the pins C and G (N, world axes).
///
/// From the multipliers λ of M s̈ + C ṡ + g + Φsᵀλ = τ: f = (f1, f2) is the
/// gap C(boom) − C(cylinder) in (ρ, h) axes, so the force on the boom at C is
/// −(λ1, λ2) in (ρ, h); (f3, f4) is G(arm) − G(cylinder) in the boom's axes
/// (along, across), so the force on the arm at G is −(λ3, λ4) in those axes.
/// The pins carry the opposite forces on the cylinders' rods.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinForces {
    /// Force on the boom at pin C, exerted by cylinder 1 (N, world).
    pub c: Vector3,
    /// Force on the arm at pin G, exerted by cylinder 2 (N, world).
    pub g: Vector3,
}

/// The closed-loop state of one evaluation: triangles, stroke rates of the
/// dependent angles, and s-level velocities and accelerations.
struct Pass {
    tri: [Triangle; 2],
    /// (dθ2/dd4, dθ3/dd4, dθ5/dd7, dθ6/dd7): the non-trivial entries of R.
    r: [f64; 4],
    /// The configuration and ṡ the bodies were evaluated at (for energy).
    k: Config,
    sd: Vector7,
    /// F = M s̈ + C ṡ + g (7).
    f: Vector7,
    /// M̄ (only where asked for).
    mbar: Matrix3,
}

impl Arm {
    /// Closes the loops, checks the dead-point margin and runs the bodies at
    /// ṡ = R q̇, s̈ = R q̈ + Ṙ q̇ (MODEL.md §5).
    #[inline(always)]
    fn pass(&self, q: &Vector3, qd: &Vector3, qdd: &Vector3) -> Result<Pass> {
        self.pass_with(q, qd, qdd, false)
    }

    /// As [`Arm::pass`]; with `want_mass` it also sums M̄ in the same pass
    /// over the bodies. Inlined so that each caller gets the pass
    /// specialised to its `want_mass` and its visitor fully unrolled.
    #[inline(always)]
    fn pass_with(&self, q: &Vector3, qd: &Vector3, qdd: &Vector3, want_mass: bool) -> Result<Pass> {
        check_finite("qd", qd.as_slice())?;
        check_finite("qdd", qdd.as_slice())?;
        let tri = self.triangles(q, self.p.loop1_mode, self.p.loop2_mode)?;
        if let Some(lp) = dead_point_of(&tri, self.p.dead_point_margin) {
            return Err(dead_point_error(lp, &tri, self.p.dead_point_margin, q));
        }
        let [t1, t2] = &tri;
        let (d2, d3) = t1.d1();
        let (dd2, dd3) = t1.d2();
        let (d5, d6) = t2.d1();
        let (dd5, dd6) = t2.d2();
        let (v4, v7) = (qd[1], qd[2]);
        let sd = Vector7::from([qd[0], v4, v7, d2 * v4, d3 * v4, d5 * v7, d6 * v7]);
        let sdd = Vector7::from([
            qdd[0],
            qdd[1],
            qdd[2],
            dd2 * v4 * v4 + d2 * qdd[1],
            dd3 * v4 * v4 + d3 * qdd[1],
            dd5 * v7 * v7 + d5 * qdd[2],
            dd6 * v7 * v7 + d6 * qdd[2],
        ]);
        let u2 = Dir { c: t1.ca, s: t1.sa };
        let k = Config {
            d4: q[1],
            d7: q[2],
            u2,
            u3: Dir { c: t1.cc, s: t1.sc },
            u25: u2.plus(Dir { c: t2.ca, s: t2.sa }),
            u26: u2.plus(Dir { c: t2.cc, s: t2.sc }),
        };
        let r = [d2, d3, d5, d6];
        let (g, w1, al1) = (self.p.g, qd[0], qdd[0]);
        let mut f = Vector7::zeros();
        let mut mbar = Matrix3::zeros();
        struct Acc<'a> {
            g: f64,
            w1: f64,
            al1: f64,
            r: [f64; 4],
            want_mass: bool,
            f: &'a mut Vector7,
            mbar: &'a mut Matrix3,
        }
        impl VisitBody for Acc<'_> {
            #[inline(always)]
            fn visit(&mut self, b: &Body) {
                add_generalized_force(b, self.g, self.w1, self.al1, self.f);
                if self.want_mass {
                    add_mass(b, &self.r, self.mbar);
                }
            }
        }
        for_each_body(self, &k, &sd, &sdd, &mut Acc { g, w1, al1, r, want_mass, f: &mut f, mbar: &mut mbar });
        Ok(Pass { tri, r, k, sd, f, mbar })
    }

    /// Rᵀ F for R = [I₃; −Φz⁻¹Φq], using its sparsity.
    #[inline]
    fn project(r: &[f64; 4], f: &Vector7) -> Vector3 {
        Vector3::new(f[0], f[D4] + r[0] * f[T2] + r[1] * f[T3], f[D7] + r[2] * f[T5] + r[3] * f[T6])
    }

    /// Inverse dynamics: the actuator forces τq = (τ1 N·m, F4 N, F7 N) that
    /// give the motion (q, q̇, q̈) — the left side of paper eq. (22),
    /// M̄ q̈ + C̄ q̇ + Ḡ, computed as Rᵀ(M s̈ + C ṡ + g) in one O(bodies) pass.
    ///
    /// Errors: non-finite input; a stroke outside its loop's assembly domain;
    /// a loop inside its dead-point margin; a non-finite result (overflow).
    ///
    /// ```
    /// use hydroarm::{Arm, Vector3};
    /// let tau = Arm::default()
    ///     .inverse_dynamics(&Vector3::new(0.0, 0.1, 0.1), &Vector3::zeros(), &Vector3::zeros())
    ///     .unwrap();
    /// assert!((tau[1] - 1194.2755).abs() < 1e-3); // holding force of cylinder 1, MODEL.md §6
    /// ```
    pub fn inverse_dynamics(&self, q: &Vector3, qd: &Vector3, qdd: &Vector3) -> Result<Vector3> {
        let pass = self.pass(q, qd, qdd)?;
        let tau = Self::project(&pass.r, &pass.f);
        check_result("inverse dynamics", tau.as_slice())?;
        Ok(tau)
    }

    /// The loop-closure multipliers λ (4) of M s̈ + C ṡ + g + Φsᵀλ = τ
    /// (paper eq. (10)) for the motion (q, q̇, q̈): from the z-rows,
    /// Φzᵀ λ = −(M s̈ + C ṡ + g)_z, solved loop by loop (Φz is block-diagonal).
    /// λ1, λ2 in N (loop 1, (ρ, h) axes); λ3, λ4 in N (loop 2, boom axes).
    pub fn constraint_forces(&self, q: &Vector3, qd: &Vector3, qdd: &Vector3) -> Result<Vector4> {
        let pass = self.pass(q, qd, qdd)?;
        let f = &pass.f;
        let l12 = solve_loop_transposed(&pass.tri[0], -f[T2], -f[T3]);
        let l34 = solve_loop_transposed(&pass.tri[1], -f[T5], -f[T6]);
        let lambda = Vector4::new(l12[0], l12[1], l34[0], l34[1]);
        check_result("constraint forces", lambda.as_slice())?;
        Ok(lambda)
    }

    /// Pin forces at C and G (N, world axes) for the motion (q, q̇, q̈); see
    /// [`PinForces`] for the sign convention.
    pub fn pin_forces(&self, q: &Vector3, qd: &Vector3, qdd: &Vector3) -> Result<PinForces> {
        let lambda = self.constraint_forces(q, qd, qdd)?;
        let (s1, c1) = q[0].sin_cos();
        let tri = self.triangles(q, self.p.loop1_mode, self.p.loop2_mode)?;
        let fc = -Vector2::new(lambda[0], lambda[1]);
        let (u2, n2) = (Vector2::new(tri[0].ca, tri[0].sa), Vector2::new(-tri[0].sa, tri[0].ca));
        let fg = -(u2 * lambda[2] + n2 * lambda[3]);
        let world = |v: Vector2| Vector3::new(v[0] * c1, v[0] * s1, v[1]);
        Ok(PinForces { c: world(fc), g: world(fg) })
    }

    /// Forward dynamics: q̈ (rad/s², m/s², m/s²) from (q, q̇) and the actuator
    /// forces τq = (τ1, F4, F7), by solving M̄ q̈ = τq − C̄q̇ − Ḡ (paper
    /// eq. (22)) with a Cholesky factorisation of the 3×3 M̄.
    ///
    /// Errors: as [`Arm::inverse_dynamics`], a non-finite τq, and
    /// [`Error::NotPositiveDefinite`] where M̄ is not positive definite.
    pub fn forward_dynamics(&self, q: &Vector3, qd: &Vector3, tau: &Vector3) -> Result<Vector3> {
        check_finite("tau", tau.as_slice())?;
        let pass = self.pass_with(q, qd, &Vector3::zeros(), true)?;
        let bias = Self::project(&pass.r, &pass.f);
        let qdd = solve_block_spd(&pass.mbar, &(tau - bias)).ok_or(Error::NotPositiveDefinite { what: "projected mass matrix M̄" })?;
        check_result("forward dynamics", qdd.as_slice())?;
        Ok(qdd)
    }

    /// The projected mass matrix M̄ = RᵀMR (3×3) at q, from the bodies'
    /// partial velocities. θ1 decouples: M̄ is block-diagonal (1 + 2).
    pub fn mass_matrix(&self, q: &Vector3) -> Result<Matrix3> {
        let pass = self.pass_with(q, &Vector3::zeros(), &Vector3::zeros(), true)?;
        check_result("projected mass matrix", pass.mbar.as_slice())?;
        Ok(pass.mbar)
    }

    /// The velocity terms C̄ q̇ of paper eq. (22) (N·m, N, N):
    /// inverse dynamics at q̈ = 0 minus gravity.
    pub fn coriolis(&self, q: &Vector3, qd: &Vector3) -> Result<Vector3> {
        let with = self.pass(q, qd, &Vector3::zeros())?;
        let without = self.pass(q, &Vector3::zeros(), &Vector3::zeros())?;
        let c = Self::project(&with.r, &with.f) - Self::project(&without.r, &without.f);
        check_result("velocity terms", c.as_slice())?;
        Ok(c)
    }

    /// The gravity terms Ḡ = Rᵀ g(s) of paper eq. (22) (N·m, N, N): the
    /// actuator forces that hold the arm still at q.
    pub fn gravity(&self, q: &Vector3) -> Result<Vector3> {
        self.inverse_dynamics(q, &Vector3::zeros(), &Vector3::zeros())
    }

    /// Kinetic, potential and total energy at (q, q̇) (J), MODEL.md §4.
    pub fn energy(&self, q: &Vector3, qd: &Vector3) -> Result<Energy> {
        let pass = self.pass(q, qd, &Vector3::zeros())?;
        let bodies = bodies(self, &pass.k, &pass.sd, &Vector7::zeros());
        let kinetic = kinetic_energy(&bodies, qd[0]);
        let potential = potential_energy(self, &bodies);
        let e = Energy { kinetic, potential, total: kinetic + potential };
        check_result("energy", &[e.kinetic, e.potential, e.total])?;
        Ok(e)
    }
}

/// Solves Aᵀ λ = (r1, r2) for one loop's 2×2 block A of Φz,
/// A = [[−ℓ sin a, L sin c], [ℓ cos a, −L cos c]], det A = ℓ L sin μ.
#[inline]
fn solve_loop_transposed(t: &Triangle, r1: f64, r2: f64) -> Vector2 {
    // Aᵀ = [[−ℓ sa, ℓ ca], [L sc, −L cc]]
    let (a, b, c, d) = (-t.ell * t.sa, t.ell * t.ca, t.len * t.sc, -t.len * t.cc);
    let det = t.ell * t.len * t.sin_mu;
    Vector2::new((d * r1 - b * r2) / det, (a * r2 - c * r1) / det)
}

/// Adds one body's share of M̄ = Σ m (PR)ᵀ(PR) + J (pφR)ᵀ(pφR), plus
/// mρ² + J cos²φ for θ1, into `m`; `r` holds R's non-trivial entries.
#[inline(always)]
fn add_mass(b: &Body, r: &[f64; 4], m: &mut Matrix3) {
    m[(0, 0)] += b.m * b.x[0] * b.x[0] + b.j * b.dir.c * b.dir.c;
    // Partial velocities of the body per unit ḋ4 and per unit ḋ7.
    let (mut v4, mut w4, mut v7, mut w7) = (Vector2::zeros(), 0.0, Vector2::zeros(), 0.0);
    for &(i, d, p) in &b.cols[..b.ncols] {
        let (k4, k7) = match i {
            D4 => (1.0, 0.0),
            D7 => (0.0, 1.0),
            T2 => (r[0], 0.0),
            T3 => (r[1], 0.0),
            T5 => (0.0, r[2]),
            T6 => (0.0, r[3]),
            _ => (0.0, 0.0),
        };
        v4 += d * k4;
        w4 += p * k4;
        v7 += d * k7;
        w7 += p * k7;
    }
    m[(1, 1)] += b.m * v4.dot(&v4) + b.j * w4 * w4;
    m[(2, 2)] += b.m * v7.dot(&v7) + b.j * w7 * w7;
    let off = b.m * v4.dot(&v7) + b.j * w4 * w7;
    m[(1, 2)] += off;
    m[(2, 1)] += off;
}

/// Solves M̄ x = b for the block-diagonal (1 + 2) M̄ in closed form (θ1
/// decouples; Cramer's rule on the 2×2 block); `None` where M̄ is not
/// positive definite (a non-positive pivot or determinant, NaN included).
#[inline]
fn solve_block_spd(m: &Matrix3, b: &Vector3) -> Option<Vector3> {
    let (m0, a, off, c) = (m[(0, 0)], m[(1, 1)], m[(1, 2)], m[(2, 2)]);
    let det = a * c - off * off;
    if !(m0 > 0.0 && a > 0.0 && det > 0.0) {
        return None;
    }
    let inv = 1.0 / det;
    Some(Vector3::new(b[0] / m0, (c * b[1] - off * b[2]) * inv, (a * b[2] - off * b[1]) * inv))
}
