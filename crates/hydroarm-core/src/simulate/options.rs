//! The options of both simulations, one shape (docs/model.md §8, §10):
//!
//! | field | [`SimOptions`] (force-driven) | [`ValveSimOptions`] (valve-driven) |
//! | --- | --- | --- |
//! | `integrator` | [`Options`] on y = (q, q̇): rtol 1e-8, atol 1e-10 | [`Options`] on the packed state: rtol 1e-6, atol 1e-9 (that of q and q̇), `max_steps` 10⁶ |
//! | `terminal` | limit names that end the run | limit and relief names that end the run |
//! | `t_eval` | output times, `None`: every accepted step | the same |
//! | `end_stops` | the cylinders' end-stop cushions act (default true) | the same |
//! | `atol_p`, `atol_e` | — | absolute tolerances of the pressures (Pa, 1e-2) and of the energy integrals (J, 1e-6) |
//!
//! `integrator.method` picks RK45 (Dormand–Prince 5(4), the default) or
//! the L-stable RODAS 4(3). The simulation sets `integrator.state_len`
//! (the arm's state length) and, valve-driven, `jacobian_len` (the energy
//! integrals do not feed back) and the absolute tolerances of the
//! pressures and energy integrals; every other integrator option is the
//! caller's.

use crate::prelude::*;
use crate::fixed::MAX_COORDS;
use crate::hydraulics::rhs::HCAP;
use crate::integrate::{Atol, Options};

/// Options of [`crate::Arm::simulate`] (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// Integrator options (tolerances on y = (q, q̇) in rad, m, rad/s, m/s;
    /// step bounds; the step budget; the event tolerance; the method).
    /// Default: rtol 1e-8, atol 1e-10, other fields as
    /// [`Options::default`]. Its `state_len` is set by the simulation.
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

/// Options of [`crate::Arm::simulate_valves`] (module docs): the shape of
/// [`SimOptions`] plus the absolute tolerances of the pressures and the
/// energy integrals, which have other units than q and q̇.
#[derive(Debug, Clone, PartialEq)]
pub struct ValveSimOptions {
    /// Integrator options. Its `atol` is that of q and q̇ (rad, m, rad/s,
    /// m/s; per component: the first 2n entries); its `method` RK45 (the
    /// default) or the L-stable RODAS for this stiff model (the oil's
    /// stiffness, the end-stop cushions, the orifices' laminar region; see
    /// `benches/README.md` for both side by side). Default: rtol 1e-6, atol
    /// 1e-9, `max_steps` 10⁶, other fields as [`Options::default`]. Its
    /// `state_len` and `jacobian_len` are set by the simulation.
    pub integrator: Options<HCAP>,
    /// Limits and relief events that end the run, by name
    /// ([`crate::Arm::valve_event_names`]; dead points always do). Default:
    /// none.
    pub terminal: Vec<String>,
    /// Output times (within the time span, ordered); `None`: every
    /// accepted step. Default `None`.
    pub t_eval: Option<Vec<f64>>,
    /// Whether the end-stop cushions act (as [`SimOptions::end_stops`]).
    /// Default true.
    pub end_stops: bool,
    /// Absolute tolerance of the chamber (and pump) pressures, Pa (≥ 0,
    /// and positive where rtol = 0). Default 1e-2.
    pub atol_p: f64,
    /// Absolute tolerance of the energy integrals, J (≥ 0, and positive
    /// where rtol = 0). Default 1e-6.
    pub atol_e: f64,
}

impl Default for ValveSimOptions {
    fn default() -> Self {
        ValveSimOptions {
            integrator: Options { max_steps: 1_000_000, ..Options::with_tolerances(1e-6, 1e-9) },
            terminal: Vec::new(),
            t_eval: None,
            end_stops: true,
            atol_p: 1e-2,
            atol_e: 1e-6,
        }
    }
}

/// The builders both option types share.
macro_rules! builders {
    ($ty:ident) => {
        impl $ty {
            /// Default options with tolerances rtol and (scalar) atol, the
            /// latter on q and q̇.
            pub fn with_tolerances(rtol: f64, atol: f64) -> Self {
                let d = Self::default();
                $ty { integrator: Options { rtol, atol: Atol::Scalar(atol), ..d.integrator }, ..d }
            }

            /// Makes the limit (or event) of this name terminal.
            pub fn terminal(mut self, name: &str) -> Self {
                self.terminal.push(name.to_string());
                self
            }

            /// Sets the output times.
            pub fn t_eval(mut self, t_eval: Vec<f64>) -> Self {
                self.t_eval = Some(t_eval);
                self
            }

            /// Sets the integration method.
            pub fn method(mut self, method: crate::integrate::Method) -> Self {
                self.integrator.method = method;
                self
            }
        }
    };
}
builders!(SimOptions);
builders!(ValveSimOptions);
