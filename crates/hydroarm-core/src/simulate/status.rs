//! How a simulation ended and what it met on the way: the status and the
//! limit crossings both simulations report (docs/model.md §8, §10).

use crate::prelude::*;
use crate::fixed::Coords;
use crate::error::Error;
use crate::integrate::STIFF_ADVICE;

/// One limit crossing (or the dead point that ended the run).
#[derive(Debug, Clone, PartialEq)]
pub struct Crossing {
    /// Which limit: its index in [`crate::Arm::limit_names`] (valve-driven: [`crate::Arm::valve_event_names`]).
    pub limit: usize,
    /// Its name, e.g. `d4_min`, `bucket_linkage_dead_point`.
    pub name: String,
    /// When (s): the last time on the old side, within the event
    /// tolerance of the crossing.
    pub t: f64,
    /// +1 if the coordinate (or |sin μ|) was increasing through the limit,
    /// −1 if decreasing (along the direction of integration).
    pub direction: i8,
    /// q there.
    pub q: Coords,
    /// q̇ there.
    pub qd: Coords,
}

/// How a simulation ended.
#[derive(Debug, Clone, PartialEq)]
pub enum SimStatus<E> {
    /// Reached the end time.
    Completed,
    /// A terminal limit crossing or a dead point ended the run.
    Stopped {
        /// Which limit: its index in [`crate::Arm::limit_names`] (valve-driven: [`crate::Arm::valve_event_names`]).
        limit: usize,
        /// Its name.
        name: String,
        /// When, s.
        t: f64,
    },
    /// The force law returned an error (unchanged here).
    ForceLawFailed {
        /// Where it was called, s.
        t: f64,
        /// Its error.
        error: E,
    },
    /// The force law returned NaN or an infinity, or a vector of the wrong
    /// length (index = its length then).
    NonFiniteForce {
        /// Where, s.
        t: f64,
        /// Which component of τq.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The model refused a state it was asked about.
    ModelFailed {
        /// Where, s.
        t: f64,
        /// The model's error.
        error: Error,
    },
    /// The dynamics returned a non-finite acceleration.
    NonFiniteDerivative {
        /// Where, s.
        t: f64,
    },
    /// The step size needed fell below the minimum.
    StepUnderflow {
        /// Where, s.
        t: f64,
        /// The step size needed, s.
        h: f64,
    },
    /// The step budget (`max_steps`) ran out.
    MaxStepsExceeded {
        /// Where, s.
        t: f64,
        /// The budget.
        max_steps: usize,
    },
    /// RK45's stiffness test found the problem stiff (its steps held at
    /// the edge of its stability region): the method `RODAS`, or `auto`,
    /// solves it in far fewer steps.
    Stiff {
        /// Where, s.
        t: f64,
        /// The last estimate of h·λ (> 3.25).
        h_lambda: f64,
    },
}

impl<E> SimStatus<E> {
    /// Whether the run ended as asked: completed or stopped at a limit.
    pub fn is_success(&self) -> bool {
        matches!(self, SimStatus::Completed | SimStatus::Stopped { .. })
    }
}

impl<E: core::fmt::Display> core::fmt::Display for SimStatus<E> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SimStatus::Completed => write!(f, "the simulation reached its end time"),
            SimStatus::Stopped { name, t, .. } => write!(f, "stopped at {name} at t = {t} s"),
            SimStatus::ForceLawFailed { t, error } => write!(f, "the force law failed at t = {t} s: {error}"),
            SimStatus::NonFiniteForce { t, index, value } => write!(f, "the force law returned tau_q[{index}] = {value} at t = {t} s"),
            SimStatus::ModelFailed { t, error } => write!(f, "the model failed at t = {t} s: {error}"),
            SimStatus::NonFiniteDerivative { t } => write!(f, "the dynamics returned a non-finite acceleration at t = {t} s"),
            SimStatus::StepUnderflow { t, h } => write!(f, "required step size {h:e} s at t = {t} s is too small: the tolerance cannot be met"),
            SimStatus::MaxStepsExceeded { t, max_steps } => write!(f, "max_steps = {max_steps} reached at t = {t} s"),
            SimStatus::Stiff { t, h_lambda } => write!(f, "the problem is stiff at t = {t} s (h·λ ≈ {h_lambda:.2}): {STIFF_ADVICE}"),
        }
    }
}
