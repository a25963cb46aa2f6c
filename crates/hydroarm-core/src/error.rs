//! The one error type of the crate.
//!
//! Every fallible function returns [`Error`]; none panics and none returns a
//! non-finite number as a result. Variants carry the offending values so that
//! a message names the bad value and the valid range. Constructing any variant
//! except [`Error::ParameterFile`] and [`Error::InvalidDescription`] (which
//! only loading and validating a description raise) does not allocate, so
//! the real-time paths stay allocation-free even when they fail.

use crate::prelude::*;
/// Longest name (of a link, point, cylinder, coordinate or loop), bytes.
pub const NAME_CAPACITY: usize = 48;

/// A short name stored inline, so that errors carry the names of the arm's
/// parts without allocating (the real-time paths stay allocation-free when
/// they fail).
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct Name {
    buf: [u8; NAME_CAPACITY],
    len: u8,
}

impl Name {
    /// The empty name.
    pub const EMPTY: Name = Name { buf: [0; NAME_CAPACITY], len: 0 };

    /// `s` as a name, cut at `NAME_CAPACITY` bytes (on a character
    /// boundary); description names are validated to fit.
    pub fn new(s: &str) -> Name {
        let mut end = s.len().min(NAME_CAPACITY);
        while !s.is_char_boundary(end) {
            end -= 1;
        }
        let mut buf = [0; NAME_CAPACITY];
        buf[..end].copy_from_slice(&s.as_bytes()[..end]);
        Name { buf, len: end as u8 }
    }

    /// The name.
    pub fn as_str(&self) -> &str {
        // Built from a &str cut on a character boundary: always UTF-8.
        core::str::from_utf8(&self.buf[..self.len as usize]).unwrap_or("")
    }
}

impl core::fmt::Display for Name {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl core::fmt::Debug for Name {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        core::fmt::Debug::fmt(self.as_str(), f)
    }
}

impl PartialEq<str> for Name {
    fn eq(&self, other: &str) -> bool {
        self.as_str() == other
    }
}
impl PartialEq<&str> for Name {
    fn eq(&self, other: &&str) -> bool {
        self.as_str() == *other
    }
}

/// Which closed loop an error is about: its number (1 for the loop of the
/// first link) and its name from the description.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct LoopRef {
    /// 1-based loop number (= the number of the link it drives).
    pub number: usize,
    /// The loop's name (e.g. `loop1`, `bucket_linkage`).
    pub name: Name,
}

impl core::fmt::Display for LoopRef {
    /// `loop 2`, or `loop 3 (bucket_linkage)` when the name is not just
    /// `loop3`.
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let plain = self.name.as_str().strip_prefix("loop").and_then(|n| n.parse::<usize>().ok()) == Some(self.number);
        if plain {
            write!(f, "loop {}", self.number)
        } else {
            write!(f, "loop {} ({})", self.number, self.name)
        }
    }
}

/// Which triangle of a loop: the cylinder's own (a direct drive, or the
/// rocker's triangle of a four-bar) or the coupler's (four-bar only).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Triangle {
    /// Pivot, barrel pin and rod pin: the cylinder drives the link (direct)
    /// or the rocker (four-bar).
    Cylinder,
    /// Joint pivot, linkage pin and coupler pin of a four-bar.
    Coupler,
}

impl Triangle {
    fn suffix(self) -> &'static str {
        match self {
            Triangle::Cylinder => "",
            Triangle::Coupler => " (its coupler triangle)",
        }
    }
}

/// Why an end-effector target has no inverse-kinematics solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Unreachable {
    /// No angles of the links put the tool point (and pitch) there: the
    /// target is outside the chain's reach.
    OutOfReach,
    /// The links can reach it, but only with strokes outside their limits
    /// (or outside the assembly domain of a loop).
    StrokeLimits,
    /// The strokes are fine but the slew angle is outside its limits.
    SlewRange,
    /// The solutions that exist take the loops in an assembly mode other
    /// than the configured one.
    AssemblyMode,
    /// The target lies on the slew axis, where the slew angle is
    /// undetermined.
    OnSlewAxis,
    /// A fixed-base (planar) arm: the target is off its plane (y ≠ 0).
    OffPlane,
    /// The damped least-squares search (arms with no closed form) did not
    /// converge to the target.
    NotConverged,
}

impl core::fmt::Display for Unreachable {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Unreachable::OutOfReach => "out of reach of the links",
            Unreachable::StrokeLimits => "reachable only with strokes outside the stroke limits",
            Unreachable::SlewRange => "reachable only with the slew angle outside its limits",
            Unreachable::AssemblyMode => "reachable only in another assembly mode of the loops",
            Unreachable::OnSlewAxis => "on the slew axis, where the slew angle is undetermined",
            Unreachable::OffPlane => "off the plane of a fixed-base arm (y must be 0)",
            Unreachable::NotConverged => "the damped least-squares search did not converge to it",
        })
    }
}

/// Errors of hydroarm.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A model parameter has a value it may not take.
    #[error("parameter {name} = {value} is invalid: {requirement}")]
    InvalidParameter {
        /// The parameter's name as in `Params` (docs/model.md §6), e.g. `"l11"`.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What the value must satisfy (e.g. `"must be > 0"`).
        requirement: &'static str,
    },
    /// The paper's geometry contradicts itself (docs/model.md §6: l10 + l11 = l1,
    /// l23 + l21 = l2), or a lower limit is not below its upper limit.
    #[error("parameters are inconsistent: {relation} ({lhs} vs {rhs})")]
    InconsistentParameters {
        /// The relation that fails, e.g. `"l10 + l11 = l1"`.
        relation: &'static str,
        /// Its left-hand side as given.
        lhs: f64,
        /// Its right-hand side as given.
        rhs: f64,
    },
    /// A parameter file could not be read or parsed.
    #[error("parameter file: {0}")]
    ParameterFile(String),
    /// An input is NaN or infinite.
    #[error("input {name}[{index}] = {value} is not finite")]
    NonFinite {
        /// Which argument (e.g. `"q"`, `"qd"`, `"tau"`, `"target"`).
        name: &'static str,
        /// Which entry of it.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// A stroke is outside the range over which its loop can close at all.
    #[error("{lp} cannot close at {stroke} = {value}{part}: it closes only for {stroke} in [{min}, {max}]", part = triangle.suffix())]
    OutOfAssembly {
        /// The loop.
        lp: LoopRef,
        /// Which of its triangles cannot close.
        triangle: Triangle,
        /// The stroke coordinate's name (e.g. `d4`).
        stroke: Name,
        /// The stroke given (m).
        value: f64,
        /// Smallest stroke at which the loop closes (m), here.
        min: f64,
        /// Largest stroke at which the loop closes (m), here.
        max: f64,
    },
    /// A loop is inside its dead-point margin: |sin μ| < margin, Φz is (near)
    /// singular and velocities, accelerations and forces are unbounded.
    #[error(
        "{lp} is at a dead point: |sin mu{n}|{part} = {sin_mu_abs} is below the dead-point margin {margin} ({stroke} = {stroke_value})",
        n = lp.number, part = triangle.suffix()
    )]
    DeadPoint {
        /// The loop.
        lp: LoopRef,
        /// Which of its triangles is at the dead point.
        triangle: Triangle,
        /// |sin μ| of that triangle.
        sin_mu_abs: f64,
        /// The margin in force (`dead_point_margin`).
        margin: f64,
        /// The stroke coordinate's name.
        stroke: Name,
        /// The stroke at which it happened (m).
        stroke_value: f64,
    },
    /// An input has the wrong number of entries for this arm.
    #[error("input {name} has {len} entries; this arm needs {expected}")]
    WrongLength {
        /// Which argument.
        name: &'static str,
        /// Its length.
        len: usize,
        /// The length the arm needs.
        expected: usize,
    },
    /// A name (of a limit, a point, a preset) that the arm does not have.
    #[error("unknown {kind} {name:?}; this arm has: {known}")]
    UnknownName {
        /// What was looked up (e.g. `"limit"`, `"point"`).
        kind: &'static str,
        /// The name given.
        name: String,
        /// The names that exist, comma-separated.
        known: String,
    },
    /// An arm description breaks a rule (docs/model.md §2).
    #[error("{field} = {value} is invalid: {requirement}")]
    InvalidDescription {
        /// The field, as a path (e.g. `links[1].cylinder.from`).
        field: String,
        /// The value given.
        value: String,
        /// What it must satisfy.
        requirement: String,
    },
    /// An end-effector target has no inverse-kinematics solution.
    #[error("target E = ({x}, {y}, {z}) m is unreachable: {why}")]
    Unreachable {
        /// Target x (m).
        x: f64,
        /// Target y (m).
        y: f64,
        /// Target z (m).
        z: f64,
        /// Why.
        why: Unreachable,
    },
    /// A Newton–Raphson solve did not converge.
    #[error("Newton solve of f(s) = 0 did not converge in {iterations} iterations (|f| = {residual})")]
    NotConverged {
        /// Iterations spent.
        iterations: usize,
        /// Residual norm at the end.
        residual: f64,
    },
    /// A matrix that must be symmetric positive definite is not (e.g. M̄
    /// with a negative mass set, or numerically singular).
    #[error("{what} is not positive definite")]
    NotPositiveDefinite {
        /// Which matrix.
        what: &'static str,
    },
    /// A result came out non-finite although the inputs were finite (e.g.
    /// huge inputs overflow).
    #[error("{what} is not finite for finite inputs (inputs too large?)")]
    NonFiniteResult {
        /// What was being computed.
        what: &'static str,
    },
    /// An integrator or simulation option is invalid.
    #[error("option {name} = {value} is invalid: {requirement}")]
    InvalidOption {
        /// Option name (e.g. `"rtol"`).
        name: &'static str,
        /// The value given.
        value: f64,
        /// What the value must satisfy.
        requirement: &'static str,
    },
}

/// Result alias of the crate.
pub type Result<T, E = Error> = core::result::Result<T, E>;

/// Checks that `v` has `expected` entries, all finite; the error names the
/// argument and the entry.
#[inline]
pub(crate) fn check_input(name: &'static str, v: &[f64], expected: usize) -> Result<()> {
    if v.len() != expected {
        return Err(Error::WrongLength { name, len: v.len(), expected });
    }
    check_finite(name, v)
}

/// Checks that every entry of `v` is finite; the error names the argument and
/// the entry.
#[inline]
pub(crate) fn check_finite(name: &'static str, v: &[f64]) -> Result<()> {
    for (index, &value) in v.iter().enumerate() {
        if !value.is_finite() {
            return Err(Error::NonFinite { name, index, value });
        }
    }
    Ok(())
}

/// Turns a non-finite result into an error instead of handing it out.
#[inline]
pub(crate) fn check_result(what: &'static str, v: &[f64]) -> Result<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFiniteResult { what })
    }
}
