//! The arm: a validated description, compiled (docs/model.md §2) — the
//! immutable model every algorithm reads (Pinocchio's `Model`).
//!
//! [`Arm`] is built once ([`Arm::from_description`], a preset, a file) and
//! is then immutable, cheap to share (`Send + Sync`). This file holds the
//! type and what it knows of itself (sizes, names, limits); building it
//! (`crate::algorithms::build`) and every algorithm live above it.

use crate::prelude::*;
use crate::description::{Description, Warning};
use crate::model::compile::Names;
use crate::model::hydraulics::Hydraulics;
use crate::model::carrier::Carrier;
use crate::model::{FrameRef, Mechanism};
use alloc::sync::Arc;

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
    // Shared, so that a copy of the arm with another dead-point margin (the
    // simulations' inner arm) allocates nothing: the compiled model and the
    // hydraulic data are plain fixed-size values, the rest is reference
    // counted.
    desc: Arc<Description>,
    pub(crate) names: Arc<Names>,
    warnings: Vec<Warning>,
    /// The compiled hydraulic data, if the description has them.
    pub(crate) hydraulics: Option<Hydraulics>,
    /// The compiled carrier, if the description has one.
    pub(crate) carrier: Option<Carrier>,
}

impl Arm {
    /// The arm of a compiled model and the description it came from, with
    /// no warnings yet (the build step checks the rest and adds them).
    pub(crate) fn compiled(m: Mechanism, desc: Description, names: Names, hydraulics: Option<Hydraulics>) -> Arm {
        Arm { m, desc: Arc::new(desc), names: Arc::new(names), warnings: Vec::new(), hydraulics, carrier: None }
    }

    /// Adds a warning of the build step.
    pub(crate) fn warn(&mut self, w: Warning) {
        self.warnings.push(w);
    }

    /// The same arm with dead-point margin `margin` on |sin μ| (the
    /// simulations evaluate trial stages with half the margin, so that the
    /// margin crossing is located, not refused). Allocates nothing.
    pub(crate) fn with_margin(&self, margin: f64) -> Arm {
        let mut a = self.clone();
        a.m.margin = margin;
        a
    }

    /// Completes the warnings once every check has run (see
    /// [`crate::model::compile::finish_warnings`]).
    pub(crate) fn finish_warnings(&mut self) {
        crate::model::compile::finish_warnings(&self.desc, &mut self.warnings);
    }

    /// The description the arm was built from (validated, as given).
    #[inline]
    pub fn description(&self) -> &Description {
        &self.desc
    }

    /// What validation warned about (e.g. a stroke range that reaches past
    /// where its loop can close, in a description that allows it).
    pub fn warnings(&self) -> &[Warning] {
        &self.warnings
    }

    /// Whether the arm has hydraulic data (docs/model.md §10).
    #[inline]
    pub fn has_hydraulics(&self) -> bool {
        self.hydraulics.is_some()
    }

    /// Whether the arm stands on a carrier with tipping lines
    /// (docs/model.md §11.1).
    #[inline]
    pub fn has_carrier(&self) -> bool {
        self.carrier.is_some()
    }

    /// The names of the carrier's tipping lines, in the description's
    /// order (empty without a carrier).
    pub fn tipping_line_names(&self) -> impl ExactSizeIterator<Item = &str> {
        self.carrier.as_ref().map_or(&[][..], |c| c.lines()).iter().map(|l| l.name.as_str())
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

    /// Whether every loop is local (its fixed pins on the link its joint
    /// hangs from, as on every preset): the dynamics then take the
    /// Newton–Euler route, otherwise the Kane sweep (docs/architecture.md).
    pub fn local_loops(&self) -> bool {
        self.m.local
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

    /// Where a named point sits: its frame and local coordinates.
    pub(crate) fn point_ref(&self, name: &str) -> Option<(FrameRef, crate::planar::V2)> {
        self.names.points.iter().find(|(n, _, _)| n == name).map(|(_, f, at)| (*f, *at))
    }
}
