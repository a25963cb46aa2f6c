//! criterion benchmarks of hydroarm's core, for every preset
//! (`hydroarm::presets::NAMES`). Run, e.g.:
//!
//!     cargo bench -p hydroarm-benches --bench core -- --warm-up-time 1 --measurement-time 3
//!     cargo bench -p hydroarm-benches --bench core -- --warm-up-time 1 --measurement-time 3 compact-excavator   # one preset
//!     cargo bench -p hydroarm-benches --bench core -- --warm-up-time 1 --measurement-time 3 'dynamics/.*/inverse'
//!     HYDROARM_BENCH_CLOCK=cpu cargo bench -p hydroarm-benches --bench core    # thread CPU time
//!     python3 benches/criterion_medians.py                 # medians, a table per preset
//!
//! Benchmarks are named `group/<preset>/<what>[/<set>]`.
//!
//! `HYDROARM_BENCH_CLOCK=cpu` (Linux) measures the benchmark thread's CPU
//! time (`CLOCK_THREAD_CPUTIME_ID`) instead of wall-clock time: on a shared,
//! oversubscribed machine the time the thread spends descheduled then does
//! not count (caches and the branch predictor are still shared, so the
//! numbers are not noise-free).
//!
//! Every per-call benchmark cycles through pre-generated input sets of 1024
//! states each (`benches/inputs.rs`): random inside the arm's stroke limits
//! and outside its dead-point margins, and for the paper's arm also along
//! the paper's path; inputs and results go through `std::hint::black_box`.
//! `benches/README.md` records the results.

use criterion::measurement::{Measurement, WallTime};
use criterion::{BenchmarkGroup, Criterion, Throughput};
use hydroarm::integrate::{Dopri5, Options};
use hydroarm::paper::force_law;
use hydroarm::simulate::{split, state, SimOptions, SimStatus, State as Y};
use hydroarm::integrate::Method;
use hydroarm::{paper, presets, Arm, Command, Coords, ValveSimOptions, Vector3};
use std::hint::black_box;
use std::time::Duration;

#[path = "inputs.rs"]
mod inputs;
use inputs::{Cycle, State};

/// One preset with its inputs.
struct Bench {
    name: &'static str,
    arm: Arm,
    sets: Vec<(&'static str, Vec<State>)>,
}

impl Bench {
    fn new(name: &'static str) -> Self {
        let arm = Arm::preset(name).expect("presets build");
        let sets = inputs::sets(&arm, name);
        Bench { name, arm, sets }
    }

    /// Benchmarks `f` on each input set as `group/<preset>/<what>/<set>`.
    fn per_call<M: Measurement, R>(&self, g: &mut BenchmarkGroup<'_, M>, what: &str, f: impl Fn(&Arm, &State) -> R) {
        for (set, states) in &self.sets {
            g.bench_function(format!("{}/{what}/{set}", self.name), |b| {
                let mut cy = Cycle::new(states);
                b.iter(|| black_box(f(&self.arm, black_box(cy.next()))))
            });
        }
    }
}

fn kinematics<M: Measurement>(c: &mut Criterion<M>, p: &Bench) {
    let mut g = c.benchmark_group("kinematics");
    p.per_call(&mut g, "closure", |arm, st| arm.closure(&st.q));
    p.per_call(&mut g, "ee_position", |arm, st| arm.ee_position(&st.q));
    p.per_call(&mut g, "pose", |arm, st| arm.pose(&st.q));
    p.per_call(&mut g, "ee_jacobian", |arm, st| arm.ee_jacobian(&st.q));
    g.finish();
}

fn inverse_kinematics<M: Measurement>(c: &mut Criterion<M>, p: &Bench) {
    let mut g = c.benchmark_group("inverse_kinematics");
    // All solutions (both sides of the slew axis, both elbows, every
    // four-bar branch): `ik` for one or two links, `ik_with_pitch` for three
    // (closed form through the wrist); and the branch-continuing solution
    // from a nearby previous q, as a path follower calls it.
    let all = if p.arm.links() >= 3 { "ik_with_pitch" } else { "ik" };
    p.per_call(&mut g, all, |arm, st| inputs::ik_all(arm, &st.e, st.pitch));
    p.per_call(&mut g, "ik_near", |arm, st| arm.ik_near(&st.e, inputs::ik_pitch(arm, st.pitch), &st.q_prev));
    if p.name == "my-hoan-2019" {
        // The paper's IK case: 1001 points of its closed-form E(t), t ∈ [0, 10] s.
        let targets: Vec<Vector3> = (0..=1000).map(|k| paper::ik_path(0.01 * k as f64)).collect();
        let mut out = vec![Coords::zeros(3); targets.len()];
        g.throughput(Throughput::Elements(targets.len() as u64));
        g.bench_function(format!("{}/ik_path_paper_1001", p.name), |b| {
            b.iter(|| {
                p.arm.ik_path(black_box(&targets), None, None, &mut out).unwrap();
                black_box(&out);
            })
        });
    }
    g.finish();
}

fn dynamics<M: Measurement>(c: &mut Criterion<M>, p: &Bench) {
    let mut g = c.benchmark_group("dynamics");
    p.per_call(&mut g, "mass_matrix", |arm, st| arm.mass_matrix(&st.q));
    // The fast route (recursive Newton–Euler over the loops' local trees)
    // and, beside it, the check route: form M(s), C ṡ, g, Φs, R, Ṙq̇ as
    // heap matrices and multiply them out (paper eq. (22)), then τ.
    p.per_call(&mut g, "inverse_dynamics", |arm, st| arm.inverse_dynamics(&st.q, &st.qd, &st.qdd));
    p.per_call(&mut g, "projected_tau", |arm, st| arm.projected(&st.q, &st.qd).map(|pr| pr.tau(&st.qdd)));
    p.per_call(&mut g, "forward_dynamics", |arm, st| arm.forward_dynamics(&st.q, &st.qd, &st.tau));
    p.per_call(&mut g, "constraint_forces", |arm, st| arm.constraint_forces(&st.q, &st.qd, &st.qdd));
    g.finish();
    // Exact derivatives (docs/model.md §13): one dual pass, beside one
    // inverse-dynamics call of the group above.
    let mut g = c.benchmark_group("derivatives");
    p.per_call(&mut g, "inverse_dynamics_derivatives", |arm, st| arm.inverse_dynamics_derivatives(&st.q, &st.qd, &st.qdd));
    p.per_call(&mut g, "forward_dynamics_derivatives", |arm, st| arm.forward_dynamics_derivatives(&st.q, &st.qd, &st.tau));
    g.finish();
}

/// The force law of the RK45-step benchmark: the paper's forces for the
/// paper's arm (as the paper's forward-dynamics case), the state's τ held
/// constant for the others.
fn step_force(p: &Bench, t: f64, tau: &Coords) -> Coords {
    if p.name == "my-hoan-2019" {
        let f = paper::forces(t);
        Coords::from([f[0], f[1], f[2]])
    } else {
        *tau
    }
}

fn integrate<M: Measurement>(c: &mut Criterion<M>, p: &Bench) {
    let arm = &p.arm;
    let n = arm.n();
    // One accepted Dormand–Prince step (adaptive, rtol 1e-8, atol 1e-10) on
    // y = (q, q̇) in the simulation's fixed-capacity state (14 entries, 2n
    // used), from each of 1024 random states, each stepper primed by one
    // step so that FSAL holds and a step costs 6 forward dynamics (a
    // rejection, rare, costs 6 more). The stepper is cloned before each step
    // (`rk45_step_clone_only` is that clone alone).
    let mut opts = Options::with_tolerances(1e-8, 1e-10);
    opts.state_len = Some(2 * n);
    let rhs = |tau: &Coords| {
        let tau = *tau;
        move |t: f64, y: &Y| -> Result<Y, hydroarm::Error> {
            let (q, qd) = split(y, n);
            Ok(state(&qd, &arm.forward_dynamics(&q, &qd, &step_force(p, t, &tau))?))
        }
    };
    let primed: Vec<(Dopri5<14>, Coords)> = inputs::random(arm, 4096, 11)
        .iter()
        .filter_map(|st| {
            let mut f = rhs(&st.tau);
            let mut s = Dopri5::new(0.0, state(&st.q, &st.qd), 10.0, &opts).ok()?;
            s.step(&mut f).ok()?;
            // Keep states whose next step succeeds too (not about to hit a dead point).
            s.clone().step(&mut f).ok()?;
            Some((s, st.tau))
        })
        .take(1024)
        .collect();
    assert_eq!(primed.len(), 1024, "{}: too few primed steppers", p.name);
    let mut g = c.benchmark_group("integrate");
    g.bench_function(format!("{}/rk45_step/random", p.name), |b| {
        let mut cy = Cycle::new(&primed);
        b.iter(|| {
            let (s, tau) = black_box(cy.next());
            let mut s = s.clone();
            black_box(s.step(&mut rhs(tau)).is_ok());
            black_box(s.y()[0])
        })
    });
    g.bench_function(format!("{}/rk45_step_clone_only/random", p.name), |b| {
        let mut cy = Cycle::new(&primed);
        b.iter(|| black_box(black_box(cy.next()).0.clone()))
    });
    if p.name == "my-hoan-2019" {
        // The same steps in a state of exactly 2n = 6 entries, as the old
        // one-arm bench stepped: what the fixed capacity costs the stepper.
        let opts6 = Options::with_tolerances(1e-8, 1e-10);
        let mut f6 = |t: f64, y: &hydroarm::nalgebra::SVector<f64, 6>| -> Result<_, hydroarm::Error> {
            let qdd = arm.forward_dynamics(&y.as_slice()[..3], &y.as_slice()[3..], &step_force(p, t, &Coords::zeros(3)))?;
            Ok(hydroarm::nalgebra::SVector::<f64, 6>::from_fn(|i, _| if i < 3 { y[3 + i] } else { qdd[i - 3] }))
        };
        let primed6: Vec<Dopri5<6>> = inputs::random(arm, 4096, 11)
            .iter()
            .filter_map(|st| {
                let y0 = hydroarm::nalgebra::SVector::<f64, 6>::from_fn(|i, _| if i < 3 { st.q[i] } else { st.qd[i - 3] });
                let mut s = Dopri5::new(0.0, y0, 10.0, &opts6).ok()?;
                s.step(&mut f6).ok()?;
                s.clone().step(&mut f6).ok()?;
                Some(s)
            })
            .take(1024)
            .collect();
        g.bench_function(format!("{}/rk45_step_y6/random", p.name), |b| {
            let mut cy = Cycle::new(&primed6);
            b.iter(|| {
                let mut s = black_box(cy.next()).clone();
                black_box(s.step(&mut f6).is_ok());
                black_box(s.y()[0])
            })
        });
    }
    g.finish();
}

/// The simulation benchmarked for a preset.
fn simulation<M: Measurement>(c: &mut Criterion<M>, p: &Bench) {
    let arm = &p.arm;
    let opts = SimOptions::with_tolerances(1e-8, 1e-10);
    let mut g = c.benchmark_group("simulate");
    if p.name == "my-hoan-2019" {
        // The paper's forward-dynamics case (docs/model.md §9) at rtol 1e-8:
        // from q(0) = (0, 0.1, 0.1), q̇(0) = 0 under the paper's forces over
        // [0, 10] s; it stops at loop 2's dead point at t ≈ 0.386 s. The
        // paper's arm has no end stops (its strokes fall through d_min), so
        // the cushions are off here, as in the paper.
        let opts = SimOptions { end_stops: false, ..opts };
        let (q0, qd0) = paper::fd_initial_state();
        let sim = arm.simulate(force_law, (0.0, paper::T_END), &q0, &qd0, &opts).unwrap();
        assert!(
            matches!(&sim.status, SimStatus::Stopped { name, t, .. } if name == "loop2_dead_point" && (t - 0.3863).abs() < 1e-3),
            "{:?}",
            sim.status
        );
        eprintln!(
            "{}: paper forward-dynamics case: {} after {} steps ({} rejected), {} evaluations",
            p.name, sim.status, sim.n_accepted, sim.n_rejected, sim.nfev
        );
        g.bench_function(format!("{}/paper_fd_case_rtol1e-8", p.name), |b| {
            b.iter(|| black_box(arm.simulate(force_law, black_box((0.0, paper::T_END)), &q0, &qd0, &opts)))
        });
    } else {
        // 2 s from rest at mid-stroke, slew angle 0, under the holding
        // forces there (held constant) plus a slew torque of 0.1 rad/s²
        // times the slew's inertia M̄₁₁: the arm slews 0.2 rad and, as the
        // centrifugal forces grow, drifts slowly off its holding pose. End
        // stops on (the default; the strokes stay well inside their travel,
        // so they only cost their evaluation).
        let (q0, qd0, tau) = hold_and_slew(arm);
        let force = |_t: f64, _q: &Coords, _qd: &Coords| Ok::<_, core::convert::Infallible>(tau);
        let sim = arm.simulate(force, (0.0, 2.0), &q0, &qd0, &opts).unwrap();
        assert!(matches!(sim.status, SimStatus::Completed), "{}: {:?}", p.name, sim.status);
        eprintln!(
            "{}: hold-and-slew case: {} after {} steps ({} rejected), {} evaluations; q(2 s) = {:?}",
            p.name, sim.status, sim.n_accepted, sim.n_rejected, sim.nfev, sim.q_final
        );
        g.bench_function(format!("{}/hold_and_slew_2s_rtol1e-8", p.name), |b| {
            b.iter(|| black_box(arm.simulate(force, black_box((0.0, 2.0)), &q0, &qd0, &opts)))
        });
    }
    g.finish();
}

/// The hold-and-slew case of a slewing arm: q0 (slew 0, strokes at
/// mid-travel), q̇0 = 0 and τ = Ḡ(q0) with τ₁ = 0.1 rad/s² · M̄₁₁(q0).
fn hold_and_slew(arm: &Arm) -> (Coords, Coords, Coords) {
    let mut q0 = Coords::zeros(arm.n());
    for (i, x) in q0.iter_mut().enumerate().skip(arm.slews() as usize) {
        let (lo, hi) = arm.coordinate_limits(i).expect("i < n");
        *x = 0.5 * (lo + hi);
    }
    let mut tau = arm.gravity(&q0).expect("mid-travel is inside the assembly domain");
    if arm.slews() {
        tau[0] = 0.1 * arm.mass_matrix(&q0).expect("mid-travel")[(0, 0)];
    }
    (q0, Coords::zeros(arm.n()), tau)
}

/// 10⁶ inverse dynamics of the paper's arm in one thread, from three flat
/// (N, n) row-major arrays (as a batch caller, or the Python module, holds
/// them) into a preallocated flat output: what a batch analysis costs per
/// state once the call overhead of a per-call benchmark is gone.
fn batch<M: Measurement>(c: &mut Criterion<M>, p: &Bench) {
    const N: usize = 1_000_000;
    let arm = &p.arm;
    let n = arm.n();
    let base = inputs::random(arm, 4096, 7);
    let flat = |f: fn(&State) -> &Coords| -> Vec<f64> { (0..N).flat_map(|i| f(&base[i % base.len()]).to_vec()).collect() };
    let (q, qd, qdd) = (flat(|s| &s.q), flat(|s| &s.qd), flat(|s| &s.qdd));
    let mut out = vec![0.0; N * n];
    let mut g = c.benchmark_group("batch");
    g.sample_size(10).throughput(Throughput::Elements(N as u64));
    g.bench_function(format!("{}/inverse_dynamics_1e6", p.name), |b| {
        b.iter(|| {
            let (q, qd, qdd) = black_box((&q, &qd, &qdd));
            for (i, o) in out.chunks_exact_mut(n).enumerate() {
                let r = i * n..(i + 1) * n;
                match arm.inverse_dynamics(&q[r.clone()], &qd[r.clone()], &qdd[r]) {
                    Ok(tau) => o.copy_from_slice(&tau),
                    Err(_) => o.fill(f64::NAN),
                }
            }
            black_box(&mut out);
        })
    });
    g.finish();
}

/// The hydraulic layer: hydraulic inverse dynamics per call (next to the
/// rigid one of the `dynamics` group), and for the excavator one
/// valve-driven 10 s digging cycle with RK45 and with RODAS.
fn hydraulics<M: Measurement>(c: &mut Criterion<M>, p: &Bench) {
    let mut g = c.benchmark_group("hydraulics");
    p.per_call(&mut g, "hydraulic_inverse_dynamics", |arm, s| arm.hydraulic_inverse_dynamics(&s.q, &s.qd, &s.qdd));
    if p.name == "compact-excavator" {
        let arm = &p.arm;
        let q0 = [0.0, 0.2, 0.25, 0.2];
        let hold = arm.hydraulic_inverse_dynamics(&q0, &[0.0; 4], &[0.0; 4]).expect("a pose inside the travel");
        let y0 = arm.hydraulic_state(&q0, &[0.0; 4], hold.p_a(), hold.p_b(), None).expect("finite");
        let slew_inertia = arm.mass_matrix(&q0).expect("inside")[(0, 0)];
        let cycle = move |t: f64, _q: &Coords, _qd: &Coords, _pa: &[f64], _pb: &[f64]| Ok::<_, core::convert::Infallible>(digging_cycle(t, slew_inertia));
        g.sample_size(10);
        for method in [Method::Rk45, Method::Rodas4] {
            let opts = ValveSimOptions::default().method(method).t_eval((0..=100).map(|i| 0.1 * i as f64).collect());
            let t0 = std::time::Instant::now();
            let sim = arm.simulate_valves(cycle, (0.0, 10.0), &y0, &opts).expect("valid options");
            let wall = t0.elapsed();
            eprintln!(
                "{}: valve-driven 10 s digging cycle, {method:?}, rtol 1e-6: {} after {} steps ({} rejected), {} evaluations, {wall:.2?}; q(10 s) = {:?}",
                p.name, sim.status, sim.n_accepted, sim.n_rejected, sim.nfev, sim.q.last().map(|q| q.as_slice().to_vec())
            );
            g.bench_function(format!("{}/digging_cycle_10s_{method:?}", p.name), |b| {
                b.iter(|| black_box(arm.simulate_valves(cycle, black_box((0.0, 10.0)), &y0, &opts)))
            });
        }
    }
    g.finish();
}

/// Load charts and digging forces (docs/model.md §11): the capacity at a
/// pose and the digging force of the last cylinder, per call; for the
/// excavator also a 100 × 100 load chart (reach 0.5–5.5 m, height −3 to
/// 3.5 m over the front, the pitch free) on one thread.
fn charts<M: Measurement>(c: &mut Criterion<M>, p: &Bench) {
    let mut g = c.benchmark_group("charts");
    let last = p.arm.links() - 1;
    p.per_call(&mut g, "capacity_at_pose", |arm, s| arm.capacity_at_pose(&s.q));
    p.per_call(&mut g, "digging_force", |arm, s| arm.digging_force(&s.q, last, 1));
    if p.name == "compact-excavator" {
        let arm = &p.arm;
        let grid: Vec<(f64, f64)> = (0..100).flat_map(|i| (0..100).map(move |j| (0.5 + 5.0 * i as f64 / 99.0, -3.0 + 6.5 * j as f64 / 99.0))).collect();
        let reached = grid.iter().filter(|(r, h)| arm.lift_capacity(*r, *h, 0.0, None).is_ok()).count();
        eprintln!("{}: 100 x 100 load chart, {reached} of 10000 points reachable", p.name);
        g.sample_size(10);
        g.bench_function(format!("{}/load_chart_100x100", p.name), |b| {
            b.iter(|| {
                let mut sum = 0.0;
                for (r, h) in &grid {
                    sum += arm.lift_capacity(black_box(*r), black_box(*h), 0.0, None).map(|c| c.rated).unwrap_or(0.0);
                }
                black_box(sum)
            })
        });
    }
    g.finish();
}

/// The spools and the slew torque of a 10 s digging cycle of the compact
/// excavator (from rest at q = (0, 0.2, 0.25, 0.2)): boom down and stick in
/// (0–2.5 s), bucket curl (2.5–4 s), boom up (4–6 s), slew 0.5 rad/s² ×
/// M̄₁₁ out and back (6–8 s), bucket dump (8–10 s). Each spool opens and
/// closes along a half sine.
fn digging_cycle(t: f64, slew_inertia: f64) -> Command {
    let pulse = |a: f64, b: f64| if t > a && t < b { (std::f64::consts::PI * (t - a) / (b - a)).sin() } else { 0.0 };
    let mut c = Command::closed(3);
    c.spool[0] = -0.3 * pulse(0.0, 2.5) + 0.5 * pulse(4.0, 6.0);
    c.spool[1] = 0.4 * pulse(0.0, 2.5) - 0.2 * pulse(8.0, 10.0);
    c.spool[2] = 0.5 * pulse(2.5, 4.0) - 0.5 * pulse(8.0, 10.0);
    c.slew_torque = 0.5 * slew_inertia * (pulse(6.0, 7.0) - pulse(7.0, 8.0));
    c
}

fn config() -> Criterion {
    Criterion::default().warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3)).sample_size(50)
}

fn all<M: Measurement>(c: &mut Criterion<M>) {
    for name in presets::NAMES {
        let p = Bench::new(name);
        kinematics(c, &p);
        inverse_kinematics(c, &p);
        dynamics(c, &p);
        integrate(c, &p);
        simulation(c, &p);
        hydraulics(c, &p);
        charts(c, &p);
        if name == "my-hoan-2019" {
            batch(c, &p);
        }
    }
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
