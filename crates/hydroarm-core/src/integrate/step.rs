//! What every stepper of this folder shares: the outcome of a step
//! ([`StepInfo`], [`StepError`]), the counters ([`Stats`]), one checked
//! right-hand-side evaluation, and the interface the solve driver and the
//! events use ([`Stepper`]).

use nalgebra::SVector;

/// Function evaluations and step counts of a stepper or a solve.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Right-hand-side evaluations, failed ones included.
    pub nfev: usize,
    /// Accepted steps.
    pub n_accepted: usize,
    /// Rejected step attempts: error test failed, or a trial stage could not
    /// be evaluated (a recoverable right-hand-side error or a non-finite
    /// derivative) and the step was shrunk.
    pub n_rejected: usize,
}

/// One accepted step: it went from `t_old` to `t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepInfo {
    /// Start of the step.
    pub t_old: f64,
    /// End of the step (the stepper's new time).
    pub t: f64,
    /// Rejected attempts before this step was accepted.
    pub rejected: usize,
}

/// Why a stepper took no step. The stepper's state (t, y) is left at the
/// last accepted point, so the solution up to there stays valid.
#[derive(Debug, Clone, PartialEq)]
pub enum StepError<E> {
    /// The stepper is already at its bound: nothing to do.
    Finished {
        /// The bound, s.
        t: f64,
    },
    /// The right-hand side returned an error it could not recover from (at
    /// the accepted point, or at a trial stage where the error is not
    /// recoverable, or a recoverable one persisting down to the smallest
    /// step).
    Rhs {
        /// Where it was evaluated.
        t: f64,
        /// The error, unchanged.
        error: E,
    },
    /// The right-hand side returned a NaN or an infinity: at the accepted
    /// point, or at trial stages all the way down to the smallest step.
    NonFiniteDerivative {
        /// Where it was evaluated.
        t: f64,
        /// The first non-finite component.
        index: usize,
    },
    /// The error test could not be passed with a step of at least the
    /// minimum size: the tolerance cannot be met (or the solution blows up).
    StepUnderflow {
        /// Where the step was attempted.
        t: f64,
        /// The step size that was needed, below the minimum.
        h: f64,
        /// The minimum step size in force there.
        min_step: f64,
    },
    /// `max_steps` accepted steps have been taken since the start.
    MaxSteps {
        /// Where the stepper stands.
        t: f64,
        /// The limit.
        max_steps: usize,
    },
}

impl<E: core::fmt::Display> core::fmt::Display for StepError<E> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            StepError::Finished { t } => write!(f, "the stepper is at its bound t = {t}"),
            StepError::Rhs { t, error } => write!(f, "the right-hand side failed at t = {t}: {error}"),
            StepError::NonFiniteDerivative { t, index } => {
                write!(f, "the right-hand side returned a non-finite derivative (component {index}) at t = {t}")
            }
            StepError::StepUnderflow { t, h, min_step } => {
                write!(f, "required step size {h:e} is below the minimum {min_step:e} at t = {t}: the tolerance cannot be met")
            }
            StepError::MaxSteps { t, max_steps } => write!(f, "max_steps = {max_steps} accepted steps reached at t = {t}"),
        }
    }
}

impl<E: core::fmt::Debug + core::fmt::Display> std::error::Error for StepError<E> {}

/// Why one evaluation of the right-hand side gave no usable derivative.
pub(crate) enum EvalFail<E> {
    /// It returned an error.
    Rhs { t: f64, error: E },
    /// It returned a NaN or an infinity (the first such component).
    NonFinite { t: f64, index: usize },
}

impl<E> EvalFail<E> {
    /// The same failure as a step error.
    pub(crate) fn into_step_error(self) -> StepError<E> {
        match self {
            EvalFail::Rhs { t, error } => StepError::Rhs { t, error },
            EvalFail::NonFinite { t, index } => StepError::NonFiniteDerivative { t, index },
        }
    }
}

/// The index of the first non-finite component of v, if any.
#[inline]
pub(crate) fn first_non_finite<const N: usize>(v: &SVector<f64, N>) -> Option<usize> {
    v.iter().position(|x| !x.is_finite())
}

/// f(t, y), counted in `nfev`, refused if it fails or is not finite.
#[inline]
pub(crate) fn evaluate<F, Er, const N: usize>(rhs: &mut F, t: f64, y: &SVector<f64, N>, nfev: &mut usize) -> Result<SVector<f64, N>, EvalFail<Er>>
where
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, Er>,
{
    *nfev += 1;
    let f = rhs(t, y).map_err(|error| EvalFail::Rhs { t, error })?;
    match first_non_finite(&f) {
        None => Ok(f),
        Some(index) => Err(EvalFail::NonFinite { t, index }),
    }
}

/// What the solve driver and the events need of a stepper: the state, the
/// last step's dense output, and one step at a time. Implemented by
/// [`super::Dopri5`] and [`super::Rodas4`].
pub(crate) trait Stepper<const N: usize> {
    /// Current time.
    fn t(&self) -> f64;
    /// Current state.
    fn y(&self) -> &SVector<f64, N>;
    /// The bound integrated towards.
    fn t_bound(&self) -> f64;
    /// Whether t is at the bound.
    fn is_finished(&self) -> bool {
        self.t() == self.t_bound()
    }
    /// Signed length of the last step.
    fn h_last(&self) -> f64;
    /// The time at θ of the last step (exact at both ends).
    fn t_theta(&self, theta: f64) -> f64;
    /// The dense output at θ ∈ [0, 1] of the last step (no checks).
    fn dense_theta(&self, theta: f64) -> SVector<f64, N>;
    /// Component i of the dense output's increment y(θ) − y_old.
    fn dense_increment(&self, i: usize, theta: f64) -> f64;
    /// (y_old, y) of the last step.
    fn step_ends(&self) -> (&SVector<f64, N>, &SVector<f64, N>);
    /// Counters so far.
    fn stats(&self) -> Stats;
    /// One accepted step (see [`super::Dopri5::step_with`]).
    fn step_with<F, Er, R>(&mut self, rhs: &mut F, recoverable: &mut R) -> Result<StepInfo, StepError<Er>>
    where
        F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, Er>,
        R: FnMut(&Er) -> bool;
}
