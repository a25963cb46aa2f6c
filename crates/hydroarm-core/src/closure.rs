//! Loop closures (MODEL.md §3, paper eqs. (4)–(7)): the dependent
//! coordinates z = (θ2, θ3, θ5, θ6) from the active ones q = (θ1, d4, d7), in
//! closed form and by Newton–Raphson, and their rates.
//!
//! Both loops are triangles of the same shape, written here once: a link of
//! length ℓ at angle a and a cylinder of length L at angle c close a fixed
//! side, ℓ u(a) − L u(c) = const. Loop 1: ℓ = l22, a = θ2, c = θ3,
//! L = l3 + d4; loop 2 (in the boom's axes): ℓ = l51, a = θ5, c = θ6,
//! L = l6 + d7. The transmission angle is μ = a − c; the loop's 2×2 block of
//! Φz has determinant ℓ L sin μ.

use crate::arm::Arm;
use crate::error::{check_finite, check_result, Error, Loop, Result};
use crate::params::AssemblyMode;
use crate::{Matrix4, Matrix4x7, Vector2, Vector3, Vector4, Vector7};

/// Builds s = (θ1, d4, d7, θ2, θ3, θ5, θ6) from q and z (MODEL.md §1).
#[inline]
pub fn s_from(q: &Vector3, z: &Vector4) -> Vector7 {
    Vector7::from([q[0], q[1], q[2], z[0], z[1], z[2], z[3]])
}

/// One closed triangle, with the trigonometry that every rate needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Triangle {
    /// Link side ℓ (l22 or l51), m.
    pub ell: f64,
    /// Cylinder length L (l3 + d4 or l6 + d7), m.
    pub len: f64,
    pub ca: f64,
    pub sa: f64,
    pub cc: f64,
    pub sc: f64,
    pub sin_mu: f64,
    pub cos_mu: f64,
}

impl Triangle {
    /// (da/dd, dc/dd): rates of the loop's angles per unit stroke, i.e. the
    /// loop's column of −Φz⁻¹Φq.
    #[inline]
    pub fn d1(&self) -> (f64, f64) {
        let inv_s = 1.0 / self.sin_mu;
        (-inv_s / self.ell, -self.cos_mu * inv_s / self.len)
    }

    /// (d²a/dd², d²c/dd²), from differentiating [`Triangle::d1`] once more
    /// along the stroke (dL/dd = 1, dμ/dd = da/dd − dc/dd).
    #[inline]
    pub fn d2(&self) -> (f64, f64) {
        // One division by sin μ and the reciprocals of ℓ and L (which do
        // not wait for the closure) replace six divisions.
        let (inv_s, inv_ell, inv_len) = (1.0 / self.sin_mu, 1.0 / self.ell, 1.0 / self.len);
        let (da, dc) = (-inv_s * inv_ell, -self.cos_mu * inv_s * inv_len);
        let dmu = da - dc;
        let dda = self.cos_mu * dmu * inv_ell * inv_s * inv_s;
        let ddc = (dmu * inv_s + self.cos_mu * inv_len) * inv_len * inv_s;
        (dda, ddc)
    }
}

/// The closed loops at one q: z, the transmission angles and a dead-point
/// flag. Position-level results are defined at a dead point too; the rate
/// methods refuse it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Closure {
    /// The active coordinates q = (θ1, d4, d7) it was closed at.
    pub q: Vector3,
    /// z = (θ2, θ3, θ5, θ6), rad, each in (−π, π].
    pub z: Vector4,
    /// Transmission angles (μ1, μ2) = (θ2 − θ3, θ5 − θ6), rad, in (−π, π].
    pub mu: Vector2,
    /// (sin μ1, sin μ2); det Φz ∝ sin μ1 · sin μ2.
    pub sin_mu: Vector2,
    /// The first loop (if any) whose |sin μ| is below the dead-point margin.
    pub dead_point: Option<Loop>,
    pub(crate) margin: f64,
    pub(crate) tri: [Triangle; 2],
}

impl Closure {
    /// s = (θ1, d4, d7, θ2, θ3, θ5, θ6).
    #[inline]
    pub fn s(&self) -> Vector7 {
        s_from(&self.q, &self.z)
    }

    #[inline]
    fn check_dead_point(&self) -> Result<()> {
        match self.dead_point {
            None => Ok(()),
            Some(lp) => Err(dead_point_error(lp, &self.tri, self.margin, &self.q)),
        }
    }

    /// ∂z/∂q = −Φz⁻¹Φq (4×3), the lower block of R (paper eq. (16)).
    /// Errors at a dead point.
    pub fn dz_dq(&self) -> Result<crate::Matrix4x3> {
        self.check_dead_point()?;
        let (d2, d3) = self.tri[0].d1();
        let (d5, d6) = self.tri[1].d1();
        let mut m = crate::Matrix4x3::zeros();
        m[(0, 1)] = d2;
        m[(1, 1)] = d3;
        m[(2, 2)] = d5;
        m[(3, 2)] = d6;
        Ok(m)
    }

    /// R = [I₃; −Φz⁻¹Φq] (7×3), with ṡ = R q̇ (MODEL.md §5, paper eq. (16)).
    pub fn r_matrix(&self) -> Result<crate::Matrix7x3> {
        let dz = self.dz_dq()?;
        let mut r = crate::Matrix7x3::zeros();
        r[(0, 0)] = 1.0;
        r[(1, 1)] = 1.0;
        r[(2, 2)] = 1.0;
        r.fixed_view_mut::<4, 3>(3, 0).copy_from(&dz);
        Ok(r)
    }

    /// Ṙ q̇ (7), so that s̈ = R q̈ + Ṙ q̇ (paper eq. (21)). Errors at a dead
    /// point or for a non-finite q̇.
    pub fn r_dot_qd(&self, qd: &Vector3) -> Result<Vector7> {
        self.z_acceleration(qd, &Vector3::zeros()).map(|zdd| Vector7::from([0.0, 0.0, 0.0, zdd[0], zdd[1], zdd[2], zdd[3]]))
    }

    /// ż = −Φz⁻¹Φq q̇ (rad/s). Errors at a dead point or for a non-finite q̇.
    pub fn z_velocity(&self, qd: &Vector3) -> Result<Vector4> {
        check_finite("qd", qd.as_slice())?;
        self.check_dead_point()?;
        let (d2, d3) = self.tri[0].d1();
        let (d5, d6) = self.tri[1].d1();
        let zd = Vector4::new(d2 * qd[1], d3 * qd[1], d5 * qd[2], d6 * qd[2]);
        check_result("dependent velocities", zd.as_slice())?;
        Ok(zd)
    }

    /// z̈ = −Φz⁻¹(Φq q̈ + Φ̇s ṡ) (rad/s²), from differentiating Φs ṡ = 0.
    /// Errors at a dead point or for non-finite input.
    pub fn z_acceleration(&self, qd: &Vector3, qdd: &Vector3) -> Result<Vector4> {
        check_finite("qd", qd.as_slice())?;
        check_finite("qdd", qdd.as_slice())?;
        self.check_dead_point()?;
        let (d2, d3) = self.tri[0].d1();
        let (dd2, dd3) = self.tri[0].d2();
        let (d5, d6) = self.tri[1].d1();
        let (dd5, dd6) = self.tri[1].d2();
        let (v4, v7) = (qd[1] * qd[1], qd[2] * qd[2]);
        let zdd = Vector4::new(
            dd2 * v4 + d2 * qdd[1],
            dd3 * v4 + d3 * qdd[1],
            dd5 * v7 + d5 * qdd[2],
            dd6 * v7 + d6 * qdd[2],
        );
        check_result("dependent accelerations", zdd.as_slice())?;
        Ok(zdd)
    }
}

/// The first loop whose |sin μ| is below `margin`.
#[inline]
pub(crate) fn dead_point_of(tri: &[Triangle; 2], margin: f64) -> Option<Loop> {
    if tri[0].sin_mu.abs() < margin {
        Some(Loop::One)
    } else if tri[1].sin_mu.abs() < margin {
        Some(Loop::Two)
    } else {
        None
    }
}

/// The [`Error::DeadPoint`] for loop `lp` at q.
#[inline]
pub(crate) fn dead_point_error(lp: Loop, tri: &[Triangle; 2], margin: f64, q: &Vector3) -> Error {
    let i = (lp.number() - 1) as usize;
    Error::DeadPoint { lp, sin_mu_abs: tri[i].sin_mu.abs(), margin, stroke: lp.stroke_name(), stroke_value: q[i + 1] }
}

/// |sin| of the angle between sides a and b of a triangle whose third side
/// is L, i.e. √(1 − x²) for the cosine-law ratio x, written as Heron's
/// product so that it keeps full relative precision near a dead point
/// (x → ±1), where 1 − x² would cancel.
#[inline]
fn heron(a: f64, b: f64, len: f64, inv_2ab: f64) -> f64 {
    let prod = (a + b - len) * (a + b + len) * (len - a + b) * (len + a - b);
    prod.max(0.0).sqrt() * inv_2ab
}

/// Closes one triangle in closed form. `x` is the cosine-law ratio that
/// fixes the link angle a: sin a for loop 1, cos a for loop 2.
#[inline]
fn close_loop(lp: Loop, x: f64, stroke: f64, domain: (f64, f64)) -> Result<f64> {
    // Rounding at the domain's edges may push |x| a hair past 1; anything
    // beyond that is a stroke the loop cannot take.
    const EDGE: f64 = 1e-12;
    if !(x.abs() <= 1.0 + EDGE) {
        return Err(Error::OutOfAssembly { lp, stroke: lp.stroke_name(), value: stroke, min: domain.0, max: domain.1 });
    }
    Ok(x.clamp(-1.0, 1.0))
}

impl Arm {
    /// Closes both loops in closed form (MODEL.md §3) in the configured
    /// assembly modes. q = (θ1 rad, d4 m, d7 m).
    ///
    /// Errors: a non-finite q; a stroke outside its loop's assembly domain
    /// ([`Arm::assembly_domain`]). A dead point is not an error here: it is
    /// flagged in [`Closure::dead_point`].
    pub fn closure(&self, q: &Vector3) -> Result<Closure> {
        self.closure_in_modes(q, self.p.loop1_mode, self.p.loop2_mode)
    }

    /// As [`Arm::closure`], in the given assembly modes.
    pub fn closure_in_modes(&self, q: &Vector3, mode1: AssemblyMode, mode2: AssemblyMode) -> Result<Closure> {
        let tri = self.triangles(q, mode1, mode2)?;
        let [t1, t2] = tri;
        let margin = self.p.dead_point_margin;
        let dead_point = dead_point_of(&tri, margin);
        let (z2, z3, z5, z6) = (t1.sa.atan2(t1.ca), t1.sc.atan2(t1.cc), t2.sa.atan2(t2.ca), t2.sc.atan2(t2.cc));
        Ok(Closure {
            q: *q,
            z: Vector4::new(z2, z3, z5, z6),
            mu: Vector2::new(wrap_difference(z2, z3), wrap_difference(z5, z6)),
            sin_mu: Vector2::new(t1.sin_mu, t2.sin_mu),
            dead_point,
            margin,
            tri,
        })
    }

    /// The two closed triangles at q, without the angles themselves (no
    /// atan2: the dynamics needs only sines and cosines).
    #[inline(always)]
    pub(crate) fn triangles(&self, q: &Vector3, mode1: AssemblyMode, mode2: AssemblyMode) -> Result<[Triangle; 2]> {
        check_finite("q", q.as_slice())?;
        let p = &self.p;
        let (d4, d7) = (q[1], q[2]);

        // Loop 1: |C − A|² = L1² = l11² + l22² + 2 l11 l22 sin θ2.
        let l1c = p.l3 + d4;
        let dom1 = self.assembly_domain(Loop::One);
        if !(l1c > 0.0) {
            return Err(Error::OutOfAssembly { lp: Loop::One, stroke: "d4", value: d4, min: dom1.0, max: dom1.1 });
        }
        let k1 = 1.0 / (2.0 * p.l11 * p.l22);
        let s2 = close_loop(Loop::One, (l1c * l1c - p.l11 * p.l11 - p.l22 * p.l22) * k1, d4, dom1)?;
        let c2 = mode1.sign() * heron(p.l11, p.l22, l1c, k1);
        let inv1 = 1.0 / l1c;
        let c3 = p.l22 * c2 * inv1;
        let s3 = (p.l22 * s2 + p.l11) * inv1;

        // Loop 2: |G − H|² = L2² = l21² + l51² + 2 l21 l51 cos θ5.
        let l2c = p.l6 + d7;
        let dom2 = self.assembly_domain(Loop::Two);
        if !(l2c > 0.0) {
            return Err(Error::OutOfAssembly { lp: Loop::Two, stroke: "d7", value: d7, min: dom2.0, max: dom2.1 });
        }
        let k2 = 1.0 / (2.0 * p.l51 * p.l21);
        let c5 = close_loop(Loop::Two, (l2c * l2c - p.l51 * p.l51 - p.l21 * p.l21) * k2, d7, dom2)?;
        let s5 = mode2.sign() * heron(p.l51, p.l21, l2c, k2);
        let inv2 = 1.0 / l2c;
        let c6 = (p.l51 * c5 + p.l21) * inv2;
        let s6 = p.l51 * s5 * inv2;

        let tri = |ell: f64, len: f64, ca: f64, sa: f64, cc: f64, sc: f64| Triangle {
            ell,
            len,
            ca,
            sa,
            cc,
            sc,
            sin_mu: sa * cc - ca * sc,
            cos_mu: ca * cc + sa * sc,
        };
        Ok([tri(p.l22, l1c, c2, s2, c3, s3), tri(p.l51, l2c, c5, s5, c6, s6)])
    }

    /// The constraint residual f(s) of paper eqs. (4) and (6) (m).
    pub fn residual(&self, s: &Vector7) -> Vector4 {
        let p = &self.p;
        let (d4, d7, t2, t3, t5, t6) = (s[1], s[2], s[3], s[4], s[5], s[6]);
        let (l1c, l2c) = (p.l3 + d4, p.l6 + d7);
        Vector4::new(
            p.l22 * t2.cos() - l1c * t3.cos(),
            p.l22 * t2.sin() - l1c * t3.sin() + p.l11,
            p.l51 * t5.cos() + p.l21 - l2c * t6.cos(),
            p.l51 * t5.sin() - l2c * t6.sin(),
        )
    }

    /// The constraint Jacobian Φs = ∂f/∂s (4×7), paper eq. (18) transposed.
    pub fn phi_s(&self, s: &Vector7) -> Matrix4x7 {
        let p = &self.p;
        let (d4, d7) = (s[1], s[2]);
        let (s2, c2) = s[3].sin_cos();
        let (s3, c3) = s[4].sin_cos();
        let (s5, c5) = s[5].sin_cos();
        let (s6, c6) = s[6].sin_cos();
        let (l1c, l2c) = (p.l3 + d4, p.l6 + d7);
        let mut j = Matrix4x7::zeros();
        j[(0, 1)] = -c3;
        j[(0, 3)] = -p.l22 * s2;
        j[(0, 4)] = l1c * s3;
        j[(1, 1)] = -s3;
        j[(1, 3)] = p.l22 * c2;
        j[(1, 4)] = -l1c * c3;
        j[(2, 2)] = -c6;
        j[(2, 5)] = -p.l51 * s5;
        j[(2, 6)] = l2c * s6;
        j[(3, 2)] = -s6;
        j[(3, 5)] = p.l51 * c5;
        j[(3, 6)] = -l2c * c6;
        j
    }

    /// Φ̇s ṡ (4), the velocity-product term of f̈ = Φs s̈ + Φ̇s ṡ (m/s²).
    pub fn phi_s_dot_sd(&self, s: &Vector7, sd: &Vector7) -> Vector4 {
        let p = &self.p;
        let (d4, d7) = (s[1], s[2]);
        let (s2, c2) = s[3].sin_cos();
        let (s3, c3) = s[4].sin_cos();
        let (s5, c5) = s[5].sin_cos();
        let (s6, c6) = s[6].sin_cos();
        let (l1c, l2c) = (p.l3 + d4, p.l6 + d7);
        let (v4, v7, w2, w3, w5, w6) = (sd[1], sd[2], sd[3], sd[4], sd[5], sd[6]);
        Vector4::new(
            -p.l22 * c2 * w2 * w2 + 2.0 * v4 * s3 * w3 + l1c * c3 * w3 * w3,
            -p.l22 * s2 * w2 * w2 - 2.0 * v4 * c3 * w3 + l1c * s3 * w3 * w3,
            -p.l51 * c5 * w5 * w5 + 2.0 * v7 * s6 * w6 + l2c * c6 * w6 * w6,
            -p.l51 * s5 * w5 * w5 - 2.0 * v7 * c6 * w6 + l2c * s6 * w6 * w6,
        )
    }

    /// Solves f(s) = 0 for z at fixed q by Newton–Raphson from `z0`, the
    /// general route that needs no closed form. Converges to the assembly
    /// mode nearest the guess.
    ///
    /// Stops when |f|∞ ≤ `tol` (m); errors after `max_iter` iterations
    /// (at most [`MAX_NEWTON_ITERATIONS`]), where Φz is singular or where an
    /// iterate is no longer finite; [`Error::NotConverged`] then reports the
    /// iterations actually taken and the last residual.
    pub fn closure_newton(&self, q: &Vector3, z0: &Vector4, tol: f64, max_iter: usize) -> Result<NewtonSolve> {
        check_finite("q", q.as_slice())?;
        check_finite("z0", z0.as_slice())?;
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
        let mut z = *z0;
        let mut residual = f64::INFINITY;
        let mut iterations = 0;
        for it in 0..=max_iter {
            iterations = it;
            let s = s_from(q, &z);
            let f = self.residual(&s);
            // amax skips NaN, so an iterate that blew up must be caught here.
            if !f.iter().chain(z.iter()).all(|x| x.is_finite()) {
                residual = f64::NAN;
                break;
            }
            residual = f.amax();
            if residual <= tol {
                return Ok(NewtonSolve { z: z.map(wrap_angle), iterations: it, residual });
            }
            if it == max_iter {
                break;
            }
            let phi_z: Matrix4 = self.phi_s(&s).fixed_view::<4, 4>(0, 3).into_owned();
            match phi_z.lu().solve(&f) {
                Some(dz) => z -= dz,
                None => break,
            }
        }
        Err(Error::NotConverged { iterations, residual })
    }
}

/// Upper bound on [`Arm::closure_newton`]'s `max_iter`.
pub const MAX_NEWTON_ITERATIONS: usize = 1000;

/// Result of [`Arm::closure_newton`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonSolve {
    /// z = (θ2, θ3, θ5, θ6), rad, wrapped into (−π, π].
    pub z: Vector4,
    /// Newton iterations taken.
    pub iterations: usize,
    /// |f(s)|∞ at the end, m.
    pub residual: f64,
}

/// Wraps an angle into (−π, π].
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    let (s, c) = a.sin_cos();
    s.atan2(c)
}

/// a − b for two angles in (−π, π], wrapped into (−π, π] without a
/// transcendental call.
#[inline]
fn wrap_difference(a: f64, b: f64) -> f64 {
    use core::f64::consts::PI;
    let d = a - b;
    if d > PI {
        d - 2.0 * PI
    } else if d <= -PI {
        d + 2.0 * PI
    } else {
        d
    }
}
