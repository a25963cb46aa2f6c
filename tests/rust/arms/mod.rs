//! The arms every general check runs on — the presets and random arms
//! of the class (docs/model.md) — and what the checks share: a seeded
//! PRNG, random states, error measures, Richardson differences and a
//! recorder of the worst error of a check (printed under `--nocapture`).
//! [`random`] builds the random arms, [`geometry`] is an independent
//! planar model of any arm of the class.
#![allow(dead_code)]

pub mod geometry;
pub mod random;

use hydroarm::{Arm, Coords};

/// [`crate::common::Rng`] (xorshift64*: deterministic, no crate, the same
/// states on every run), seeded through SplitMix64 so that nearby seeds
/// give unrelated streams, with the draws the general checks add.
#[derive(Debug, Clone)]
pub struct Rng(crate::common::Rng);

impl std::ops::Deref for Rng {
    type Target = crate::common::Rng;
    fn deref(&self) -> &Self::Target {
        &self.0
    }
}

impl std::ops::DerefMut for Rng {
    fn deref_mut(&mut self) -> &mut Self::Target {
        &mut self.0
    }
}

impl Rng {
    pub fn new(seed: u64) -> Self {
        // SplitMix64 once (common's Rng::new keeps a nonzero state).
        let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        Rng(crate::common::Rng::new(z ^ (z >> 31)))
    }
    /// True with probability p.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
    /// Uniform in 0..n.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    /// ±1.
    pub fn sign(&mut self) -> f64 {
        if self.chance(0.5) { 1.0 } else { -1.0 }
    }
}

/// `HYDROARM_FULL=1`: the full counts (≥ 1000 states per random arm).
pub fn full() -> bool {
    std::env::var("HYDROARM_FULL").is_ok_and(|v| v == "1")
}

/// max_i |a_i − b_i| / max(max_i |b_i|, floor): the error relative to the
/// reference vector's size, with a floor for vectors that are (near) zero.
pub fn rel_err(a: &[f64], b: &[f64], floor: f64) -> f64 {
    assert_eq!(a.len(), b.len(), "lengths differ");
    let scale = b.iter().fold(floor, |m, x| m.max(x.abs()));
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale
}

/// Largest |a_i − b_i|.
pub fn abs_err(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "lengths differ");
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// The worst error of one check over many cases, with the case it came
/// from; `finish` prints it (seen only under `--nocapture`) and asserts the
/// tolerance, so a failure names the worst case.
pub struct Worst {
    what: &'static str,
    tol: f64,
    pub max: f64,
    at: String,
    pub count: usize,
}

impl Worst {
    pub fn new(what: &'static str, tol: f64) -> Self {
        Worst { what, tol, max: 0.0, at: String::new(), count: 0 }
    }
    /// Records one error; `at` is only formatted when it is a new worst.
    pub fn add(&mut self, err: f64, at: impl FnOnce() -> String) {
        self.count += 1;
        if !(err <= self.max) {
            self.max = err;
            self.at = at();
        }
    }
    /// Prints the worst error and fails if it exceeds the tolerance (NaN
    /// fails too).
    pub fn finish(&self) {
        println!("[general] {:<58} worst {:9.3e}  tol {:7.1e}  checks {:>7}", self.what, self.max, self.tol, self.count);
        assert!(self.count > 0, "{}: nothing was checked", self.what);
        assert!(self.max <= self.tol, "{}: worst error {:e} > tolerance {:e} at {}", self.what, self.max, self.tol, self.at);
    }
}

/// One arm under test.
pub struct Case {
    pub name: String,
    pub arm: Arm,
    /// Whether it is a preset (presets get the full counts).
    pub preset: bool,
}

/// The presets, built.
pub fn presets() -> Vec<Case> {
    hydroarm::presets::NAMES
        .iter()
        .map(|n| Case { name: n.to_string(), arm: Arm::preset(n).unwrap_or_else(|e| panic!("preset {n}: {e}")), preset: true })
        .collect()
}

/// The presets and the random arms of [`random::random_arms`].
pub fn all_cases() -> Vec<Case> {
    let mut v = presets();
    for (i, r) in random::random_arms().iter().enumerate() {
        v.push(Case { name: format!("random#{i} ({})", r.summary), arm: r.arm.clone(), preset: false });
    }
    v
}

/// The range q_i is drawn from: the coordinate's limits (for an unlimited
/// slew [−π, π]); for an arm that allows a partial assembly domain (the
/// paper's), the stroke limits intersected with the loop's assembly
/// domain.
pub fn draw_range(arm: &Arm, i: usize) -> (f64, f64) {
    let (lo, hi) = arm.coordinate_limits(i).unwrap();
    if arm.slews() && i == 0 {
        return (if lo.is_finite() { lo } else { -std::f64::consts::PI }, if hi.is_finite() { hi } else { std::f64::consts::PI });
    }
    let k = i - arm.slews() as usize;
    match arm.assembly_domain(k) {
        Some((a, b)) if arm.description().allow_partial_assembly && a < hi && b > lo => (lo.max(a), hi.min(b)),
        _ => (lo, hi),
    }
}

/// A random q inside the limits where every triangle has |sin μ| ≥
/// `min_sin` (well away from the dead points, so that differences and
/// conditioning stay clean); `None` after 200 tries.
pub fn random_q(arm: &Arm, rng: &mut Rng, min_sin: f64) -> Option<Coords> {
    random_q_inside(arm, rng, min_sin, 0.0)
}

/// As [`random_q`], each stroke at least `frac` of its range inside its
/// limits.
pub fn random_q_inside(arm: &Arm, rng: &mut Rng, min_sin: f64, frac: f64) -> Option<Coords> {
    let n = arm.n();
    for _ in 0..200 {
        let mut q = Coords::zeros(n);
        for i in 0..n {
            let (lo, hi) = draw_range(arm, i);
            let f = if arm.slews() && i == 0 { 0.0 } else { frac * (hi - lo) };
            q[i] = rng.uniform(lo + f, hi - f);
        }
        if let Ok(cl) = arm.closure(&q)
            && cl.dead_point.is_none()
            && cl.sin_mu.iter().all(|s| s.abs() >= min_sin)
        {
            return Some(q);
        }
    }
    None
}

/// Random rates: slew ±1 rad/s, strokes ±0.2 m/s (times `scale`).
pub fn random_qd(arm: &Arm, rng: &mut Rng, scale: f64) -> Coords {
    let mut v = Coords::zeros(arm.n());
    for i in 0..arm.n() {
        v[i] = scale * if arm.slews() && i == 0 { rng.uniform(-1.0, 1.0) } else { rng.uniform(-0.2, 0.2) };
    }
    v
}

/// Random accelerations: slew ±2 rad/s², strokes ±0.5 m/s².
pub fn random_qdd(arm: &Arm, rng: &mut Rng) -> Coords {
    let mut v = Coords::zeros(arm.n());
    for i in 0..arm.n() {
        v[i] = if arm.slews() && i == 0 { rng.uniform(-2.0, 2.0) } else { rng.uniform(-0.5, 0.5) };
    }
    v
}

/// Central difference refined once by Richardson extrapolation:
/// (4 D(h/2) − D(h)) / 3, error O(h⁴). `f` returns a vector.
pub fn richardson(f: &mut dyn FnMut(f64) -> Vec<f64>, h: f64) -> Vec<f64> {
    let d = |f: &mut dyn FnMut(f64) -> Vec<f64>, h: f64| -> Vec<f64> {
        let (p, m) = (f(h), f(-h));
        p.iter().zip(&m).map(|(a, b)| (a - b) / (2.0 * h)).collect()
    };
    let d1 = d(f, h);
    let d2 = d(f, 0.5 * h);
    d2.iter().zip(&d1).map(|(a, b)| (4.0 * a - b) / 3.0).collect()
}

/// Wraps an angle difference into (−π, π].
pub fn wrap(a: f64) -> f64 {
    hydroarm::check_route::wrap_angle(a)
}

/// A length scale of the arm: the sum of its named points' distances from
/// their frames' origins (m), at least 1.
pub fn arm_size(arm: &hydroarm::Arm) -> f64 {
    let d = arm.description();
    let s: f64 = d.links.iter().flat_map(|l| l.points.values()).map(|p| p[0].hypot(p[1])).sum::<f64>()
        + d.base.points.values().map(|p| p[0].hypot(p[1])).sum::<f64>();
    s.max(1.0)
}

/// Random actuator forces of the size of the holding forces (and a slew
/// torque of the size of the slew's inertia).
pub fn random_tau(arm: &Arm, q: &[f64], rng: &mut Rng) -> Coords {
    let g = arm.gravity(q).unwrap();
    let m = arm.mass_matrix(q).unwrap();
    let scale = g.iter().fold(1.0f64, |a, x| a.max(x.abs()));
    let mut tau = g;
    for i in 0..arm.n() {
        tau[i] += if arm.slews() && i == 0 { m[(0, 0)] * rng.uniform(-2.0, 2.0) } else { 0.5 * scale * rng.uniform(-1.0, 1.0) };
    }
    tau
}
