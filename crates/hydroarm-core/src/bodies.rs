//! The seven rigid bodies of MODEL.md §4, as planar rods in the slewing arm
//! plane: each body's centre (ρ, h), rod angle φ, their rates and
//! accelerations for given (s, ṡ, s̈), and the body's Jacobian ∂(ρ, h, φ)/∂s.
//!
//! Everything the dynamics needs is a sum over these bodies (O(bodies)
//! work): the generalized forces M s̈ + C ṡ + g of Lagrange's equations, the
//! mass matrix, the energies. Body 1 (the column) only spins about its own
//! axis, where its moment is zero, so it has no kinetic energy; it enters the
//! potential energy alone.

use crate::arm::Arm;
use crate::{Vector2, Vector7};

/// cos and sin of an angle, with u = (cos, sin) and n = u⊥ = (−sin, cos).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Dir {
    pub c: f64,
    pub s: f64,
}

impl Dir {
    #[inline]
    pub fn of(angle: f64) -> Dir {
        let (s, c) = angle.sin_cos();
        Dir { c, s }
    }
    #[inline]
    pub fn u(self) -> Vector2 {
        Vector2::new(self.c, self.s)
    }
    #[inline]
    pub fn n(self) -> Vector2 {
        Vector2::new(-self.s, self.c)
    }
    /// Direction of the sum of two angles.
    #[inline]
    pub fn plus(self, o: Dir) -> Dir {
        Dir { c: self.c * o.c - self.s * o.s, s: self.s * o.c + self.c * o.s }
    }
}

/// Configuration of the arm plane: strokes and the directions of θ2, θ3,
/// θ2 + θ5 and θ2 + θ6. θ1 is absent on purpose: nothing in the dynamics
/// depends on it (the arm is symmetric about the slew axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Config {
    pub d4: f64,
    pub d7: f64,
    pub u2: Dir,
    pub u3: Dir,
    pub u25: Dir,
    pub u26: Dir,
}

impl Config {
    /// From an arbitrary s (not necessarily closed).
    pub fn from_s(s: &Vector7) -> Config {
        let u2 = Dir::of(s[3]);
        Config { d4: s[1], d7: s[2], u2, u3: Dir::of(s[4]), u25: u2.plus(Dir::of(s[5])), u26: u2.plus(Dir::of(s[6])) }
    }
}

/// One body: centre, velocity and acceleration in (ρ, h); rod direction, its
/// rate and acceleration; mass and rod inertia; and the non-zero columns of
/// ∂(ρ, h)/∂s and ∂φ/∂s (at most three per body, by index into s).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Body {
    pub m: f64,
    pub j: f64,
    pub x: Vector2,
    pub v: Vector2,
    pub a: Vector2,
    pub dir: Dir,
    pub w: f64,
    pub al: f64,
    pub ncols: usize,
    pub cols: [(usize, Vector2, f64); 3],
}

/// Indices into s = (θ1, d4, d7, θ2, θ3, θ5, θ6).
pub(crate) const D4: usize = 1;
pub(crate) const D7: usize = 2;
pub(crate) const T2: usize = 3;
pub(crate) const T3: usize = 4;
pub(crate) const T5: usize = 5;
pub(crate) const T6: usize = 6;

/// The six moving bodies (2..=7) at (s, ṡ, s̈).
pub(crate) fn bodies(arm: &Arm, k: &Config, sd: &Vector7, sdd: &Vector7) -> [Body; 6] {
    struct Collect([Body; 6], usize);
    impl VisitBody for Collect {
        #[inline(always)]
        fn visit(&mut self, b: &Body) {
            self.0[self.1] = *b;
            self.1 += 1;
        }
    }
    let mut out = Collect([Body::EMPTY; 6], 0);
    for_each_body(arm, k, sd, sdd, &mut out);
    out.0
}

impl Body {
    /// A zeroed body, to fill an array before the real ones are written.
    const EMPTY: Body = Body {
        m: 0.0,
        j: 0.0,
        x: Vector2::new(0.0, 0.0),
        v: Vector2::new(0.0, 0.0),
        a: Vector2::new(0.0, 0.0),
        dir: Dir { c: 1.0, s: 0.0 },
        w: 0.0,
        al: 0.0,
        ncols: 0,
        cols: [(0, Vector2::new(0.0, 0.0), 0.0); 3],
    };
}

/// What [`for_each_body`] calls on each body.
pub(crate) trait VisitBody {
    fn visit(&mut self, b: &Body);
}

/// Calls `visit` on each of the six moving bodies (2..=7) at (s, ṡ, s̈), in
/// order. Inlined, each call sees a literal body (constant column count and
/// indices), so the visitor's loops unroll and nothing goes through memory.
#[inline(always)]
pub(crate) fn for_each_body(arm: &Arm, k: &Config, sd: &Vector7, sdd: &Vector7, v: &mut impl VisitBody) {
    let p = &arm.p;
    let b = Vector2::new(0.0, p.l1);
    let a = Vector2::new(0.0, p.l10);
    let (v4, v7) = (sd[D4], sd[D7]);
    let (a4, a7) = (sdd[D4], sdd[D7]);
    let (w2, w3, w25, w26) = (sd[T2], sd[T3], sd[T2] + sd[T5], sd[T2] + sd[T6]);
    let (al2, al3, al25, al26) = (sdd[T2], sdd[T3], sdd[T2] + sdd[T5], sdd[T2] + sdd[T6]);
    let (u2, n2, u3, n3) = (k.u2.u(), k.u2.n(), k.u3.u(), k.u3.n());
    let (u25, n25, u26, n26) = (k.u25.u(), k.u25.n(), k.u26.u(), k.u26.n());
    // Acceleration of r·u(φ) at fixed r: r (φ̈ n − φ̇² u).
    let rot = |r: f64, al: f64, w: f64, u: Vector2, n: Vector2| (n * al - u * (w * w)) * r;
    let none = (0, Vector2::zeros(), 0.0);

    let r4 = p.l3 + k.d4 - p.l4 / 2.0;
    let r7 = p.l6 + k.d7 - p.l7 / 2.0;
    let (h2, h3, h5, h6) = (p.l2 / 2.0, p.l3 / 2.0, p.l5 / 2.0, p.l6 / 2.0);
    let f_arm = b + u2 * p.l2;
    let h_pin = b + u2 * p.l23;
    // 2: boom, B + (l2/2) u(θ2)
    v.visit(&Body {
        m: p.m2,
        j: arm.inertia[2],
        x: b + u2 * h2,
        v: n2 * (h2 * w2),
        a: rot(h2, al2, w2, u2, n2),
        dir: k.u2,
        w: w2,
        al: al2,
        ncols: 1,
        cols: [(T2, n2 * h2, 1.0), none, none],
    });
    // 3: barrel of cylinder 1, A + (l3/2) u(θ3)
    v.visit(&Body {
        m: p.m3,
        j: arm.inertia[3],
        x: a + u3 * h3,
        v: n3 * (h3 * w3),
        a: rot(h3, al3, w3, u3, n3),
        dir: k.u3,
        w: w3,
        al: al3,
        ncols: 1,
        cols: [(T3, n3 * h3, 1.0), none, none],
    });
    // 4: rod of cylinder 1, A + (l3 + d4 − l4/2) u(θ3)
    v.visit(&Body {
        m: p.m4,
        j: arm.inertia[4],
        x: a + u3 * r4,
        v: u3 * v4 + n3 * (r4 * w3),
        a: u3 * a4 + n3 * (2.0 * v4 * w3) + rot(r4, al3, w3, u3, n3),
        dir: k.u3,
        w: w3,
        al: al3,
        ncols: 2,
        cols: [(D4, u3, 0.0), (T3, n3 * r4, 1.0), none],
    });
    // 5: arm, F + (l5/2) u(θ2 + θ5)
    v.visit(&Body {
        m: p.m5,
        j: arm.inertia[5],
        x: f_arm + u25 * h5,
        v: n2 * (p.l2 * w2) + n25 * (h5 * w25),
        a: rot(p.l2, al2, w2, u2, n2) + rot(h5, al25, w25, u25, n25),
        dir: k.u25,
        w: w25,
        al: al25,
        ncols: 2,
        cols: [(T2, n2 * p.l2 + n25 * h5, 1.0), (T5, n25 * h5, 1.0), none],
    });
    // 6: barrel of cylinder 2, H + (l6/2) u(θ2 + θ6)
    v.visit(&Body {
        m: p.m6,
        j: arm.inertia[6],
        x: h_pin + u26 * h6,
        v: n2 * (p.l23 * w2) + n26 * (h6 * w26),
        a: rot(p.l23, al2, w2, u2, n2) + rot(h6, al26, w26, u26, n26),
        dir: k.u26,
        w: w26,
        al: al26,
        ncols: 2,
        cols: [(T2, n2 * p.l23 + n26 * h6, 1.0), (T6, n26 * h6, 1.0), none],
    });
    // 7: rod of cylinder 2, H + (l6 + d7 − l7/2) u(θ2 + θ6)
    v.visit(&Body {
        m: p.m7,
        j: arm.inertia[7],
        x: h_pin + u26 * r7,
        v: n2 * (p.l23 * w2) + u26 * v7 + n26 * (r7 * w26),
        a: rot(p.l23, al2, w2, u2, n2) + u26 * a7 + n26 * (2.0 * v7 * w26) + rot(r7, al26, w26, u26, n26),
        dir: k.u26,
        w: w26,
        al: al26,
        ncols: 3,
        cols: [(D7, u26, 0.0), (T2, n2 * p.l23 + n26 * r7, 1.0), (T6, n26 * r7, 1.0)],
    });
}

/// The generalized forces of Lagrange's equations for all bodies,
/// F = M(s) s̈ + C(s, ṡ) ṡ + g(s) (7), given the bodies at (s, ṡ, s̈) and the
/// slew rate θ̇1 and acceleration θ̈1 (which are ṡ[0], s̈[0]).
///
/// Per body, with L = ½m(ρ̇² + ḣ² + ρ²θ̇1²) + ½J(φ̇² + θ̇1² cos²φ) − m g h
/// (MODEL.md §4), the Lagrange operator in the body's own coordinates
/// (θ1, ρ, h, φ) is
/// Q_θ1 = (mρ² + J cos²φ) θ̈1 + 2(mρρ̇ − J cos φ sin φ φ̇) θ̇1,
/// Q_ρ = m(ρ̈ − ρθ̇1²), Q_h = m(ḧ + g), Q_φ = J(φ̈ + θ̇1² sin φ cos φ);
/// F is the sum of these pulled back through the body's Jacobian in s.
pub(crate) fn generalized_forces(arm: &Arm, bodies: &[Body; 6], w1: f64, al1: f64) -> Vector7 {
    let mut f = Vector7::zeros();
    for b in bodies {
        add_generalized_force(b, arm.p.g, w1, al1, &mut f);
    }
    f
}

/// One body's share of [`generalized_forces`], added into `f`.
#[inline(always)]
pub(crate) fn add_generalized_force(b: &Body, g: f64, w1: f64, al1: f64, f: &mut Vector7) {
    let w1sq = w1 * w1;
    let (rho, rho_d) = (b.x[0], b.v[0]);
    let (c, s) = (b.dir.c, b.dir.s);
    f[0] += (b.m * rho * rho + b.j * c * c) * al1 + 2.0 * (b.m * rho * rho_d - b.j * c * s * b.w) * w1;
    let q_rh = Vector2::new(b.m * (b.a[0] - rho * w1sq), b.m * (b.a[1] + g));
    let q_phi = b.j * (b.al + w1sq * s * c);
    for &(i, d_rh, d_phi) in &b.cols[..b.ncols] {
        f[i] += d_rh.dot(&q_rh) + d_phi * q_phi;
    }
}

/// Kinetic energy T = Σ ½m(ρ̇² + ḣ² + ρ²θ̇1²) + ½J(φ̇² + θ̇1² cos²φ) (J).
pub(crate) fn kinetic_energy(bodies: &[Body; 6], w1: f64) -> f64 {
    bodies
        .iter()
        .map(|b| {
            let rho = b.x[0];
            0.5 * b.m * (b.v.norm_squared() + rho * rho * w1 * w1) + 0.5 * b.j * (b.w * b.w + w1 * w1 * b.dir.c * b.dir.c)
        })
        .sum()
}

/// Potential energy Π = g Σ m_i h_i over all seven bodies (J).
pub(crate) fn potential_energy(arm: &Arm, bodies: &[Body; 6]) -> f64 {
    let p = &arm.p;
    p.g * (p.m1 * p.l1 / 2.0 + bodies.iter().map(|b| b.m * b.x[1]).sum::<f64>())
}
