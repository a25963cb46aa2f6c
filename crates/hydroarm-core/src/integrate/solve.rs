//! The driver: a whole solve from t0 to t1 with output, events and a status,
//! shaped like scipy's `solve_ivp`.

use crate::prelude::*;
use super::auto::Auto;
use super::dopri5::Dopri5;
use super::events::{locate, side, Event, EventHit};
use super::options::{Method, Options};
use super::rodas::Rodas4;
use super::step::{StepError, Stepper, STIFF_ADVICE};
use crate::error::{Error, Result};
use nalgebra::SVector;

/// How a solve ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Status<E> {
    /// Reached the end of the interval.
    Completed,
    /// A terminal event happened.
    TerminalEvent {
        /// Its index among the events given.
        index: usize,
        /// Its time, s.
        t: f64,
    },
    /// The right-hand side returned an error (unchanged here).
    RhsFailed {
        /// Where it was evaluated, s.
        t: f64,
        /// The error.
        error: E,
    },
    /// The right-hand side returned NaN or an infinity.
    NonFiniteDerivative {
        /// Where, s.
        t: f64,
        /// First non-finite component.
        index: usize,
    },
    /// The step size needed fell below the minimum: the tolerance cannot be
    /// met there (or the solution blows up).
    StepUnderflow {
        /// Where, s.
        t: f64,
        /// The step size needed.
        h: f64,
        /// The minimum in force.
        min_step: f64,
    },
    /// `max_steps` accepted steps did not reach the end.
    MaxStepsExceeded {
        /// Where the solve stopped, s.
        t: f64,
        /// The limit.
        max_steps: usize,
    },
    /// RK45's stiffness test found the problem stiff
    /// ([`Options::stiffness_test`]); RODAS, or `auto`, solves it.
    Stiff {
        /// Where the solve stopped, s.
        t: f64,
        /// The last estimate of h·λ (> 3.25).
        h_lambda: f64,
    },
}

impl<E> Status<E> {
    /// scipy's status code: 0 completed, 1 terminal event, −1 failure.
    pub fn code(&self) -> i32 {
        match self {
            Status::Completed => 0,
            Status::TerminalEvent { .. } => 1,
            _ => -1,
        }
    }

    /// Whether the solve ended as asked (completed or at a terminal event).
    pub fn is_success(&self) -> bool {
        self.code() >= 0
    }

    /// A short name of the status (`"completed"`, `"terminal_event"`,
    /// `"rhs_failed"`, `"non_finite_derivative"`, `"step_underflow"`,
    /// `"max_steps_exceeded"`, `"stiff"`).
    pub fn name(&self) -> &'static str {
        match self {
            Status::Completed => "completed",
            Status::TerminalEvent { .. } => "terminal_event",
            Status::RhsFailed { .. } => "rhs_failed",
            Status::NonFiniteDerivative { .. } => "non_finite_derivative",
            Status::StepUnderflow { .. } => "step_underflow",
            Status::MaxStepsExceeded { .. } => "max_steps_exceeded",
            Status::Stiff { .. } => "stiff",
        }
    }

    /// Maps the error type of [`Status::RhsFailed`].
    pub fn map_err<F>(self, f: impl FnOnce(E) -> F) -> Status<F> {
        match self {
            Status::Completed => Status::Completed,
            Status::TerminalEvent { index, t } => Status::TerminalEvent { index, t },
            Status::RhsFailed { t, error } => Status::RhsFailed { t, error: f(error) },
            Status::NonFiniteDerivative { t, index } => Status::NonFiniteDerivative { t, index },
            Status::StepUnderflow { t, h, min_step } => Status::StepUnderflow { t, h, min_step },
            Status::MaxStepsExceeded { t, max_steps } => Status::MaxStepsExceeded { t, max_steps },
            Status::Stiff { t, h_lambda } => Status::Stiff { t, h_lambda },
        }
    }

    pub(crate) fn from_step_error(e: StepError<E>) -> Self {
        match e {
            StepError::Finished { .. } => Status::Completed,
            StepError::Rhs { t, error } => Status::RhsFailed { t, error },
            StepError::NonFiniteDerivative { t, index } => Status::NonFiniteDerivative { t, index },
            StepError::StepUnderflow { t, h, min_step } => Status::StepUnderflow { t, h, min_step },
            StepError::MaxSteps { t, max_steps } => Status::MaxStepsExceeded { t, max_steps },
            StepError::Stiff { t, h_lambda } => Status::Stiff { t, h_lambda },
        }
    }
}

impl<E: core::fmt::Display> core::fmt::Display for Status<E> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Status::Completed => write!(f, "the solver reached the end of the interval"),
            Status::TerminalEvent { index, t } => write!(f, "terminal event {index} at t = {t}"),
            Status::RhsFailed { t, error } => write!(f, "the right-hand side failed at t = {t}: {error}"),
            Status::NonFiniteDerivative { t, index } => {
                write!(f, "the right-hand side returned a non-finite derivative (component {index}) at t = {t}")
            }
            Status::StepUnderflow { t, h, min_step } => write!(
                f,
                "required step size {h:e} is below the minimum {min_step:e} at t = {t}: the tolerance cannot be met"
            ),
            Status::MaxStepsExceeded { t, max_steps } => write!(f, "max_steps = {max_steps} accepted steps reached at t = {t}"),
            Status::Stiff { t, h_lambda } => write!(f, "the problem is stiff at t = {t} (h·λ ≈ {h_lambda:.2}): {STIFF_ADVICE}"),
        }
    }
}

/// The result of a solve: output points, events, status and statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution<const N: usize, E> {
    /// Output times, s: every accepted step end (and t0), or the requested
    /// `t_eval` reached before the solve ended.
    pub t: Vec<f64>,
    /// The state at each output time.
    pub y: Vec<SVector<f64, N>>,
    /// The counted event crossings, in time order.
    pub events: Vec<EventHit<N>>,
    /// How the solve ended.
    pub status: Status<E>,
    /// The last time reached (t1, the terminal event's time, or the last
    /// accepted point before a failure), s.
    pub t_final: f64,
    /// The state at `t_final`.
    pub y_final: SVector<f64, N>,
    /// Right-hand-side evaluations.
    pub nfev: usize,
    /// Accepted steps.
    pub n_accepted: usize,
    /// Rejected step attempts.
    pub n_rejected: usize,
    /// [`Method::Auto`]: the time from which RODAS took the steps (its
    /// stiffness test fired there); `None` where RK45 took them all.
    pub switched_at: Option<f64>,
}

impl<const N: usize, E> Solution<N, E> {
    /// Whether the solve ended as asked (completed or at a terminal event).
    pub fn success(&self) -> bool {
        self.status.is_success()
    }

    /// The times of the crossings of event `index` (scipy's `t_events[index]`).
    pub fn t_events(&self, index: usize) -> Vec<f64> {
        self.events.iter().filter(|h| h.index == index).map(|h| h.t).collect()
    }
}

impl<const N: usize, E: core::fmt::Display> Solution<N, E> {
    /// A human-readable account of how the solve ended.
    pub fn message(&self) -> String {
        self.status.to_string()
    }
}

/// An initial-value problem y' = f(t, y), y(t0) = y0 on [t0, t1] (or
/// [t1, t0] backwards), solved by the method of its [`Options`]
/// (Dormand–Prince 5(4), [`Dopri5`], by default; RODAS 4(3), [`Rodas4`]) with
/// events and dense output at requested times; built step by step and run by
/// [`Ivp::solve`]. [`solve_ivp`] is the short form without events.
///
/// The right-hand side may fail: `f(t, y) -> Result<SVector<f64, N>, E>`.
/// A failure, a non-finite derivative, a step-size underflow or too many
/// steps end the solve with a [`Status`] saying so and the solution up to
/// the last accepted point; only invalid options or inputs are an `Err`.
///
/// # Example
/// ```
/// use hydroarm::integrate::{Direction, Event, Ivp, Options, Status};
/// use hydroarm::nalgebra::Vector2;
/// // A body falling from 10 m: when does it hit the ground?
/// let g = 9.81;
/// let sol = Ivp::new(|_t, y: &Vector2<f64>| Ok::<_, ()>(Vector2::new(y[1], -g)), (0.0, 5.0), Vector2::new(10.0, 0.0))
///     .options(Options::with_tolerances(1e-10, 1e-12))
///     .event(Event::new(|_t, y| y[0]).terminal(true).direction(Direction::Falling))
///     .solve()
///     .unwrap();
/// assert!(matches!(sol.status, Status::TerminalEvent { index: 0, .. }));
/// assert!((sol.t_final - (2.0 * 10.0 / g).sqrt()).abs() < 1e-10);
/// ```
pub struct Ivp<'a, F, E, const N: usize> {
    rhs: F,
    t_span: (f64, f64),
    y0: SVector<f64, N>,
    options: Options<N>,
    t_eval: Option<Vec<f64>>,
    events: Vec<Event<'a, N>>,
    recoverable: Option<Recoverable<'a, E>>,
}

/// A boxed predicate on right-hand-side errors.
type Recoverable<'a, E> = Box<dyn FnMut(&E) -> bool + 'a>;

impl<'a, F, E, const N: usize> Ivp<'a, F, E, N>
where
    F: FnMut(f64, &SVector<f64, N>) -> core::result::Result<SVector<f64, N>, E>,
{
    /// The problem y' = rhs(t, y) on `t_span` = (t0, t1) from y(t0) = y0,
    /// with default [`Options`], output at every step and no events.
    pub fn new(rhs: F, t_span: (f64, f64), y0: SVector<f64, N>) -> Self {
        Ivp { rhs, t_span, y0, options: Options::default(), t_eval: None, events: Vec::new(), recoverable: None }
    }

    /// Sets the options.
    pub fn options(mut self, options: Options<N>) -> Self {
        self.options = options;
        self
    }

    /// Output at these times (within `t_span`, ordered in the direction of
    /// integration) from the dense output, instead of at every step.
    pub fn t_eval(mut self, t_eval: &[f64]) -> Self {
        self.t_eval = Some(t_eval.to_vec());
        self
    }

    /// Adds an event.
    pub fn event(mut self, event: Event<'a, N>) -> Self {
        self.events.push(event);
        self
    }

    /// Declares which right-hand-side errors at a trial stage are
    /// recoverable: the step is halved and retried (see
    /// [`Dopri5::step_with`]). By default none is.
    pub fn recoverable(mut self, recoverable: impl FnMut(&E) -> bool + 'a) -> Self {
        self.recoverable = Some(Box::new(recoverable));
        self
    }

    /// Runs the solve. `Err` only for invalid options or inputs
    /// ([`Error::InvalidOption`], [`Error::NonFinite`]); everything that
    /// happens during the solve is in [`Solution::status`].
    pub fn solve(self) -> Result<Solution<N, E>> {
        let (t0, t1) = self.t_span;
        match self.options.method {
            Method::Rk45 => {
                let stepper = Dopri5::new(t0, self.y0, t1, &self.options)?;
                self.drive(stepper)
            }
            Method::Rodas4 | Method::Auto => {
                if let Some(h) = self.options.fixed_step {
                    return Err(Error::InvalidOption { name: "fixed_step", value: h, requirement: "is for the RK45 method only" });
                }
                if self.options.method == Method::Auto {
                    let stepper = Auto::new(t0, self.y0, t1, &self.options)?;
                    return self.drive(stepper);
                }
                let stepper = Rodas4::new(t0, self.y0, t1, &self.options)?;
                self.drive(stepper)
            }
        }
    }

    /// The solve with a given stepper.
    fn drive<S: Stepper<N>>(self, mut stepper: S) -> Result<Solution<N, E>> {
        let Ivp { mut rhs, t_span: (t0, t1), y0, options, t_eval, mut events, recoverable } = self;
        let dir = if t1 >= t0 { 1.0 } else { -1.0 };
        if let Some(te) = &t_eval {
            let mut prev = t0;
            for &t in te {
                let inside = dir * (t - t0) >= 0.0 && dir * (t1 - t) >= 0.0;
                if !t.is_finite() || !inside {
                    return Err(Error::InvalidOption { name: "t_eval", value: t, requirement: "must lie within t_span" });
                }
                if dir * (t - prev) < 0.0 {
                    return Err(Error::InvalidOption {
                        name: "t_eval",
                        value: t,
                        requirement: "must be ordered in the direction of integration",
                    });
                }
                prev = t;
            }
        }
        for ev in &events {
            ev.validate()?;
        }
        let mut never = |_: &E| false;
        let mut recoverable = recoverable;

        let mut out_t = Vec::new();
        let mut out_y = Vec::new();
        let mut next_eval = 0usize;
        match &t_eval {
            None => {
                out_t.push(t0);
                out_y.push(y0);
            }
            Some(te) => {
                while next_eval < te.len() && te[next_eval] == t0 {
                    out_t.push(t0);
                    out_y.push(y0);
                    next_eval += 1;
                }
            }
        }

        // Allocated once: event values at the last step end and the
        // crossings found within one step.
        let mut g_old: Vec<f64> = events.iter_mut().map(|e| e.eval(t0, &y0)).collect();
        let mut found: Vec<(f64, usize, i8)> = Vec::with_capacity(events.len());
        let mut hits: Vec<EventHit<N>> = Vec::new();

        let mut t_final = t0;
        let mut y_final = y0;
        let status = loop {
            if stepper.is_finished() {
                break Status::Completed;
            }
            let stepped = match recoverable.as_mut() {
                Some(r) => stepper.step_with(&mut rhs, r),
                None => stepper.step_with(&mut rhs, &mut never),
            };
            if let Err(e) = stepped {
                break Status::from_step_error(e);
            }
            let (t_new, y_new) = (stepper.t(), *stepper.y());
            t_final = t_new;
            y_final = y_new;

            found.clear();
            let tol_theta = {
                let tol = options.event_tol.max(4.0 * f64::EPSILON * t_new.abs().max(stepper.t_bound().abs()));
                tol / stepper.h_last().abs()
            };
            for (i, ev) in events.iter_mut().enumerate() {
                let g_new = ev.eval(t_new, &y_new);
                if side(g_old[i]) != side(g_new) {
                    let sign: i8 = if side(g_new) { 1 } else { -1 };
                    if ev.direction.admits(sign) {
                        let theta = locate(|th| ev.eval_in_step(&stepper, th), g_old[i], g_new, tol_theta);
                        found.push((theta, i, sign));
                    }
                }
                g_old[i] = g_new;
            }
            found.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let mut stop: Option<(usize, f64)> = None;
            for &(theta, i, sign) in &found {
                let (t, y) = (stepper.t_theta(theta), stepper.dense_theta(theta));
                hits.push(EventHit { index: i, t, y, sign });
                if events[i].terminal {
                    stop = Some((i, theta));
                    t_final = t;
                    y_final = y;
                    break;
                }
            }

            match &t_eval {
                None => {
                    // A terminal event at the start of the step is already
                    // the last output point.
                    if out_t.last() != Some(&t_final) {
                        out_t.push(t_final);
                        out_y.push(y_final);
                    }
                }
                Some(te) => {
                    while next_eval < te.len() && dir * (t_final - te[next_eval]) >= 0.0 {
                        let t = te[next_eval];
                        let y = if t == t_final {
                            y_final
                        } else {
                            stepper.dense_theta(((t - stepper.t_theta(0.0)) / stepper.h_last()).clamp(0.0, 1.0))
                        };
                        out_t.push(t);
                        out_y.push(y);
                        next_eval += 1;
                    }
                }
            }
            if let Some((index, _)) = stop {
                break Status::TerminalEvent { index, t: t_final };
            }
        };
        let stats = stepper.stats();
        Ok(Solution {
            t: out_t,
            y: out_y,
            events: hits,
            status,
            t_final,
            y_final,
            nfev: stats.nfev,
            n_accepted: stats.n_accepted,
            n_rejected: stats.n_rejected,
            switched_at: stepper.switched_at(),
        })
    }
}

/// Solves y' = rhs(t, y), y(t0) = y0 over `t_span` with `options`, output at
/// every accepted step, no events (the short form of [`Ivp`]).
///
/// # Example
/// ```
/// use hydroarm::integrate::{solve_ivp, Options, Status};
/// use hydroarm::nalgebra::Vector1;
/// // y' = −2y: y(1) = e^(−2).
/// let sol = solve_ivp(|_t, y: &Vector1<f64>| Ok::<_, ()>(-2.0 * y), (0.0, 1.0), Vector1::new(1.0), &Options::with_tolerances(1e-10, 1e-12)).unwrap();
/// assert_eq!(sol.status, Status::Completed);
/// assert!((sol.y_final[0] - (-2f64).exp()).abs() < 1e-10);
/// ```
pub fn solve_ivp<F, E, const N: usize>(rhs: F, t_span: (f64, f64), y0: SVector<f64, N>, options: &Options<N>) -> Result<Solution<N, E>>
where
    F: FnMut(f64, &SVector<f64, N>) -> core::result::Result<SVector<f64, N>, E>,
{
    Ivp::new(rhs, t_span, y0).options(*options).solve()
}
