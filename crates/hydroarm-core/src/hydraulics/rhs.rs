//! The valve-driven model (docs/model.md §10): its state and right-hand
//! side.
//!
//! State y, packed: q (n), q̇ (n), p_A (K), p_B (K), the supply pressure p_S
//! (constant-flow pump only), then nine energy integrals (J): pump, valve
//! and relief throttling, energy carried to tank at tank pressure, oil
//! compression ∫Σ p V ṗ/β(p), leakage, piston work ∫Σ(p_A A_A − p_B A_B)ḋ,
//! friction ∫Σ F_f ḋ, end stops ∫Σ −F_stop ḋ, slew work ∫τ1 θ̇1.
//!
//! Per cylinder, with spool u (u⁺ = max(u, 0), u⁻ = max(−u, 0)):
//!
//! ```text
//! Q_PA = u⁺ K_v g(p_S − p_A),  Q_AT = u⁻ K_v g(p_A − p_T)
//! Q_PB = u⁻ K_v g(p_S − p_B),  Q_BT = u⁺ K_v g(p_B − p_T)
//! ṗ_A = β(p_A)/V_A (Q_PA − Q_AT − Q_rA − Q_L − A_A ḋ)
//! ṗ_B = β(p_B)/V_B (Q_PB − Q_BT − Q_rB + Q_L + A_B ḋ)
//! F   = p_A A_A − p_B A_B − F_f(ḋ) + F_stop(d, ḋ)   (drives the arm)
//! ```
//!
//! with Q_r the line relief flows and Q_L = C_L (p_A − p_B) the leakage.
//! The pump's power balances, identically at every instant, the throttling,
//! tank, compression, leakage and piston terms; the piston work balances
//! the arm's energy, friction, end stops and slew work.

use super::laws::{bulk_modulus, relief};
use crate::model::hydraulics::Hydraulics;
use crate::algorithms::state::State;
use crate::model::arm::Arm;
use crate::fixed::{Coords, FixedVec, MAX_COORDS, MAX_LINKS};
use crate::error::{Error, Result};
use nalgebra::SVector;

/// Number of energy integrals in the state.
pub const N_ENERGY: usize = 9;
/// Capacity of the valve-driven state.
pub const HCAP: usize = 2 * MAX_COORDS + 2 * MAX_LINKS + 1 + N_ENERGY;
/// The valve-driven state (packed; see the module docs).
pub type HState = SVector<f64, HCAP>;

/// Names of the energy integrals, in state order.
pub const ENERGY_NAMES: [&str; N_ENERGY] = ["pump", "throttling", "tank", "compression", "leakage", "piston", "friction", "end_stops", "slew"];

/// Where each part of the state sits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    /// n (coordinates) and K (cylinders).
    pub n: usize,
    /// K.
    pub k: usize,
    /// First index of p_A, p_B.
    pub pa: usize,
    /// First index of p_B.
    pub pb: usize,
    /// Index of p_S (constant-flow pump).
    pub ps: Option<usize>,
    /// First index of the energy integrals.
    pub e: usize,
    /// The state's length.
    pub len: usize,
}

impl Layout {
    pub(crate) fn of(arm: &Arm, h: &Hydraulics) -> Layout {
        let (n, k) = (arm.n(), arm.links());
        let pa = 2 * n;
        let pb = pa + k;
        let (ps, e) = if h.pump.is_some() { (Some(pb + k), pb + k + 1) } else { (None, pb + k) };
        Layout { n, k, pa, pb, ps, e, len: e + N_ENERGY }
    }
}

/// What drives the valve-driven model at one instant: each cylinder's spool
/// position u ∈ [−1, 1] (clamped) and the slew torque (N·m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Spool positions, link order.
    pub spool: FixedVec<MAX_LINKS>,
    /// Slew torque, N·m (ignored for a fixed base).
    pub slew_torque: f64,
}

impl Command {
    /// All spools centred, no slew torque.
    pub fn closed(k: usize) -> Command {
        Command { spool: FixedVec::zeros(k), slew_torque: 0.0 }
    }
}

/// Everything the right-hand side computes at one instant, per cylinder:
/// flows (m³/s), forces (N), power (W).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aux {
    /// Net valve flow into the cap side Q_PA − Q_AT.
    pub q_a: [f64; MAX_LINKS],
    /// Net valve flow into the rod side Q_PB − Q_BT.
    pub q_b: [f64; MAX_LINKS],
    /// Relief flows of the A and B lines.
    pub q_relief_a: [f64; MAX_LINKS],
    /// Relief flow of the B line.
    pub q_relief_b: [f64; MAX_LINKS],
    /// Make-up (anti-cavitation) flows from tank into the A and B lines.
    pub q_makeup_a: [f64; MAX_LINKS],
    /// Make-up flow into the B line.
    pub q_makeup_b: [f64; MAX_LINKS],
    /// The pressure force p_A A_A − p_B A_B.
    pub force: [f64; MAX_LINKS],
    /// Friction (same sign as ḋ).
    pub friction: [f64; MAX_LINKS],
    /// End-stop force (+ extends).
    pub end_stop: [f64; MAX_LINKS],
    /// Hydraulic power at the piston (p_A A_A − p_B A_B) ḋ.
    pub power: [f64; MAX_LINKS],
    /// The pump's flow and pressure.
    pub pump_flow: f64,
    /// The supply pressure.
    pub p_supply: f64,
    /// The spools as applied (clamped).
    pub spool: [f64; MAX_LINKS],
}

impl Arm {
    /// The compiled hydraulics, or the error for an arm without.
    pub(crate) fn hyd(&self) -> Result<&Hydraulics> {
        self.hydraulics.as_ref().ok_or(Error::InvalidOption {
            name: "hydraulics",
            value: f64::NAN,
            requirement: "this arm has no hydraulic data: add a [hydraulics] circuit and each cylinder's hydraulics to its description",
        })
    }

    /// The state layout of the valve-driven model (errors for an arm
    /// without hydraulic data).
    pub fn hydraulic_layout(&self) -> Result<Layout> {
        Ok(Layout::of(self, self.hyd()?))
    }

    /// A valve-driven state from (q, q̇), the chamber pressures (Pa) and,
    /// for a constant-flow pump, the supply pressure (else ignored); the
    /// energy integrals start at zero.
    pub fn hydraulic_state(&self, q: &[f64], qd: &[f64], p_a: &[f64], p_b: &[f64], p_s: Option<f64>) -> Result<HState> {
        let h = self.hyd()?;
        let l = Layout::of(self, h);
        crate::error::check_input("q", q, l.n)?;
        crate::error::check_input("qd", qd, l.n)?;
        crate::error::check_input("p_a", p_a, l.k)?;
        crate::error::check_input("p_b", p_b, l.k)?;
        let mut y = HState::zeros();
        for i in 0..l.n {
            y[i] = q[i];
            y[l.n + i] = qd[i];
        }
        for i in 0..l.k {
            y[l.pa + i] = p_a[i];
            y[l.pb + i] = p_b[i];
        }
        if let Some(i) = l.ps {
            let v = p_s.unwrap_or(h.p_supply);
            crate::error::check_finite("p_s", &[v])?;
            y[i] = v;
        }
        Ok(y)
    }

    /// The valve-driven right-hand side dy/dt at (t, y) under `cmd` (module
    /// docs), with the instant's flows and forces. `end_stops`: whether the
    /// end-stop cushions act.
    ///
    /// Errors: a pressure ≤ 0 or a chamber volume ≤ 0 (the model cannot
    /// take the state; in a simulation such a trial step only shrinks), a
    /// non-finite command, and what [`Arm::forward_dynamics`] refuses.
    pub fn hydraulic_rhs(&self, y: &HState, cmd: &Command, end_stops: bool) -> Result<(HState, Aux)> {
        let (mut dy, aux, tau, l) = self.hydraulic_flows(y, cmd, end_stops)?;
        let n = l.n;
        let qdd = self.forward_dynamics(&y.as_slice()[..n], &y.as_slice()[n..2 * n], &tau)?;
        finish(&mut dy, y, &qdd, &l)?;
        Ok((dy, aux))
    }

    /// [`Arm::hydraulic_rhs`] at a [`State`] the caller holds at y's (q, q̇):
    /// the arm's forward dynamics solve with the state's M̄ and bias, no
    /// pass (e.g. several spool commands at one instant, or the energy and
    /// the derivative of one output sample). The same result to the bit.
    ///
    /// Errors: as [`Arm::hydraulic_rhs`]; a `state` not at y's (q, q̇)
    /// exactly is an [`Error::InvalidOption`] named `state`.
    pub fn hydraulic_rhs_at(&self, state: &State, y: &HState, cmd: &Command, end_stops: bool) -> Result<(HState, Aux)> {
        let (mut dy, aux, tau, l) = self.hydraulic_flows(y, cmd, end_stops)?;
        let n = l.n;
        if state.q().as_slice() != &y.as_slice()[..n] || state.qd().as_slice() != &y.as_slice()[n..2 * n] {
            return Err(Error::InvalidOption { name: "state", value: f64::NAN, requirement: "the state must be at the (q, q̇) of y (Arm::state(q, q̇) with y's first 2n entries)" });
        }
        let qdd = state.forward_dynamics(&tau)?;
        finish(&mut dy, y, &qdd, &l)?;
        Ok((dy, aux))
    }

    /// The hydraulic half of the right-hand side at (y, cmd): dy/dt of the
    /// pressures and the energy integrals, the instant's flows, and the
    /// actuator forces τq that drive the arm (module docs).
    #[inline(always)]
    fn hydraulic_flows(&self, y: &HState, cmd: &Command, end_stops: bool) -> Result<(HState, Aux, Coords, Layout)> {
        let h = self.hyd()?;
        let l = Layout::of(self, h);
        let (n, k) = (l.n, l.k);
        let q = Coords::from_slice(&y.as_slice()[..n]).unwrap_or(Coords::zeros(0));
        let qd = Coords::from_slice(&y.as_slice()[n..2 * n]).unwrap_or(Coords::zeros(0));
        crate::error::check_finite("slew_torque", &[cmd.slew_torque])?;
        if cmd.spool.len() != k {
            return Err(Error::WrongLength { name: "spool", len: cmd.spool.len(), expected: k });
        }
        crate::error::check_finite("spool", &cmd.spool)?;
        let s = self.m.slew as usize;
        let p_s = l.ps.map(|i| y[i]).unwrap_or(h.p_supply);
        let p_t = h.p_tank;
        let beta = |p: f64| bulk_modulus(h.beta, h.p_cav, p);
        let mut dy = HState::zeros();
        let mut aux = Aux {
            q_a: [0.0; MAX_LINKS],
            q_b: [0.0; MAX_LINKS],
            q_relief_a: [0.0; MAX_LINKS],
            q_relief_b: [0.0; MAX_LINKS],
            q_makeup_a: [0.0; MAX_LINKS],
            q_makeup_b: [0.0; MAX_LINKS],
            force: [0.0; MAX_LINKS],
            friction: [0.0; MAX_LINKS],
            end_stop: [0.0; MAX_LINKS],
            power: [0.0; MAX_LINKS],
            pump_flow: 0.0,
            p_supply: p_s,
            spool: [0.0; MAX_LINKS],
        };
        let mut tau = Coords::zeros(n);
        if s == 1 {
            tau[0] = cmd.slew_torque;
        }
        let mut e = [0.0; N_ENERGY];
        let mut supply_out = 0.0;
        for i in 0..k {
            let c = &h.cyl[i];
            let (d, v) = (q[s + i], qd[s + i]);
            let (pa, pb) = (y[l.pa + i], y[l.pb + i]);
            if !(pa > 0.0 && pb > 0.0) {
                return Err(Error::NonFiniteResult { what: "chamber pressure (fell to zero: cavitation)" });
            }
            let (va, vb) = c.volumes(d);
            if !(va > 0.0 && vb > 0.0) {
                return Err(Error::NonFiniteResult { what: "chamber volume (the stroke ran past its end stop)" });
            }
            let u = cmd.spool[i].clamp(-1.0, 1.0);
            let (up, um) = (u.max(0.0), (-u).max(0.0));
            let q_pa = up * c.orifice(p_s - pa);
            let q_at = um * c.orifice_return(pa - p_t);
            let q_pb = um * c.orifice(p_s - pb);
            let q_bt = up * c.orifice_return(pb - p_t);
            let (qra, qrb) = c.relief_flows(pa, pb);
            let q_l = c.leakage * (pa - pb);
            let (ba, bb) = (c.effective_bulk_modulus(beta(pa), va), c.effective_bulk_modulus(beta(pb), vb));
            let (qma, qmb) = (c.makeup_flow(pa, p_t), c.makeup_flow(pb, p_t));
            let dpa = ba / va * (q_pa - q_at - qra - q_l - c.area_a * v + qma);
            let dpb = bb / vb * (q_pb - q_bt - qrb + q_l + c.area_b * v + qmb);
            dy[l.pa + i] = dpa;
            dy[l.pb + i] = dpb;
            let f_p = pa * c.area_a - pb * c.area_b;
            let f_f = c.friction(v);
            let f_s = if end_stops { c.end_stop(d, v) } else { 0.0 };
            tau[s + i] = f_p - f_f + f_s;
            supply_out += q_pa + q_pb;
            // Energy rates.
            e[1] += (p_s - pa) * q_pa + (pa - p_t) * q_at + (p_s - pb) * q_pb + (pb - p_t) * q_bt + (pa - p_t) * qra + (pb - p_t) * qrb;
            // Make-up oil comes from tank (its p_T back out of the tank's
            // share) through the check valve's drop p_T − p.
            e[1] += (p_t - pa) * qma + (p_t - pb) * qmb;
            e[2] += p_t * (q_at + q_bt + qra + qrb - qma - qmb);
            e[3] += if ba > 0.0 { pa * va / ba * dpa } else { 0.0 } + if bb > 0.0 { pb * vb / bb * dpb } else { 0.0 };
            e[4] += (pa - pb) * q_l;
            e[5] += f_p * v;
            e[6] += f_f * v;
            e[7] -= f_s * v;
            aux.q_a[i] = q_pa - q_at;
            aux.q_b[i] = q_pb - q_bt;
            aux.q_relief_a[i] = qra;
            aux.q_relief_b[i] = qrb;
            aux.q_makeup_a[i] = qma;
            aux.q_makeup_b[i] = qmb;
            aux.force[i] = f_p;
            aux.friction[i] = f_f;
            aux.end_stop[i] = f_s;
            aux.power[i] = f_p * v;
            aux.spool[i] = u;
        }
        match (h.pump, l.ps) {
            (Some((flow, vol, gain, band)), Some(ip)) => {
                let q_r = relief(p_s, h.p_supply, gain, band);
                let bs = beta(p_s);
                let dps = bs / vol * (flow - supply_out - q_r);
                dy[ip] = dps;
                e[0] = p_s * flow;
                e[1] += (p_s - p_t) * q_r;
                e[2] += p_t * q_r;
                e[3] += if bs > 0.0 { p_s * vol / bs * dps } else { 0.0 };
                aux.pump_flow = flow;
            }
            _ => {
                e[0] = p_s * supply_out;
                aux.pump_flow = supply_out;
            }
        }
        if s == 1 {
            e[8] = cmd.slew_torque * qd[0];
        }
        for (j, r) in e.iter().enumerate() {
            dy[l.e + j] = *r;
        }
        Ok((dy, aux, tau, l))
    }
}

/// Fills in dq/dt = q̇ (from y) and dq̇/dt = q̈ and checks the whole
/// derivative for finiteness.
#[inline(always)]
fn finish(dy: &mut HState, y: &HState, qdd: &Coords, l: &Layout) -> Result<()> {
    let n = l.n;
    for i in 0..n {
        dy[i] = y[n + i];
        dy[n + i] = qdd[i];
    }
    if dy.iter().any(|x| !x.is_finite()) {
        return Err(Error::NonFiniteResult { what: "valve-driven right-hand side" });
    }
    Ok(())
}
