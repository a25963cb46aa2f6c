//! The one pass over the chain (docs/model.md §3–5): for strokes d and their
//! rates ḋ, d̈ it closes every loop in closed form, link by link, and carries
//! along each frame's partial derivatives in d (the partial velocities of
//! Kane's method), its velocity and its acceleration. The bodies are handed
//! to a visitor as they are reached, so dynamics, mass matrix and energy
//! are sums over bodies with nothing stored.
//!
//! Everything is generic over K, the number of partials carried (the arm's
//! number of links, or 0 for positions only), and L, the number of frame
//! slots: so each arm size gets its own unrolled, fixed-size code and
//! nothing is interpreted per call.
//!
//! # One triangle
//!
//! The child body (a link, or a four-bar's rocker) turns about the pivot O
//! (fixed on the parent) until its point X is at distance L from P:
//! with w = P − O, b = |w|, a = |X − O|,
//! cos γ = (a² + b² − L²)/(2ab), X − O = a (cos γ ŵ + σ sin γ Jŵ), where γ
//! is the angle at O and σ = ±1 the assembly mode (X left or right of
//! O → P). With e = X − P and r = X − O, differentiating |e|² = L² gives the
//! child's angular rate and acceleration:
//!
//! ```text
//! φ̇ = (L L̇ − e·(Ȯ − Ṗ)) / (r × e)
//! φ̈ = (L̇² + L L̈ − |ė|² − e·(Ö − P̈) + φ̇² e·r) / (r × e),   ė = Ȯ + φ̇ J r − Ṗ
//! ```
//!
//! and the partials ∂φ/∂d_i by the first line with L̇ → ∂L/∂d_i. The
//! denominator r × e = σ a b sin γ = −a L sin μ vanishes at a dead point.

use crate::error::{Result, Triangle};
use crate::pass::triangle::{close_fixed, close_moving, At, Refused};
use crate::model::{Drive, MassProps, Mechanism, Tri};
use crate::planar::{cross, perp, Rot, V2};
use crate::scalar::Real;

/// A frame of the arm plane: origin, rotation, and (for K > 0) the partial
/// derivatives of both in the strokes, their velocity and acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Frame<const K: usize, T = f64> {
    pub o: V2<T>,
    pub rot: Rot<T>,
    /// ∂o/∂d_i.
    pub d_o: [V2<T>; K],
    /// ∂φ/∂d_i.
    pub d_phi: [T; K],
    pub v: V2<T>,
    pub w: T,
    pub a: V2<T>,
    pub al: T,
}

/// A point with its partials, velocity and acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pt<const K: usize, T = f64> {
    pub x: V2<T>,
    pub d: [V2<T>; K],
    pub v: V2<T>,
    pub a: V2<T>,
}

impl<const K: usize, T: Real> Pt<K, T> {
    /// The origin, still.
    #[inline(always)]
    fn zero() -> Self {
        Pt { x: V2::zero(), d: [V2::zero(); K], v: V2::zero(), a: V2::zero() }
    }
}

impl<const K: usize> Frame<K> {
    pub const ZERO: Frame<K> = Frame {
        o: V2::new(0.0, 0.0),
        rot: Rot::IDENTITY,
        d_o: [V2::new(0.0, 0.0); K],
        d_phi: [0.0; K],
        v: V2::new(0.0, 0.0),
        w: 0.0,
        a: V2::new(0.0, 0.0),
        al: 0.0,
    };
}

impl<const K: usize, T: Real> Frame<K, T> {
    /// The still frame at the origin.
    #[inline(always)]
    pub fn zero() -> Self {
        let z = T::cst(0.0);
        Frame { o: V2::zero(), rot: Rot::identity(), d_o: [V2::zero(); K], d_phi: [z; K], v: V2::zero(), w: z, a: V2::zero(), al: z }
    }

    /// A frame fixed in the arm plane.
    #[inline(always)]
    pub fn fixed(o: V2) -> Self {
        Frame { o: o.lift(), ..Self::zero() }
    }

    /// The point at `local` in this frame.
    #[inline(always)]
    pub fn point(&self, local: &V2) -> Pt<K, T> {
        let r = self.rot.apply(local);
        let jr = perp(&r);
        let mut d = [V2::zero(); K];
        for i in 0..K {
            d[i] = self.d_o[i] + jr * self.d_phi[i];
        }
        Pt { x: self.o + r, d, v: self.v + jr * self.w, a: self.a + jr * self.al - r * (self.w * self.w) }
    }

    /// Only the position of the point at `local`.
    #[inline(always)]
    pub fn position(&self, local: &V2) -> V2<T> {
        self.o + self.rot.apply(local)
    }

    /// The same body direction turned half round, at `at` (a rod's frame
    /// from its barrel's).
    #[inline(always)]
    pub fn reversed_at(&self, at: &Pt<K, T>) -> Self {
        Frame { o: at.x, rot: self.rot.reversed(), d_o: at.d, v: at.v, a: at.a, ..*self }
    }

    /// As [`Frame::two_point`] (not reversed) where 1/|b − a| is known.
    #[inline(always)]
    pub fn two_point_len(a: &Pt<K, T>, b: &Pt<K, T>, inv_l: T) -> Self {
        let e = b.x - a.x;
        let inv_l2 = inv_l * inv_l;
        let mut d_phi = [T::cst(0.0); K];
        for i in 0..K {
            d_phi[i] = cross(&e, &(b.d[i] - a.d[i])) * inv_l2;
        }
        let ed = b.v - a.v;
        let w = cross(&e, &ed) * inv_l2;
        let al = (cross(&e, &(b.a - a.a)) - e.dot(&ed) * 2.0 * w) * inv_l2;
        Frame { o: a.x, rot: Rot { c: e[0] * inv_l, s: e[1] * inv_l }, d_o: a.d, d_phi, v: a.v, w, a: a.a, al }
    }

    /// The frame at `a` with its x axis along b − a (a cylinder's barrel,
    /// or a coupler); `reversed`: at `b`, x along a − b (a rod).
    #[inline(always)]
    pub fn two_point(a: &Pt<K, T>, b: &Pt<K, T>, reversed: bool) -> Self {
        let e = b.x - a.x;
        let l2 = e.norm_squared();
        let inv_l2 = l2.recip();
        let inv_l = inv_l2.sqrt();
        let mut d_phi = [T::cst(0.0); K];
        for i in 0..K {
            d_phi[i] = cross(&e, &(b.d[i] - a.d[i])) * inv_l2;
        }
        let ed = b.v - a.v;
        let w = cross(&e, &ed) * inv_l2;
        let al = (cross(&e, &(b.a - a.a)) - e.dot(&ed) * 2.0 * w) * inv_l2;
        let rot = Rot { c: e[0] * inv_l, s: e[1] * inv_l };
        let at = if reversed { b } else { a };
        Frame { o: at.x, rot: if reversed { rot.reversed() } else { rot }, d_o: at.d, d_phi, v: at.v, w, a: at.a, al }
    }
}

/// The length of a triangle's third side and its derivatives.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Len<const K: usize, T = f64> {
    pub l: T,
    /// ∂L/∂d_i.
    pub dl: [T; K],
    pub ld: T,
    pub ldd: T,
}

/// A solved triangle.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TriOut<const K: usize, T = f64> {
    /// The child's frame (origin at the pivot).
    pub frame: Frame<K, T>,
    /// The moving pin X.
    pub x: Pt<K, T>,
    /// sin μ and cos μ, μ the angle from the cylinder (or coupler) P → X
    /// to the child's arm O → X (the transmission angle).
    pub sin_mu: T,
    pub cos_mu: T,
}

/// Closes one triangle (module docs) through [`close_moving`] and carries
/// the partials and rates to the child's frame and its pin X.
#[inline(always)]
pub(crate) fn solve_tri<const K: usize, const RATES: bool, T: Real>(t: &Tri, o: &Pt<K, T>, p: &Pt<K, T>, len: &Len<K, T>, at: &At) -> core::result::Result<TriOut<K, T>, Refused> {
    let l = len.l;
    let c = close_moving(t, p.x - o.x, l, l.recip(), at)?;
    let (r, e) = (c.r, c.e);
    let jr = perp(&r);
    let mut frame = Frame { o: o.x, rot: c.rot, d_o: o.d, v: o.v, a: o.a, ..Frame::zero() };
    let mut x = Pt { x: o.x + r, d: o.d, v: o.v, a: o.a };
    if RATES {
        let inv_den = c.den.recip();
        for i in 0..K {
            let dp = (l * len.dl[i] - e.dot(&(o.d[i] - p.d[i]))) * inv_den;
            frame.d_phi[i] = dp;
            x.d[i] = o.d[i] + jr * dp;
        }
        let wc = (l * len.ld - e.dot(&(o.v - p.v))) * inv_den;
        let ed = o.v + jr * wc - p.v;
        let al = (len.ld * len.ld + l * len.ldd - ed.norm_squared() - e.dot(&(o.a - p.a)) + wc * wc * e.dot(&r)) * inv_den;
        frame.w = wc;
        frame.al = al;
        x.v = o.v + jr * wc;
        x.a = o.a + jr * al - r * (wc * wc);
    }
    Ok(TriOut { frame, x, sin_mu: c.sin_mu, cos_mu: c.cos_mu })
}

/// A solved triangle whose side O–P is fixed in the parent's frame, with the
/// cylinder's frame (at P, along P → X) where asked for.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FixedOut<const K: usize, T = f64> {
    pub frame: Frame<K, T>,
    /// The child's rotation relative to the parent.
    pub rel: Rot<T>,
    /// The cylinder's direction relative to the parent.
    pub cyl_rel: Rot<T>,
    pub sin_mu: T,
    pub cos_mu: T,
}

/// Closes a triangle whose fixed pin P is on the parent link (module docs)
/// through [`close_fixed`], in the parent's frame, where O and P do not
/// move, so that θ̇ = L L̇ / D, θ̈ = (L̇² + L L̈ − θ̇² a b cos γ) / D with
/// D = σ a b sin γ, and the cylinder's angle relative to the parent turns
/// at ψ̇ = κ θ̇, κ = (e·r)/L², ψ̈ = (θ̈ e·r + θ̇² D − 2 L L̇ ψ̇)/L². The
/// absolute frames follow by adding the parent's motion. `k` is the
/// stroke's index among the partials.
#[inline(always)]
pub(crate) fn solve_fixed<const K: usize, const RATES: bool, T: Real>(
    t: &Tri,
    parent: &Frame<K, T>,
    len: &Len<K, T>,
    k: usize,
    cyl: Option<(&Pt<K, T>, &mut Frame<K, T>)>,
    at: &At,
) -> core::result::Result<FixedOut<K, T>, Refused> {
    let l = len.l;
    let inv_l = l.recip();
    let c = close_fixed(t, l, inv_l, at)?;
    let (den, abc) = (c.den, c.abc);
    let o = parent.point(&t.pivot);
    let rot = parent.rot.then(&c.rot);
    let mut frame = Frame { o: o.x, rot, d_o: o.d, d_phi: parent.d_phi, v: o.v, w: parent.w, a: o.a, al: parent.al };
    let cyl_rel = Rot { c: c.e.x * inv_l, s: c.e.y * inv_l };
    let z = T::cst(0.0);
    let (mut th1, mut thd, mut thdd) = (z, z, z);
    if RATES {
        let inv_den = den.recip();
        th1 = l * inv_den;
        thd = th1 * len.ld;
        thdd = (len.ld * len.ld + l * len.ldd - thd * thd * abc) * inv_den;
        if k < K {
            frame.d_phi[k] += th1;
        }
        frame.w += thd;
        frame.al += thdd;
    }
    if let Some((p, out)) = cyl {
        let mut f = Frame { o: p.x, rot: parent.rot.then(&cyl_rel), d_o: p.d, d_phi: parent.d_phi, v: p.v, w: parent.w, a: p.a, al: parent.al };
        if RATES {
            let er = T::cst(t.aa) - abc;
            let inv_l2 = inv_l * inv_l;
            let kappa = er * inv_l2;
            let psid = kappa * thd;
            if k < K {
                f.d_phi[k] += kappa * th1;
            }
            f.w += psid;
            f.al += (thdd * er + thd * thd * den - l * 2.0 * len.ld * psid) * inv_l2;
        }
        *out = f;
    }
    Ok(FixedOut { frame, rel: c.rot, cyl_rel, sin_mu: c.sin_mu, cos_mu: c.cos_mu })
}

/// Which part of joint k's link and loop a body is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Part {
    Link,
    Barrel,
    Rod,
    Rocker,
    Coupler,
}

/// What [`sweep`] hands each body and each loop's frames to.
pub(crate) trait Visit<const K: usize, T = f64> {
    /// Whether bodies are visited at all (positions-only passes say no,
    /// and the body frames are not even built).
    const BODIES: bool;
    /// Whether [`Visit::loop_frames`] is called.
    const LOOPS: bool = false;
    /// Whether the loop states of the result are filled in (closure and
    /// kinematics want them; dynamics do not).
    const STATES: bool = true;
    /// One body of joint k: its frame and its mass properties in that
    /// frame. Massless bodies are skipped.
    fn body(&mut self, k: usize, part: Part, f: &Frame<K, T>, mp: &MassProps);
    /// The frames of joint k's cylinder (at the barrel pin, along it) and,
    /// for a four-bar, its rocker and coupler.
    #[inline(always)]
    fn loop_frames(&mut self, _k: usize, _cylinder: &Frame<K, T>, _rocker_coupler: Option<(&Frame<K, T>, &Frame<K, T>)>) {}
}

/// A visitor that visits nothing.
pub(crate) struct NoBodies;
impl<const K: usize, T> Visit<K, T> for NoBodies {
    const BODIES: bool = false;
    #[inline(always)]
    fn body(&mut self, _k: usize, _part: Part, _f: &Frame<K, T>, _mp: &MassProps) {}
}

/// The state of one loop after the sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LoopState<T = f64> {
    /// Joint angle of link k relative to link k−1.
    pub theta: Rot<T>,
    /// Cylinder angle (barrel pin → rod pin) relative to link k−1.
    pub psi: Rot<T>,
    /// The cylinder's triangle: (sin μ, cos μ).
    pub mu: (T, T),
    /// Four-bar only: rocker and coupler angles relative to link k−1, and
    /// the coupler triangle's (sin μ, cos μ).
    pub rocker: Rot<T>,
    pub coupler: Rot<T>,
    pub mu_coupler: (T, T),
    pub four_bar: bool,
}

impl<T: Real> LoopState<T> {
    #[inline(always)]
    fn none() -> Self {
        let (z, one) = (T::cst(0.0), T::cst(1.0));
        LoopState { theta: Rot::identity(), psi: Rot::identity(), mu: (z, one), rocker: Rot::identity(), coupler: Rot::identity(), mu_coupler: (z, one), four_bar: false }
    }
}

impl LoopState {
    /// The smaller |sin μ| of the loop's triangles, and which.
    #[inline]
    pub fn min_sin_mu(&self) -> (f64, Triangle) {
        let s = self.mu.0.abs();
        if self.four_bar && self.mu_coupler.0.abs() < s {
            (self.mu_coupler.0.abs(), Triangle::Coupler)
        } else {
            (s, Triangle::Cylinder)
        }
    }
}

/// Everything a sweep leaves behind: the frames of the links and rockers
/// and the state of each loop.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Swept<const K: usize, const L: usize, T = f64> {
    pub links: [Frame<K, T>; L],
    pub rockers: [Frame<K, T>; L],
    pub loops: [LoopState<T>; L],
}

impl<const K: usize, const L: usize, T: Real> Swept<K, L, T> {
    /// Frame of link j (0 = the base).
    #[inline(always)]
    pub fn link(&self, base: &Frame<K, T>, j: usize) -> Frame<K, T> {
        if j == 0 { *base } else { self.links[j - 1] }
    }
}

/// A loop's cylinder triangle, closed ([`Cylinder`]).
struct Cylinder<const K: usize, T> {
    /// The child's frame (the link, or a four-bar's rocker).
    frame: Frame<K, T>,
    sin_mu: T,
    cos_mu: T,
    /// The child's and the cylinder's rotations relative to the parent.
    rel: Rot<T>,
    cyl_rel: Rot<T>,
    /// The rod pin X (only where `want_cyl`, or where P is on another link).
    x: Pt<K, T>,
}

/// Closes the cylinder triangle `t` of joint k on `parent`, P at `p_local`
/// in `p_parent` (used where P is not on the parent), at the cylinder
/// length `len`; where `want_cyl`, fills the cylinder's frame (at P, along
/// P → X) into `cyl`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn cylinder<const K: usize, const RATES: bool, T: Real>(
    t: &Tri,
    parent: &Frame<K, T>,
    p_parent: &Frame<K, T>,
    p_local: &V2,
    len: &Len<K, T>,
    k: usize,
    want_cyl: bool,
    at: &At,
    cyl: &mut Frame<K, T>,
) -> Result<Cylinder<K, T>> {
    if t.fixed {
        let p = if want_cyl { parent.point(&t.p) } else { Pt::zero() };
        let f = solve_fixed::<K, RATES, T>(t, parent, len, k, want_cyl.then_some((&p, cyl)), at).map_err(|why| at.refuse(why))?;
        let x = if want_cyl { f.frame.point(&t.x) } else { Pt::zero() };
        Ok(Cylinder { frame: f.frame, sin_mu: f.sin_mu, cos_mu: f.cos_mu, rel: f.rel, cyl_rel: f.cyl_rel, x })
    } else {
        let p = p_parent.point(p_local);
        let o = parent.point(&t.pivot);
        let tri = solve_tri::<K, RATES, T>(t, &o, &p, len, at).map_err(|why| at.refuse(why))?;
        if want_cyl {
            *cyl = Frame::two_point(&p, &tri.x, false);
        }
        let e = parent.rot.apply_inv(&(tri.x.x - p.x));
        let inv = len.l.recip();
        Ok(Cylinder { frame: tri.frame, sin_mu: tri.sin_mu, cos_mu: tri.cos_mu, rel: tri.frame.rot.minus(&parent.rot), cyl_rel: Rot { c: e[0] * inv, s: e[1] * inv }, x: tri.x })
    }
}

/// Runs the pass at strokes `d` (m), rates `dd` (m/s) and accelerations
/// `ddd` (m/s²) (the last two are read only with `RATES`), visiting every
/// moving body. With `RATES`, a loop inside the dead-point margin is an
/// error; without, it is only recorded in the loop states.
///
/// The callers guarantee d.len() = dd.len() = ddd.len() = arm.k ≤ L and
/// K ∈ {0, arm.k}. The loop runs over the L slots (a constant, so it
/// unrolls and every frame stays in registers) and stops at arm.k.
#[inline(always)]
pub(crate) fn sweep<const K: usize, const L: usize, const RATES: bool, V: Visit<K, T>, T: Real>(
    m: &Mechanism,
    d: &[T],
    dd: &[T],
    ddd: &[T],
    vis: &mut V,
) -> Result<Swept<K, L, T>> {
    let base = Frame::<K, T>::fixed(m.base_origin);
    let mut out = Swept { links: [Frame::zero(); L], rockers: [Frame::zero(); L], loops: [LoopState::none(); L] };
    let n = m.k.min(d.len());
    for k in 0..L {
        if k >= n {
            break;
        }
        let j = &m.joints[k];
        let parent = if k == 0 { base } else { out.links[k - 1] };
        let stroke = d[k];
        let z = T::cst(0.0);
        let mut len = Len { l: stroke + j.l0, dl: [z; K], ld: z, ldd: z };
        if RATES {
            if k < K {
                len.dl[k] = T::cst(1.0);
            }
            len.ld = dd.get(k).copied().unwrap_or(z);
            len.ldd = ddd.get(k).copied().unwrap_or(z);
        }
        let at = At { j, margin: m.margin, d: stroke.re(), triangle: Triangle::Cylinder, rates: RATES };
        let want_cyl = V::LOOPS || (V::BODIES && !(j.barrel.massless && j.rod.massless));
        match &j.drive {
            Drive::Direct(t) => {
                let mut cyl = Frame::zero();
                let Cylinder { frame, sin_mu, cos_mu, rel, cyl_rel, x } = cylinder::<K, RATES, T>(t, &parent, if j.p_link == 0 { &base } else { &out.links[j.p_link - 1] }, &j.p, &len, k, want_cyl, &at, &mut cyl)?;
                out.links[k] = frame;
                if V::STATES {
                    out.loops[k] = LoopState { theta: rel, psi: cyl_rel, mu: (sin_mu, cos_mu), ..LoopState::none() };
                }
                if V::BODIES && !j.body.massless {
                    vis.body(k, Part::Link, &frame, &j.body);
                }
                if want_cyl {
                    if V::BODIES {
                        if !j.barrel.massless {
                            vis.body(k, Part::Barrel, &cyl, &j.barrel);
                        }
                        if !j.rod.massless {
                            vis.body(k, Part::Rod, &cyl.reversed_at(&x), &j.rod);
                        }
                    }
                    if V::LOOPS {
                        vis.loop_frames(k, &cyl, None);
                    }
                }
            }
            Drive::FourBar { rocker, coupler, coupler_len, rocker_body, coupler_body, .. } => {
                let mut cyl = Frame::zero();
                let Cylinder { frame: rframe, sin_mu: sin_r, cos_mu: cos_r, rel: rrel, cyl_rel, .. } =
                    cylinder::<K, RATES, T>(rocker, &parent, if j.p_link == 0 { &base } else { &out.links[j.p_link - 1] }, &j.p, &len, k, want_cyl, &at, &mut cyl)?;
                out.rockers[k] = rframe;
                let h = rframe.point(&rocker.x);
                let o = parent.point(&coupler.pivot);
                let clen = Len { l: T::cst(*coupler_len), dl: [z; K], ld: z, ldd: z };
                let cat = At { triangle: Triangle::Coupler, ..at };
                let cp = solve_tri::<K, RATES, T>(coupler, &o, &h, &clen, &cat).map_err(|why| cat.refuse(why))?;
                out.links[k] = cp.frame;
                if V::STATES {
                    let ec = parent.rot.apply_inv(&(cp.x.x - h.x)) * T::cst(1.0 / coupler_len);
                    out.loops[k] = LoopState {
                        theta: cp.frame.rot.minus(&parent.rot),
                        psi: cyl_rel,
                        mu: (sin_r, cos_r),
                        rocker: rrel,
                        coupler: Rot { c: ec[0], s: ec[1] },
                        mu_coupler: (cp.sin_mu, cp.cos_mu),
                        four_bar: true,
                    };
                }
                if V::BODIES {
                    if !j.body.massless {
                        vis.body(k, Part::Link, &cp.frame, &j.body);
                    }
                    if !rocker_body.massless {
                        vis.body(k, Part::Rocker, &rframe, rocker_body);
                    }
                }
                let want_coupler = V::LOOPS || (V::BODIES && !coupler_body.massless);
                if want_coupler || want_cyl {
                    let cf = Frame::two_point_len(&h, &cp.x, T::cst(1.0 / coupler_len));
                    if V::BODIES {
                        if !coupler_body.massless {
                            vis.body(k, Part::Coupler, &cf, coupler_body);
                        }
                        if want_cyl {
                            if !j.barrel.massless {
                                vis.body(k, Part::Barrel, &cyl, &j.barrel);
                            }
                            if !j.rod.massless {
                                vis.body(k, Part::Rod, &cyl.reversed_at(&h), &j.rod);
                            }
                        }
                    }
                    if V::LOOPS {
                        vis.loop_frames(k, &cyl, Some((&rframe, &cf)));
                    }
                }
            }
        }
    }
    Ok(out)
}
