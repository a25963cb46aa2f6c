//! Load charts and digging forces (docs/model.md §11) for Python: the
//! core's capacity and digging-force results packed into float64 rows
//! (the Python wrapper names the fields and turns the codes into names).

use hydroarm::charts::capacity::{Capacity, RatedBy};
use hydroarm::charts::digging::{DigLimit, DiggingForce};
use hydroarm::charts::Chamber;

/// Width of a packed capacity for n coordinates (a batch's rows must be
/// finite: an unlimited capacity, ∞ in the core, is packed as −1): `[rated,
/// hydraulic, tipping, rated_by (0 hydraulic, 1 tipping), cylinder (-1: none),
/// chamber (0 A, 1 B, -1 none), line (-1: none), pitch, tool (3), q (n)]`.
pub fn capacity_width(n: usize) -> usize {
    11 + n
}

/// Packs a capacity per [`capacity_width`].
pub fn put_capacity(c: &Capacity, out: &mut [f64]) {
    let (cyl, chamber) = match c.cylinder {
        Some((i, ch)) => (i as f64, if ch == Chamber::A { 0.0 } else { 1.0 }),
        None => (-1.0, -1.0),
    };
    let finite = |x: f64| if x.is_finite() { x } else { -1.0 };
    out[..8].copy_from_slice(&[
        finite(c.rated),
        finite(c.hydraulic),
        finite(c.tipping),
        if c.rated_by == RatedBy::Tipping { 1.0 } else { 0.0 },
        cyl,
        chamber,
        c.line.map_or(-1.0, |l| l as f64),
        c.pitch,
    ]);
    out[8..11].copy_from_slice(c.tool.as_slice());
    out[11..].copy_from_slice(&c.q);
}

/// Width of a packed digging force: `[hydraulic, force, limit kind (0
/// hydraulic, 1 holding, 2 tipping, 3 slipping), limit index (the
/// cylinder or line; -1), direction (3), tool (3)]`.
pub const DIGGING_WIDTH: usize = 10;

/// Packs a digging force per [`DIGGING_WIDTH`].
pub fn put_digging(d: &DiggingForce, out: &mut [f64]) {
    let (kind, index) = match d.limit {
        DigLimit::Hydraulic => (0.0, -1.0),
        DigLimit::Holding(i) => (1.0, i as f64),
        DigLimit::Tipping(i) => (2.0, i as f64),
        DigLimit::Slipping => (3.0, -1.0),
    };
    out[..4].copy_from_slice(&[d.hydraulic, d.force, kind, index]);
    out[4..7].copy_from_slice(d.direction.as_slice());
    out[7..10].copy_from_slice(d.tool.as_slice());
}
