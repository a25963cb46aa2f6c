//! Keyword options of the simulations: a Python dict in, the core's option
//! structs out.
//!
//! The core's structs are the one source of every default
//! (`SimOptions::default()`, `ValveSimOptions::default()`) and of every
//! check on a value (the integrator validates its options when it starts):
//! an option that is absent or `None` keeps the core's default, one that is
//! given overrides it. [`sim_defaults`] and [`valve_sim_defaults`] show the
//! defaults to Python, so that what the package documents is tested
//! against the core.

use crate::errors::{InputError, OptionError};
use hydroarm::integrate::{Atol, Method};
use hydroarm::simulate::{SimOptions, State};
use hydroarm::{Arm, ValveSimOptions};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyString};

/// The names of the integrators, and the core's methods.
pub const METHODS: [(&str, Method); 3] = [("RK45", Method::Rk45), ("RODAS", Method::Rodas4), ("auto", Method::Auto)];

/// The core's method for a name of [`METHODS`].
pub fn method(name: &str) -> PyResult<Method> {
    METHODS.iter().find(|(n, _)| *n == name).map(|(_, m)| *m).ok_or_else(|| {
        let names: Vec<&str> = METHODS.iter().map(|(n, _)| *n).collect();
        OptionError::new_err(format!("method: unknown integrator {name:?}; the methods are: {}", names.join(", ")))
    })
}

fn method_name(m: Method) -> &'static str {
    METHODS.iter().find(|(_, x)| *x == m).map_or("?", |(n, _)| n)
}

/// The keyword options of one call, taken one by one; what is left at the
/// end is an unknown option.
pub struct Keywords<'py> {
    given: Vec<(String, Bound<'py, PyAny>)>,
}

impl<'py> Keywords<'py> {
    /// The options of `kwargs`, those that are `None` left out (they keep the
    /// core's default).
    pub fn new(kwargs: Option<&Bound<'py, PyDict>>) -> PyResult<Self> {
        let mut given = Vec::new();
        if let Some(d) = kwargs {
            for (k, v) in d.iter() {
                if !v.is_none() {
                    given.push((k.extract::<String>()?, v));
                }
            }
        }
        Ok(Keywords { given })
    }

    /// Removes and returns option `name`, if given.
    pub fn take(&mut self, name: &str) -> Option<Bound<'py, PyAny>> {
        let i = self.given.iter().position(|(k, _)| k == name)?;
        Some(self.given.swap_remove(i).1)
    }

    /// Option `name` as a number.
    pub fn number(&mut self, name: &str) -> PyResult<Option<f64>> {
        self.take(name)
            .map(|v| {
                if v.is_instance_of::<PyBool>() || v.is_instance_of::<PyString>() {
                    return Err(type_error(name, "a number", &v));
                }
                v.extract::<f64>().map_err(|_| type_error(name, "a number", &v))
            })
            .transpose()
    }

    /// Option `name` as a count (an integer ≥ 0).
    pub fn count(&mut self, name: &str) -> PyResult<Option<usize>> {
        self.take(name)
            .map(|v| {
                if v.is_instance_of::<PyBool>() {
                    return Err(type_error(name, "an integer ≥ 0", &v));
                }
                v.extract::<usize>().map_err(|_| match v.extract::<i64>() {
                    Ok(i) => OptionError::new_err(format!("{name} = {i} is invalid: must be an integer ≥ 1")),
                    Err(_) => type_error(name, "an integer ≥ 1", &v),
                })
            })
            .transpose()
    }

    /// Option `name` as a flag.
    pub fn flag(&mut self, name: &str) -> PyResult<Option<bool>> {
        self.take(name).map(|v| v.is_truthy()).transpose()
    }

    /// Option `t_eval`: a 1-D sequence of times.
    pub fn times(&mut self) -> PyResult<Option<Vec<f64>>> {
        self.take("t_eval")
            .map(|v| {
                if v.getattr("ndim").and_then(|d| d.extract::<usize>()).is_ok_and(|d| d != 1) {
                    return Err(InputError::new_err("t_eval must be a 1-D array of times"));
                }
                v.extract::<Vec<f64>>().map_err(|_| InputError::new_err("t_eval must be a 1-D array of times"))
            })
            .transpose()
    }

    /// Option `method`: a name of [`METHODS`].
    pub fn method(&mut self) -> PyResult<Option<Method>> {
        self.take("method")
            .map(|v| method(&v.extract::<String>().map_err(|_| type_error("method", "a name", &v))?))
            .transpose()
    }

    /// Option `terminal`: `True` (every name of `every`), `False`, a name or
    /// a sequence of names. The names are checked by the core.
    pub fn terminal(&mut self, every: &[String]) -> PyResult<Option<Vec<String>>> {
        self.take("terminal")
            .map(|v| {
                if v.is_instance_of::<PyBool>() {
                    return Ok(if v.is_truthy()? { every.to_vec() } else { Vec::new() });
                }
                if let Ok(s) = v.cast::<PyString>() {
                    return Ok(vec![s.to_string()]);
                }
                v.extract::<Vec<String>>().map_err(|_| type_error("terminal", "True, False, a name or a list of names", &v))
            })
            .transpose()
    }

    /// Refuses an option the call does not take, naming what it takes.
    pub fn refuse(&mut self, name: &str, why: &str) -> PyResult<()> {
        match self.take(name) {
            Some(_) => Err(OptionError::new_err(format!("{name} {why}"))),
            None => Ok(()),
        }
    }

    /// An error for the first option left over.
    pub fn finish(self, known: &str) -> PyResult<()> {
        match self.given.first() {
            Some((k, _)) => Err(OptionError::new_err(format!("unknown option {k:?}; the options are: {known}"))),
            None => Ok(()),
        }
    }
}

fn type_error(name: &str, what: &str, v: &Bound<'_, PyAny>) -> PyErr {
    let t = v.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into());
    PyTypeError::new_err(format!("{name} must be {what}, got {t}"))
}

const SIM_OPTIONS: &str = "rtol, atol, t_eval, terminal, max_step, min_step, first_step, max_steps, fixed_step, end_stops, method";

/// The options of a force-driven run: the core's defaults, overridden by
/// what `kw` gives. `terminal=True` means every slew and stroke limit.
pub fn sim_options(arm: &Arm, mut kw: Keywords<'_>) -> PyResult<SimOptions> {
    let mut o = SimOptions::default();
    let i = &mut o.integrator;
    if let Some(v) = kw.number("rtol")? {
        i.rtol = v;
    }
    if let Some(v) = kw.take("atol") {
        i.atol = atol(&v, 2 * arm.n())?;
    }
    if let Some(v) = kw.number("max_step")? {
        i.max_step = v;
    }
    if let Some(v) = kw.number("min_step")? {
        i.min_step = v;
    }
    if let Some(v) = kw.number("first_step")? {
        i.first_step = Some(v);
    }
    if let Some(v) = kw.count("max_steps")? {
        i.max_steps = v;
    }
    if let Some(v) = kw.number("fixed_step")? {
        i.fixed_step = Some(v);
    }
    if let Some(m) = kw.method()? {
        i.method = m;
    }
    if let Some(v) = kw.flag("end_stops")? {
        o.end_stops = v;
    }
    o.t_eval = kw.times()?;
    let names = arm.limit_names();
    let strokes = &names[..names.len() - arm.links()];
    if let Some(t) = kw.terminal(strokes)? {
        // A dead point always ends a run, so naming one is allowed and
        // changes nothing.
        if let Some(bad) = t.iter().find(|n| !names.contains(n)) {
            return Err(OptionError::new_err(format!(
                "terminal: unknown limit {bad:?}; the limits are: {}",
                strokes.join(", ")
            )));
        }
        o.terminal = t;
    }
    kw.finish(SIM_OPTIONS)?;
    Ok(o)
}

/// `atol` of a force-driven run: a number or `len` numbers.
fn atol(v: &Bound<'_, PyAny>, len: usize) -> PyResult<Atol<{ 2 * hydroarm::MAX_COORDS }>> {
    if let Ok(a) = v.extract::<f64>()
        && !v.is_instance_of::<PyBool>()
    {
        return Ok(Atol::Scalar(a));
    }
    let values: Vec<f64> = v.extract().map_err(|_| type_error("atol", "a number or a sequence of numbers", v))?;
    match values.as_slice() {
        [a] => Ok(Atol::Scalar(*a)),
        s if s.len() == len => {
            // The state vector has a fixed capacity; components past 2n are
            // padding, left out of the error norm (`state_len`).
            let mut full = State::repeat(1.0);
            full.as_mut_slice()[..len].copy_from_slice(s);
            Ok(Atol::PerComponent(full))
        }
        s => Err(InputError::new_err(format!(
            "atol must be a number or {len} numbers (one per component of (q, qd)), got {}",
            s.len()
        ))),
    }
}

const VALVE_OPTIONS: &str = "rtol, atol, t_eval, terminal, max_step, max_steps, end_stops, method";

/// The options of a valve-driven run: the core's defaults, overridden by
/// what `kw` gives. `terminal=True` means every event of `every`.
pub fn valve_sim_options(mut kw: Keywords<'_>, every: &[String]) -> PyResult<ValveSimOptions> {
    for name in ["min_step", "first_step", "fixed_step"] {
        kw.refuse(name, "is an option of the force-driven simulation only; a valve-driven run takes max_step")?;
    }
    let mut o = ValveSimOptions::default();
    // The integrator's atol is the one on q and q̇; pressures and energy
    // integrals have theirs beside it.
    let mut atol_q = scalar(&o.integrator.atol);
    if let Some(v) = kw.number("rtol")? {
        o.integrator.rtol = v;
    }
    if let Some(v) = kw.take("atol") {
        if let Ok(d) = v.cast::<PyDict>() {
            for (key, value) in d.iter() {
                let key: String = key.extract()?;
                let slot = match key.as_str() {
                    "q" => &mut atol_q,
                    "p" => &mut o.atol_p,
                    "e" => &mut o.atol_e,
                    other => {
                        return Err(OptionError::new_err(format!(
                            "atol: unknown key '{other}'; a valve-driven run's atol keys are 'q' (on q and qd), \
                             'p' (pressures, Pa) and 'e' (energy integrals, J)"
                        )));
                    }
                };
                *slot = value.extract().map_err(|_| type_error(&format!("atol[{key:?}]"), "a number", &value))?;
            }
        } else {
            atol_q = v.extract().map_err(|_| {
                InputError::new_err("atol of a valve-driven run must be a number (on q and qd) or a dict with keys 'q', 'p', 'e'")
            })?;
        }
    }
    o.integrator.atol = Atol::Scalar(atol_q);
    if let Some(v) = kw.number("max_step")? {
        o.integrator.max_step = v;
    }
    if let Some(v) = kw.count("max_steps")? {
        o.integrator.max_steps = v;
    }
    if let Some(m) = kw.method()? {
        o.integrator.method = m;
    }
    if let Some(v) = kw.flag("end_stops")? {
        o.end_stops = v;
    }
    o.t_eval = kw.times()?;
    if let Some(t) = kw.terminal(every)? {
        o.terminal = t;
    }
    kw.finish(VALVE_OPTIONS)?;
    Ok(o)
}

/// The core's defaults of a force-driven run, as a dict: `rtol`, `atol`,
/// `max_step`, `min_step`, `first_step`, `max_steps`, `fixed_step`,
/// `end_stops`, `method`.
#[pyfunction]
pub fn sim_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let o = SimOptions::default();
    let i = &o.integrator;
    let d = PyDict::new(py);
    d.set_item("rtol", i.rtol)?;
    match i.atol {
        Atol::Scalar(a) => d.set_item("atol", a)?,
        Atol::PerComponent(v) => d.set_item("atol", v.as_slice().to_vec())?,
    }
    d.set_item("max_step", i.max_step)?;
    d.set_item("min_step", i.min_step)?;
    d.set_item("first_step", i.first_step)?;
    d.set_item("max_steps", i.max_steps)?;
    d.set_item("fixed_step", i.fixed_step)?;
    d.set_item("end_stops", o.end_stops)?;
    d.set_item("method", method_name(i.method))?;
    Ok(d)
}

/// The core's defaults of a valve-driven run, as a dict: `rtol`, `atol`
/// (a dict `q`, `p`, `e`), `max_step`, `max_steps`, `end_stops`, `method`.
#[pyfunction]
pub fn valve_sim_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let o = ValveSimOptions::default();
    let d = PyDict::new(py);
    d.set_item("rtol", o.integrator.rtol)?;
    let atol = PyDict::new(py);
    atol.set_item("q", scalar(&o.integrator.atol))?;
    atol.set_item("p", o.atol_p)?;
    atol.set_item("e", o.atol_e)?;
    d.set_item("atol", atol)?;
    d.set_item("max_step", o.integrator.max_step)?;
    d.set_item("max_steps", o.integrator.max_steps)?;
    d.set_item("end_stops", o.end_stops)?;
    d.set_item("method", method_name(o.integrator.method))?;
    Ok(d)
}

/// The scalar of an atol (the first component of a per-component one).
fn scalar<const N: usize>(a: &Atol<N>) -> f64 {
    match a {
        Atol::Scalar(a) => *a,
        Atol::PerComponent(v) => v[0],
    }
}
