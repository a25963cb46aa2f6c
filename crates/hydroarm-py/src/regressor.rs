//! Identification from a batch of samples (docs/model.md §12): the rows of
//! q, q̇, q̈, τ fed to the core's `Identifier` one sample at a time (so that
//! a failing sample's error names its index), the result as a dict.
//! Conversion and error mapping only.

use crate::batch::Input;
use crate::errors::{to_pyerr, to_pyerr_at, InputError};
use hydroarm::{Arm, IdentifyOptions, Sample, Unknowns};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Identifies π (or the payload mass where `payload`) from the samples
/// (each input `(n,)` or `(N, n)`; a `(n,)` input is used for every row).
#[allow(clippy::too_many_arguments)]
pub fn identify<'py>(
    py: Python<'py>,
    arm: &Arm,
    inputs: [&Input<'py>; 4],
    payload: bool,
    weights: Option<Vec<f64>>,
    rank_tolerance: Option<f64>,
    reference: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let defaults = IdentifyOptions::default();
    let options = IdentifyOptions {
        unknowns: if payload { Unknowns::Payload } else { Unknowns::Inertial },
        weights,
        rank_tolerance: rank_tolerance.unwrap_or(defaults.rank_tolerance),
        reference,
    };
    let mut rows: Option<usize> = None;
    for inp in inputs {
        if let Some(r) = inp.rows() {
            match rows {
                Some(m) if m != r => return Err(InputError::new_err(format!("batch sizes differ ({m} vs {r}): q, qd, qdd and tau must have the same number of rows"))),
                _ => rows = Some(r),
            }
        }
    }
    let count = rows.unwrap_or(1);
    let views = inputs.map(|i| i.view());
    let result = py.detach(|| {
        let mut id = arm.identifier(options).map_err(|e| (None, e))?;
        for i in 0..count {
            let s = Sample { q: views[0].row(i), qd: views[1].row(i), qdd: views[2].row(i), tau: views[3].row(i) };
            id.push(&s).map_err(|e| (Some(i), e))?;
        }
        id.solve().map_err(|e| (None, e))
    });
    let id = result.map_err(|(i, e)| match i {
        Some(i) => to_pyerr_at(py, e, Some(("state", i))),
        None => to_pyerr(py, e),
    })?;
    let d = PyDict::new(py);
    d.set_item("names", &id.names)?;
    d.set_item("estimate", PyArray1::from_slice(py, &id.estimate))?;
    d.set_item("rank", id.rank)?;
    let p = id.names.len();
    let rows: Vec<Vec<f64>> = (0..id.rank).map(|i| (0..p).map(|j| id.combinations[(i, j)]).collect()).collect();
    let combos = if id.rank == 0 { PyArray2::zeros(py, [0, p], false) } else { PyArray2::from_vec2(py, &rows)? };
    d.set_item("combinations", combos)?;
    d.set_item("values", PyArray1::from_slice(py, &id.values))?;
    d.set_item("standard_errors", PyArray1::from_slice(py, &id.standard_errors))?;
    d.set_item("identifiable", PyArray1::from_vec(py, id.identifiable.clone()))?;
    d.set_item("singular_values", PyArray1::from_slice(py, &id.singular_values))?;
    d.set_item("residual", id.residual)?;
    d.set_item("sigma", id.sigma)?;
    d.set_item("samples", id.samples)?;
    d.set_item("rows", id.rows)?;
    if payload {
        d.set_item("m_p", id.estimate[0])?;
        d.set_item("m_p_standard_error", id.standard_errors[0])?;
    }
    Ok(d)
}
