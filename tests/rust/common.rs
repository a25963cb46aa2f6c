//! Helpers shared by the test modules.
#![allow(dead_code)]
use hydroarm::{Arm, Vector3};

/// A small deterministic PRNG (xorshift64*), so tests need no extra crate
/// and every run sees the same states.
pub struct Rng(pub u64);
impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.max(1))
    }
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

/// A random q inside the limits and at least `margin_sin` away from either
/// dead point (|sin μ| ≥ margin_sin).
pub fn random_q(arm: &Arm, rng: &mut Rng, margin_sin: f64) -> Vector3 {
    let p = arm.params();
    let (d4lo, d4hi) = arm.assembly_domain(hydroarm::Loop::One);
    let (d7lo, d7hi) = arm.assembly_domain(hydroarm::Loop::Two);
    loop {
        let q = Vector3::new(
            rng.uniform(p.theta1_min, p.theta1_max),
            rng.uniform(p.d4_min.max(d4lo), p.d4_max.min(d4hi)),
            rng.uniform(p.d7_min.max(d7lo), p.d7_max.min(d7hi)),
        );
        if let Ok(cl) = arm.closure(&q) {
            if cl.sin_mu.abs().min() >= margin_sin {
                return q;
            }
        }
    }
}

/// |a − b| ≤ tol · max(1, |a|, |b|) entrywise.
pub fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol * 1f64.max(x.abs()).max(y.abs()))
}

/// d/dt f(t) at t = 0 by central differences with one Richardson step
/// (error O(h⁴)), for vector-valued f.
pub fn deriv<const R: usize, const C: usize>(
    f: impl Fn(f64) -> nalgebra::SMatrix<f64, R, C>,
    h: f64,
) -> nalgebra::SMatrix<f64, R, C> {
    let c = |h: f64| (f(h) - f(-h)) / (2.0 * h);
    (c(h / 2.0) * 4.0 - c(h)) / 3.0
}

/// d²/dt² f(t) at t = 0 by second differences with one Richardson step.
pub fn deriv2<const R: usize, const C: usize>(
    f: impl Fn(f64) -> nalgebra::SMatrix<f64, R, C>,
    h: f64,
) -> nalgebra::SMatrix<f64, R, C> {
    let f0 = f(0.0);
    let c = |h: f64| (f(h) - f0 * 2.0 + f(-h)) / (h * h);
    (c(h / 2.0) * 4.0 - c(h)) / 3.0
}
