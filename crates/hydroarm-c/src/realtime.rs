//! The real-time functions: closure, the tool point's kinematics, inverse
//! and forward dynamics, M̄, the loop multipliers λ and the pin forces,
//! inverse kinematics near a previous solution. Each checks its pointers
//! and output capacities, calls the core once with slices over the
//! caller's arrays, and copies the result out: no heap, no lock.

use crate::arm::{handle, HydroarmArm};
use crate::status::{guard, HydroarmStatus};
use crate::{input, output};
use hydroarm::{Vector3, MAX_COORDS, MAX_DEPENDENT};

/// Joint angles from strokes: the dependent coordinates z (rad, the
/// `HYDROARM_DEPENDENT` count of them, names by `hydroarm_arm_name`) of
/// every loop closed at q (n entries: θ1 rad if the arm slews, then the
/// strokes, m). `*dead_point` (if `dead_point` is not NULL) = 0, or the
/// 1-based number of the first loop inside its dead-point margin: z is
/// defined there, the rates and forces are not. Errors: q of the wrong
/// length or not finite; `HYDROARM_OUT_OF_ASSEMBLY` (a stroke at which
/// its loop cannot close; the message gives the range).
///
/// # Safety
///
/// `arm` is NULL or a live handle; every array NULL or of its stated
/// length; `dead_point` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_closure(arm: *const HydroarmArm, q: *const f64, q_len: usize, z: *mut f64, z_len: usize, dead_point: *mut usize) -> HydroarmStatus {
    const F: &str = "hydroarm_closure";
    guard(F, || {
        // SAFETY (all blocks): the caller's contract on every pointer.
        let h = unsafe { handle(F, arm) }?;
        let q = unsafe { input(F, "q", q, q_len) }?;
        // The length of z is the arm's; the core's check on q comes first.
        let cl = h.arm.closure(q)?;
        let z_out = output(F, "z", z, z_len, cl.z.len())?;
        unsafe { z_out.write(&cl.z) };
        if !dead_point.is_null() {
            unsafe { *dead_point = cl.dead_point.map_or(0, |(lp, _)| lp.number) };
        }
        Ok(())
    })
}

/// The tool point E at q, world frame, m: `e` of capacity ≥ 3.
/// Errors as `hydroarm_closure`.
///
/// # Safety
///
/// As `hydroarm_closure`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_tool_position(arm: *const HydroarmArm, q: *const f64, q_len: usize, e: *mut f64, e_len: usize) -> HydroarmStatus {
    const F: &str = "hydroarm_tool_position";
    guard(F, || {
        // SAFETY (all blocks): the caller's contract on every pointer.
        let h = unsafe { handle(F, arm) }?;
        let q = unsafe { input(F, "q", q, q_len) }?;
        let out = output(F, "e", e, e_len, 3)?;
        let p: Vector3 = h.arm.ee_position(q)?;
        unsafe { out.write(p.as_slice()) };
        Ok(())
    })
}

/// The tool's pitch at q: the angle of the last link's x axis above the
/// horizontal in the arm plane, rad in (−π, π] (an excavator's bucket
/// angle). Errors as `hydroarm_closure`.
///
/// # Safety
///
/// As `hydroarm_closure`; `pitch` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_tool_pitch(arm: *const HydroarmArm, q: *const f64, q_len: usize, pitch: *mut f64) -> HydroarmStatus {
    const F: &str = "hydroarm_tool_pitch";
    guard(F, || {
        // SAFETY (all blocks): the caller's contract on every pointer.
        let h = unsafe { handle(F, arm) }?;
        let q = unsafe { input(F, "q", q, q_len) }?;
        let out = output(F, "pitch", pitch, 1, 1)?;
        let p = h.arm.tool_pitch(q)?;
        unsafe { out.write(&[p]) };
        Ok(())
    })
}

/// The tool point's Jacobian J = ∂E/∂q, 3 × n, row-major (`j[r * n + c]`;
/// columns per rad of slew, per m of stroke): `j` of capacity ≥ 3n.
/// Errors as `hydroarm_closure`, and `HYDROARM_DEAD_POINT`.
///
/// # Safety
///
/// As `hydroarm_closure`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_tool_jacobian(arm: *const HydroarmArm, q: *const f64, q_len: usize, j: *mut f64, j_len: usize) -> HydroarmStatus {
    const F: &str = "hydroarm_tool_jacobian";
    guard(F, || {
        // SAFETY (all blocks): the caller's contract on every pointer.
        let h = unsafe { handle(F, arm) }?;
        let q = unsafe { input(F, "q", q, q_len) }?;
        let n = h.arm.n();
        let out = output(F, "j", j, j_len, 3 * n)?;
        let jac = h.arm.ee_jacobian(q)?;
        let mut buf = [0.0; 3 * MAX_COORDS];
        jac.write_row_major(&mut buf[..3 * n]);
        unsafe { out.write(&buf[..3 * n]) };
        Ok(())
    })
}

/// Inverse dynamics: the actuator forces τ = (τ1 N·m if the arm slews,
/// F_1 … F_K N; a cylinder force is positive where it extends the stroke)
/// that give the motion (q, q̇, q̈), each of n entries; `tau` of capacity
/// ≥ n. Errors: an input of the wrong length or not finite;
/// `HYDROARM_OUT_OF_ASSEMBLY`; `HYDROARM_DEAD_POINT`; `HYDROARM_NUMERICAL`
/// (a non-finite result: inputs too large).
///
/// # Safety
///
/// As `hydroarm_closure`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_inverse_dynamics(
    arm: *const HydroarmArm,
    q: *const f64,
    q_len: usize,
    qd: *const f64,
    qd_len: usize,
    qdd: *const f64,
    qdd_len: usize,
    tau: *mut f64,
    tau_len: usize,
) -> HydroarmStatus {
    const F: &str = "hydroarm_inverse_dynamics";
    guard(F, || {
        // SAFETY (all blocks): the caller's contract on every pointer.
        let h = unsafe { handle(F, arm) }?;
        let (q, qd, qdd) = unsafe { (input(F, "q", q, q_len)?, input(F, "qd", qd, qd_len)?, input(F, "qdd", qdd, qdd_len)?) };
        let out = output(F, "tau", tau, tau_len, h.arm.n())?;
        let t = h.arm.inverse_dynamics(q, qd, qdd)?;
        unsafe { out.write(&t) };
        Ok(())
    })
}

/// Forward dynamics: q̈ (n entries) from (q, q̇) and the actuator forces τ
/// (as `hydroarm_inverse_dynamics` returns them); `qdd` of capacity ≥ n.
/// Errors as `hydroarm_inverse_dynamics`, and `HYDROARM_NUMERICAL` where
/// the projected mass matrix is not positive definite.
///
/// # Safety
///
/// As `hydroarm_closure`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_forward_dynamics(
    arm: *const HydroarmArm,
    q: *const f64,
    q_len: usize,
    qd: *const f64,
    qd_len: usize,
    tau: *const f64,
    tau_len: usize,
    qdd: *mut f64,
    qdd_len: usize,
) -> HydroarmStatus {
    const F: &str = "hydroarm_forward_dynamics";
    guard(F, || {
        // SAFETY (all blocks): the caller's contract on every pointer.
        let h = unsafe { handle(F, arm) }?;
        let (q, qd, tau) = unsafe { (input(F, "q", q, q_len)?, input(F, "qd", qd, qd_len)?, input(F, "tau", tau, tau_len)?) };
        let out = output(F, "qdd", qdd, qdd_len, h.arm.n())?;
        let a = h.arm.forward_dynamics(q, qd, tau)?;
        unsafe { out.write(&a) };
        Ok(())
    })
}

/// The projected mass matrix M̄ at q, n × n row-major (symmetric): `m` of
/// capacity ≥ n². Errors as `hydroarm_inverse_dynamics`.
///
/// # Safety
///
/// As `hydroarm_closure`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_mass_matrix(arm: *const HydroarmArm, q: *const f64, q_len: usize, m: *mut f64, m_len: usize) -> HydroarmStatus {
    const F: &str = "hydroarm_mass_matrix";
    guard(F, || {
        // SAFETY (all blocks): the caller's contract on every pointer.
        let h = unsafe { handle(F, arm) }?;
        let q = unsafe { input(F, "q", q, q_len) }?;
        let n = h.arm.n();
        let out = output(F, "m", m, m_len, n * n)?;
        let mm = h.arm.mass_matrix(q)?;
        let mut buf = [0.0; MAX_COORDS * MAX_COORDS];
        mm.write_row_major(&mut buf[..n * n]);
        unsafe { out.write(&buf[..n * n]) };
        Ok(())
    })
}

/// The loop-closure multipliers λ of the motion (q, q̇, q̈), loop by loop
/// (two per direct loop, four per four-bar, each pair in link k−1's axes;
/// the `HYDROARM_DEPENDENT` count of them). Errors as
/// `hydroarm_inverse_dynamics`.
///
/// # Safety
///
/// As `hydroarm_closure`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_constraint_forces(
    arm: *const HydroarmArm,
    q: *const f64,
    q_len: usize,
    qd: *const f64,
    qd_len: usize,
    qdd: *const f64,
    qdd_len: usize,
    lambda: *mut f64,
    lambda_len: usize,
) -> HydroarmStatus {
    const F: &str = "hydroarm_constraint_forces";
    guard(F, || {
        // SAFETY (all blocks): the caller's contract on every pointer.
        let h = unsafe { handle(F, arm) }?;
        let (q, qd, qdd) = unsafe { (input(F, "q", q, q_len)?, input(F, "qd", qd, qd_len)?, input(F, "qdd", qdd, qdd_len)?) };
        let l = h.arm.constraint_forces(q, qd, qdd)?;
        let out = output(F, "lambda", lambda, lambda_len, l.len())?;
        let mut buf = [0.0; MAX_DEPENDENT];
        buf[..l.len()].copy_from_slice(&l);
        unsafe { out.write(&buf[..l.len()]) };
        Ok(())
    })
}

/// The in-plane force at every pin of every loop for the motion
/// (q, q̇, q̈), N, world axes: one row (x, y, z) per pin
/// (`HYDROARM_PINS`, names by `hydroarm_arm_name`), row-major, `forces`
/// of capacity ≥ 3 × pins. Per direct loop: at the rod's pin the force on
/// the driven link, at the barrel's pin the force on the link that
/// carries it; per four-bar also the linkage pin (the rod on the rocker)
/// and the rocker pivot. Errors as `hydroarm_inverse_dynamics`.
///
/// # Safety
///
/// As `hydroarm_closure`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_pin_forces(
    arm: *const HydroarmArm,
    q: *const f64,
    q_len: usize,
    qd: *const f64,
    qd_len: usize,
    qdd: *const f64,
    qdd_len: usize,
    forces: *mut f64,
    forces_len: usize,
) -> HydroarmStatus {
    const F: &str = "hydroarm_pin_forces";
    guard(F, || {
        // SAFETY (all blocks): the caller's contract on every pointer.
        let h = unsafe { handle(F, arm) }?;
        let (q, qd, qdd) = unsafe { (input(F, "q", q, q_len)?, input(F, "qd", qd, qd_len)?, input(F, "qdd", qdd, qdd_len)?) };
        let pins = h.arm.pin_forces(q, qd, qdd)?;
        let out = output(F, "forces", forces, forces_len, 3 * pins.len())?;
        let mut buf = [0.0; 3 * hydroarm::dynamics::MAX_PINS];
        for (i, (_, f)) in pins.iter().enumerate() {
            buf[3 * i..3 * i + 3].copy_from_slice(f.as_slice());
        }
        unsafe { out.write(&buf[..3 * pins.len()]) };
        Ok(())
    })
}

/// Inverse kinematics near a previous solution: the q (n entries) that
/// puts the tool point at `target` (x, y, z, m; 3 entries) — and, if
/// `pitch` is not NULL, the tool at that pitch (rad; arms of three or more
/// links) — on the branch of `previous_q` (the nearest solution; its slew
/// angle the representative nearest the previous one). Errors: inputs of
/// the wrong length or not finite; `HYDROARM_UNREACHABLE` (the message
/// says why: out of reach, stroke limits, ...); `HYDROARM_INVALID_OPTION`
/// (a previous slew angle beyond ±1e6 rad).
///
/// # Safety
///
/// As `hydroarm_closure`; `pitch` NULL or one readable double.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_ik_near(
    arm: *const HydroarmArm,
    target: *const f64,
    target_len: usize,
    pitch: *const f64,
    previous_q: *const f64,
    previous_q_len: usize,
    q: *mut f64,
    q_len: usize,
) -> HydroarmStatus {
    const F: &str = "hydroarm_ik_near";
    guard(F, || {
        // SAFETY (all blocks): the caller's contract on every pointer.
        let h = unsafe { handle(F, arm) }?;
        let t = unsafe { input(F, "target", target, target_len) }?;
        if t.len() != 3 {
            return Err(hydroarm::Error::WrongLength { name: "target", len: t.len(), expected: 3 }.into());
        }
        let prev = unsafe { input(F, "previous_q", previous_q, previous_q_len) }?;
        let pitch = unsafe { pitch.as_ref() }.copied();
        let out = output(F, "q", q, q_len, h.arm.n())?;
        let sol = h.arm.ik_near(&Vector3::new(t[0], t[1], t[2]), pitch, prev)?;
        unsafe { out.write(&sol.q) };
        Ok(())
    })
}
