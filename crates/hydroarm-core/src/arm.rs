//! The arm: validated parameters plus the constants derived from them.

use crate::error::{Loop, Result};
use crate::params::Params;

/// A hydraulic arm of the kind of MODEL.md: a slewing column, a boom and an
/// arm, the boom and the arm each driven by a cylinder that closes a loop.
///
/// Built from validated [`Params`]; cheap to clone, `Send + Sync`, immutable.
/// Every model function is a method of `Arm`.
///
/// ```
/// use hydroarm::{Arm, Vector3};
/// let arm = Arm::default(); // the paper's arm
/// let z = arm.closure(&Vector3::new(0.0, 0.1, 0.1)).unwrap().z;
/// assert!(z[0].abs() < 1e-12); // θ2 = 0 at d4 = 0.1
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Arm {
    pub(crate) p: Params,
    /// J_i = m_i len_i² / 12 for bodies 2..=7 (index = body number; 0 and 1
    /// unused: the column has no kinetic energy, MODEL.md §4).
    pub(crate) inertia: [f64; 8],
}

impl Default for Arm {
    /// The paper's arm.
    fn default() -> Self {
        Arm::new(Params::default()).expect("the paper's parameters are valid")
    }
}

impl Arm {
    /// Validates `params` ([`Params::validate`]) and builds the arm.
    pub fn new(params: Params) -> Result<Self> {
        params.validate()?;
        let p = &params;
        let rod = |m: f64, len: f64| m * len * len / 12.0;
        let inertia = [
            0.0,
            0.0,
            rod(p.m2, p.l2),
            rod(p.m3, p.l3),
            rod(p.m4, p.l4),
            rod(p.m5, p.l5),
            rod(p.m6, p.l6),
            rod(p.m7, p.l7),
        ];
        Ok(Arm { p: params, inertia })
    }

    /// The paper's arm (same as [`Default`]).
    pub fn paper() -> Self {
        Self::default()
    }

    /// The parameters the arm was built from.
    #[inline]
    pub fn params(&self) -> &Params {
        &self.p
    }

    /// Rod moment of inertia J_i = m_i len_i²/12 of body `i` (2..=7) about an
    /// axis through its centre perpendicular to it, kg·m² (MODEL.md §4);
    /// 0 for any other index.
    pub fn rod_inertia(&self, i: usize) -> f64 {
        self.inertia.get(i).copied().unwrap_or(0.0)
    }

    /// The stroke interval [min, max] (m) over which loop `lp` can close at
    /// all: |l11 − l22| ≤ l3 + d4 ≤ l11 + l22, |l51 − l21| ≤ l6 + d7 ≤ l51 + l21
    /// (MODEL.md §3). At both ends the loop is at a dead point.
    pub fn assembly_domain(&self, lp: Loop) -> (f64, f64) {
        let p = &self.p;
        match lp {
            Loop::One => ((p.l11 - p.l22).abs() - p.l3, p.l11 + p.l22 - p.l3),
            Loop::Two => ((p.l51 - p.l21).abs() - p.l6, p.l51 + p.l21 - p.l6),
        }
    }
}
