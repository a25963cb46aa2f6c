//! The Dormand–Prince 5(4) stepper: one step at a time, with its dense output.

#[cfg(not(feature = "std"))]
use crate::prelude::Float;
use super::controller::{Attempt, Controller, ErrorNorm};
use super::options::Options;
use super::step::{evaluate, first_non_finite, EvalFail, StepError, StepInfo, Stats, Stepper, Trajectory};
use super::tableau::{A, B, C, E, ERROR_ESTIMATOR_ORDER, P};
use crate::error::{check_finite, Error, Result};
use nalgebra::SVector;

/// Explicit Runge–Kutta pair of Dormand & Prince (1980), "DOPRI5" of
/// Hairer–Nørsett–Wanner I (§II.5, Table 5.2), with local extrapolation
/// (the step advances with the fifth-order solution), FSAL (the last stage
/// of a step is the first of the next: six evaluations per step), the
/// step-size controller of HNW I §II.4 and the quartic dense output of
/// §II.6. It follows scipy's `RK45` step for step.
///
/// The state lives on the stack (`SVector<f64, N>`); a step allocates
/// nothing. The right-hand side is passed to every call of
/// [`Dopri5::step`]; it must be the same function throughout a run: after
/// changing it (a new control input, say), call [`Dopri5::restart`], which
/// re-evaluates the derivative at the current point.
///
/// # Example
/// ```
/// use hydroarm::integrate::{Dopri5, Options};
/// use hydroarm::nalgebra::Vector2;
/// // y'' = −y, y(0) = 1, y'(0) = 0: y = cos t.
/// let mut rhs = |_t: f64, y: &Vector2<f64>| Ok::<_, ()>(Vector2::new(y[1], -y[0]));
/// let opts = Options::with_tolerances(1e-10, 1e-12);
/// let mut st = Dopri5::new(0.0, Vector2::new(1.0, 0.0), 2.0, &opts).unwrap();
/// while !st.is_finished() {
///     st.step(&mut rhs).unwrap();
/// }
/// assert!((st.y()[0] - 2f64.cos()).abs() < 1e-9);
/// ```
#[derive(Debug, Clone)]
pub struct Dopri5<const N: usize> {
    /// Error norm, step size, step budget, counts.
    ctl: Controller<N>,
    fixed_step: Option<f64>,

    /// (t, y), the bound, the last accepted step.
    tr: Trajectory<N>,
    /// f(t, y), valid when `f_valid`.
    f: SVector<f64, N>,
    f_valid: bool,
    /// The stages of the last accepted step, for dense output.
    k: [SVector<f64, N>; 7],
    has_step: bool,
    /// Stages of the trial step (swapped into `k` on acceptance).
    kt: [SVector<f64, N>; 7],

    /// Fixed-step mode: steps end at fixed_t0 + n·h.
    fixed_t0: f64,
    fixed_n: u64,
    /// Right-hand-side evaluations.
    nfev: usize,
    /// The stiffness test (`Options::stiffness_test`).
    stiffness: Stiffness,
}

/// The state of Hairer's stiffness test (DOPRI5's NACCPT, IASTI, NONSTI).
#[derive(Debug, Clone, Copy)]
struct Stiffness {
    /// Test every this many accepted steps (None: never).
    every: Option<usize>,
    /// Adaptive steps accepted.
    accepted: usize,
    /// Estimates above the limit in a row, and below it in a row.
    hits: u32,
    misses: u32,
    /// The estimate that declared the problem stiff.
    declared: Option<f64>,
}

/// The stiffness test's limit of h·λ: DOPRI5's stability region reaches
/// about 3.3 along the negative real axis (Hairer's 3.25).
const STIFF_H_LAMBDA: f64 = 3.25;
/// Estimates above the limit in a row that declare the problem stiff, and
/// below it in a row that clear the suspicion (Hairer's 15 and 6).
const STIFF_HITS: u32 = 15;
const STIFF_MISSES: u32 = 6;

impl Stiffness {
    fn new(every: Option<usize>) -> Self {
        Stiffness { every, accepted: 0, hits: 0, misses: 0, declared: None }
    }
}

impl<const N: usize> Dopri5<N> {
    /// A stepper at (t0, y0) that integrates towards `t_bound` (forward or
    /// backward in time). Validates the options and checks that t0, y0 and
    /// t_bound are finite; evaluates nothing (the first [`Dopri5::step`]
    /// evaluates f(t0, y0) and, unless `first_step` is given, chooses the
    /// first step size).
    pub fn new(t0: f64, y0: SVector<f64, N>, t_bound: f64, options: &Options<N>) -> Result<Self> {
        let ctl = Controller::new(options, ERROR_ESTIMATOR_ORDER)?;
        check_finite("t0", &[t0])?;
        check_finite("t_bound", &[t_bound])?;
        check_finite("y0", y0.as_slice())?;
        let z = SVector::<f64, N>::zeros();
        Ok(Dopri5 {
            ctl,
            fixed_step: options.fixed_step,
            tr: Trajectory::new(t0, y0, t_bound),
            f: z,
            f_valid: false,
            k: [z; 7],
            has_step: false,
            kt: [z; 7],
            fixed_t0: t0,
            fixed_n: 0,
            nfev: 0,
            stiffness: Stiffness::new(options.stiffness_test),
        })
    }

    /// Moves the stepper to (t, y) with a new bound, as after a change of
    /// the right-hand side: the derivative is re-evaluated on the next step,
    /// the dense output of the last step is dropped, the step-size proposal
    /// is kept (a warm start) and the `max_steps` count starts again.
    /// Statistics accumulate.
    pub fn restart(&mut self, t: f64, y: SVector<f64, N>, t_bound: f64) -> Result<()> {
        check_finite("t", &[t])?;
        check_finite("t_bound", &[t_bound])?;
        check_finite("y", y.as_slice())?;
        let direction = if t_bound >= t { 1.0 } else { -1.0 };
        self.ctl.restart(direction != self.tr.direction);
        self.tr.direction = direction;
        self.tr.t = t;
        self.tr.y = y;
        self.tr.t_bound = t_bound;
        self.f_valid = false;
        self.has_step = false;
        self.tr.t_old = t;
        self.tr.y_old = y;
        self.fixed_t0 = t;
        self.fixed_n = 0;
        self.stiffness = Stiffness::new(self.stiffness.every);
        Ok(())
    }

    /// Current time t (s): the end of the last accepted step.
    #[inline]
    pub fn t(&self) -> f64 {
        self.tr.t
    }

    /// Current state y(t).
    #[inline]
    pub fn y(&self) -> &SVector<f64, N> {
        &self.tr.y
    }

    /// f(t, y) at the current point, once evaluated (the FSAL stage).
    #[inline]
    pub fn derivative(&self) -> Option<&SVector<f64, N>> {
        self.f_valid.then_some(&self.f)
    }

    /// The bound the stepper integrates towards.
    #[inline]
    pub fn t_bound(&self) -> f64 {
        self.tr.t_bound
    }

    /// Whether t has reached the bound.
    #[inline]
    pub fn is_finished(&self) -> bool {
        self.tr.t == self.tr.t_bound
    }

    /// The step size |h| the controller proposes for the next step, once
    /// known.
    #[inline]
    pub fn step_size(&self) -> Option<f64> {
        self.ctl.proposal()
    }

    /// (t_old, t) of the last accepted step, if there is one since the
    /// start or the last restart.
    #[inline]
    pub fn last_step(&self) -> Option<(f64, f64)> {
        self.has_step.then_some((self.tr.t_old, self.tr.t))
    }

    /// Evaluations and step counts so far (accumulated over restarts).
    #[inline]
    pub fn stats(&self) -> Stats {
        let (n_accepted, n_rejected) = self.ctl.counts();
        Stats { nfev: self.nfev, n_accepted, n_rejected }
    }

    /// The dense output of the last accepted step at `t`: the DOPRI5
    /// continuous extension (HNW I, §II.6), a quartic in
    /// θ = (t − t_old)/h, fourth-order accurate over the step and equal to
    /// the step's endpoints. `None` if there is no step yet or t lies
    /// outside [t_old, t] (by more than 1e-12 of the step).
    pub fn dense(&self, t: f64) -> Option<SVector<f64, N>> {
        if !self.has_step {
            return None;
        }
        let theta = if t == self.tr.t { 1.0 } else { (t - self.tr.t_old) / self.tr.h_last };
        if !(-1e-12..=1.0 + 1e-12).contains(&theta) {
            return None;
        }
        Some(Stepper::dense_theta(self, theta))
    }

    /// Takes one step; any right-hand-side error ends it
    /// ([`StepError::Rhs`]). See [`Dopri5::step_with`].
    pub fn step<F, Er>(&mut self, rhs: &mut F) -> core::result::Result<StepInfo, StepError<Er>>
    where
        F: FnMut(f64, &SVector<f64, N>) -> core::result::Result<SVector<f64, N>, Er>,
    {
        self.step_with(rhs, &mut |_: &Er| false)
    }

    /// Takes one accepted step (retrying with smaller steps as the error
    /// test demands). `recoverable(e)` says whether a right-hand-side error
    /// at a trial stage means only "this trial point is outside the domain of
    /// f" (e.g. past a mechanism's dead point): the step is then halved and
    /// retried, as it is after a non-finite trial derivative. An error at the
    /// accepted point itself always ends the step.
    ///
    /// On success the state is at the step's end and [`Dopri5::dense`]
    /// covers the step. On failure the state is unchanged.
    pub fn step_with<F, Er, R>(&mut self, rhs: &mut F, recoverable: &mut R) -> core::result::Result<StepInfo, StepError<Er>>
    where
        F: FnMut(f64, &SVector<f64, N>) -> core::result::Result<SVector<f64, N>, Er>,
        R: FnMut(&Er) -> bool,
    {
        self.ctl.check_budget(self.tr.t, self.tr.t_bound)?;
        if !self.f_valid {
            self.f = evaluate(rhs, self.tr.t, &self.tr.y, &mut self.nfev).map_err(EvalFail::into_step_error)?;
            self.f_valid = true;
        }
        if let Some(h) = self.fixed_step {
            return self.fixed(rhs, h);
        }
        if let Some(h_lambda) = self.stiffness.declared {
            return Err(StepError::Stiff { t: self.tr.t, h_lambda });
        }
        let (t, y, f, t_bound, direction) = (self.tr.t, self.tr.y, self.f, self.tr.t_bound, self.tr.direction);
        let nfev = &mut self.nfev;
        let start = self.ctl.start(t, |ctl| initial_step(ctl, rhs, recoverable, t, &y, &f, t_bound, direction, nfev))?;

        // The adaptive step (HNW I, §II.4; scipy RungeKutta._step_impl).
        let norm = self.ctl.norm;
        let kt = &mut self.kt;
        let mut y_new = y;
        let (t_new, h, rejected) = self.ctl.attempts(t, t_bound, direction, start, |h, t_new| {
            match trial(rhs, kt, nfev, t, &y, &f, h, t_new, Some(&norm)) {
                Ok((yn, err)) => {
                    y_new = yn;
                    if err.is_nan() {
                        // Finite stages, non-finite solution: overflow.
                        let index = first_non_finite(&yn).unwrap_or(0);
                        Attempt::Halve(Some(StepError::NonFiniteDerivative { t: t_new, index }))
                    } else {
                        Attempt::Norm(err)
                    }
                }
                Err(EvalFail::Rhs { t, error }) => {
                    if recoverable(&error) {
                        Attempt::Halve(Some(StepError::Rhs { t, error }))
                    } else {
                        Attempt::Fail(StepError::Rhs { t, error })
                    }
                }
                Err(EvalFail::NonFinite { t, index }) => Attempt::Halve(Some(StepError::NonFiniteDerivative { t, index })),
            }
        })?;
        self.accept(t_new, h, y_new);
        self.test_stiffness();
        Ok(StepInfo { t_old: self.tr.t_old, t: self.tr.t, rejected })
    }

    /// Hairer's stiffness test after an accepted adaptive step
    /// (`Options::stiffness_test`; DOPRI5, HNW II §IV.2): h·λ ≈
    /// h‖k₇ − k₆‖/‖y_{n+1} − y₆‖, where k₆ = f(t + h, y₆) and
    /// k₇ = f(t + h, y_{n+1}) are the step's last two stages. A declared
    /// stiffness ends the next step with [`StepError::Stiff`].
    fn test_stiffness(&mut self) {
        let st = &mut self.stiffness;
        let Some(every) = st.every else { return };
        st.accepted += 1;
        if st.hits == 0 && st.accepted % every != 0 {
            return;
        }
        // y₆ exactly as the step formed it: y + h·(Σ_j a₆ⱼ k_j).
        let mut dy = SVector::<f64, N>::zeros();
        for (j, &a) in A[5].iter().enumerate().take(5) {
            dy.axpy(a, &self.k[j], 1.0);
        }
        let y6 = self.tr.y_old + dy * self.tr.h_last;
        let num = (self.k[6] - self.k[5]).norm_squared();
        let den = (self.tr.y - y6).norm_squared();
        if !(den > 0.0) {
            return;
        }
        let h_lambda = self.tr.h_last.abs() * (num / den).sqrt();
        if h_lambda > STIFF_H_LAMBDA {
            st.misses = 0;
            st.hits += 1;
            if st.hits >= STIFF_HITS {
                st.declared = Some(h_lambda);
            }
        } else {
            st.misses += 1;
            if st.misses >= STIFF_MISSES {
                st.hits = 0;
            }
        }
    }

    /// One step of the fixed-step mode: ends at fixed_t0 + n·h (no
    /// accumulated rounding), the last one at the bound.
    fn fixed<F, Er>(&mut self, rhs: &mut F, h_fixed: f64) -> core::result::Result<StepInfo, StepError<Er>>
    where
        F: FnMut(f64, &SVector<f64, N>) -> core::result::Result<SVector<f64, N>, Er>,
    {
        let n = self.fixed_n + 1;
        let mut t_new = self.fixed_t0 + self.tr.direction * (n as f64) * h_fixed;
        // A grid point within rounding of the bound is the bound.
        if self.tr.direction * (t_new - self.tr.t_bound) > -1e-9 * h_fixed {
            t_new = self.tr.t_bound;
        }
        let h = t_new - self.tr.t;
        let (y_new, _) = trial(rhs, &mut self.kt, &mut self.nfev, self.tr.t, &self.tr.y, &self.f, h, t_new, None).map_err(EvalFail::into_step_error)?;
        self.fixed_n = n;
        self.ctl.set_proposal(h_fixed);
        self.ctl.count_accepted();
        self.accept(t_new, h, y_new);
        Ok(StepInfo { t_old: self.tr.t_old, t: self.tr.t, rejected: 0 })
    }

    /// Moves to the end of the accepted trial step (its stages are in `kt`).
    fn accept(&mut self, t_new: f64, h: f64, y_new: SVector<f64, N>) {
        core::mem::swap(&mut self.k, &mut self.kt);
        self.tr.advance(t_new, h, y_new);
        self.f = self.k[6];
        self.has_step = true;
    }

    /// Changes the bound the stepper integrates towards (it must lie at or
    /// ahead of t in the direction of integration). Keeps the FSAL
    /// derivative and the dense output of the last step.
    pub fn set_t_bound(&mut self, t_bound: f64) -> Result<()> {
        if !t_bound.is_finite() || self.tr.direction * (t_bound - self.tr.t) < 0.0 {
            return Err(Error::InvalidOption { name: "t_bound", value: t_bound, requirement: "must be finite and not behind t" });
        }
        self.tr.t_bound = t_bound;
        Ok(())
    }
}

/// One Dormand–Prince step of signed size h from (t, y) with f = f(t, y),
/// stages into `kt`. Returns y_new and, with a `norm`, the error norm of
/// the step's local error estimate (HNW I, eq. (4.11)); evaluates
/// f(t_new, y_new) as the FSAL stage.
#[allow(clippy::too_many_arguments)]
fn trial<F, Er, const N: usize>(
    rhs: &mut F,
    kt: &mut [SVector<f64, N>; 7],
    nfev: &mut usize,
    t: f64,
    y: &SVector<f64, N>,
    f: &SVector<f64, N>,
    h: f64,
    t_new: f64,
    norm: Option<&ErrorNorm<N>>,
) -> core::result::Result<(SVector<f64, N>, f64), EvalFail<Er>>
where
    F: FnMut(f64, &SVector<f64, N>) -> core::result::Result<SVector<f64, N>, Er>,
{
    // Sums are formed as y + h·(Σ a_j k_j), the order scipy uses, so
    // that both take the same steps to rounding.
    kt[0] = *f;
    for s in 1..6 {
        let mut dy = SVector::<f64, N>::zeros();
        for (j, &a) in A[s].iter().enumerate().take(s) {
            dy.axpy(a, &kt[j], 1.0);
        }
        let ys = y + dy * h;
        // The stage at c = 1 sits exactly at t_new.
        let ts = if C[s] == 1.0 { t_new } else { t + C[s] * h };
        kt[s] = evaluate(rhs, ts, &ys, nfev)?;
    }
    let mut dy = SVector::<f64, N>::zeros();
    for (j, &b) in B.iter().enumerate() {
        dy.axpy(b, &kt[j], 1.0);
    }
    let y_new = y + dy * h;
    if let Some(index) = first_non_finite(&y_new) {
        return Err(EvalFail::NonFinite { t: t_new, index });
    }
    kt[6] = evaluate(rhs, t_new, &y_new, nfev)?;
    // The dense output y + h Σ b_i(θ) k_i must not overflow inside the
    // step either (ends finite, middle infinite, near f64::MAX):
    // |b_i(θ)| ≤ Σ_m |P[i][m]| on [0, 1] bounds every partial sum.
    let weight = P.map(|pi| h.abs() * (pi[0].abs() + pi[1].abs() + pi[2].abs() + pi[3].abs()));
    for c in 0..N {
        let mut bound = y[c].abs();
        for (ki, w) in kt.iter().zip(weight.iter()) {
            bound += w * ki[c].abs();
        }
        if !bound.is_finite() {
            return Err(EvalFail::NonFinite { t: t_new, index: c });
        }
    }
    let Some(norm) = norm else { return Ok((y_new, 0.0)) };
    let mut err = SVector::<f64, N>::zeros();
    for (j, &e) in E.iter().enumerate() {
        err.axpy(e, &kt[j], 1.0);
    }
    err *= h;
    Ok((y_new, norm.rms(&err, &norm.step_scale(y, &y_new))))
}

/// Hairer's starting step (HNW I, §II.4; scipy `select_initial_step`):
/// h0 = 0.01‖y0‖/‖f0‖, one explicit Euler step to estimate ‖y''‖, then
/// h1 = (0.01 / max(‖f0‖, ‖y''‖))^(1/5); the result is
/// min(100 h0, h1, |t_bound − t0|, max_step). Norms are RMS-weighted by
/// atol + |y0|·rtol. Where the Euler point cannot be evaluated
/// (recoverable error, non-finite derivative), h0 itself is used.
#[allow(clippy::too_many_arguments)]
fn initial_step<F, Er, R, const N: usize>(
    ctl: &Controller<N>,
    rhs: &mut F,
    recoverable: &mut R,
    t: f64,
    y: &SVector<f64, N>,
    f: &SVector<f64, N>,
    t_bound: f64,
    direction: f64,
    nfev: &mut usize,
) -> core::result::Result<f64, StepError<Er>>
where
    F: FnMut(f64, &SVector<f64, N>) -> core::result::Result<SVector<f64, N>, Er>,
    R: FnMut(&Er) -> bool,
{
    let interval = (t_bound - t).abs();
    let (h0, scale) = ctl.norm.first_guess(y, f, interval);
    let t1 = t + direction * h0;
    let y1 = y + f * (direction * h0);
    let f1 = match evaluate(rhs, t1, &y1, nfev) {
        Ok(f1) => f1,
        Err(EvalFail::Rhs { t, error }) => {
            if recoverable(&error) {
                return Ok(h0.min(ctl.max_step));
            }
            return Err(StepError::Rhs { t, error });
        }
        Err(EvalFail::NonFinite { .. }) => return Ok(h0.min(ctl.max_step)),
    };
    let d1 = ctl.norm.rms(f, &scale);
    let d2 = ctl.norm.rms(&(f1 - f), &scale) / h0;
    let h1 = if d1 <= 1e-15 && d2 <= 1e-15 {
        (1e-6f64).max(h0 * 1e-3)
    } else {
        (0.01 / d1.max(d2)).powf(1.0 / (ERROR_ESTIMATOR_ORDER + 1.0))
    };
    Ok((100.0 * h0).min(h1).min(interval).min(ctl.max_step))
}

impl<const N: usize> Stepper<N> for Dopri5<N> {
    fn trajectory(&self) -> &Trajectory<N> {
        &self.tr
    }
    fn stats(&self) -> Stats {
        Dopri5::stats(self)
    }

    fn dense_theta(&self, theta: f64) -> SVector<f64, N> {
        if theta == 0.0 {
            return self.tr.y_old;
        }
        if theta == 1.0 {
            return self.tr.y;
        }
        let mut y = self.tr.y_old;
        // b_i(θ) = Σ_m P[i][m] θ^(m+1) by Horner.
        for (ki, pi) in self.k.iter().zip(P.iter()) {
            let b = theta * (pi[0] + theta * (pi[1] + theta * (pi[2] + theta * pi[3])));
            if b != 0.0 {
                y.axpy(self.tr.h_last * b, ki, 1.0);
            }
        }
        y
    }

    fn dense_increment(&self, i: usize, theta: f64) -> f64 {
        let mut acc = 0.0;
        for (ki, pi) in self.k.iter().zip(P.iter()) {
            acc += theta * (pi[0] + theta * (pi[1] + theta * (pi[2] + theta * pi[3]))) * ki[i];
        }
        self.tr.h_last * acc
    }

    fn step_with<F, Er, R>(&mut self, rhs: &mut F, recoverable: &mut R) -> core::result::Result<StepInfo, StepError<Er>>
    where
        F: FnMut(f64, &SVector<f64, N>) -> core::result::Result<SVector<f64, N>, Er>,
        R: FnMut(&Er) -> bool,
    {
        Dopri5::step_with(self, rhs, recoverable)
    }
}
