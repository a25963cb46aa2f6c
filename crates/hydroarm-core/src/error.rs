//! The one error type of the crate.
//!
//! Every fallible function returns [`Error`]; none panics and none returns a
//! non-finite number as a result. Variants carry the offending values so that
//! a message names the bad value and the valid range. Constructing any variant
//! except [`Error::ParameterFile`] does not allocate, so the real-time paths
//! stay allocation-free even when they fail.

/// Which of the two local closed loops (MODEL.md §3) an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Loop {
    /// Loop 1: column, boom and cylinder 1 (triangle A, B, C; stroke d4).
    One,
    /// Loop 2: boom, arm and cylinder 2 (triangle H, F, G; stroke d7).
    Two,
}

impl Loop {
    /// 1 or 2.
    pub fn number(self) -> u8 {
        match self {
            Loop::One => 1,
            Loop::Two => 2,
        }
    }
    /// The name of the stroke that drives the loop: `"d4"` or `"d7"`.
    pub fn stroke_name(self) -> &'static str {
        match self {
            Loop::One => "d4",
            Loop::Two => "d7",
        }
    }
    /// The limit name of the loop's dead point (MODEL.md §3 table).
    pub fn dead_point_name(self) -> &'static str {
        match self {
            Loop::One => "loop1_dead_point",
            Loop::Two => "loop2_dead_point",
        }
    }
}

impl core::fmt::Display for Loop {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "loop {}", self.number())
    }
}

/// Why an end-effector target has no inverse-kinematics solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Unreachable {
    /// The planar distance from joint B to E is outside what the boom and
    /// arm can span for any angles.
    OutOfReach,
    /// Boom and arm can reach E, but only with strokes d4 or d7 outside the
    /// stroke limits (or outside the assembly domain of a loop).
    StrokeLimits,
    /// The strokes are fine but the slew angle θ1 is outside its limits.
    SlewRange,
    /// The solutions that exist take the loops in an assembly mode other
    /// than the configured one.
    AssemblyMode,
    /// E lies on the slew axis, where θ1 is undetermined.
    OnSlewAxis,
}

impl core::fmt::Display for Unreachable {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Unreachable::OutOfReach => "out of reach of boom and arm",
            Unreachable::StrokeLimits => "reachable only with strokes outside the stroke limits",
            Unreachable::SlewRange => "reachable only with theta1 outside the slew range",
            Unreachable::AssemblyMode => "reachable only in another assembly mode of the loops",
            Unreachable::OnSlewAxis => "on the slew axis, where theta1 is undetermined",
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
        /// The parameter's name as in MODEL.md (e.g. `"l11"`).
        name: &'static str,
        /// The value given.
        value: f64,
        /// What the value must satisfy (e.g. `"must be > 0"`).
        requirement: &'static str,
    },
    /// The geometry contradicts itself (MODEL.md §2: l10 + l11 = l1,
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
    #[error(
        "{lp} cannot close at {stroke} = {value}: it closes only for {stroke} in [{min}, {max}]"
    )]
    OutOfAssembly {
        /// The loop.
        lp: Loop,
        /// `"d4"` or `"d7"`.
        stroke: &'static str,
        /// The stroke given (m).
        value: f64,
        /// Smallest stroke at which the loop closes (m).
        min: f64,
        /// Largest stroke at which the loop closes (m).
        max: f64,
    },
    /// A loop is inside its dead-point margin: |sin μ| < margin, Φz is (near)
    /// singular and velocities, accelerations and forces are unbounded.
    #[error(
        "{lp} is at a dead point: |sin mu{n}| = {sin_mu_abs} is below the dead-point margin {margin} ({stroke} = {stroke_value})",
        n = lp.number()
    )]
    DeadPoint {
        /// The loop.
        lp: Loop,
        /// |sin μ| of the loop.
        sin_mu_abs: f64,
        /// The margin in force (`dead_point_margin`).
        margin: f64,
        /// `"d4"` or `"d7"`.
        stroke: &'static str,
        /// The stroke at which it happened (m).
        stroke_value: f64,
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
