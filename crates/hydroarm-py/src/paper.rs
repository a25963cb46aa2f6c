//! The paper's arm as an adapter: its flat parameters (build, read, save),
//! its force law as a built-in profile, and its inputs (docs/model.md §6.2,
//! §9) as functions of time, over arrays of t.
//!
//! Every call of the core's flat-parameter API from the binding is here
//! (and in `params`, which converts them): `hydroarm::paper::*`
//! (`arm`, `Params::of`, `Params::save`, `Params::to_toml_string`,
//! `Params::to_json_string`, `force_law`, the inputs).

use crate::arm::PyArm;
use crate::batch::{self, Batch, Input, OnError};
use crate::errors::{to_pyerr, ParameterError};
use crate::params;
use crate::simulate::NamedLaw;
use hydroarm::{paper, Arm, Error, Params};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

type Array<'py> = Batch<'py>;

/// The paper's forces of its forward-dynamics case, the force profile
/// `"paper"` of `simulate` (the paper's coordinates only).
pub const FORCE_LAW: NamedLaw = NamedLaw {
    name: "paper",
    what: "the paper's (theta1, d4, d7) forces",
    coordinates: &["theta1", "d4", "d7"],
    law: |t, q, qd| match paper::force_law(t, q, qd) {
        Ok(f) => f,
        Err(never) => match never {},
    },
};

/// The paper's arm with flat parameters overridden by name.
#[pyfunction]
#[pyo3(signature = (**overrides))]
pub fn paper_arm(py: Python<'_>, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<PyArm> {
    PyArm::build(py, paper::arm(&params::with_overrides(overrides)?))
}

/// The flat parameters of an arm, or a ParameterError for an arm of a
/// description.
fn flat(arm: &PyArm) -> PyResult<Params> {
    let a = arm.core();
    Params::of(a).ok_or_else(|| {
        ParameterError::new_err(format!("arm {:?} is a description, not the paper's flat parameters", a.description().name))
    })
}

/// The flat parameters as a dict, or None for an arm not built from them.
#[pyfunction]
pub fn paper_params<'py>(py: Python<'py>, arm: &PyArm) -> PyResult<Option<Bound<'py, PyDict>>> {
    Params::of(arm.core()).map(|p| params::to_dict(py, &p)).transpose()
}

/// Every flat parameter name.
#[pyfunction]
pub fn paper_param_names() -> Vec<&'static str> {
    params::names()
}

/// Saves the flat parameters to a `.toml` or `.json` file.
#[pyfunction]
pub fn paper_save_params(py: Python<'_>, arm: &PyArm, path: PathBuf) -> PyResult<()> {
    flat(arm)?.save(&path).map_err(|e| to_pyerr(py, e))
}

/// The flat parameters as TOML text.
#[pyfunction]
pub fn paper_params_toml(py: Python<'_>, arm: &PyArm) -> PyResult<String> {
    flat(arm)?.to_toml_string().map_err(|e| to_pyerr(py, e))
}

/// The flat parameters as JSON text.
#[pyfunction]
pub fn paper_params_json(py: Python<'_>, arm: &PyArm) -> PyResult<String> {
    flat(arm)?.to_json_string().map_err(|e| to_pyerr(py, e))
}

/// Whether two arms with equal descriptions are the same arm: equal flat
/// parameters where both have them.
pub fn same_params(a: &Arm, b: &Arm) -> bool {
    match (Params::of(a), Params::of(b)) {
        (Some(p), Some(q)) => p == q,
        _ => true,
    }
}

fn time(v: &batch::View<'_>, i: usize) -> hydroarm::Result<f64> {
    let t = v.row(i)[0];
    if t.is_finite() { Ok(t) } else { Err(Error::NonFinite { name: "t", index: 0, value: t }) }
}

/// (q, q̇, q̈) of the forward-kinematics case, flattened: (9,) or (N, 9).
#[pyfunction]
pub fn paper_fk_inputs<'py>(py: Python<'py>, t: &Bound<'py, PyAny>) -> Array<'py> {
    let t = Input::new(t, "t", 1)?;
    batch::run(py, "fk_inputs", &[&t], &[9], OnError::Raise, |v, i, out| {
        let (q, qd, qdd) = paper::fk_inputs(time(&v[0], i)?);
        out[0..3].copy_from_slice(q.as_slice());
        out[3..6].copy_from_slice(qd.as_slice());
        out[6..9].copy_from_slice(qdd.as_slice());
        Ok(())
    })
}

/// The closed-form path E(t) of paper §2.3: (3,) or (N, 3).
#[pyfunction]
pub fn paper_ik_path<'py>(py: Python<'py>, t: &Bound<'py, PyAny>) -> Array<'py> {
    let t = Input::new(t, "t", 1)?;
    batch::run(py, "ik_path", &[&t], &[3], OnError::Raise, |v, i, out| {
        out.copy_from_slice(paper::ik_path(time(&v[0], i)?).as_slice());
        Ok(())
    })
}

/// The applied forces (τ1, F4, F7) of the forward-dynamics case: (3,) or (N, 3).
#[pyfunction]
pub fn paper_forces<'py>(py: Python<'py>, t: &Bound<'py, PyAny>) -> Array<'py> {
    let t = Input::new(t, "t", 1)?;
    batch::run(py, "forces", &[&t], &[3], OnError::Raise, |v, i, out| {
        out.copy_from_slice(paper::forces(time(&v[0], i)?).as_slice());
        Ok(())
    })
}

/// (q0, q̇0) of the forward-dynamics case.
#[pyfunction]
pub fn paper_fd_initial_state() -> ([f64; 3], [f64; 3]) {
    let (q, qd) = paper::fd_initial_state();
    (q.into(), qd.into())
}

/// End time of the paper's kinematic and inverse-dynamic cases, s.
pub const T_END: f64 = paper::T_END;
