//! The hydraulic functions (docs/model.md §10): hydraulic inverse dynamics
//! (the pressures and flows a motion needs), and the valve-driven model's
//! state layout, packing and right-hand side. Real-time: no heap, no lock.
//! Each needs an arm with hydraulic data (else `HYDROARM_INVALID_OPTION`).

use crate::arm::{handle, HydroarmArm};
use crate::status::{guard, HydroarmStatus};
use crate::{input, out_ptr, output, HYDROARM_MAX_LINKS};
use hydroarm::{Command, Error, FixedVec, HState};

/// The hydraulic side of a motion (hydraulic inverse dynamics), per
/// cylinder (link order; entries `cylinders` and beyond are 0) and for the
/// pump. Pressures in Pa (absolute), flows in m³/s, forces in N, powers in
/// W. Meter-in: the valve meters oil into the loaded chamber, the other
/// returns at the back pressure.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HydroarmHydraulicForces {
    /// K, the number of cylinders (entries of each array).
    pub cylinders: usize,
    /// The slew torque, N·m (0 for a fixed base).
    pub slew_torque: f64,
    /// Rigid-body force of each cylinder (inverse dynamics), N.
    pub rigid: [f64; HYDROARM_MAX_LINKS],
    /// Friction force of each cylinder (same sign as the stroke rate), N.
    pub friction: [f64; HYDROARM_MAX_LINKS],
    /// The force the pressures must give: rigid + friction, N.
    pub force: [f64; HYDROARM_MAX_LINKS],
    /// Cap-side pressure p_A, Pa.
    pub p_a: [f64; HYDROARM_MAX_LINKS],
    /// Rod-side pressure p_B, Pa.
    pub p_b: [f64; HYDROARM_MAX_LINKS],
    /// Flow into the cap side Q_A = A_A ḋ, m³/s.
    pub q_a: [f64; HYDROARM_MAX_LINKS],
    /// Flow out of the rod side Q_B = A_B ḋ, m³/s.
    pub q_b: [f64; HYDROARM_MAX_LINKS],
    /// Hydraulic power p_A Q_A − p_B Q_B, W.
    pub power: [f64; HYDROARM_MAX_LINKS],
    /// Sum of the cylinders' hydraulic power, W.
    pub total_power: f64,
    /// The pump's flow, m³/s.
    pub pump_flow: f64,
    /// The pump's pressure, Pa (the tank's when nothing moves).
    pub pump_pressure: f64,
    /// pump_pressure × pump_flow, W.
    pub pump_power: f64,
    /// The first cylinder (0-based) whose loaded chamber needs more than
    /// its relief pressure (the motion is not possible as asked), or −1.
    pub over_relief: i32,
    /// That chamber's pressure, Pa (NaN if `over_relief` is −1).
    pub over_relief_pressure: f64,
}

/// Hydraulic inverse dynamics of the motion (q, q̇, q̈) (n entries each):
/// inverse dynamics gives the rigid-body forces, friction is added, and
/// the meter-in circuit turns each force into chamber pressures and flows.
/// A pressure above a relief valve's is not an error: it is flagged in
/// `over_relief`. Errors as `hydroarm_inverse_dynamics`, and
/// `HYDROARM_INVALID_OPTION` for an arm without hydraulic data.
///
/// # Safety
///
/// `arm` is NULL or a live handle; every array NULL or of its stated
/// length; `out` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_hydraulic_inverse_dynamics(
    arm: *const HydroarmArm,
    q: *const f64,
    q_len: usize,
    qd: *const f64,
    qd_len: usize,
    qdd: *const f64,
    qdd_len: usize,
    out: *mut HydroarmHydraulicForces,
) -> HydroarmStatus {
    const F: &str = "hydroarm_hydraulic_inverse_dynamics";
    guard(F, || {
        // SAFETY (all blocks): the caller's contract on every pointer.
        let h = unsafe { handle(F, arm) }?;
        let (q, qd, qdd) = unsafe { (input(F, "q", q, q_len)?, input(F, "qd", qd, qd_len)?, input(F, "qdd", qdd, qdd_len)?) };
        let out = out_ptr(F, "out", out)?;
        let r = h.arm.hydraulic_inverse_dynamics(q, qd, qdd)?;
        let k = r.len();
        let arr = |v: &[f64]| {
            let mut a = [0.0; HYDROARM_MAX_LINKS];
            a[..k].copy_from_slice(v);
            a
        };
        let (over_relief, over_relief_pressure) = match r.over_relief {
            Some((i, p)) => (i as i32, p),
            None => (-1, f64::NAN),
        };
        let v = HydroarmHydraulicForces {
            cylinders: k,
            slew_torque: r.slew_torque,
            rigid: arr(r.rigid()),
            friction: arr(r.friction()),
            force: arr(r.force()),
            p_a: arr(r.p_a()),
            p_b: arr(r.p_b()),
            q_a: arr(r.q_a()),
            q_b: arr(r.q_b()),
            power: arr(r.power()),
            total_power: r.total_power,
            pump_flow: r.pump_flow,
            pump_pressure: r.pump_pressure,
            pump_power: r.pump_power,
            over_relief,
            over_relief_pressure,
        };
        unsafe { out.write(v) };
        Ok(())
    })
}

/// Where each part of the valve-driven state y sits: q at 0 (n entries),
/// q̇ at n, p_A at `pa` (K), p_B at `pb` (K), the supply pressure at `ps`
/// (constant-flow pump only, else `SIZE_MAX`), the nine energy integrals
/// (J: pump, throttling, tank, compression, leakage, piston, friction,
/// end stops, slew) at `e`; `len` entries in all.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HydroarmHydraulicLayout {
    /// n.
    pub n: usize,
    /// K, the number of cylinders.
    pub k: usize,
    /// First index of p_A.
    pub pa: usize,
    /// First index of p_B.
    pub pb: usize,
    /// Index of the supply pressure, or `SIZE_MAX` (no constant-flow pump).
    pub ps: usize,
    /// First index of the energy integrals.
    pub e: usize,
    /// The state's length.
    pub len: usize,
}

/// The layout of the valve-driven state. Errors: `HYDROARM_INVALID_OPTION`
/// for an arm without hydraulic data.
///
/// # Safety
///
/// `arm` is NULL or a live handle; `out` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_hydraulic_layout(arm: *const HydroarmArm, out: *mut HydroarmHydraulicLayout) -> HydroarmStatus {
    const F: &str = "hydroarm_hydraulic_layout";
    guard(F, || {
        // SAFETY (all blocks): the caller's contract on every pointer.
        let h = unsafe { handle(F, arm) }?;
        let out = out_ptr(F, "out", out)?;
        let l = h.arm.hydraulic_layout()?;
        let v = HydroarmHydraulicLayout { n: l.n, k: l.k, pa: l.pa, pb: l.pb, ps: l.ps.unwrap_or(usize::MAX), e: l.e, len: l.len };
        unsafe { out.write(v) };
        Ok(())
    })
}

/// Packs a valve-driven state y (the layout's `len` entries) from q, q̇ (n
/// each), the chamber pressures p_A, p_B (K each, Pa) and, for a
/// constant-flow pump, the supply pressure `*p_s` (Pa; `p_s` NULL: the
/// circuit's; ignored without such a pump); the energy integrals start at
/// zero. Errors: inputs of the wrong length or not finite,
/// `HYDROARM_INVALID_OPTION` for an arm without hydraulic data.
///
/// # Safety
///
/// As `hydroarm_hydraulic_inverse_dynamics`; `p_s` NULL or readable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_hydraulic_state(
    arm: *const HydroarmArm,
    q: *const f64,
    q_len: usize,
    qd: *const f64,
    qd_len: usize,
    p_a: *const f64,
    p_a_len: usize,
    p_b: *const f64,
    p_b_len: usize,
    p_s: *const f64,
    y: *mut f64,
    y_len: usize,
) -> HydroarmStatus {
    const F: &str = "hydroarm_hydraulic_state";
    guard(F, || {
        // SAFETY (all blocks): the caller's contract on every pointer.
        let h = unsafe { handle(F, arm) }?;
        let (q, qd) = unsafe { (input(F, "q", q, q_len)?, input(F, "qd", qd, qd_len)?) };
        let (p_a, p_b) = unsafe { (input(F, "p_a", p_a, p_a_len)?, input(F, "p_b", p_b, p_b_len)?) };
        let p_s = unsafe { p_s.as_ref() }.copied();
        let len = h.arm.hydraulic_layout()?.len;
        let out = output(F, "y", y, y_len, len)?;
        let state = h.arm.hydraulic_state(q, qd, p_a, p_b, p_s)?;
        unsafe { out.write(&state.as_slice()[..len]) };
        Ok(())
    })
}

/// Per cylinder (link order) what the valve-driven right-hand side
/// computes at one instant: flows (m³/s), forces (N), power (W).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HydroarmValveAux {
    /// Net valve flow into the cap side Q_PA − Q_AT.
    pub q_a: [f64; HYDROARM_MAX_LINKS],
    /// Net valve flow into the rod side Q_PB − Q_BT.
    pub q_b: [f64; HYDROARM_MAX_LINKS],
    /// Relief flow of the A line.
    pub q_relief_a: [f64; HYDROARM_MAX_LINKS],
    /// Relief flow of the B line.
    pub q_relief_b: [f64; HYDROARM_MAX_LINKS],
    /// The pressure force p_A A_A − p_B A_B.
    pub force: [f64; HYDROARM_MAX_LINKS],
    /// Friction (same sign as the stroke rate).
    pub friction: [f64; HYDROARM_MAX_LINKS],
    /// End-stop force (positive extends).
    pub end_stop: [f64; HYDROARM_MAX_LINKS],
    /// Hydraulic power at the piston (p_A A_A − p_B A_B) ḋ.
    pub power: [f64; HYDROARM_MAX_LINKS],
    /// The spools as applied (clamped to [−1, 1]).
    pub spool: [f64; HYDROARM_MAX_LINKS],
    /// The pump's flow, m³/s.
    pub pump_flow: f64,
    /// The supply pressure, Pa.
    pub p_supply: f64,
}

/// The valve-driven model's right-hand side dy/dt at the state y (the
/// layout's `len` entries) under spool positions `spool` (K entries, each
/// clamped to [−1, 1]) and the slew torque (N·m; ignored for a fixed
/// base); `end_stops` nonzero: the end-stop cushions act. `dy` of capacity
/// ≥ len; `aux` (NULL: not wanted) receives the instant's flows and
/// forces. Errors: inputs of the wrong length or not finite;
/// `HYDROARM_NUMERICAL` (a pressure ≤ 0, a chamber volume ≤ 0, a
/// non-finite result) and what `hydroarm_forward_dynamics` refuses;
/// `HYDROARM_INVALID_OPTION` for an arm without hydraulic data.
///
/// # Safety
///
/// As `hydroarm_hydraulic_inverse_dynamics`; `aux` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_hydraulic_rhs(
    arm: *const HydroarmArm,
    y: *const f64,
    y_len: usize,
    spool: *const f64,
    spool_len: usize,
    slew_torque: f64,
    end_stops: core::ffi::c_int,
    dy: *mut f64,
    dy_len: usize,
    aux: *mut HydroarmValveAux,
) -> HydroarmStatus {
    const F: &str = "hydroarm_hydraulic_rhs";
    guard(F, || {
        // SAFETY (all blocks): the caller's contract on every pointer.
        let h = unsafe { handle(F, arm) }?;
        let (y, spool) = unsafe { (input(F, "y", y, y_len)?, input(F, "spool", spool, spool_len)?) };
        let l = h.arm.hydraulic_layout()?;
        if y.len() != l.len {
            return Err(Error::WrongLength { name: "y", len: y.len(), expected: l.len }.into());
        }
        let spool = FixedVec::from_slice(spool).ok_or(Error::WrongLength { name: "spool", len: spool.len(), expected: l.k })?;
        let out = output(F, "dy", dy, dy_len, l.len)?;
        let mut state = HState::zeros();
        state.as_mut_slice()[..l.len].copy_from_slice(y);
        let cmd = Command { spool, slew_torque };
        let (d, a) = h.arm.hydraulic_rhs(&state, &cmd, end_stops != 0)?;
        unsafe { out.write(&d.as_slice()[..l.len]) };
        if !aux.is_null() {
            let v = HydroarmValveAux {
                q_a: a.q_a,
                q_b: a.q_b,
                q_relief_a: a.q_relief_a,
                q_relief_b: a.q_relief_b,
                force: a.force,
                friction: a.friction,
                end_stop: a.end_stop,
                power: a.power,
                spool: a.spool,
                pump_flow: a.pump_flow,
                p_supply: a.p_supply,
            };
            unsafe { aux.write(v) };
        }
        Ok(())
    })
}
