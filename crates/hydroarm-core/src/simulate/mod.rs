//! Simulation of an arm (docs/model.md §8): forward dynamics (paper
//! eq. (22)) under a force law ([`Arm::simulate`]) or driven by the
//! cylinders' valves ([`Arm::simulate_valves`], docs/model.md §10),
//! integrated by [`crate::integrate`] (RK45 or RODAS, as the options say),
//! with every stroke and slew limit and every loop's dead point as a named
//! event.
//!
//! - [`SimOptions`], [`ValveSimOptions`]: the options, one shape;
//! - [`Crossing`], [`SimStatus`]: what a run met and how it ended, for
//!   both;
//! - the force-driven run here, the valve-driven one in `valves`; what
//!   they share (terminal names, events, statuses) in `run`.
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

use crate::prelude::*;
mod options;
mod run;
mod status;
mod valves;

pub use options::{SimOptions, ValveSimOptions};
pub use status::{Crossing, SimStatus};
pub use valves::ValveSimulation;

use crate::model::arm::Arm;
use crate::fixed::{AsCoords, Coords, MAX_COORDS};
use crate::algorithms::dynamics::Energy;
use crate::error::{check_input, Result};
use crate::integrate::Ivp;
use nalgebra::SVector;
use run::{RhsError, RunEvents};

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
    /// Method `auto`: the time from which RODAS took the steps (RK45\'s
    /// stiffness test fired there); `None` where RK45 took them all.
    pub switched_at: Option<f64>,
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
    /// q̈ = [`Arm::forward_dynamics`](q, q̇, τq) with the integrator of
    /// `options` (Dormand–Prince 5(4) by default), records the limit crossings and stops at a dead
    /// point (see the [module documentation](crate::simulate)).
    ///
    /// Errors (`Err`) only for invalid input: non-finite t_span, q0 or q̇0
    /// of the wrong length or not finite, q0 outside the assembly domain or
    /// inside the dead-point margin, invalid options or an unknown terminal
    /// limit. Everything that happens during the run is in
    /// [`Simulation::status`], with the motion up to there.
    ///
    /// ```
    /// use hydroarm::paper::force_law;
    /// use hydroarm::simulate::{SimOptions, SimStatus};
    /// use hydroarm::{paper, Arm};
    /// let (q0, qd0) = paper::fd_initial_state();
    /// let arm = Arm::default();
    /// // Without end stops the paper's forces cannot hold the arm up: it
    /// // falls through the lower stroke limits into loop 2's dead point.
    /// let free = SimOptions { end_stops: false, ..SimOptions::default() };
    /// let sim = arm.simulate(force_law, (0.0, 1.0), &q0, &qd0, &free).unwrap();
    /// assert!(matches!(&sim.status, SimStatus::Stopped { name, t, .. } if name == "loop2_dead_point" && (t - 0.386).abs() < 1e-3));
    /// // With them (the default) both cylinders rest on their lower stops.
    /// let sim = arm.simulate(force_law, (0.0, 1.0), &q0, &qd0, &SimOptions::default()).unwrap();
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
        let mut events = RunEvents::new(self.limit_names().to_vec(), &options.terminal, "limit")?;

        // The dynamics are evaluated by an arm whose dead-point margin is
        // half the real one, so that trial stages between the two margins
        // can be evaluated and the margin crossing is seen at a step end
        // and located; stages closer to the dead point (or past it, out of
        // the assembly domain) are shrunk away. The values are the same.
        // Only the margin changes, so the validated arm stays valid.
        let margin = self.m.margin;
        let inner = self.with_margin(0.5 * margin);

        let mut force = force;
        let stops = if options.end_stops { self.hydraulics.as_ref() } else { None };
        let s = self.m.slew as usize;
        let k = self.m.k;
        let rhs = |t: f64, y: &State| -> core::result::Result<State, RhsError<E>> {
            let (q, qd) = split(y, n);
            let mut tau = force(t, &q, &qd).map_err(RhsError::Law)?;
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

        let ivp = Ivp::new(rhs, t_span, state(q0, qd0)).options(integrator).recoverable(|e: &RhsError<E>| e.outside_domain(false));
        let mut ivp = events.limits(ivp, self, &inner, n, margin);
        if let Some(te) = &options.t_eval {
            ivp = ivp.t_eval(te);
        }
        let sol = ivp.solve()?;
        let mut status = events.status(sol.status);
        let crossings = events.crossings(&sol.events, |y| split(y, n));

        let len = sol.t.len();
        let (mut t_out, mut q_out, mut qd_out) = (Vec::with_capacity(len), Vec::with_capacity(len), Vec::with_capacity(len));
        let (mut energy, mut residual) = (Vec::with_capacity(len), Vec::with_capacity(len));
        for (&t, y) in sol.t.iter().zip(&sol.y) {
            let (q, qd) = split(y, n);
            // Output points lie on accepted steps, outside the dead-point
            // margin of `inner`; should one not, the run ends there.
            // One velocity pass gives the energy and the closed loops.
            let res = inner.energy_and_closure(q.as_slice(), qd.as_slice()).and_then(|(e, cl)| self.residual_max(&cl.s()).map(|f| (e, f)));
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
            switched_at: sol.switched_at,
            end_stops: stops.is_some(),
        })
    }
}
