//! The step-size controller both steppers share (HNW I, §II.4; HNW II,
//! §IV.8): the error norm, the step-size update, the minimum and maximum
//! step, the step budget and the accepted/rejected counts.
//!
//! A step of size h from (t, y) to (t + h, y_new) with local error
//! estimate err passes when ‖err‖ = sqrt(Σ_i (err_i / sc_i)² / n) < 1,
//! sc_i = atol_i + max(|y_i|, |y_new,i|)·rtol (HNW I, eq. (4.11)), over the
//! n components of the state. The next step size is
//! h·min(max_factor, safety·‖err‖^(−1/(p+1))) after an accepted step (never
//! larger than h right after a rejection) and
//! h·max(min_factor, safety·‖err‖^(−1/(p+1))) after a rejected one, p the
//! order of the embedded error estimator (4 for RK45, 3 for RODAS). A trial
//! that cannot be evaluated halves h. Below the minimum step the step
//! fails, with the last cause of rejection.

#[cfg(not(feature = "std"))]
use crate::prelude::Float;
use super::options::Options;
use super::step::StepError;
use nalgebra::SVector;

/// Distance from |t| to the next larger double (one ulp of t).
#[inline]
fn ulp(t: f64) -> f64 {
    let a = t.abs();
    a.next_up() - a
}

/// The weighted RMS error norm of a stepper (module docs).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ErrorNorm<const N: usize> {
    /// Relative tolerance.
    pub(crate) rtol: f64,
    /// Absolute tolerance per component.
    pub(crate) atol: SVector<f64, N>,
    /// Components in the norm (`Options::state_len`), 1 ≤ n ≤ N.
    pub(crate) len: usize,
}

impl<const N: usize> ErrorNorm<N> {
    /// The scale atol + |y|·rtol at one point (the starting step's norms).
    #[inline]
    pub(crate) fn scale(&self, y: &SVector<f64, N>) -> SVector<f64, N> {
        self.atol + y.abs() * self.rtol
    }

    /// The scale atol + max(|y|, |y_new|)·rtol over a step.
    #[inline]
    pub(crate) fn step_scale(&self, y: &SVector<f64, N>, y_new: &SVector<f64, N>) -> SVector<f64, N> {
        self.atol + y.abs().sup(&y_new.abs()) * self.rtol
    }

    /// RMS norm sqrt(Σ (v_i / s_i)² / n) over the first n components.
    #[inline]
    pub(crate) fn rms(&self, v: &SVector<f64, N>, scale: &SVector<f64, N>) -> f64 {
        let n = self.len.min(N);
        if n == 0 {
            return 0.0;
        }
        let mut acc = 0.0;
        for i in 0..n {
            let r = v[i] / scale[i];
            acc += r * r;
        }
        acc.sqrt() / (n as f64).sqrt()
    }

    /// Hairer's first guess of a starting step (HNW I, §II.4; scipy's
    /// `select_initial_step`): 0.01‖y0‖/‖f0‖ (10⁻⁶ if either is tiny),
    /// at most `interval`. Returns it with the scale of the norms.
    pub(crate) fn first_guess(&self, y0: &SVector<f64, N>, f0: &SVector<f64, N>, interval: f64) -> (f64, SVector<f64, N>) {
        let scale = self.scale(y0);
        let d0 = self.rms(y0, &scale);
        let d1 = self.rms(f0, &scale);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
        (h0.min(interval), scale)
    }
}

/// What one attempt of a step came to, as the controller needs it.
pub(crate) enum Attempt<E> {
    /// The error norm of a trial that could be evaluated (passes if < 1;
    /// NaN reads as a failed evaluation with no better cause).
    Norm(f64),
    /// The trial could not be evaluated here (outside the domain of f, a
    /// non-finite value, a singular matrix): halve the step. The cause is
    /// reported if the step underflows next; `None`: report the underflow.
    Halve(Option<StepError<E>>),
    /// The step ends with this error.
    Fail(StepError<E>),
}

/// The step-size controller (module docs): the options it uses, the step
/// size it proposes, and the counts of a run.
#[derive(Debug, Clone)]
pub(crate) struct Controller<const N: usize> {
    /// The error norm.
    pub(crate) norm: ErrorNorm<N>,
    /// The first step size, or `None` to choose it.
    pub(crate) first_step: Option<f64>,
    /// Largest step size.
    pub(crate) max_step: f64,
    min_step: f64,
    max_steps: usize,
    safety: f64,
    min_factor: f64,
    max_factor: f64,
    /// −1/(p + 1), p the order of the error estimator.
    exponent: f64,
    /// |h| proposed for the next step, valid when `h_valid`.
    h_abs: f64,
    h_valid: bool,
    /// Accepted steps since the start or the last restart (the budget).
    run_steps: usize,
    /// Accepted steps and rejected attempts, over restarts.
    n_accepted: usize,
    n_rejected: usize,
}

impl<const N: usize> Controller<N> {
    /// The controller of a stepper whose error estimator has order
    /// `estimator_order`; validates `options` (the error names the first
    /// bad one).
    pub(crate) fn new(options: &Options<N>, estimator_order: f64) -> crate::Result<Self> {
        options.validate()?;
        Ok(Controller {
            norm: ErrorNorm { rtol: options.rtol, atol: options.atol.to_vector(), len: options.norm_len() },
            first_step: options.first_step,
            max_step: options.max_step,
            min_step: options.min_step,
            max_steps: options.max_steps,
            safety: options.safety,
            min_factor: options.min_factor,
            max_factor: options.max_factor,
            exponent: -1.0 / (estimator_order + 1.0),
            h_abs: 0.0,
            h_valid: false,
            run_steps: 0,
            n_accepted: 0,
            n_rejected: 0,
        })
    }

    /// Accepted steps and rejected attempts so far.
    #[inline]
    pub(crate) fn counts(&self) -> (usize, usize) {
        (self.n_accepted, self.n_rejected)
    }

    /// The proposed |h|, once known.
    #[inline]
    pub(crate) fn proposal(&self) -> Option<f64> {
        self.h_valid.then_some(self.h_abs)
    }

    /// Sets the proposal (the fixed-step mode's step).
    #[inline]
    pub(crate) fn set_proposal(&mut self, h_abs: f64) {
        self.h_abs = h_abs;
        self.h_valid = true;
    }

    /// A new run from a restart: the budget starts again; a reversal of
    /// direction drops the proposal.
    pub(crate) fn restart(&mut self, reversed: bool) {
        if reversed {
            self.h_valid = false;
        }
        self.run_steps = 0;
    }

    /// Refuses a step at the bound or past the budget.
    pub(crate) fn check_budget<E>(&self, t: f64, t_bound: f64) -> Result<(), StepError<E>> {
        if t == t_bound {
            return Err(StepError::Finished { t });
        }
        if self.run_steps >= self.max_steps {
            return Err(StepError::MaxSteps { t, max_steps: self.max_steps });
        }
        Ok(())
    }

    /// Counts one accepted step.
    #[inline]
    pub(crate) fn count_accepted(&mut self) {
        self.run_steps += 1;
        self.n_accepted += 1;
    }

    /// The step size to try first at t, with the minimum step there
    /// (`min_step`, but never below 10 ulp of t): the proposal, chosen by
    /// `choose` when there is none yet, bounded by max_step and the
    /// minimum.
    pub(crate) fn start<E>(&mut self, t: f64, choose: impl FnOnce(&Self) -> Result<f64, StepError<E>>) -> Result<(f64, f64), StepError<E>> {
        if !self.h_valid {
            self.h_abs = match self.first_step {
                Some(h) => h,
                None => choose(self)?,
            };
            self.h_valid = true;
        }
        let min_step = self.min_step.max(10.0 * ulp(t));
        Ok((self.h_abs.min(self.max_step).max(min_step), min_step))
    }

    /// Runs the attempts of one step from t towards t_bound in `direction`
    /// (±1), starting with |h| = `h_abs` (from [`Controller::start`]), until
    /// one passes: `attempt(h, t_new)` tries the signed step h ending at
    /// t_new (the bound exactly when it reaches it). Returns (t_new, h, the
    /// rejected attempts) of the accepted one, and proposes the next step.
    pub(crate) fn attempts<E>(
        &mut self,
        t: f64,
        t_bound: f64,
        direction: f64,
        start: (f64, f64),
        mut attempt: impl FnMut(f64, f64) -> Attempt<E>,
    ) -> Result<(f64, f64, usize), StepError<E>> {
        let (mut h_abs, min_step) = start;
        let mut rejected = 0usize;
        let mut last: Option<StepError<E>> = None;
        loop {
            if h_abs < min_step {
                return Err(last.unwrap_or(StepError::StepUnderflow { t, h: h_abs, min_step }));
            }
            let mut t_new = t + direction * h_abs;
            if direction * (t_new - t_bound) > 0.0 {
                t_new = t_bound;
            }
            let h = t_new - t;
            h_abs = h.abs();
            match attempt(h, t_new) {
                Attempt::Norm(err) if err < 1.0 => {
                    let mut factor = if err == 0.0 { self.max_factor } else { self.max_factor.min(self.safety * err.powf(self.exponent)) };
                    if rejected > 0 {
                        factor = factor.min(1.0);
                    }
                    self.h_abs = h_abs * factor;
                    self.count_accepted();
                    return Ok((t_new, h, rejected));
                }
                Attempt::Norm(err) if err.is_nan() => {
                    last = None;
                    h_abs *= 0.5;
                }
                Attempt::Norm(err) => {
                    last = None;
                    h_abs *= self.min_factor.max(self.safety * err.powf(self.exponent));
                }
                Attempt::Halve(cause) => {
                    last = cause;
                    h_abs *= 0.5;
                }
                Attempt::Fail(e) => return Err(e),
            }
            rejected += 1;
            self.n_rejected += 1;
        }
    }
}
