//! The scalar the Newton–Euler pass is written over (docs/model.md §13):
//! `f64` for every real-time call, and [`Dual`] — forward-mode dual numbers
//! with N tangent directions — for exact first derivatives through the very
//! same code (no second model, no step size).
//!
//! A dual number x = x₀ + Σ xᵢ εᵢ with εᵢ εⱼ = 0 carries, through every
//! operation, its value and its derivatives in N seeded directions; the
//! pass's value part is bit for bit the `f64` pass's result.

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// What the pass needs of its scalar: the field operations among
/// themselves and with `f64` constants (the compiled model's numbers stay
/// `f64`), a square root, and its value for comparisons and errors.
///
/// For `f64` every method is the plain operation, so the monomorphised
/// pass is the hand-written `f64` pass.
pub(crate) trait Real:
    Copy
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// A constant (no derivative).
    fn cst(x: f64) -> Self;
    /// The value: what comparisons, branches and errors look at.
    fn re(self) -> f64;
    /// √x.
    fn sqrt(self) -> Self;
    /// 1/x.
    fn recip(self) -> Self;
    /// max(x, 0) by value (its derivative is x's where x > 0).
    fn max0(self) -> Self;
    /// x clamped to [−1, 1] by value.
    fn clamp1(self) -> Self;
    /// √(x² + y²), without undue overflow.
    fn hypot(self, y: Self) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn cst(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn re(self) -> f64 {
        self
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        fsqrt(self)
    }
    #[inline(always)]
    fn recip(self) -> f64 {
        1.0 / self
    }
    #[inline(always)]
    fn max0(self) -> f64 {
        self.max(0.0)
    }
    #[inline(always)]
    fn clamp1(self) -> f64 {
        self.clamp(-1.0, 1.0)
    }
    #[inline(always)]
    fn hypot(self, y: f64) -> f64 {
        fhypot(self, y)
    }
}

/// √x and hypot of plain f64: the platform's with std (as everywhere
/// else in the crate), libm's without; named so that [`Real`]'s own
/// methods of the same name are never in the way.
#[cfg(feature = "std")]
#[inline(always)]
fn fsqrt(x: f64) -> f64 {
    f64::sqrt(x)
}
#[cfg(feature = "std")]
#[inline(always)]
fn fhypot(x: f64, y: f64) -> f64 {
    f64::hypot(x, y)
}
#[cfg(not(feature = "std"))]
#[inline(always)]
fn fsqrt(x: f64) -> f64 {
    <f64 as crate::prelude::Float>::sqrt(x)
}
#[cfg(not(feature = "std"))]
#[inline(always)]
fn fhypot(x: f64, y: f64) -> f64 {
    <f64 as crate::prelude::Float>::hypot(x, y)
}

/// A dual number: a value and its derivatives in N directions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Dual<const N: usize> {
    pub re: f64,
    pub eps: [f64; N],
}

impl<const N: usize> Dual<N> {
    /// The value x seeded with ∂x/∂(direction i) = 1.
    #[inline]
    pub fn seeded(x: f64, i: usize) -> Self {
        let mut eps = [0.0; N];
        if let Some(e) = eps.get_mut(i) {
            *e = 1.0;
        }
        Dual { re: x, eps }
    }
    /// f(x) where f(x₀) = `value` and f'(x₀) = k.
    #[inline]
    fn chain(self, value: f64, k: f64) -> Self {
        let mut eps = self.eps;
        for e in &mut eps {
            *e *= k;
        }
        Dual { re: value, eps }
    }
}

// The lanes in plain loops (no closures: an unoptimised build compiles
// each closure of each width as a function of its own), each operation
// `#[inline]`, not `always`: an optimised build inlines them, an
// unoptimised one calls them, which keeps the passes over dual numbers
// (thousands of operations) small to compile and their frames small.
impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        let mut eps = self.eps;
        for i in 0..N {
            eps[i] += o.eps[i];
        }
        Dual { re: self.re + o.re, eps }
    }
}
impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        let mut eps = self.eps;
        for i in 0..N {
            eps[i] -= o.eps[i];
        }
        Dual { re: self.re - o.re, eps }
    }
}
impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        let (a, b) = (self.re, o.re);
        let mut eps = self.eps;
        for i in 0..N {
            eps[i] = eps[i] * b + a * o.eps[i];
        }
        Dual { re: a * b, eps }
    }
}
impl<const N: usize> Div for Dual<N> {
    type Output = Self;
    #[inline]
    fn div(self, o: Self) -> Self {
        // (a/b)' = (a' − (a/b) b')/b.
        let q = self.re / o.re;
        let inv = 1.0 / o.re;
        let mut eps = self.eps;
        for i in 0..N {
            eps[i] = (eps[i] - q * o.eps[i]) * inv;
        }
        Dual { re: q, eps }
    }
}
impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        let mut eps = self.eps;
        for e in &mut eps {
            *e = -*e;
        }
        Dual { re: -self.re, eps }
    }
}
impl<const N: usize> AddAssign for Dual<N> {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        self.re += o.re;
        for i in 0..N {
            self.eps[i] += o.eps[i];
        }
    }
}
impl<const N: usize> SubAssign for Dual<N> {
    #[inline]
    fn sub_assign(&mut self, o: Self) {
        self.re -= o.re;
        for i in 0..N {
            self.eps[i] -= o.eps[i];
        }
    }
}
impl<const N: usize> Add<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn add(self, c: f64) -> Self {
        Dual { re: self.re + c, eps: self.eps }
    }
}
impl<const N: usize> Sub<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn sub(self, c: f64) -> Self {
        Dual { re: self.re - c, eps: self.eps }
    }
}
impl<const N: usize> Mul<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn mul(self, c: f64) -> Self {
        self.chain(self.re * c, c)
    }
}
impl<const N: usize> Div<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn div(self, c: f64) -> Self {
        self.chain(self.re / c, 1.0 / c)
    }
}

impl<const N: usize> Real for Dual<N> {
    #[inline]
    fn cst(x: f64) -> Self {
        Dual { re: x, eps: [0.0; N] }
    }
    #[inline]
    fn re(self) -> f64 {
        self.re
    }
    #[inline]
    fn sqrt(self) -> Self {
        let s = fsqrt(self.re);
        self.chain(s, 0.5 / s)
    }
    #[inline]
    fn recip(self) -> Self {
        let r = 1.0 / self.re;
        self.chain(r, -r * r)
    }
    #[inline]
    fn max0(self) -> Self {
        if self.re > 0.0 { self } else { Self::cst(0.0) }
    }
    #[inline]
    fn clamp1(self) -> Self {
        if self.re > 1.0 {
            Self::cst(1.0)
        } else if self.re < -1.0 {
            Self::cst(-1.0)
        } else {
            self
        }
    }
    #[inline]
    fn hypot(self, y: Self) -> Self {
        let h = fhypot(self.re, y.re);
        let inv = if h > 0.0 { 1.0 / h } else { 0.0 };
        let (a, b) = (self.re * inv, y.re * inv);
        let mut eps = self.eps;
        for i in 0..N {
            eps[i] = a * eps[i] + b * y.eps[i];
        }
        Dual { re: h, eps }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f(x, y) = √(x y) / (x − y²) + hypot(x, y), its gradient by hand.
    #[test]
    fn dual_arithmetic_matches_hand_derivatives() {
        let (x0, y0) = (2.3_f64, 0.7_f64);
        let x = Dual::<2>::seeded(x0, 0);
        let y = Dual::<2>::seeded(y0, 1);
        let f = (x * y).sqrt() / (x - y * y) + x.hypot(y) - x.recip() * 3.0 + (y + 1.5) * 2.0;
        let (p, q) = (fsqrt(x0 * y0), x0 - y0 * y0);
        let h = fhypot(x0, y0);
        let fx = (0.5 * y0 / p) / q - p / (q * q) + x0 / h + 3.0 / (x0 * x0);
        let fy = (0.5 * x0 / p) / q + p * 2.0 * y0 / (q * q) + y0 / h + 2.0;
        assert_eq!(f.re, p / q + h - 3.0 / x0 + (y0 + 1.5) * 2.0);
        assert!((f.eps[0] - fx).abs() < 1e-14 * fx.abs());
        assert!((f.eps[1] - fy).abs() < 1e-14 * fy.abs());
    }
}
