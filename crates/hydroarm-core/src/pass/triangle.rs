//! One triangle of a loop (docs/model.md §3): the child turns about the
//! pivot O until its point X is at distance L from the pin P. With a = |X −
//! O| (a constant of the child) and b = |P − O|, the angle γ at O has
//! cos γ = (a² + b² − L²)/(2ab) and, free of cancellation near a dead point,
//! sin γ = √((a + b − L)(a + b + L)(L − a + b)(L + a − b))/(2ab) (Heron).
//!
//! Every route that closes a triangle — the Kane pass, the Newton–Euler
//! route — calls these functions, so that one rule decides which states
//! close: the same state is accepted or refused by every route, with the
//! same error.

use crate::error::{Error, LoopRef, Name, Triangle};
use crate::model::{Drive, Joint, Tri};
use crate::planar::{heron2, heron2_of};

/// Rounding at a domain's edge may push |cos γ| a hair past 1.
pub(crate) const EDGE: f64 = 1e-12;

/// (cos γ, sin γ) of a triangle whose side b is fixed on the parent (the
/// constants of [`Tri`]), at third side `l` (m). `Err((L_min, L_max))`: `l`
/// is outside the triangle inequality of the two fixed sides.
#[inline(always)]
pub(crate) fn fixed_angle(t: &Tri, l: f64) -> Result<(f64, f64), (f64, f64)> {
    let cg = (t.a2b2 - l * l) * t.inv_2ab;
    if !(l > 0.0 && cg.abs() <= 1.0 + EDGE) {
        return Err((t.a_minus_b.abs(), t.a_plus_b));
    }
    Ok((cg.clamp(-1.0, 1.0), heron2_of(t.a_plus_b, t.a_minus_b, l) * t.inv_2ab))
}

/// (cos γ, sin γ, 1/(2ab)) of a triangle with sides a (fixed), b = √b2 (m,
/// moving with the strokes) and third side `l`. `Err((L_min, L_max))` as
/// [`fixed_angle`], also for a degenerate side (b or l not positive).
#[inline(always)]
pub(crate) fn moving_angle(a: f64, b: f64, b2: f64, l: f64) -> Result<(f64, f64, f64), (f64, f64)> {
    if !(b > 0.0 && l > 0.0) {
        return Err(((a - b).abs(), a + b));
    }
    let inv_2ab = 0.5 / (a * b);
    let cg = (a * a + b2 - l * l) * inv_2ab;
    if !(cg.abs() <= 1.0 + EDGE) {
        return Err(((a - b).abs(), a + b));
    }
    Ok((cg.clamp(-1.0, 1.0), heron2(a, b, l) * inv_2ab, inv_2ab))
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

/// Checks a triangle's transmission sin μ against the dead-point margin.
#[inline(always)]
pub(crate) fn check_margin(j: &Joint, margin: f64, d: f64, sin_mu: f64, triangle: Triangle) -> Result<(), Error> {
    if !(sin_mu.abs() >= margin) {
        return Err(dead_point(j.loop_ref, j.coordinate, d, triangle, sin_mu.abs(), margin));
    }
    Ok(())
}
