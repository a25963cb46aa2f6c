//! The Python exception classes and the one mapping from core errors to them.
//!
//! Every class subclasses `ValueError` through `HydroarmError`, so code that
//! catches `ValueError` keeps working; the message is the core error's
//! `Display` text, which names the bad value and the valid range.

use hydroarm::{Error, LoopRef, Triangle, Unreachable};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::{create_exception, PyTypeInfo};

create_exception!(
    hydroarm,
    HydroarmError,
    PyValueError,
    "Base class of every hydroarm error (a ValueError)."
);
create_exception!(
    hydroarm,
    ParameterError,
    HydroarmError,
    "A model parameter or a field of an arm description is invalid, inconsistent with the others, or unknown."
);
create_exception!(
    hydroarm,
    ParameterFileError,
    ParameterError,
    "A parameter or description file cannot be read, has an unknown extension, or does not parse."
);
create_exception!(
    hydroarm,
    InputError,
    HydroarmError,
    "An input is NaN or infinite, or an array has the wrong shape."
);
create_exception!(
    hydroarm,
    ClosureError,
    HydroarmError,
    "A loop cannot close: a stroke is outside its loop's assembly domain."
);
create_exception!(
    hydroarm,
    DeadPointError,
    ClosureError,
    "A loop is inside its dead-point margin (``|sin mu| < dead_point_margin``): rates and forces are unbounded there."
);
create_exception!(
    hydroarm,
    ReachError,
    HydroarmError,
    "An end-effector target has no inverse-kinematics solution."
);
create_exception!(
    hydroarm,
    SolverError,
    HydroarmError,
    "A numerical solve failed: Newton did not converge, a matrix is not positive definite, or a result overflowed."
);
create_exception!(
    hydroarm,
    OptionError,
    HydroarmError,
    "An integrator, simulation or inverse-kinematics option is invalid."
);
create_exception!(
    hydroarm,
    ReliefError,
    HydroarmError,
    "A motion needs a chamber pressure above its cylinder's relief pressure: the circuit cannot give it."
);

/// The exception classes by code: entry 0 is "" (no error), the others are
/// the names [`register`] gives. A row of a batch run with `errors="nan"`
/// reports its failure by code (see [`code_of`]), so that the threads
/// that compute it need no GIL.
pub const CLASS_NAMES: [&str; 11] = [
    "",
    "HydroarmError",
    "ParameterError",
    "ParameterFileError",
    "InputError",
    "ClosureError",
    "DeadPointError",
    "ReachError",
    "SolverError",
    "OptionError",
    "ReliefError",
];

/// The code (index in [`CLASS_NAMES`]) of the class a core error raises.
/// The one place where core error variants meet Python classes.
pub fn code_of(e: &Error) -> u8 {
    match e {
        Error::InvalidParameter { .. } | Error::InconsistentParameters { .. } | Error::InvalidDescription { .. } => 2,
        Error::ParameterFile(_) => 3,
        Error::NonFinite { .. } | Error::WrongLength { .. } => 4,
        Error::OutOfAssembly { .. } => 5,
        Error::DeadPoint { .. } => 6,
        Error::Unreachable { .. } => 7,
        Error::NotConverged { .. } | Error::NotPositiveDefinite { .. } | Error::NonFiniteResult { .. } => 8,
        Error::InvalidOption { .. } | Error::UnknownName { .. } => 9,
        // The core's enum is non-exhaustive: a variant added later still
        // raises a hydroarm error (a ValueError), just not a specific one.
        _ => 1,
    }
}

/// The code of [`ReliefError`] in [`CLASS_NAMES`].
pub const RELIEF_CODE: u8 = 10;

/// The exception class of a code of [`CLASS_NAMES`].
fn class_of_code(py: Python<'_>, code: u8) -> Bound<'_, pyo3::types::PyType> {
    match code {
        2 => ParameterError::type_object(py),
        3 => ParameterFileError::type_object(py),
        4 => InputError::type_object(py),
        5 => ClosureError::type_object(py),
        6 => DeadPointError::type_object(py),
        7 => ReachError::type_object(py),
        8 => SolverError::type_object(py),
        9 => OptionError::type_object(py),
        10 => ReliefError::type_object(py),
        _ => HydroarmError::type_object(py),
    }
}

fn triangle_name(t: Triangle) -> &'static str {
    match t {
        Triangle::Cylinder => "cylinder",
        Triangle::Coupler => "coupler",
    }
}

/// Maps a core error to its Python exception, carrying the core message.
/// Details that a caller may want to test without parsing the message are
/// attributes of the exception (see [`register`] for the class defaults):
/// `loop` (1-based), `loop_name`, `stroke` (the coordinate's name),
/// `value`, `triangle`, `min`, `max` for closure errors, and `sin_mu`,
/// `margin` for dead points; `name` (the parameter or the description's
/// field path) and `value` for parameter and option errors; `name`,
/// `entry` and `value` for non-finite input, `name`, `value` (the length)
/// and `expected` for a wrong length; `reason` and `target` for
/// unreachable targets.
pub fn to_pyerr(py: Python<'_>, e: Error) -> PyErr {
    to_pyerr_at(py, e, None)
}

/// As [`to_pyerr`], for entry `index` of a batch or a path: the message
/// starts with `{label} {index}: ` (label `"state"` or `"point"`) and the
/// exception's `index` attribute is set (it is `None` otherwise).
pub fn to_pyerr_at(py: Python<'_>, e: Error, at: Option<(&str, usize)>) -> PyErr {
    let index = at.map(|(_, i)| i);
    let msg = match at {
        Some((label, i)) => format!("{label} {i}: {e}"),
        None => e.to_string(),
    };
    let err = PyErr::from_type(class_of_code(py, code_of(&e)), msg);
    let value = err.value(py);
    // Setting attributes on a fresh exception instance cannot fail in
    // practice; if it did, the exception itself is still right.
    let _ = value.setattr("index", index);
    // What both closure errors carry: the loop, its stroke and the triangle.
    let set_loop = |lp: &LoopRef, stroke: &str, v: f64, triangle: Triangle| {
        let _ = value.setattr("loop", lp.number);
        let _ = value.setattr("loop_name", lp.name.as_str());
        let _ = value.setattr("stroke", stroke);
        let _ = value.setattr("value", v);
        let _ = value.setattr("triangle", triangle_name(triangle));
    };
    match &e {
        Error::OutOfAssembly { lp, triangle, stroke, value: v, min, max } => {
            set_loop(lp, stroke.as_str(), *v, *triangle);
            let _ = value.setattr("min", *min);
            let _ = value.setattr("max", *max);
        }
        Error::DeadPoint { lp, triangle, sin_mu_abs, margin, stroke, stroke_value } => {
            set_loop(lp, stroke.as_str(), *stroke_value, *triangle);
            let _ = value.setattr("sin_mu", *sin_mu_abs);
            let _ = value.setattr("margin", *margin);
        }
        Error::InvalidParameter { name, value: v, .. } | Error::InvalidOption { name, value: v, .. } => {
            let _ = value.setattr("name", *name);
            let _ = value.setattr("value", *v);
        }
        Error::InconsistentParameters { relation, lhs, .. } => {
            let _ = value.setattr("name", *relation);
            let _ = value.setattr("value", *lhs);
        }
        Error::InvalidDescription { field, value: v, .. } => {
            let _ = value.setattr("name", field.as_str());
            let _ = value.setattr("value", v.as_str());
        }
        Error::NonFinite { name, index: entry, value: v } => {
            let _ = value.setattr("name", *name);
            let _ = value.setattr("entry", *entry);
            let _ = value.setattr("value", *v);
        }
        Error::WrongLength { name, len, expected } => {
            let _ = value.setattr("name", *name);
            let _ = value.setattr("value", *len);
            let _ = value.setattr("expected", *expected);
        }
        Error::Unreachable { why, x, y, z } => {
            let _ = value.setattr("reason", reason_name(*why));
            let _ = value.setattr("target", (*x, *y, *z));
        }
        _ => {}
    }
    err
}

/// A stable, machine-readable name for why a target is unreachable.
fn reason_name(why: Unreachable) -> &'static str {
    match why {
        Unreachable::OutOfReach => "out_of_reach",
        Unreachable::StrokeLimits => "stroke_limits",
        Unreachable::SlewRange => "slew_range",
        Unreachable::AssemblyMode => "assembly_mode",
        Unreachable::OnSlewAxis => "on_slew_axis",
        Unreachable::OffPlane => "off_plane",
        Unreachable::NotConverged => "not_converged",
    }
}

/// The attributes each class carries, with their class-level default
/// `None`: an exception raised by the Python layer (a shape check) has
/// them too.
const ATTRIBUTES: [(&str, &[&str]); 6] = [
    ("HydroarmError", &["index"]),
    ("ParameterError", &["name", "value"]),
    ("InputError", &["name", "entry", "value", "expected"]),
    ("ClosureError", &["loop", "loop_name", "stroke", "value", "triangle", "min", "max", "sin_mu", "margin"]),
    ("ReachError", &["reason", "target"]),
    ("ReliefError", &["cylinder", "chamber", "pressure", "relief"]),
];

/// Registers the exception classes in the module, with their attributes'
/// class-level defaults.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    // Each class under its name in CLASS_NAMES (code 1: HydroarmError).
    for (code, name) in (1u8..).zip(&CLASS_NAMES[1..]) {
        m.add(*name, class_of_code(py, code))?;
    }
    for (class, attrs) in ATTRIBUTES {
        let ty = m.getattr(class)?;
        for a in attrs {
            ty.setattr(*a, py.None())?;
        }
    }
    Ok(())
}
