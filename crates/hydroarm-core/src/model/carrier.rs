//! The compiled carrier (docs/model.md §11.1): the undercarriage's weight
//! and the tipping lines, each with its outward normal, checked once from
//! the description's `[carrier]` table. Fixed-size (no heap), so that an
//! arm copy stays allocation-free.

use crate::prelude::*;
use crate::description::{Carrier as CarrierDesc, Description};
use crate::error::{Name, Result, NAME_CAPACITY};
use crate::model::compile::{bad, num};
use crate::planar::V2;

/// Most tipping lines of a carrier.
pub const MAX_TIPPING_LINES: usize = 8;

/// A line is refused where the slew axis lies closer to it than this (m):
/// the machine would stand on the line itself.
const MIN_LINE_DISTANCE: f64 = 1e-3;

/// One tipping line on the ground: a point on it and the horizontal unit
/// normal pointing away from the slew axis (out of the support).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Line {
    pub name: Name,
    pub a: V2,
    pub n_out: V2,
}

/// The compiled carrier, in the ground frame (x forward, y left, z up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Carrier {
    pub mass: f64,
    pub com: [f64; 3],
    pub mu: Option<f64>,
    pub lines: [Line; MAX_TIPPING_LINES],
    pub n_lines: usize,
}

impl Carrier {
    /// The tipping lines.
    pub fn lines(&self) -> &[Line] {
        &self.lines[..self.n_lines]
    }

    /// Checks and compiles a description's carrier; `None` if it has none.
    pub(crate) fn compile(d: &Description) -> Result<Option<Carrier>> {
        let Some(c) = &d.carrier else { return Ok(None) };
        let CarrierDesc { mass, com, ground_friction, tipping_lines } = c;
        if !(mass.is_finite() && *mass >= 0.0 && *mass < 1e30) {
            return Err(bad("carrier.mass", num(*mass), "must be finite and >= 0 (kg)"));
        }
        for (i, x) in com.iter().enumerate() {
            if !(x.is_finite() && x.abs() < 1e6) {
                return Err(bad(format!("carrier.com[{i}]"), num(*x), "must be finite, within ±1e6 m"));
            }
        }
        if let Some(mu) = ground_friction
            && !(mu.is_finite() && *mu >= 0.0 && *mu < 1e3)
        {
            return Err(bad("carrier.ground_friction", num(*mu), "must be finite and >= 0 (a friction coefficient, e.g. 0.5)"));
        }
        if tipping_lines.is_empty() || tipping_lines.len() > MAX_TIPPING_LINES {
            return Err(bad(
                "carrier.tipping_lines",
                tipping_lines.len(),
                format!("a carrier needs 1 to {MAX_TIPPING_LINES} tipping lines (e.g. front, rear, left, right)"),
            ));
        }
        let none = Line { name: Name::EMPTY, a: V2::zeros(), n_out: V2::zeros() };
        let mut lines = [none; MAX_TIPPING_LINES];
        for (i, l) in tipping_lines.iter().enumerate() {
            let f = |s: &str| format!("carrier.tipping_lines[{i}].{s}");
            if l.name.is_empty() || l.name.len() > NAME_CAPACITY {
                return Err(bad(f("name"), format!("{:?}", l.name), format!("must be 1 to {NAME_CAPACITY} bytes")));
            }
            if tipping_lines[..i].iter().any(|o| o.name == l.name) {
                return Err(bad(f("name"), format!("{:?}", l.name), "must be unique among the tipping lines"));
            }
            for (p, field) in [(&l.a, "a"), (&l.b, "b")] {
                for (j, x) in p.iter().enumerate() {
                    if !(x.is_finite() && x.abs() < 1e6) {
                        return Err(bad(f(&format!("{field}[{j}]")), num(*x), "must be finite, within ±1e6 m"));
                    }
                }
            }
            let (a, b) = (V2::new(l.a[0], l.a[1]), V2::new(l.b[0], l.b[1]));
            let t = b - a;
            let len = t.norm();
            if !(len > MIN_LINE_DISTANCE) {
                return Err(bad(f("b"), format!("{:?}", l.b), format!("must lie at least {MIN_LINE_DISTANCE} m from a = {:?} (two points fix the line)", l.a)));
            }
            // The normal of t, turned to point away from the slew axis.
            let mut n = V2::new(t[1], -t[0]) / len;
            let dist = -a.dot(&n);
            if dist.abs() < MIN_LINE_DISTANCE {
                return Err(bad(
                    f("a"),
                    format!("{:?}", l.a),
                    format!("the line through a and b passes {} m from the slew axis; the axis must lie at least {MIN_LINE_DISTANCE} m inside every tipping line", num(dist.abs())),
                ));
            }
            if dist > 0.0 {
                n = -n;
            }
            lines[i] = Line { name: Name::new(&l.name), a, n_out: n };
        }
        Ok(Some(Carrier { mass: *mass, com: *com, mu: *ground_friction, lines, n_lines: tipping_lines.len() }))
    }
}
