//! Helpers shared by the test modules.
#![allow(dead_code)]
use hydroarm::nalgebra::{DMatrix, DVector, SMatrix, SVector};
use hydroarm::{Arm, Coords, Dependent, FixedMat, Points, Vector3};

/// A small deterministic PRNG (xorshift64*), so tests need no extra crate
/// and every run sees the same states.
#[derive(Debug, Clone)]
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
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// The smallest |sin μ| over the triangles of a closure.
pub fn min_sin_mu(cl: &hydroarm::Closure) -> f64 {
    cl.sin_mu.iter().fold(f64::INFINITY, |m, s| m.min(s.abs()))
}

/// The interval of coordinate `i` that is inside its limits and, for a
/// stroke, inside its loop's assembly domain (an unlimited slew: [−π, π]).
pub fn usable_range(arm: &Arm, i: usize) -> (f64, f64) {
    let (lo, hi) = arm.coordinate_limits(i).unwrap();
    let s = arm.slews() as usize;
    if i < s {
        let lo = if lo.is_finite() { lo } else { -core::f64::consts::PI };
        let hi = if hi.is_finite() { hi } else { core::f64::consts::PI };
        return (lo, hi);
    }
    let (dlo, dhi) = arm.assembly_domain(i - s).unwrap();
    (lo.max(dlo), hi.min(dhi))
}

/// A random q of any arm inside the limits and at least `margin_sin` away
/// from every dead point (|sin μ| ≥ margin_sin).
pub fn random_coords(arm: &Arm, rng: &mut Rng, margin_sin: f64) -> Coords {
    loop {
        let mut q = Coords::zeros(arm.n());
        for i in 0..arm.n() {
            let (lo, hi) = usable_range(arm, i);
            q[i] = rng.uniform(lo, hi);
        }
        if let Ok(cl) = arm.closure(&q)
            && min_sin_mu(&cl) >= margin_sin
        {
            return q;
        }
    }
}

/// A random q of the paper's arm (or of any three-coordinate arm) inside
/// the limits and at least `margin_sin` away from either dead point
/// (|sin μ| ≥ margin_sin).
pub fn random_q(arm: &Arm, rng: &mut Rng, margin_sin: f64) -> Vector3 {
    v3(&random_coords(arm, rng, margin_sin))
}

/// A q-space result of a three-coordinate arm as a `Vector3`.
pub fn v3(c: &Coords) -> Vector3 {
    c.to_svector::<3>().expect("a three-coordinate arm")
}

/// A z-space result of the paper's arm (z = (θ2, θ3, θ5, θ6), or λ) as a
/// fixed 4-vector.
pub fn v4(z: &Dependent) -> SVector<f64, 4> {
    z.to_svector::<4>().expect("the paper's arm has four dependent coordinates")
}

/// s = (q, z) of the paper's arm as a fixed 7-vector.
pub fn s7(s: &[f64]) -> SVector<f64, 7> {
    SVector::<f64, 7>::from_column_slice(s)
}

/// A fixed-capacity matrix result as a fixed-size matrix of its shape.
pub fn sm<const R: usize, const C: usize, const RC: usize, const CC: usize>(m: &FixedMat<RC, CC>) -> SMatrix<f64, R, C> {
    m.to_smatrix::<R, C>().unwrap_or_else(|| panic!("shape {}x{}, want {R}x{C}", m.nrows(), m.ncols()))
}

/// A fixed-capacity matrix result as a heap matrix.
pub fn dm<const R: usize, const C: usize>(m: &FixedMat<R, C>) -> DMatrix<f64> {
    m.view().clone_owned()
}

/// A slice as a heap vector.
pub fn dv(v: &[f64]) -> DVector<f64> {
    DVector::from_column_slice(v)
}

/// The named point `name` in a [`Points`] of `arm`.
pub fn point(arm: &Arm, pts: &Points, name: &str) -> Vector3 {
    let i = arm.point_names().position(|n| n == name).unwrap_or_else(|| panic!("no point {name}"));
    pts[i]
}

/// The paper's points A, B, C, E, F, G, H at one q (docs/model.md §6.2).
pub struct PaperPoints {
    pub a: Vector3,
    pub b: Vector3,
    pub c: Vector3,
    pub e: Vector3,
    pub f: Vector3,
    pub g: Vector3,
    pub h: Vector3,
}

impl PaperPoints {
    pub fn of(arm: &Arm, pts: &Points) -> Self {
        let p = |n: &str| point(arm, pts, n);
        PaperPoints { a: p("A"), b: p("B"), c: p("C"), e: p("E"), f: p("F"), g: p("G"), h: p("H") }
    }
}

/// The paper's points at q.
pub fn paper_points(arm: &Arm, q: &Vector3) -> PaperPoints {
    PaperPoints::of(arm, &arm.points(q).unwrap())
}

/// The force at the pin `name` of a [`hydroarm::PinForces`] of `arm`.
pub fn pin_force(arm: &Arm, pins: &hydroarm::PinForces, name: &str) -> Vector3 {
    let i = arm.pin_names().position(|n| n == name).unwrap_or_else(|| panic!("no pin {name}"));
    pins[i].1
}

/// |a − b| ≤ tol · max(1, |a|, |b|) entrywise.
pub fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol * 1f64.max(x.abs()).max(y.abs()))
}

/// d/dt f(t) at t = 0 by central differences with one Richardson step
/// (error O(h⁴)), for vector-valued f.
pub fn deriv<const R: usize, const C: usize>(f: impl Fn(f64) -> SMatrix<f64, R, C>, h: f64) -> SMatrix<f64, R, C> {
    let c = |h: f64| (f(h) - f(-h)) / (2.0 * h);
    (c(h / 2.0) * 4.0 - c(h)) / 3.0
}

/// d²/dt² f(t) at t = 0 by second differences with one Richardson step.
pub fn deriv2<const R: usize, const C: usize>(f: impl Fn(f64) -> SMatrix<f64, R, C>, h: f64) -> SMatrix<f64, R, C> {
    let f0 = f(0.0);
    let c = |h: f64| (f(h) - f0 * 2.0 + f(-h)) / (h * h);
    (c(h / 2.0) * 4.0 - c(h)) / 3.0
}

/// A `Vector3` as the crate's q-space type (e.g. a force law's τq).
pub fn c3(v: &Vector3) -> Coords {
    Coords::from([v[0], v[1], v[2]])
}
