//! Digging forces (docs/model.md §11.4; ISO 6015): the force the tool point
//! applies when one cylinder pushes (or pulls) at its relief pressure, the
//! others locked, and what limits it — the other cylinders holding the
//! reaction, tipping about a carrier line, slipping on the ground.

#[cfg(not(feature = "std"))]
use crate::prelude::Float;
use crate::charts::limits::{force_moment, hydraulic_data, hydraulic_max, tipping_max, weight_moment};
use crate::error::{Error, Result};
use crate::fixed::{AsCoords, MAX_LINKS};
use crate::model::arm::Arm;
use crate::Vector3;

/// What limits a digging force.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DigLimit {
    /// The digging cylinder's relief pressure (ISO 6015's calculated
    /// force).
    Hydraulic,
    /// Another cylinder (0-based) reaches its relief pressure holding the
    /// reaction.
    Holding(usize),
    /// The machine tips about this carrier line (an index into
    /// [`Arm::tipping_line_names`]).
    Tipping(usize),
    /// The carrier slips on the ground.
    Slipping,
}

/// The digging force of one cylinder at one pose (docs/model.md §11.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiggingForce {
    /// ISO 6015's calculated digging force f_H (N): the cylinder's force at
    /// its relief pressure over the tool point's speed per unit stroke rate,
    /// |∂E/∂d_k| (the other strokes and the slew locked), weights not
    /// counted — by virtual work, f_H |∂E/∂d_k| = F_relief.
    pub hydraulic: f64,
    /// The force the machine can apply there (N): the least of f_H and the
    /// largest force at which the other cylinders still hold (weights
    /// counted), the machine does not tip and does not slip.
    pub force: f64,
    /// Which limit sets `force`.
    pub limit: DigLimit,
    /// The unit direction (world) of the force the tool applies to the
    /// ground: along the tool point's motion when the cylinder extends
    /// (direction +1) or retracts (−1).
    pub direction: Vector3,
    /// The tool point (m, world).
    pub tool: Vector3,
}

impl Arm {
    /// The digging force of cylinder `k` (0-based) at the pose q
    /// (docs/model.md §11.4), pushing at its relief pressure (`direction`
    /// +1: extending, the cap side A at p_rel and the rod side at the back
    /// pressure; −1: retracting, the rod side B at p_rel). Holding still
    /// against the ground's reaction −f e at the tool point, the forces
    /// are τ = Ḡ(q) + f Jᵀe, affine in f.
    ///
    /// Errors: as [`Arm::ee_jacobian`]; [`Error::InvalidOption`] for k ≥ K,
    /// a direction other than ±1, an arm without hydraulic data, or a pose
    /// where the cylinder does not move the tool point.
    pub fn digging_force(&self, q: &(impl AsCoords + ?Sized), k: usize, direction: i32) -> Result<DiggingForce> {
        let h = hydraulic_data(self, "a digging force needs the cylinders' relief pressures and areas: add a [hydraulics] circuit and each cylinder's hydraulics to the description")?;
        let q = q.coords();
        let kk = self.m.k;
        if k >= kk {
            return Err(Error::InvalidOption { name: "cylinder", value: k as f64, requirement: "must be the index of one of the arm's cylinders (0 to K-1)" });
        }
        if direction != 1 && direction != -1 {
            return Err(Error::InvalidOption { name: "direction", value: direction as f64, requirement: "must be +1 (the cylinder extends) or -1 (it retracts)" });
        }
        let w = self.holding(self.strokes("q", q)?)?;
        let (c1, s1) = self.slew_cs(q);
        let tool = self.world(&w.tool, c1, s1);
        // ∂E/∂d_i, world.
        let mut jd = [Vector3::zeros(); MAX_LINKS];
        for i in 0..kk {
            jd[i] = self.world(&w.tool_d[i], c1, s1);
        }
        let u = jd[k];
        let speed = u.norm();
        if !(speed > 1e-12) {
            return Err(Error::InvalidOption { name: "q", value: speed, requirement: "the digging cylinder must move the tool point at this pose (|dE/dd| = 0 here)" });
        }
        let e = u * (direction as f64 / speed);
        let c = &h.cyl[k];
        let relief = if direction > 0 { c.relief * c.area_a - h.p_back * c.area_b } else { c.relief * c.area_b - h.p_back * c.area_a };
        let hydraulic = relief / speed;
        let mut best = (hydraulic, DigLimit::Hydraulic);
        // The other cylinders: F_i(f) = Ḡ_i + f (Jᵀe)_i.
        let mut f0 = [0.0; MAX_LINKS];
        let mut f1 = [0.0; MAX_LINKS];
        for i in 0..kk {
            f0[i] = w.gravity[i];
            f1[i] = jd[i].dot(&e);
        }
        let (fh, by) = hydraulic_max(h, &f0[..kk], &f1[..kk], Some(k));
        if let Some((i, _)) = by
            && fh < best.0
        {
            best = (fh, DigLimit::Holding(i));
        }
        if let Some(cr) = &self.carrier {
            let up = self.world(&w.com, c1, s1);
            let cc = Vector3::new(cr.com[0], cr.com[1], cr.com[2]);
            let g = self.m.g;
            // The ground pushes on the tool with −f e.
            let (ft, line) = tipping_max(cr, |l| (weight_moment(l, g, w.mass, &up) + weight_moment(l, g, cr.mass, &cc), force_moment(l, &(-e), &tool)));
            if let Some(i) = line
                && ft < best.0
            {
                best = (ft, DigLimit::Tipping(i));
            }
            if let Some(mu) = cr.mu {
                // Slips where f |e_h| > μ N, the normal load N = W + f e_z.
                let weight = g * (w.mass + cr.mass);
                let denom = (e[0] * e[0] + e[1] * e[1]).sqrt() - mu * e[2];
                if denom > 0.0 {
                    let fs = mu * weight / denom;
                    if fs < best.0 {
                        best = (fs, DigLimit::Slipping);
                    }
                }
            }
        }
        let out = DiggingForce { hydraulic, force: best.0.max(0.0), limit: best.1, direction: e, tool };
        if !(out.hydraulic.is_finite() && out.force.is_finite()) {
            return Err(Error::NonFiniteResult { what: "digging force" });
        }
        Ok(out)
    }
}
