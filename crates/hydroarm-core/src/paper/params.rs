//! The flat parameters of the paper's arm (docs/model.md §6), as plain data.
//!
//! [`Params`] holds every number of the paper's arm under the paper's names;
//! the paper's values are the [`Default`]. It is one way to describe that
//! one arm: [`Params::to_description`] turns it into the general
//! [`Description`] that every arm has. Files are TOML or JSON with the same
//! field names; a field left out takes the paper's value, an unknown field is
//! an error (a typo must not silently fall back to a default).

use crate::prelude::*;
use crate::description::{Base, Body, Circuit, Cylinder, CylinderHydraulics, Description, Link, Payload, Side, Slew};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
#[cfg(feature = "std")]
use std::path::Path;

#[cfg(feature = "std")]
use crate::files::{self, in_file, Format};

/// Assembly mode of one loop of the paper's arm (docs/model.md §3, §6): each
/// loop is a triangle and closes in two mirror-image ways.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum AssemblyMode {
    /// The paper's mode: loop 1 with cos θ2 > 0 (boom forward), loop 2 with
    /// sin θ5 > 0.
    #[default]
    Reference,
    /// The mirror image: loop 1 with cos θ2 < 0, loop 2 with sin θ5 < 0.
    Flipped,
}

impl AssemblyMode {
    /// +1 for [`AssemblyMode::Reference`], −1 for [`AssemblyMode::Flipped`].
    #[inline]
    pub fn sign(self) -> f64 {
        match self {
            AssemblyMode::Reference => 1.0,
            AssemblyMode::Flipped => -1.0,
        }
    }
}

/// Every parameter of the model. Lengths in m, masses in kg, g in m/s²,
/// angles in rad.
///
/// Build with struct-update syntax from the default and check with
/// [`Params::validate`] (or let [`crate::paper::arm`] do it):
///
/// ```
/// use hydroarm::paper::Params;
/// let p = Params { m3: 0.0, m4: 0.0, m6: 0.0, m7: 0.0, ..Params::default() };
/// assert!(p.validate().is_ok());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Params {
    /// Height of joint B above the base (column length), m.
    pub l1: f64,
    /// Height of cylinder 1's lower pivot A above the base, m (l10 + l11 = l1).
    pub l10: f64,
    /// Distance A–B along the column, m.
    pub l11: f64,
    /// Boom length B–F, m.
    pub l2: f64,
    /// Distance H–F along the boom, m (l23 + l21 = l2).
    pub l21: f64,
    /// Distance B–C along the boom (cylinder 1's upper pivot), m.
    pub l22: f64,
    /// Distance B–H along the boom (cylinder 2's lower pivot), m.
    pub l23: f64,
    /// Length of cylinder 1's barrel; cylinder 1 spans l3 + d4, m.
    pub l3: f64,
    /// Length of cylinder 1's rod, m.
    pub l4: f64,
    /// Arm length F–E, m.
    pub l5: f64,
    /// Distance F–G along the arm (cylinder 2's upper pivot), m.
    pub l51: f64,
    /// Length of cylinder 2's barrel; cylinder 2 spans l6 + d7, m.
    pub l6: f64,
    /// Length of cylinder 2's rod, m.
    pub l7: f64,
    /// Column mass, kg.
    pub m1: f64,
    /// Boom mass, kg.
    pub m2: f64,
    /// Barrel of cylinder 1, kg.
    pub m3: f64,
    /// Rod of cylinder 1, kg.
    pub m4: f64,
    /// Arm mass, kg.
    pub m5: f64,
    /// Barrel of cylinder 2, kg.
    pub m6: f64,
    /// Rod of cylinder 2, kg.
    pub m7: f64,
    /// Gravitational acceleration, m/s², acting along −z.
    pub g: f64,
    /// Lower slew limit `theta1_min`, rad.
    pub theta1_min: f64,
    /// Upper slew limit `theta1_max`, rad.
    pub theta1_max: f64,
    /// Lower stroke limit of cylinder 1 `d4_min`, m.
    pub d4_min: f64,
    /// Upper stroke limit of cylinder 1 `d4_max`, m (the paper: l4).
    pub d4_max: f64,
    /// Lower stroke limit of cylinder 2 `d7_min`, m.
    pub d7_min: f64,
    /// Upper stroke limit of cylinder 2 `d7_max`, m (the paper: l7).
    pub d7_max: f64,
    /// A loop whose |sin μ| is below this counts as at a dead point
    /// (docs/model.md §3); in [1e-9, 1).
    pub dead_point_margin: f64,
    /// Assembly mode of loop 1.
    pub loop1_mode: AssemblyMode,
    /// Assembly mode of loop 2.
    pub loop2_mode: AssemblyMode,
}

impl Default for Params {
    /// The paper's arm (docs/model.md §6), g = 9.81 m/s².
    fn default() -> Self {
        let five_sixths_pi = 5.0 * core::f64::consts::PI / 6.0;
        Params {
            l1: 0.7,
            l10: 0.4,
            l11: 0.3,
            l2: 0.6,
            l21: 0.4,
            l22: 0.4,
            l23: 0.2,
            l3: 0.4,
            l4: 0.4,
            l5: 1.2,
            l51: 0.8,
            l6: 0.4,
            l7: 0.4,
            m1: 80.0,
            m2: 60.0,
            m3: 20.0,
            m4: 10.0,
            m5: 50.0,
            m6: 20.0,
            m7: 10.0,
            g: 9.81,
            theta1_min: -five_sixths_pi,
            theta1_max: five_sixths_pi,
            d4_min: 0.1,
            d4_max: 0.4,
            d7_min: 0.1,
            d7_max: 0.4,
            dead_point_margin: 0.01,
            loop1_mode: AssemblyMode::Reference,
            loop2_mode: AssemblyMode::Reference,
        }
    }
}

/// Relative tolerance of the geometric identities l10 + l11 = l1 and
/// l23 + l21 = l2: loose enough for decimal input, tight enough to catch a
/// parameter changed on one side only.
const GEOMETRY_RTOL: f64 = 1e-9;

/// Smallest dead-point margin: below it R ~ 1/sin μ exceeds 1e9 and the
/// rates near a dead point carry no accurate digits.
const MIN_DEAD_POINT_MARGIN: f64 = 1e-9;

/// Smallest ratio of a loop's two pin distances (see [`Params::validate`]).
const MIN_SIDE_RATIO: f64 = 1e-6;

/// Where the lengths (l1 … l7) and the masses (m1 … m7) stand in
/// [`Params::numeric`].
const LENGTHS: core::ops::Range<usize> = 0..13;
const MASSES: core::ops::Range<usize> = 13..20;

impl Params {
    /// The paper's parameters (same as [`Default`]).
    pub fn paper() -> Self {
        Self::default()
    }

    /// The paper's first inverse-dynamics case (docs/model.md §9): massless
    /// cylinders, m3 = m4 = m6 = m7 = 0.
    pub fn paper_massless_cylinders() -> Self {
        Params { m3: 0.0, m4: 0.0, m6: 0.0, m7: 0.0, ..Self::default() }
    }

    /// Names and values of all numeric parameters, in declaration order.
    pub fn numeric(&self) -> [(&'static str, f64); 28] {
        [
            ("l1", self.l1),
            ("l10", self.l10),
            ("l11", self.l11),
            ("l2", self.l2),
            ("l21", self.l21),
            ("l22", self.l22),
            ("l23", self.l23),
            ("l3", self.l3),
            ("l4", self.l4),
            ("l5", self.l5),
            ("l51", self.l51),
            ("l6", self.l6),
            ("l7", self.l7),
            ("m1", self.m1),
            ("m2", self.m2),
            ("m3", self.m3),
            ("m4", self.m4),
            ("m5", self.m5),
            ("m6", self.m6),
            ("m7", self.m7),
            ("g", self.g),
            ("theta1_min", self.theta1_min),
            ("theta1_max", self.theta1_max),
            ("d4_min", self.d4_min),
            ("d4_max", self.d4_max),
            ("d7_min", self.d7_min),
            ("d7_max", self.d7_max),
            ("dead_point_margin", self.dead_point_margin),
        ]
    }

    /// Checks every rule of the paper's parameters (docs/model.md §6): all numbers finite, lengths > 0,
    /// masses ≥ 0, g ≥ 0, l10 + l11 = l1, l23 + l21 = l2, each lower limit
    /// below its upper limit, the dead-point margin in (0, 1). The error names
    /// the first parameter that breaks a rule and its value.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in self.numeric() {
            if !value.is_finite() {
                return Err(Error::InvalidParameter { name, value, requirement: "must be finite" });
            }
        }
        let all = self.numeric();
        for &(name, value) in &all[LENGTHS] {
            if value <= 0.0 {
                return Err(Error::InvalidParameter { name, value, requirement: "must be > 0 (a length in m)" });
            }
        }
        for &(name, value) in &all[MASSES] {
            if value < 0.0 {
                return Err(Error::InvalidParameter { name, value, requirement: "must be >= 0 (a mass in kg)" });
            }
        }
        if self.m2 + self.m5 <= 0.0 {
            return Err(Error::InvalidParameter {
                name: "m2",
                value: self.m2,
                requirement: "m2 + m5 must be > 0 (boom and arm cannot both be massless: the mass matrix would be singular)",
            });
        }
        if !(0.0..=crate::model::compile::MAX_G).contains(&self.g) {
            return Err(Error::InvalidParameter { name: "g", value: self.g, requirement: "must be in [0, 1e6] (m/s^2, acting along -z)" });
        }
        // A sum that overflows would make the tolerance infinite too.
        let close = |a: f64, b: f64| a.is_finite() && (a - b).abs() <= GEOMETRY_RTOL * a.abs().max(b.abs());
        if !close(self.l10 + self.l11, self.l1) {
            return Err(Error::InconsistentParameters { relation: "l10 + l11 = l1", lhs: self.l10 + self.l11, rhs: self.l1 });
        }
        if !close(self.l23 + self.l21, self.l2) {
            return Err(Error::InconsistentParameters { relation: "l23 + l21 = l2", lhs: self.l23 + self.l21, rhs: self.l2 });
        }
        let ordered = [
            ("theta1_min < theta1_max", self.theta1_min, self.theta1_max),
            ("d4_min < d4_max", self.d4_min, self.d4_max),
            ("d7_min < d7_max", self.d7_min, self.d7_max),
        ];
        for (relation, lo, hi) in ordered {
            if lo >= hi {
                return Err(Error::InconsistentParameters { relation, lhs: lo, rhs: hi });
            }
        }
        let m = self.dead_point_margin;
        if !(m >= MIN_DEAD_POINT_MARGIN && m < 1.0) {
            return Err(Error::InvalidParameter { name: "dead_point_margin", value: m, requirement: "must be in [1e-9, 1)" });
        }
        // A loop side below ~eps times the other rounds away in the closed
        // form (l51 + l21 == l51): its assembly domain is narrower than
        // the strokes' rounding.
        for (a, b) in [(("l11", self.l11), ("l22", self.l22)), (("l21", self.l21), ("l51", self.l51))] {
            let (short, long) = if a.1 <= b.1 { (a, b) } else { (b, a) };
            if short.1 < MIN_SIDE_RATIO * long.1 {
                return Err(Error::InvalidParameter {
                    name: short.0,
                    value: short.1,
                    requirement: "a loop's shorter pin distance must be >= 1e-6 times its longer one (l11 vs l22, l21 vs l51)",
                });
            }
        }
        // Derived constants must not overflow: squares of lengths (cosine
        // laws, ρ²) and rod inertias m·len²/12.
        let rods = [("m2", self.m2, self.l2), ("m3", self.m3, self.l3), ("m4", self.m4, self.l4), ("m5", self.m5, self.l5), ("m6", self.m6, self.l6), ("m7", self.m7, self.l7)];
        for &(name, value) in &all[LENGTHS] {
            if !(value * value * 16.0).is_finite() {
                return Err(Error::InvalidParameter { name, value, requirement: "is too large: its square overflows" });
            }
        }
        for (name, mass, len) in rods {
            if !(mass * len * len).is_finite() || !(mass * self.g).is_finite() {
                return Err(Error::InvalidParameter { name, value: mass, requirement: "is too large: its inertia m*len^2 or weight m*g overflows" });
            }
        }
        Ok(())
    }

    /// Parses TOML and validates.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let p: Params = toml::from_str(text).map_err(|e| Error::ParameterFile(format!("TOML: {e}")))?;
        p.validate()?;
        Ok(p)
    }

    /// Parses JSON and validates.
    pub fn from_json_str(text: &str) -> Result<Self> {
        let p: Params = serde_json::from_str(text).map_err(|e| Error::ParameterFile(format!("JSON: {e}")))?;
        p.validate()?;
        Ok(p)
    }

    /// The parameters as TOML.
    pub fn to_toml_string(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| Error::ParameterFile(format!("TOML: {e}")))
    }

    /// The parameters as pretty-printed JSON.
    pub fn to_json_string(&self) -> Result<String> {
        serde_json::to_string_pretty(self).map_err(|e| Error::ParameterFile(format!("JSON: {e}")))
    }

    /// Loads a `.toml` or `.json` file (by extension) and validates it.
    #[cfg(feature = "std")]
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let format = Format::of(path)?;
        let text = files::read(path)?;
        match format {
            Format::Toml => Self::from_toml_str(&text),
            Format::Json => Self::from_json_str(&text),
        }
        .map_err(|e| in_file(e, path))
    }

    /// Saves to a `.toml` or `.json` file (by extension).
    #[cfg(feature = "std")]
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let text = match Format::of(path)? {
            Format::Toml => self.to_toml_string()?,
            Format::Json => self.to_json_string()?,
        };
        files::write(path, &text)
    }
}

impl Params {
    /// The arm these parameters describe, in the general description format
    /// (docs/model.md §6): the `my-hoan-2019` preset when they are the
    /// defaults. Names follow the paper: coordinates `theta1`, `d4`, `d7`;
    /// loops `loop1`, `loop2`; points A, B, C, F, G, H, E.
    ///
    /// The paper's stroke range d4 < l4 reaches past where loop 1 closes
    /// (d4 < l11 + l22 − l3), so the description allows a partial assembly
    /// domain and the arm warns about it.
    pub fn to_description(&self) -> Description {
        let side1 = match self.loop1_mode {
            AssemblyMode::Reference => Side::Left,
            AssemblyMode::Flipped => Side::Right,
        };
        let side2 = match self.loop2_mode {
            AssemblyMode::Reference => Side::Right,
            AssemblyMode::Flipped => Side::Left,
        };
        let pts = |v: &[(&str, [f64; 2])]| v.iter().map(|(n, p)| (n.to_string(), *p)).collect();
        let hyd = paper_hydraulics();
        Description {
            name: "my-hoan-2019".into(),
            source: PAPER_SOURCE.into(),
            g: self.g,
            dead_point_margin: self.dead_point_margin,
            tool: "E".into(),
            allow_partial_assembly: true,
            slew: Some(Slew { name: "theta1".into(), min: Some(self.theta1_min), max: Some(self.theta1_max) }),
            base: Base {
                origin: [0.0, 0.0],
                mass: self.m1,
                com: Some([0.0, self.l1 / 2.0]),
                inertia: None,
                points: pts(&[("A", [0.0, self.l10]), ("B", [0.0, self.l1])]),
            },
            links: vec![
                Link {
                    name: "boom".into(),
                    pivot: "B".into(),
                    mass: self.m2,
                    length: Some(self.l2),
                    com: None,
                    inertia: None,
                    points: pts(&[("C", [self.l22, 0.0]), ("H", [self.l23, 0.0]), ("F", [self.l2, 0.0])]),
                    cylinder: Cylinder {
                        name: "cylinder1".into(),
                        coordinate: Some("d4".into()),
                        loop_name: Some("loop1".into()),
                        from: "A".into(),
                        to: "C".into(),
                        closed_length: self.l3,
                        stroke: [self.d4_min, self.d4_max],
                        mode: Some(side1),
                        barrel: Body::rod(self.m3, self.l3),
                        rod: Body::rod(self.m4, self.l4),
                        hydraulics: hyd.as_ref().map(|h| h.cylinder1.clone()),
                    },
                    linkage: None,
                },
                Link {
                    name: "arm".into(),
                    pivot: "F".into(),
                    mass: self.m5,
                    length: Some(self.l5),
                    com: None,
                    inertia: None,
                    points: pts(&[("G", [self.l51, 0.0]), ("E", [self.l5, 0.0])]),
                    cylinder: Cylinder {
                        name: "cylinder2".into(),
                        coordinate: Some("d7".into()),
                        loop_name: Some("loop2".into()),
                        from: "H".into(),
                        to: "G".into(),
                        closed_length: self.l6,
                        stroke: [self.d7_min, self.d7_max],
                        mode: Some(side2),
                        barrel: Body::rod(self.m6, self.l6),
                        rod: Body::rod(self.m7, self.l7),
                        hydraulics: hyd.as_ref().map(|h| h.cylinder2.clone()),
                    },
                    linkage: None,
                },
            ],
            payload: Payload::default(),
            hydraulics: hyd.map(|h| h.hydraulics),
            carrier: None,
        }
    }
}

impl Params {
    /// The flat parameters of an arm built from them ([`crate::paper::arm`],
    /// the `my-hoan-2019` preset), recognised from its description: `Some`
    /// exactly when [`Params::to_description`] of the recovered parameters
    /// gives the arm's description back. (l11 and l21, which the description
    /// does not hold, come back as l1 − l10 and l2 − l23 rounded to 15
    /// significant digits: the decimals a user writes, since 0.7 − 0.4 is
    /// not 0.3 in floating point.)
    pub fn of(arm: &crate::Arm) -> Option<Params> {
        Params::from_description(arm.description())
    }

    /// As [`Params::of`], from a description.
    pub fn from_description(d: &Description) -> Option<Params> {
        let [boom, arm] = d.links.as_slice() else { return None };
        let point = |pts: &alloc::collections::BTreeMap<String, [f64; 2]>, n: &str, i: usize| pts.get(n).map(|p| p[i]);
        let mode = |side: Option<Side>, reference: Side| match side {
            Some(s) if s == reference => Some(AssemblyMode::Reference),
            Some(_) => Some(AssemblyMode::Flipped),
            None => None,
        };
        let (c1, c2) = (&boom.cylinder, &arm.cylinder);
        let slew = d.slew.as_ref()?;
        let (l1, l10) = (point(&d.base.points, "B", 1)?, point(&d.base.points, "A", 1)?);
        let (l2, l23) = (boom.length?, point(&boom.points, "H", 0)?);
        // 15 significant digits: a difference of two decimals of up to 15
        // digits comes back as the decimal that was written.
        let decimal = |x: f64| format!("{x:.14e}").parse::<f64>().unwrap_or(x);
        let p = Params {
            l1,
            l10,
            l11: decimal(l1 - l10),
            l2,
            l21: decimal(l2 - l23),
            l22: point(&boom.points, "C", 0)?,
            l23,
            l3: c1.closed_length,
            l4: c1.rod.length?,
            l5: arm.length?,
            l51: point(&arm.points, "G", 0)?,
            l6: c2.closed_length,
            l7: c2.rod.length?,
            // + 0.0: a mass written as 0 is kept as −0.0 in a description
            // (docs/model.md §2.4); the flat parameter is a plain 0.
            m1: d.base.mass + 0.0,
            m2: boom.mass + 0.0,
            m3: c1.barrel.mass + 0.0,
            m4: c1.rod.mass + 0.0,
            m5: arm.mass + 0.0,
            m6: c2.barrel.mass + 0.0,
            m7: c2.rod.mass + 0.0,
            g: d.g,
            theta1_min: slew.min?,
            theta1_max: slew.max?,
            d4_min: c1.stroke[0],
            d4_max: c1.stroke[1],
            d7_min: c2.stroke[0],
            d7_max: c2.stroke[1],
            dead_point_margin: d.dead_point_margin,
            loop1_mode: mode(c1.mode, Side::Left)?,
            loop2_mode: mode(c2.mode, Side::Right)?,
        };
        (p.to_description() == *d).then_some(p)
    }
}

/// The flat parameter behind a field of the description that
/// [`Params::to_description`] builds, for errors: whoever wrote `d4_max`
/// should read `d4_max`, not `links[0].cylinder.stroke[1]`.
fn parameter_of_field(field: &str) -> Option<&'static str> {
    let (link, rest) = if let Some(r) = field.strip_prefix("links[0].") {
        (0, r)
    } else if let Some(r) = field.strip_prefix("links[1].") {
        (1, r)
    } else {
        return Some(match field {
            "g" => "g",
            "dead_point_margin" => "dead_point_margin",
            "slew.min" => "theta1_min",
            "slew.max" => "theta1_max",
            f if f.starts_with("base.points.A") => "l10",
            f if f.starts_with("base.points.B") || f.starts_with("base.com") => "l1",
            f if f.starts_with("base.mass") => "m1",
            _ => return None,
        });
    };
    // (boom, arm): stroke ends, barrel (closed length), rod, masses, link.
    let pick = |a: &'static str, b: &'static str| if link == 0 { a } else { b };
    Some(match rest {
        "cylinder.stroke[0]" => pick("d4_min", "d7_min"),
        "cylinder.stroke" | "cylinder.stroke[1]" => pick("d4_max", "d7_max"),
        r if r.starts_with("cylinder.rod.mass") => pick("m4", "m7"),
        r if r.starts_with("cylinder.rod") => pick("l4", "l7"),
        r if r.starts_with("cylinder.barrel.mass") => pick("m3", "m6"),
        r if r.starts_with("cylinder") => pick("l3", "l6"),
        r if r.starts_with("points.C") => "l22",
        r if r.starts_with("points.H") => "l23",
        r if r.starts_with("points.G") => "l51",
        r if r.starts_with("mass") => pick("m2", "m5"),
        _ => pick("l2", "l5"),
    })
}

/// Renames a description error of the paper's arm to the flat parameter
/// it comes from, the description's field kept in the requirement.
pub(crate) fn name_parameter(e: Error, p: &Params) -> Error {
    match e {
        Error::InvalidDescription { field, value, requirement } => match parameter_of_field(&field).or_else(|| {
            // The whole arm (a singular mass matrix): the first massless
            // moving body, else the parameter furthest, by ratio, from the
            // paper's value (a length of 1e21 m starves the others).
            (field == "links").then(|| {
                let zero = [("m2", p.m2), ("m3", p.m3), ("m4", p.m4), ("m5", p.m5), ("m6", p.m6), ("m7", p.m7)].into_iter().find(|(_, m)| *m == 0.0);
                zero.map(|(n, _)| n).unwrap_or_else(|| {
                    let paper = Params::default().numeric();
                    p.numeric()
                        .iter()
                        .zip(paper.iter())
                        .filter(|((_, v), (_, d))| *v > 0.0 && *d > 0.0)
                        .map(|((n, v), (_, d))| (*n, (v / d).ln().abs()))
                        .fold(("m2", -1.0), |best, c| if c.1 > best.1 { c } else { best })
                        .0
                })
            })
        }) {
            Some(name) => Error::InvalidDescription {
                field: name.to_string(),
                value,
                requirement: format!("{requirement} (field {field} of the arm these parameters describe)"),
            },
            None => Error::InvalidDescription { field, value, requirement },
        },
        e => e,
    }
}

/// The hydraulic data of the paper's arm (assumptions: the paper gives
/// none), from the preset's data file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PaperHydraulics {
    hydraulics: Circuit,
    cylinder1: CylinderHydraulics,
    cylinder2: CylinderHydraulics,
}

fn paper_hydraulics() -> Option<PaperHydraulics> {
    // The file ships with the crate and a test parses it.
    toml::from_str(include_str!("../presets/my-hoan-2019-hydraulics.toml")).ok()
}

/// The `source` text of the paper's arm.
pub(crate) const PAPER_SOURCE: &str = "C. A. My and V. M. Hoan, \"Kinematic and dynamic analysis of a serial manipulator with local closed loop mechanisms\", Vietnam Journal of Mechanics 41(2), 2019: parameters of Tables 1-4; g = 9.81 m/s^2 and the loop-2 pin H on the boom (l23 = l2 - l21) as the paper implies. The column spins about its own axis and so has no kinetic energy.";
