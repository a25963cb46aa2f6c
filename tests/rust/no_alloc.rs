//! The real-time paths never touch the heap, for every preset: a counting
//! global allocator sees zero allocations across many calls, the failing
//! ones included. (One test in this binary, so no other test thread
//! allocates meanwhile.)
//!
//! Covered: closure and its residual's largest entry, the rates of z, the kinematics, inverse and forward
//! dynamics, M̄, energy, λ and pin forces, inverse kinematics (one target,
//! continuation, a path into a preallocated output), the centre of mass,
//! lift capacity (at a pose, and at a point with the pitch free) and
//! digging forces, the exact derivatives of inverse and forward dynamics
//! (one pass over dual numbers), calls that fail (a dead
//! point, a stroke out of the assembly domain, NaN, a q of the wrong
//! length, an unreachable target) and RK45 steps of the arm's forward
//! dynamics with dense output.
//!
//! Not covered, by design: the check route of `hydroarm::model`
//! (`projected`, `mass_matrix_full`, `coriolis_full`, `gravity_full`,
//! `residual` (its largest entry, `residual_max`, is covered), `phi_s`,
//! `closure_newton`) forms heap matrices (nalgebra
//! `DMatrix`) for any arm size and is not real-time; `simulate` allocates
//! its output vectors; building an arm allocates its names.
#[path = "common.rs"]
mod common;

use common::{random_coords, Rng};
use hydroarm::integrate::{Dopri5, Options};
use hydroarm::simulate::{split, state, State};
use hydroarm::{presets, Arm, Coords, Error, Vector3};

#[path = "alloc_counter.rs"]
mod alloc_counter;

use alloc_counter::allocations;

/// Everything one preset's run needs, prepared before counting.
struct Case {
    name: &'static str,
    arm: Arm,
    /// (q, q̇, q̈) inside the limits, away from dead points.
    states: Vec<(Coords, Coords, Coords)>,
    /// The tool point (and, for three or more links, the pitch) of each
    /// state.
    targets: Vec<Vector3>,
    pitches: Option<Vec<f64>>,
    /// A smooth path of tool targets (and pitches) from `path_q0`.
    path: Vec<Vector3>,
    path_pitches: Option<Vec<f64>>,
    path_q0: Coords,
    /// q at a dead point and outside an assembly domain.
    dead: Coords,
    out_of_assembly: Coords,
    /// Start and constant force of the RK45 run.
    y0: State,
    tau: Coords,
}

/// The strokes at mid-travel, the slew at 0.3 rad.
fn mid(arm: &Arm) -> Coords {
    let mut q = Coords::zeros(arm.n());
    for i in 0..arm.n() {
        let (lo, hi) = arm.coordinate_limits(i).unwrap();
        q[i] = if lo.is_finite() && hi.is_finite() { 0.5 * (lo + hi) } else { 0.3 };
    }
    q
}

/// A q with loop k's stroke just inside the end of its assembly domain
/// (the loop nearly folded or stretched: a dead point), the others at
/// mid-travel; and one with that stroke well outside the domain.
fn dead_and_outside(arm: &Arm) -> (Coords, Coords) {
    let s = arm.slews() as usize;
    for k in 0..arm.links() {
        let (lo, hi) = arm.assembly_domain(k).unwrap();
        let w = hi - lo;
        for x in [hi - 1e-7 * w, lo + 1e-7 * w] {
            let mut q = mid(arm);
            q[s + k] = x;
            if let Ok(cl) = arm.closure(&q)
                && cl.dead_point.is_some()
            {
                let mut out = q;
                out[s + k] = hi + 0.5 * w;
                return (q, out);
            }
        }
    }
    panic!("no dead point found");
}

fn prepare(name: &'static str) -> Case {
    let arm = Arm::preset(name).unwrap();
    let n = arm.n();
    let k = arm.links();
    let mut rng = Rng::new(0xa110c);
    let rand = |rng: &mut Rng, scale: f64| {
        let mut v = Coords::zeros(n);
        for x in v.iter_mut() {
            *x = rng.uniform(-scale, scale);
        }
        v
    };
    let states: Vec<(Coords, Coords, Coords)> = (0..100)
        .map(|_| {
            let q = random_coords(&arm, &mut rng, 0.05);
            (q, rand(&mut rng, 0.1), rand(&mut rng, 0.3))
        })
        .collect();
    let with_pitch = k >= 3;
    let targets = states.iter().map(|(q, _, _)| arm.ee_position(q).unwrap()).collect();
    let pitches = with_pitch.then(|| states.iter().map(|(q, _, _)| arm.tool_pitch(q).unwrap()).collect());
    // A straight line in q between two states, as tool targets.
    let (a, b) = (states[0].0, states[1].0);
    let qs: Vec<Coords> = (0..=50)
        .map(|j| {
            let mut q = a;
            for i in 0..n {
                q[i] += (b[i] - a[i]) * j as f64 / 50.0;
            }
            q
        })
        .collect();
    let path = qs.iter().map(|q| arm.ee_position(q).unwrap()).collect();
    let path_pitches = with_pitch.then(|| qs.iter().map(|q| arm.tool_pitch(q).unwrap()).collect());
    let (dead, out_of_assembly) = dead_and_outside(&arm);
    let z = Coords::zeros(n);
    assert!(matches!(arm.inverse_dynamics(&dead, &z, &z), Err(Error::DeadPoint { .. })), "{name}");
    assert!(matches!(arm.inverse_dynamics(&out_of_assembly, &z, &z), Err(Error::OutOfAssembly { .. })), "{name}");
    // The RK45 run: the paper's forward-dynamics case, or the other arms
    // held by their gravity forces and set moving.
    let (y0, tau) = if name == "my-hoan-2019" {
        let (q0, qd0) = hydroarm::paper::fd_initial_state();
        (state(q0.as_slice(), qd0.as_slice()), Coords::zeros(n))
    } else {
        let q0 = states[2].0;
        (state(&q0, &rand(&mut rng, 0.05)), arm.gravity(&q0).unwrap())
    };
    Case { name, arm, states, targets, pitches, path, path_pitches, path_q0: a, dead, out_of_assembly, y0, tau }
}

/// Every real-time call of one case; returns a sum of what came back.
fn exercise(c: &Case, out: &mut [Coords]) -> f64 {
    let arm = &c.arm;
    let n = arm.n();
    let mut sink = 0.0;

    // RK45 steps of the arm, with dense output queries.
    let opts = Options::<{ 2 * hydroarm::MAX_COORDS }> { state_len: Some(2 * n), ..Options::with_tolerances(1e-8, 1e-10) };
    let mut stepper = Dopri5::new(0.0, c.y0, 0.3, &opts).unwrap();
    let paper = c.name == "my-hoan-2019";
    let mut rhs = |t: f64, y: &State| -> Result<State, Error> {
        let (q, qd) = split(y, n);
        let qdd = if paper { arm.forward_dynamics(&q, &qd, &hydroarm::paper::forces(t))? } else { arm.forward_dynamics(&q, &qd, &c.tau)? };
        Ok(state(&qd, &qdd))
    };
    while !stepper.is_finished() {
        stepper.step(&mut rhs).unwrap();
        sink += stepper.dense(stepper.t() - 1e-6).map(|y| y[1]).unwrap_or(0.0);
    }

    for (q, qd, qdd) in &c.states {
        let cl = arm.closure(q).unwrap();
        sink += cl.z[0] + cl.sin_mu[0] + arm.residual_max(&cl.s()).unwrap();
        sink += arm.z_velocity(q, qd).unwrap()[0] + arm.z_acceleration(q, qd, qdd).unwrap()[0];
        sink += arm.ee_position(q).unwrap()[0] + arm.ee_velocity(q, qd).unwrap()[0];
        sink += arm.ee_jacobian(q).unwrap()[(0, 0)] + arm.ee_jacobian_dot(q, qd).unwrap()[(0, 0)];
        sink += arm.points(q).unwrap()[0][2] + arm.points_at(&cl)[0][2] + arm.tool_pitch(q).unwrap();
        let tau = arm.inverse_dynamics(q, qd, qdd).unwrap();
        sink += arm.forward_dynamics(q, qd, &tau).unwrap()[0];
        sink += arm.constraint_forces(q, qd, qdd).unwrap()[0];
        sink += arm.pin_forces(q, qd, qdd).unwrap()[0].1[0];
        sink += arm.mass_matrix(q).unwrap()[(0, 0)];
        sink += arm.energy(q, qd).unwrap().total;
        // Load charts and digging forces (docs/model.md §11).
        sink += arm.center_of_mass(q).unwrap().mass + arm.capacity_at_pose(q).unwrap().rated;
        sink += arm.digging_force(q, arm.links() - 1, 1).map(|d| d.force).unwrap_or(0.0);
        sink += arm.payload_derivative(q, qd, qdd).unwrap()[0];
        // Exact derivatives: one pass over dual numbers (docs/model.md §13).
        let d = arm.inverse_dynamics_derivatives(q, qd, qdd).unwrap();
        sink += d.dtau_dq[(0, 0)] + d.dtau_dqd[(0, 0)];
        let tau = arm.inverse_dynamics(q, qd, qdd).unwrap();
        sink += arm.forward_dynamics_derivatives(q, qd, &tau).unwrap().dqdd_dq[(0, 0)];
    }
    for (e, (q, _, _)) in c.targets.iter().zip(&c.states).take(3) {
        // The tool point's distance from the slew axis, its height, its
        // direction: the lift capacity at that point, the pitch free.
        let (reach, slew) = if arm.slews() { (e[0].hypot(e[1]), e[1].atan2(e[0])) } else { (e[0].abs(), 0.0) };
        sink += arm.lift_capacity(reach, e[2], slew, None).map(|c| c.rated).unwrap_or(0.0);
        sink += arm.lift_capacity(1e3, e[2], slew, None).map(|c| c.rated).unwrap_or(1.0);
        sink += q[0];
    }

    // Inverse kinematics: every target, continuation from another state, a
    // path into the preallocated `out`.
    for (i, e) in c.targets.iter().enumerate() {
        let pitch = c.pitches.as_ref().map(|p| p[i]);
        let sols = match pitch {
            Some(p) => arm.ik_with_pitch(e, p),
            None => arm.ik(e),
        };
        sink += sols.unwrap().len() as f64;
        let prev = &c.states[(i + 1) % c.states.len()].0;
        sink += arm.ik_near(e, pitch, prev).map(|s| s.q[0]).unwrap_or(0.0);
    }
    arm.ik_path(&c.path, c.path_pitches.as_deref(), Some(c.path_q0.as_slice()), out).unwrap();
    sink += out[25][1];
    if c.pitches.is_none() {
        arm.ik_path(&c.path, None, None, out).unwrap();
        sink += out[25][1];
    }

    // Failing calls: dead point, out of the assembly domain, NaN, wrong
    // length, an unreachable target.
    let z = Coords::zeros(n);
    let mut nan = z;
    nan[n - 1] = f64::NAN;
    let long = [0.1; hydroarm::MAX_COORDS];
    let long = &long[..n + 1];
    let bad: [&[f64]; 4] = [&c.dead, &c.out_of_assembly, &nan, long];
    for q in bad {
        sink += arm.inverse_dynamics(q, &z, &z).map(|t| t[0]).unwrap_or(1.0);
        sink += arm.forward_dynamics(q, &z, &z).map(|t| t[0]).unwrap_or(1.0);
        sink += arm.mass_matrix(q).map(|m| m[(0, 0)]).unwrap_or(1.0);
        sink += arm.energy(q, &z).map(|e| e.total).unwrap_or(1.0);
        sink += arm.constraint_forces(q, &z, &z).map(|l| l[0]).unwrap_or(1.0);
        sink += arm.pin_forces(q, &z, &z).map(|p| p[0].1[0]).unwrap_or(1.0);
        sink += arm.z_velocity(q, &z).map(|v| v[0]).unwrap_or(1.0);
        sink += arm.ee_jacobian(q).map(|j| j[(0, 0)]).unwrap_or(1.0);
        sink += arm.closure(q).map(|c| c.z[0]).unwrap_or(1.0);
        sink += arm.ee_position(q).map(|e| e[0]).unwrap_or(1.0);
    }
    let far = Vector3::new(100.0, 0.0, 0.0);
    sink += arm.ik(&far).map(|s| s.len() as f64).unwrap_or(1.0);
    sink += arm.ik_near(&far, c.pitches.as_ref().map(|_| 0.0), &c.states[0].0).map(|s| s.q[0]).unwrap_or(1.0);
    sink
}

#[test]
fn hot_paths_do_not_allocate() {
    let cases: Vec<Case> = presets::NAMES.iter().map(|&name| prepare(name)).collect();
    let mut outs: Vec<Vec<Coords>> = cases.iter().map(|c| vec![Coords::zeros(c.arm.n()); c.path.len()]).collect();
    // The counter counts: a heap allocation is seen.
    let before = allocations();
    std::hint::black_box(Vec::<u8>::with_capacity(16));
    assert!(allocations() > before, "the counting allocator is not in use");
    for (c, out) in cases.iter().zip(&mut outs) {
        let before = allocations();
        let sink = exercise(c, out);
        let after = allocations();
        assert!(sink.is_finite(), "{}", c.name);
        assert_eq!(after - before, 0, "{}: {} heap allocations in the real-time paths", c.name, after - before);
    }
}
