//! Hydraulic inverse dynamics (docs/model.md §10): for a motion
//! (q, q̇, q̈), each cylinder's force (rigid-body force + friction), the
//! chamber pressures that give it, the flows, the hydraulic power, and what
//! the pump must deliver. Allocation-free, no panic.
//!
//! The circuit assumption is *meter-in*: the valve meters the oil into the
//! loaded chamber, the other chamber returns freely at the back pressure
//! p_r (the tank's, unless the circuit says otherwise). With the force
//! F = p_A A_A − p_B A_B the pressures must give:
//!
//! ```text
//! F ≥ 0:  p_B = p_r,  p_A = (F + p_r A_B) / A_A
//! F < 0:  p_A = p_r,  p_B = (p_r A_A − F) / A_B
//! ```
//!
//! The flows are Q_A = A_A ḋ into the cap side and Q_B = A_B ḋ out of the
//! rod side; the cylinder's hydraulic power is p_A Q_A − p_B Q_B = F ḋ. The
//! pump feeds each moving cylinder's inflow chamber (A when extending, B
//! when retracting): its flow is their sum, its pressure the highest of
//! their pressures (one pump, no valve drops).

use crate::model::arm::Arm;
use crate::fixed::{AsCoords, MAX_LINKS};
use crate::error::{check_result, Error, Result};

/// The hydraulic side of a motion: per cylinder (link order) and for the
/// pump. Pressures in Pa (absolute), flows in m³/s, forces in N, powers in W.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HydraulicForces {
    k: usize,
    /// The slew torque, N·m (0 for a fixed base).
    pub slew_torque: f64,
    rigid: [f64; MAX_LINKS],
    friction: [f64; MAX_LINKS],
    force: [f64; MAX_LINKS],
    p_a: [f64; MAX_LINKS],
    p_b: [f64; MAX_LINKS],
    q_a: [f64; MAX_LINKS],
    q_b: [f64; MAX_LINKS],
    power: [f64; MAX_LINKS],
    /// Σ of the cylinders' hydraulic power, W.
    pub total_power: f64,
    /// The pump's flow, m³/s.
    pub pump_flow: f64,
    /// The pump's pressure, Pa (the tank pressure when nothing moves).
    pub pump_pressure: f64,
    /// pump_pressure × pump_flow, W.
    pub pump_power: f64,
    /// The first cylinder (0-based) whose loaded chamber needs more than
    /// its relief pressure, and that pressure (Pa): the motion is not
    /// possible as asked.
    pub over_relief: Option<(usize, f64)>,
}

impl HydraulicForces {
    /// Number of cylinders.
    pub fn len(&self) -> usize {
        self.k
    }
    /// Whether there is no cylinder (never).
    pub fn is_empty(&self) -> bool {
        self.k == 0
    }
    /// Rigid-body force of each cylinder (inverse dynamics), N.
    pub fn rigid(&self) -> &[f64] {
        &self.rigid[..self.k]
    }
    /// Friction force of each cylinder (same sign as ḋ), N.
    pub fn friction(&self) -> &[f64] {
        &self.friction[..self.k]
    }
    /// The force the pressures must give: rigid + friction, N.
    pub fn force(&self) -> &[f64] {
        &self.force[..self.k]
    }
    /// Cap-side pressure p_A, Pa.
    pub fn p_a(&self) -> &[f64] {
        &self.p_a[..self.k]
    }
    /// Rod-side pressure p_B, Pa.
    pub fn p_b(&self) -> &[f64] {
        &self.p_b[..self.k]
    }
    /// Flow into the cap side Q_A = A_A ḋ, m³/s.
    pub fn q_a(&self) -> &[f64] {
        &self.q_a[..self.k]
    }
    /// Flow out of the rod side Q_B = A_B ḋ, m³/s.
    pub fn q_b(&self) -> &[f64] {
        &self.q_b[..self.k]
    }
    /// Hydraulic power p_A Q_A − p_B Q_B, W.
    pub fn power(&self) -> &[f64] {
        &self.power[..self.k]
    }
}

impl Arm {
    /// Hydraulic inverse dynamics of the motion (q, q̇, q̈) (module docs):
    /// inverse dynamics gives the rigid-body forces, friction is added, and
    /// the meter-in circuit turns each force into chamber pressures.
    ///
    /// Errors: as [`Arm::inverse_dynamics`], and [`Error::InvalidOption`]
    /// named `"hydraulics"` for an arm without hydraulic data. A pressure
    /// above a cylinder's relief is not an error: it is flagged in
    /// [`HydraulicForces::over_relief`] (with the cylinder and the
    /// pressure).
    pub fn hydraulic_inverse_dynamics(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized), qdd: &(impl AsCoords + ?Sized)) -> Result<HydraulicForces> {
        let h = self.hydraulics.as_ref().ok_or(Error::InvalidOption {
            name: "hydraulics",
            value: f64::NAN,
            requirement: "this arm has no hydraulic data: add a [hydraulics] circuit and each cylinder's hydraulics to its description",
        })?;
        let tau = self.inverse_dynamics(q, qd, qdd)?;
        let qd = qd.coords();
        let s = self.m.slew as usize;
        let k = self.m.k;
        let p_r = h.p_back;
        let mut out = HydraulicForces {
            k,
            slew_torque: if s == 1 { tau[0] } else { 0.0 },
            rigid: [0.0; MAX_LINKS],
            friction: [0.0; MAX_LINKS],
            force: [0.0; MAX_LINKS],
            p_a: [0.0; MAX_LINKS],
            p_b: [0.0; MAX_LINKS],
            q_a: [0.0; MAX_LINKS],
            q_b: [0.0; MAX_LINKS],
            power: [0.0; MAX_LINKS],
            total_power: 0.0,
            pump_flow: 0.0,
            pump_pressure: h.p_tank,
            pump_power: 0.0,
            over_relief: None,
        };
        for i in 0..k {
            let c = &h.cyl[i];
            let v = qd[s + i];
            let rigid = tau[s + i];
            let fric = c.friction(v);
            let f = rigid + fric;
            let (pa, pb) = if f >= 0.0 { ((f + p_r * c.area_b) / c.area_a, p_r) } else { (p_r, (p_r * c.area_a - f) / c.area_b) };
            let (qa, qb) = (c.area_a * v, c.area_b * v);
            out.rigid[i] = rigid;
            out.friction[i] = fric;
            out.force[i] = f;
            out.p_a[i] = pa;
            out.p_b[i] = pb;
            out.q_a[i] = qa;
            out.q_b[i] = qb;
            out.power[i] = pa * qa - pb * qb;
            out.total_power += out.power[i];
            let loaded = pa.max(pb);
            if loaded > c.relief && out.over_relief.is_none() {
                out.over_relief = Some((i, loaded));
            }
            // The inflow chamber and its pressure.
            let (inflow, p_in) = if v > 0.0 { (qa, pa) } else if v < 0.0 { (-qb, pb) } else { (0.0, h.p_tank) };
            if inflow > 0.0 {
                out.pump_flow += inflow;
                out.pump_pressure = out.pump_pressure.max(p_in);
            }
        }
        out.pump_power = out.pump_pressure * out.pump_flow;
        check_result("hydraulic inverse dynamics", &out.p_a[..k])?;
        check_result("hydraulic inverse dynamics", &out.p_b[..k])?;
        check_result("hydraulic inverse dynamics", &[out.total_power, out.pump_power])?;
        Ok(out)
    }
}
