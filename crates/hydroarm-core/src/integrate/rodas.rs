//! An L-stable, stiffly accurate Rosenbrock method of order 4(3) — RODAS
//! (HNW II, §IV.7, Table 7.2; the coefficients of Hairer & Wanner's code
//! `rodas`) — for stiff problems: one step at a time, with a cubic Hermite
//! dense output. The Jacobian ∂f/∂y and the time derivative ∂f/∂t are
//! formed by forward differences at the start of each step.
//!
//! Per step, with W = I/(γh) − J:
//!
//! ```text
//! W k_i = f(t0 + c_i h, y0 + Σ_j a_ij k_j) + h d_i ∂f/∂t + (Σ_j c_ij k_j)/h,
//! ```
//!
//! six stages; the fifth stage's point plus k5 is the embedded third-order
//! solution, plus k6 the fourth-order one, and k6 is the error estimate.
//! Step-size control by the [controller](super::controller) shared with
//! [`super::Dopri5`], with the exponent −1/4; the starting step is Hairer's
//! first guess 0.01‖y0‖/‖f0‖.
//!
//! Reference: E. Hairer, G. Wanner, *Solving Ordinary Differential
//! Equations II: Stiff and Differential-Algebraic Problems*, 2nd ed.,
//! Springer 1996, §IV.7.

#[cfg(not(feature = "std"))]
use crate::prelude::Float;
use super::controller::{Attempt, Controller, ErrorNorm};
use super::lu::Lu;
use super::options::Options;
use super::step::{evaluate, EvalFail, StepError, StepInfo, Stats, Stepper, Trajectory};
use crate::error::{check_finite, Result};
use nalgebra::{SMatrix, SVector};

/// Order of the embedded error estimator (3): the step-size exponent is
/// −1/4.
const ERROR_ESTIMATOR_ORDER: f64 = 3.0;

const GAMMA: f64 = 0.25;
const C: [f64; 6] = [0.0, 0.386, 0.21, 0.63, 1.0, 1.0];
const D: [f64; 4] = [0.25, -0.1043, 0.1035, -0.3620000000000023e-01];
const A: [[f64; 4]; 5] = [
    [0.0, 0.0, 0.0, 0.0],
    [0.1544e1, 0.0, 0.0, 0.0],
    [0.9466785280815826, 0.2557011698983284, 0.0, 0.0],
    [0.3314825187068521e1, 0.2896124015972201e1, 0.9986419139977817, 0.0],
    [0.1221224509226641e1, 0.6019134481288629e1, 0.1253708332932087e2, -0.6878860361058950],
];
const CC: [[f64; 5]; 6] = [
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [-0.56688e1, 0.0, 0.0, 0.0, 0.0],
    [-0.2430093356833875e1, -0.2063599157091915, 0.0, 0.0, 0.0],
    [-0.1073529058151375, -0.9594562251023355e1, -0.2047028614809616e2, 0.0, 0.0],
    [0.7496443313967647e1, -0.1024680431464352e2, -0.3399990352819905e2, 0.1170890893206160e2, 0.0],
    [0.8083246795921522e1, -0.7981132988064893e1, -0.3152159432874371e2, 0.1631930543123136e2, -0.6058818238834054e1],
];

/// The RODAS stepper (module docs). Same use as [`super::Dopri5`].
pub struct Rodas4<const N: usize> {
    /// Error norm, step size, step budget, counts.
    ctl: Controller<N>,
    /// Columns of the Jacobian that are differenced (`Options::jacobian_len`).
    jac_len: usize,

    /// (t, y), the bound, the last accepted step.
    tr: Trajectory<N>,
    /// f(t, y), valid when `f_valid`.
    f: SVector<f64, N>,
    f_valid: bool,
    /// f at the start of the last accepted step (the dense output's slope).
    f_old: SVector<f64, N>,
    /// Right-hand-side evaluations.
    nfev: usize,
}

/// Why a trial could not be completed.
enum Fail<E> {
    /// An evaluation of the right-hand side failed.
    Eval(EvalFail<E>),
    /// W is singular at this step size.
    Singular,
}

impl<E> From<EvalFail<E>> for Fail<E> {
    fn from(e: EvalFail<E>) -> Self {
        Fail::Eval(e)
    }
}

impl<E> Fail<E> {
    /// As a step error (a singular W reads as an underflow of the step).
    fn into_step_error(self, t0: f64) -> StepError<E> {
        match self {
            Fail::Eval(e) => e.into_step_error(),
            Fail::Singular => StepError::StepUnderflow { t: t0, h: 0.0, min_step: 0.0 },
        }
    }
}

impl<const N: usize> Rodas4<N> {
    /// A stepper at (t0, y0) integrating towards `t_bound`. Uses rtol,
    /// atol, first_step, max_step, min_step, max_steps, safety, the factor
    /// bounds, state_len and jacobian_len of `options` (not fixed_step).
    pub fn new(t0: f64, y0: SVector<f64, N>, t_bound: f64, options: &Options<N>) -> Result<Self> {
        let ctl = Controller::new(options, ERROR_ESTIMATOR_ORDER)?;
        check_finite("t0", &[t0])?;
        check_finite("t_bound", &[t_bound])?;
        check_finite("y0", y0.as_slice())?;
        let z = SVector::<f64, N>::zeros();
        let norm_len = options.norm_len();
        Ok(Rodas4 {
            ctl,
            jac_len: options.jacobian_len.unwrap_or(norm_len).min(norm_len),
            tr: Trajectory::new(t0, y0, t_bound),
            f: z,
            f_valid: false,
            f_old: z,
            nfev: 0,
        })
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.tr.t
    }
    /// Current state.
    pub fn y(&self) -> &SVector<f64, N> {
        &self.tr.y
    }
    /// The bound.
    pub fn t_bound(&self) -> f64 {
        self.tr.t_bound
    }
    /// Whether the bound is reached.
    pub fn is_finished(&self) -> bool {
        self.tr.t == self.tr.t_bound
    }
    /// Counts so far.
    pub fn stats(&self) -> Stats {
        let (n_accepted, n_rejected) = self.ctl.counts();
        Stats { nfev: self.nfev, n_accepted, n_rejected }
    }

    /// The state at a time within the last step, or `None` before any step
    /// or outside it.
    pub fn dense(&self, t: f64) -> Option<SVector<f64, N>> {
        if self.ctl.counts().0 == 0 {
            return None;
        }
        let theta = (t - self.tr.t_old) / self.tr.h_last;
        (0.0..=1.0).contains(&theta).then(|| Stepper::dense_theta(self, theta))
    }

    /// ∂f/∂y (the first `jac_len` columns) and ∂f/∂t at (t, y) by forward
    /// differences, steps √ε·max(|y_j|, atol_j/rtol, 1e-5); a column whose
    /// forward point is outside the domain of f (a recoverable error) is
    /// differenced backwards.
    fn jacobian<F, Er, R>(&mut self, rhs: &mut F, recoverable: &mut R, h: f64) -> core::result::Result<(SMatrix<f64, N, N>, SVector<f64, N>), Fail<Er>>
    where
        F: FnMut(f64, &SVector<f64, N>) -> core::result::Result<SVector<f64, N>, Er>,
        R: FnMut(&Er) -> bool,
    {
        let sq = f64::EPSILON.sqrt();
        let mut j = SMatrix::<f64, N, N>::zeros();
        let (t, y, f) = (self.tr.t, self.tr.y, self.f);
        let (rtol, atol) = (self.ctl.norm.rtol, self.ctl.norm.atol);
        for c in 0..self.jac_len {
            let typical = if rtol > 0.0 { atol[c] / rtol } else { atol[c] };
            let step = sq * y[c].abs().max(typical).max(1e-5);
            let mut col = None;
            for d in [step, -step] {
                let mut yp = y;
                yp[c] += d;
                let d = yp[c] - y[c];
                match evaluate(rhs, t, &yp, &mut self.nfev) {
                    Ok(fp) => {
                        col = Some((fp - f) / d);
                        break;
                    }
                    Err(EvalFail::Rhs { error, .. }) if recoverable(&error) => continue,
                    Err(e) => return Err(e.into()),
                }
            }
            let Some(col) = col else { return Err(Fail::Singular) };
            j.set_column(c, &col);
        }
        let dt = sq * t.abs().max(h.abs()).max(1e-5);
        let tp = t + self.tr.direction * dt;
        let ft = (evaluate(rhs, tp, &y, &mut self.nfev)? - f) / (tp - t);
        Ok((j, ft))
    }

    /// Takes one accepted step (see [`super::Dopri5::step_with`] for the
    /// meaning of `recoverable`).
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
        let (t0, y0, f0) = (self.tr.t, self.tr.y, self.f);
        let interval = (self.tr.t_bound - t0).abs();
        let start = self.ctl.start(t0, |ctl| Ok::<_, StepError<Er>>(ctl.norm.first_guess(&y0, &f0, interval).0.min(ctl.max_step)))?;
        // The Jacobian at (t, y) serves every attempt of this step.
        let (jac, ft) = self.jacobian(rhs, recoverable, start.0 * self.tr.direction).map_err(|e| e.into_step_error(t0))?;
        let (norm, nfev) = (self.ctl.norm, &mut self.nfev);
        let (mut y_new, mut f_new) = (y0, f0);
        let (t_new, h, rejected) = self.ctl.attempts(t0, self.tr.t_bound, self.tr.direction, start, |h, t_new| {
            let err = match trial(rhs, nfev, &norm, t0, &y0, &f0, h, &jac, &ft) {
                Ok((yn, err)) => {
                    y_new = yn;
                    err
                }
                Err(Fail::Eval(EvalFail::Rhs { t, error })) => {
                    return if recoverable(&error) { Attempt::Halve(Some(StepError::Rhs { t, error })) } else { Attempt::Fail(StepError::Rhs { t, error }) };
                }
                Err(Fail::Eval(e)) => return Attempt::Halve(Some(e.into_step_error())),
                Err(Fail::Singular) => return Attempt::Halve(None),
            };
            if err.is_nan() || err >= 1.0 {
                return Attempt::Norm(err);
            }
            // f at the new point: the next step's first stage and the
            // dense output's end slope.
            match evaluate(rhs, t_new, &y_new, nfev) {
                Ok(f) => {
                    f_new = f;
                    Attempt::Norm(err)
                }
                Err(EvalFail::Rhs { t, error }) => {
                    if recoverable(&error) { Attempt::Halve(Some(StepError::Rhs { t, error })) } else { Attempt::Fail(StepError::Rhs { t, error }) }
                }
                Err(e) => Attempt::Halve(Some(e.into_step_error())),
            }
        })?;
        self.tr.advance(t_new, h, y_new);
        self.f_old = f0;
        self.f = f_new;
        Ok(StepInfo { t_old: self.tr.t_old, t: self.tr.t, rejected })
    }
}

/// One RODAS step of signed size h from (t0, y0) with f0 = f(t0, y0), the
/// Jacobian and ∂f/∂t there: (y_new, error norm).
#[allow(clippy::too_many_arguments)]
fn trial<F, Er, const N: usize>(
    rhs: &mut F,
    nfev: &mut usize,
    norm: &ErrorNorm<N>,
    t0: f64,
    y0: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    h: f64,
    jac: &SMatrix<f64, N, N>,
    ft: &SVector<f64, N>,
) -> core::result::Result<(SVector<f64, N>, f64), Fail<Er>>
where
    F: FnMut(f64, &SVector<f64, N>) -> core::result::Result<SVector<f64, N>, Er>,
{
    let mut w = -*jac;
    let g = 1.0 / (GAMMA * h);
    for i in 0..N {
        w[(i, i)] += g;
    }
    let lu = Lu::new(w, norm.len).ok_or(Fail::Singular)?;
    let mut k = [SVector::<f64, N>::zeros(); 6];
    for s in 0..6 {
        let ys = if s == 0 {
            *y0
        } else if s <= 4 {
            let mut ys = *y0;
            for (jj, &a) in A[s].iter().enumerate().take(s) {
                ys.axpy(a, &k[jj], 1.0);
            }
            ys
        } else {
            // The embedded (order 3) solution: the fifth stage's point + k5.
            let mut ys = *y0;
            for (jj, &a) in A[4].iter().enumerate() {
                ys.axpy(a, &k[jj], 1.0);
            }
            ys + k[4]
        };
        if let Some(index) = ys.iter().position(|x| !x.is_finite()) {
            return Err(EvalFail::NonFinite { t: t0 + C[s] * h, index }.into());
        }
        let fs = if s == 0 { *f0 } else { evaluate(rhs, t0 + C[s] * h, &ys, nfev)? };
        let mut b = fs;
        if s < 4 {
            b.axpy(h * D[s], ft, 1.0);
        }
        for (jj, &c) in CC[s].iter().enumerate().take(s) {
            b.axpy(c / h, &k[jj], 1.0);
        }
        k[s] = lu.solve(&b);
    }
    let mut y_new = *y0;
    for (jj, &a) in A[4].iter().enumerate() {
        y_new.axpy(a, &k[jj], 1.0);
    }
    y_new += k[4] + k[5];
    Ok((y_new, norm.rms(&k[5], &norm.step_scale(y0, &y_new))))
}

impl<const N: usize> Stepper<N> for Rodas4<N> {
    fn trajectory(&self) -> &Trajectory<N> {
        &self.tr
    }
    fn stats(&self) -> Stats {
        Rodas4::stats(self)
    }

    /// Cubic Hermite interpolation over the last step at θ ∈ [0, 1].
    fn dense_theta(&self, theta: f64) -> SVector<f64, N> {
        if theta == 0.0 {
            return self.tr.y_old;
        }
        if theta == 1.0 {
            return self.tr.y;
        }
        let mut out = self.tr.y_old;
        for i in 0..N {
            out[i] += self.dense_increment(i, theta);
        }
        out
    }

    /// y_i(θ) − y_old,i of the dense output.
    fn dense_increment(&self, i: usize, theta: f64) -> f64 {
        let (t2, t3) = (theta * theta, theta * theta * theta);
        let h10 = t3 - 2.0 * t2 + theta;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        let h = self.tr.h_last;
        h10 * h * self.f_old[i] + h01 * (self.tr.y[i] - self.tr.y_old[i]) + h11 * h * self.f[i]
    }

    fn step_with<F, Er, R>(&mut self, rhs: &mut F, recoverable: &mut R) -> core::result::Result<StepInfo, StepError<Er>>
    where
        F: FnMut(f64, &SVector<f64, N>) -> core::result::Result<SVector<f64, N>, Er>,
        R: FnMut(&Er) -> bool,
    {
        Rodas4::step_with(self, rhs, recoverable)
    }
}
