//! The real-time paths never touch the heap: a counting global allocator
//! sees zero allocations across many calls, the failing ones included.
//! (One test in this binary, so no other test thread allocates meanwhile.)
use hydroarm::{Arm, Vector3};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn hot_paths_do_not_allocate() {
    let arm = Arm::default();
    let states: Vec<(Vector3, Vector3, Vector3)> = (0..200)
        .map(|k| {
            let t = k as f64 * 0.05;
            let (q, qd, _) = hydroarm::paper::fk_inputs(t);
            (q, qd, Vector3::new(0.1 * t.sin(), 0.01, -0.02))
        })
        .collect();
    let bad = [Vector3::new(0.0, 0.3, 0.2), Vector3::new(0.0, 0.5, 0.1), Vector3::new(f64::NAN, 0.1, 0.1)];
    let targets: Vec<Vector3> = (0..=100).map(|k| hydroarm::paper::ik_path(k as f64 * 0.1)).collect();
    let mut path_out = vec![Vector3::zeros(); targets.len()];
    let opts = hydroarm::integrate::Options::<6>::with_tolerances(1e-8, 1e-10);
    let (q0, qd0) = hydroarm::paper::fd_initial_state();
    let mut stepper = hydroarm::integrate::Dopri5::new(0.0, hydroarm::simulate::state(&q0, &qd0), 0.3, &opts).unwrap();
    let mut rhs = |t: f64, y: &hydroarm::nalgebra::SVector<f64, 6>| -> Result<hydroarm::nalgebra::SVector<f64, 6>, hydroarm::Error> {
        let (q, qd) = hydroarm::simulate::split(y);
        let qdd = arm.forward_dynamics(&q, &qd, &hydroarm::paper::forces(t))?;
        Ok(hydroarm::simulate::state(&qd, &qdd))
    };
    let mut sink = 0.0;
    let before = ALLOCS.load(Ordering::SeqCst);
    // RK45 steps of the arm, with dense output queries.
    while !stepper.is_finished() {
        stepper.step(&mut rhs).unwrap();
        sink += stepper.dense(stepper.t() - 1e-6).map(|y| y[1]).unwrap_or(0.0);
    }
    for (q, qd, qdd) in &states {
        let cl = arm.closure(q).unwrap();
        sink += cl.z_velocity(qd).unwrap()[0] + cl.z_acceleration(qd, qdd).unwrap()[0];
        sink += arm.ee_position(q).unwrap()[0] + arm.ee_velocity(q, qd).unwrap()[0];
        sink += arm.ee_jacobian_dot(q, qd).unwrap()[0];
        let tau = arm.inverse_dynamics(q, qd, qdd).unwrap();
        sink += arm.forward_dynamics(q, qd, &tau).unwrap()[0];
        sink += arm.constraint_forces(q, qd, qdd).unwrap()[0];
        sink += arm.pin_forces(q, qd, qdd).unwrap().c[0];
        sink += arm.mass_matrix(q).unwrap()[0];
        sink += arm.energy(q, qd).unwrap().total;
        sink += arm.projected(q, qd).unwrap().mass[0];
    }
    for (k, e) in targets.iter().enumerate() {
        sink += arm.ik(e).unwrap().len() as f64;
        sink += arm.ik_near(e, &states[k % states.len()].0).map(|s| s.q[0]).unwrap_or(0.0);
    }
    arm.ik_path(&targets, None, &mut path_out).unwrap();
    sink += path_out[50][1];
    sink += arm.ik(&Vector3::new(10.0, 0.0, 0.0)).map(|s| s.len() as f64).unwrap_or(1.0);
    for q in &bad {
        let z = Vector3::zeros();
        sink += arm.inverse_dynamics(q, &z, &z).map(|t| t[0]).unwrap_or(1.0);
        sink += arm.forward_dynamics(q, &z, &z).map(|t| t[0]).unwrap_or(1.0);
        sink += arm.closure(q).map(|c| c.z[0]).unwrap_or(1.0);
    }
    let after = ALLOCS.load(Ordering::SeqCst);
    assert!(sink.is_finite());
    assert_eq!(after - before, 0, "{} heap allocations in the real-time paths", after - before);
}
