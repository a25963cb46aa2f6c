//! criterion benchmarks of hydroarm's core (issue 7). Run, e.g.:
//!
//!     cargo bench --bench core -- --warm-up-time 1 --measurement-time 3
//!     HYDROARM_BENCH_CLOCK=cpu cargo bench --bench core    # thread CPU time
//!
//! `HYDROARM_BENCH_CLOCK=cpu` (Linux) measures the benchmark thread's CPU
//! time (`CLOCK_THREAD_CPUTIME_ID`) instead of wall-clock time: on a shared,
//! oversubscribed machine the time the thread spends descheduled then does
//! not count, which makes the numbers far steadier (caches and the branch
//! predictor are still shared, so they are not noise-free).
//!
//! Every per-call benchmark runs on two pre-generated input sets of 1024
//! states each (`benches/inputs.rs`): along the paper's path and random
//! inside the stroke limits, cycled through one per iteration; inputs and
//! results go through `std::hint::black_box`. `benches/README.md` records
//! the results.

use criterion::measurement::{Measurement, WallTime};
use criterion::{Criterion, Throughput};
use hydroarm::integrate::{Dopri5, Options};
use hydroarm::simulate::{paper_forces, split, state, SimOptions, SimStatus, State as Y};
use hydroarm::{paper, Arm, Vector3};
use std::hint::black_box;
use std::time::Duration;

#[path = "inputs.rs"]
mod inputs;
use inputs::{Cycle, State};

/// Benchmarks `f` on each input set as `group/<name>/<set>`.
fn per_call<M: Measurement, R>(c: &mut Criterion<M>, group: &str, name: &str, sets: &[(&str, Vec<State>)], f: impl Fn(&State) -> R) {
    let mut g = c.benchmark_group(group);
    for (set, states) in sets {
        g.bench_function(format!("{name}/{set}"), |b| {
            let mut cy = Cycle::new(states);
            b.iter(|| black_box(f(black_box(cy.next()))))
        });
    }
    g.finish();
}

fn kinematics<M: Measurement>(c: &mut Criterion<M>) {
    let arm = Arm::default();
    let sets = inputs::sets(&arm);
    per_call(c, "closure", "closed_form", &sets, |st| arm.closure(&st.q));
    per_call(c, "forward_kinematics", "ee_position", &sets, |st| arm.ee_position(&st.q));
    per_call(c, "forward_kinematics", "pose", &sets, |st| arm.pose(&st.q));
    per_call(c, "jacobian", "ee_jacobian", &sets, |st| arm.ee_jacobian(&st.q));
}

fn inverse_kinematics<M: Measurement>(c: &mut Criterion<M>) {
    let arm = Arm::default();
    let sets = inputs::sets(&arm);
    // All solutions (both sides of the slew axis, all elbows/modes), and the
    // branch-continuing solution from a nearby previous q, as a path
    // follower calls it.
    per_call(c, "inverse_kinematics", "ik_all", &sets, |st| arm.ik(&st.e));
    per_call(c, "inverse_kinematics", "ik_near", &sets, |st| {
        arm.ik_near(&st.e, &(st.q + Vector3::new(0.01, 0.002, -0.002)))
    });
    // The paper's IK case: 1001 points of its closed-form E(t), t ∈ [0, 10] s.
    let targets: Vec<Vector3> = (0..=1000).map(|k| paper::ik_path(0.01 * k as f64)).collect();
    let mut out = vec![Vector3::zeros(); targets.len()];
    let mut g = c.benchmark_group("inverse_kinematics");
    g.throughput(Throughput::Elements(targets.len() as u64));
    g.bench_function("ik_path/paper_1001", |b| {
        b.iter(|| {
            arm.ik_path(black_box(&targets), None, &mut out).unwrap();
            black_box(&out);
        })
    });
    g.finish();
}

fn mass_matrix<M: Measurement>(c: &mut Criterion<M>) {
    let arm = Arm::default();
    let sets = inputs::sets(&arm);
    per_call(c, "mass_matrix", "projected_mbar", &sets, |st| arm.mass_matrix(&st.q));
    per_call(c, "mass_matrix", "full_m_of_s", &sets, |st| arm.mass_matrix_full(&st.s));
}

fn dynamics<M: Measurement>(c: &mut Criterion<M>) {
    let arm = Arm::default();
    let sets = inputs::sets(&arm);
    // Both routes side by side in one group: the Kane pass and the matrix
    // route of eq. (22) (form M(s), C, g, R, Ṙq̇; then M̄q̈ + C̄q̇ + Ḡ).
    {
        let mut g = c.benchmark_group("inverse_dynamics");
        for (set, states) in &sets {
            g.bench_function(format!("kane/{set}"), |b| {
                let mut cy = Cycle::new(states);
                b.iter(|| {
                    let st = black_box(cy.next());
                    black_box(arm.inverse_dynamics(&st.q, &st.qd, &st.qdd))
                })
            });
            g.bench_function(format!("matrix/{set}"), |b| {
                let mut cy = Cycle::new(states);
                b.iter(|| {
                    let st = black_box(cy.next());
                    black_box(arm.projected(&st.q, &st.qd).map(|p| p.tau(&st.qdd)))
                })
            });
        }
        g.finish();
    }
    per_call(c, "forward_dynamics", "cholesky", &sets, |st| arm.forward_dynamics(&st.q, &st.qd, &st.tau));
    per_call(c, "constraint_forces", "lambda", &sets, |st| arm.constraint_forces(&st.q, &st.qd, &st.qdd));
}

/// The arm's forward dynamics as an ODE right-hand side y = (q, q̇) under
/// the paper's forces.
fn rhs(arm: &Arm) -> impl FnMut(f64, &Y) -> Result<Y, hydroarm::Error> + '_ {
    move |t, y| {
        let (q, qd) = split(y);
        Ok(state(&qd, &arm.forward_dynamics(&q, &qd, &paper::forces(t))?))
    }
}

fn integrate<M: Measurement>(c: &mut Criterion<M>) {
    let arm = Arm::default();
    // One accepted Dormand–Prince step (adaptive, rtol 1e-8, atol 1e-10) from
    // each of 1024 random states, each stepper primed by one step so that
    // FSAL holds and a step costs 6 forward dynamics (a rejection, rare,
    // costs 6 more). The stepper is cloned (≈1.5 kB) before each step.
    let opts = Options::with_tolerances(1e-8, 1e-10);
    let mut f = rhs(&arm);
    let primed: Vec<Dopri5<6>> = inputs::random(&arm, 4096, 11)
        .iter()
        .filter_map(|st| {
            let mut s = Dopri5::new(0.0, state(&st.q, &st.qd), 10.0, &opts).ok()?;
            s.step(&mut f).ok()?;
            // Keep states whose next step succeeds too (not about to hit a dead point).
            s.clone().step(&mut f).ok()?;
            Some(s)
        })
        .take(1024)
        .collect();
    let mut g = c.benchmark_group("integrate");
    g.bench_function("rk45_step/random", |b| {
        let mut cy = Cycle::new(&primed);
        b.iter(|| {
            let mut s = black_box(cy.next()).clone();
            black_box(s.step(&mut f).is_ok());
            black_box(s.y()[0])
        })
    });
    // Cost of the clone alone, to subtract.
    g.bench_function("rk45_step/clone_only", |b| {
        let mut cy = Cycle::new(&primed);
        b.iter(|| black_box(black_box(cy.next()).clone()))
    });
    g.finish();

    // The paper's forward-dynamics case (MODEL.md §6) at rtol 1e-8: from
    // q(0) = (0, 0.1, 0.1), q̇(0) = 0 under the paper's forces over [0, 10] s;
    // it stops at loop 2's dead point at t ≈ 0.386 s.
    let (q0, qd0) = paper::fd_initial_state();
    let sim_opts = SimOptions::with_tolerances(1e-8, 1e-10);
    let sim = arm.simulate(paper_forces, (0.0, paper::T_END), q0, qd0, &sim_opts).unwrap();
    assert!(matches!(sim.status, SimStatus::Stopped { .. }), "{:?}", sim.status);
    eprintln!(
        "paper forward-dynamics case: {} after {} steps ({} rejected), {} evaluations",
        sim.status, sim.n_accepted, sim.n_rejected, sim.nfev
    );
    let mut g = c.benchmark_group("paper_forward_dynamics");
    g.bench_function("simulate_rtol1e-8", |b| {
        b.iter(|| black_box(arm.simulate(paper_forces, black_box((0.0, paper::T_END)), q0, qd0, &sim_opts)))
    });
    g.finish();
}

/// 10⁶ inverse dynamics in one thread, into a preallocated output: what a
/// batch analysis costs per state once the call overhead of a per-call
/// benchmark is gone.
fn batch<M: Measurement>(c: &mut Criterion<M>) {
    const N: usize = 1_000_000;
    let arm = Arm::default();
    let base = inputs::random(&arm, 4096, 7);
    // Three (N, 3) arrays, as a batch caller (or the Python module) holds them.
    let q: Vec<Vector3> = (0..N).map(|i| base[i % base.len()].q).collect();
    let qd: Vec<Vector3> = (0..N).map(|i| base[i % base.len()].qd).collect();
    let qdd: Vec<Vector3> = (0..N).map(|i| base[i % base.len()].qdd).collect();
    let mut out = vec![Vector3::zeros(); N];
    let mut g = c.benchmark_group("batch");
    g.sample_size(10).throughput(Throughput::Elements(N as u64));
    g.bench_function("inverse_dynamics_1e6", |b| {
        b.iter(|| {
            let (q, qd, qdd) = black_box((&q, &qd, &qdd));
            for (i, o) in out.iter_mut().enumerate() {
                *o = arm.inverse_dynamics(&q[i], &qd[i], &qdd[i]).unwrap_or_else(|_| Vector3::repeat(f64::NAN));
            }
            black_box(&mut out);
        })
    });
    g.finish();
}

fn config() -> Criterion {
    Criterion::default().warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3)).sample_size(50)
}

fn all<M: Measurement>(c: &mut Criterion<M>) {
    kinematics(c);
    inverse_kinematics(c);
    mass_matrix(c);
    dynamics(c);
    integrate(c);
    batch(c);
}

fn main() {
    if std::env::var("HYDROARM_BENCH_CLOCK").is_ok_and(|v| v == "cpu") {
        let mut c = config().with_measurement(cpu_time::ThreadCpuTime).configure_from_args();
        all(&mut c);
        c.final_summary();
    } else {
        let mut c = config().with_measurement(WallTime).configure_from_args();
        all(&mut c);
        c.final_summary();
    }
}

/// A criterion measurement of the calling thread's CPU time.
mod cpu_time {
    use criterion::measurement::{Measurement, ValueFormatter, WallTime};

    pub struct ThreadCpuTime;

    #[cfg(target_os = "linux")]
    fn now_ns() -> u64 {
        #[repr(C)]
        struct Timespec {
            tv_sec: i64,
            tv_nsec: i64,
        }
        unsafe extern "C" {
            fn clock_gettime(clock: i32, ts: *mut Timespec) -> i32;
        }
        const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
        let mut ts = Timespec { tv_sec: 0, tv_nsec: 0 };
        // SAFETY: clock_gettime writes one timespec into `ts`, which lives
        // for the call; the layout matches struct timespec on 64-bit Linux.
        let rc = unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut ts) };
        assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
        ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
    }

    #[cfg(not(target_os = "linux"))]
    fn now_ns() -> u64 {
        panic!("HYDROARM_BENCH_CLOCK=cpu is implemented for Linux only")
    }

    static WALL: WallTime = WallTime;

    impl Measurement for ThreadCpuTime {
        type Intermediate = u64;
        type Value = u64;
        fn start(&self) -> u64 {
            now_ns()
        }
        fn end(&self, t0: u64) -> u64 {
            now_ns() - t0
        }
        fn add(&self, a: &u64, b: &u64) -> u64 {
            a + b
        }
        fn zero(&self) -> u64 {
            0
        }
        fn to_f64(&self, v: &u64) -> f64 {
            *v as f64
        }
        /// Nanoseconds, formatted as wall time is.
        fn formatter(&self) -> &dyn ValueFormatter {
            WALL.formatter()
        }
    }
}
