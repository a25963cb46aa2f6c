//! The limits of a load held still (docs/model.md §11.3–11.4), each affine
//! in the load s (a payload mass, a tool force): a cylinder's force
//! F(s) = F₀ + s F₁ must stay in its holding range, a tipping line's
//! overturning moment O(s) = O₀ + s O₁ must stay ≤ 0. Each limit is solved
//! for the largest s ≥ 0 exactly, with no search.

use crate::error::{Error, Result};
use crate::model::arm::Arm;
use crate::model::carrier::{Carrier, Line};
use crate::model::hydraulics::Hydraulics;
use crate::Vector3;

/// A cylinder's chamber (docs/model.md §10.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Chamber {
    /// The cap side: loaded when the cylinder pushes.
    A,
    /// The rod side (annulus): loaded when the cylinder pulls.
    B,
}

impl Chamber {
    /// `"A"` or `"B"`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Chamber::A => "A",
            Chamber::B => "B",
        }
    }
}

/// The largest s ≥ 0 with lo ≤ f0 + s f1 ≤ hi, and the bound that stops it
/// (`Some(true)` the upper, `Some(false)` the lower; `None`: unbounded).
/// Where f0 already breaks a bound, 0 and that bound: no load is held.
#[inline]
pub(crate) fn affine_max(f0: f64, f1: f64, lo: f64, hi: f64) -> (f64, Option<bool>) {
    if f0 > hi {
        return (0.0, Some(true));
    }
    if f0 < lo {
        return (0.0, Some(false));
    }
    if f1 > 0.0 {
        ((hi - f0) / f1, Some(true))
    } else if f1 < 0.0 {
        ((lo - f0) / f1, Some(false))
    } else {
        (f64::INFINITY, None)
    }
}

/// The arm's hydraulic data, or the error that says it has none.
pub(crate) fn hydraulic_data<'a>(arm: &'a Arm, what: &'static str) -> Result<&'a Hydraulics> {
    arm.hydraulics.as_ref().ok_or(Error::InvalidOption { name: "hydraulics", value: f64::NAN, requirement: what })
}

/// The largest load s ≥ 0 that every cylinder except `skip` holds, with
/// cylinder i's force F₀ᵢ + s F₁ᵢ inside its holding range, and which
/// cylinder and chamber bind (`None`: no cylinder limits s).
pub(crate) fn hydraulic_max(h: &Hydraulics, f0: &[f64], f1: &[f64], skip: Option<usize>) -> (f64, Option<(usize, Chamber)>) {
    let mut best = (f64::INFINITY, None);
    for (i, (&a, &b)) in f0.iter().zip(f1).enumerate() {
        if skip == Some(i) {
            continue;
        }
        let (lo, hi) = h.cyl[i].holding_range(h.p_back);
        let (s, bound) = affine_max(a, b, lo, hi);
        if let Some(upper) = bound
            && s < best.0
        {
            best = (s, Some((i, if upper { Chamber::A } else { Chamber::B })));
        }
    }
    best
}

/// The overturning moment about `line` (N·m; > 0 tips the machine over
/// the line) of a weight m g at the world point `at`: m g ((at − a)·n).
#[inline]
pub(crate) fn weight_moment(line: &Line, g: f64, m: f64, at: &Vector3) -> f64 {
    m * g * ((at[0] - line.a[0]) * line.n_out[0] + (at[1] - line.a[1]) * line.n_out[1])
}

/// The overturning moment about `line` of a force `f` (N, world) applied
/// at `at`: ((at − a) × f)·(z × n), with a on the ground.
#[inline]
pub(crate) fn force_moment(line: &Line, f: &Vector3, at: &Vector3) -> f64 {
    let r = Vector3::new(at[0] - line.a[0], at[1] - line.a[1], at[2]);
    let axis = Vector3::new(-line.n_out[1], line.n_out[0], 0.0);
    r.cross(f).dot(&axis)
}

/// The largest load s ≥ 0 with every line's O₀ + s O₁ ≤ 0 (`o0`, `o1` per
/// line, in the carrier's order), and which line binds.
pub(crate) fn tipping_max(c: &Carrier, mut moments: impl FnMut(&Line) -> (f64, f64)) -> (f64, Option<usize>) {
    let mut best = (f64::INFINITY, None);
    for (i, line) in c.lines().iter().enumerate() {
        let (o0, o1) = moments(line);
        let (s, bound) = affine_max(o0, o1, f64::NEG_INFINITY, 0.0);
        if bound.is_some() && s < best.0 {
            best = (s, Some(i));
        }
    }
    best
}
