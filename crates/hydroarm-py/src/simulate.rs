//! `Arm.simulate`: a force law that is a Python callable, a built-in
//! profile or a constant; options from keyword arguments (`options`); the
//! result as a dict of arrays.
//!
//! A Python callable runs with the GIL held (it is Python); a built-in
//! profile or a constant runs with the GIL released. An exception raised by
//! the callable ends the run and is re-raised unchanged, as the same
//! exception object.

use crate::errors::{to_pyerr, InputError, OptionError};
use hydroarm::simulate::{Crossing, SimOptions, SimStatus, Simulation};
use hydroarm::{Arm, Coords};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

/// A force law of the core that runs without the GIL, by name; stated in
/// the coordinates `coordinates`, so only an arm with those takes it.
pub struct NamedLaw {
    /// The profile's name (a value of `tau`).
    pub name: &'static str,
    /// What it is, for the error that refuses it.
    pub what: &'static str,
    /// The coordinate names it is stated in.
    pub coordinates: &'static [&'static str],
    /// τq at (t, q, q̇).
    pub law: fn(f64, &Coords, &Coords) -> Coords,
}

/// The profiles every arm takes: zero, and the gravity forces at q0 held
/// constant.
const GENERAL_PROFILES: [&str; 2] = ["zero", "hold"];

/// Names of the built-in force profiles: the named laws, then the general ones.
pub fn profiles() -> Vec<&'static str> {
    crate::FORCE_LAWS.iter().map(|l| l.name).chain(GENERAL_PROFILES).collect()
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into())
}

/// Converts what a force callable returned into τq (n numbers).
fn force_from(obj: &Bound<'_, PyAny>, n: usize, what: &str) -> PyResult<Coords> {
    // A contiguous float64 array is read directly; anything else goes
    // through the sequence protocol.
    if let Ok(a) = obj.extract::<PyReadonlyArray1<'_, f64>>()
        && let Ok(s) = a.as_slice()
        && s.len() == n
    {
        return Ok(Coords::from_slice(s).unwrap_or(Coords::zeros(0)));
    }
    if obj.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err(format!("tau(t, q, qd) must return {n} numbers ({what}), got a str")));
    }
    match obj.extract::<Vec<f64>>() {
        Ok(v) if v.len() == n => Ok(Coords::from_slice(&v).unwrap_or(Coords::zeros(0))),
        Ok(v) => Err(InputError::new_err(format!(
            "tau(t, q, qd) must return {n} numbers ({what}), got {}",
            v.len()
        ))),
        Err(_) => Err(PyTypeError::new_err(format!(
            "tau(t, q, qd) must return {n} numbers ({what}), got {}",
            type_name(obj)
        ))),
    }
}

pub(crate) fn status_name<E>(s: &SimStatus<E>) -> &'static str {
    match s {
        SimStatus::Completed => "completed",
        SimStatus::Stopped { .. } => "stopped",
        SimStatus::ForceLawFailed { .. } => "force_law_failed",
        SimStatus::NonFiniteForce { .. } => "non_finite_force",
        SimStatus::ModelFailed { .. } => "model_failed",
        SimStatus::NonFiniteDerivative { .. } => "non_finite_derivative",
        SimStatus::StepUnderflow { .. } => "step_underflow",
        SimStatus::MaxStepsExceeded { .. } => "max_steps_exceeded",
        SimStatus::Stiff { .. } => "stiff",
    }
}

fn rows<'py>(py: Python<'py>, v: &[Coords], n: usize) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let flat: Vec<f64> = v.iter().flat_map(|x| x.iter().copied()).collect();
    PyArray1::from_vec(py, flat).reshape([v.len(), n])
}

/// How a run ended, into its result dict `d`: `crossings` (tuples name, t,
/// direction, q, q̇), `status`, `success`, `message`, `event`, `t_event`.
/// The same for a force-driven and a valve-driven run.
pub(crate) fn put_outcome<E: std::fmt::Display>(d: &Bound<'_, PyDict>, crossings: &[Crossing], status: &SimStatus<E>) -> PyResult<()> {
    let py = d.py();
    let list = PyList::empty(py);
    for c in crossings {
        list.append((c.name.as_str(), c.t, c.direction as i32, PyArray1::from_slice(py, &c.q), PyArray1::from_slice(py, &c.qd)))?;
    }
    d.set_item("crossings", list)?;
    d.set_item("status", status_name(status))?;
    d.set_item("success", status.is_success())?;
    d.set_item("message", status.to_string())?;
    let (event, t_event) = match status {
        SimStatus::Stopped { name, t, .. } => (Some(name.as_str()), Some(*t)),
        _ => (None, None),
    };
    d.set_item("event", event)?;
    d.set_item("t_event", t_event)
}

/// The result as a dict (the Python wrapper builds its `Simulation`).
fn to_dict<'py, E: std::fmt::Display>(py: Python<'py>, arm: &Arm, sim: &Simulation<E>) -> PyResult<Bound<'py, PyDict>> {
    let n = arm.n();
    let d = PyDict::new(py);
    d.set_item("t", PyArray1::from_slice(py, &sim.t))?;
    d.set_item("q", rows(py, &sim.q, n)?)?;
    d.set_item("qd", rows(py, &sim.qd, n)?)?;
    let e: Vec<f64> = sim.energy.iter().flat_map(|e| [e.kinetic, e.potential, e.total]).collect();
    d.set_item("energy", PyArray1::from_vec(py, e).reshape([sim.energy.len(), 3])?)?;
    d.set_item("residual", PyArray1::from_slice(py, &sim.residual))?;
    put_outcome(&d, &sim.crossings, &sim.status)?;
    d.set_item("t_final", sim.t_final)?;
    d.set_item("q_final", PyArray1::from_slice(py, &sim.q_final))?;
    d.set_item("qd_final", PyArray1::from_slice(py, &sim.qd_final))?;
    d.set_item("nfev", sim.nfev)?;
    d.set_item("n_accepted", sim.n_accepted)?;
    d.set_item("n_rejected", sim.n_rejected)?;
    d.set_item("switched_at", sim.switched_at)?;
    d.set_item("end_stops", sim.end_stops)?;
    if sim.end_stops {
        d.set_item("end_stop_forces", rows(py, &sim.end_stop_forces(arm), arm.links())?)?;
    } else {
        d.set_item("end_stop_forces", py.None())?;
    }
    Ok(d)
}

/// A force law that runs without the GIL.
enum Builtin {
    Named(&'static NamedLaw),
    Zero,
    /// The gravity forces at q0; computed on the first call, after the
    /// core has validated q0 (so that a bad q0 is reported as q0).
    Hold,
    Constant(Coords),
}

/// The built-in force law `tau` names, or an error naming the profiles.
fn profile(arm: &Arm, name: &str) -> PyResult<Builtin> {
    let what = arm.coordinate_names().join(", ");
    if let Some(l) = crate::FORCE_LAWS.iter().find(|l| l.name == name) {
        if arm.coordinate_names().iter().map(String::as_str).ne(l.coordinates.iter().copied()) {
            return Err(OptionError::new_err(format!(
                "tau: the force profile {name:?} is {}; this arm's coordinates are ({what})",
                l.what
            )));
        }
        return Ok(Builtin::Named(l));
    }
    match name {
        "zero" => Ok(Builtin::Zero),
        "hold" => Ok(Builtin::Hold),
        other => Err(OptionError::new_err(format!(
            "tau: unknown force profile {other:?}; the profiles are: {}",
            profiles().join(", ")
        ))),
    }
}

/// `tau` as n constant forces, if it is an array.
fn constant(arm: &Arm, tau: &Bound<'_, PyAny>) -> PyResult<Option<Builtin>> {
    let n = arm.n();
    let Ok(a) = tau.extract::<PyReadonlyArray1<'_, f64>>() else { return Ok(None) };
    let v = a.as_array().to_vec();
    if v.len() != n {
        let what = arm.coordinate_names().join(", ");
        return Err(InputError::new_err(format!("tau must have shape ({n},) ({what}), got ({},)", v.len())));
    }
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        // As Python prints it ("nan"), like the other checks of Python input.
        let x = if x.is_nan() { "nan".to_string() } else { x.to_string() };
        return Err(InputError::new_err(format!("input tau[{i}] = {x} is not finite")));
    }
    Ok(Some(Builtin::Constant(Coords::from_slice(&v).unwrap_or(Coords::zeros(0)))))
}

/// Runs one simulation. `tau` is a callable `tau(t, q, qd)`, the name of a
/// built-in profile ([`profiles`]) or a float64 array of n constant forces;
/// `options` are the keyword options (`crate::options::sim_options`).
pub fn run<'py>(
    py: Python<'py>,
    arm: &Arm,
    q0: &[f64],
    qd0: &[f64],
    t_span: (f64, f64),
    tau: &Bound<'py, PyAny>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let n = arm.n();
    let opts: SimOptions = crate::options::sim_options(arm, crate::options::Keywords::new(options)?)?;
    let what = arm.coordinate_names().join(", ");
    let builtin = match tau.cast::<PyString>() {
        Ok(name) => Some(profile(arm, &name.to_string())?),
        Err(_) => constant(arm, tau)?,
    };
    if let Some(b) = builtin {
        let sim = py
            .detach(|| {
                let mut hold: Option<Coords> = None;
                let law = |t: f64, q: &Coords, qd: &Coords| -> Result<Coords, hydroarm::Error> {
                    match &b {
                        Builtin::Named(l) => Ok((l.law)(t, q, qd)),
                        Builtin::Zero => Ok(Coords::zeros(n)),
                        Builtin::Constant(c) => Ok(*c),
                        Builtin::Hold => match hold {
                            Some(h) => Ok(h),
                            None => {
                                let h = arm.gravity(q0)?;
                                hold = Some(h);
                                Ok(h)
                            }
                        },
                    }
                };
                arm.simulate(law, t_span, q0, qd0, &opts)
            })
            .map_err(|e| to_pyerr(py, e))?;
        return to_dict(py, arm, &sim);
    }
    if !tau.is_callable() {
        return Err(PyTypeError::new_err(format!(
            "tau must be a callable tau(t, q, qd) -> ({what}) forces, one of {:?}, or {n} constant forces, got {}",
            profiles(),
            type_name(tau)
        )));
    }
    // The callable's exception, kept to re-raise as it is.
    let mut raised: Option<PyErr> = None;
    let law = |t: f64, q: &Coords, qd: &Coords| -> Result<Coords, Displayed> {
        let call = || -> PyResult<Coords> {
            let q = PyArray1::from_slice(py, q);
            let qd = PyArray1::from_slice(py, qd);
            force_from(&tau.call1((t, q, qd))?, n, &what)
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
    to_dict(py, arm, &sim)
}

/// A force-law error as the core sees it: its text (the Python exception
/// itself is kept aside and re-raised).
pub(crate) struct Displayed(pub(crate) String);

impl std::fmt::Display for Displayed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
