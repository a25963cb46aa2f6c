//! The paper's arm as an adapter over the general core (docs/model.md §6,
//! §9): C. A. My and V. M. Hoan (2019). Its flat parameters ([`Params`],
//! under the paper's names, turned into a general description), their
//! errors in the paper's names, its files, and its cases — the inputs and
//! force law of its figures as functions of time. The general [`Arm`] knows
//! nothing of them: an arm built here is an arm like any other.

pub mod params;

pub use params::{AssemblyMode, Params};

#[cfg(feature = "std")]
use crate::files::{self, in_file, Format};
use crate::description::Description;
use crate::error::Result;
use crate::fixed::Coords;
use crate::model::arm::Arm;
use crate::Vector3;
use core::f64::consts::PI;
#[cfg(not(feature = "std"))]
use crate::prelude::Float;
#[cfg(feature = "std")]
use std::path::Path;

/// The paper's arm with the given flat parameters: validates them
/// ([`Params::validate`]) and builds the arm of [`Params::to_description`].
/// An error of the description it builds names the flat parameter behind
/// the field (`d4_max`, not `links[0].cylinder.stroke[1]`).
///
/// ```
/// use hydroarm::paper::{self, Params};
/// let arm = paper::arm(&Params { m3: 0.0, ..Params::default() }).unwrap();
/// assert_eq!(arm.coordinate_names(), ["theta1", "d4", "d7"]);
/// let e = paper::arm(&Params { d4_max: 0.1, d4_min: 0.2, ..Params::default() }).unwrap_err();
/// assert!(e.to_string().contains("d4"));
/// ```
pub fn arm(params: &Params) -> Result<Arm> {
    params.validate()?;
    Arm::from_description(params.to_description()).map_err(|e| params::name_parameter(e, params))
}

/// Loads an arm from a `.toml` or `.json` file that holds either a
/// description (it has `links`) or the paper's flat parameters (`l1 … m7`,
/// limits; missing ones take the paper's values) — the files of earlier
/// versions, which knew only this arm.
#[cfg(feature = "std")]
pub fn load(path: impl AsRef<Path>) -> Result<Arm> {
    let path = path.as_ref();
    let text = files::read(path)?;
    let json = matches!(Format::of(path)?, Format::Json);
    from_str_as(&text, json).map_err(|e| in_file(e, path))
}

/// As [`load`], from TOML text.
pub fn from_toml_str(text: &str) -> Result<Arm> {
    from_str_as(text, false)
}

/// As [`load`], from JSON text.
pub fn from_json_str(text: &str) -> Result<Arm> {
    from_str_as(text, true)
}

/// Whether a file's text is a description: it has a `links` key.
pub fn is_description(text: &str, json: bool) -> bool {
    if json {
        serde_json::from_str::<serde_json::Value>(text).ok().and_then(|v| v.get("links").map(|_| ())).is_some()
    } else {
        toml::from_str::<toml::Table>(text).ok().is_some_and(|t| t.contains_key("links"))
    }
}

fn from_str_as(text: &str, json: bool) -> Result<Arm> {
    match (is_description(text, json), json) {
        (true, false) => Arm::from_description(Description::from_toml_str(text)?),
        (true, true) => Arm::from_description(Description::from_json_str(text)?),
        (false, false) => arm(&Params::from_toml_str(text)?),
        (false, true) => arm(&Params::from_json_str(text)?),
    }
}

/// The force law of the paper's forward-dynamics case as a simulation's
/// force law: τ(t) = [`forces`]`(t)`, whatever the state.
pub fn force_law(t: f64, _q: &Coords, _qd: &Coords) -> core::result::Result<Coords, core::convert::Infallible> {
    let f = forces(t);
    Ok(Coords::from([f[0], f[1], f[2]]))
}

/// End time of the paper's kinematic and inverse-dynamic cases, s.
pub const T_END: f64 = 10.0;

/// The forward-kinematics (and inverse-dynamics) inputs of paper §2.2:
/// θ1 = πt/18, d4 = 0.1 + 0.005t, d7 = 0.1 + 0.02t. Returns (q, q̇, q̈).
pub fn fk_inputs(t: f64) -> (Vector3, Vector3, Vector3) {
    (
        Vector3::new(PI * t / 18.0, 0.1 + 0.005 * t, 0.1 + 0.02 * t),
        Vector3::new(PI / 18.0, 0.005, 0.02),
        Vector3::zeros(),
    )
}

/// The closed-form end-effector path E(t) printed in paper §2.3 (m). It is
/// the forward-kinematics path of [`fk_inputs`] for the paper's arm.
///
/// Its square roots are real only for t ∈ [−5, 35] s; outside that (and for
/// a non-finite t) the result is NaN, which every consumer (IK, the Python
/// binding) refuses as a non-finite input.
pub fn ik_path(t: f64) -> Vector3 {
    let (s1, c1) = (PI * t / 18.0).sin_cos();
    let r1 = (92_160_000.0 - ((t + 100.0).powi(2) - 10_000.0).powi(2)).sqrt();
    let r2 = (2_560_000.0 - ((t + 25.0).powi(2) - 2000.0).powi(2)).sqrt();
    let a = (0.5 + (t * t / 1600.0 + t / 32.0 - 55.0 / 64.0)) / 8000.0 * r1;
    let b = t * (t + 200.0) / 12_800_000.0 * r2;
    let rho = a - b;
    let z = r2 * r1 / 12_800_000.0 + t.powi(4) / 12_800_000.0 + t.powi(3) / 51_200.0 + 377.0 * t * t / 512_000.0
        - 23.0 * t / 2560.0
        + 0.7;
    Vector3::new(rho * c1, rho * s1, z)
}

/// The applied forces of the paper's forward-dynamics case (§3.1):
/// τ1 = 1.5 sin 2t N·m, F4 = 50(20 + t) N, F7 = 30(20 − t) N.
pub fn forces(t: f64) -> Vector3 {
    Vector3::new(1.5 * (2.0 * t).sin(), 50.0 * (20.0 + t), 30.0 * (20.0 - t))
}

/// Initial state of the paper's forward-dynamics case (docs/model.md §9): the
/// paper states none; q(0) = (0, 0.1, 0.1), q̇(0) = 0.
pub fn fd_initial_state() -> (Vector3, Vector3) {
    (Vector3::new(0.0, 0.1, 0.1), Vector3::zeros())
}
