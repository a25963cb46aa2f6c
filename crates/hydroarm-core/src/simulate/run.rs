//! What the force-driven and the valve-driven simulations share: the
//! right-hand side's failures, the run's named events (every slew and
//! stroke limit, every loop's dead point, and any further component
//! events), the lookup of terminal names, and the translation of the
//! integrator's events and status into [`Crossing`]s and a [`SimStatus`].

use crate::prelude::*;
use super::{Crossing, SimStatus};
use crate::model::arm::Arm;
use crate::fixed::Coords;
use crate::error::{Error, Result};
use crate::integrate::{Direction, Event, EventHit, Ivp, Status};
use nalgebra::SVector;

/// Why a simulation's right-hand side gave no derivative.
pub(crate) enum RhsError<E> {
    /// The model refused the state.
    Model(Error),
    /// The force law or the controller returned an error.
    Law(E),
    /// The force law returned a non-finite value or a vector of the wrong
    /// length (index = its length then, value NaN).
    NonFiniteForce { index: usize, value: f64 },
}

impl<E> RhsError<E> {
    /// Whether the error says only that a trial stage lies outside the
    /// model's domain — past a loop's assembly domain or inside the
    /// evaluating arm's dead-point margin, and where `non_finite` also a
    /// non-finite model result — so the step shrinks instead of failing.
    pub(crate) fn outside_domain(&self, non_finite: bool) -> bool {
        match self {
            RhsError::Model(Error::OutOfAssembly { .. } | Error::DeadPoint { .. }) => true,
            RhsError::Model(Error::NonFiniteResult { .. }) => non_finite,
            _ => false,
        }
    }
}

/// The named events of a run, in the order they were given to the
/// integrator: for each, the index of its name and the sign that turns the
/// crossing direction of its event function into that of its coordinate.
pub(crate) struct RunEvents {
    names: Vec<String>,
    terminal: Vec<bool>,
    /// (name index, sign) per integrator event.
    events: Vec<(usize, f64)>,
}

impl RunEvents {
    /// The events of a run whose event names are `names`, with the names
    /// in `terminal` ending it; an unknown one is an
    /// [`Error::UnknownName`] of this `kind` listing the known names.
    pub(crate) fn new(names: Vec<String>, terminal: &[String], kind: &'static str) -> Result<Self> {
        let mut flags = vec![false; names.len()];
        for t in terminal {
            match names.iter().position(|x| x == t) {
                Some(i) => flags[i] = true,
                None => return Err(Error::UnknownName { kind, name: t.clone(), known: names.join(", ") }),
            }
        }
        Ok(RunEvents { names, terminal: flags, events: Vec::new() })
    }

    /// The event g = y_index − value (rising when y_index increases), or
    /// with `below` g = value − y_index, named `name`.
    pub(crate) fn component<'a, F, E, const N: usize>(&mut self, ivp: Ivp<'a, F, E, N>, name: usize, index: usize, value: f64, below: bool) -> Ivp<'a, F, E, N>
    where
        F: FnMut(f64, &SVector<f64, N>) -> core::result::Result<SVector<f64, N>, E>,
    {
        let e = if below { Event::component_below(index, value) } else { Event::component(index, value) };
        self.events.push((name, if below { -1.0 } else { 1.0 }));
        ivp.event(e.terminal(self.terminal[name]))
    }

    /// Every finite slew and stroke limit of `arm` (names: its limit
    /// names) and every loop's dead point: |sin μ| of the loop, evaluated by
    /// `inner` on q = the first `n` entries of y, falling to `margin`
    /// (terminal; outside the assembly domain reads as past it).
    pub(crate) fn limits<'a, F, E, const N: usize>(&mut self, mut ivp: Ivp<'a, F, E, N>, arm: &Arm, inner: &'a Arm, n: usize, margin: f64) -> Ivp<'a, F, E, N>
    where
        F: FnMut(f64, &SVector<f64, N>) -> core::result::Result<SVector<f64, N>, E>,
    {
        let nstroke = arm.limit_names().len() - arm.m.k;
        for ev in arm.limit_events() {
            match ev.coordinate {
                Some(i) => ivp = self.component(ivp, ev.index, i, ev.value, ev.flip < 0.0),
                None => {
                    let k = ev.index - nstroke;
                    self.events.push((ev.index, ev.flip));
                    ivp = ivp.event(
                        Event::new(move |_t, y: &SVector<f64, N>| match inner.closure(&y.as_slice()[..n]) {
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
        ivp
    }

    /// The crossings of the located events; `split` gives (q, q̇) of a state.
    pub(crate) fn crossings<const N: usize>(&self, hits: &[EventHit<N>], split: impl Fn(&SVector<f64, N>) -> (Coords, Coords)) -> Vec<Crossing> {
        hits.iter()
            .map(|h| {
                let (name, flip) = self.events[h.index];
                let (q, qd) = split(&h.y);
                Crossing { limit: name, name: self.names[name].clone(), t: h.t, direction: (flip * h.sign as f64) as i8, q, qd }
            })
            .collect()
    }

    /// The simulation's status for the integrator's.
    pub(crate) fn status<E>(&self, status: Status<RhsError<E>>) -> SimStatus<E> {
        match status {
            Status::Completed => SimStatus::Completed,
            Status::TerminalEvent { index, t } => {
                let limit = self.events[index].0;
                SimStatus::Stopped { limit, name: self.names[limit].clone(), t }
            }
            Status::RhsFailed { t, error } => match error {
                RhsError::Model(error) => SimStatus::ModelFailed { t, error },
                RhsError::Law(error) => SimStatus::ForceLawFailed { t, error },
                RhsError::NonFiniteForce { index, value } => SimStatus::NonFiniteForce { t, index, value },
            },
            Status::NonFiniteDerivative { t, .. } => SimStatus::NonFiniteDerivative { t },
            Status::StepUnderflow { t, h, .. } => SimStatus::StepUnderflow { t, h },
            Status::MaxStepsExceeded { t, max_steps } => SimStatus::MaxStepsExceeded { t, max_steps },
            Status::Stiff { t, h_lambda } => SimStatus::Stiff { t, h_lambda },
        }
    }
}
