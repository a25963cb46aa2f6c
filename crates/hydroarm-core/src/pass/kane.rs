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

#[cfg(not(feature = "std"))]
use crate::prelude::Float;
use crate::error::{Result, Triangle};
use crate::pass::triangle::{close_fixed, close_moving, At, Refused};
use crate::model::{Drive, MassProps, Mechanism, Tri};
use crate::planar::{cross, perp, Rot, V2};

/// A frame of the arm plane: origin, rotation, and (for K > 0) the partial
/// derivatives of both in the strokes, their velocity and acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Frame<const K: usize> {
    pub o: V2,
    pub rot: Rot,
    /// ∂o/∂d_i.
    pub d_o: [V2; K],
    /// ∂φ/∂d_i.
    pub d_phi: [f64; K],
    pub v: V2,
    pub w: f64,
    pub a: V2,
    pub al: f64,
}

/// A point with its partials, velocity and acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pt<const K: usize> {
    pub x: V2,
    pub d: [V2; K],
    pub v: V2,
    pub a: V2,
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

    /// A frame fixed in the arm plane.
    #[inline(always)]
    pub fn fixed(o: V2) -> Frame<K> {
        Frame { o, ..Self::ZERO }
    }

    /// The point at `local` in this frame.
    #[inline(always)]
    pub fn point(&self, local: &V2) -> Pt<K> {
        let r = self.rot.apply(local);
        let jr = perp(&r);
        let mut d = [V2::zeros(); K];
        for i in 0..K {
            d[i] = self.d_o[i] + jr * self.d_phi[i];
        }
        Pt { x: self.o + r, d, v: self.v + jr * self.w, a: self.a + jr * self.al - r * (self.w * self.w) }
    }

    /// Only the position of the point at `local`.
    #[inline(always)]
    pub fn position(&self, local: &V2) -> V2 {
        self.o + self.rot.apply(local)
    }

    /// The same body direction turned half round, at `at` (a rod's frame
    /// from its barrel's).
    #[inline(always)]
    pub fn reversed_at(&self, at: &Pt<K>) -> Frame<K> {
        Frame { o: at.x, rot: self.rot.reversed(), d_o: at.d, v: at.v, a: at.a, ..*self }
    }

    /// As [`Frame::two_point`] (not reversed) where 1/|b − a| is known.
    #[inline(always)]
    pub fn two_point_len(a: &Pt<K>, b: &Pt<K>, inv_l: f64) -> Frame<K> {
        let e = b.x - a.x;
        let inv_l2 = inv_l * inv_l;
        let mut d_phi = [0.0; K];
        for i in 0..K {
            d_phi[i] = cross(&e, &(b.d[i] - a.d[i])) * inv_l2;
        }
        let ed = b.v - a.v;
        let w = cross(&e, &ed) * inv_l2;
        let al = (cross(&e, &(b.a - a.a)) - 2.0 * e.dot(&ed) * w) * inv_l2;
        Frame { o: a.x, rot: Rot { c: e[0] * inv_l, s: e[1] * inv_l }, d_o: a.d, d_phi, v: a.v, w, a: a.a, al }
    }

    /// The frame at `a` with its x axis along b − a (a cylinder's barrel,
    /// or a coupler); `reversed`: at `b`, x along a − b (a rod).
    #[inline(always)]
    pub fn two_point(a: &Pt<K>, b: &Pt<K>, reversed: bool) -> Frame<K> {
        let e = b.x - a.x;
        let l2 = e.norm_squared();
        let inv_l2 = 1.0 / l2;
        let inv_l = inv_l2.sqrt();
        let mut d_phi = [0.0; K];
        for i in 0..K {
            d_phi[i] = cross(&e, &(b.d[i] - a.d[i])) * inv_l2;
        }
        let ed = b.v - a.v;
        let w = cross(&e, &ed) * inv_l2;
        let al = (cross(&e, &(b.a - a.a)) - 2.0 * e.dot(&ed) * w) * inv_l2;
        let rot = Rot { c: e[0] * inv_l, s: e[1] * inv_l };
        let at = if reversed { b } else { a };
        Frame { o: at.x, rot: if reversed { rot.reversed() } else { rot }, d_o: at.d, d_phi, v: at.v, w, a: at.a, al }
    }
}

/// The length of a triangle's third side and its derivatives.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Len<const K: usize> {
    pub l: f64,
    /// ∂L/∂d_i.
    pub dl: [f64; K],
    pub ld: f64,
    pub ldd: f64,
}

/// A solved triangle.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TriOut<const K: usize> {
    /// The child's frame (origin at the pivot).
    pub frame: Frame<K>,
    /// The moving pin X.
    pub x: Pt<K>,
    /// sin μ and cos μ, μ the angle from the cylinder (or coupler) P → X
    /// to the child's arm O → X (the transmission angle).
    pub sin_mu: f64,
    pub cos_mu: f64,
}

/// Closes one triangle (module docs) through [`close_moving`] and carries
/// the partials and rates to the child's frame and its pin X.
#[inline(always)]
pub(crate) fn solve_tri<const K: usize, const RATES: bool>(t: &Tri, o: &Pt<K>, p: &Pt<K>, len: &Len<K>, at: &At) -> core::result::Result<TriOut<K>, Refused> {
    let l = len.l;
    let c = close_moving(t, p.x - o.x, l, 1.0 / l, at)?;
    let (r, e) = (c.r, c.e);
    let jr = perp(&r);
    let mut frame = Frame { o: o.x, rot: c.rot, d_o: o.d, v: o.v, a: o.a, ..Frame::ZERO };
    let mut x = Pt { x: o.x + r, d: o.d, v: o.v, a: o.a };
    if RATES {
        let inv_den = 1.0 / c.den;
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
pub(crate) struct FixedOut<const K: usize> {
    pub frame: Frame<K>,
    /// The child's rotation relative to the parent.
    pub rel: Rot,
    /// The cylinder's direction relative to the parent.
    pub cyl_rel: Rot,
    pub sin_mu: f64,
    pub cos_mu: f64,
}

/// Closes a triangle whose fixed pin P is on the parent link (module docs)
/// through [`close_fixed`], in the parent's frame, where O and P do not
/// move, so that θ̇ = L L̇ / D, θ̈ = (L̇² + L L̈ − θ̇² a b cos γ) / D with
/// D = σ a b sin γ, and the cylinder's angle relative to the parent turns
/// at ψ̇ = κ θ̇, κ = (e·r)/L², ψ̈ = (θ̈ e·r + θ̇² D − 2 L L̇ ψ̇)/L². The
/// absolute frames follow by adding the parent's motion. `k` is the
/// stroke's index among the partials.
#[inline(always)]
pub(crate) fn solve_fixed<const K: usize, const RATES: bool>(
    t: &Tri,
    parent: &Frame<K>,
    len: &Len<K>,
    k: usize,
    cyl: Option<(&Pt<K>, &mut Frame<K>)>,
    at: &At,
) -> core::result::Result<FixedOut<K>, Refused> {
    let l = len.l;
    let inv_l = 1.0 / l;
    let c = close_fixed(t, l, inv_l, at)?;
    let (den, abc) = (c.den, c.abc);
    let o = parent.point(&t.pivot);
    let rot = parent.rot.then(&c.rot);
    let mut frame = Frame { o: o.x, rot, d_o: o.d, d_phi: parent.d_phi, v: o.v, w: parent.w, a: o.a, al: parent.al };
    let cyl_rel = Rot { c: c.e.x * inv_l, s: c.e.y * inv_l };
    let (mut th1, mut thd, mut thdd) = (0.0, 0.0, 0.0);
    if RATES {
        let inv_den = 1.0 / den;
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
            let er = t.aa - abc;
            let inv_l2 = inv_l * inv_l;
            let kappa = er * inv_l2;
            let psid = kappa * thd;
            if k < K {
                f.d_phi[k] += kappa * th1;
            }
            f.w += psid;
            f.al += (thdd * er + thd * thd * den - 2.0 * l * len.ld * psid) * inv_l2;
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
pub(crate) trait Visit<const K: usize> {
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
    fn body(&mut self, k: usize, part: Part, f: &Frame<K>, mp: &MassProps);
    /// The frames of joint k's cylinder (at the barrel pin, along it) and,
    /// for a four-bar, its rocker and coupler.
    #[inline(always)]
    fn loop_frames(&mut self, _k: usize, _cylinder: &Frame<K>, _rocker_coupler: Option<(&Frame<K>, &Frame<K>)>) {}
}

/// A visitor that visits nothing.
pub(crate) struct NoBodies;
impl<const K: usize> Visit<K> for NoBodies {
    const BODIES: bool = false;
    #[inline(always)]
    fn body(&mut self, _k: usize, _part: Part, _f: &Frame<K>, _mp: &MassProps) {}
}

/// The state of one loop after the sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LoopState {
    /// Joint angle of link k relative to link k−1.
    pub theta: Rot,
    /// Cylinder angle (barrel pin → rod pin) relative to link k−1.
    pub psi: Rot,
    /// The cylinder's triangle: (sin μ, cos μ).
    pub mu: (f64, f64),
    /// Four-bar only: rocker and coupler angles relative to link k−1, and
    /// the coupler triangle's (sin μ, cos μ).
    pub rocker: Rot,
    pub coupler: Rot,
    pub mu_coupler: (f64, f64),
    pub four_bar: bool,
}

impl LoopState {
    const NONE: LoopState = LoopState {
        theta: Rot::IDENTITY,
        psi: Rot::IDENTITY,
        mu: (0.0, 1.0),
        rocker: Rot::IDENTITY,
        coupler: Rot::IDENTITY,
        mu_coupler: (0.0, 1.0),
        four_bar: false,
    };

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
pub(crate) struct Swept<const K: usize, const L: usize> {
    pub links: [Frame<K>; L],
    pub rockers: [Frame<K>; L],
    pub loops: [LoopState; L],
}

impl<const K: usize, const L: usize> Swept<K, L> {
    /// Frame of link j (0 = the base).
    #[inline(always)]
    pub fn link(&self, base: &Frame<K>, j: usize) -> Frame<K> {
        if j == 0 { *base } else { self.links[j - 1] }
    }
}

/// A loop's cylinder triangle, closed ([`Cylinder`]).
struct Cylinder<const K: usize> {
    /// The child's frame (the link, or a four-bar's rocker).
    frame: Frame<K>,
    sin_mu: f64,
    cos_mu: f64,
    /// The child's and the cylinder's rotations relative to the parent.
    rel: Rot,
    cyl_rel: Rot,
    /// The rod pin X (only where `want_cyl`, or where P is on another link).
    x: Pt<K>,
}

/// Closes the cylinder triangle `t` of joint k on `parent`, P at `p_local`
/// in `p_parent` (used where P is not on the parent), at the cylinder
/// length `len`; where `want_cyl`, fills the cylinder's frame (at P, along
/// P → X) into `cyl`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn cylinder<const K: usize, const RATES: bool>(
    t: &Tri,
    parent: &Frame<K>,
    p_parent: &Frame<K>,
    p_local: &V2,
    len: &Len<K>,
    k: usize,
    want_cyl: bool,
    at: &At,
    cyl: &mut Frame<K>,
) -> Result<Cylinder<K>> {
    const fn none<const K: usize>() -> Pt<K> {
        Pt { x: V2::zeros(), d: [V2::zeros(); K], v: V2::zeros(), a: V2::zeros() }
    }
    if t.fixed {
        let p = if want_cyl { parent.point(&t.p) } else { none() };
        let f = solve_fixed::<K, RATES>(t, parent, len, k, want_cyl.then_some((&p, cyl)), at).map_err(|why| at.refuse(why))?;
        let x = if want_cyl { f.frame.point(&t.x) } else { none() };
        Ok(Cylinder { frame: f.frame, sin_mu: f.sin_mu, cos_mu: f.cos_mu, rel: f.rel, cyl_rel: f.cyl_rel, x })
    } else {
        let p = p_parent.point(p_local);
        let o = parent.point(&t.pivot);
        let tri = solve_tri::<K, RATES>(t, &o, &p, len, at).map_err(|why| at.refuse(why))?;
        if want_cyl {
            *cyl = Frame::two_point(&p, &tri.x, false);
        }
        let e = parent.rot.apply_inv(&(tri.x.x - p.x));
        let inv = 1.0 / len.l;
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
pub(crate) fn sweep<const K: usize, const L: usize, const RATES: bool, V: Visit<K>>(
    m: &Mechanism,
    d: &[f64],
    dd: &[f64],
    ddd: &[f64],
    vis: &mut V,
) -> Result<Swept<K, L>> {
    let base = Frame::<K>::fixed(m.base_origin);
    let mut out = Swept { links: [Frame::ZERO; L], rockers: [Frame::ZERO; L], loops: [LoopState::NONE; L] };
    let n = m.k.min(d.len());
    for k in 0..L {
        if k >= n {
            break;
        }
        let j = &m.joints[k];
        let parent = if k == 0 { base } else { out.links[k - 1] };
        let stroke = d[k];
        let mut len = Len { l: j.l0 + stroke, dl: [0.0; K], ld: 0.0, ldd: 0.0 };
        if RATES {
            if k < K {
                len.dl[k] = 1.0;
            }
            len.ld = dd.get(k).copied().unwrap_or(0.0);
            len.ldd = ddd.get(k).copied().unwrap_or(0.0);
        }
        let at = At { j, margin: m.margin, d: stroke, triangle: Triangle::Cylinder, rates: RATES };
        let want_cyl = V::LOOPS || (V::BODIES && !(j.barrel.massless && j.rod.massless));
        match &j.drive {
            Drive::Direct(t) => {
                let mut cyl = Frame::ZERO;
                let Cylinder { frame, sin_mu, cos_mu, rel, cyl_rel, x } = cylinder::<K, RATES>(t, &parent, if j.p_link == 0 { &base } else { &out.links[j.p_link - 1] }, &j.p, &len, k, want_cyl, &at, &mut cyl)?;
                out.links[k] = frame;
                if V::STATES {
                    out.loops[k] = LoopState { theta: rel, psi: cyl_rel, mu: (sin_mu, cos_mu), ..LoopState::NONE };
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
                let mut cyl = Frame::ZERO;
                let Cylinder { frame: rframe, sin_mu: sin_r, cos_mu: cos_r, rel: rrel, cyl_rel, .. } =
                    cylinder::<K, RATES>(rocker, &parent, if j.p_link == 0 { &base } else { &out.links[j.p_link - 1] }, &j.p, &len, k, want_cyl, &at, &mut cyl)?;
                out.rockers[k] = rframe;
                let h = rframe.point(&rocker.x);
                let o = parent.point(&coupler.pivot);
                let clen = Len { l: *coupler_len, dl: [0.0; K], ld: 0.0, ldd: 0.0 };
                let cat = At { triangle: Triangle::Coupler, ..at };
                let cp = solve_tri::<K, RATES>(coupler, &o, &h, &clen, &cat).map_err(|why| cat.refuse(why))?;
                out.links[k] = cp.frame;
                if V::STATES {
                    let ec = parent.rot.apply_inv(&(cp.x.x - h.x)) * (1.0 / coupler_len);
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
                    let cf = Frame::two_point_len(&h, &cp.x, 1.0 / coupler_len);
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
