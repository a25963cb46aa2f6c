//! Simulation of the arm: forward dynamics (MODEL.md §5, paper eq. (22))
//! integrated by the Dormand–Prince 5(4) integrator of [`crate::integrate`],
//! with the stroke and slew limits and the loops' dead points as events
//! (MODEL.md §3).
//!
//! The state is y = (q, q̇) = (θ1, d4, d7, θ̇1, ḋ4, ḋ7); the dependent
//! coordinates z are recomputed by the closed-form loop closure at every
//! evaluation, so the loops close to rounding along the whole run and
//! nothing drifts. A force law (t, q, q̇) → τq = (τ1 N·m, F4 N, F7 N) drives
//! it.
//!
//! Limits (MODEL.md §3): a crossing of `theta1_min`, `theta1_max`,
//! `d4_min`, `d4_max`, `d7_min` or `d7_max` is recorded each time the
//! coordinate passes the limit, leaving or re-entering the stroke range,
//! with its direction (+1 upward, −1 downward). The lower limits and
//! `theta1_max` are closed (the limit value is inside), `d4_max` and
//! `d7_max` open (d4 < l4, d7 < l7): so a state that starts on a closed
//! limit and moves out crosses it at t = 0, one that starts on it and moves
//! in does not cross. Crossings end the run only where the caller makes them
//! terminal. A loop's dead point (|sin μ| falling to the dead-point margin)
//! always ends it, at the located time, on the last state that is still
//! outside the margin: the run never integrates past a dead point. A trial
//! stage of a step that lands inside the margin or outside the loop's
//! assembly domain only shrinks the step.

use crate::arm::Arm;
use crate::dynamics::Energy;
use crate::error::{check_finite, Error, Loop, Result};
use crate::integrate::{Atol, Direction, Event, Ivp, Options, Status};
use crate::{s_from, Vector3};
use core::convert::Infallible;
use nalgebra::SVector;

/// The simulation state y = (θ1, d4, d7, θ̇1, ḋ4, ḋ7).
pub type State = SVector<f64, 6>;

/// Builds y = (q, q̇).
#[inline]
pub fn state(q: &Vector3, qd: &Vector3) -> State {
    State::from([q[0], q[1], q[2], qd[0], qd[1], qd[2]])
}

/// Splits y into (q, q̇).
#[inline]
pub fn split(y: &State) -> (Vector3, Vector3) {
    (Vector3::new(y[0], y[1], y[2]), Vector3::new(y[3], y[4], y[5]))
}

/// The stroke and slew limits and the dead points, by their MODEL.md §3
/// names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Limit {
    /// θ1 = θ1_min (closed).
    Theta1Min,
    /// θ1 = θ1_max (closed).
    Theta1Max,
    /// d4 = d4_min (closed).
    D4Min,
    /// d4 = d4_max (open: d4 < d4_max is inside).
    D4Max,
    /// d7 = d7_min (closed).
    D7Min,
    /// d7 = d7_max (open).
    D7Max,
    /// |sin μ1| falls to the dead-point margin.
    Loop1DeadPoint,
    /// |sin μ2| falls to the dead-point margin.
    Loop2DeadPoint,
}

impl Limit {
    /// The six stroke and slew limits, in the order of
    /// [`SimOptions::terminal_limits`].
    pub const STROKES: [Limit; 6] = [Limit::Theta1Min, Limit::Theta1Max, Limit::D4Min, Limit::D4Max, Limit::D7Min, Limit::D7Max];

    /// All eight, the event order of a simulation.
    pub const ALL: [Limit; 8] = [
        Limit::Theta1Min,
        Limit::Theta1Max,
        Limit::D4Min,
        Limit::D4Max,
        Limit::D7Min,
        Limit::D7Max,
        Limit::Loop1DeadPoint,
        Limit::Loop2DeadPoint,
    ];

    /// The MODEL.md §3 name: `"theta1_min"`, …, `"loop2_dead_point"`.
    pub fn name(self) -> &'static str {
        match self {
            Limit::Theta1Min => "theta1_min",
            Limit::Theta1Max => "theta1_max",
            Limit::D4Min => "d4_min",
            Limit::D4Max => "d4_max",
            Limit::D7Min => "d7_min",
            Limit::D7Max => "d7_max",
            Limit::Loop1DeadPoint => Loop::One.dead_point_name(),
            Limit::Loop2DeadPoint => Loop::Two.dead_point_name(),
        }
    }

    /// Whether this is a dead point (always terminal).
    pub fn is_dead_point(self) -> bool {
        matches!(self, Limit::Loop1DeadPoint | Limit::Loop2DeadPoint)
    }
}

impl core::fmt::Display for Limit {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// One limit crossing (or the dead point that ended the run).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// Which limit.
    pub limit: Limit,
    /// When (s): the last time on the old side, within the event
    /// tolerance of the crossing.
    pub t: f64,
    /// +1 if the coordinate (θ1, d4, d7 or |sin μ|) was increasing through
    /// the limit, −1 if decreasing (along the direction of integration,
    /// should t_span run backwards).
    pub direction: i8,
    /// q there.
    pub q: Vector3,
    /// q̇ there.
    pub qd: Vector3,
}

/// How a simulation ended.
#[derive(Debug, Clone, PartialEq)]
pub enum SimStatus<E> {
    /// Reached the end time.
    Completed,
    /// A terminal limit crossing or a dead point ended the run.
    Stopped {
        /// Which limit.
        limit: Limit,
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
    /// The force law returned NaN or an infinity.
    NonFiniteForce {
        /// Where, s.
        t: f64,
        /// Which component of τq (0 τ1, 1 F4, 2 F7).
        index: usize,
        /// The value.
        value: f64,
    },
    /// The model refused a state it was asked about (e.g. M̄ not positive
    /// definite, or a state that can only be reached through a dead point).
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
    /// The step size needed fell below the minimum: the tolerance cannot be
    /// met.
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
            SimStatus::Stopped { limit, t } => write!(f, "stopped at {limit} at t = {t} s"),
            SimStatus::ForceLawFailed { t, error } => write!(f, "the force law failed at t = {t} s: {error}"),
            SimStatus::NonFiniteForce { t, index, value } => {
                write!(f, "the force law returned tau_q[{index}] = {value} at t = {t} s")
            }
            SimStatus::ModelFailed { t, error } => write!(f, "the model failed at t = {t} s: {error}"),
            SimStatus::NonFiniteDerivative { t } => write!(f, "the dynamics returned a non-finite acceleration at t = {t} s"),
            SimStatus::StepUnderflow { t, h } => write!(f, "required step size {h:e} s at t = {t} s is too small: the tolerance cannot be met"),
            SimStatus::MaxStepsExceeded { t, max_steps } => write!(f, "max_steps = {max_steps} reached at t = {t} s"),
        }
    }
}

/// Options of [`Arm::simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// Integrator options (tolerances on y = (q, q̇) in rad, m, rad/s, m/s;
    /// step bounds; the step budget; the event tolerance). Default: rtol
    /// 1e-8, atol 1e-10, other fields as [`Options::default`].
    pub integrator: Options<6>,
    /// Which stroke and slew limits end the run, in [`Limit::STROKES`]
    /// order. Default: none (crossings are recorded only).
    pub terminal_limits: [bool; 6],
    /// Output times (within the time span, ordered); `None`: every
    /// accepted step. Default `None`.
    pub t_eval: Option<Vec<f64>>,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions { integrator: Options::with_tolerances(1e-8, 1e-10), terminal_limits: [false; 6], t_eval: None }
    }
}

impl SimOptions {
    /// Default options with tolerances rtol and (scalar) atol.
    pub fn with_tolerances(rtol: f64, atol: f64) -> Self {
        SimOptions { integrator: Options { rtol, atol: Atol::Scalar(atol), ..Self::default().integrator }, ..Self::default() }
    }

    /// Makes `limit` terminal (a dead point always is).
    pub fn terminal(mut self, limit: Limit) -> Self {
        if let Some(i) = Limit::STROKES.iter().position(|&l| l == limit) {
            self.terminal_limits[i] = true;
        }
        self
    }

    /// Sets the output times.
    pub fn t_eval(mut self, t_eval: Vec<f64>) -> Self {
        self.t_eval = Some(t_eval);
        self
    }
}

/// A simulated motion: output points with their energy and constraint
/// residual, the limit crossings, how it ended, and statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation<E> {
    /// Output times, s.
    pub t: Vec<f64>,
    /// q = (θ1, d4, d7) at each output time.
    pub q: Vec<Vector3>,
    /// q̇ at each output time.
    pub qd: Vec<Vector3>,
    /// Kinetic, potential and total energy at each output time, J.
    pub energy: Vec<Energy>,
    /// |f(s)|∞ (m) of the loop-closure equations (paper eqs. (4), (6)) at
    /// each output time, s = (q, z(q)).
    pub residual: Vec<f64>,
    /// Limit crossings in time order, the final dead point included.
    pub crossings: Vec<Crossing>,
    /// How the run ended.
    pub status: SimStatus<E>,
    /// The last time reached, s.
    pub t_final: f64,
    /// q at `t_final`.
    pub q_final: Vector3,
    /// q̇ at `t_final`.
    pub qd_final: Vector3,
    /// Force-law (= right-hand-side) evaluations.
    pub nfev: usize,
    /// Accepted steps.
    pub n_accepted: usize,
    /// Rejected step attempts.
    pub n_rejected: usize,
}

impl<E> Simulation<E> {
    /// The crossings of one limit.
    pub fn crossings_of(&self, limit: Limit) -> impl Iterator<Item = &Crossing> {
        self.crossings.iter().filter(move |c| c.limit == limit)
    }
}

/// The right-hand side's failures.
enum RhsError<E> {
    Model(Error),
    Force(E),
    NonFiniteForce { index: usize, value: f64 },
}

/// The paper's force law of its forward-dynamics case (MODEL.md §6),
/// τ1 = 1.5 sin 2t N·m, F4 = 50(20 + t) N, F7 = 30(20 − t) N, independent of
/// the state ([`crate::paper::forces`]).
pub fn paper_forces(t: f64, _q: &Vector3, _qd: &Vector3) -> core::result::Result<Vector3, Infallible> {
    Ok(crate::paper::forces(t))
}

impl Arm {
    /// Simulates the arm from (q0, q̇0) over `t_span` = (t0, t1) under the
    /// force law `force(t, q, q̇) -> τq` (N·m, N, N): integrates
    /// q̈ = [`Arm::forward_dynamics`](q, q̇, τq) with the Dormand–Prince
    /// 5(4) integrator, records the limit crossings and stops at a dead
    /// point (see the [module documentation](crate::simulate)).
    ///
    /// Errors (`Err`) only for invalid input: non-finite t_span, q0 or q̇0,
    /// q0 outside the assembly domain or inside the dead-point margin,
    /// invalid options. Everything that happens during the run is in
    /// [`Simulation::status`], with the motion up to there.
    ///
    /// # Example
    /// ```
    /// use hydroarm::simulate::{paper_forces, Limit, SimOptions, SimStatus};
    /// use hydroarm::{paper, Arm};
    /// let (q0, qd0) = paper::fd_initial_state();
    /// let sim = Arm::default().simulate(paper_forces, (0.0, 1.0), q0, qd0, &SimOptions::default()).unwrap();
    /// // The paper's forces cannot hold the arm up: it falls into loop 2's dead point.
    /// assert!(matches!(sim.status, SimStatus::Stopped { limit: Limit::Loop2DeadPoint, t } if (t - 0.386).abs() < 1e-3));
    /// ```
    pub fn simulate<F, E>(
        &self,
        force: F,
        t_span: (f64, f64),
        q0: Vector3,
        qd0: Vector3,
        options: &SimOptions,
    ) -> Result<Simulation<E>>
    where
        F: FnMut(f64, &Vector3, &Vector3) -> core::result::Result<Vector3, E>,
    {
        check_finite("t_span", &[t_span.0, t_span.1])?;
        check_finite("q0", q0.as_slice())?;
        check_finite("qd0", qd0.as_slice())?;
        // Validates the start: assembled, outside the dead-point margin.
        self.energy(&q0, &qd0)?;
        options.integrator.validate()?;

        // The dynamics are evaluated by an arm whose dead-point margin is
        // half the real one, so that trial stages between the two margins
        // can be evaluated and the margin crossing is seen at a step end
        // and located; stages closer to the dead point (or past it, out of
        // the assembly domain) are shrunk away. The values are the same.
        let margin = self.p.dead_point_margin;
        // Only the margin changes, so the validated arm stays valid; going
        // through Arm::new would refuse a half margin below the minimum.
        let mut inner = self.clone();
        inner.p.dead_point_margin = 0.5 * margin;

        let mut force = force;
        let rhs = |t: f64, y: &State| -> core::result::Result<State, RhsError<E>> {
            let (q, qd) = split(y);
            let tau = force(t, &q, &qd).map_err(RhsError::Force)?;
            if let Some(index) = tau.iter().position(|x| !x.is_finite()) {
                return Err(RhsError::NonFiniteForce { index, value: tau[index] });
            }
            let qdd = inner.forward_dynamics(&q, &qd, &tau).map_err(RhsError::Model)?;
            Ok(state(&qd, &qdd))
        };

        let p = &self.p;
        // g ≥ 0 on the side of each limit that contains the limit value;
        // `flip` maps g's rising/falling to the coordinate's up/down.
        let limit_g: [(usize, f64, f64); 6] = [
            (0, p.theta1_min, 1.0),  // θ1 − min ≥ 0: inside, closed
            (0, p.theta1_max, -1.0), // max − θ1 ≥ 0: inside, closed
            (1, p.d4_min, 1.0),      // d4 − min ≥ 0: inside, closed
            (1, p.d4_max, 1.0),      // d4 − max ≥ 0: outside, so open
            (2, p.d7_min, 1.0),
            (2, p.d7_max, 1.0),
        ];
        let mut ivp = Ivp::new(rhs, t_span, state(&q0, &qd0)).options(options.integrator).recoverable(|e: &RhsError<E>| {
            matches!(e, RhsError::Model(Error::OutOfAssembly { .. } | Error::DeadPoint { .. }))
        });
        for (k, &(i, lim, flip)) in limit_g.iter().enumerate() {
            let ev = if flip > 0.0 { Event::component(i, lim) } else { Event::component_below(i, lim) };
            ivp = ivp.event(ev.terminal(options.terminal_limits[k]));
        }
        for lp in 0..2 {
            let arm = &inner;
            ivp = ivp.event(
                Event::new(move |_t, y: &State| match arm.closure(&Vector3::new(y[0], y[1], y[2])) {
                    Ok(cl) => cl.sin_mu[lp].abs() - margin,
                    // Out of the assembly domain: past the dead point.
                    Err(_) => -margin,
                })
                .direction(Direction::Falling)
                .terminal(true),
            );
        }
        if let Some(te) = &options.t_eval {
            ivp = ivp.t_eval(te);
        }
        let sol = ivp.solve()?;

        let mut status = match sol.status {
            Status::Completed => SimStatus::Completed,
            Status::TerminalEvent { index, t } => SimStatus::Stopped { limit: Limit::ALL[index], t },
            Status::RhsFailed { t, error } => match error {
                RhsError::Model(error) => SimStatus::ModelFailed { t, error },
                RhsError::Force(error) => SimStatus::ForceLawFailed { t, error },
                RhsError::NonFiniteForce { index, value } => SimStatus::NonFiniteForce { t, index, value },
            },
            Status::NonFiniteDerivative { t, .. } => SimStatus::NonFiniteDerivative { t },
            Status::StepUnderflow { t, h, .. } => SimStatus::StepUnderflow { t, h },
            Status::MaxStepsExceeded { t, max_steps } => SimStatus::MaxStepsExceeded { t, max_steps },
        };
        let crossings = sol
            .events
            .iter()
            .map(|h| {
                let limit = Limit::ALL[h.index];
                let flip = if h.index < 6 { limit_g[h.index].2 } else { 1.0 };
                let (q, qd) = split(&h.y);
                Crossing { limit, t: h.t, direction: (flip * h.sign as f64) as i8, q, qd }
            })
            .collect();

        let n = sol.t.len();
        let (mut t_out, mut q_out, mut qd_out) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
        let (mut energy, mut residual) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for (&t, y) in sol.t.iter().zip(&sol.y) {
            let (q, qd) = split(y);
            // Output points lie on accepted steps, outside the dead-point
            // margin of `inner`; should one not, the run ends there.
            let (e, cl) = match inner.energy(&q, &qd).and_then(|e| inner.closure(&q).map(|cl| (e, cl))) {
                Ok(v) => v,
                Err(error) => {
                    status = SimStatus::ModelFailed { t, error };
                    break;
                }
            };
            t_out.push(t);
            q_out.push(q);
            qd_out.push(qd);
            energy.push(e);
            residual.push(self.residual(&s_from(&q, &cl.z)).amax());
        }
        let (q_final, qd_final) = split(&sol.y_final);
        Ok(Simulation {
            t: t_out,
            q: q_out,
            qd: qd_out,
            energy,
            residual,
            crossings,
            status,
            t_final: sol.t_final,
            q_final,
            qd_final,
            nfev: sol.nfev,
            n_accepted: sol.n_accepted,
            n_rejected: sol.n_rejected,
        })
    }
}
