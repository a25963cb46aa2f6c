//! Latency profile of inverse and forward dynamics (issue 7): each of 10⁶
//! calls timed on its own, printed as median, p99, p99.9 and max (ns).
//!
//!     cargo run --release --example latency              # 10⁶ calls each
//!     cargo run --release --example latency -- 100000    # fewer calls
//!     cargo run --release --example latency -- 1000 id   # only inverse dynamics (for callgrind)
//!
//! Timer: `std::time::Instant` (clock_gettime through the vDSO; on a machine
//! whose clock source is the TSC that is two `rdtsc` reads and some
//! arithmetic). Its own cost is measured the same way, on an empty region,
//! and printed first; the percentiles are raw (timer included), with the
//! median of the empty region as the figure to subtract. A control loop pays
//! exactly such raw latencies, which is why no `rdtsc` trickery is used.
//!
//! Inputs cycle through 4096 random states inside the stroke limits
//! (`benches/inputs.rs`); results are black_boxed and checked to be `Ok`.

use hydroarm::{Arm, Vector3};
use std::hint::black_box;
use std::time::Instant;

#[path = "../benches/inputs.rs"]
mod inputs;

/// Times `n` calls of `f(i)` one by one; returns the sorted durations (ns).
fn profile(n: usize, mut f: impl FnMut(usize)) -> Vec<u64> {
    // Warm-up: caches, branch predictors, CPU frequency.
    for i in 0..n.min(100_000) {
        f(i);
    }
    let mut ns = vec![0u64; n];
    for (i, slot) in ns.iter_mut().enumerate() {
        let t0 = Instant::now();
        f(i);
        *slot = t0.elapsed().as_nanos() as u64;
    }
    ns.sort_unstable();
    ns
}

fn pct(sorted: &[u64], p: f64) -> u64 {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i]
}

fn report(name: &str, sorted: &[u64]) {
    let mean = sorted.iter().sum::<u64>() as f64 / sorted.len() as f64;
    println!(
        "{name:<20} {:>8} {:>8.1} {:>8} {:>8} {:>8} {:>9}",
        sorted.len(),
        mean,
        pct(sorted, 0.5),
        pct(sorted, 0.99),
        pct(sorted, 0.999),
        sorted[sorted.len() - 1]
    );
}

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().map(|a| a.parse().expect("first argument: number of calls")).unwrap_or(1_000_000);
    let only = args.next();
    let run = |what: &str| only.as_deref().map_or(true, |o| o == what);

    let arm = Arm::default();
    let states = inputs::random(&arm, 4096, 0x6c61_7465_6e63_79);
    let mask = states.len() - 1;

    println!("calls per profile: {n}; inputs: {} random states, cycled", states.len());
    println!("{:<20} {:>8} {:>8} {:>8} {:>8} {:>8} {:>9}", "ns per call", "calls", "mean", "median", "p99", "p99.9", "max");
    if run("timer") || only.is_none() {
        report("timer (empty)", &profile(n, |i| {
            black_box(i);
        }));
    }
    if run("id") {
        let mut failed = 0usize;
        let ns = profile(n, |i| {
            let st = black_box(&states[i & mask]);
            let r = black_box(arm.inverse_dynamics(&st.q, &st.qd, &st.qdd));
            failed += r.is_err() as usize;
        });
        assert_eq!(failed, 0, "inverse dynamics failed on a benchmark state");
        report("inverse_dynamics", &ns);
    }
    if run("fd") {
        let mut failed = 0usize;
        let ns = profile(n, |i| {
            let st = black_box(&states[i & mask]);
            let r = black_box(arm.forward_dynamics(&st.q, &st.qd, &st.tau));
            failed += r.is_err() as usize;
        });
        assert_eq!(failed, 0, "forward dynamics failed on a benchmark state");
        report("forward_dynamics", &ns);
    }
    // For callgrind: the same calls, untimed, so that an instruction count
    // per call is (total of the run) / n without the timer's share.
    if only.as_deref() == Some("id-untimed") {
        let mut acc = Vector3::zeros();
        for i in 0..n {
            let st = &states[i & mask];
            acc += black_box(arm.inverse_dynamics(black_box(&st.q), &st.qd, &st.qdd)).unwrap();
        }
        println!("checksum {:e}", acc.sum());
    }
    if only.as_deref() == Some("fd-untimed") {
        let mut acc = Vector3::zeros();
        for i in 0..n {
            let st = &states[i & mask];
            acc += black_box(arm.forward_dynamics(black_box(&st.q), &st.qd, &st.tau)).unwrap();
        }
        println!("checksum {:e}", acc.sum());
    }
}
