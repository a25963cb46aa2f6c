//! Valve-driven simulation (docs/model.md §10): the arm's forward dynamics
//! driven by its cylinders' chamber pressures, the pressures by the valves'
//! flows, the valves by a command — a function of time or a controller of
//! the state.
//!
//! Events: every slew and stroke limit of the arm (with end stops on, a
//! crossing is the start or end of contact with a cushion), every loop's
//! dead point (terminal), and each line's pressure reaching its relief
//! pressure (`{cylinder}_a_relief`, `{cylinder}_b_relief`).

use crate::prelude::*;
use super::options::ValveSimOptions;
use super::run::{RhsError, RunEvents};
use super::{Crossing, SimStatus};
use crate::model::arm::Arm;
use crate::fixed::{Coords, MAX_LINKS};
use crate::algorithms::dynamics::Energy;
use crate::error::{Error, Result};
use crate::hydraulics::rhs::{Aux, Command, HState, Layout, HCAP, N_ENERGY};
use crate::integrate::{Atol, Ivp, Options};

/// A valve-driven run: at each output time the state, the instant's flows,
/// forces and power, the arm's energy and the energy integrals.
#[derive(Debug, Clone, PartialEq)]
pub struct ValveSimulation<E> {
    /// Output times, s.
    pub t: Vec<f64>,
    /// q at each output time.
    pub q: Vec<Coords>,
    /// q̇ at each output time.
    pub qd: Vec<Coords>,
    /// Chamber pressures p_A, p_B (Pa), per output time, link order.
    pub p_a: Vec<[f64; MAX_LINKS]>,
    /// Rod-side pressures.
    pub p_b: Vec<[f64; MAX_LINKS]>,
    /// Each output time's flows, forces and power.
    pub aux: Vec<Aux>,
    /// The arm's kinetic and potential energy.
    pub energy: Vec<Energy>,
    /// The energy integrals since t0 (J), in [`crate::hydraulics::rhs::ENERGY_NAMES`]
    /// order.
    pub energies: Vec<[f64; N_ENERGY]>,
    /// ṗ_A and ṗ_B at each output time (Pa/s), for the flow balance.
    pub dp_a: Vec<[f64; MAX_LINKS]>,
    /// ṗ_B.
    pub dp_b: Vec<[f64; MAX_LINKS]>,
    /// Limit, dead-point and relief events in time order.
    pub crossings: Vec<Crossing>,
    /// How the run ended.
    pub status: SimStatus<E>,
    /// The last time reached, s.
    pub t_final: f64,
    /// The state at `t_final`.
    pub y_final: HState,
    /// The layout of the state.
    pub layout: Layout,
    /// Right-hand-side evaluations.
    pub nfev: usize,
    /// Accepted steps.
    pub n_accepted: usize,
    /// Rejected steps.
    pub n_rejected: usize,
    /// Method `auto`: the time from which RODAS took the steps (RK45\'s
    /// stiffness test fired there); `None` where RK45 took them all.
    pub switched_at: Option<f64>,
}

impl Arm {
    /// The names of the events of [`Arm::simulate_valves`]: the arm's limit
    /// names, then `{cylinder}_a_relief`, `{cylinder}_b_relief` per cylinder.
    pub fn valve_event_names(&self) -> Vec<String> {
        let mut v = self.limit_names().to_vec();
        for c in self.cylinder_names() {
            v.push(format!("{c}_a_relief"));
            v.push(format!("{c}_b_relief"));
        }
        v
    }

    /// Simulates the valve-driven arm from `y0` (see
    /// [`Arm::hydraulic_state`]) over `t_span` under `control(t, q, q̇,
    /// p_A, p_B) -> Command` (module docs), by the integrator of `options`
    /// (Dormand–Prince 5(4) by default).
    ///
    /// Errors (`Err`) only for invalid input: an arm without hydraulic
    /// data, a bad start (not assembled, inside a dead-point margin, a
    /// pressure ≤ 0), bad options, an unknown terminal name. What happens
    /// during the run is in the status.
    pub fn simulate_valves<F, E>(&self, control: F, t_span: (f64, f64), y0: &HState, options: &ValveSimOptions) -> Result<ValveSimulation<E>>
    where
        F: FnMut(f64, &Coords, &Coords, &[f64], &[f64]) -> core::result::Result<Command, E>,
    {
        let h = self.hyd()?;
        let l = Layout::of(self, h);
        let (n, k) = (l.n, l.k);
        crate::error::check_finite("t_span", &[t_span.0, t_span.1])?;
        crate::error::check_finite("y0", &y0.as_slice()[..l.len])?;
        let q0 = &y0.as_slice()[..n];
        self.energy(q0, &y0.as_slice()[n..2 * n])?;
        self.hydraulic_rhs(y0, &Command::closed(k), options.end_stops)?;
        // The integrator's atol is that of q and q̇; the pressures and the
        // energy integrals have their own units and tolerances.
        for (name, value) in [("atol_p", options.atol_p), ("atol_e", options.atol_e)] {
            if !value.is_finite() || value < 0.0 {
                return Err(Error::InvalidOption { name, value, requirement: "must be finite and >= 0" });
            }
        }
        let mut atol = options.integrator.atol.to_vector();
        for i in l.pa..l.e {
            atol[i] = options.atol_p;
        }
        for i in l.e..l.len {
            atol[i] = options.atol_e;
        }
        let integrator = Options::<HCAP> {
            atol: Atol::PerComponent(atol),
            state_len: Some(l.len),
            // The energy integrals do not feed back.
            jacobian_len: Some(l.e),
            ..options.integrator
        };
        integrator.validate()?;
        let names = self.valve_event_names();
        let mut events = RunEvents::new(names, &options.terminal, "event")?;
        // As in the rigid simulation: evaluate with half the margin so the
        // margin crossing can be located.
        let margin = self.m.margin;
        let inner = self.with_margin(0.5 * margin);
        let end_stops = options.end_stops;
        let mut control = control;
        let pressures = |y: &HState| {
            let (mut pa, mut pb) = ([0.0; MAX_LINKS], [0.0; MAX_LINKS]);
            for i in 0..k {
                pa[i] = y[l.pa + i];
                pb[i] = y[l.pb + i];
            }
            (pa, pb)
        };
        let split = |y: &HState| {
            (
                Coords::from_slice(&y.as_slice()[..n]).unwrap_or(Coords::zeros(0)),
                Coords::from_slice(&y.as_slice()[n..2 * n]).unwrap_or(Coords::zeros(0)),
            )
        };
        let rhs = |t: f64, y: &HState| -> core::result::Result<HState, RhsError<E>> {
            let (q, qd) = split(y);
            let (pa, pb) = pressures(y);
            let cmd = control(t, &q, &qd, &pa[..k], &pb[..k]).map_err(RhsError::Law)?;
            inner.hydraulic_rhs(y, &cmd, end_stops).map(|(dy, _)| dy).map_err(RhsError::Model)
        };
        let ivp = Ivp::new(rhs, t_span, *y0).options(integrator).recoverable(|e: &RhsError<E>| e.outside_domain(true));
        let mut ivp = events.limits(ivp, self, &inner, n, margin);
        let nlimit = self.limit_names().len();
        for i in 0..k {
            let relief = h.cyl[i].relief;
            ivp = events.component(ivp, nlimit + 2 * i, l.pa + i, relief, false);
            ivp = events.component(ivp, nlimit + 2 * i + 1, l.pb + i, relief, false);
        }
        if let Some(te) = &options.t_eval {
            ivp = ivp.t_eval(te);
        }
        let sol = ivp.solve()?;
        let mut status = events.status(sol.status);
        let crossings = events.crossings(&sol.events, split);
        let m = sol.t.len();
        let mut out = ValveSimulation {
            t: Vec::with_capacity(m),
            q: Vec::with_capacity(m),
            qd: Vec::with_capacity(m),
            p_a: Vec::with_capacity(m),
            p_b: Vec::with_capacity(m),
            aux: Vec::with_capacity(m),
            energy: Vec::with_capacity(m),
            energies: Vec::with_capacity(m),
            dp_a: Vec::with_capacity(m),
            dp_b: Vec::with_capacity(m),
            crossings,
            status: SimStatus::Completed,
            t_final: sol.t_final,
            y_final: sol.y_final,
            layout: l,
            nfev: sol.nfev,
            n_accepted: sol.n_accepted,
            n_rejected: sol.n_rejected,
            switched_at: sol.switched_at,
        };
        for (&t, y) in sol.t.iter().zip(&sol.y) {
            let (q, qd) = split(y);
            let (pa, pb) = pressures(y);
            let res = control(t, &q, &qd, &pa[..k], &pb[..k])
                .map_err(|_| Error::InvalidOption { name: "control", value: t, requirement: "failed at an output time" })
                // The right-hand side (its mass pass) and the energy (the
                // velocity pass with partials): measured faster here than
                // one State (closure and partial-free energy, then M̄).
                .and_then(|cmd| inner.hydraulic_rhs(y, &cmd, end_stops))
                .and_then(|(dy, aux)| inner.energy(&q, &qd).map(|e| (dy, aux, e)));
            let (dy, aux, e) = match res {
                Ok(v) => v,
                Err(error) => {
                    status = SimStatus::ModelFailed { t, error };
                    break;
                }
            };
            let mut en = [0.0; N_ENERGY];
            for (j, x) in en.iter_mut().enumerate() {
                *x = y[l.e + j];
            }
            let (mut dpa, mut dpb) = ([0.0; MAX_LINKS], [0.0; MAX_LINKS]);
            for i in 0..k {
                dpa[i] = dy[l.pa + i];
                dpb[i] = dy[l.pb + i];
            }
            out.t.push(t);
            out.q.push(q);
            out.qd.push(qd);
            out.p_a.push(pa);
            out.p_b.push(pb);
            out.aux.push(aux);
            out.energy.push(e);
            out.energies.push(en);
            out.dp_a.push(dpa);
            out.dp_b.push(dpb);
        }
        out.status = status;
        Ok(out)
    }
}
