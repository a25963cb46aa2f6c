//! Benchmark inputs shared by `benches/core.rs` and `examples/latency.rs`:
//! pre-generated states along the paper's path (MODEL.md §6) and random
//! states inside the stroke limits, so that no benchmark times one cached
//! input over and over.
//!
//! Deterministic (a fixed-seed SplitMix64) so that every run times the same
//! inputs. Every state is one the model accepts (inverse and forward
//! dynamics return `Ok`), i.e. outside both loops' dead-point margins.

#![allow(dead_code)]

use core::f64::consts::PI;
use hydroarm::{paper, Arm, Vector3, Vector7};

/// One state with everything a benchmark may need.
#[derive(Debug, Clone, Copy)]
pub struct State {
    pub q: Vector3,
    pub qd: Vector3,
    pub qdd: Vector3,
    /// Actuator forces for forward dynamics (N·m, N, N).
    pub tau: Vector3,
    /// s of the closed configuration at q.
    pub s: Vector7,
    /// End-effector position at q (an IK target).
    pub e: Vector3,
}

/// SplitMix64: tiny, fast, good enough for benchmark inputs.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

fn complete(arm: &Arm, q: Vector3, qd: Vector3, qdd: Vector3, tau: Vector3) -> Option<State> {
    arm.inverse_dynamics(&q, &qd, &qdd).ok()?;
    arm.forward_dynamics(&q, &qd, &tau).ok()?;
    let s = arm.closure(&q).ok()?.s();
    let e = arm.ee_position(&q).ok()?;
    Some(State { q, qd, qdd, tau, s, e })
}

/// `n` states evenly spaced in t ∈ [0, 10] s along the paper's
/// forward-kinematics / inverse-dynamics path (q̇ constant, q̈ = 0), with the
/// paper's forward-dynamics forces at the same t.
pub fn paper_path(arm: &Arm, n: usize) -> Vec<State> {
    (0..n)
        .filter_map(|i| {
            let t = paper::T_END * i as f64 / (n - 1).max(1) as f64;
            let (q, qd, qdd) = paper::fk_inputs(t);
            complete(arm, q, qd, qdd, paper::forces(t))
        })
        .collect()
}

/// `n` random states: θ1 in the slew range, d4 ∈ [0.1, 0.29], d7 ∈ [0.1, 0.39]
/// (inside the stroke limits, short of loop 1's dead point at d4 = 0.3),
/// rates up to 1 rad/s and 0.2 m/s, accelerations up to 5 rad/s² and
/// 1 m/s², forces up to 100 N·m and 3 kN. States inside a dead-point margin
/// are redrawn.
pub fn random(arm: &Arm, n: usize, seed: u64) -> Vec<State> {
    let mut rng = Rng::new(seed);
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let q = Vector3::new(rng.uniform(-5.0 * PI / 6.0, 5.0 * PI / 6.0), rng.uniform(0.1, 0.29), rng.uniform(0.1, 0.39));
        let qd = Vector3::new(rng.uniform(-1.0, 1.0), rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
        let qdd = Vector3::new(rng.uniform(-5.0, 5.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
        let tau = Vector3::new(rng.uniform(-100.0, 100.0), rng.uniform(0.0, 3000.0), rng.uniform(0.0, 3000.0));
        if let Some(st) = complete(arm, q, qd, qdd, tau) {
            out.push(st);
        }
    }
    out
}

/// The two input sets every per-call benchmark runs on: (name, states).
pub fn sets(arm: &Arm) -> [(&'static str, Vec<State>); 2] {
    [("path", paper_path(arm, 1024)), ("random", random(arm, 1024, 0x6879_6472_6f61_726d))]
}

/// Cycles through a set of inputs: `next()` costs an increment and a mask.
pub struct Cycle<'a, T> {
    items: &'a [T],
    i: usize,
}

impl<'a, T> Cycle<'a, T> {
    /// `items.len()` must be a power of two.
    pub fn new(items: &'a [T]) -> Self {
        assert!(items.len().is_power_of_two(), "input sets are powers of two long");
        Cycle { items, i: 0 }
    }
    #[inline(always)]
    pub fn next(&mut self) -> &'a T {
        let x = &self.items[self.i & (self.items.len() - 1)];
        self.i = self.i.wrapping_add(1);
        x
    }
}
