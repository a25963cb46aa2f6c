//! The native `Arm`: a frozen wrapper of `hydroarm::Arm` whose methods take
//! and return float64 arrays, one state or a batch (see `batch`). Widths
//! are the arm's own: n for states, nz for dependent coordinates, and so
//! on; every number comes from the core.

use crate::batch::{self, Batch, Input, OnError};
use crate::errors::{to_pyerr, to_pyerr_at, InputError};
use crate::single;
use hydroarm::description::Inertia;
use hydroarm::{Arm, CoordMatrix, Coords, IkSolutions, Payload, Vector3};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// Native arm (use `hydroarm.Arm`, which wraps it).
#[pyclass(name = "Arm", module = "hydroarm._native", frozen)]
pub struct PyArm {
    arm: Arm,
    /// n: length of q.
    n: usize,
    /// Length of z (and of λ).
    nz: usize,
    /// Number of triangles (entries of μ).
    ntri: usize,
    /// Number of named points.
    npts: usize,
    /// Number of pins of the loops.
    npins: usize,
    /// Number of inertial parameters (columns of the regressor).
    npar: usize,
}

impl PyArm {
    fn wrap(arm: Arm) -> Self {
        let (n, nz, ntri) = (arm.n(), arm.dependent_names().len(), arm.triangle_names().len());
        let (npts, npins) = (arm.point_names().len(), arm.pin_names().len());
        let npar = arm.inertial_parameters().len();
        PyArm { arm, n, nz, ntri, npts, npins, npar }
    }

    /// The native arm of what the core built, or its error.
    pub(crate) fn build(py: Python<'_>, r: hydroarm::Result<Arm>) -> PyResult<Self> {
        r.map(Self::wrap).map_err(|e| to_pyerr(py, e))
    }

    /// The core's arm.
    pub(crate) fn core(&self) -> &Arm {
        &self.arm
    }

    /// One argument of width n.
    fn states<'py>(&self, obj: &Bound<'py, PyAny>, name: &'static str) -> PyResult<Input<'py>> {
        Input::new(obj, name, self.n)
    }

    /// The batched call of every per-state method whose arguments are
    /// states (width n each, named by `args`): `f(arm, rows, out)` fills
    /// one state's `tail`-shaped result from its rows of the arguments.
    /// Shapes, the GIL, threads and the `errors` keyword are `batch::run`'s.
    fn each<'py, const A: usize>(
        &self,
        py: Python<'py>,
        what: &'static str,
        args: [(&Bound<'py, PyAny>, &'static str); A],
        tail: &[usize],
        errors: Option<&str>,
        f: impl Fn(&Arm, [&[f64]; A], &mut [f64]) -> hydroarm::Result<()> + Sync,
    ) -> Batch<'py> {
        let on_error = OnError::parse(errors)?;
        let inputs = args.iter().map(|(obj, name)| self.states(obj, name)).collect::<PyResult<Vec<_>>>()?;
        let refs: Vec<&Input<'py>> = inputs.iter().collect();
        let arm = &self.arm;
        batch::run(py, what, &refs, tail, on_error, |v, i, out| f(arm, std::array::from_fn(|j| v[j].row(i)), out))
    }

    /// As [`Self::each`], for the methods of a target (width 3), a pitch
    /// (width 1, optional) and a state `q_prev` (optional): `f(arm, target,
    /// pitch, q_prev row (empty without), out)`.
    #[allow(clippy::too_many_arguments)]
    fn each_target<'py>(
        &self,
        py: Python<'py>,
        what: &'static str,
        target: &Bound<'py, PyAny>,
        pitch: Option<&Bound<'py, PyAny>>,
        near: Option<&Bound<'py, PyAny>>,
        tail: &[usize],
        errors: Option<&str>,
        f: impl Fn(&Arm, Vector3, Option<f64>, &[f64], &mut [f64]) -> hydroarm::Result<()> + Sync,
    ) -> Batch<'py> {
        let on_error = OnError::parse(errors)?;
        let target = Input::new(target, "target", 3)?;
        let near = near.map(|q| self.states(q, "q_prev")).transpose()?;
        let pitch = pitch.map(|p| Input::new(p, "pitch", 1)).transpose()?;
        let mut inputs = vec![&target];
        inputs.extend(near.as_ref());
        inputs.extend(pitch.as_ref());
        let (has_near, has_pitch) = (near.is_some(), pitch.is_some());
        let arm = &self.arm;
        batch::run(py, what, &inputs, tail, on_error, |v, i, out| {
            let q_prev: &[f64] = if has_near { v[1].row(i) } else { &[] };
            let p = has_pitch.then(|| v[inputs_len(has_near)].scalar(i));
            f(arm, v[0].vec3(i), p, q_prev, out)
        })
    }
}

/// Index of the pitch among a target call's inputs: after the target and
/// `q_prev` (where given).
fn inputs_len(has_near: bool) -> usize {
    if has_near { 2 } else { 1 }
}

/// What a `*_one` method returns: the result, or None for the general path.
type One<'py> = PyResult<Option<Bound<'py, PyAny>>>;

/// The per-state kernels that a method's batch (`PyArm::each`) and its
/// single-state entry point (`*_one`, `single::one`) share: one state's
/// result from its rows, written into its slot in C order.
mod kernel {
    use super::{put, Arm};
    use hydroarm::Result;

    pub fn inverse_dynamics(a: &Arm, [q, qd, qdd]: [&[f64]; 3], out: &mut [f64]) -> Result<()> {
        put(out, &a.inverse_dynamics(q, qd, qdd)?)
    }

    pub fn forward_dynamics(a: &Arm, [q, qd, tau]: [&[f64]; 3], out: &mut [f64]) -> Result<()> {
        put(out, &a.forward_dynamics(q, qd, tau)?)
    }

    pub fn gravity(a: &Arm, [q]: [&[f64]; 1], out: &mut [f64]) -> Result<()> {
        put(out, &a.gravity(q)?)
    }

    pub fn coriolis(a: &Arm, [q, qd]: [&[f64]; 2], out: &mut [f64]) -> Result<()> {
        put(out, &a.coriolis(q, qd)?)
    }

    pub fn mass_matrix(a: &Arm, [q]: [&[f64]; 1], out: &mut [f64]) -> Result<()> {
        a.mass_matrix(q)?.write_row_major(out);
        Ok(())
    }

    pub fn fk(a: &Arm, [q]: [&[f64]; 1], out: &mut [f64]) -> Result<()> {
        put(out, a.ee_position(q)?.as_slice())
    }

    pub fn jacobian(a: &Arm, [q]: [&[f64]; 1], out: &mut [f64]) -> Result<()> {
        a.ee_jacobian(q)?.write_row_major(out);
        Ok(())
    }

    pub fn ee_velocity(a: &Arm, [q, qd]: [&[f64]; 2], out: &mut [f64]) -> Result<()> {
        put(out, a.ee_velocity(q, qd)?.as_slice())
    }
}

/// Copies one state's result into its slot.
fn put(out: &mut [f64], value: &[f64]) -> hydroarm::Result<()> {
    out.copy_from_slice(value);
    Ok(())
}

/// One state's derivatives as n rows [v_i, A_i, B_i, C_i] (row-major, width
/// 1 + 3n), the layout Python's wrapper splits.
fn put_packed(out: &mut [f64], n: usize, v: &Coords, m: [&CoordMatrix; 3]) {
    for (i, row) in out.chunks_exact_mut(1 + 3 * n).enumerate() {
        row[0] = v[i];
        for (b, mat) in m.iter().enumerate() {
            for j in 0..n {
                row[1 + b * n + j] = mat[(i, j)];
            }
        }
    }
}

/// Copies rows of 3 (points, forces) into one state's slot.
fn put_rows<'a>(out: &mut [f64], rows: impl Iterator<Item = &'a [f64]>) -> hydroarm::Result<()> {
    for (slot, r) in out.chunks_exact_mut(3).zip(rows) {
        slot.copy_from_slice(r);
    }
    Ok(())
}

#[pymethods]
impl PyArm {
    /// A preset by name.
    #[staticmethod]
    fn preset(py: Python<'_>, name: &str) -> PyResult<Self> {
        Self::build(py, Arm::preset(name))
    }

    /// Loads a `.toml` or `.json` file: a description or flat parameters.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        Self::build(py, hydroarm::paper::load(&path))
    }

    /// Parses TOML text: a description or flat parameters.
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: &str) -> PyResult<Self> {
        Self::build(py, hydroarm::paper::from_toml_str(text))
    }

    /// Parses JSON text: a description or flat parameters.
    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str) -> PyResult<Self> {
        Self::build(py, hydroarm::paper::from_json_str(text))
    }

    /// The same arm with a payload at the tool point (mass kg; inertia
    /// kg·m² about the tool point, the tool link's axes; `zz` None for no
    /// inertia).
    #[pyo3(signature = (mass, zz=None, xx=None, yy=None, xy=0.0))]
    fn with_payload(
        &self,
        py: Python<'_>,
        mass: f64,
        zz: Option<f64>,
        xx: Option<f64>,
        yy: Option<f64>,
        xy: f64,
    ) -> PyResult<Self> {
        let inertia = zz.map(|zz| Inertia { zz, xx, yy, xy });
        Self::build(py, self.arm.with_payload(Payload { mass, inertia }))
    }

    /// Saves the description to a `.toml` or `.json` file.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        self.arm.save(&path).map_err(|e| to_pyerr(py, e))
    }

    /// The description as TOML text.
    fn to_toml(&self, py: Python<'_>) -> PyResult<String> {
        self.arm.description().to_toml_string().map_err(|e| to_pyerr(py, e))
    }

    /// The description as JSON text.
    fn to_json(&self, py: Python<'_>) -> PyResult<String> {
        self.arm.description().to_json_string().map_err(|e| to_pyerr(py, e))
    }

    /// The description's name.
    fn name(&self) -> String {
        self.arm.description().name.clone()
    }

    /// n, the number of active coordinates.
    fn n(&self) -> usize {
        self.n
    }

    /// K, the number of links.
    fn links(&self) -> usize {
        self.arm.links()
    }

    /// Whether q starts with a slew angle.
    fn slews(&self) -> bool {
        self.arm.slews()
    }

    /// Validation warnings, as `field: message`.
    fn warnings(&self) -> Vec<String> {
        self.arm.warnings().iter().map(|w| w.to_string()).collect()
    }

    /// Names of q's entries.
    fn coordinate_names(&self) -> Vec<String> {
        self.arm.coordinate_names().to_vec()
    }

    /// Names of the limits, in event order.
    fn limit_names(&self) -> Vec<String> {
        self.arm.limit_names().to_vec()
    }

    /// Names of the points, in the order of `points`.
    fn point_names(&self) -> Vec<String> {
        self.arm.point_names().map(str::to_string).collect()
    }

    /// Names of the loops, link order.
    fn loop_names(&self) -> Vec<String> {
        self.arm.loop_names().to_vec()
    }

    /// Names of the links, base out.
    fn link_names(&self) -> Vec<String> {
        self.arm.link_names().to_vec()
    }

    /// Names of the cylinders, link order.
    fn cylinder_names(&self) -> Vec<String> {
        self.arm.cylinder_names().to_vec()
    }

    /// Names of the pins, in the order of `pin_forces`.
    fn pin_names(&self) -> Vec<String> {
        self.arm.pin_names().map(str::to_string).collect()
    }

    /// Names of the triangles, the entries of `transmission_angles`.
    fn triangle_names(&self) -> Vec<String> {
        self.arm.triangle_names()
    }

    /// Names of z's entries.
    fn dependent_names(&self) -> Vec<String> {
        self.arm.dependent_names()
    }

    /// The tool point's name.
    fn tool_name(&self) -> String {
        self.arm.tool_name().to_string()
    }

    /// (lower, upper) limit of each coordinate of q (rad, m).
    fn coordinate_limits(&self) -> Vec<(f64, f64)> {
        (0..self.n).filter_map(|i| self.arm.coordinate_limits(i)).collect()
    }

    /// (lower, upper) stroke over which each loop can close at all, m.
    fn assembly_domain(&self) -> Vec<(f64, f64)> {
        (0..self.arm.links()).filter_map(|k| self.arm.assembly_domain(k)).collect()
    }

    /// Equal descriptions, and equal flat parameters where both have them.
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PyArm>().is_ok_and(|o| {
            let (a, b) = (&self.arm, &o.get().arm);
            a.description() == b.description() && crate::paper::same_params(a, b)
        })
    }

    // ---- kinematics -------------------------------------------------
    // Each per-state method: one state (n,) or a batch (N, n) per argument;
    // `errors` "raise" (default) or "nan" (then (result, codes)).

    /// z: (nz,) or (N, nz).
    #[pyo3(signature = (q, errors=None))]
    fn closure<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "closure", [(q, "q")], &[self.nz], errors, |a, [q], out| put(out, &a.closure(q)?.z))
    }

    /// Transmission angles μ: (ntri,) or (N, ntri).
    #[pyo3(signature = (q, errors=None))]
    fn transmission_angles<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "transmission_angles", [(q, "q")], &[self.ntri], errors, |a, [q], out| put(out, &a.closure(q)?.mu))
    }

    /// Tool point E: (3,) or (N, 3).
    #[pyo3(signature = (q, errors=None))]
    fn fk<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "fk", [(q, "q")], &[3], errors, kernel::fk)
    }

    /// Tool pitch: () or (N,).
    #[pyo3(signature = (q, errors=None))]
    fn tool_pitch<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "tool_pitch", [(q, "q")], &[], errors, |a, [q], out| put(out, &[a.tool_pitch(q)?]))
    }

    /// Tool pose H0E: (4, 4) or (N, 4, 4).
    #[pyo3(signature = (q, errors=None))]
    fn pose<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "pose", [(q, "q")], &[4, 4], errors, |a, [q], out| {
            // nalgebra is column-major; the result is row-major.
            put(out, a.pose(q)?.transpose().as_slice())
        })
    }

    /// Every named point: (npts, 3) or (N, npts, 3).
    #[pyo3(signature = (q, errors=None))]
    fn points<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "points", [(q, "q")], &[self.npts, 3], errors, |a, [q], out| {
            put_rows(out, a.points(q)?.iter().map(|p| p.as_slice()))
        })
    }

    /// Jacobian ∂E/∂q: (3, n) or (N, 3, n).
    #[pyo3(signature = (q, errors=None))]
    fn jacobian<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "jacobian", [(q, "q")], &[3, self.n], errors, kernel::jacobian)
    }

    /// J̇ along q̇: (3, n) or (N, 3, n).
    #[pyo3(signature = (q, qd, errors=None))]
    fn jacobian_dot<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "jacobian_dot", [(q, "q"), (qd, "qd")], &[3, self.n], errors, |a, [q, qd], out| {
            a.ee_jacobian_dot(q, qd)?.write_row_major(out);
            Ok(())
        })
    }

    /// ∂pitch/∂q: (n,) or (N, n).
    #[pyo3(signature = (q, errors=None))]
    fn pitch_jacobian<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "pitch_jacobian", [(q, "q")], &[self.n], errors, |a, [q], out| put(out, &a.pitch_jacobian(q)?))
    }

    /// The pitch row's rate along q̇: (n,) or (N, n).
    #[pyo3(signature = (q, qd, errors=None))]
    fn pitch_jacobian_dot<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "pitch_jacobian_dot", [(q, "q"), (qd, "qd")], &[self.n], errors, |a, [q, qd], out| put(out, &a.pitch_jacobian_dot(q, qd)?))
    }

    /// Ė = J q̇: (3,) or (N, 3).
    #[pyo3(signature = (q, qd, errors=None))]
    fn ee_velocity<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "ee_velocity", [(q, "q"), (qd, "qd")], &[3], errors, kernel::ee_velocity)
    }

    /// Ë = J q̈ + J̇ q̇: (3,) or (N, 3).
    #[pyo3(signature = (q, qd, qdd, errors=None))]
    fn ee_acceleration<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, qdd: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "ee_acceleration", [(q, "q"), (qd, "qd"), (qdd, "qdd")], &[3], errors, |a, [q, qd, qdd], out| {
            put(out, a.ee_acceleration(q, qd, qdd)?.as_slice())
        })
    }

    // ---- dynamics ---------------------------------------------------

    /// τq for the motion (q, q̇, q̈): (n,) or (N, n).
    #[pyo3(signature = (q, qd, qdd, errors=None))]
    fn inverse_dynamics<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, qdd: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "inverse_dynamics", [(q, "q"), (qd, "qd"), (qdd, "qdd")], &[self.n], errors, kernel::inverse_dynamics)
    }

    /// q̈ from (q, q̇) and τq: (n,) or (N, n).
    #[pyo3(signature = (q, qd, tau, errors=None))]
    fn forward_dynamics<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, tau: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "forward_dynamics", [(q, "q"), (qd, "qd"), (tau, "tau")], &[self.n], errors, kernel::forward_dynamics)
    }

    /// Loop-closure multipliers λ: (nz,) or (N, nz).
    #[pyo3(signature = (q, qd, qdd, errors=None))]
    fn constraint_forces<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, qdd: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "constraint_forces", [(q, "q"), (qd, "qd"), (qdd, "qdd")], &[self.nz], errors, |a, [q, qd, qdd], out| {
            put(out, &a.constraint_forces(q, qd, qdd)?)
        })
    }

    /// Forces at the pins (rows, `pin_names` order), world axes: (npins, 3)
    /// or (N, npins, 3).
    #[pyo3(signature = (q, qd, qdd, errors=None))]
    fn pin_forces<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, qdd: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "pin_forces", [(q, "q"), (qd, "qd"), (qdd, "qdd")], &[self.npins, 3], errors, |a, [q, qd, qdd], out| {
            put_rows(out, a.pin_forces(q, qd, qdd)?.iter().map(|(_, f)| f.as_slice()))
        })
    }

    /// Projected mass matrix M̄: (n, n) or (N, n, n).
    #[pyo3(signature = (q, errors=None))]
    fn mass_matrix<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "mass_matrix", [(q, "q")], &[self.n, self.n], errors, kernel::mass_matrix)
    }

    /// Velocity terms C̄ q̇: (n,) or (N, n).
    #[pyo3(signature = (q, qd, errors=None))]
    fn coriolis<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "coriolis", [(q, "q"), (qd, "qd")], &[self.n], errors, kernel::coriolis)
    }

    /// Gravity terms Ḡ: (n,) or (N, n).
    #[pyo3(signature = (q, errors=None))]
    fn gravity<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "gravity", [(q, "q")], &[self.n], errors, kernel::gravity)
    }

    /// ∂τ/∂m_p, the payload mass's share of inverse dynamics: (n,) or (N, n).
    #[pyo3(signature = (q, qd, qdd, errors=None))]
    fn payload_derivative<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, qdd: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "payload derivative", [(q, "q"), (qd, "qd"), (qdd, "qdd")], &[self.n], errors, |a, [q, qd, qdd], out| {
            put(out, &a.payload_derivative(q, qd, qdd)?)
        })
    }

    /// ∂τ/∂(q, q̇, q̈) with τ, packed per state as n rows
    /// [τ_i, ∂τ_i/∂q, ∂τ_i/∂q̇, ∂τ_i/∂q̈]: (n, 1 + 3n) or (N, n, 1 + 3n).
    #[pyo3(signature = (q, qd, qdd, errors=None))]
    fn inverse_dynamics_derivatives<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, qdd: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        let n = self.n;
        self.each(py, "inverse-dynamics derivatives", [(q, "q"), (qd, "qd"), (qdd, "qdd")], &[n, 1 + 3 * n], errors, move |a, [q, qd, qdd], out| {
            let d = a.inverse_dynamics_derivatives(q, qd, qdd)?;
            put_packed(out, n, &d.tau, [&d.dtau_dq, &d.dtau_dqd, &d.dtau_dqdd]);
            Ok(())
        })
    }

    /// ∂q̈/∂(q, q̇, τ) with q̈, packed as [`Self::inverse_dynamics_derivatives`]:
    /// (n, 1 + 3n) or (N, n, 1 + 3n).
    #[pyo3(signature = (q, qd, tau, errors=None))]
    fn forward_dynamics_derivatives<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, tau: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        let n = self.n;
        self.each(py, "forward-dynamics derivatives", [(q, "q"), (qd, "qd"), (tau, "tau")], &[n, 1 + 3 * n], errors, move |a, [q, qd, tau], out| {
            let d = a.forward_dynamics_derivatives(q, qd, tau)?;
            put_packed(out, n, &d.qdd, [&d.dqdd_dq, &d.dqdd_dqd, &d.dqdd_dtau]);
            Ok(())
        })
    }

    /// The linearised force-driven arm and its zero-order-hold pair over
    /// `dt`, packed per state as 2n rows [A_i, B_i, A_d,i, B_d,i]:
    /// (2n, 6n) or (N, 2n, 6n).
    #[pyo3(signature = (q, qd, tau, dt, errors=None))]
    fn linearize<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, tau: &Bound<'py, PyAny>, dt: f64, errors: Option<&str>) -> Batch<'py> {
        let n = self.n;
        self.each(py, "linearisation", [(q, "q"), (qd, "qd"), (tau, "tau")], &[2 * n, 6 * n], errors, move |a, [q, qd, tau], out| {
            let l = a.linearize(q, qd, tau, dt)?;
            for (i, row) in out.chunks_exact_mut(6 * n).enumerate() {
                for j in 0..2 * n {
                    row[j] = l.a[(i, j)];
                    row[3 * n + j] = l.a_d[(i, j)];
                }
                for j in 0..n {
                    row[2 * n + j] = l.b[(i, j)];
                    row[5 * n + j] = l.b_d[(i, j)];
                }
            }
            Ok(())
        })
    }

    /// The regressor Y of τ = Y π: (n, P) or (N, n, P).
    #[pyo3(signature = (q, qd, qdd, errors=None))]
    fn regressor<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, qdd: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        let p = self.npar;
        self.each(py, "regressor", [(q, "q"), (qd, "qd"), (qdd, "qdd")], &[self.n, p], errors, move |a, [q, qd, qdd], out| {
            let y = a.regressor(q, qd, qdd)?.y;
            for (i, row) in out.chunks_exact_mut(p).enumerate() {
                for (j, slot) in row.iter_mut().enumerate() {
                    *slot = y[(i, j)];
                }
            }
            Ok(())
        })
    }

    /// The names of the inertial parameters π (the regressor's columns).
    fn inertial_parameter_names(&self) -> Vec<String> {
        self.arm.inertial_parameter_names()
    }

    /// The arm's own inertial parameters π: (P,).
    fn inertial_parameters<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.arm.inertial_parameters())
    }

    /// Least squares for π (or, with `payload`, the payload mass) from the
    /// samples q, qd, qdd, tau ((n,) or (N, n) each); a dict.
    #[pyo3(signature = (q, qd, qdd, tau, payload=false, weights=None, rank_tolerance=None, reference=None))]
    #[allow(clippy::too_many_arguments)]
    fn identify<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        payload: bool,
        weights: Option<Vec<f64>>,
        rank_tolerance: Option<f64>,
        reference: Option<Vec<f64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (q, qd, qdd, tau) = (self.states(q, "q")?, self.states(qd, "qd")?, self.states(qdd, "qdd")?, self.states(tau, "tau")?);
        crate::regressor::identify(py, &self.arm, [&q, &qd, &qdd, &tau], payload, weights, rank_tolerance, reference)
    }

    /// (kinetic, potential, total) energy, J: (3,) or (N, 3).
    #[pyo3(signature = (q, qd, errors=None))]
    fn energy<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "energy", [(q, "q"), (qd, "qd")], &[3], errors, |a, [q, qd], out| {
            let e = a.energy(q, qd)?;
            put(out, &[e.kinetic, e.potential, e.total])
        })
    }

    // ---- one state, the lean way -------------------------------------
    // Each `*_one`: the method of that name for one state that succeeds,
    // its arguments as the user gave them; None for anything else (see
    // `single`), for the Python wrapper's general path to convert, check
    // and raise.

    /// `inverse_dynamics` of one state: (n,), or None.
    fn inverse_dynamics_one<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, qdd: &Bound<'py, PyAny>) -> One<'py> {
        single::one(py, self.n, [q, qd, qdd], &[self.n], |r, out| kernel::inverse_dynamics(&self.arm, r, out))
    }

    /// `forward_dynamics` of one state: (n,), or None.
    fn forward_dynamics_one<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, tau: &Bound<'py, PyAny>) -> One<'py> {
        single::one(py, self.n, [q, qd, tau], &[self.n], |r, out| kernel::forward_dynamics(&self.arm, r, out))
    }

    /// `gravity` of one state: (n,), or None.
    fn gravity_one<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> One<'py> {
        single::one(py, self.n, [q], &[self.n], |r, out| kernel::gravity(&self.arm, r, out))
    }

    /// `coriolis` of one state: (n,), or None.
    fn coriolis_one<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>) -> One<'py> {
        single::one(py, self.n, [q, qd], &[self.n], |r, out| kernel::coriolis(&self.arm, r, out))
    }

    /// `mass_matrix` of one state: (n, n), or None.
    fn mass_matrix_one<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> One<'py> {
        single::one(py, self.n, [q], &[self.n, self.n], |r, out| kernel::mass_matrix(&self.arm, r, out))
    }

    /// `fk` of one state: (3,), or None.
    fn fk_one<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> One<'py> {
        single::one(py, self.n, [q], &[3], |r, out| kernel::fk(&self.arm, r, out))
    }

    /// `jacobian` of one state: (3, n), or None.
    fn jacobian_one<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> One<'py> {
        single::one(py, self.n, [q], &[3, self.n], |r, out| kernel::jacobian(&self.arm, r, out))
    }

    /// `ee_velocity` of one state: (3,), or None.
    fn ee_velocity_one<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>) -> One<'py> {
        single::one(py, self.n, [q, qd], &[3], |r, out| kernel::ee_velocity(&self.arm, r, out))
    }

    // ---- inverse kinematics -----------------------------------------

    /// All IK solutions of the target E (and pitch), packed: (1 + 16 n,)
    /// or (N, 1 + 16 n) = [k, then k rows of q, zero-padded to 16 rows].
    #[pyo3(signature = (target, pitch=None, errors=None))]
    fn ik<'py>(&self, py: Python<'py>, target: &Bound<'py, PyAny>, pitch: Option<&Bound<'py, PyAny>>, errors: Option<&str>) -> Batch<'py> {
        let n = self.n;
        self.each_target(py, "ik", target, pitch, None, &[1 + n * IkSolutions::CAPACITY], errors, |a, t, p, _, out| {
            let sols = match p {
                Some(p) => a.ik_with_pitch(&t, p)?,
                None => a.ik(&t)?,
            };
            out[0] = sols.len() as f64;
            for (slot, s) in out[1..].chunks_exact_mut(n).zip(sols.iter()) {
                slot.copy_from_slice(&s.q);
            }
            Ok(())
        })
    }

    /// The IK solution for E (and pitch) nearest `q_prev`: (n,) or (N, n).
    #[pyo3(signature = (target, q_prev, pitch=None, errors=None))]
    fn ik_near<'py>(
        &self,
        py: Python<'py>,
        target: &Bound<'py, PyAny>,
        q_prev: &Bound<'py, PyAny>,
        pitch: Option<&Bound<'py, PyAny>>,
        errors: Option<&str>,
    ) -> Batch<'py> {
        self.each_target(py, "ik_near", target, pitch, Some(q_prev), &[self.n], errors, |a, t, p, near, out| {
            put(out, &a.ik_near(&t, p, near)?.q)
        })
    }

    /// q along a path of targets (N, 3) (and pitches (N,)), each point
    /// continuing the one before: (N, n).
    #[pyo3(signature = (targets, q0=None, pitches=None))]
    fn ik_path<'py>(
        &self,
        py: Python<'py>,
        targets: &Bound<'py, PyAny>,
        q0: Option<&Bound<'py, PyAny>>,
        pitches: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let t = Input::new(targets, "targets", 3)?;
        let count = t
            .rows()
            .ok_or_else(|| InputError::new_err("targets must have shape (N, 3): a path of points"))?;
        let q0 = q0.map(|obj| Input::single(obj, "q0", self.n)).transpose()?;
        let pitches: Option<Vec<f64>> = pitches.map(|p| p.as_array().to_vec());
        if let Some(p) = &pitches
            && p.len() != count
        {
            return Err(InputError::new_err(format!(
                "pitches must have shape ({count},), one per target, got ({},)",
                p.len()
            )));
        }
        let view = t.view();
        let pts: Vec<Vector3> = (0..count).map(|i| view.vec3(i)).collect();
        let mut out = vec![Coords::zeros(self.n); count];
        let arm = &self.arm;
        py.detach(|| arm.ik_path(&pts, pitches.as_deref(), q0.as_deref(), &mut out))
            .map_err(|e| to_pyerr_at(py, e.error, Some(("point", e.index))))?;
        let flat: Vec<f64> = out.iter().flat_map(|q| q.iter().copied()).collect();
        PyArray1::from_vec(py, flat).reshape([count, self.n])
    }

    // ---- simulation -------------------------------------------------

    /// Simulates from (q0, q̇0) over t_span under `tau`; returns a dict.
    /// `options`: the keyword options (`options::sim_options`), each None
    /// or absent for the core's default.
    #[pyo3(signature = (q0, qd0, t_span, tau, **options))]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        q0: &Bound<'py, PyAny>,
        qd0: &Bound<'py, PyAny>,
        t_span: (f64, f64),
        tau: &Bound<'py, PyAny>,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (q0, qd0) = (Input::single(q0, "q0", self.n)?, Input::single(qd0, "qd0", self.n)?);
        crate::simulate::run(py, &self.arm, &q0, &qd0, t_span, tau, options)
    }

    // ---- hydraulics --------------------------------------------------

    /// Whether the arm has hydraulic data (a circuit and every cylinder's).
    fn has_hydraulics(&self) -> bool {
        self.arm.has_hydraulics()
    }

    /// The valve-driven state's layout: dict n, k, pa, pb, ps, e, len.
    fn hydraulic_layout<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        crate::hydraulics::layout_dict(py, &self.arm)
    }

    /// The events of `simulate_valves`: the limits, then per cylinder
    /// `{cylinder}_a_relief`, `{cylinder}_b_relief`.
    fn valve_event_names(&self) -> Vec<String> {
        self.arm.valve_event_names()
    }

    // ---- load charts and digging forces (docs/model.md §11) -----------

    /// Names of the carrier's tipping lines (empty without a carrier).
    fn tipping_line_names(&self) -> Vec<String> {
        self.arm.tipping_line_names().map(str::to_string).collect()
    }

    /// Mass and centre of mass of the slewing structure: (4,) or (N, 4) =
    /// [mass, com (3)].
    #[pyo3(signature = (q, errors=None))]
    fn center_of_mass<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "center of mass", [(q, "q")], &[4], errors, |a, [q], out| {
            let c = a.center_of_mass(q)?;
            out[0] = c.mass;
            out[1..4].copy_from_slice(c.com.as_slice());
            Ok(())
        })
    }

    /// Lift capacity at poses, packed per `charts::capacity_width`.
    #[pyo3(signature = (q, errors=None))]
    fn capacity_at_pose<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "lift capacity", [(q, "q")], &[crate::charts::capacity_width(self.n)], errors, |a, [q], out| {
            crate::charts::put_capacity(&a.capacity_at_pose(q)?, out);
            Ok(())
        })
    }

    /// Lift capacity at points (reach, height) of the plane turned to
    /// `slew` (each (1,) or (N, 1); `pitch` the same or None), packed per
    /// `charts::capacity_width`.
    #[pyo3(signature = (reach, height, slew, pitch=None, errors=None))]
    fn lift_capacity<'py>(
        &self,
        py: Python<'py>,
        reach: &Bound<'py, PyAny>,
        height: &Bound<'py, PyAny>,
        slew: &Bound<'py, PyAny>,
        pitch: Option<&Bound<'py, PyAny>>,
        errors: Option<&str>,
    ) -> Batch<'py> {
        let on_error = OnError::parse(errors)?;
        let mut inputs = vec![Input::new(reach, "reach", 1)?, Input::new(height, "height", 1)?, Input::new(slew, "slew", 1)?];
        if let Some(p) = pitch {
            inputs.push(Input::new(p, "pitch", 1)?);
        }
        let refs: Vec<&Input<'py>> = inputs.iter().collect();
        let has_pitch = pitch.is_some();
        let arm = &self.arm;
        batch::run(py, "lift capacity", &refs, &[crate::charts::capacity_width(self.n)], on_error, |v, i, out| {
            let p = has_pitch.then(|| v[3].scalar(i));
            crate::charts::put_capacity(&arm.lift_capacity(v[0].scalar(i), v[1].scalar(i), v[2].scalar(i), p)?, out);
            Ok(())
        })
    }

    /// Digging force of cylinder `k` (0-based) pushing (`direction` +1) or
    /// pulling (-1) at its relief pressure, at poses: packed per
    /// `charts::DIGGING_WIDTH`.
    #[pyo3(signature = (q, k, direction, errors=None))]
    fn digging_force<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, k: usize, direction: i32, errors: Option<&str>) -> Batch<'py> {
        self.each(py, "digging force", [(q, "q")], &[crate::charts::DIGGING_WIDTH], errors, |a, [q], out| {
            crate::charts::put_digging(&a.digging_force(q, k, direction)?, out);
            Ok(())
        })
    }

    /// Each cylinder's relief pressure, Pa (empty without hydraulic data).
    fn relief_pressures(&self) -> Vec<f64> {
        crate::hydraulics::relief_pressures(&self.arm)
    }

    /// Hydraulic inverse dynamics, packed per `hydraulics::hid_width`:
    /// (1 + 11K + 4,) or (N, 1 + 11K + 4). `raise_on_relief`: a state over
    /// relief fails with ReliefError.
    #[pyo3(signature = (q, qd, qdd, raise_on_relief=false, errors=None))]
    fn hydraulic_inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        raise_on_relief: bool,
        errors: Option<&str>,
    ) -> Batch<'py> {
        let on_error = OnError::parse(errors)?;
        let (q, qd, qdd) = (self.states(q, "q")?, self.states(qd, "qd")?, self.states(qdd, "qdd")?);
        crate::hydraulics::inverse_dynamics(py, &self.arm, &q, &qd, &qdd, raise_on_relief, on_error)
    }

    /// The packed valve-driven state (len,) from q, q̇ (n,), p_a, p_b (K,)
    /// and the supply pressure (constant-flow pump only).
    #[pyo3(signature = (q, qd, p_a, p_b, p_s=None))]
    fn hydraulic_state<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        p_a: &Bound<'py, PyAny>,
        p_b: &Bound<'py, PyAny>,
        p_s: Option<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let k = self.arm.links();
        let (q, qd) = (Input::single(q, "q", self.n)?, Input::single(qd, "qd", self.n)?);
        let (pa, pb) = (Input::single(p_a, "p_a", k)?, Input::single(p_b, "p_b", k)?);
        let (y, len) = crate::hydraulics::state(&self.arm, &q, &qd, &pa, &pb, p_s).map_err(|e| to_pyerr(py, e))?;
        Ok(PyArray1::from_slice(py, &y.as_slice()[..len]))
    }

    /// dy/dt of the valve-driven model: y (len,) or (N, len), spool (K,) or
    /// (N, K), slew_torque (1,) or (N, 1); returns (len,) or (N, len).
    #[pyo3(signature = (y, spool, slew_torque, end_stops=true, errors=None))]
    fn hydraulic_rhs<'py>(
        &self,
        py: Python<'py>,
        y: &Bound<'py, PyAny>,
        spool: &Bound<'py, PyAny>,
        slew_torque: &Bound<'py, PyAny>,
        end_stops: bool,
        errors: Option<&str>,
    ) -> Batch<'py> {
        crate::hydraulics::rhs(py, &self.arm, y, spool, slew_torque, end_stops, OnError::parse(errors)?)
    }

    /// Simulates the valve-driven arm from (q0, q̇0) and the chamber
    /// pressures p0 (default: the meter-in holding pressures at q0) over
    /// t_span; returns a dict. `options`: the keyword options
    /// (`options::valve_sim_options`), each None or absent for the core's
    /// default.
    #[pyo3(signature = (q0, qd0, t_span, valves, p0=None, tau=None, **options))]
    #[allow(clippy::too_many_arguments)]
    fn simulate_valves<'py>(
        &self,
        py: Python<'py>,
        q0: &Bound<'py, PyAny>,
        qd0: &Bound<'py, PyAny>,
        t_span: (f64, f64),
        valves: &Bound<'py, PyAny>,
        p0: Option<(Vec<f64>, Vec<f64>, Option<f64>)>,
        tau: Option<&Bound<'py, PyAny>>,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (q0, qd0) = (Input::single(q0, "q0", self.n)?, Input::single(qd0, "qd0", self.n)?);
        crate::hydraulics::simulate(py, &self.arm, &q0, &qd0, t_span, valves, p0, tau, options)
    }

    /// Names of the integrators of `simulate` and `simulate_valves`.
    #[staticmethod]
    fn methods() -> Vec<&'static str> {
        crate::options::METHODS.iter().map(|(n, _)| *n).collect()
    }

    /// Names of the built-in force profiles of `simulate`.
    #[staticmethod]
    fn force_profiles() -> Vec<&'static str> {
        crate::simulate::profiles()
    }
}

/// The names of the presets, the default first.
#[pyfunction]
pub fn preset_names() -> Vec<&'static str> {
    hydroarm::presets::NAMES.to_vec()
}

/// A preset's description file (TOML), as shipped.
#[pyfunction]
pub fn preset_text(py: Python<'_>, name: &str) -> PyResult<&'static str> {
    match hydroarm::presets::text(name) {
        Some(t) => Ok(t),
        // The core's error for an unknown preset names the known ones.
        None => Err(match hydroarm::presets::description(name) {
            Err(e) => to_pyerr(py, e),
            Ok(_) => InputError::new_err(format!("preset {name:?} has no text")),
        }),
    }
}
