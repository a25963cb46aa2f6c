//! Simulation of an arm (docs/model.md §8): forward dynamics (paper
//! eq. (22)) integrated by the Dormand–Prince 5(4) integrator of
//! [`crate::integrate`], with every stroke and slew limit and every loop's
//! dead point as a named event.
//!
//! The state is y = (q, q̇), kept in a fixed-capacity vector ([`State`]) of
//! which the first 2n entries are used; the dependent coordinates z are
//! recomputed in closed form at every evaluation, so the loops close to
//! rounding along the whole run and nothing drifts. A force law
//! (t, q, q̇) → τq drives it.
//!
//! Limits, by [`Arm::limit_names`]: a crossing of a slew or stroke limit is
//! recorded each time the coordinate passes it, leaving or re-entering its
//! range, with its direction (+1 upward, −1 downward). The lower limits and
//! the slew's upper limit are closed (the limit value is inside), a
//! stroke's upper limit open (d < d_max is inside): so a state that starts
//! on a closed limit and moves out crosses it at t = 0. Crossings end the
//! run only where the caller makes them terminal. A loop's dead point (its
//! smallest |sin μ| falling to the dead-point margin) always ends it, at the
//! located time, on the last state still outside the margin: the run never
//! integrates past a dead point. A trial stage of a step that lands inside
//! the margin or outside a loop's assembly domain only shrinks the step.
//!
//! With end stops (the default, for an arm with hydraulic data) each
//! cylinder's cushion pushes it back into its travel once past an end, so
//! the strokes stay within their travel (up to the cushion's small
//! compression); the crossings of the stroke limits are then the starts
//! and ends of contact.

use crate::model::arm::Arm;
use crate::fixed::{AsCoords, Coords, MAX_COORDS};
use crate::algorithms::dynamics::Energy;
use crate::error::{check_input, Error, Result};
use crate::integrate::{Atol, Direction, Event, Ivp, Options, Status};
use nalgebra::SVector;

/// The simulation state y = (q, q̇), padded with zeros to the capacity.
pub type State = SVector<f64, { 2 * MAX_COORDS }>;

/// Builds y = (q, q̇) (both of the arm's length n).
#[inline]
pub fn state(q: &[f64], qd: &[f64]) -> State {
    let n = q.len();
    let mut y = State::zeros();
    for i in 0..n.min(MAX_COORDS) {
        y[i] = q[i];
        y[n + i] = qd.get(i).copied().unwrap_or(0.0);
    }
    y
}

/// Splits y into (q, q̇) for an arm with n coordinates.
#[inline]
pub fn split(y: &State, n: usize) -> (Coords, Coords) {
    let n = n.min(MAX_COORDS);
    (
        Coords::from_slice(&y.as_slice()[..n]).unwrap_or(Coords::zeros(0)),
        Coords::from_slice(&y.as_slice()[n..2 * n]).unwrap_or(Coords::zeros(0)),
    )
}

/// One limit crossing (or the dead point that ended the run).
#[derive(Debug, Clone, PartialEq)]
pub struct Crossing {
    /// Which limit: its index in [`Arm::limit_names`].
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
        /// Which limit (index in [`Arm::limit_names`]).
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
        }
    }
}

/// Options of [`Arm::simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// Integrator options (tolerances on y = (q, q̇) in rad, m, rad/s, m/s;
    /// step bounds; the step budget; the event tolerance). Default: rtol
    /// 1e-8, atol 1e-10, other fields as [`Options::default`]. Its
    /// `state_len` is set by the simulation.
    pub integrator: Options<{ 2 * MAX_COORDS }>,
    /// The names of the slew and stroke limits that end the run (a dead
    /// point always does). Default: none (crossings are recorded only).
    pub terminal: Vec<String>,
    /// Output times (within the time span, ordered); `None`: every
    /// accepted step. Default `None`.
    pub t_eval: Option<Vec<f64>>,
    /// Whether the cylinders' end-stop cushions act (docs/model.md §10): past
    /// the end of its travel by δ a cylinder feels k δ + c δ̇ back into it,
    /// so it cannot leave its travel. Needs the arm's hydraulic data (an arm
    /// without has no end stops). Default true.
    pub end_stops: bool,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions { integrator: Options::with_tolerances(1e-8, 1e-10), terminal: Vec::new(), t_eval: None, end_stops: true }
    }
}

impl SimOptions {
    /// Default options with tolerances rtol and (scalar) atol.
    pub fn with_tolerances(rtol: f64, atol: f64) -> Self {
        SimOptions { integrator: Options { rtol, atol: Atol::Scalar(atol), ..Self::default().integrator }, ..Self::default() }
    }

    /// Makes the limit of this name terminal.
    pub fn terminal(mut self, name: &str) -> Self {
        self.terminal.push(name.to_string());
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
    /// q at each output time.
    pub q: Vec<Coords>,
    /// q̇ at each output time.
    pub qd: Vec<Coords>,
    /// Kinetic, potential and total energy at each output time, J.
    pub energy: Vec<Energy>,
    /// |f(s)|∞ (m) of the loop-closure equations at each output time,
    /// s = (q, z(q)).
    pub residual: Vec<f64>,
    /// Limit crossings in time order, the final dead point included.
    pub crossings: Vec<Crossing>,
    /// How the run ended.
    pub status: SimStatus<E>,
    /// The last time reached, s.
    pub t_final: f64,
    /// q at `t_final`.
    pub q_final: Coords,
    /// q̇ at `t_final`.
    pub qd_final: Coords,
    /// Force-law (= right-hand-side) evaluations.
    pub nfev: usize,
    /// Accepted steps.
    pub n_accepted: usize,
    /// Rejected step attempts.
    pub n_rejected: usize,
    /// Whether the end-stop cushions were on (asked for, and the arm has
    /// their data); [`Simulation::end_stop_forces`] says when they pushed.
    pub end_stops: bool,
}

impl<E> Simulation<E> {
    /// The crossings of one limit, by name.
    pub fn crossings_of<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Crossing> {
        self.crossings.iter().filter(move |c| c.name == name)
    }
}

/// The right-hand side's failures.
enum RhsError<E> {
    Model(Error),
    Force(E),
    NonFiniteForce { index: usize, value: f64 },
}

impl<E> Simulation<E> {
    /// The end-stop force of each cylinder at each output time (N, +
    /// extends), for a run with end stops: what the cushions added to the
    /// force law. Empty without end stops.
    pub fn end_stop_forces(&self, arm: &Arm) -> Vec<Coords> {
        let Some(h) = arm.hydraulics.as_ref().filter(|_| self.end_stops) else { return Vec::new() };
        let s = arm.m.slew as usize;
        self.q
            .iter()
            .zip(&self.qd)
            .map(|(q, qd)| {
                let mut f = Coords::zeros(arm.m.k);
                for i in 0..arm.m.k {
                    f[i] = h.cyl[i].end_stop(q[s + i], qd[s + i]);
                }
                f
            })
            .collect()
    }
}

/// The paper's force law of its forward-dynamics case (docs/model.md §9):
/// τ1 = 1.5 sin 2t N·m, F4 = 50(20 + t) N, F7 = 30(20 − t) N, independent of
/// the state ([`crate::paper::forces`]).
pub fn paper_forces(t: f64, _q: &Coords, _qd: &Coords) -> core::result::Result<Coords, core::convert::Infallible> {
    let f = crate::paper::forces(t);
    Ok(Coords::from([f[0], f[1], f[2]]))
}

/// One event of a simulation: which limit and how g maps to its
/// direction.
pub(crate) struct LimitEvent {
    /// Index in the arm's limit names.
    pub index: usize,
    /// The coordinate, or None for a dead point.
    pub coordinate: Option<usize>,
    pub value: f64,
    /// +1: g = x − value (inside ≥ 0 for lower limits and open upper
    /// ones); −1: g = value − x (closed upper limits).
    pub flip: f64,
}

impl Arm {
    /// The limit events of a simulation, in limit-name order; infinite
    /// limits are left out.
    pub(crate) fn limit_events(&self) -> Vec<LimitEvent> {
        let mut ev = Vec::new();
        let mut idx = 0;
        if self.m.slew {
            let (lo, hi) = self.m.slew_limits;
            if lo.is_finite() {
                ev.push(LimitEvent { index: idx, coordinate: Some(0), value: lo, flip: 1.0 });
            }
            if hi.is_finite() {
                ev.push(LimitEvent { index: idx + 1, coordinate: Some(0), value: hi, flip: -1.0 });
            }
            idx += 2;
        }
        for (k, j) in self.m.joints().iter().enumerate() {
            let c = self.m.stroke_index(k);
            ev.push(LimitEvent { index: idx, coordinate: Some(c), value: j.stroke.0, flip: 1.0 });
            ev.push(LimitEvent { index: idx + 1, coordinate: Some(c), value: j.stroke.1, flip: 1.0 });
            idx += 2;
        }
        for _ in 0..self.m.k {
            ev.push(LimitEvent { index: idx, coordinate: None, value: 0.0, flip: 1.0 });
            idx += 1;
        }
        ev
    }

    /// Simulates the arm from (q0, q̇0) over `t_span` = (t0, t1) under the
    /// force law `force(t, q, q̇) -> τq` (N·m, N): integrates
    /// q̈ = [`Arm::forward_dynamics`](q, q̇, τq) with the Dormand–Prince
    /// 5(4) integrator, records the limit crossings and stops at a dead
    /// point (see the [module documentation](crate::simulate)).
    ///
    /// Errors (`Err`) only for invalid input: non-finite t_span, q0 or q̇0
    /// of the wrong length or not finite, q0 outside the assembly domain or
    /// inside the dead-point margin, invalid options or an unknown terminal
    /// limit. Everything that happens during the run is in
    /// [`Simulation::status`], with the motion up to there.
    ///
    /// ```
    /// use hydroarm::simulate::{paper_forces, SimOptions, SimStatus};
    /// use hydroarm::{paper, Arm};
    /// let (q0, qd0) = paper::fd_initial_state();
    /// let arm = Arm::default();
    /// // Without end stops the paper's forces cannot hold the arm up: it
    /// // falls through the lower stroke limits into loop 2's dead point.
    /// let free = SimOptions { end_stops: false, ..SimOptions::default() };
    /// let sim = arm.simulate(paper_forces, (0.0, 1.0), &q0, &qd0, &free).unwrap();
    /// assert!(matches!(&sim.status, SimStatus::Stopped { name, t, .. } if name == "loop2_dead_point" && (t - 0.386).abs() < 1e-3));
    /// // With them (the default) both cylinders rest on their lower stops.
    /// let sim = arm.simulate(paper_forces, (0.0, 1.0), &q0, &qd0, &SimOptions::default()).unwrap();
    /// assert!(matches!(sim.status, SimStatus::Completed) && (sim.q_final[1] - 0.1).abs() < 1e-4);
    /// ```
    pub fn simulate<F, E>(
        &self,
        force: F,
        t_span: (f64, f64),
        q0: &(impl AsCoords + ?Sized),
        qd0: &(impl AsCoords + ?Sized),
        options: &SimOptions,
    ) -> Result<Simulation<E>>
    where
        F: FnMut(f64, &Coords, &Coords) -> core::result::Result<Coords, E>,
    {
        let (q0, qd0) = (q0.coords(), qd0.coords());
        let n = self.m.n();
        crate::error::check_finite("t_span", &[t_span.0, t_span.1])?;
        check_input("q0", q0, n)?;
        check_input("qd0", qd0, n)?;
        // Validates the start: assembled, outside the dead-point margin.
        self.energy(q0, qd0)?;
        let mut integrator = options.integrator;
        integrator.state_len = Some(2 * n);
        integrator.validate()?;
        let names = self.limit_names();
        let mut terminal = vec![false; names.len()];
        for t in &options.terminal {
            match names.iter().position(|x| x == t) {
                Some(i) => terminal[i] = true,
                None => return Err(Error::UnknownName { kind: "limit", name: t.clone(), known: names.join(", ") }),
            }
        }

        // The dynamics are evaluated by an arm whose dead-point margin is
        // half the real one, so that trial stages between the two margins
        // can be evaluated and the margin crossing is seen at a step end
        // and located; stages closer to the dead point (or past it, out of
        // the assembly domain) are shrunk away. The values are the same.
        // Only the margin changes, so the validated arm stays valid.
        let margin = self.m.margin;
        let mut inner = self.clone();
        inner.m.margin = 0.5 * margin;

        let mut force = force;
        let stops = if options.end_stops { self.hydraulics.as_ref() } else { None };
        let s = self.m.slew as usize;
        let k = self.m.k;
        let rhs = |t: f64, y: &State| -> core::result::Result<State, RhsError<E>> {
            let (q, qd) = split(y, n);
            let mut tau = force(t, &q, &qd).map_err(RhsError::Force)?;
            if tau.len() != n {
                return Err(RhsError::NonFiniteForce { index: tau.len(), value: f64::NAN });
            }
            if let Some(index) = tau.iter().position(|x| !x.is_finite()) {
                return Err(RhsError::NonFiniteForce { index, value: tau[index] });
            }
            if let Some(h) = stops {
                for i in 0..k {
                    tau[s + i] += h.cyl[i].end_stop(q[s + i], qd[s + i]);
                }
            }
            let qdd = inner.forward_dynamics(&q, &qd, &tau).map_err(RhsError::Model)?;
            Ok(state(&qd, &qdd))
        };

        let events = self.limit_events();
        let mut ivp = Ivp::new(rhs, t_span, state(q0, qd0)).options(integrator).recoverable(|e: &RhsError<E>| {
            matches!(e, RhsError::Model(Error::OutOfAssembly { .. } | Error::DeadPoint { .. }))
        });
        let nstroke = names.len() - self.m.k;
        for ev in &events {
            match ev.coordinate {
                Some(i) => {
                    let e = if ev.flip > 0.0 { Event::component(i, ev.value) } else { Event::component_below(i, ev.value) };
                    ivp = ivp.event(e.terminal(terminal[ev.index]));
                }
                None => {
                    let arm = &inner;
                    let k = ev.index - nstroke;
                    ivp = ivp.event(
                        Event::new(move |_t, y: &State| match arm.closure(&y.as_slice()[..n]) {
                            Ok(cl) => cl.loop_sin_mu(k).unwrap_or(0.0) - margin,
                            // Out of the assembly domain: past the dead point.
                            Err(_) => -margin,
                        })
                        .direction(Direction::Falling)
                        .terminal(true),
                    );
                }
            }
        }
        if let Some(te) = &options.t_eval {
            ivp = ivp.t_eval(te);
        }
        let sol = ivp.solve()?;

        let name_of = |i: usize| names.get(events[i].index).cloned().unwrap_or_default();
        let mut status = match sol.status {
            Status::Completed => SimStatus::Completed,
            Status::TerminalEvent { index, t } => SimStatus::Stopped { limit: events[index].index, name: name_of(index), t },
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
                let ev = &events[h.index];
                let (q, qd) = split(&h.y, n);
                Crossing { limit: ev.index, name: name_of(h.index), t: h.t, direction: (ev.flip * h.sign as f64) as i8, q, qd }
            })
            .collect();

        let len = sol.t.len();
        let (mut t_out, mut q_out, mut qd_out) = (Vec::with_capacity(len), Vec::with_capacity(len), Vec::with_capacity(len));
        let (mut energy, mut residual) = (Vec::with_capacity(len), Vec::with_capacity(len));
        for (&t, y) in sol.t.iter().zip(&sol.y) {
            let (q, qd) = split(y, n);
            // Output points lie on accepted steps, outside the dead-point
            // margin of `inner`; should one not, the run ends there.
            let res = inner
                .energy(&q, &qd)
                .and_then(|e| inner.closure(&q).and_then(|cl| self.residual(&cl.s().to_vec()).map(|f| (e, f.amax()))));
            let (e, r) = match res {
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
            residual.push(r);
        }
        let (q_final, qd_final) = split(&sol.y_final, n);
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
            end_stops: stops.is_some(),
        })
    }
}
