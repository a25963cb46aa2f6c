//! criterion benchmarks of hydroarm's core (issue 7). Run, e.g.:
//!
//!     cargo bench --bench core -- --warm-up-time 1 --measurement-time 3
//!
//! Every per-call benchmark runs on two pre-generated input sets of 1024
//! states each (`benches/inputs.rs`): along the paper's path and random
//! inside the stroke limits, cycled through one per iteration; inputs and
//! results go through `std::hint::black_box`. `benches/README.md` records
//! the results.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use hydroarm::{Arm, Vector3};
use std::hint::black_box;
use std::time::Duration;

#[path = "inputs.rs"]
mod inputs;
use inputs::{Cycle, State};

/// Benchmarks `f` on each input set as `group/<name>/<set>`.
fn per_call<R>(c: &mut Criterion, group: &str, name: &str, sets: &[(&str, Vec<State>)], f: impl Fn(&State) -> R) {
    let mut g = c.benchmark_group(group);
    for (set, states) in sets {
        g.bench_function(format!("{name}/{set}"), |b| {
            let mut cy = Cycle::new(states);
            b.iter(|| black_box(f(black_box(cy.next()))))
        });
    }
    g.finish();
}

fn kinematics(c: &mut Criterion) {
    let arm = Arm::default();
    let sets = inputs::sets(&arm);
    per_call(c, "closure", "closed_form", &sets, |st| arm.closure(&st.q));
    per_call(c, "forward_kinematics", "ee_position", &sets, |st| arm.ee_position(&st.q));
    per_call(c, "forward_kinematics", "pose", &sets, |st| arm.pose(&st.q));
    per_call(c, "jacobian", "ee_jacobian", &sets, |st| arm.ee_jacobian(&st.q));
}

fn mass_matrix(c: &mut Criterion) {
    let arm = Arm::default();
    let sets = inputs::sets(&arm);
    per_call(c, "mass_matrix", "projected_mbar", &sets, |st| arm.mass_matrix(&st.q));
    per_call(c, "mass_matrix", "full_m_of_s", &sets, |st| arm.mass_matrix_full(&st.s));
}

fn dynamics(c: &mut Criterion) {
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

/// 10⁶ inverse dynamics in one thread, into a preallocated output: what a
/// batch analysis costs per state once the call overhead of a per-call
/// benchmark is gone.
fn batch(c: &mut Criterion) {
    const N: usize = 1_000_000;
    let arm = Arm::default();
    let base = inputs::random(&arm, 4096, 7);
    let states: Vec<State> = (0..N).map(|i| base[i % base.len()]).collect();
    let mut out = vec![Vector3::zeros(); N];
    let mut g = c.benchmark_group("batch");
    g.sample_size(10).throughput(Throughput::Elements(N as u64));
    g.bench_function("inverse_dynamics_1e6", |b| {
        b.iter(|| {
            for (st, o) in black_box(&states).iter().zip(out.iter_mut()) {
                *o = arm.inverse_dynamics(&st.q, &st.qd, &st.qdd).unwrap_or_else(|_| Vector3::repeat(f64::NAN));
            }
            black_box(&mut out);
        })
    });
    g.finish();
}

fn config() -> Criterion {
    Criterion::default().warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3)).sample_size(50)
}

criterion_group! { name = kin; config = config(); targets = kinematics }
criterion_group! { name = mass; config = config(); targets = mass_matrix }
criterion_group! { name = dyn_; config = config(); targets = dynamics }
criterion_group! { name = bat; config = config(); targets = batch }
criterion_main!(kin, mass, dyn_, bat);
