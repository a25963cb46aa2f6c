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
    /// The explicit method's stiffness test found the problem stiff
    /// ([`super::Options::stiffness_test`]): its steps are held at the edge
    /// of its stability region, and a stiff method (RODAS) would take far
    /// fewer.
    Stiff {
        /// Where the stepper stands, s.
        t: f64,
        /// The last estimate of h·λ (> 3.25).
        h_lambda: f64,
    },
}

/// The advice every stiffness message ends with.
pub(crate) const STIFF_ADVICE: &str = "its steps are held at the edge of RK45's stability region; use method RODAS (or auto, which switches)";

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
            StepError::Stiff { t, h_lambda } => write!(f, "the problem is stiff at t = {t} (h·λ ≈ {h_lambda:.2}): {STIFF_ADVICE}"),
        }
    }
}

impl<E: core::fmt::Debug + core::fmt::Display> core::error::Error for StepError<E> {}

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

/// Where a stepper stands and its last accepted step, the part of its
/// state the driver and the dense output read.
#[derive(Debug, Clone)]
pub(crate) struct Trajectory<const N: usize> {
    /// Current time, s: the end of the last accepted step.
    pub(crate) t: f64,
    /// Current state y(t).
    pub(crate) y: SVector<f64, N>,
    /// The bound integrated towards.
    pub(crate) t_bound: f64,
    /// +1 forward in time, −1 backward.
    pub(crate) direction: f64,
    /// Start of the last accepted step and the state there.
    pub(crate) t_old: f64,
    pub(crate) y_old: SVector<f64, N>,
    /// Signed length of the last accepted step (0 before the first).
    pub(crate) h_last: f64,
}

impl<const N: usize> Trajectory<N> {
    /// At (t0, y0), integrating towards t_bound, no step yet.
    pub(crate) fn new(t0: f64, y0: SVector<f64, N>, t_bound: f64) -> Self {
        Trajectory { t: t0, y: y0, t_bound, direction: if t_bound >= t0 { 1.0 } else { -1.0 }, t_old: t0, y_old: y0, h_last: 0.0 }
    }

    /// Moves to the end (t_new, y_new) of an accepted step of signed size h.
    #[inline]
    pub(crate) fn advance(&mut self, t_new: f64, h: f64, y_new: SVector<f64, N>) {
        self.t_old = self.t;
        self.y_old = self.y;
        self.h_last = h;
        self.t = t_new;
        self.y = y_new;
    }
}

/// What the solve driver and the events need of a stepper: the state, the
/// last step's dense output, and one step at a time. Implemented by
/// [`super::Dopri5`], [`super::Rodas4`] and the switching `auto::Auto`.
pub(crate) trait Stepper<const N: usize> {
    /// Where the stepper stands and its last step.
    fn trajectory(&self) -> &Trajectory<N>;
    /// Current time.
    fn t(&self) -> f64 {
        self.trajectory().t
    }
    /// Current state.
    fn y(&self) -> &SVector<f64, N> {
        &self.trajectory().y
    }
    /// The bound integrated towards.
    fn t_bound(&self) -> f64 {
        self.trajectory().t_bound
    }
    /// Whether t is at the bound.
    fn is_finished(&self) -> bool {
        self.t() == self.t_bound()
    }
    /// Signed length of the last step.
    fn h_last(&self) -> f64 {
        self.trajectory().h_last
    }
    /// The time at θ of the last step (exact at both ends).
    fn t_theta(&self, theta: f64) -> f64 {
        let tr = self.trajectory();
        if theta == 1.0 { tr.t } else { tr.t_old + theta * tr.h_last }
    }
    /// (y_old, y) of the last step.
    fn step_ends(&self) -> (&SVector<f64, N>, &SVector<f64, N>) {
        let tr = self.trajectory();
        (&tr.y_old, &tr.y)
    }
    /// The dense output at θ ∈ [0, 1] of the last step (no checks).
    fn dense_theta(&self, theta: f64) -> SVector<f64, N>;
    /// Component i of the dense output's increment y(θ) − y_old.
    fn dense_increment(&self, i: usize, theta: f64) -> f64;
    /// Counters so far.
    fn stats(&self) -> Stats;
    /// Where a switching stepper ([`super::Method::Auto`]) went over to the
    /// stiff method; `None` for the others, or before it switched.
    fn switched_at(&self) -> Option<f64> {
        None
    }
    /// One accepted step (see [`super::Dopri5::step_with`]).
    fn step_with<F, Er, R>(&mut self, rhs: &mut F, recoverable: &mut R) -> Result<StepInfo, StepError<Er>>
    where
        F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, Er>,
        R: FnMut(&Er) -> bool;
}
