//! Python bindings of hydroarm: the native module `hydroarm._native`.
//!
//! Thin: conversion between numpy arrays and core values, batching (and a
//! lean entry point for one state, `single`), and the mapping of core
//! errors to Python exceptions. No physics lives here: every
//! number comes from the core, for any arm it can describe. The pure-Python
//! package `python/hydroarm` is the public face.

// The core's error is large by design (names stored inline, so that its
// real-time paths do not allocate even when they fail); the binding passes
// it on as it is.
#![allow(clippy::result_large_err)]

mod arm;
mod batch;
mod charts;
mod errors;
mod hydraulics;
mod options;
mod paper;
mod params;
mod regressor;
mod simulate;
mod single;

/// The named force laws of `simulate` (profiles stated in some arm's
/// coordinates); the general profiles are `simulate`'s own.
pub(crate) const FORCE_LAWS: [&simulate::NamedLaw; 1] = [&paper::FORCE_LAW];

use pyo3::prelude::*;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    m.add_class::<arm::PyArm>()?;
    m.add_function(wrap_pyfunction!(arm::preset_names, m)?)?;
    m.add_function(wrap_pyfunction!(arm::preset_text, m)?)?;
    m.add_function(wrap_pyfunction!(options::sim_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(options::valve_sim_defaults, m)?)?;
    m.add("ERROR_CLASSES", pyo3::types::PyTuple::new(m.py(), errors::CLASS_NAMES)?)?;
    m.add_function(wrap_pyfunction!(paper::paper_arm, m)?)?;
    m.add_function(wrap_pyfunction!(paper::paper_params, m)?)?;
    m.add_function(wrap_pyfunction!(paper::paper_param_names, m)?)?;
    m.add_function(wrap_pyfunction!(paper::paper_save_params, m)?)?;
    m.add_function(wrap_pyfunction!(paper::paper_params_toml, m)?)?;
    m.add_function(wrap_pyfunction!(paper::paper_params_json, m)?)?;
    m.add_function(wrap_pyfunction!(paper::paper_fk_inputs, m)?)?;
    m.add_function(wrap_pyfunction!(paper::paper_ik_path, m)?)?;
    m.add_function(wrap_pyfunction!(paper::paper_forces, m)?)?;
    m.add_function(wrap_pyfunction!(paper::paper_fd_initial_state, m)?)?;
    m.add("PAPER_T_END", paper::T_END)?;
    m.add("ENERGY_NAMES", pyo3::types::PyTuple::new(m.py(), hydraulics::energy_names())?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
