//! Building an arm (docs/model.md §2): a description is compiled
//! ([`crate::model::compile`]), then checked where the checks need the
//! kinematic pass — that each loop closes over its stroke range (the
//! assembly scan) and that the projected mass matrix is positive definite —
//! and arms are read from and written to files.

use crate::prelude::*;
use crate::description::{Description, Payload, Warning};
use crate::error::{Error, Result};
use crate::fixed::{Coords, MAX_LINKS};
use crate::model::arm::Arm;
use crate::model::compile::{bad, compile, explain};
use crate::model::hydraulics::Hydraulics;
use crate::model::carrier::Carrier;
use crate::model::Drive;
use crate::pass::kane::{sweep, Frame, NoBodies};
#[cfg(feature = "std")]
use std::path::Path;

#[cfg(feature = "std")]
use crate::files::{self, in_file, Format};

/// Samples per stroke range in the compile-time scan of where a loop closes.
const SCAN_SAMPLES: usize = 401;

impl Arm {
    /// Validates a description and compiles it. Errors name the field
    /// that breaks a rule ([`Error::InvalidDescription`]).
    pub fn from_description(desc: Description) -> Result<Self> {
        let (m, names) = compile(&desc)?;
        let hydraulics = Hydraulics::compile(&desc).map_err(|e| explain(e, &desc))?;
        let carrier = Carrier::compile(&desc)?;
        let mut arm = Arm::compiled(m, desc, names, hydraulics);
        arm.carrier = carrier;
        arm.scan_strokes().map_err(|e| explain(e, arm.description()))?;
        arm.check_mass()?;
        for w in crate::model::hydraulics::plausibility(arm.description()) {
            arm.warn(w);
        }
        arm.finish_warnings();
        Ok(arm)
    }

    /// The same arm with another payload at the tool point.
    pub fn with_payload(&self, payload: Payload) -> Result<Self> {
        let mut d = self.description().clone();
        d.payload = payload;
        Self::from_description(d)
    }

    /// The stroke interval (m) over which loop `k` (0-based) can close at
    /// all, the strokes before it at mid-travel (or, for a loop that cannot
    /// close there, at the stroke nearest mid-travel where it closes);
    /// `None` for k ≥ K. Inside, near both ends the loop is at a dead
    /// point.
    pub fn assembly_domain(&self, k: usize) -> Option<(f64, f64)> {
        self.m.joints().get(k)?;
        let d = self.reference_strokes(k);
        Some(self.domain_at(&d, k))
    }

    /// Strokes for the loops before k at which they all close: mid-travel
    /// where it closes, else the sampled stroke nearest mid-travel, over
    /// its travel and then over its whole closing interval (which need not
    /// be one piece). A barrel pin on a link before the parent makes loop
    /// k's domain depend on them.
    fn reference_strokes(&self, k: usize) -> [f64; MAX_LINKS] {
        let mut d = self.mid_strokes();
        for j in 0..k {
            if self.loop_sin_mu(&d, j).is_some() {
                continue;
            }
            let mid = d[j];
            let (a, b) = self.m.joints[j].stroke;
            let (lo, hi) = self.domain_at(&d, j);
            let mut best: Option<f64> = None;
            for (l, h) in [(a, b), (lo, hi)] {
                if !(l.is_finite() && h.is_finite()) || best.is_some() {
                    continue;
                }
                for i in 0..SCAN_SAMPLES {
                    let x = l + (h - l) * i as f64 / (SCAN_SAMPLES - 1) as f64;
                    d[j] = x;
                    if self.loop_sin_mu(&d, j).is_some() && best.is_none_or(|y| (x - mid).abs() < (y - mid).abs()) {
                        best = Some(x);
                    }
                }
            }
            d[j] = best.unwrap_or(mid);
        }
        d
    }

    /// Loop k's closing interval with the earlier strokes at `d`.
    fn domain_at(&self, d: &[f64; MAX_LINKS], k: usize) -> (f64, f64) {
        let j = &self.m.joints[k];
        match &j.drive {
            Drive::FourBar { domain, .. } => *domain,
            Drive::Direct(t) => {
                // |P − O|: fixed if P is on the parent link, else where the
                // earlier strokes put it.
                let b = if j.p_link == k {
                    (j.p - t.pivot).norm()
                } else {
                    match sweep::<0, MAX_LINKS, false, _, _>(&self.m, &d[..k.max(1)], &[], &[], &mut NoBodies) {
                        Ok(s) => {
                            let base = Frame::<0>::fixed(self.m.base_origin);
                            let p = s.link(&base, j.p_link).position(&j.p);
                            let o = s.link(&base, k).position(&t.pivot);
                            (p - o).norm()
                        }
                        Err(_) => return (f64::NAN, f64::NAN),
                    }
                };
                ((t.a - b).abs() - j.l0, t.a + b - j.l0)
            }
        }
    }

    /// Whether loop k closes (positions only) at strokes `d`, and if so its
    /// smallest |sin μ|.
    fn loop_sin_mu(&self, d: &[f64], k: usize) -> Option<f64> {
        let s = sweep::<0, MAX_LINKS, false, _, _>(&self.m, &d[..=k], &[], &[], &mut NoBodies).ok()?;
        Some(s.loops[k].min_sin_mu().0)
    }

    /// Mid-travel strokes.
    fn mid_strokes(&self) -> [f64; MAX_LINKS] {
        let mut d = [0.0; MAX_LINKS];
        for (k, j) in self.m.joints().iter().enumerate() {
            d[k] = 0.5 * (j.stroke.0 + j.stroke.1);
        }
        d
    }

    /// The smallest interval of strokes in [lo, hi] containing every
    /// sampled stroke at which loop k closes (others at mid-travel),
    /// edges refined by bisection.
    fn scanned_domain(&self, k: usize, lo: f64, hi: f64) -> Option<(f64, f64)> {
        let mut d = self.mid_strokes();
        let mut closes = |x: f64| {
            d[k] = x;
            self.loop_sin_mu(&d, k).is_some()
        };
        let n = SCAN_SAMPLES;
        let at = |i: usize| lo + (hi - lo) * i as f64 / (n - 1) as f64;
        let first = (0..n).find(|&i| closes(at(i)))?;
        let last = (0..n).rev().find(|&i| closes(at(i)))?;
        let mut refine = |inside: f64, outside: f64| {
            let (mut a, mut b) = (inside, outside);
            for _ in 0..60 {
                let mid = 0.5 * (a + b);
                if closes(mid) { a = mid } else { b = mid }
            }
            a
        };
        let min = if first == 0 { at(0) } else { refine(at(first), at(first - 1)) };
        let max = if last == n - 1 { at(n - 1) } else { refine(at(last), at(last + 1)) };
        Some((min, max))
    }

    /// Checks, loop by loop, that the stroke range lies where the loop
    /// closes outside its dead-point margin (an error, or a warning where
    /// the description allows a partial assembly domain), and records each
    /// four-bar's closing interval. A loop that closes nowhere in its
    /// range is always an error.
    fn scan_strokes(&mut self) -> Result<()> {
        let margin = self.m.margin;
        for k in 0..self.m.k {
            let (lo, hi) = self.m.joints[k].stroke;
            // The four-bar's own closing interval, over a generous range.
            if let Drive::FourBar { rocker, .. } = self.m.joints[k].drive {
                let j = &self.m.joints[k];
                let b = (j.p - rocker.pivot).norm();
                let (lmin, lmax) = ((rocker.a - b).abs() - j.l0, rocker.a + b - j.l0);
                let dom = self.scanned_domain(k, lmin.max(-j.l0 * (1.0 - 1e-9)), lmax).unwrap_or((lo, lo));
                if let Drive::FourBar { domain, .. } = &mut self.m.joints[k].drive {
                    *domain = dom;
                }
            }
            // Usable = closes with |sin μ| ≥ margin, over the stroke range
            // (and over the upstream strokes that move the barrel's pin
            // relative to the pivot, at their ends and middle).
            let j = self.m.joints[k];
            let upstream: Vec<usize> = (j.p_link..k).collect();
            let combos = 3usize.pow(upstream.len() as u32);
            let (mut usable, mut unusable) = (0usize, Vec::new());
            let mut d = self.mid_strokes();
            for c in 0..combos {
                let mut cc = c;
                for &u in &upstream {
                    let (a, b) = self.m.joints[u].stroke;
                    d[u] = [a, 0.5 * (a + b), b][cc % 3];
                    cc /= 3;
                }
                // An upstream combination at which an upstream loop cannot
                // close says nothing about this loop.
                if k > 0 && sweep::<0, MAX_LINKS, false, _, _>(&self.m, &d[..k], &[], &[], &mut NoBodies).is_err() {
                    continue;
                }
                for i in 0..SCAN_SAMPLES {
                    let x = lo + (hi - lo) * i as f64 / (SCAN_SAMPLES - 1) as f64;
                    d[k] = x;
                    match self.loop_sin_mu(&d, k) {
                        Some(s) if s >= margin => usable += 1,
                        _ => unusable.push(x),
                    }
                }
            }
            let coord = self.names.coordinates[self.m.stroke_index(k)].clone();
            let field = format!("links[{k}].cylinder.stroke");
            let loop_name = &self.names.loops[k];
            if usable == 0 {
                return Err(bad(
                    field,
                    format!("[{lo}, {hi}]"),
                    format!("loop {loop_name} cannot close anywhere in this stroke range (outside its dead-point margin {margin})"),
                ));
            }
            if let (Some(first), Some(last)) = (unusable.iter().copied().reduce(f64::min), unusable.iter().copied().reduce(f64::max)) {
                let msg = format!(
                    "the stroke range [{lo}, {hi}] m reaches past where loop {loop_name} closes outside its dead-point margin: {coord} in [{first}, {last}] m (sampled) is refused at run time"
                );
                if self.description().allow_partial_assembly {
                    self.warn(Warning { field, message: msg });
                } else {
                    return Err(bad(field, format!("[{lo}, {hi}]"), format!("{msg}; set allow_partial_assembly = true to accept it")));
                }
            }
        }
        Ok(())
    }

    /// The projected mass matrix must be positive definite: checked at
    /// mid-travel.
    fn check_mass(&self) -> Result<()> {
        let d = self.mid_strokes();
        let mut q = Coords::zeros(self.n());
        let s = self.m.slew as usize;
        for k in 0..self.m.k {
            q[s + k] = d[k];
        }
        if s == 1 {
            let (lo, hi) = self.m.slew_limits;
            q[0] = if lo.is_finite() && hi.is_finite() { 0.5 * (lo + hi) } else { 0.0 };
        }
        let zero = Coords::zeros(self.n());
        match self.forward_dynamics(&q, &zero, &zero) {
            Ok(_) | Err(Error::DeadPoint { .. } | Error::OutOfAssembly { .. }) => Ok(()),
            Err(Error::NotPositiveDefinite { .. }) => Err(bad(
                "links",
                "(masses)",
                "the projected mass matrix at mid-travel is singular: every stroke (and the slew) must move some mass or inertia",
            )),
            Err(e) => Err(e),
        }
    }

    /// Loads an arm from a description file, `.toml` or `.json` (by
    /// extension). (The paper's flat-parameter files load through
    /// [`crate::paper::load`].)
    #[cfg(feature = "std")]
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = files::read(path)?;
        let desc = match Format::of(path)? {
            Format::Toml => Description::from_toml_str(&text),
            Format::Json => Description::from_json_str(&text),
        };
        Self::from_description(desc.map_err(|e| in_file(e, path))?)
    }

    /// Parses a TOML description and builds its arm.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        Self::from_description(Description::from_toml_str(text)?)
    }

    /// Parses a JSON description and builds its arm.
    pub fn from_json_str(text: &str) -> Result<Self> {
        Self::from_description(Description::from_json_str(text)?)
    }

    /// Saves the description to a `.toml` or `.json` file (by extension).
    #[cfg(feature = "std")]
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let text = match Format::of(path)? {
            Format::Toml => self.description().to_toml_string()?,
            Format::Json => self.description().to_json_string()?,
        };
        files::write(path, &text)
    }
}
