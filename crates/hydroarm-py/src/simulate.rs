//! `Arm.simulate`: a force law that is a Python callable or a built-in
//! profile, options from keyword arguments, the result as a dict of arrays.
//!
//! A Python callable runs with the GIL held (it is Python); a built-in
//! profile runs with the GIL released. An exception raised by the callable
//! ends the run and is re-raised unchanged, as the same exception object.

use crate::errors::{to_pyerr, InputError};
use hydroarm::integrate::{Atol, Options};
use hydroarm::simulate::{Limit, SimOptions, SimStatus, Simulation};
use hydroarm::{Arm, Vector3};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use std::convert::Infallible;

/// Names of the built-in force profiles.
pub const PROFILES: [&str; 2] = ["paper", "zero"];

/// Every limit name, in the core's event order.
pub fn limit_names() -> Vec<&'static str> {
    Limit::ALL.iter().map(|l| l.name()).collect()
}

/// The options of one run, as the Python wrapper passes them.
pub struct RunOptions {
    pub rtol: f64,
    pub atol: Vec<f64>,
    pub t_eval: Option<Vec<f64>>,
    pub terminal: Vec<String>,
    pub max_step: f64,
    pub min_step: f64,
    pub first_step: Option<f64>,
    pub max_steps: usize,
    pub fixed_step: Option<f64>,
}

fn sim_options(o: RunOptions) -> PyResult<SimOptions> {
    let atol = match o.atol.as_slice() {
        [a] => Atol::Scalar(*a),
        v if v.len() == 6 => Atol::PerComponent(hydroarm::nalgebra::SVector::<f64, 6>::from_row_slice(v)),
        v => {
            return Err(InputError::new_err(format!(
                "atol must be a number or 6 numbers (one per component of (q, qd)), got {}",
                v.len()
            )));
        }
    };
    let integrator = Options {
        rtol: o.rtol,
        atol,
        first_step: o.first_step,
        max_step: o.max_step,
        min_step: o.min_step,
        max_steps: o.max_steps,
        fixed_step: o.fixed_step,
        ..Options::default()
    };
    let mut opts = SimOptions { integrator, t_eval: o.t_eval, ..SimOptions::default() };
    for name in &o.terminal {
        match Limit::STROKES.iter().find(|l| l.name() == name) {
            Some(&l) => opts = opts.terminal(l),
            None if Limit::ALL.iter().any(|l| l.name() == name) => {} // dead points always are
            None => {
                let names: Vec<&str> = Limit::STROKES.iter().map(|l| l.name()).collect();
                return Err(crate::errors::OptionError::new_err(format!(
                    "terminal: unknown limit {name:?}; the limits are: {}",
                    names.join(", ")
                )));
            }
        }
    }
    Ok(opts)
}

/// Converts what a force callable returned into τq.
fn force_from(obj: &Bound<'_, PyAny>) -> PyResult<Vector3> {
    // A contiguous float64 array is read directly; anything else goes
    // through the sequence protocol.
    if let Ok(a) = obj.extract::<PyReadonlyArray1<'_, f64>>()
        && let Ok(s) = a.as_slice()
        && s.len() == 3
    {
        return Ok(Vector3::from_row_slice(s));
    }
    if obj.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err("tau(t, q, qd) must return 3 numbers (tau1, F4, F7), got a str"));
    }
    match obj.extract::<Vec<f64>>() {
        Ok(v) if v.len() == 3 => Ok(Vector3::from_row_slice(&v)),
        Ok(v) => Err(InputError::new_err(format!(
            "tau(t, q, qd) must return 3 numbers (tau1 N·m, F4 N, F7 N), got {}",
            v.len()
        ))),
        Err(_) => Err(PyTypeError::new_err(format!(
            "tau(t, q, qd) must return 3 numbers (tau1 N·m, F4 N, F7 N), got {}",
            obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into())
        ))),
    }
}

fn status_name<E>(s: &SimStatus<E>) -> &'static str {
    match s {
        SimStatus::Completed => "completed",
        SimStatus::Stopped { .. } => "stopped",
        SimStatus::ForceLawFailed { .. } => "force_law_failed",
        SimStatus::NonFiniteForce { .. } => "non_finite_force",
        SimStatus::ModelFailed { .. } => "model_failed",
        SimStatus::NonFiniteDerivative { .. } => "non_finite_derivative",
        SimStatus::StepUnderflow { .. } => "step_underflow",
        SimStatus::MaxStepsExceeded { .. } => "max_steps_exceeded",
    }
}

fn rows<'py>(py: Python<'py>, v: &[Vector3]) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let flat: Vec<f64> = v.iter().flat_map(|x| x.iter().copied()).collect();
    PyArray1::from_vec(py, flat).reshape([v.len(), 3])
}

/// The result as a dict (the Python wrapper builds its `Simulation`).
fn to_dict<'py, E: std::fmt::Display>(py: Python<'py>, sim: &Simulation<E>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", PyArray1::from_slice(py, &sim.t))?;
    d.set_item("q", rows(py, &sim.q)?)?;
    d.set_item("qd", rows(py, &sim.qd)?)?;
    let e: Vec<f64> = sim.energy.iter().flat_map(|e| [e.kinetic, e.potential, e.total]).collect();
    d.set_item("energy", PyArray1::from_vec(py, e).reshape([sim.energy.len(), 3])?)?;
    d.set_item("residual", PyArray1::from_slice(py, &sim.residual))?;
    let crossings = PyList::empty(py);
    for c in &sim.crossings {
        crossings.append((
            c.limit.name(),
            c.t,
            c.direction as i32,
            PyArray1::from_slice(py, c.q.as_slice()),
            PyArray1::from_slice(py, c.qd.as_slice()),
        ))?;
    }
    d.set_item("crossings", crossings)?;
    d.set_item("status", status_name(&sim.status))?;
    d.set_item("success", sim.status.is_success())?;
    d.set_item("message", sim.status.to_string())?;
    match &sim.status {
        SimStatus::Stopped { limit, t } => {
            d.set_item("event", limit.name())?;
            d.set_item("t_event", *t)?;
        }
        _ => {
            d.set_item("event", py.None())?;
            d.set_item("t_event", py.None())?;
        }
    }
    d.set_item("t_final", sim.t_final)?;
    d.set_item("q_final", PyArray1::from_slice(py, sim.q_final.as_slice()))?;
    d.set_item("qd_final", PyArray1::from_slice(py, sim.qd_final.as_slice()))?;
    d.set_item("nfev", sim.nfev)?;
    d.set_item("n_accepted", sim.n_accepted)?;
    d.set_item("n_rejected", sim.n_rejected)?;
    Ok(d)
}

/// Runs one simulation. `tau` is a callable `tau(t, q, qd)` or the name of
/// a built-in profile ([`PROFILES`]).
pub fn run<'py>(
    py: Python<'py>,
    arm: &Arm,
    q0: Vector3,
    qd0: Vector3,
    t_span: (f64, f64),
    tau: &Bound<'py, PyAny>,
    options: RunOptions,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = sim_options(options)?;
    if let Ok(name) = tau.cast::<PyString>() {
        let name = name.to_string();
        let law: fn(f64, &Vector3, &Vector3) -> Result<Vector3, Infallible> = match name.as_str() {
            "paper" => hydroarm::simulate::paper_forces,
            "zero" => |_, _, _| Ok(Vector3::zeros()),
            other => {
                return Err(crate::errors::OptionError::new_err(format!(
                    "tau: unknown force profile {other:?}; the profiles are: {}",
                    PROFILES.join(", ")
                )));
            }
        };
        let sim = py.detach(|| arm.simulate(law, t_span, q0, qd0, &opts)).map_err(|e| to_pyerr(py, e))?;
        return to_dict(py, &sim);
    }
    if !tau.is_callable() {
        return Err(PyTypeError::new_err(format!(
            "tau must be a callable tau(t, q, qd) -> (tau1, F4, F7) or one of {PROFILES:?}, got {}",
            tau.get_type().name()?
        )));
    }
    // The callable's exception, kept to re-raise as it is.
    let mut raised: Option<PyErr> = None;
    let law = |t: f64, q: &Vector3, qd: &Vector3| -> Result<Vector3, Displayed> {
        let call = || -> PyResult<Vector3> {
            let q = PyArray1::from_slice(py, q.as_slice());
            let qd = PyArray1::from_slice(py, qd.as_slice());
            force_from(&tau.call1((t, q, qd))?)
        };
        call().map_err(|e| {
            let text = e.to_string();
            raised = Some(e);
            Displayed(text)
        })
    };
    let sim = arm.simulate(law, t_span, q0, qd0, &opts).map_err(|e| to_pyerr(py, e))?;
    if let SimStatus::ForceLawFailed { .. } = sim.status
        && let Some(e) = raised
    {
        return Err(e);
    }
    to_dict(py, &sim)
}

/// A force-law error as the core sees it: its text (the Python exception
/// itself is kept aside and re-raised).
struct Displayed(String);

impl std::fmt::Display for Displayed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
