//! Small plane geometry in the arm plane's (ρ, h) axes: rotations, the
//! quarter turn J, the scalar cross product.

#[cfg(not(feature = "std"))]
use crate::prelude::Float;
/// A plane vector (m, or m/s, m/s²): two plain f64, so that the hot
/// paths compile to straight-line scalar code.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct V2 {
    pub x: f64,
    pub y: f64,
}

impl V2 {
    #[inline(always)]
    pub const fn new(x: f64, y: f64) -> V2 {
        V2 { x, y }
    }
    #[inline(always)]
    pub const fn zeros() -> V2 {
        V2 { x: 0.0, y: 0.0 }
    }
    #[inline(always)]
    pub fn dot(&self, o: &V2) -> f64 {
        self.x * o.x + self.y * o.y
    }
    #[inline(always)]
    pub fn norm_squared(&self) -> f64 {
        self.x * self.x + self.y * self.y
    }
    #[inline(always)]
    pub fn norm(&self) -> f64 {
        self.x.hypot(self.y)
    }
}

impl core::ops::Index<usize> for V2 {
    type Output = f64;
    #[inline(always)]
    fn index(&self, i: usize) -> &f64 {
        if i == 0 { &self.x } else { &self.y }
    }
}
impl core::ops::Add for V2 {
    type Output = V2;
    #[inline(always)]
    fn add(self, o: V2) -> V2 {
        V2::new(self.x + o.x, self.y + o.y)
    }
}
impl core::ops::Sub for V2 {
    type Output = V2;
    #[inline(always)]
    fn sub(self, o: V2) -> V2 {
        V2::new(self.x - o.x, self.y - o.y)
    }
}
impl core::ops::Neg for V2 {
    type Output = V2;
    #[inline(always)]
    fn neg(self) -> V2 {
        V2::new(-self.x, -self.y)
    }
}
impl core::ops::Mul<f64> for V2 {
    type Output = V2;
    #[inline(always)]
    fn mul(self, s: f64) -> V2 {
        V2::new(self.x * s, self.y * s)
    }
}
impl core::ops::Div<f64> for V2 {
    type Output = V2;
    #[inline(always)]
    fn div(self, s: f64) -> V2 {
        V2::new(self.x / s, self.y / s)
    }
}
impl core::ops::AddAssign for V2 {
    #[inline(always)]
    fn add_assign(&mut self, o: V2) {
        self.x += o.x;
        self.y += o.y;
    }
}
impl core::ops::SubAssign for V2 {
    #[inline(always)]
    fn sub_assign(&mut self, o: V2) {
        self.x -= o.x;
        self.y -= o.y;
    }
}

/// a × b = a_x b_y − a_y b_x.
#[inline(always)]
pub(crate) fn cross(a: &V2, b: &V2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// J v: v turned by +90°, (−v_y, v_x).
#[inline(always)]
pub(crate) fn perp(v: &V2) -> V2 {
    V2::new(-v[1], v[0])
}

/// A rotation by an angle, kept as its cosine and sine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rot {
    pub c: f64,
    pub s: f64,
}

impl Rot {
    pub const IDENTITY: Rot = Rot { c: 1.0, s: 0.0 };

    /// R v.
    #[inline(always)]
    pub fn apply(&self, v: &V2) -> V2 {
        V2::new(self.c * v[0] - self.s * v[1], self.s * v[0] + self.c * v[1])
    }

    /// R (x, 0): a vector along the x axis turned, in half the work.
    #[inline(always)]
    pub fn apply_x(&self, x: f64) -> V2 {
        V2::new(self.c * x, self.s * x)
    }

    /// R v, where `on_axis` says that v_y = 0 (a per-arm constant, so the
    /// branch predicts perfectly).
    #[inline(always)]
    pub fn apply_on(&self, v: &V2, on_axis: bool) -> V2 {
        if on_axis { self.apply_x(v[0]) } else { self.apply(v) }
    }

    /// Rᵀ v.
    #[inline(always)]
    pub fn apply_inv(&self, v: &V2) -> V2 {
        V2::new(self.c * v[0] + self.s * v[1], -self.s * v[0] + self.c * v[1])
    }

    /// The rotation by the angle of `self` plus that of `o`.
    #[inline(always)]
    pub fn then(&self, o: &Rot) -> Rot {
        Rot { c: self.c * o.c - self.s * o.s, s: self.s * o.c + self.c * o.s }
    }

    /// The rotation by the angle of `self` minus that of `o`.
    #[inline(always)]
    pub fn minus(&self, o: &Rot) -> Rot {
        Rot { c: self.c * o.c + self.s * o.s, s: self.s * o.c - self.c * o.s }
    }

    /// The angle, rad, in (−π, π].
    #[inline]
    pub fn angle(&self) -> f64 {
        self.s.atan2(self.c)
    }

    /// (cos 2φ, sin 2φ).
    #[inline(always)]
    pub fn double(&self) -> (f64, f64) {
        (self.c * self.c - self.s * self.s, 2.0 * self.s * self.c)
    }

    /// The half turn added.
    #[inline(always)]
    pub fn reversed(&self) -> Rot {
        Rot { c: -self.c, s: -self.s }
    }
}

/// |sin| of the angle at the vertex between sides a and b of a triangle
/// whose third side is `len`, times 2ab: Heron's product, which keeps full
/// relative precision near a degenerate triangle (a dead point), where
/// 1 − cos² would cancel. Zero (not NaN) just outside the triangle
/// inequality.
#[inline(always)]
pub(crate) fn heron2(a: f64, b: f64, len: f64) -> f64 {
    let prod = (a + b - len) * (a + b + len) * (len - a + b) * (len + a - b);
    prod.max(0.0).sqrt()
}

/// [`heron2`] from a + b and a − b, for a triangle whose sides a and b are
/// constants (so are these).
#[inline(always)]
pub(crate) fn heron2_of(a_plus_b: f64, a_minus_b: f64, len: f64) -> f64 {
    let prod = (a_plus_b - len) * (a_plus_b + len) * (len - a_minus_b) * (len + a_minus_b);
    prod.max(0.0).sqrt()
}
