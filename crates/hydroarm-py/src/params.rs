//! Parameters by name: a Python dict in, a Python dict out.

use crate::errors::ParameterError;
use hydroarm::{AssemblyMode, Params};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyString};

/// Calls `$m!(field)` for every numeric field of [`Params`], in the order of
/// [`Params::numeric`].
macro_rules! numeric_fields {
    ($m:ident) => {
        $m!(l1, l10, l11, l2, l21, l22, l23, l3, l4, l5, l51, l6, l7, m1, m2, m3, m4, m5, m6, m7, g,
            theta1_min, theta1_max, d4_min, d4_max, d7_min, d7_max, dead_point_margin)
    };
}

/// The names of the assembly-mode parameters.
const MODE_FIELDS: [&str; 2] = ["loop1_mode", "loop2_mode"];

/// Every parameter name, numeric ones first, in declaration order.
pub fn names() -> Vec<&'static str> {
    let mut v: Vec<&'static str> = Params::default().numeric().iter().map(|(n, _)| *n).collect();
    v.extend(MODE_FIELDS);
    v
}

fn mode_name(m: AssemblyMode) -> &'static str {
    match m {
        AssemblyMode::Reference => "reference",
        AssemblyMode::Flipped => "flipped",
    }
}

fn parse_mode(name: &str, value: &Bound<'_, PyAny>) -> PyResult<AssemblyMode> {
    if !value.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err(format!(
            "parameter {name} must be the string 'reference' or 'flipped'"
        )));
    }
    let text: String = value.extract()?;
    match text.as_str() {
        "reference" => Ok(AssemblyMode::Reference),
        "flipped" => Ok(AssemblyMode::Flipped),
        other => Err(ParameterError::new_err(format!(
            "parameter {name} = {other:?} is invalid: must be 'reference' or 'flipped'"
        ))),
    }
}

fn parse_number(name: &str, value: &Bound<'_, PyAny>) -> PyResult<f64> {
    // bool is an int in Python; as a length or a mass it is a mistake.
    if value.is_instance_of::<PyBool>() || value.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err(format!(
            "parameter {name} must be a real number, got {}",
            value.get_type().name()?
        )));
    }
    value.extract::<f64>().map_err(|_| {
        PyTypeError::new_err(match value.get_type().name() {
            Ok(t) => format!("parameter {name} must be a real number, got {t}"),
            Err(_) => format!("parameter {name} must be a real number"),
        })
    })
}

/// The paper's parameters with `overrides` (name → value) applied. An
/// unknown name is a `ParameterError` naming it; validation is left to
/// `hydroarm::paper::arm`.
pub fn with_overrides(overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Params> {
    let mut p = Params::default();
    let Some(overrides) = overrides else { return Ok(p) };
    for (key, value) in overrides.iter() {
        let key: String = key.extract()?;
        macro_rules! set {
            ($($f:ident),*) => {
                match key.as_str() {
                    $(stringify!($f) => p.$f = parse_number(&key, &value)?,)*
                    "loop1_mode" => p.loop1_mode = parse_mode(&key, &value)?,
                    "loop2_mode" => p.loop2_mode = parse_mode(&key, &value)?,
                    other => {
                        return Err(ParameterError::new_err(format!(
                            "unknown parameter {other:?}; the parameters are: {}",
                            names().join(", ")
                        )));
                    }
                }
            };
        }
        numeric_fields!(set);
    }
    Ok(p)
}

/// The parameters as a dict: name → float, and the modes as strings.
pub fn to_dict<'py>(py: Python<'py>, p: &Params) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, value) in p.numeric() {
        d.set_item(name, value)?;
    }
    d.set_item("loop1_mode", mode_name(p.loop1_mode))?;
    d.set_item("loop2_mode", mode_name(p.loop2_mode))?;
    Ok(d)
}
