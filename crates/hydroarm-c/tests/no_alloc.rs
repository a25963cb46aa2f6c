//! The real-time functions of the C ABI never touch the heap: a counting
//! global allocator sees zero allocations across calls of each of them on
//! every preset, and across failing calls (a dead point, a stroke out of
//! the assembly domain, NaN, a wrong length, a NULL pointer, a short
//! output), whose messages go to a fixed per-thread buffer. (One test in
//! this binary, so that no other test thread allocates meanwhile.)

use hydroarm_c::*;
use std::ptr::null;

#[path = "../../../tests/rust/alloc_counter.rs"]
mod alloc_counter;

use alloc_counter::allocations;

use HydroarmStatus::*;

struct Case {
    arm: *mut HydroarmArm,
    n: usize,
    k: usize,
    nz: usize,
    pins: usize,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    q_dead: Vec<f64>,
    q_far: Vec<f64>,
    y: Vec<f64>,
}

fn prepare(name: &str) -> Case {
    let core = hydroarm::Arm::preset(name).unwrap();
    let n = core.n();
    let s = core.slews() as usize;
    let mut q = vec![0.0; n];
    for (i, x) in q.iter_mut().enumerate() {
        let (lo, hi) = core.coordinate_limits(i).unwrap();
        *x = if lo.is_finite() && hi.is_finite() { 0.5 * (lo + hi) } else { 0.3 };
    }
    let qd = vec![0.02; n];
    let qdd = vec![0.1; n];
    let (dmin, dmax) = core.assembly_domain(0).unwrap();
    let mut q_dead = q.clone();
    q_dead[s] = dmin;
    assert!(matches!(core.inverse_dynamics(&q_dead, &qd, &qdd), Err(hydroarm::Error::DeadPoint { .. })));
    let mut q_far = q.clone();
    q_far[s] = dmax + 1.0;
    let h = core.hydraulic_inverse_dynamics(&q, &qd, &qdd).unwrap();
    let pa: Vec<f64> = h.p_a().iter().map(|p| p + 1e5).collect();
    let pb: Vec<f64> = h.p_b().iter().map(|p| p + 1e5).collect();
    let l = core.hydraulic_layout().unwrap();
    let y = core.hydraulic_state(&q, &qd, &pa, &pb, None).unwrap().as_slice()[..l.len].to_vec();
    let cname = std::ffi::CString::new(name).unwrap();
    let mut arm = std::ptr::null_mut();
    assert_eq!(unsafe { hydroarm_arm_from_preset(cname.as_ptr(), &mut arm) }, HYDROARM_OK);
    Case { arm, n, k: core.links(), nz: core.dependent_names().len(), pins: core.pin_names().len(), q, qd, qdd, q_dead, q_far, y }
}

/// Every real-time function once at the case's state, each expected to
/// succeed, and each failure path once.
unsafe fn calls(c: &Case, out: &mut [f64; 256]) {
    let (a, n, k) = (c.arm as *const HydroarmArm, c.n, c.k);
    let (q, qd, qdd) = (c.q.as_ptr(), c.qd.as_ptr(), c.qdd.as_ptr());
    let o = out.as_mut_ptr();
    let mut dead = 0usize;
    let mut pitch = 0.0;
    let mut h = std::mem::MaybeUninit::<HydroarmHydraulicForces>::uninit();
    let mut l = std::mem::MaybeUninit::<HydroarmHydraulicLayout>::uninit();
    let mut aux = std::mem::MaybeUninit::<HydroarmValveAux>::uninit();
    let spool = [0.3; 6];
    unsafe {
        let ok = [
            hydroarm_closure(a, q, n, o, c.nz, &mut dead),
            hydroarm_tool_position(a, q, n, o, 3),
            hydroarm_tool_pitch(a, q, n, &mut pitch),
            hydroarm_tool_jacobian(a, q, n, o, 3 * n),
            hydroarm_inverse_dynamics(a, q, n, qd, n, qdd, n, o, n),
            hydroarm_forward_dynamics(a, q, n, qd, n, qdd, n, o, n),
            hydroarm_mass_matrix(a, q, n, o, n * n),
            hydroarm_constraint_forces(a, q, n, qd, n, qdd, n, o, c.nz),
            hydroarm_pin_forces(a, q, n, qd, n, qdd, n, o, 3 * c.pins),
            hydroarm_hydraulic_inverse_dynamics(a, q, n, qd, n, qdd, n, h.as_mut_ptr()),
            hydroarm_hydraulic_layout(a, l.as_mut_ptr()),
            hydroarm_hydraulic_state(a, q, n, qd, n, spool.as_ptr(), k, spool.as_ptr(), k, null(), o, 256),
            hydroarm_hydraulic_rhs(a, c.y.as_ptr(), c.y.len(), spool.as_ptr(), k, 10.0, 1, o, 256, aux.as_mut_ptr()),
        ];
        assert!(ok.iter().all(|s| *s == HYDROARM_OK), "{ok:?}");
        let e = {
            hydroarm_tool_position(a, q, n, o, 3);
            [*o, *o.add(1), *o.add(2)]
        };
        assert_eq!(hydroarm_ik_near(a, e.as_ptr(), 3, null(), q, n, o, n), HYDROARM_OK);
        let nan = [f64::NAN; 8];
        let failing = [
            (hydroarm_inverse_dynamics(a, c.q_dead.as_ptr(), n, qd, n, qdd, n, o, n), HYDROARM_DEAD_POINT),
            (hydroarm_inverse_dynamics(a, c.q_far.as_ptr(), n, qd, n, qdd, n, o, n), HYDROARM_OUT_OF_ASSEMBLY),
            (hydroarm_inverse_dynamics(a, q, n, nan.as_ptr(), n, qdd, n, o, n), HYDROARM_INVALID_ARGUMENT),
            (hydroarm_inverse_dynamics(a, q, n - 1, qd, n, qdd, n, o, n), HYDROARM_WRONG_LENGTH),
            (hydroarm_inverse_dynamics(a, q, n, null(), n, qdd, n, o, n), HYDROARM_NULL_POINTER),
            (hydroarm_inverse_dynamics(a, q, n, qd, n, qdd, n, o, n - 1), HYDROARM_BUFFER_TOO_SMALL),
            (hydroarm_tool_jacobian(a, c.q_dead.as_ptr(), n, o, 3 * n), HYDROARM_DEAD_POINT),
            (hydroarm_closure(a, c.q_far.as_ptr(), n, o, c.nz, null::<usize>() as *mut usize), HYDROARM_OUT_OF_ASSEMBLY),
            (hydroarm_hydraulic_rhs(a, q, n, spool.as_ptr(), k, 0.0, 0, o, 256, std::ptr::null_mut()), HYDROARM_WRONG_LENGTH),
            (hydroarm_ik_near(a, [100.0, 0.0, 0.0].as_ptr(), 3, null(), q, n, o, n), HYDROARM_UNREACHABLE),
        ];
        for (i, (got, want)) in failing.iter().enumerate() {
            assert_eq!(got, want, "failing call {i}");
        }
        let mut msg = [0 as core::ffi::c_char; 64];
        assert!(hydroarm_last_error_message(msg.as_mut_ptr(), msg.len()) > 0);
    }
}

#[test]
fn the_real_time_functions_do_not_allocate() {
    let cases: Vec<Case> = ["my-hoan-2019", "compact-excavator", "patu-655-crane"].iter().map(|n| prepare(n)).collect();
    let mut out = [0.0; 256];
    // Once before counting: lazy one-time set-up (none expected) is not the
    // question here.
    for c in &cases {
        unsafe { calls(c, &mut out) };
    }
    let before = allocations();
    for _ in 0..20 {
        for c in &cases {
            unsafe { calls(c, &mut out) };
        }
    }
    let after = allocations();
    assert_eq!(after - before, 0, "{} allocations in the real-time functions", after - before);
    // On a fresh thread too, counted from its first call: its first failure
    // touches its thread-local message buffer for the first time (a const
    // initialiser and no destructor: nothing to allocate or register).
    struct Shared<'a>(&'a [Case]);
    unsafe impl Send for Shared<'_> {}
    let shared = Shared(&cases);
    let counted = std::thread::scope(|s| {
        s.spawn(move || {
            let shared = shared;
            let mut out = [0.0; 256];
            let before = allocations();
            for c in shared.0 {
                unsafe { calls(c, &mut out) };
            }
            allocations() - before
        })
        .join()
        .unwrap()
    });
    assert_eq!(counted, 0, "{counted} allocations in a fresh thread's first calls");
    for c in cases {
        unsafe { hydroarm_arm_free(c.arm) };
    }
}
