//! One triangle of a loop (docs/model.md §3): the child turns about the
//! pivot O until its point X is at distance L from the pin P. With a = |X −
//! O| (a constant of the child) and b = |P − O|, the angle γ at O has
//! cos γ = (a² + b² − L²)/(2ab) and, free of cancellation near a dead point,
//! sin γ = √((a + b − L)(a + b + L)(L − a + b)(L + a − b))/(2ab) (Heron).
//!
//! This file is the loop's joint model (Pinocchio's `jcalc`): every route
//! that closes a triangle — the Kane pass, the Newton–Euler route — closes
//! it with [`close_fixed`] or [`close_moving`] and propagates the rates its
//! own way from the [`Closed`] geometry, so that one solver and one rule
//! decide which states close: the same state is accepted or refused by
//! every route, with the same error.

use crate::error::{Error, LoopRef, Name, Triangle};
use crate::model::{Drive, Joint, Tri};
use crate::planar::{heron2, heron2_of, perp, Rot, V2};
use crate::scalar::Real;

/// Rounding at a domain's edge may push |cos γ| a hair past 1.
pub(crate) const EDGE: f64 = 1e-12;

/// (cos γ, sin γ) of a triangle whose side b is fixed on the parent (the
/// constants of [`Tri`]), at third side `l` (m). `Err((L_min, L_max))`: `l`
/// is outside the triangle inequality of the two fixed sides.
#[inline(always)]
pub(crate) fn fixed_angle<T: Real>(t: &Tri, l: T) -> Result<(T, T), (f64, f64)> {
    let cg = (T::cst(t.a2b2) - l * l) * t.inv_2ab;
    if !(l.re() > 0.0 && cg.re().abs() <= 1.0 + EDGE) {
        return Err((t.a_minus_b.abs(), t.a_plus_b));
    }
    Ok((cg.clamp1(), heron2_of(t.a_plus_b, t.a_minus_b, l) * t.inv_2ab))
}

/// (cos γ, sin γ, 1/(2ab)) of a triangle with sides a (fixed), b = √b2 (m,
/// moving with the strokes) and third side `l`. `Err((L_min, L_max))` as
/// [`fixed_angle`], also for a degenerate side (b or l not positive).
#[inline(always)]
pub(crate) fn moving_angle<T: Real>(a: f64, b: T, b2: T, l: T) -> Result<(T, T, T), (f64, f64)> {
    if !(b.re() > 0.0 && l.re() > 0.0) {
        return Err(((a - b.re()).abs(), a + b.re()));
    }
    let inv_2ab = T::cst(0.5) / (b * a);
    let cg = (b2 + a * a - l * l) * inv_2ab;
    if !(cg.re().abs() <= 1.0 + EDGE) {
        return Err(((a - b.re()).abs(), a + b.re()));
    }
    Ok((cg.clamp1(), heron2(a, b, l) * inv_2ab, inv_2ab))
}

/// The error for joint `j`'s loop failing to close at stroke `d` (m), the
/// third side outside [L_min, L_max]. For a call that needs rates
/// (`rates`), a stroke on the domain's edge to within rounding is a dead
/// point instead: another sum of the same terms may just close it there,
/// flagged, and every rate-level route must then refuse it the same way.
/// Position-level calls refuse it as outside.
#[cold]
pub(crate) fn out_of_assembly(j: &Joint, margin: f64, rates: bool, triangle: Triangle, d: f64, lmin: f64, lmax: f64) -> Error {
    let (min, max) = match (triangle, &j.drive) {
        (Triangle::Coupler, Drive::FourBar { domain, .. }) => *domain,
        _ => (lmin - j.l0, lmax - j.l0),
    };
    let hair = 1e-9 * (1.0 + min.abs() + max.abs());
    if rates && d >= min - hair && d <= max + hair {
        return dead_point(j.loop_ref, j.coordinate, d, triangle, 0.0, margin);
    }
    Error::OutOfAssembly { lp: j.loop_ref, triangle, stroke: j.coordinate, value: d, min, max }
}

/// The error for a loop inside the dead-point margin (|sin μ| < margin).
#[cold]
pub(crate) fn dead_point(lp: LoopRef, stroke: Name, stroke_value: f64, triangle: Triangle, sin_mu_abs: f64, margin: f64) -> Error {
    Error::DeadPoint { lp, triangle, sin_mu_abs, margin, stroke, stroke_value }
}

/// A closed triangle, in the frame its side O → P is given in (link k−1's
/// for a fixed triangle, the arm plane's for a moving one).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Closed<T = f64> {
    /// The child's rotation in that frame: the direction O → X less X's
    /// own direction `x_dir` in the child.
    pub rot: Rot<T>,
    /// r = X − O and e = X − P (m).
    pub r: V2<T>,
    pub e: V2<T>,
    /// r × e = σ a b sin γ (m²): zero at a dead point, the denominator of
    /// every rate.
    pub den: T,
    /// a b cos γ (m²).
    pub abc: T,
    /// sin μ and cos μ, μ the angle from P → X to O → X (the transmission
    /// angle).
    pub sin_mu: T,
    pub cos_mu: T,
}

/// Which triangle of which loop is being closed, at which stroke, for the
/// errors: joint `j`'s loop, its `triangle`, at stroke `d` (m), under the
/// dead-point `margin`; `rates`: the call needs rates, so the margin is
/// checked and the domain's edge is a dead point ([`out_of_assembly`]).
#[derive(Clone, Copy)]
pub(crate) struct At<'a> {
    pub j: &'a Joint,
    pub margin: f64,
    pub d: f64,
    pub triangle: Triangle,
    pub rates: bool,
}

/// Why a triangle did not close, small so that the closed geometry comes
/// back in registers; [`At::refuse`] makes the error of it.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Refused {
    /// The third side outside [L_min, L_max] (m).
    Outside(f64, f64),
    /// |sin μ| below the margin.
    Dead(f64),
}

impl At<'_> {
    /// The error for this triangle's refusal.
    #[cold]
    pub fn refuse(self, why: Refused) -> Error {
        match why {
            Refused::Outside(lmin, lmax) => out_of_assembly(self.j, self.margin, self.rates, self.triangle, self.d, lmin, lmax),
            Refused::Dead(sin_mu) => dead_point(self.j.loop_ref, self.j.coordinate, self.d, self.triangle, sin_mu.abs(), self.margin),
        }
    }

    #[inline(always)]
    fn check<T: Real>(&self, sin_mu: T) -> Result<(), Refused> {
        let s = sin_mu.re();
        if self.rates && !(s.abs() >= self.margin) { Err(Refused::Dead(s)) } else { Ok(()) }
    }
}

/// The child's rotation from the unit direction `ur` of O → X.
#[inline(always)]
fn child_rot<T: Real>(t: &Tri, ur: &V2<T>) -> Rot<T> {
    if t.x_dir_identity { Rot { c: ur.x, s: ur.y } } else { Rot { c: ur.x * t.x_dir.c + ur.y * t.x_dir.s, s: ur.y * t.x_dir.c - ur.x * t.x_dir.s } }
}

/// Closes a triangle whose side O–P is fixed on the parent ([`Tri`]'s
/// constants) at third side `l` = 1/`inv_l` (m), in the parent's frame;
/// with `at.rates`, one inside the dead-point margin is refused.
#[inline(always)]
pub(crate) fn close_fixed<T: Real>(t: &Tri, l: T, inv_l: T, at: &At) -> Result<Closed<T>, Refused> {
    let (cg, sg) = fixed_angle(t, l).map_err(|(lo, hi)| Refused::Outside(lo, hi))?;
    let ur = t.w_hat.by(cg) + t.sigma_jw.by(sg);
    let r = ur.scale(t.a);
    let sin_mu = sg * t.neg_sigma_b * inv_l;
    at.check(sin_mu)?;
    Ok(Closed { rot: child_rot(t, &ur), r, e: r.minus(&t.w), den: sg * t.sigma_ab, abc: cg * t.ab, sin_mu, cos_mu: (T::cst(t.a) - cg * t.b) * inv_l })
}

/// Closes a triangle whose side w = P − O (m) moves, at third side `l` =
/// 1/`inv_l` (m), in the frame w is given in; refused as [`close_fixed`].
#[inline(always)]
pub(crate) fn close_moving<T: Real>(t: &Tri, w: V2<T>, l: T, inv_l: T, at: &At) -> Result<Closed<T>, Refused> {
    let b2 = w.norm_squared();
    let b = b2.sqrt();
    let a = t.a;
    let (cg, sg, _) = moving_angle(a, b, b2, l).map_err(|(lo, hi)| Refused::Outside(lo, hi))?;
    let wh = w * b.recip();
    let ur = wh * cg + perp(&wh) * (sg * t.sigma);
    let r = ur.scale(a);
    let sin_mu = b * -t.sigma * sg * inv_l;
    at.check(sin_mu)?;
    Ok(Closed { rot: child_rot(t, &ur), r, e: r - w, den: b * (t.sigma * a) * sg, abc: b * a * cg, sin_mu, cos_mu: (T::cst(a) - b * cg) * inv_l })
}
