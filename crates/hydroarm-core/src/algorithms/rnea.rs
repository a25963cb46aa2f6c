//! The real-time route for arms whose loops are *local* (docs/model.md §5):
//! each loop's fixed pins (barrel pin, rocker pivot) sit on the link the
//! joint hangs from, so everything in loop k moves, relative to link k−1,
//! as a function of its own stroke d_k alone. That is every preset.
//!
//! - [`rnea`]: recursive Newton–Euler in the links' joint angles θ_k,
//!   projected onto the strokes. A forward pass gives every body's
//!   acceleration (no partial velocities), each body's Lagrange operator
//!   Q_b is its inertial-plus-gravity wrench, and a backward pass sums the
//!   wrenches of each subtree. A virtual stroke δd_k turns the subtree of
//!   link k rigidly about its pivot O_k by θ'_k δd_k (θ'_k = ∂θ_k/∂d_k) and
//!   moves loop k's own parts (cylinder, rocker, coupler) relative to link
//!   k−1 by y'_b δd_k, so
//!   F_k = θ'_k (M_k − O_k × F_k^sub) + Σ_{b in loop k} (R_{k−1} y'_b·Q_b + α'_b Q_φ,b).
//! - with `MASS`, the projected mass matrix in the same passes
//!   (composite-rigid-body style): for i < j,
//!   M̄_ij = θ'_i (h_j − O_i × p_j) and M̄_jj = Σ m|v_j|² + I_zz ω_j², where
//!   (p_j, h_j) are the linear and angular momentum (about the origin) of
//!   everything that moves when d_j does, per unit ḋ_j.
//!
//! The per-body work does not grow with the number of links, which is what
//! makes this faster than the partial-velocity sweep of [`crate::pass::kane`]
//! (the general route, which handles any arm and checks this one).

use crate::error::{Result, Triangle};
use crate::model::{Drive, MassProps, Mechanism, Tri};
use crate::planar::{cross, perp, Rot, V2};
use crate::pass::triangle::{close_fixed, close_moving, At, Refused};
use crate::scalar::Real;

/// What the pass needs of a frame's absolute motion in the arm plane.
///
/// Three kinds, so that the still parts of the chain cost nothing: LLVM
/// may not drop `x * 0.0` or `x + 0.0` (IEEE: NaN, signed zeros), so a
/// zero velocity spelled out as numbers would be paid for in full. The
/// base is still ([`Base`]); link 1 and the first loop's parts hinged on
/// the base turn about still points ([`Pinned`]); everything else moves in
/// general ([`Motion`]).
trait Frame<T: Real> {
    /// The kind of a frame hinged on this one.
    type Child: Frame<T>;
    /// The frame hinged at `at` (a point of this frame, on its x axis if
    /// `on_axis`), turned by `rel` relative to this one, its rates (wd,
    /// wdd) relative to this one's.
    fn child(&self, at: &V2, on_axis: bool, rel: &Rot<T>, wd: T, wdd: T) -> Self::Child;
    /// R v: a vector of this frame (a constant of the model) in absolute
    /// axes (v on the x axis if `on_axis`).
    fn apply(&self, v: &V2, on_axis: bool) -> V2<T>;
    /// The absolute angle of a direction at `rel` relative to this frame.
    fn turn(&self, rel: &Rot<T>) -> Rot<T>;
    /// (ω, α) of a direction turning at (wd, wdd) relative to this frame.
    fn rates(&self, wd: T, wdd: T) -> (T, T);
    /// The point at c = R local from the origin.
    fn at(&self, c: V2<T>) -> Point<T>;
    /// The point at `local` (on the x axis if `on_axis`).
    #[inline(always)]
    fn point(&self, local: &V2, on_axis: bool) -> Point<T> {
        self.at(self.apply(local, on_axis))
    }
    fn origin(&self) -> V2<T>;
    fn rot(&self) -> Rot<T>;
    fn w(&self) -> T;
    fn al(&self) -> T;
}

/// A point of a frame: its arm c = R local from the frame's origin, and
/// its absolute position, velocity and acceleration.
#[derive(Debug, Clone, Copy)]
struct Point<T> {
    c: V2<T>,
    x: V2<T>,
    v: V2<T>,
    a: V2<T>,
}

/// The base: still, with axes along the arm plane's.
#[derive(Debug, Clone, Copy)]
struct Base<T> {
    o: V2<T>,
}

/// A frame turning about a still origin.
#[derive(Debug, Clone, Copy)]
struct Pinned<T> {
    o: V2<T>,
    rot: Rot<T>,
    w: T,
    al: T,
}

/// A frame in general plane motion.
#[derive(Debug, Clone, Copy)]
struct Motion<T> {
    o: V2<T>,
    rot: Rot<T>,
    v: V2<T>,
    w: T,
    a: V2<T>,
    al: T,
}

impl<T: Real> Frame<T> for Base<T> {
    type Child = Pinned<T>;
    #[inline(always)]
    fn child(&self, at: &V2, _: bool, rel: &Rot<T>, wd: T, wdd: T) -> Pinned<T> {
        Pinned { o: self.o.plus(at), rot: *rel, w: wd, al: wdd }
    }
    #[inline(always)]
    fn apply(&self, v: &V2, _: bool) -> V2<T> {
        v.lift()
    }
    #[inline(always)]
    fn turn(&self, rel: &Rot<T>) -> Rot<T> {
        *rel
    }
    #[inline(always)]
    fn rates(&self, wd: T, wdd: T) -> (T, T) {
        (wd, wdd)
    }
    #[inline(always)]
    fn at(&self, c: V2<T>) -> Point<T> {
        Point { c, x: self.o + c, v: V2::zero(), a: V2::zero() }
    }
    #[inline(always)]
    fn origin(&self) -> V2<T> {
        self.o
    }
    #[inline(always)]
    fn rot(&self) -> Rot<T> {
        Rot::identity()
    }
    #[inline(always)]
    fn w(&self) -> T {
        T::cst(0.0)
    }
    #[inline(always)]
    fn al(&self) -> T {
        T::cst(0.0)
    }
}

impl<T: Real> Frame<T> for Pinned<T> {
    type Child = Motion<T>;
    #[inline(always)]
    fn child(&self, at: &V2, on_axis: bool, rel: &Rot<T>, wd: T, wdd: T) -> Motion<T> {
        Motion::at(&self.point(at, on_axis), self.rot.then(rel), self.w + wd, self.al + wdd)
    }
    #[inline(always)]
    fn apply(&self, v: &V2, on_axis: bool) -> V2<T> {
        self.rot.apply_on(v, on_axis)
    }
    #[inline(always)]
    fn turn(&self, rel: &Rot<T>) -> Rot<T> {
        self.rot.then(rel)
    }
    #[inline(always)]
    fn rates(&self, wd: T, wdd: T) -> (T, T) {
        (self.w + wd, self.al + wdd)
    }
    #[inline(always)]
    fn at(&self, c: V2<T>) -> Point<T> {
        let jc = perp(&c);
        Point { c, x: self.o + c, v: jc * self.w, a: jc * self.al - c * (self.w * self.w) }
    }
    #[inline(always)]
    fn origin(&self) -> V2<T> {
        self.o
    }
    #[inline(always)]
    fn rot(&self) -> Rot<T> {
        self.rot
    }
    #[inline(always)]
    fn w(&self) -> T {
        self.w
    }
    #[inline(always)]
    fn al(&self) -> T {
        self.al
    }
}

impl<T: Real> Frame<T> for Motion<T> {
    type Child = Motion<T>;
    #[inline(always)]
    fn child(&self, at: &V2, on_axis: bool, rel: &Rot<T>, wd: T, wdd: T) -> Motion<T> {
        Motion::at(&self.point(at, on_axis), self.rot.then(rel), self.w + wd, self.al + wdd)
    }
    #[inline(always)]
    fn apply(&self, v: &V2, on_axis: bool) -> V2<T> {
        self.rot.apply_on(v, on_axis)
    }
    #[inline(always)]
    fn turn(&self, rel: &Rot<T>) -> Rot<T> {
        self.rot.then(rel)
    }
    #[inline(always)]
    fn rates(&self, wd: T, wdd: T) -> (T, T) {
        (self.w + wd, self.al + wdd)
    }
    #[inline(always)]
    fn at(&self, c: V2<T>) -> Point<T> {
        let jc = perp(&c);
        Point { c, x: self.o + c, v: self.v + jc * self.w, a: self.a + jc * self.al - c * (self.w * self.w) }
    }
    #[inline(always)]
    fn origin(&self) -> V2<T> {
        self.o
    }
    #[inline(always)]
    fn rot(&self) -> Rot<T> {
        self.rot
    }
    #[inline(always)]
    fn w(&self) -> T {
        self.w
    }
    #[inline(always)]
    fn al(&self) -> T {
        self.al
    }
}

impl<T: Real> Motion<T> {
    /// The frame at point `p` of another frame, at angle `rot`, rates (w, al).
    #[inline(always)]
    fn at(p: &Point<T>, rot: Rot<T>, w: T, al: T) -> Motion<T> {
        Motion { o: p.x, rot, v: p.v, w, a: p.a, al }
    }
}

/// The start of every sum: −0.0 is the exact identity of IEEE addition
/// (−0 + x = x for every x, +0 + x is not: −0 + +0 = +0), so the compiler
/// drops each sum's first addition, where it must keep `0.0 + x`.
const SUM0: f64 = -0.0;

/// [`SUM0`] in the pass's scalar.
#[inline(always)]
fn sum0<T: Real>() -> T {
    T::cst(SUM0)
}

/// The Kane/Newton–Euler accumulator of one pass.
struct Acc<const K: usize, const MASS: bool, T> {
    g: f64,
    /// θ̇1².
    w1w1: T,
    /// The slew's moment of inertia I (the slew's entry of M̄) and the
    /// Coriolis sum c = ½ dI/dt / θ̇1 = Σ m ρ ρ̇ + ½ dI_s/dφ φ̇: the slew's
    /// torque is I θ̈1 + 2 c θ̇1.
    m11: T,
    cor: T,
    /// Per subtree j (link j and everything hanging from it): force ΣQ and
    /// moment Σ(x × Q + Q_φ) about the origin.
    force: [V2<T>; K],
    moment: [T; K],
    /// Per loop: Σ (R y'·Q + α' Q_φ) over its own parts.
    rel: [T; K],
    /// With MASS, per subtree j: Σm, Σm x, Σ(m|x|² + I_zz).
    mass: [T; K],
    first: [V2<T>; K],
    second: [T; K],
    /// With MASS, per loop j, over its own parts, per unit ḋ_j: linear
    /// momentum, angular momentum about the origin, and Σ m|v|² + I ω².
    p: [V2<T>; K],
    h: [T; K],
    diag: [T; K],
    /// Per link: its pivot O_k and θ'_k.
    pivots: [V2<T>; K],
    th1s: [T; K],
}

impl<const K: usize, const MASS: bool, T: Real> Acc<K, MASS, T> {
    /// The translational share of a body's Lagrange operator (module docs
    /// of [`crate::algorithms::dynamics`]): mass m, centre x with velocity v and
    /// acceleration a. Adds the slew's share and returns (Q_ρ, Q_h).
    #[inline(always)]
    fn translation(&mut self, m: f64, x: V2<T>, v: V2<T>, a: V2<T>) -> V2<T> {
        let rho = x.x;
        let mr = rho * m;
        self.m11 += mr * rho;
        self.cor += mr * v.x;
        V2::new(a.x * m - mr * self.w1w1, (a.y + self.g) * m)
    }

    /// The rotational share for inertia (izz; the slew's s0, sa, sb) at
    /// angle `rot`, rates w, al. Adds the slew's share and returns Q_φ.
    #[inline(always)]
    fn rotation(&mut self, izz: f64, s0: f64, sa: f64, sb: f64, rot: &Rot<T>, w: T, al: T) -> T {
        // I_s and ½ dI_s/dφ (MassProps::slew_moment).
        let (c2, s2) = rot.double();
        let is = T::cst(s0) - c2 * sa + s2 * sb;
        let hdis = s2 * sa + c2 * sb;
        self.m11 += is;
        self.cor += hdis * w;
        al * izz - self.w1w1 * hdis
    }

    /// Adds a force q at x to subtree j.
    #[inline(always)]
    fn force_to(&mut self, j: usize, x: V2<T>, q: V2<T>) {
        self.force[j] += q;
        self.moment[j] += cross(&x, &q);
    }

    /// Adds mass m at x (second moment m|x|², plus izz if given) to
    /// subtree j.
    #[inline(always)]
    fn mass_to(&mut self, j: usize, m: f64, izz: Option<f64>, x: V2<T>) {
        if MASS {
            let mx = x.scale(m);
            self.mass[j] += T::cst(m);
            self.first[j] += mx;
            self.second[j] += match izz {
                Some(izz) => mx.dot(&x) + izz,
                None => mx.dot(&x),
            };
        }
    }

    /// A body rigidly on link k's frame `f` (the link itself).
    #[inline(always)]
    fn link(&mut self, k: usize, f: &impl Frame<T>, mp: &MassProps) {
        if mp.massless {
            return;
        }
        let p = f.point(&mp.com, mp.on_axis);
        let q = self.translation(mp.m, p.x, p.v, p.a);
        let q_phi = self.rotation(mp.izz, mp.s0, mp.sa, mp.sb, &f.rot(), f.w(), f.al());
        self.force[k] += q;
        self.moment[k] += cross(&p.x, &q) + q_phi;
        self.mass_to(k, mp.m, Some(mp.izz), p.x);
    }

    /// The translational share of a part of loop k in frame `f`, whose
    /// origin moves by `o1` (None: still) and angle by `a1` per unit d_k
    /// relative to link k−1: its force goes to subtree k−1 (it turns with
    /// it), its partial in d_k to loop k.
    #[inline(always)]
    fn part_translation(&mut self, k: usize, f: &impl Frame<T>, o1: Option<V2<T>>, a1: T, mp: &MassProps) {
        if mp.no_mass {
            return;
        }
        let p = f.point(&mp.com, mp.on_axis);
        let q = self.translation(mp.m, p.x, p.v, p.a);
        let jc1 = perp(&p.c) * a1;
        let x1 = match o1 {
            Some(o1) => o1 + jc1,
            None => jc1,
        };
        self.rel[k] += x1.dot(&q);
        if k > 0 {
            self.force_to(k - 1, p.x, q);
            self.mass_to(k - 1, mp.m, None, p.x);
        }
        if MASS {
            let mx1 = x1.scale(mp.m);
            self.p[k] += mx1;
            self.h[k] += cross(&p.x, &mx1);
            self.diag[k] += mx1.dot(&x1);
        }
    }

    /// The rotational share of parts of loop k turning together (angle
    /// `rot` up to a half turn, rates w, al; partial a1), inertias summed.
    #[inline(always)]
    fn part_rotation(&mut self, k: usize, rot: &Rot<T>, w: T, al: T, a1: T, izz: f64, s0: f64, sa: f64, sb: f64) {
        let q_phi = self.rotation(izz, s0, sa, sb, rot, w, al);
        self.rel[k] += a1 * q_phi;
        if k > 0 {
            self.moment[k - 1] += q_phi;
            if MASS {
                self.second[k - 1] += T::cst(izz);
            }
        }
        if MASS {
            let ia1 = a1 * izz;
            self.h[k] += ia1;
            self.diag[k] += ia1 * a1;
        }
    }

    /// A part of loop k that turns alone (rocker, coupler).
    #[inline(always)]
    fn part(&mut self, k: usize, f: &impl Frame<T>, o1: Option<V2<T>>, a1: T, mp: &MassProps) {
        if mp.massless {
            return;
        }
        self.part_translation(k, f, o1, a1, mp);
        self.part_rotation(k, &f.rot(), f.w(), f.al(), a1, mp.izz, mp.s0, mp.sa, mp.sb);
    }

    /// A cylinder of loop k: its barrel in frame `fb`, its rod in `fr`
    /// (the same direction turned half round: the slew sees the same
    /// moment), both turning at the same rates.
    #[inline(always)]
    fn cylinder(&mut self, k: usize, fb: &impl Frame<T>, fr: &Motion<T>, o1_rod: V2<T>, a1: T, b: &MassProps, r: &MassProps) {
        self.part_translation(k, fb, None, a1, b);
        self.part_translation(k, fr, Some(o1_rod), a1, r);
        if !(b.no_inertia && r.no_inertia) {
            let (izz, s0, sa, sb) = (b.izz + r.izz, b.s0 + r.s0, b.sa + r.sa, b.sb + r.sb);
            self.part_rotation(k, &fb.rot(), fb.w(), fb.al(), a1, izz, s0, sa, sb);
        }
    }
}

/// θ(d) of a triangle whose side O–P is fixed in the parent's frame, with
/// θ' and θ'' in d (module docs of [`crate::pass::kane`]); also r = X − O and
/// e = X − P in the parent's frame, e·r = a² − a b cos γ.
#[derive(Debug, Clone, Copy)]
struct Fixed<T> {
    rel: Rot<T>,
    r: V2<T>,
    e: V2<T>,
    th1: T,
    th2: T,
    er: T,
}

impl<T: Real> Fixed<T> {
    /// The direction ψ of the cylinder P → X (length L = d + l0, along e)
    /// relative to the parent, with ψ' and ψ'' in d. In general
    /// ψ' = (e × X')/L², ψ'' = (e × X'' − 2 (e·X') ψ')/L² (see
    /// [`direction`]); here X' = θ' J r, X'' = θ'' J r − θ'² r, and with
    /// e × J r = e·r, e·J r = −e × r, e × r = r × w = −D (D = σ a b sin γ,
    /// θ' D = L):
    /// ψ' = θ' e·r/L², ψ'' = θ'' e·r/L² + (θ' − 2ψ')/L.
    #[inline(always)]
    fn cylinder(&self, inv_l: T) -> (Rot<T>, T, T) {
        let inv_l2 = inv_l * inv_l;
        let a1 = self.th1 * self.er * inv_l2;
        let a2 = self.th2 * self.er * inv_l2 + (self.th1 - a1 * 2.0) * inv_l;
        (Rot { c: self.e.x * inv_l, s: self.e.y * inv_l }, a1, a2)
    }
}

/// Solved at L = d + l0 (L' = 1, L'' = 0) through [`close_fixed`], for
/// joint `at.j`'s loop.
#[inline(always)]
fn fixed<T: Real>(t: &Tri, l: T, inv_l: T, at: &At) -> core::result::Result<Fixed<T>, Refused> {
    let c = close_fixed(t, l, inv_l, at)?;
    let inv_den = c.den.recip();
    // θ' = L L'/D; θ'' = (L'² − θ'² a b cos γ)/D.
    let th1 = l * inv_den;
    let th2 = (T::cst(1.0) - th1 * th1 * c.abc) * inv_den;
    Ok(Fixed { rel: c.rot, r: c.r, e: c.e, th1, th2, er: T::cst(t.aa) - c.abc })
}

/// The direction of a two-point part (P → X, length L) relative to the
/// parent, with its first and second derivatives in d, given X's:
/// ψ' = (e × X')/L², ψ'' = (e × X'' − 2 (e·X') ψ')/L².
#[inline(always)]
fn direction<T: Real>(e: V2<T>, inv_l: T, x1: V2<T>, x2: V2<T>) -> (Rot<T>, T, T) {
    let inv_l2 = inv_l * inv_l;
    let a1 = cross(&e, &x1) * inv_l2;
    let a2 = (cross(&e, &x2) - e.dot(&x1) * 2.0 * a1) * inv_l2;
    (Rot { c: e.x * inv_l, s: e.y * inv_l }, a1, a2)
}

/// What a pass returns: the stroke forces (and slew torque) of the motion,
/// and with `MASS` the projected mass matrix (strokes' block, upper
/// triangle, and the slew's entry).
pub(crate) struct Rnea<const K: usize, T = f64> {
    pub tau1: T,
    pub tau: [T; K],
    pub m11: T,
    pub mbar: [[T; K]; K],
}

/// The pass at strokes d, rates ḋ, accelerations d̈ and slew rates
/// (θ̇1, θ̈1) under gravity g (m/s²; the arm's own, or 0 for the velocity
/// terms alone) (module docs). `m` must be local and have K links. Over
/// any scalar [`Real`]: `f64`, or dual numbers, whose tangents are then
/// the derivatives of the result in the directions d, ḋ, d̈, θ̇1, θ̈1 were
/// seeded with (docs/model.md §13).
#[inline(always)]
pub(crate) fn rnea<const K: usize, const MASS: bool, T: Real>(m: &Mechanism, d: &[T], dd: &[T], ddd: &[T], w1: T, al1: T, g: f64) -> Result<Rnea<K, T>> {
    let (d, dd, ddd) = (&d[..K], &dd[..K], &ddd[..K]);
    let z = sum0::<T>();
    let mut acc = Acc::<K, MASS, T> {
        g,
        w1w1: w1 * w1,
        m11: T::cst(m.base_slew_moment),
        cor: z,
        force: [V2::new(z, z); K],
        moment: [z; K],
        rel: [z; K],
        mass: [z; K],
        first: [V2::new(z, z); K],
        second: [z; K],
        p: [V2::new(z, z); K],
        h: [z; K],
        diag: [z; K],
        pivots: [V2::zero(); K],
        th1s: [T::cst(0.0); K],
    };
    // Forward: link 1 hangs from the still base, link 2 from link 1 (which
    // turns about a still pivot), the rest move in general. Written out so
    // that each step is compiled for its parent's kind.
    let first = step(&mut acc, m, 0, &Base { o: m.base_origin.lift() }, d[0], dd[0], ddd[0])?;
    if K > 1 {
        let mut link = step(&mut acc, m, 1, &first, d[1], dd[1], ddd[1])?;
        for k in 2..K {
            link = step(&mut acc, m, k, &link, d[k], dd[k], ddd[k])?;
        }
    }
    // The slew: I θ̈1 + dI/dt θ̇1 (see Acc::m11).
    let (pivots, th1s) = (acc.pivots, acc.th1s);
    let zero = T::cst(0.0);
    let mut out = Rnea { tau1: acc.m11 * al1 + w1 * 2.0 * acc.cor, tau: [zero; K], m11: acc.m11, mbar: [[zero; K]; K] };
    // Backward: subtree sums, then each stroke's force.
    for k in (0..K).rev() {
        let o = pivots[k];
        out.tau[k] = th1s[k] * (acc.moment[k] - cross(&o, &acc.force[k])) + acc.rel[k];
        if k > 0 {
            let (f, mo) = (acc.force[k], acc.moment[k]);
            acc.force[k - 1] += f;
            acc.moment[k - 1] += mo;
            if MASS {
                let (ms, fi, se) = (acc.mass[k], acc.first[k], acc.second[k]);
                acc.mass[k - 1] += ms;
                acc.first[k - 1] += fi;
                acc.second[k - 1] += se;
            }
        }
    }
    if MASS {
        // Column j: everything that moves with d_j is subtree j (turning
        // about O_j at θ'_j) and loop j's own parts (p_j, h_j, diag_j).
        for j in 0..K {
            let (o, t) = (pivots[j], th1s[j]);
            let (ms, fi, se) = (acc.mass[j], acc.first[j], acc.second[j]);
            // Subtree j per unit ḋ_j: v = t J(x − O): p = t J(Σm x − m O),
            // h = t Σ(m x·(x − O) + I), Σ m|v|² + Iω² = t² Σ(m|x − O|² + I).
            let rel_first = fi - o * ms;
            let p = perp(&rel_first) * t + acc.p[j];
            let h = t * (se - o.dot(&fi)) + acc.h[j];
            out.mbar[j][j] = t * t * (se - o.dot(&fi) * 2.0 + ms * o.norm_squared()) + acc.diag[j];
            for i in 0..j {
                out.mbar[i][j] = th1s[i] * (h - cross(&pivots[i], &p));
            }
        }
    }
    Ok(out)
}

/// Link k and loop k's parts, hanging from `parent` (link k−1, or the
/// base), at stroke dk, rate vk, acceleration ak: adds their wrenches to
/// `acc` and returns link k's frame.
#[inline(always)]
fn step<const K: usize, const MASS: bool, T: Real, P: Frame<T>>(acc: &mut Acc<K, MASS, T>, m: &Mechanism, k: usize, parent: &P, dk: T, vk: T, ak: T) -> Result<P::Child> {
    let j = &m.joints[k];
    let l = dk + j.l0;
    let inv_l = l.recip();
    let vv = vk * vk;
    let at = At { j, margin: m.margin, d: dk.re(), triangle: Triangle::Cylinder, rates: true };
    let link = match &j.drive {
        Drive::Direct(t) => {
            let f = fixed(t, l, inv_l, &at).map_err(|why| at.refuse(why))?;
            let link = parent.child(&t.pivot, t.pivot_on_axis, &f.rel, f.th1 * vk, f.th1 * ak + f.th2 * vv);
            acc.th1s[k] = f.th1;
            if !(j.barrel.massless && j.rod.massless) {
                let (rel, a1, a2) = f.cylinder(inv_l);
                // The barrel at P (t.p: P − O is t.w, its side of the triangle).
                let fb = parent.child(&t.p, t.p_on_axis, &rel, a1 * vk, a1 * ak + a2 * vv);
                // The rod at X = O + r, which turns with θ: X' = θ' J r, in
                // absolute axes θ' J c (c = R r, X's arm from O).
                let x = link.point(&t.x, t.x_on_axis);
                let x1 = perp(&x.c) * f.th1;
                let fr = Motion::at(&x, fb.rot().reversed(), fb.w(), fb.al());
                acc.cylinder(k, &fb, &fr, x1, a1, &j.barrel, &j.rod);
            }
            link
        }
        Drive::FourBar { rocker, coupler, coupler_len, rocker_body, coupler_body, .. } => {
            let fr = fixed(rocker, l, inv_l, &at).map_err(|why| at.refuse(why))?;
            // H = J + r_H turns with the rocker.
            let jh = perp(&fr.r);
            let h = fr.r.plus(&rocker.pivot);
            let (h1, h2) = (jh * fr.th1, jh * fr.th2 - fr.r * (fr.th1 * fr.th1));
            // The coupler triangle: O fixed, P = H moving, |K − H| = ℓ_c.
            let ct = coupler;
            let inv_lc = 1.0 / coupler_len;
            let at = At { triangle: Triangle::Coupler, ..at };
            let c = close_moving(ct, h.minus(&ct.pivot), T::cst(*coupler_len), T::cst(inv_lc), &at).map_err(|why| at.refuse(why))?;
            let (rel, r, e) = (c.rot, c.r, c.e); // e = K − H
            let inv_den = c.den.recip();
            // θ' = e·H'/D; θ'' = (e·H'' + θ'² e·r − |θ' J r − H'|²)/D.
            let jr = perp(&r);
            let th1 = e.dot(&h1) * inv_den;
            let ed1 = jr * th1 - h1;
            let th2 = (e.dot(&h2) + th1 * th1 * e.dot(&r) - ed1.norm_squared()) * inv_den;
            let link = parent.child(&ct.pivot, ct.pivot_on_axis, &rel, th1 * vk, th1 * ak + th2 * vv);
            acc.th1s[k] = th1;
            let rk = parent.child(&rocker.pivot, rocker.pivot_on_axis, &fr.rel, fr.th1 * vk, fr.th1 * ak + fr.th2 * vv);
            // H' in absolute axes: θ'_r J c (c = R r_H, H's arm from J).
            let hp = rk.point(&rocker.x, rocker.x_on_axis);
            let h1w = perp(&hp.c) * fr.th1;
            acc.part(k, &rk, None, fr.th1, rocker_body);
            if !coupler_body.massless {
                // K − H: its d-derivatives θ' J r − H', θ'' J r − θ'² r − H''.
                let ed2 = jr * th2 - r * (th1 * th1) - h2;
                let (crel, c1, c2) = direction(e, T::cst(inv_lc), ed1, ed2);
                let (cw, cal) = parent.rates(c1 * vk, c1 * ak + c2 * vv);
                let f = Motion::at(&hp, parent.turn(&crel), cw, cal);
                acc.part(k, &f, Some(h1w), c1, coupler_body);
            }
            if !(j.barrel.massless && j.rod.massless) {
                let (rel, a1, a2) = fr.cylinder(inv_l);
                let fb = parent.child(&rocker.p, rocker.p_on_axis, &rel, a1 * vk, a1 * ak + a2 * vv);
                let fr = Motion::at(&hp, fb.rot().reversed(), fb.w(), fb.al());
                acc.cylinder(k, &fb, &fr, h1w, a1, &j.barrel, &j.rod);
            }
            link
        }
    };
    acc.pivots[k] = link.origin();
    acc.link(k, &link, &j.body);
    Ok(link)
}
