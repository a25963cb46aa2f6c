//! The hydraulic layer (docs/model.md §10) for Python: hydraulic inverse
//! dynamics (batched, GIL released), the valve-driven state and right-hand
//! side (for checking against other integrators), and valve-driven
//! simulation. Every number comes from the core; this module packs and
//! unpacks arrays and maps errors.

use crate::batch::{self, Batch, Coded, Input, OnError};
use crate::errors::{code_of, to_pyerr, to_pyerr_at, InputError, OptionError, ReliefError, RELIEF_CODE};
use crate::simulate::{put_outcome, Displayed};
use hydroarm::hydraulics::rhs::{Layout, ENERGY_NAMES};
use hydroarm::{Arm, Command, Coords, Error, FixedVec, HState, ValveSimulation, MAX_LINKS};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple};


/// Each cylinder's relief pressure p_rel (Pa, link order), from the
/// description: the value the core's relief valves and `over_relief` use.
/// Empty for an arm without hydraulic data.
pub fn relief_pressures(arm: &Arm) -> Vec<f64> {
    if !arm.has_hydraulics() {
        return Vec::new();
    }
    arm.description()
        .links
        .iter()
        .map(|l| l.cylinder.hydraulics.as_ref().map_or(f64::NAN, |h| h.relief_pressure))
        .collect()
}

/// The valve-driven state's layout, or the core's error for an arm without
/// hydraulic data.
pub fn layout(py: Python<'_>, arm: &Arm) -> PyResult<Layout> {
    arm.hydraulic_layout().map_err(|e| to_pyerr(py, e))
}

/// The layout as a dict: `n`, `k`, `pa`, `pb`, `ps` (None without a
/// constant-flow pump), `e`, `len`.
pub fn layout_dict<'py>(py: Python<'py>, arm: &Arm) -> PyResult<Bound<'py, PyDict>> {
    let l = layout(py, arm)?;
    let d = PyDict::new(py);
    d.set_item("n", l.n)?;
    d.set_item("k", l.k)?;
    d.set_item("pa", l.pa)?;
    d.set_item("pb", l.pb)?;
    d.set_item("ps", l.ps)?;
    d.set_item("e", l.e)?;
    d.set_item("len", l.len)?;
    Ok(d)
}

/// The names of the energy integrals, state order.
pub fn energy_names() -> Vec<&'static str> {
    ENERGY_NAMES.to_vec()
}

// ---- hydraulic inverse dynamics ----------------------------------------

/// Width of one state's packed hydraulic inverse dynamics for K cylinders:
/// `[slew_torque, rigid (K), friction (K), force (K), p_a (K), p_b (K),
/// q_a (K), q_b (K), power (K), over_relief (K, 0 or 1), p_loaded (K),
/// loaded_b (K, 0 for chamber A, 1 for B), total_power, pump_flow,
/// pump_pressure, pump_power]`.
pub fn hid_width(k: usize) -> usize {
    1 + 11 * k + 4
}

/// The chamber that holds the load under meter-in (docs/model.md §10.3):
/// A (cap side) where the force F ≥ 0, B (rod side) where F < 0; the
/// other is at the back pressure. By the force's sign, not by the larger
/// pressure: for a small F ≥ 0 the loaded p_A = (F + p_r A_B)/A_A is below
/// p_r = p_B.
fn loaded_is_b(force: f64) -> bool {
    force < 0.0
}

/// A state's failure: the model's, or (with `on_relief="raise"`) a
/// chamber above its relief pressure.
enum HidError {
    Model(Error),
    Relief { cylinder: usize, chamber: &'static str, pressure: f64, relief: f64 },
}

impl From<Error> for HidError {
    fn from(e: Error) -> Self {
        HidError::Model(e)
    }
}

impl Coded for HidError {
    fn code(&self) -> u8 {
        match self {
            HidError::Model(e) => code_of(e),
            HidError::Relief { .. } => RELIEF_CODE,
        }
    }
}

/// Hydraulic inverse dynamics of (q, q̇, q̈), one state or a batch, packed
/// per [`hid_width`]. `raise_on_relief`: a state whose loaded chamber is
/// above its relief pressure fails with `ReliefError` (in index order with
/// the model's errors, as the loop over the states would).
pub fn inverse_dynamics<'py>(
    py: Python<'py>,
    arm: &Arm,
    q: &Input<'py>,
    qd: &Input<'py>,
    qdd: &Input<'py>,
    raise_on_relief: bool,
    on_error: OnError,
) -> Batch<'py> {
    // The arm-level error first, whatever the batch (an empty batch too).
    layout(py, arm)?;
    let k = arm.links();
    let relief = relief_pressures(arm);
    let names = arm.cylinder_names().to_vec();
    let relief_ref = &relief;
    batch::run_with(
        py,
        "hydraulic inverse dynamics",
        &[q, qd, qdd],
        &[hid_width(k)],
        on_error,
        |v, i, out| {
            let h = arm.hydraulic_inverse_dynamics(v[0].row(i), v[1].row(i), v[2].row(i))?;
            out[0] = h.slew_torque;
            let fields: [&[f64]; 8] = [h.rigid(), h.friction(), h.force(), h.p_a(), h.p_b(), h.q_a(), h.q_b(), h.power()];
            for (j, f) in fields.iter().enumerate() {
                out[1 + j * k..1 + (j + 1) * k].copy_from_slice(f);
            }
            let flags = 1 + 8 * k;
            let mut first: Option<HidError> = None;
            for c in 0..k {
                let b = loaded_is_b(h.force()[c]);
                let loaded = if b { h.p_b()[c] } else { h.p_a()[c] };
                let over = loaded > relief_ref[c];
                out[flags + c] = if over { 1.0 } else { 0.0 };
                out[flags + k + c] = loaded;
                out[flags + 2 * k + c] = if b { 1.0 } else { 0.0 };
                if over && first.is_none() {
                    let chamber = if b { "B" } else { "A" };
                    first = Some(HidError::Relief { cylinder: c, chamber, pressure: loaded, relief: relief_ref[c] });
                }
            }
            let tail = flags + 3 * k;
            out[tail..tail + 4].copy_from_slice(&[h.total_power, h.pump_flow, h.pump_pressure, h.pump_power]);
            match first {
                Some(e) if raise_on_relief => Err(e),
                _ => Ok(()),
            }
        },
        |py, e, at| match e {
            HidError::Model(e) => to_pyerr_at(py, e, at),
            HidError::Relief { cylinder, chamber, pressure, relief } => {
                let name = &names[cylinder];
                let prefix = at.map(|(label, i)| format!("{label} {i}: ")).unwrap_or_default();
                let err = ReliefError::new_err(format!(
                    "{prefix}cylinder {name:?} needs p_{chamber} = {:.4} MPa, above its relief pressure \
                     {:.4} MPa: the circuit cannot give this motion (on_relief=\"raise\")",
                    pressure * 1e-6,
                    relief * 1e-6
                ));
                let value = err.value(py);
                let _ = value.setattr("index", at.map(|(_, i)| i));
                let _ = value.setattr("cylinder", name.as_str());
                let _ = value.setattr("chamber", chamber);
                let _ = value.setattr("pressure", pressure);
                let _ = value.setattr("relief", relief);
                err
            }
        },
    )
}

// ---- the valve-driven state and right-hand side -------------------------

/// A packed valve-driven state (layout `len`) from q, q̇, the chamber
/// pressures and the supply pressure (constant-flow pump only).
pub fn state(arm: &Arm, q: &[f64], qd: &[f64], p_a: &[f64], p_b: &[f64], p_s: Option<f64>) -> hydroarm::Result<(HState, usize)> {
    let l = arm.hydraulic_layout()?;
    if p_s.is_some() && l.ps.is_none() {
        return Err(Error::InvalidOption {
            name: "p_s",
            value: p_s.unwrap_or(f64::NAN),
            requirement: "only an arm with a constant-flow pump (hydraulics.pump_flow) has a supply pressure state",
        });
    }
    Ok((arm.hydraulic_state(q, qd, p_a, p_b, p_s)?, l.len))
}

/// dy/dt of the valve-driven model at y (L,) under spool (K,) and slew
/// torque (1,), one state or a batch: (L,) or (N, L).
pub fn rhs<'py>(
    py: Python<'py>,
    arm: &Arm,
    y: &Bound<'py, PyAny>,
    spool: &Bound<'py, PyAny>,
    slew_torque: &Bound<'py, PyAny>,
    end_stops: bool,
    on_error: OnError,
) -> Batch<'py> {
    let l = layout(py, arm)?;
    let (y, spool, slew) = (Input::new(y, "y", l.len)?, Input::new(spool, "spool", l.k)?, Input::new(slew_torque, "slew_torque", 1)?);
    batch::run(py, "valve-driven right-hand side", &[&y, &spool, &slew], &[l.len], on_error, |v, i, out| {
        let mut s = HState::zeros();
        s.as_mut_slice()[..l.len].copy_from_slice(v[0].row(i));
        let cmd = Command { spool: FixedVec::from_slice(v[1].row(i)).unwrap_or(FixedVec::zeros(0)), slew_torque: v[2].scalar(i) };
        let (dy, _) = arm.hydraulic_rhs(&s, &cmd, end_stops)?;
        out.copy_from_slice(&dy.as_slice()[..l.len]);
        Ok(())
    })
}

// ---- valve-driven simulation ---------------------------------------------

/// The spools: constant (no Python during the run) or a callable
/// `valves(t, q, qd, p_a, p_b)`.
enum Valves<'py> {
    Constant(FixedVec<MAX_LINKS>),
    Callable(Bound<'py, PyAny>),
}

/// The slew torque: none, constant, or a callable `tau(t, q, qd)`.
enum Slew<'py> {
    Constant(f64),
    Callable(Bound<'py, PyAny>),
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into())
}

/// K spool positions from what a valve callable returned (or the constant).
fn spools(obj: &Bound<'_, PyAny>, k: usize, what: &str) -> PyResult<FixedVec<MAX_LINKS>> {
    if let Ok(a) = obj.extract::<PyReadonlyArray1<'_, f64>>()
        && let Ok(s) = a.as_slice()
        && s.len() == k
    {
        return Ok(FixedVec::from_slice(s).unwrap_or(FixedVec::zeros(0)));
    }
    if obj.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err(format!("{what} must be {k} spool positions, got a str")));
    }
    match obj.extract::<Vec<f64>>() {
        Ok(v) if v.len() == k => Ok(FixedVec::from_slice(&v).unwrap_or(FixedVec::zeros(0))),
        Ok(v) => Err(InputError::new_err(format!("{what} must be {k} spool positions (one per cylinder), got {}", v.len()))),
        Err(_) => Err(PyTypeError::new_err(format!("{what} must be {k} spool positions, got {}", type_name(obj)))),
    }
}

/// What a valve callable returned: K spools, or `(spools, slew_torque)`.
/// A 2-tuple whose first item is not a number is the second form (so that
/// a 2-tuple of numbers stays the spools of a two-cylinder arm).
fn command_from(obj: &Bound<'_, PyAny>, k: usize, slew_given: bool) -> PyResult<(FixedVec<MAX_LINKS>, Option<f64>)> {
    if let Ok(t) = obj.cast::<PyTuple>()
        && t.len() == 2
        && t.get_item(0)?.extract::<f64>().is_err()
    {
        if slew_given {
            return Err(OptionError::new_err(
                "valves(t, q, qd, p_a, p_b) returned a slew torque while tau gives one too: give it in one place",
            ));
        }
        let u = spools(&t.get_item(0)?, k, "valves(t, q, qd, p_a, p_b)[0]")?;
        let tau: f64 = t.get_item(1)?.extract().map_err(|_| {
            PyTypeError::new_err("valves(t, q, qd, p_a, p_b)[1] must be the slew torque, a number (N·m)")
        })?;
        return Ok((u, Some(tau)));
    }
    Ok((spools(obj, k, "valves(t, q, qd, p_a, p_b)")?, None))
}

/// Runs one valve-driven simulation; the result as a dict (the Python
/// wrapper builds its `ValveSimulation`).
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    arm: &Arm,
    q0: &[f64],
    qd0: &[f64],
    t_span: (f64, f64),
    valves: &Bound<'py, PyAny>,
    p0: Option<(Vec<f64>, Vec<f64>, Option<f64>)>,
    tau: Option<&Bound<'py, PyAny>>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let l = layout(py, arm)?;
    let (n, k) = (l.n, l.k);
    let slews = arm.slews();
    // terminal=True: every event but the dead points (which always end a run).
    let every: Vec<String> = arm.valve_event_names().into_iter().filter(|e| !e.ends_with("_dead_point")).collect();
    let opts = crate::options::valve_sim_options(crate::options::Keywords::new(options)?, &every)?;
    let valves = if valves.is_callable() {
        Valves::Callable(valves.clone())
    } else {
        Valves::Constant(spools(valves, k, "valves").map_err(|e| {
            if e.is_instance_of::<PyTypeError>(py) {
                PyTypeError::new_err(format!(
                    "valves must be {k} constant spool positions or a callable valves(t, q, qd, p_a, p_b), got {}",
                    type_name(valves)
                ))
            } else {
                e
            }
        })?)
    };
    if let Valves::Constant(u) = &valves
        && let Some((i, x)) = u.iter().enumerate().find(|(_, x)| !x.is_finite())
    {
        return Err(InputError::new_err(format!("input valves[{i}] = {x} is not finite")));
    }
    let slew = match tau {
        None => None,
        Some(t) if t.is_callable() => Some(Slew::Callable(t.clone())),
        Some(t) => match t.extract::<f64>() {
            Ok(v) => Some(Slew::Constant(v)),
            Err(_) => {
                return Err(PyTypeError::new_err(format!(
                    "with valves, tau is the slew torque only: a number (N·m) or a callable tau(t, q, qd) -> float, got {}",
                    type_name(t)
                )));
            }
        },
    };
    if slew.is_some() && !slews {
        return Err(OptionError::new_err(format!(
            "tau: with valves, tau is the slew torque only, and arm {:?} does not slew",
            arm.description().name
        )));
    }
    if let Some(Slew::Constant(v)) = slew
        && !v.is_finite()
    {
        return Err(InputError::new_err(format!("input tau = {v} is not finite")));
    }
    // The start: the given pressures, or the meter-in holding pressures.
    let (pa0, pb0, ps0) = match p0 {
        Some(p) => p,
        None => {
            let zero = vec![0.0; n];
            let h = arm.hydraulic_inverse_dynamics(q0, &zero, &zero).map_err(|e| to_pyerr(py, e))?;
            (h.p_a().to_vec(), h.p_b().to_vec(), None)
        }
    };
    let (y0, _) = state(arm, q0, qd0, &pa0, &pb0, ps0).map_err(|e| to_pyerr(py, e))?;
    let constant_slew = match &slew {
        None => Some(0.0),
        Some(Slew::Constant(v)) => Some(*v),
        Some(Slew::Callable(_)) => None,
    };
    if let (Valves::Constant(u), Some(tau)) = (&valves, constant_slew) {
        let cmd = Command { spool: *u, slew_torque: tau };
        let sim = py
            .detach(|| {
                let ctrl = |_t: f64, _q: &Coords, _qd: &Coords, _pa: &[f64], _pb: &[f64]| -> Result<Command, core::convert::Infallible> { Ok(cmd) };
                arm.simulate_valves(ctrl, t_span, &y0, &opts)
            })
            .map_err(|e| to_pyerr(py, e))?;
        return to_dict(py, arm, &sim, opts.end_stops);
    }
    // Python in the loop: the first exception raised is kept and re-raised
    // as it is, whether the integrator or the output pass met it.
    let mut raised: Option<PyErr> = None;
    let ctrl = |t: f64, q: &Coords, qd: &Coords, pa: &[f64], pb: &[f64]| -> Result<Command, Displayed> {
        let call = || -> PyResult<Command> {
            let (u, tau_v) = match &valves {
                Valves::Constant(u) => (*u, None),
                Valves::Callable(f) => {
                    let r = f.call1((
                        t,
                        PyArray1::from_slice(py, q),
                        PyArray1::from_slice(py, qd),
                        PyArray1::from_slice(py, pa),
                        PyArray1::from_slice(py, pb),
                    ))?;
                    command_from(&r, k, slew.is_some())?
                }
            };
            let slew_torque = match (&slew, tau_v) {
                (_, Some(v)) => v,
                (None, None) => 0.0,
                (Some(Slew::Constant(v)), None) => *v,
                (Some(Slew::Callable(f)), None) => {
                    let r = f.call1((t, PyArray1::from_slice(py, q), PyArray1::from_slice(py, qd)))?;
                    r.extract::<f64>().map_err(|_| {
                        PyTypeError::new_err(format!("tau(t, q, qd) must return the slew torque, a number (N·m), got {}", type_name(&r)))
                    })?
                }
            };
            Ok(Command { spool: u, slew_torque })
        };
        call().map_err(|e| {
            let text = e.to_string();
            if raised.is_none() {
                raised = Some(e);
            }
            Displayed(text)
        })
    };
    let sim = arm.simulate_valves(ctrl, t_span, &y0, &opts).map_err(|e| to_pyerr(py, e))?;
    if let Some(e) = raised {
        return Err(e);
    }
    to_dict(py, arm, &sim, opts.end_stops)
}

/// `(m, K)` rows of the first K entries of each per-cylinder array.
fn per_cylinder<'py>(py: Python<'py>, rows: impl Iterator<Item = [f64; MAX_LINKS]>, k: usize) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let mut flat = Vec::new();
    let mut m = 0;
    for r in rows {
        flat.extend_from_slice(&r[..k]);
        m += 1;
    }
    PyArray1::from_vec(py, flat).reshape([m, k])
}

fn coords_rows<'py>(py: Python<'py>, v: &[Coords], n: usize) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let flat: Vec<f64> = v.iter().flat_map(|x| x.iter().copied()).collect();
    PyArray1::from_vec(py, flat).reshape([v.len(), n])
}

/// The result as a dict (the Python wrapper builds its `ValveSimulation`);
/// `end_stops`: whether the cushions acted (their forces are then
/// `end_stop_forces`, else None, as a force-driven run reports them).
fn to_dict<'py, E: std::fmt::Display>(py: Python<'py>, arm: &Arm, sim: &ValveSimulation<E>, end_stops: bool) -> PyResult<Bound<'py, PyDict>> {
    let l = sim.layout;
    let (n, k) = (l.n, l.k);
    let m = sim.t.len();
    let d = PyDict::new(py);
    d.set_item("t", PyArray1::from_slice(py, &sim.t))?;
    d.set_item("q", coords_rows(py, &sim.q, n)?)?;
    d.set_item("qd", coords_rows(py, &sim.qd, n)?)?;
    d.set_item("p_a", per_cylinder(py, sim.p_a.iter().copied(), k)?)?;
    d.set_item("p_b", per_cylinder(py, sim.p_b.iter().copied(), k)?)?;
    d.set_item("dp_a", per_cylinder(py, sim.dp_a.iter().copied(), k)?)?;
    d.set_item("dp_b", per_cylinder(py, sim.dp_b.iter().copied(), k)?)?;
    let aux = &sim.aux;
    d.set_item("q_a", per_cylinder(py, aux.iter().map(|a| a.q_a), k)?)?;
    d.set_item("q_b", per_cylinder(py, aux.iter().map(|a| a.q_b), k)?)?;
    d.set_item("q_relief_a", per_cylinder(py, aux.iter().map(|a| a.q_relief_a), k)?)?;
    d.set_item("q_relief_b", per_cylinder(py, aux.iter().map(|a| a.q_relief_b), k)?)?;
    d.set_item("q_makeup_a", per_cylinder(py, aux.iter().map(|a| a.q_makeup_a), k)?)?;
    d.set_item("q_makeup_b", per_cylinder(py, aux.iter().map(|a| a.q_makeup_b), k)?)?;
    d.set_item("force", per_cylinder(py, aux.iter().map(|a| a.force), k)?)?;
    d.set_item("friction", per_cylinder(py, aux.iter().map(|a| a.friction), k)?)?;
    let end_stop = per_cylinder(py, aux.iter().map(|a| a.end_stop), k)?;
    d.set_item("end_stop", &end_stop)?;
    d.set_item("end_stops", end_stops)?;
    if end_stops {
        d.set_item("end_stop_forces", end_stop)?;
    } else {
        d.set_item("end_stop_forces", py.None())?;
    }
    d.set_item("power", per_cylinder(py, aux.iter().map(|a| a.power), k)?)?;
    d.set_item("spool", per_cylinder(py, aux.iter().map(|a| a.spool), k)?)?;
    d.set_item("pump_flow", PyArray1::from_vec(py, aux.iter().map(|a| a.pump_flow).collect()))?;
    d.set_item("p_supply", PyArray1::from_vec(py, aux.iter().map(|a| a.p_supply).collect()))?;
    let e: Vec<f64> = sim.energy.iter().flat_map(|e| [e.kinetic, e.potential, e.total]).collect();
    d.set_item("energy", PyArray1::from_vec(py, e).reshape([m, 3])?)?;
    let en: Vec<f64> = sim.energies.iter().flat_map(|e| e.iter().copied()).collect();
    d.set_item("energies", PyArray1::from_vec(py, en).reshape([m, ENERGY_NAMES.len()])?)?;
    // The loop-closure residual at each output point, as the rigid
    // simulation reports it (the core's valve-driven run does not).
    let residual: Vec<f64> = sim
        .q
        .iter()
        .map(|q| {
            arm.closure(q)
                .and_then(|cl| arm.residual(&cl.s()))
                .map_or(f64::NAN, |f| f.amax())
        })
        .collect();
    d.set_item("residual", PyArray1::from_vec(py, residual))?;
    put_outcome(&d, &sim.crossings, &sim.status)?;
    let y = &sim.y_final.as_slice()[..l.len];
    d.set_item("t_final", sim.t_final)?;
    d.set_item("y_final", PyArray1::from_slice(py, y))?;
    d.set_item("q_final", PyArray1::from_slice(py, &y[..n]))?;
    d.set_item("qd_final", PyArray1::from_slice(py, &y[n..2 * n]))?;
    d.set_item("nfev", sim.nfev)?;
    d.set_item("n_accepted", sim.n_accepted)?;
    d.set_item("n_rejected", sim.n_rejected)?;
    d.set_item("switched_at", sim.switched_at)?;
    Ok(d)
}
