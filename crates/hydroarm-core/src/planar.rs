//! Small plane geometry in the arm plane's (ρ, h) axes: rotations, the
//! quarter turn J, the scalar cross product — over the pass's scalar
//! ([`Real`]: `f64`, or dual numbers for derivatives), `f64` by default.

use crate::scalar::Real;

/// A plane vector (m, or m/s, m/s²): two plain scalars, so that the hot
/// paths compile to straight-line scalar code.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct V2<T = f64> {
    pub x: T,
    pub y: T,
}

impl<T> V2<T> {
    #[inline(always)]
    pub const fn new(x: T, y: T) -> V2<T> {
        V2 { x, y }
    }
}

impl V2<f64> {
    #[inline(always)]
    pub const fn zeros() -> V2 {
        V2 { x: 0.0, y: 0.0 }
    }
    /// This constant vector times a scalar s: (s x, s y).
    #[inline(always)]
    pub fn by<T: Real>(&self, s: T) -> V2<T> {
        V2::new(s * self.x, s * self.y)
    }
    /// This constant vector as a scalar vector (no derivative).
    #[inline(always)]
    pub fn lift<T: Real>(&self) -> V2<T> {
        V2::new(T::cst(self.x), T::cst(self.y))
    }
}

impl<T: Real> V2<T> {
    /// The zero vector.
    #[inline(always)]
    pub fn zero() -> V2<T> {
        V2::new(T::cst(0.0), T::cst(0.0))
    }
    #[inline(always)]
    pub fn dot(&self, o: &V2<T>) -> T {
        self.x * o.x + self.y * o.y
    }
    #[inline(always)]
    pub fn norm_squared(&self) -> T {
        self.x * self.x + self.y * self.y
    }
    #[inline(always)]
    pub fn norm(&self) -> T {
        self.x.hypot(self.y)
    }
    /// v + c for a constant c.
    #[inline(always)]
    pub fn plus(&self, c: &V2) -> V2<T> {
        V2::new(self.x + c.x, self.y + c.y)
    }
    /// v − c for a constant c.
    #[inline(always)]
    pub fn minus(&self, c: &V2) -> V2<T> {
        V2::new(self.x - c.x, self.y - c.y)
    }
    /// v times a constant.
    #[inline(always)]
    pub fn scale(&self, c: f64) -> V2<T> {
        V2::new(self.x * c, self.y * c)
    }
}

impl<T> core::ops::Index<usize> for V2<T> {
    type Output = T;
    #[inline(always)]
    fn index(&self, i: usize) -> &T {
        if i == 0 { &self.x } else { &self.y }
    }
}
impl<T: Real> core::ops::Add for V2<T> {
    type Output = V2<T>;
    #[inline(always)]
    fn add(self, o: V2<T>) -> V2<T> {
        V2::new(self.x + o.x, self.y + o.y)
    }
}
impl<T: Real> core::ops::Sub for V2<T> {
    type Output = V2<T>;
    #[inline(always)]
    fn sub(self, o: V2<T>) -> V2<T> {
        V2::new(self.x - o.x, self.y - o.y)
    }
}
impl<T: Real> core::ops::Neg for V2<T> {
    type Output = V2<T>;
    #[inline(always)]
    fn neg(self) -> V2<T> {
        V2::new(-self.x, -self.y)
    }
}
impl<T: Real> core::ops::Mul<T> for V2<T> {
    type Output = V2<T>;
    #[inline(always)]
    fn mul(self, s: T) -> V2<T> {
        V2::new(self.x * s, self.y * s)
    }
}
impl<T: Real> core::ops::Div<T> for V2<T> {
    type Output = V2<T>;
    #[inline(always)]
    fn div(self, s: T) -> V2<T> {
        V2::new(self.x / s, self.y / s)
    }
}
impl<T: Real> core::ops::AddAssign for V2<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: V2<T>) {
        self.x += o.x;
        self.y += o.y;
    }
}
impl<T: Real> core::ops::SubAssign for V2<T> {
    #[inline(always)]
    fn sub_assign(&mut self, o: V2<T>) {
        self.x -= o.x;
        self.y -= o.y;
    }
}

/// a × b = a_x b_y − a_y b_x.
#[inline(always)]
pub(crate) fn cross<T: Real>(a: &V2<T>, b: &V2<T>) -> T {
    a[0] * b[1] - a[1] * b[0]
}

/// J v: v turned by +90°, (−v_y, v_x).
#[inline(always)]
pub(crate) fn perp<T: Real>(v: &V2<T>) -> V2<T> {
    V2::new(-v[1], v[0])
}

/// A rotation by an angle, kept as its cosine and sine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rot<T = f64> {
    pub c: T,
    pub s: T,
}

impl Rot<f64> {
    pub const IDENTITY: Rot = Rot { c: 1.0, s: 0.0 };

    /// The angle, rad, in (−π, π].
    #[inline]
    pub fn angle(&self) -> f64 {
        #[cfg(not(feature = "std"))]
        use crate::prelude::Float;
        self.s.atan2(self.c)
    }

}

impl<T: Real> Rot<T> {
    /// The identity.
    #[inline(always)]
    pub fn identity() -> Rot<T> {
        Rot { c: T::cst(1.0), s: T::cst(0.0) }
    }

    /// R v, for a vector v of the rotated frame (a constant of the model).
    #[inline(always)]
    pub fn apply(&self, v: &V2) -> V2<T> {
        V2::new(self.c * v[0] - self.s * v[1], self.s * v[0] + self.c * v[1])
    }

    /// Rᵀ v.
    #[inline(always)]
    pub fn apply_inv(&self, v: &V2<T>) -> V2<T> {
        V2::new(self.c * v[0] + self.s * v[1], -self.s * v[0] + self.c * v[1])
    }

    /// R (x, 0): a vector along the x axis turned, in half the work.
    #[inline(always)]
    pub fn apply_x(&self, x: f64) -> V2<T> {
        V2::new(self.c * x, self.s * x)
    }

    /// R v, where `on_axis` says that v_y = 0 (a per-arm constant, so the
    /// branch predicts perfectly).
    #[inline(always)]
    pub fn apply_on(&self, v: &V2, on_axis: bool) -> V2<T> {
        if on_axis { self.apply_x(v[0]) } else { self.apply(v) }
    }

    /// The rotation by the angle of `self` plus that of `o`.
    #[inline(always)]
    pub fn then(&self, o: &Rot<T>) -> Rot<T> {
        Rot { c: self.c * o.c - self.s * o.s, s: self.s * o.c + self.c * o.s }
    }

    /// The rotation by the angle of `self` minus that of `o`.
    #[inline(always)]
    pub fn minus(&self, o: &Rot<T>) -> Rot<T> {
        Rot { c: self.c * o.c + self.s * o.s, s: self.s * o.c - self.c * o.s }
    }

    /// (cos 2φ, sin 2φ).
    #[inline(always)]
    pub fn double(&self) -> (T, T) {
        (self.c * self.c - self.s * self.s, self.s * 2.0 * self.c)
    }

    /// The half turn added.
    #[inline(always)]
    pub fn reversed(&self) -> Rot<T> {
        Rot { c: -self.c, s: -self.s }
    }
}

/// |sin| of the angle at the vertex between sides a and b of a triangle
/// whose third side is `len`, times 2ab: Heron's product, which keeps full
/// relative precision near a degenerate triangle (a dead point), where
/// 1 − cos² would cancel. Zero (not NaN) just outside the triangle
/// inequality.
#[inline(always)]
pub(crate) fn heron2<T: Real>(a: f64, b: T, len: T) -> T {
    let prod = (b + a - len) * (b + a + len) * (len - a + b) * (len + a - b);
    prod.max0().sqrt()
}

/// [`heron2`] from a + b and a − b, for a triangle whose sides a and b are
/// constants (so are these).
#[inline(always)]
pub(crate) fn heron2_of<T: Real>(a_plus_b: f64, a_minus_b: f64, len: T) -> T {
    let prod = (T::cst(a_plus_b) - len) * (len + a_plus_b) * (len - a_minus_b) * (len + a_minus_b);
    prod.max0().sqrt()
}
