//! What an arm file says (docs/model.md §2): plain serde types, no math.
//!
//! An arm is a base (slewing or fixed), a chain of links in the vertical arm
//! plane, each pinned to the one before and driven by one hydraulic
//! cylinder, directly or through a four-bar linkage, and a payload at the
//! tool point. Points (pivots, pins, the tool, points of interest) are named
//! once, on the link that carries them, in that link's frame; everything
//! else refers to them by name. Lengths are in m, masses in kg, inertias in
//! kg·m², angles in rad.
//!
//! Files are TOML or JSON with these field names. An unknown field is an
//! error (a typo must not fall back to a default); optional fields have the
//! defaults their docs give. [`crate::Arm::from_description`] checks the
//! rules of docs/model.md §2, names the field that breaks one and compiles a
//! valid description.


use crate::prelude::*;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use alloc::collections::BTreeMap;


/// A point of a link, in the link's frame (x, y), m.
pub type Point2 = [f64; 2];

/// The whole arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Description {
    /// The arm's name (free text, e.g. `"compact-excavator"`).
    pub name: String,
    /// Where the data come from, and which numbers are assumptions.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub source: String,
    /// Gravitational acceleration along −h, m/s² (default 9.81).
    #[serde(default = "default_g")]
    pub g: f64,
    /// A loop whose |sin μ| is below this counts as at a dead point; in
    /// [1e-9, 1) (default 0.01).
    #[serde(default = "default_margin")]
    pub dead_point_margin: f64,
    /// The tool point (end effector): the name of a point of the last link.
    pub tool: String,
    /// Whether a cylinder's stroke range may reach past the strokes at
    /// which its loop can close (those strokes are then refused at run
    /// time, and validation warns). Default false: that is an error.
    #[serde(default, skip_serializing_if = "is_false")]
    pub allow_partial_assembly: bool,
    /// The slewing base; absent for a fixed base (a planar arm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slew: Option<Slew>,
    /// The base (link 0): the column or upper carriage.
    pub base: Base,
    /// The chain, from the base out (1 to 6 links).
    pub links: Vec<Link>,
    /// The payload at the tool point.
    #[serde(default, skip_serializing_if = "Payload::is_none")]
    pub payload: Payload,
    /// The hydraulic circuit (supply, tank, oil), for the hydraulic layer
    /// (docs/model.md §10); absent: the arm has no hydraulic data.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hydraulics: Option<Circuit>,
    /// The carrier (undercarriage) the arm stands on, for load charts and
    /// digging forces (docs/model.md §11); absent: the arm stands on rigid
    /// ground that never tips.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub carrier: Option<Carrier>,
}

fn default_g() -> f64 {
    9.81
}
fn default_margin() -> f64 {
    0.01
}
fn is_false(b: &bool) -> bool {
    !*b
}
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

// A mass left out and a mass written as 0 are both massless, but only the
// first may be a slip (a body given a length or a centre of mass and no
// mass): validation warns about it (docs/model.md §2.5). A written zero is
// therefore kept as −0.0 (equal to 0.0 in every comparison and every sum),
// the default left as +0.0; a written zero is written back as 0.0.

/// Deserializes a mass, keeping a written 0 as −0.0.
fn written_mass<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v = f64::deserialize(d)?;
    Ok(if v == 0.0 { -0.0 } else { v })
}
/// Serializes a mass (a written zero as 0.0, not -0.0).
fn write_mass<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_f64(if *v == 0.0 { 0.0 } else { *v })
}
/// A mass that was left out (the default +0.0): not serialized.
fn unwritten_mass(x: &f64) -> bool {
    *x == 0.0 && x.is_sign_positive()
}
/// Whether a mass was left out of the file (the default), rather than
/// written, zero or not.
pub(crate) fn mass_left_out(x: f64) -> bool {
    unwritten_mass(&x)
}

/// The slewing base: rotation θ1 about the vertical axis, driven by a
/// torque.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Slew {
    /// The coordinate's name (default `"slew"`); limits are
    /// `{name}_min`, `{name}_max`.
    #[serde(default = "default_slew_name")]
    pub name: String,
    /// Lower slew limit, rad (absent: unlimited).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    /// Upper slew limit, rad (absent: unlimited).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
}

fn default_slew_name() -> String {
    "slew".into()
}

/// Mass properties of one rigid body, in its own frame.
///
/// Either `length` (a slender rod along the frame's x axis from its origin:
/// centre at (length/2, 0), moment m·length²/12 about every axis through
/// the centre across the rod and 0 about the rod) or `com` with an optional
/// `inertia` (default zero: a point mass). A body with neither is massless
/// and must have mass 0. A body with `length` or `com` and no `mass`
/// loads as massless with a warning (write `mass = 0` to mean it).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Mass, kg (≥ 0, default 0; left out with a `length`, `com` or
    /// `inertia` given, a load-time warning; in code, −0.0 says a massless
    /// body is meant, as `mass = 0` in a file does).
    #[serde(default, deserialize_with = "written_mass", serialize_with = "write_mass", skip_serializing_if = "unwritten_mass")]
    pub mass: f64,
    /// Slender-rod length, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// Centre of mass in the body's frame, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub com: Option<Point2>,
    /// Inertia about the centre of mass, body axes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<Inertia>,
}

impl Body {
    /// A slender rod (its mass counts as given, even 0).
    pub fn rod(mass: f64, length: f64) -> Body {
        Body { mass: if mass == 0.0 { -0.0 } else { mass }, length: Some(length), com: None, inertia: None }
    }
    /// Whether nothing is set (a massless body).
    pub fn is_none(&self) -> bool {
        *self == Body::default()
    }
}

/// The inertia tensor about the centre of mass, in body axes (x, y in the
/// arm plane, z across it), kg·m². The body is taken symmetric about the arm
/// plane (no xz, yz products).
///
/// `zz` turns the body in the plane; `xx`, `yy` and `xy` are what the slew
/// rotation sees: a body at in-plane angle φ has the moment
/// xx sin²φ + yy cos²φ + 2 xy sin φ cos φ about the vertical. `xy` is the
/// tensor's entry, −∫xy dm. Left out, `yy` = `zz` and `xx` = 0 (a body
/// slender along its x axis).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inertia {
    /// About the axis across the plane, kg·m².
    pub zz: f64,
    /// About the body's x axis, kg·m² (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub xx: Option<f64>,
    /// About the body's y axis, kg·m² (default `zz`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yy: Option<f64>,
    /// Tensor entry xy (−∫xy dm), kg·m² (default 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub xy: f64,
}

/// The base (link 0): fixed in the arm plane, turning with the slew.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Base {
    /// The base frame's origin in the arm plane: (ρ, h) from the foot of
    /// the slew axis (or the world origin of a fixed base), m; its axes are
    /// ρ (forward) and h (up). Default (0, 0).
    #[serde(default, skip_serializing_if = "is_origin")]
    pub origin: Point2,
    /// Mass, kg (default 0; see [`Body::mass`] for a mass left out).
    #[serde(default, deserialize_with = "written_mass", serialize_with = "write_mass", skip_serializing_if = "unwritten_mass")]
    pub mass: f64,
    /// Centre of mass, base frame, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub com: Option<Point2>,
    /// Inertia about the centre of mass, base axes (only `yy`, the moment
    /// about the vertical, turns with the slew; default zero).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<Inertia>,
    /// Named points of the base (pivots, pins), base frame, m.
    #[serde(default)]
    pub points: BTreeMap<String, Point2>,
}

fn is_origin(p: &Point2) -> bool {
    p[0] == 0.0 && p[1] == 0.0
}

/// One link of the chain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Link {
    /// The link's name (an identifier).
    pub name: String,
    /// The joint: the name of a point of the previous link (the base for
    /// the first), where this link is pinned and where its frame's origin
    /// is.
    pub pivot: String,
    /// Mass, kg (default 0; see [`Body::mass`] for a mass left out).
    #[serde(default, deserialize_with = "written_mass", serialize_with = "write_mass", skip_serializing_if = "unwritten_mass")]
    pub mass: f64,
    /// Slender-rod length along the link's x axis, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// Centre of mass, link frame, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub com: Option<Point2>,
    /// Inertia about the centre of mass, link axes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<Inertia>,
    /// Named points of the link (pins, the next pivot, the tool, points of
    /// interest), link frame, m. The pivot itself is the origin.
    #[serde(default)]
    pub points: BTreeMap<String, Point2>,
    /// The cylinder that drives this joint.
    pub cylinder: Cylinder,
    /// The four-bar linkage the cylinder drives the joint through, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linkage: Option<Linkage>,
}

/// Which side of the line from the triangle's pivot to its fixed pin the
/// moving pin lies on, looking from the pivot along that line: one of a
/// triangle's two assembly modes (docs/model.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// To the left (counter-clockwise).
    Left,
    /// To the right (clockwise).
    Right,
}

impl Side {
    /// +1 for left, −1 for right.
    #[inline]
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
    /// The other side.
    pub fn flipped(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }
}

/// A hydraulic cylinder: a barrel pinned at `from`, a rod pinned at `to`;
/// pin-to-pin length = `closed_length` + stroke d.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cylinder {
    /// The cylinder's name (an identifier).
    pub name: String,
    /// The name of its stroke coordinate in q (default: the cylinder's
    /// name); its limits are `{coordinate}_min`, `{coordinate}_max`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coordinate: Option<String>,
    /// The name of its loop (default: the linkage's name, else the
    /// cylinder's); the dead point is `{loop}_dead_point`.
    #[serde(default, rename = "loop", skip_serializing_if = "Option::is_none")]
    pub loop_name: Option<String>,
    /// The barrel's pin: a point of the previous link or any link before it.
    pub from: String,
    /// The rod's pin: a point of this link (direct drive), or the
    /// linkage's pin.
    pub to: String,
    /// Pin-to-pin length at zero stroke, m (> 0).
    pub closed_length: f64,
    /// The stroke's travel [min, max], m: its end stops.
    pub stroke: [f64; 2],
    /// Assembly mode of the triangle (joint pivot, `from`, `to`): the side
    /// of the line pivot → `from` that `to` lies on. Direct drive only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode: Option<Side>,
    /// The barrel: frame at `from`, x axis towards `to`.
    #[serde(default, skip_serializing_if = "Body::is_none")]
    pub barrel: Body,
    /// The rod: frame at `to`, x axis towards `from`.
    #[serde(default, skip_serializing_if = "Body::is_none")]
    pub rod: Body,
    /// The cylinder's hydraulic data (docs/model.md §10).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hydraulics: Option<CylinderHydraulics>,
}

/// A four-bar linkage (an excavator's bucket): the cylinder's rod drives the
/// pin `pin` that joins a rocker (pinned to the previous link at
/// `rocker_pivot`) and a coupler (pinned to this link at `coupler_pin`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Linkage {
    /// The linkage's name (an identifier).
    pub name: String,
    /// The rocker's pivot: a point of the previous link.
    pub rocker_pivot: String,
    /// The name of the common pin of rocker, coupler and cylinder rod (a
    /// point of the rocker, at (rocker_length, 0) in its frame).
    pub pin: String,
    /// The coupler's pin on this link: a point of this link.
    pub coupler_pin: String,
    /// Rocker length, pivot to pin, m.
    pub rocker_length: f64,
    /// Coupler length, pin to coupler pin, m.
    pub coupler_length: f64,
    /// Assembly mode of the triangle (rocker pivot, cylinder's `from`,
    /// pin): the side of the line rocker pivot → `from` that the pin lies on.
    pub rocker_mode: Side,
    /// Assembly mode of the triangle (joint pivot, pin, coupler pin): the
    /// side of the line joint pivot → pin that the coupler pin lies on.
    pub coupler_mode: Side,
    /// The rocker: frame at its pivot, x axis towards the pin.
    #[serde(default, skip_serializing_if = "Body::is_none")]
    pub rocker: Body,
    /// The coupler: frame at the pin, x axis towards the coupler pin.
    #[serde(default, skip_serializing_if = "Body::is_none")]
    pub coupler: Body,
}

/// The payload at the tool point: a point mass with an optional inertia
/// (tool link's axes).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Payload {
    /// Mass, kg (≥ 0, default 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub mass: f64,
    /// Inertia about the tool point, tool link's axes (default zero).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<Inertia>,
}

/// The carrier (undercarriage, docs/model.md §11): the part of the machine
/// that does not turn with the slew, and the lines it tips about. Its frame
/// is the ground's: origin at the foot of the slew axis, x forward (slew
/// angle 0 points the arm plane along +x), y to the left, z up; m, kg.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Carrier {
    /// The carrier's mass (tracks, frame, blade), kg (≥ 0). Everything that
    /// turns with the slew (the upper carriage, the counterweight) is the
    /// base's mass.
    pub mass: f64,
    /// The carrier's centre of mass (x, y, z), m, in its frame.
    pub com: [f64; 3],
    /// The friction coefficient μ between the carrier and the ground, for
    /// the slipping limit of digging forces; absent: slipping is not a
    /// limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground_friction: Option<f64>,
    /// The lines on the ground the machine tips about (ISO 10567: e.g. the
    /// front and rear idler or sprocket axles, the tracks' centre lines),
    /// one to eight; the machine stands on the side of each that holds the
    /// slew axis.
    pub tipping_lines: Vec<TippingLine>,
}

/// A tipping line: two points (x, y) on the ground, carrier frame, m.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TippingLine {
    /// Its name (e.g. `"front"`), reported as the limit that binds.
    pub name: String,
    /// One point of the line.
    pub a: [f64; 2],
    /// Another point of the line.
    pub b: [f64; 2],
}

impl Payload {
    /// No payload.
    pub fn is_none(&self) -> bool {
        *self == Payload::default()
    }
}

impl Link {
    /// The link's mass properties as a [`Body`].
    pub fn body(&self) -> Body {
        Body { mass: self.mass, length: self.length, com: self.com, inertia: self.inertia.clone() }
    }
    /// The stroke coordinate's name.
    pub fn coordinate_name(&self) -> &str {
        self.cylinder.coordinate.as_deref().unwrap_or(&self.cylinder.name)
    }
    /// The loop's name.
    pub fn loop_name(&self) -> &str {
        match (&self.cylinder.loop_name, &self.linkage) {
            (Some(n), _) => n,
            (None, Some(l)) => &l.name,
            (None, None) => &self.cylinder.name,
        }
    }
}

impl Description {
    /// Parses TOML (no validation; see [`crate::Arm::from_description`]).
    pub fn from_toml_str(text: &str) -> crate::Result<Self> {
        toml::from_str(text).map_err(|e| crate::Error::ParameterFile(format!("TOML: {e}")))
    }

    /// Parses JSON (no validation). An error names the path of the field
    /// it is at (e.g. `links[0].cylinder.mode: unknown variant ...`).
    pub fn from_json_str(text: &str) -> crate::Result<Self> {
        let mut de = serde_json::Deserializer::from_str(text);
        let d: Description = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            if path.is_empty() || path == "." {
                crate::Error::ParameterFile(format!("JSON: {inner}"))
            } else {
                crate::Error::ParameterFile(format!("JSON: {path}: {inner}"))
            }
        })?;
        // Text after the description is an error, as serde_json::from_str has it.
        de.end().map_err(|e| crate::Error::ParameterFile(format!("JSON: {e}")))?;
        Ok(d)
    }

    /// The description as TOML.
    pub fn to_toml_string(&self) -> crate::Result<String> {
        toml::to_string(self).map_err(|e| crate::Error::ParameterFile(format!("TOML: {e}")))
    }

    /// The description as pretty-printed JSON.
    pub fn to_json_string(&self) -> crate::Result<String> {
        serde_json::to_string_pretty(self).map_err(|e| crate::Error::ParameterFile(format!("JSON: {e}")))
    }
}

/// The hydraulic circuit of an arm (docs/model.md §10): a supply at a
/// constant pressure (or a constant-flow pump with a relief valve), a tank,
/// the oil. Pressures in Pa (absolute), flows in m³/s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Circuit {
    /// Supply pressure p_S of a constant-pressure pump, Pa; with
    /// `pump_flow`, the pump's relief setting.
    pub supply_pressure: f64,
    /// Tank pressure p_T, Pa (default 1e5, atmospheric).
    #[serde(default = "default_tank")]
    pub tank_pressure: f64,
    /// Back pressure of the return side in the meter-in assumption of
    /// hydraulic inverse dynamics, Pa (default: the tank pressure).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub back_pressure: Option<f64>,
    /// Effective bulk modulus β_e of oil and hoses, Pa (default 1.4e9).
    #[serde(default = "default_bulk")]
    pub bulk_modulus: f64,
    /// Below about this pressure the oil releases air and its stiffness
    /// falls smoothly to zero (β(p) = β_e (1 − e^(−p/p_c))), so that no
    /// chamber pressure can fall below zero, Pa (default 1e5).
    #[serde(default = "default_cavitation")]
    pub cavitation_pressure: f64,
    /// A constant-flow pump's flow, m³/s: the supply pressure is then a
    /// state, held at `supply_pressure` by a relief valve. Absent: a
    /// constant-pressure supply.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pump_flow: Option<f64>,
    /// The supply line's volume for a constant-flow pump, m³ (default 1e-3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub supply_volume: Option<f64>,
}

fn default_tank() -> f64 {
    1e5
}
fn default_bulk() -> f64 {
    1.4e9
}
fn default_cavitation() -> f64 {
    1e5
}

/// One cylinder's hydraulics (docs/model.md §10): areas, volumes, friction,
/// end stops, relief and its proportional 4/3 valve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderHydraulics {
    /// Bore (piston diameter), m: the cap-side area A_A = π bore²/4.
    pub bore: f64,
    /// Rod diameter, m: the annulus A_B = π (bore² − rod²)/4.
    pub rod_diameter: f64,
    /// Cap-side (A) chamber volume at the shortest stroke, m³.
    pub dead_volume_a: f64,
    /// Rod-side (B) chamber volume at the longest stroke, m³.
    pub dead_volume_b: f64,
    /// Hose volume between the valve and each chamber, m³.
    pub hose_volume: f64,
    /// Internal leakage from A to B, m³/(s·Pa) (default 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub leakage: f64,
    /// Relief pressure of both lines, Pa: the setting of their relief
    /// valves and the pressure a chamber holds at most (load charts,
    /// `over_relief`).
    pub relief_pressure: f64,
    /// Which lines have a relief valve (docs/model.md §10.2): `"both"`
    /// (default), `"a"`, `"b"` or `"none"`.
    #[serde(default, skip_serializing_if = "ReliefValves::is_both")]
    pub relief_valves: ReliefValves,
    /// The hose's bulk modulus β_hose, Pa: the compliance of the hose volume
    /// (its wall's expansion), added to the oil's in each chamber's
    /// effective modulus (§10.2). Absent: rigid hoses.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hose_bulk_modulus: Option<f64>,
    /// The cylinder tube's bulk modulus β_wall, Pa: its wall's expansion,
    /// as a modulus of the chamber's own oil volume (§10.2). Absent: a rigid
    /// tube.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_bulk_modulus: Option<f64>,
    /// Anti-cavitation make-up check valves from tank into both lines
    /// (docs/model.md §10.2); absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub anti_cavitation: Option<AntiCavitation>,
    /// Friction (default none).
    #[serde(default, skip_serializing_if = "Friction::is_none")]
    pub friction: Friction,
    /// End-stop cushions at both ends of the stroke.
    pub end_stop: EndStop,
    /// The proportional directional valve.
    pub valve: Valve,
}

/// An anti-cavitation (make-up) check valve from tank into a line: it opens
/// when the line's pressure falls `cracking_pressure` below the tank's and
/// passes `nominal_flow` at `nominal_pressure_drop` beyond that (a data
/// sheet's numbers).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AntiCavitation {
    /// Δp_c, Pa (default 3e4: 0.3 bar).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cracking_pressure: Option<f64>,
    /// Q_m, m³/s (default: the valve's `nominal_flow`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nominal_flow: Option<f64>,
    /// Δp_m, Pa (default 1e5: 1 bar).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nominal_pressure_drop: Option<f64>,
}

/// Which lines of a cylinder have a relief valve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReliefValves {
    /// Both lines (the default).
    #[default]
    Both,
    /// The cap-side line A only.
    A,
    /// The rod-side line B only.
    B,
    /// Neither line.
    None,
}

impl ReliefValves {
    /// The default, both lines.
    pub fn is_both(&self) -> bool {
        *self == ReliefValves::Both
    }
}

/// Cylinder friction against the stroke rate ḋ (docs/model.md §10):
/// F_f = c_v ḋ + (F_c + (F_s − F_c) e^(−(ḋ/v_s)²)) tanh(ḋ / v_ε).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Friction {
    /// Viscous coefficient c_v, N·s/m.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub viscous: f64,
    /// Coulomb force F_c, N.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub coulomb: f64,
    /// Static (breakaway) force F_s ≥ F_c, N (default F_c: no Stribeck
    /// peak).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiction: Option<f64>,
    /// Stribeck velocity v_s, m/s (default 0.01).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stribeck_velocity: Option<f64>,
    /// Smoothing velocity v_ε of the sign, m/s (default 1e-3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub smoothing_velocity: Option<f64>,
}

impl Friction {
    /// No friction.
    pub fn is_none(&self) -> bool {
        *self == Friction::default()
    }
}

/// A stiff, damped end-stop cushion at both ends of the stroke: past an end
/// by δ the cylinder feels k δ + c δ̇ back into its travel (never pulling).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EndStop {
    /// Stiffness k, N/m.
    pub stiffness: f64,
    /// Damping c, N·s/m.
    pub damping: f64,
}

/// A proportional 4/3 directional valve: spool u ∈ [−1, 1] opens P → A and
/// B → T (u > 0) or P → B and A → T (u < 0); each metering edge passes
/// Q = K_v |u| g(Δp), g the orifice law √|Δp| sign Δp made smooth (linear)
/// below the laminar pressure drop; K_v from the data-sheet pair
/// (nominal flow at nominal pressure drop per edge). The return edges
/// (A → T, B → T) may be rated larger than the inflow edges (P → A,
/// P → B): a meter-in valve, whose return side stays near tank pressure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Valve {
    /// Nominal flow of one metering edge at full opening, m³/s.
    pub nominal_flow: f64,
    /// The pressure drop per edge at which the nominal flow is rated, Pa
    /// (data sheets: often 35 bar per edge, 70 bar across the valve).
    pub nominal_pressure_drop: f64,
    /// Below about this pressure drop the flow is laminar (linear), Pa
    /// (default 1e5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub laminar_pressure_drop: Option<f64>,
    /// Nominal flow of a return edge at the same pressure drop, m³/s
    /// (default: `nominal_flow`, a symmetric valve).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub return_flow: Option<f64>,
}

/// A rule a description may break without being unusable: reported by
/// [`crate::Arm::warnings`] (e.g. a stroke range that reaches past where
/// its loop can close, in a description that allows it).
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// The field, as a path (e.g. `links[0].cylinder.stroke`).
    pub field: String,
    /// What is wrong, and what it means at run time.
    pub message: String,
}

impl core::fmt::Display for Warning {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}
