//! Options of the integrator, with scipy's `solve_ivp` defaults.

use crate::error::{Error, Result};
use nalgebra::SVector;

/// Absolute tolerance: one value for every component, or one per component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Atol<const N: usize> {
    /// The same absolute tolerance for every component.
    Scalar(f64),
    /// One absolute tolerance per component (units of that component).
    PerComponent(SVector<f64, N>),
}

impl<const N: usize> Atol<N> {
    /// The tolerance as a vector.
    pub fn to_vector(&self) -> SVector<f64, N> {
        match *self {
            Atol::Scalar(a) => SVector::repeat(a),
            Atol::PerComponent(v) => v,
        }
    }
}

/// Options of the Dormand–Prince 5(4) integrator.
///
/// The error test of a step (HNW I, §II.4, eq. (4.11)) is
/// ‖err‖ = sqrt(Σ_i (err_i / sc_i)² / N) < 1 with
/// sc_i = atol_i + max(|y_i|, |y_new,i|)·rtol; the next step size is
/// h·min(max_factor, max(min_factor, safety·‖err‖^(−1/5))) (never larger
/// than h right after a rejection). The defaults are scipy's `solve_ivp`
/// defaults (rtol = 1e-3, atol = 1e-6, safety 0.9, factors 0.2–10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options<const N: usize> {
    /// Relative tolerance, in [0, 1]. Default 1e-3.
    pub rtol: f64,
    /// Absolute tolerance, ≥ 0 (> 0 for a component where rtol = 0).
    /// Default 1e-6 for every component.
    pub atol: Atol<N>,
    /// First step size (> 0), or `None` to choose it automatically by
    /// Hairer's algorithm (HNW I, §II.4, "Starting step size"; scipy's
    /// `select_initial_step`). Default `None`.
    pub first_step: Option<f64>,
    /// Largest step size allowed (> 0, may be infinite). Default ∞.
    pub max_step: f64,
    /// Smallest step size allowed (≥ 0): an adaptive step that would have to
    /// be smaller ends the solve with a step-underflow status (a last step
    /// to the bound may be shorter). The step is never allowed below 10 ulp
    /// of t either (scipy's and Hairer's floor); near t = 0 that floor is
    /// negligible, so a tolerance that cannot be met there shows up as
    /// `max_steps` running out unless `min_step` is set. Default 0.
    pub min_step: f64,
    /// Largest number of accepted steps per run (≥ 1). Default 100 000
    /// (as Hairer's DOPRI5).
    pub max_steps: usize,
    /// Safety factor of the step-size controller, in (0, 1). Default 0.9.
    pub safety: f64,
    /// Smallest factor by which one step may shrink the step size, in
    /// (0, 1). Default 0.2.
    pub min_factor: f64,
    /// Largest factor by which one step may grow the step size, > 1.
    /// Default 10.
    pub max_factor: f64,
    /// `Some(h)`: fixed-step mode, every step exactly h (> 0) except a last
    /// shorter one to the end; no error control, no rejections. For
    /// convergence studies. Default `None`.
    pub fixed_step: Option<f64>,
    /// Events are located to this absolute tolerance in t (> 0, s). The
    /// tolerance is never below 4 ulp of t. Default 1e-12.
    pub event_tol: f64,
    /// `Some(n)`: only the first n components (1 ≤ n ≤ N) are the state;
    /// the others are padding of a fixed-capacity vector (an arm with fewer
    /// coordinates than the capacity), must stay zero and are left out of
    /// the error norm, which then divides by n. Default `None`: all N.
    pub state_len: Option<usize>,
    /// The method: Dormand–Prince 5(4) (explicit, the default) or RODAS
    /// 4(3) (L-stable Rosenbrock, for stiff problems).
    pub method: Method,
    /// RK45: Hairer's stiffness test (HNW II, §IV.2; DOPRI5's NSTIFF).
    /// Every this many accepted steps, and then at every step while it
    /// keeps finding stiffness, it estimates h·λ of the dominant mode from
    /// the last two stages, both at t + h: h‖k₇ − k₆‖ / ‖y_{n+1} − y₆‖
    /// (y₆ the sixth stage's argument). Fifteen estimates in a row above
    /// 3.25 (the edge of the method's stability region on the negative
    /// real axis is at 3.3) mean the step size is held by stability, not
    /// accuracy: with [`Method::Rk45`] the solve ends with
    /// [`super::Status::Stiff`], with [`Method::Auto`] it goes on with
    /// RODAS. `None`: never tested. Default `Some(1000)` (Hairer's), so a
    /// short run is never tested; ≥ 1.
    pub stiffness_test: Option<usize>,
    /// RODAS only: the components from this one on do not enter the
    /// right-hand side (quadratures: energy integrals), so their Jacobian
    /// columns are zero and are not differenced. Default `None`: all of
    /// `state_len`.
    pub jacobian_len: Option<usize>,
}

/// The integration method of an [`Options`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Method {
    /// Dormand–Prince 5(4), explicit (scipy's RK45).
    #[default]
    Rk45,
    /// RODAS 4(3), an L-stable, stiffly accurate Rosenbrock method with a
    /// finite-difference Jacobian (cf. scipy's Radau for stiff problems).
    Rodas4,
    /// Dormand–Prince 5(4) until its stiffness test
    /// ([`Options::stiffness_test`]) finds the problem stiff, then RODAS
    /// 4(3) from that point to the end (as LSODA switches, in one
    /// direction only). Where the test never fires the steps are RK45's.
    Auto,
}

impl<const N: usize> Default for Options<N> {
    fn default() -> Self {
        Options {
            rtol: 1e-3,
            atol: Atol::Scalar(1e-6),
            first_step: None,
            max_step: f64::INFINITY,
            min_step: 0.0,
            max_steps: 100_000,
            safety: 0.9,
            min_factor: 0.2,
            max_factor: 10.0,
            fixed_step: None,
            event_tol: 1e-12,
            state_len: None,
            method: Method::Rk45,
            stiffness_test: Some(1000),
            jacobian_len: None,
        }
    }
}

impl<const N: usize> Options<N> {
    /// Default options with the given tolerances (rtol, scalar atol).
    pub fn with_tolerances(rtol: f64, atol: f64) -> Self {
        Options { rtol, atol: Atol::Scalar(atol), ..Self::default() }
    }

    /// The number of components in the error norm.
    #[inline]
    pub(crate) fn norm_len(&self) -> usize {
        self.state_len.unwrap_or(N)
    }

    /// Default options in fixed-step mode with step `h`.
    pub fn fixed(h: f64) -> Self {
        Options { fixed_step: Some(h), ..Self::default() }
    }

    /// Checks every option; the error names the first bad one and its value.
    // Negated comparisons are deliberate: they reject NaN too.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    pub fn validate(&self) -> Result<()> {
        let bad = |name: &'static str, value: f64, requirement: &'static str| Err(Error::InvalidOption { name, value, requirement });
        if !(self.rtol >= 0.0 && self.rtol <= 1.0) {
            return bad("rtol", self.rtol, "must be in [0, 1]");
        }
        let atol = self.atol.to_vector();
        for &a in atol.iter() {
            if !(a >= 0.0 && a.is_finite()) {
                return bad("atol", a, "must be finite and >= 0");
            }
            if a == 0.0 && self.rtol == 0.0 {
                return bad("atol", a, "must be > 0 where rtol = 0 (the error scale would be 0)");
            }
        }
        if let Some(h) = self.first_step
            && !(h > 0.0 && h.is_finite())
        {
            return bad("first_step", h, "must be finite and > 0");
        }
        if !(self.max_step > 0.0) {
            return bad("max_step", self.max_step, "must be > 0 (infinity allowed)");
        }
        if !(self.min_step >= 0.0 && self.min_step.is_finite()) {
            return bad("min_step", self.min_step, "must be finite and >= 0");
        }
        if self.min_step > self.max_step {
            return bad("min_step", self.min_step, "must not exceed max_step");
        }
        if self.max_steps == 0 {
            return bad("max_steps", 0.0, "must be >= 1");
        }
        if !(self.safety > 0.0 && self.safety < 1.0) {
            return bad("safety", self.safety, "must be in (0, 1)");
        }
        if !(self.min_factor > 0.0 && self.min_factor < 1.0) {
            return bad("min_factor", self.min_factor, "must be in (0, 1)");
        }
        if !(self.max_factor > 1.0 && self.max_factor.is_finite()) {
            return bad("max_factor", self.max_factor, "must be finite and > 1");
        }
        if let Some(h) = self.fixed_step
            && !(h > 0.0 && h.is_finite())
        {
            return bad("fixed_step", h, "must be finite and > 0");
        }
        if !(self.event_tol > 0.0 && self.event_tol.is_finite()) {
            return bad("event_tol", self.event_tol, "must be finite and > 0");
        }
        if self.stiffness_test == Some(0) {
            return bad("stiffness_test", 0.0, "must be >= 1 (None: never test)");
        }
        if let Some(n) = self.state_len
            && !(1..=N).contains(&n)
        {
            return bad("state_len", n as f64, "must be in [1, N], the state vector's capacity");
        }
        Ok(())
    }
}
