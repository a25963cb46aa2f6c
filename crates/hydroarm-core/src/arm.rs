//! The arm: a validated description, compiled (docs/model.md §2).
//!
//! [`Arm`] is built once — from a [`Description`], a preset, a file, or the
//! paper's flat [`Params`] — and is then immutable, cheap to share
//! (`Send + Sync`) and read by every algorithm. Building it checks every
//! rule of the description and that each loop closes over its stroke range.

use crate::coords::MAX_LINKS;
use crate::description::validate::{bad, compile, explain, finish_warnings, Names};
use crate::description::{Description, Payload, Warning};
use crate::error::{Error, Result};
use crate::mechanism::{Drive, FrameRef, Mechanism};
use crate::params::Params;
use crate::sweep::{sweep, NoBodies};
use std::path::Path;

/// A hydraulic arm of the class of docs/model.md: an optional slewing base,
/// a chain of 1 to 6 links in the vertical arm plane, each driven by one
/// cylinder directly or through a four-bar linkage.
///
/// Coordinates: q = (θ1, d_1 … d_K) — the slew angle (rad; only if the arm
/// slews) and each cylinder's stroke (m). Every method that takes a state
/// takes q, q̇, q̈ of the arm's own length n ([`Arm::n`]) as anything that
/// views as `&[f64]` (arrays, slices, `Vec`, nalgebra vectors).
///
/// ```
/// use hydroarm::Arm;
/// let arm = Arm::default(); // the paper's arm, the my-hoan-2019 preset
/// assert_eq!(arm.coordinate_names(), ["theta1", "d4", "d7"]);
/// let z = arm.closure(&[0.0, 0.1, 0.1]).unwrap().z;
/// assert!(z[0].abs() < 1e-12); // θ2 = 0 at d4 = 0.1
/// let excavator = Arm::preset("compact-excavator").unwrap();
/// assert_eq!(excavator.n(), 4);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Arm {
    pub(crate) m: Mechanism,
    desc: Description,
    params: Option<Params>,
    pub(crate) names: Names,
    warnings: Vec<Warning>,
    /// The compiled hydraulic data, if the description has them.
    pub(crate) hydraulics: Option<crate::hydraulics::Hydraulics>,
}

impl Default for Arm {
    /// The paper's arm (the `my-hoan-2019` preset).
    fn default() -> Self {
        Arm::new(Params::default()).expect("the paper's parameters are valid")
    }
}

/// Samples per stroke range in the compile-time scan of where a loop closes.
const SCAN_SAMPLES: usize = 401;

impl Arm {
    /// The paper's arm with the given flat parameters: validates them
    /// ([`Params::validate`]) and builds the arm of
    /// [`Params::to_description`].
    pub fn new(params: Params) -> Result<Self> {
        params.validate()?;
        let mut arm = Self::from_description(params.to_description()).map_err(|e| crate::params::name_parameter(e, &params))?;
        arm.params = Some(params);
        Ok(arm)
    }

    /// Validates a description and compiles it. Errors name the field
    /// that breaks a rule ([`Error::InvalidDescription`]).
    pub fn from_description(desc: Description) -> Result<Self> {
        let (m, names) = compile(&desc)?;
        let hydraulics = crate::hydraulics::Hydraulics::compile(&desc).map_err(|e| explain(e, &desc))?;
        let mut arm = Arm { m, desc, params: None, names, warnings: Vec::new(), hydraulics };
        arm.scan_strokes().map_err(|e| explain(e, &arm.desc))?;
        arm.check_mass()?;
        finish_warnings(&arm.desc, &mut arm.warnings);
        Ok(arm)
    }

    /// The paper's arm (same as [`Default`]).
    pub fn paper() -> Self {
        Self::default()
    }

    /// A preset by name ([`crate::presets::NAMES`]).
    ///
    /// ```
    /// use hydroarm::Arm;
    /// let crane = Arm::preset("patu-655-crane").unwrap();
    /// assert!(crane.slews() && crane.links() == 2);
    /// let err = Arm::preset("no-such-arm").unwrap_err();
    /// assert!(err.to_string().contains("compact-excavator")); // names the valid ones
    /// ```
    pub fn preset(name: &str) -> Result<Self> {
        crate::presets::arm(name)
    }

    /// The description the arm was built from (validated, as given).
    #[inline]
    pub fn description(&self) -> &Description {
        &self.desc
    }

    /// The paper's flat parameters, for an arm built from them
    /// ([`Arm::new`], [`Default`], the `my-hoan-2019` preset).
    #[inline]
    pub fn params(&self) -> Option<&Params> {
        self.params.as_ref()
    }

    /// What validation warned about (e.g. a stroke range that reaches past
    /// where its loop can close, in a description that allows it).
    pub fn warnings(&self) -> &[Warning] {
        &self.warnings
    }

    /// The same arm with another payload at the tool point.
    pub fn with_payload(&self, payload: Payload) -> Result<Self> {
        let mut d = self.desc.clone();
        d.payload = payload;
        let mut arm = Self::from_description(d)?;
        arm.params = None;
        Ok(arm)
    }

    /// Whether the arm has hydraulic data (docs/model.md §10).
    #[inline]
    pub fn has_hydraulics(&self) -> bool {
        self.hydraulics.is_some()
    }

    /// n, the number of active coordinates: K strokes, plus 1 if the arm
    /// slews.
    #[inline]
    pub fn n(&self) -> usize {
        self.m.n()
    }

    /// K, the number of links (and cylinders, and loops).
    #[inline]
    pub fn links(&self) -> usize {
        self.m.k
    }

    /// Whether q starts with a slew angle.
    #[inline]
    pub fn slews(&self) -> bool {
        self.m.slew
    }

    /// Gravitational acceleration, m/s².
    #[inline]
    pub fn g(&self) -> f64 {
        self.m.g
    }

    /// The dead-point margin on |sin μ|.
    #[inline]
    pub fn dead_point_margin(&self) -> f64 {
        self.m.margin
    }

    /// Names of q's entries, e.g. `["theta1", "d4", "d7"]`.
    pub fn coordinate_names(&self) -> &[String] {
        &self.names.coordinates
    }

    /// Names of the limits, in the event order of a simulation: the slew's
    /// `{name}_min`, `{name}_max` (if it slews), each stroke's
    /// `{coordinate}_min`, `{coordinate}_max`, then each loop's
    /// `{loop}_dead_point`.
    pub fn limit_names(&self) -> &[String] {
        &self.names.limits
    }

    /// Names of the loops, link order.
    pub fn loop_names(&self) -> &[String] {
        &self.names.loops
    }

    /// Names of the links, base out.
    pub fn link_names(&self) -> &[String] {
        &self.names.links
    }

    /// Names of the cylinders, link order.
    pub fn cylinder_names(&self) -> &[String] {
        &self.names.cylinders
    }

    /// Names of every named point (base first, then link by link; within a
    /// frame alphabetical), the order of [`Arm::points`].
    pub fn point_names(&self) -> impl ExactSizeIterator<Item = &str> {
        self.names.points.iter().map(|(n, _, _)| n.as_str())
    }

    /// The name of the tool point.
    pub fn tool_name(&self) -> &str {
        &self.desc.tool
    }

    /// The lower and upper limit of coordinate `i` of q (rad or m): the
    /// slew limits (±∞ where unlimited), the strokes' travel. `None` for
    /// i ≥ n.
    pub fn coordinate_limits(&self, i: usize) -> Option<(f64, f64)> {
        if i >= self.n() {
            return None;
        }
        if self.m.slew && i == 0 {
            return Some(self.m.slew_limits);
        }
        Some(self.m.joints[i - self.m.slew as usize].stroke)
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
                    match sweep::<0, MAX_LINKS, false, _>(&self.m, &d[..k.max(1)], &[], &[], &mut NoBodies) {
                        Ok(s) => {
                            let base = crate::sweep::Frame::<0>::fixed(self.m.base_origin);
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

    /// Where a named point sits: its frame and local coordinates.
    pub(crate) fn point_ref(&self, name: &str) -> Option<(FrameRef, crate::planar::V2)> {
        self.names.points.iter().find(|(n, _, _)| n == name).map(|(_, f, at)| (*f, *at))
    }

    /// Whether loop k closes (positions only) at strokes `d`, and if so its
    /// smallest |sin μ|.
    fn loop_sin_mu(&self, d: &[f64], k: usize) -> Option<f64> {
        let s = sweep::<0, MAX_LINKS, false, _>(&self.m, &d[..=k], &[], &[], &mut NoBodies).ok()?;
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
                if k > 0 && sweep::<0, MAX_LINKS, false, _>(&self.m, &d[..k], &[], &[], &mut NoBodies).is_err() {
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
                if self.desc.allow_partial_assembly {
                    self.warnings.push(Warning { field, message: msg });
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
        let mut q = crate::coords::Coords::zeros(self.n());
        let s = self.m.slew as usize;
        for k in 0..self.m.k {
            q[s + k] = d[k];
        }
        if s == 1 {
            let (lo, hi) = self.m.slew_limits;
            q[0] = if lo.is_finite() && hi.is_finite() { 0.5 * (lo + hi) } else { 0.0 };
        }
        let zero = crate::coords::Coords::zeros(self.n());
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

    /// Loads an arm from a `.toml` or `.json` file: a description (it has
    /// `links`), or the paper's flat parameters (`l1 … m7`, limits; missing
    /// ones take the paper's values).
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| Error::ParameterFile(format!("cannot read {}: {e}", path.display())))?;
        let json = match Format::of(path)? {
            Format::Toml => false,
            Format::Json => true,
        };
        Self::from_str_as(&text, json).map_err(|e| match e {
            Error::ParameterFile(m) => Error::ParameterFile(format!("{}: {m}", path.display())),
            other => other,
        })
    }

    /// Parses TOML: a description or flat parameters (see [`Arm::load`]).
    pub fn from_toml_str(text: &str) -> Result<Self> {
        Self::from_str_as(text, false)
    }

    /// Parses JSON: a description or flat parameters (see [`Arm::load`]).
    pub fn from_json_str(text: &str) -> Result<Self> {
        Self::from_str_as(text, true)
    }

    fn from_str_as(text: &str, json: bool) -> Result<Self> {
        let has_links = if json {
            serde_json::from_str::<serde_json::Value>(text).ok().and_then(|v| v.get("links").map(|_| ())).is_some()
        } else {
            toml::from_str::<toml::Table>(text).ok().is_some_and(|t| t.contains_key("links"))
        };
        match (has_links, json) {
            (true, false) => Self::from_description(Description::from_toml_str(text)?),
            (true, true) => Self::from_description(Description::from_json_str(text)?),
            (false, false) => Self::new(Params::from_toml_str(text)?),
            (false, true) => Self::new(Params::from_json_str(text)?),
        }
    }

    /// Saves the description to a `.toml` or `.json` file (by extension).
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let text = match Format::of(path)? {
            Format::Toml => self.desc.to_toml_string()?,
            Format::Json => self.desc.to_json_string()?,
        };
        std::fs::write(path, text).map_err(|e| Error::ParameterFile(format!("cannot write {}: {e}", path.display())))
    }
}

pub(crate) enum Format {
    Toml,
    Json,
}

impl Format {
    pub(crate) fn of(path: &Path) -> Result<Self> {
        match path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
            Some("toml") => Ok(Format::Toml),
            Some("json") => Ok(Format::Json),
            _ => Err(Error::ParameterFile(format!("{}: unknown file type; use a .toml or .json extension", path.display()))),
        }
    }
}
