//! Integrators for y' = f(t, y), y ∈ ℝᴺ, with fixed-size storage
//! (`nalgebra::SVector<f64, N>`), shaped like scipy's `solve_ivp`: the
//! explicit Dormand–Prince 5(4) pair (scipy's `RK45`, the default) and the
//! L-stable Rosenbrock method RODAS 4(3) for stiff problems, one step-size
//! controller for both, events located on the dense output, and a whole
//! solve with output and a status.
//!
//! The files, each using only those above it:
//!
//! - `options`: [`Options`] (tolerances, step bounds, step budget, the
//!   method) with scipy's defaults, and their checks;
//! - `step`: what a step returns ([`StepInfo`], [`StepError`], [`Stats`])
//!   and what the driver needs of a stepper;
//! - `controller`: the step-size controller both steppers share (HNW I,
//!   §II.4: RMS error norm with scale atol_i + max(|y_i|, |y_new,i|)·rtol,
//!   safety factor, bounded step-size factors, minimum and maximum step,
//!   the step budget);
//! - `tableau`, `dopri5`: [`Dopri5`], the Dormand–Prince coefficients and
//!   stepper (FSAL, the fourth-order dense output of §II.6, Hairer's
//!   starting step, a fixed-step mode; it allocates nothing);
//! - `lu`, `rodas`: [`Rodas4`], the Rosenbrock stepper with a
//!   finite-difference Jacobian and its LU factorisation;
//! - `events`: [`Event`]s and their location on a step's dense output;
//! - `auto`: the `auto` method, RK45 switching to RODAS where its
//!   stiffness test (Hairer's, in `dopri5`) finds the problem stiff;
//! - `solve`: [`Ivp`] / [`solve_ivp`], a whole solve with output at every
//!   step or at requested times, events, a [`Status`] and statistics.
//!
//! The right-hand side is fallible, `FnMut(f64, &SVector<f64, N>) ->
//! Result<SVector<f64, N>, E>` for any error type E, which comes back
//! unchanged in [`Status::RhsFailed`]. Nothing here panics on a bad
//! right-hand side: an error, a NaN, a tolerance that cannot be met or a
//! step budget used up each end the solve with its own status and the
//! solution so far.
//!
//! References: J. R. Dormand, P. J. Prince, "A family of embedded
//! Runge–Kutta formulae", J. Comput. Appl. Math. 6 (1980) 19–26;
//! E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential
//! Equations I: Nonstiff Problems*, 2nd ed., Springer 1993, §II.4 (step-size
//! control, starting step), §II.5 (the DOPRI5 pair), §II.6 (dense output);
//! E. Hairer, G. Wanner, *Solving Ordinary Differential Equations II: Stiff
//! and Differential-Algebraic Problems*, 2nd ed., Springer 1996, §IV.7
//! (RODAS).

mod auto;
mod controller;
mod dopri5;
mod events;
mod lu;
mod options;
mod rodas;
mod solve;
mod step;
mod tableau;

pub use dopri5::Dopri5;
pub use events::{Direction, Event, EventHit};
pub use options::{Atol, Method, Options};
pub use rodas::Rodas4;
pub use solve::{solve_ivp, Ivp, Solution, Status};
pub use step::{StepError, StepInfo, Stats};
pub(crate) use step::STIFF_ADVICE;
