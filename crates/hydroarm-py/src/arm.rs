//! The native `Arm`: a frozen wrapper of `hydroarm::Arm` whose methods take
//! and return float64 arrays, one state or a batch (see `batch`).

use crate::batch::{self, Input};
use crate::errors::to_pyerr;
use crate::params;
use hydroarm::nalgebra::{Dim, Matrix, RawStorage};
use hydroarm::{Arm, Params};
use numpy::{PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// Writes a matrix into `out` in row-major (numpy C) order.
#[inline]
pub(crate) fn write_matrix<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(out: &mut [f64], m: &Matrix<f64, R, C, S>) {
    let cols = m.ncols();
    for r in 0..m.nrows() {
        for c in 0..cols {
            out[r * cols + c] = m[(r, c)];
        }
    }
}

type Array<'py> = PyResult<Bound<'py, PyArrayDyn<f64>>>;

/// Native arm (use `hydroarm.Arm`, which wraps it).
#[pyclass(name = "Arm", module = "hydroarm._native", frozen)]
pub struct PyArm {
    arm: Arm,
}

impl PyArm {
    fn build(py: Python<'_>, p: Params) -> PyResult<Self> {
        Arm::new(p).map(|arm| PyArm { arm }).map_err(|e| to_pyerr(py, e))
    }
}

#[pymethods]
impl PyArm {
    /// The paper's arm with parameters overridden by name.
    #[new]
    #[pyo3(signature = (**overrides))]
    fn new(py: Python<'_>, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Self::build(py, params::with_overrides(overrides)?)
    }

    /// Loads a `.toml` or `.json` parameter file.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let p = Params::load(&path).map_err(|e| to_pyerr(py, e))?;
        Self::build(py, p)
    }

    /// Parses TOML parameter text.
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: &str) -> PyResult<Self> {
        Self::build(py, Params::from_toml_str(text).map_err(|e| to_pyerr(py, e))?)
    }

    /// Parses JSON parameter text.
    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str) -> PyResult<Self> {
        Self::build(py, Params::from_json_str(text).map_err(|e| to_pyerr(py, e))?)
    }

    /// Saves the parameters to a `.toml` or `.json` file.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        self.arm.params().save(&path).map_err(|e| to_pyerr(py, e))
    }

    /// The parameters as TOML text.
    fn to_toml(&self, py: Python<'_>) -> PyResult<String> {
        self.arm.params().to_toml_string().map_err(|e| to_pyerr(py, e))
    }

    /// The parameters as JSON text.
    fn to_json(&self, py: Python<'_>) -> PyResult<String> {
        self.arm.params().to_json_string().map_err(|e| to_pyerr(py, e))
    }

    /// The parameters as a dict.
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        params::to_dict(py, self.arm.params())
    }

    /// Every parameter name.
    #[staticmethod]
    fn param_names() -> Vec<&'static str> {
        params::names()
    }

    /// Stroke intervals (min, max) over which loops 1 and 2 can close, m.
    fn assembly_domain(&self) -> [(f64, f64); 2] {
        [self.arm.assembly_domain(hydroarm::Loop::One), self.arm.assembly_domain(hydroarm::Loop::Two)]
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PyArm>().is_ok_and(|o| o.get().arm == self.arm)
    }

    // ---- kinematics -------------------------------------------------

    /// z = (θ2, θ3, θ5, θ6): (4,) or (N, 4).
    fn closure<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> Array<'py> {
        let q = Input::new(q, "q", 3)?;
        let arm = &self.arm;
        batch::run(py, "closure", &[&q], &[4], |v, i, out| {
            out.copy_from_slice(arm.closure(&v[0].vec3(i))?.z.as_slice());
            Ok(())
        })
    }

    /// Transmission angles (μ1, μ2): (2,) or (N, 2).
    fn transmission_angles<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> Array<'py> {
        let q = Input::new(q, "q", 3)?;
        let arm = &self.arm;
        batch::run(py, "transmission_angles", &[&q], &[2], |v, i, out| {
            out.copy_from_slice(arm.closure(&v[0].vec3(i))?.mu.as_slice());
            Ok(())
        })
    }

    /// End-effector position E: (3,) or (N, 3).
    fn fk<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> Array<'py> {
        let q = Input::new(q, "q", 3)?;
        let arm = &self.arm;
        batch::run(py, "fk", &[&q], &[3], |v, i, out| {
            out.copy_from_slice(arm.ee_position(&v[0].vec3(i))?.as_slice());
            Ok(())
        })
    }

    /// End-effector pose H0E: (4, 4) or (N, 4, 4).
    fn pose<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> Array<'py> {
        let q = Input::new(q, "q", 3)?;
        let arm = &self.arm;
        batch::run(py, "pose", &[&q], &[4, 4], |v, i, out| {
            write_matrix(out, &arm.pose(&v[0].vec3(i))?);
            Ok(())
        })
    }

    /// Points A, B, C, F, G, H, E: (7, 3) or (N, 7, 3).
    fn points<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> Array<'py> {
        let q = Input::new(q, "q", 3)?;
        let arm = &self.arm;
        batch::run(py, "points", &[&q], &[7, 3], |v, i, out| {
            let pts = arm.points(&v[0].vec3(i))?;
            for (slot, (_, p)) in out.chunks_exact_mut(3).zip(pts.named()) {
                slot.copy_from_slice(p.as_slice());
            }
            Ok(())
        })
    }

    /// The names of the points, in the order of `points`.
    #[staticmethod]
    fn point_names() -> Vec<&'static str> {
        let pts = hydroarm::Points {
            a: hydroarm::Vector3::zeros(),
            b: hydroarm::Vector3::zeros(),
            c: hydroarm::Vector3::zeros(),
            f: hydroarm::Vector3::zeros(),
            g: hydroarm::Vector3::zeros(),
            h: hydroarm::Vector3::zeros(),
            e: hydroarm::Vector3::zeros(),
        };
        pts.named().iter().map(|(n, _)| *n).collect()
    }

    /// Jacobian ∂E/∂q: (3, 3) or (N, 3, 3).
    fn jacobian<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> Array<'py> {
        let q = Input::new(q, "q", 3)?;
        let arm = &self.arm;
        batch::run(py, "jacobian", &[&q], &[3, 3], |v, i, out| {
            write_matrix(out, &arm.ee_jacobian(&v[0].vec3(i))?);
            Ok(())
        })
    }

    /// J̇ along q̇: (3, 3) or (N, 3, 3).
    fn jacobian_dot<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>) -> Array<'py> {
        let (q, qd) = (Input::new(q, "q", 3)?, Input::new(qd, "qd", 3)?);
        let arm = &self.arm;
        batch::run(py, "jacobian_dot", &[&q, &qd], &[3, 3], |v, i, out| {
            write_matrix(out, &arm.ee_jacobian_dot(&v[0].vec3(i), &v[1].vec3(i))?);
            Ok(())
        })
    }

    /// Ė = J q̇: (3,) or (N, 3).
    fn ee_velocity<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>) -> Array<'py> {
        let (q, qd) = (Input::new(q, "q", 3)?, Input::new(qd, "qd", 3)?);
        let arm = &self.arm;
        batch::run(py, "ee_velocity", &[&q, &qd], &[3], |v, i, out| {
            out.copy_from_slice(arm.ee_velocity(&v[0].vec3(i), &v[1].vec3(i))?.as_slice());
            Ok(())
        })
    }

    /// Ë = J q̈ + J̇ q̇: (3,) or (N, 3).
    fn ee_acceleration<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> Array<'py> {
        let (q, qd, qdd) = (Input::new(q, "q", 3)?, Input::new(qd, "qd", 3)?, Input::new(qdd, "qdd", 3)?);
        let arm = &self.arm;
        batch::run(py, "ee_acceleration", &[&q, &qd, &qdd], &[3], |v, i, out| {
            out.copy_from_slice(arm.ee_acceleration(&v[0].vec3(i), &v[1].vec3(i), &v[2].vec3(i))?.as_slice());
            Ok(())
        })
    }

    // ---- dynamics ---------------------------------------------------

    /// τq = (τ1, F4, F7) for the motion (q, q̇, q̈): (3,) or (N, 3).
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> Array<'py> {
        let (q, qd, qdd) = (Input::new(q, "q", 3)?, Input::new(qd, "qd", 3)?, Input::new(qdd, "qdd", 3)?);
        let arm = &self.arm;
        batch::run(py, "inverse_dynamics", &[&q, &qd, &qdd], &[3], |v, i, out| {
            out.copy_from_slice(arm.inverse_dynamics(&v[0].vec3(i), &v[1].vec3(i), &v[2].vec3(i))?.as_slice());
            Ok(())
        })
    }

    /// q̈ from (q, q̇) and τq: (3,) or (N, 3).
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> Array<'py> {
        let (q, qd, tau) = (Input::new(q, "q", 3)?, Input::new(qd, "qd", 3)?, Input::new(tau, "tau", 3)?);
        let arm = &self.arm;
        batch::run(py, "forward_dynamics", &[&q, &qd, &tau], &[3], |v, i, out| {
            out.copy_from_slice(arm.forward_dynamics(&v[0].vec3(i), &v[1].vec3(i), &v[2].vec3(i))?.as_slice());
            Ok(())
        })
    }

    /// Loop-closure multipliers λ: (4,) or (N, 4).
    fn constraint_forces<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> Array<'py> {
        let (q, qd, qdd) = (Input::new(q, "q", 3)?, Input::new(qd, "qd", 3)?, Input::new(qdd, "qdd", 3)?);
        let arm = &self.arm;
        batch::run(py, "constraint_forces", &[&q, &qd, &qdd], &[4], |v, i, out| {
            out.copy_from_slice(arm.constraint_forces(&v[0].vec3(i), &v[1].vec3(i), &v[2].vec3(i))?.as_slice());
            Ok(())
        })
    }

    /// Pin forces at C and G (rows), world axes: (2, 3) or (N, 2, 3).
    fn pin_forces<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> Array<'py> {
        let (q, qd, qdd) = (Input::new(q, "q", 3)?, Input::new(qd, "qd", 3)?, Input::new(qdd, "qdd", 3)?);
        let arm = &self.arm;
        batch::run(py, "pin_forces", &[&q, &qd, &qdd], &[2, 3], |v, i, out| {
            let f = arm.pin_forces(&v[0].vec3(i), &v[1].vec3(i), &v[2].vec3(i))?;
            out[0..3].copy_from_slice(f.c.as_slice());
            out[3..6].copy_from_slice(f.g.as_slice());
            Ok(())
        })
    }

    /// Projected mass matrix M̄: (3, 3) or (N, 3, 3).
    fn mass_matrix<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> Array<'py> {
        let q = Input::new(q, "q", 3)?;
        let arm = &self.arm;
        batch::run(py, "mass_matrix", &[&q], &[3, 3], |v, i, out| {
            write_matrix(out, &arm.mass_matrix(&v[0].vec3(i))?);
            Ok(())
        })
    }

    /// Velocity terms C̄ q̇: (3,) or (N, 3).
    fn coriolis<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>) -> Array<'py> {
        let (q, qd) = (Input::new(q, "q", 3)?, Input::new(qd, "qd", 3)?);
        let arm = &self.arm;
        batch::run(py, "coriolis", &[&q, &qd], &[3], |v, i, out| {
            out.copy_from_slice(arm.coriolis(&v[0].vec3(i), &v[1].vec3(i))?.as_slice());
            Ok(())
        })
    }

    /// Gravity terms Ḡ: (3,) or (N, 3).
    fn gravity<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> Array<'py> {
        let q = Input::new(q, "q", 3)?;
        let arm = &self.arm;
        batch::run(py, "gravity", &[&q], &[3], |v, i, out| {
            out.copy_from_slice(arm.gravity(&v[0].vec3(i))?.as_slice());
            Ok(())
        })
    }

    /// (kinetic, potential, total) energy, J: (3,) or (N, 3).
    fn energy<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>) -> Array<'py> {
        let (q, qd) = (Input::new(q, "q", 3)?, Input::new(qd, "qd", 3)?);
        let arm = &self.arm;
        batch::run(py, "energy", &[&q, &qd], &[3], |v, i, out| {
            let e = arm.energy(&v[0].vec3(i), &v[1].vec3(i))?;
            out.copy_from_slice(&[e.kinetic, e.potential, e.total]);
            Ok(())
        })
    }

    // ---- inverse kinematics -----------------------------------------

    /// All IK solutions of target E, packed: (13,) or (N, 13) = [k, then
    /// k rows of q, zero-padded to 4 rows].
    fn ik<'py>(&self, py: Python<'py>, target: &Bound<'py, PyAny>) -> Array<'py> {
        let target = Input::new(target, "target", 3)?;
        let arm = &self.arm;
        batch::run(py, "ik", &[&target], &[1 + 3 * hydroarm::IkSolutions::CAPACITY], |v, i, out| {
            let sols = arm.ik(&v[0].vec3(i))?;
            out[0] = sols.len() as f64;
            for (slot, s) in out[1..].chunks_exact_mut(3).zip(sols.iter()) {
                slot.copy_from_slice(s.q.as_slice());
            }
            Ok(())
        })
    }

    /// The IK solution for E nearest `previous_q`: (3,) or (N, 3).
    fn ik_near<'py>(
        &self,
        py: Python<'py>,
        target: &Bound<'py, PyAny>,
        previous_q: &Bound<'py, PyAny>,
    ) -> Array<'py> {
        let (target, near) = (Input::new(target, "target", 3)?, Input::new(previous_q, "previous_q", 3)?);
        let arm = &self.arm;
        batch::run(py, "ik_near", &[&target, &near], &[3], |v, i, out| {
            out.copy_from_slice(arm.ik_near(&v[0].vec3(i), &v[1].vec3(i))?.q.as_slice());
            Ok(())
        })
    }

    /// q along a path of targets (N, 3), each continuing the one before.
    #[pyo3(signature = (targets, q0=None))]
    fn ik_path<'py>(
        &self,
        py: Python<'py>,
        targets: &Bound<'py, PyAny>,
        q0: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let t = Input::new(targets, "targets", 3)?;
        let n = t.rows().ok_or_else(|| {
            crate::errors::InputError::new_err("targets must have shape (N, 3): a path of points")
        })?;
        let q0 = match q0 {
            Some(obj) => {
                let inp = Input::new(obj, "q0", 3)?;
                if inp.rows().is_some() {
                    return Err(crate::errors::InputError::new_err("q0 must have shape (3,)"));
                }
                Some(inp.view().vec3(0))
            }
            None => None,
        };
        let view = t.view();
        let pts: Vec<hydroarm::Vector3> = (0..n).map(|i| view.vec3(i)).collect();
        let mut out = vec![hydroarm::Vector3::zeros(); n];
        let arm = &self.arm;
        py.detach(|| arm.ik_path(&pts, q0.as_ref(), &mut out))
            .map_err(|e| crate::errors::to_pyerr_at(py, e.error, Some(("point", e.index))))?;
        let flat: Vec<f64> = out.iter().flat_map(|q| q.iter().copied()).collect();
        numpy::PyArray1::from_vec(py, flat).reshape([n, 3])
    }

    // ---- simulation -------------------------------------------------

    /// Simulates from (q0, q̇0) over t_span under `tau`; returns a dict.
    #[pyo3(signature = (q0, qd0, t_span, tau, *, rtol, atol, t_eval=None, terminal=Vec::new(),
                        max_step=f64::INFINITY, min_step=0.0, first_step=None, max_steps=100_000, fixed_step=None))]
    #[allow(clippy::too_many_arguments)]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        q0: &Bound<'py, PyAny>,
        qd0: &Bound<'py, PyAny>,
        t_span: (f64, f64),
        tau: &Bound<'py, PyAny>,
        rtol: f64,
        atol: Vec<f64>,
        t_eval: Option<Vec<f64>>,
        terminal: Vec<String>,
        max_step: f64,
        min_step: f64,
        first_step: Option<f64>,
        max_steps: usize,
        fixed_step: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let single = |obj: &Bound<'py, PyAny>, name: &'static str| -> PyResult<hydroarm::Vector3> {
            let inp = Input::new(obj, name, 3)?;
            if inp.rows().is_some() {
                return Err(crate::errors::InputError::new_err(format!("{name} must have shape (3,)")));
            }
            Ok(inp.view().vec3(0))
        };
        let (q0, qd0) = (single(q0, "q0")?, single(qd0, "qd0")?);
        let options = crate::simulate::RunOptions {
            rtol,
            atol,
            t_eval,
            terminal,
            max_step,
            min_step,
            first_step,
            max_steps,
            fixed_step,
        };
        crate::simulate::run(py, &self.arm, q0, qd0, t_span, tau, options)
    }

    /// Names of the limits, in event order (strokes and slew, then dead points).
    #[staticmethod]
    fn limit_names() -> Vec<&'static str> {
        crate::simulate::limit_names()
    }

    /// Names of the built-in force profiles of `simulate`.
    #[staticmethod]
    fn force_profiles() -> Vec<&'static str> {
        crate::simulate::PROFILES.to_vec()
    }
}
