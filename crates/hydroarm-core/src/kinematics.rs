//! Forward kinematics (MODEL.md §2, paper eq. (1)): the named points, the
//! end-effector pose, its velocity Ė, the Jacobian ∂E/∂q and its rate.

use crate::arm::Arm;
use crate::closure::Closure;
use crate::error::{check_finite, check_result, Result};
use crate::{Matrix3, Matrix4, Vector2, Vector3};

/// Unit vector u(φ) = (cos φ, sin φ) in the arm plane's (ρ, h) axes.
#[inline]
pub(crate) fn u(c: f64, s: f64) -> Vector2 {
    Vector2::new(c, s)
}

/// The named points of MODEL.md §2 in world coordinates (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Points {
    /// Lower pivot of cylinder 1, on the column.
    pub a: Vector3,
    /// Joint 2, boom pivot on the column top.
    pub b: Vector3,
    /// Upper pivot of cylinder 1, on the boom.
    pub c: Vector3,
    /// Joint 5, arm pivot at the boom tip.
    pub f: Vector3,
    /// Upper pivot of cylinder 2, on the arm.
    pub g: Vector3,
    /// Lower pivot of cylinder 2, on the boom.
    pub h: Vector3,
    /// End effector, tip of the arm.
    pub e: Vector3,
}

impl Points {
    /// The points as `(name, position)` pairs, in the order A, B, C, F, G, H, E.
    pub fn named(&self) -> [(&'static str, Vector3); 7] {
        [("A", self.a), ("B", self.b), ("C", self.c), ("F", self.f), ("G", self.g), ("H", self.h), ("E", self.e)]
    }
}

/// Maps an arm-plane point (ρ, h) to the world at slew angle θ1 (cos, sin).
#[inline]
pub(crate) fn to_world(p: Vector2, c1: f64, s1: f64) -> Vector3 {
    Vector3::new(p[0] * c1, p[0] * s1, p[1])
}

impl Arm {
    /// The named points A, B, C, F, G, H, E at a closed configuration.
    pub fn points_at(&self, cl: &Closure) -> Points {
        let p = &self.p;
        let (s1, c1) = cl.q[0].sin_cos();
        let t1 = &cl.tri[0];
        let t2 = &cl.tri[1];
        let u2 = u(t1.ca, t1.sa);
        // θ2 + θ5 from the cached sines and cosines.
        let u25 = u(t1.ca * t2.ca - t1.sa * t2.sa, t1.sa * t2.ca + t1.ca * t2.sa);
        let b = Vector2::new(0.0, p.l1);
        let a = Vector2::new(0.0, p.l10);
        let c = b + u2 * p.l22;
        let h = b + u2 * p.l23;
        let f = b + u2 * p.l2;
        let g = f + u25 * p.l51;
        let e = f + u25 * p.l5;
        let w = |x| to_world(x, c1, s1);
        Points { a: w(a), b: w(b), c: w(c), f: w(f), g: w(g), h: w(h), e: w(e) }
    }

    /// The named points at q = (θ1, d4, d7).
    pub fn points(&self, q: &Vector3) -> Result<Points> {
        Ok(self.points_at(&self.closure(q)?))
    }

    /// End-effector position E (m) at q: ρE = l2 cos θ2 + l5 cos(θ2+θ5),
    /// hE = l1 + l2 sin θ2 + l5 sin(θ2+θ5) (MODEL.md §2).
    pub fn ee_position(&self, q: &Vector3) -> Result<Vector3> {
        // Only sines and cosines are needed: no atan2.
        let [t1, t2] = self.triangles(q, self.p.loop1_mode, self.p.loop2_mode)?;
        let p = &self.p;
        let (s1, c1) = q[0].sin_cos();
        let (c25, s25) = (t1.ca * t2.ca - t1.sa * t2.sa, t1.sa * t2.ca + t1.ca * t2.sa);
        let rho = p.l2 * t1.ca + p.l5 * c25;
        Ok(Vector3::new(rho * c1, rho * s1, p.l1 + p.l2 * t1.sa + p.l5 * s25))
    }

    /// End-effector pose H0E (4×4 homogeneous, paper eq. (1)): rotation
    /// columns x_E, y_E, z_E of MODEL.md §2 and translation E.
    pub fn pose(&self, q: &Vector3) -> Result<Matrix4> {
        let cl = self.closure(q)?;
        let e = self.points_at(&cl).e;
        let (s1, c1) = q[0].sin_cos();
        let (s25, c25) = (cl.z[0] + cl.z[2]).sin_cos();
        Ok(Matrix4::new(
            c1 * c25, -c1 * s25, s1, e[0],
            s1 * c25, -s1 * s25, -c1, e[1],
            s25, c25, 0.0, e[2],
            0.0, 0.0, 0.0, 1.0,
        ))
    }

    /// End-effector Jacobian J = ∂E/∂q (3×3; columns per θ1 rad, d4 m,
    /// d7 m) at a closed configuration. Errors at a dead point.
    pub fn ee_jacobian_at(&self, cl: &Closure) -> Result<Matrix3> {
        let (j, _) = self.ee_jacobian_parts(cl, None)?;
        Ok(j)
    }

    /// End-effector Jacobian J = ∂E/∂q at q. Errors at a dead point.
    pub fn ee_jacobian(&self, q: &Vector3) -> Result<Matrix3> {
        self.ee_jacobian_at(&self.closure(q)?)
    }

    /// End-effector velocity Ė = J q̇ (m/s).
    pub fn ee_velocity(&self, q: &Vector3, qd: &Vector3) -> Result<Vector3> {
        check_finite("qd", qd.as_slice())?;
        let ed = self.ee_jacobian(q)? * qd;
        check_result("end-effector velocity", ed.as_slice())?;
        Ok(ed)
    }

    /// The Jacobian's time derivative J̇ (3×3) along q̇, so that
    /// Ë = J q̈ + J̇ q̇. Errors at a dead point.
    pub fn ee_jacobian_dot(&self, q: &Vector3, qd: &Vector3) -> Result<Matrix3> {
        check_finite("qd", qd.as_slice())?;
        let cl = self.closure(q)?;
        let (_, jd) = self.ee_jacobian_parts(&cl, Some(qd))?;
        check_result("Jacobian rate", jd.as_slice())?;
        Ok(jd)
    }

    /// End-effector acceleration Ë = J q̈ + J̇ q̇ (m/s²).
    pub fn ee_acceleration(&self, q: &Vector3, qd: &Vector3, qdd: &Vector3) -> Result<Vector3> {
        check_finite("qd", qd.as_slice())?;
        check_finite("qdd", qdd.as_slice())?;
        let cl = self.closure(q)?;
        let (j, jd) = self.ee_jacobian_parts(&cl, Some(qd))?;
        let edd = j * qdd + jd * qd;
        check_result("end-effector acceleration", edd.as_slice())?;
        Ok(edd)
    }

    /// J and, given q̇, J̇. E = (ρE cos θ1, ρE sin θ1, hE) with ρE, hE
    /// functions of θ2(d4) and θ5(d7) only.
    fn ee_jacobian_parts(&self, cl: &Closure, qd: Option<&Vector3>) -> Result<(Matrix3, Matrix3)> {
        let dz = cl.dz_dq()?;
        let p = &self.p;
        let (s1, c1) = cl.q[0].sin_cos();
        let (t2, t5) = (cl.z[0], cl.z[2]);
        let (s2, c2) = t2.sin_cos();
        let (s25, c25) = (t2 + t5).sin_cos();
        let rho = p.l2 * c2 + p.l5 * c25;
        // ∂(ρE, hE)/∂(θ2, θ5)
        let r2 = -p.l2 * s2 - p.l5 * s25;
        let r5 = -p.l5 * s25;
        let h2 = p.l2 * c2 + p.l5 * c25;
        let h5 = p.l5 * c25;
        let (d2, d5) = (dz[(0, 1)], dz[(2, 2)]);
        // ∂(ρE, hE)/∂(d4, d7)
        let (rd4, rd7, hd4, hd7) = (r2 * d2, r5 * d5, h2 * d2, h5 * d5);
        let j = Matrix3::new(
            -rho * s1, c1 * rd4, c1 * rd7,
            rho * c1, s1 * rd4, s1 * rd7,
            0.0, hd4, hd7,
        );
        check_result("end-effector Jacobian", j.as_slice())?;
        let Some(qd) = qd else { return Ok((j, Matrix3::zeros())) };
        let (w1, v4, v7) = (qd[0], qd[1], qd[2]);
        let (dd2, _) = cl.tri[0].d2();
        let (dd5, _) = cl.tri[1].d2();
        let (w2, w5) = (d2 * v4, d5 * v7);
        let w25 = w2 + w5;
        // Rates of the partials above.
        let rho_dot = r2 * w2 + r5 * w5;
        let r2_dot = -p.l2 * c2 * w2 - p.l5 * c25 * w25;
        let r5_dot = -p.l5 * c25 * w25;
        let h2_dot = -p.l2 * s2 * w2 - p.l5 * s25 * w25;
        let h5_dot = -p.l5 * s25 * w25;
        let rd4_dot = r2_dot * d2 + r2 * dd2 * v4;
        let rd7_dot = r5_dot * d5 + r5 * dd5 * v7;
        let hd4_dot = h2_dot * d2 + h2 * dd2 * v4;
        let hd7_dot = h5_dot * d5 + h5 * dd5 * v7;
        let jd = Matrix3::new(
            -rho_dot * s1 - rho * c1 * w1, c1 * rd4_dot - s1 * w1 * rd4, c1 * rd7_dot - s1 * w1 * rd7,
            rho_dot * c1 - rho * s1 * w1, s1 * rd4_dot + c1 * w1 * rd4, s1 * rd7_dot + c1 * w1 * rd7,
            0.0, hd4_dot, hd7_dot,
        );
        Ok((j, jd))
    }
}
