//! The mass distribution of a pose (docs/model.md §11.2): the mass and the
//! centre of mass of everything that turns with the slew — the base (upper
//! carriage), every link, cylinder part, rocker and coupler, and the
//! payload — and, in the same pass, the holding forces at rest, for the
//! limits of load charts and digging forces.

use crate::model::arm::Arm;
use crate::algorithms::closure::with_links;
use crate::fixed::{AsCoords, MAX_LINKS};
use crate::error::{check_result, Result};
use crate::model::MassProps;
use crate::planar::V2;
use crate::pass::kane::{sweep, Frame, Part, Visit};
use crate::Vector3;

/// The mass and centre of mass of the arm's moving structure at a pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CenterOfMass {
    /// Total mass m (kg): the base, every body of the chain, the payload.
    pub mass: f64,
    /// Its centre c (m), world frame (docs/model.md §1.1): c = Σ mᵢ cᵢ / m
    /// (the origin where m = 0).
    pub com: Vector3,
}

/// Σ m, Σ m (ρ, h) over the bodies of a pass and, with K partials,
/// Σ m ∂h/∂d_i: the potential's gradient over g.
pub(crate) struct Weights<const K: usize> {
    pub m: f64,
    pub s: V2,
    pub dh: [f64; K],
}

impl<const K: usize> Visit<K> for Weights<K> {
    const BODIES: bool = true;
    const STATES: bool = false;
    #[inline(always)]
    fn body(&mut self, _k: usize, _part: Part, f: &Frame<K>, mp: &MassProps) {
        let c = f.point(&mp.com);
        self.m += mp.m;
        self.s += c.x * mp.m;
        for i in 0..K {
            self.dh[i] += mp.m * c.d[i][1];
        }
    }
}

/// What one pass at a pose gives the holding limits (docs/model.md §11.3):
/// the moving structure's mass and centre (plane), the holding forces at
/// rest Ḡ_i = g Σ m ∂h/∂d_i (N), the tool point (plane) and its partials
/// ∂E/∂d_i, the tool pitch.
pub(crate) struct Holding {
    pub mass: f64,
    pub com: V2,
    pub gravity: [f64; MAX_LINKS],
    pub tool: V2,
    pub tool_d: [V2; MAX_LINKS],
    pub pitch: f64,
}

impl Arm {
    /// The weights pass at the strokes d: one sweep with K partials and
    /// the bodies.
    pub(crate) fn holding(&self, d: &[f64]) -> Result<Holding> {
        let b = &self.m.base_body;
        let mut out = Holding { mass: 0.0, com: V2::zeros(), gravity: [0.0; MAX_LINKS], tool: V2::zeros(), tool_d: [V2::zeros(); MAX_LINKS], pitch: 0.0 };
        with_links!(self.m.k, K => {
            let mut w = Weights::<K> { m: b.m, s: (self.m.base_origin + b.com) * b.m, dh: [0.0; K] };
            let zero = [0.0; K];
            let sw = sweep::<K, K, true, _, _>(&self.m, d, &zero, &zero, &mut w)?;
            let f = &sw.links[K - 1];
            let t = f.point(&self.m.tool);
            for i in 0..K {
                out.gravity[i] = self.m.g * w.dh[i];
                out.tool_d[i] = t.d[i];
            }
            out.mass = w.m;
            out.com = if w.m > 0.0 { w.s / w.m } else { V2::zeros() };
            out.tool = t.x;
            out.pitch = f.rot.angle();
        });
        check_result("holding forces", &out.gravity[..self.m.k])?;
        check_result("centre of mass", &[out.mass, out.com[0], out.com[1], out.tool[0], out.tool[1]])?;
        Ok(out)
    }

    /// The mass and centre of mass of everything that turns with the slew
    /// at q (docs/model.md §11.2; the carrier is not included). For a
    /// slewing arm the plane's centre (ρ_c, h_c) sits in the world at
    /// (ρ_c cos θ1, ρ_c sin θ1, h_c). The potential energy at q is
    /// m g c_z. Errors as [`Arm::closure`].
    pub fn center_of_mass(&self, q: &(impl AsCoords + ?Sized)) -> Result<CenterOfMass> {
        let q = q.coords();
        let d = self.strokes("q", q)?;
        let b = &self.m.base_body;
        let mut w = Weights::<0> { m: b.m, s: (self.m.base_origin + b.com) * b.m, dh: [] };
        let zero = [0.0; MAX_LINKS];
        sweep::<0, MAX_LINKS, false, _, _>(&self.m, d, &zero[..d.len()], &zero[..d.len()], &mut w)?;
        let c = if w.m > 0.0 { w.s / w.m } else { V2::zeros() };
        let (c1, s1) = self.slew_cs(q);
        let com = self.world(&c, c1, s1);
        check_result("centre of mass", &[w.m, com[0], com[1], com[2]])?;
        Ok(CenterOfMass { mass: w.m, com })
    }
}
