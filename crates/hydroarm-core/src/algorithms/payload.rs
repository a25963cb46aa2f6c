//! The payload's share of the dynamics (docs/model.md §4.4, §5): inverse
//! dynamics is affine in the payload's mass m_p (a point mass at the tool
//! point E, its inertia about E held fixed), with the slope
//! ∂τ/∂m_p = Jᵀ (Ë + g ẑ) — d'Alembert's force of a unit point mass at E
//! pulled back through the tool's Jacobian J = ∂E/∂q (world). For robust
//! control and identification of an unknown load.

use crate::model::arm::Arm;
use crate::fixed::{AsCoords, Coords};
use crate::error::{check_result, Result};

impl Arm {
    /// ∂τ/∂m_p at (q, q̇, q̈): the generalized forces (N·m per kg for the
    /// slew, N per kg for each cylinder) that one more kilogram of payload
    /// at the tool point needs, Jᵀ (Ë + g ẑ) with Ë = J q̈ + J̇ q̇ the tool
    /// point's acceleration (world). τ(m_p + Δm) = τ(m_p) + Δm ∂τ/∂m_p
    /// exactly. Errors as [`Arm::inverse_dynamics`].
    pub fn payload_derivative(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized), qdd: &(impl AsCoords + ?Sized)) -> Result<Coords> {
        let j = self.ee_jacobian(q)?;
        let mut a = self.ee_acceleration(q, qd, qdd)?;
        a[2] += self.m.g;
        let n = self.m.n();
        let mut out = Coords::zeros(n);
        for i in 0..n {
            out[i] = j[(0, i)] * a[0] + j[(1, i)] * a[1] + j[(2, i)] * a[2];
        }
        check_result("payload derivative", &out)?;
        Ok(out)
    }
}
