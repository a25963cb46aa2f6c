//! The arms shipped with hydroarm, by name (docs/model.md §6). Each is a
//! description file compiled into the crate; `my-hoan-2019`, the paper's
//! arm, is the default everywhere ([`Arm::default`]).

use crate::prelude::*;
use crate::description::Description;
use crate::error::{Error, Result};
use crate::model::arm::Arm;

/// The names of the presets, the default first.
pub const NAMES: [&str; 3] = ["my-hoan-2019", "compact-excavator", "patu-655-crane"];

/// The description file of a preset, as shipped.
pub fn text(name: &str) -> Option<&'static str> {
    match name {
        "my-hoan-2019" => Some(include_str!("my-hoan-2019.toml")),
        "compact-excavator" => Some(include_str!("compact-excavator.toml")),
        "patu-655-crane" => Some(include_str!("patu-655-crane.toml")),
        _ => None,
    }
}

/// A preset's description, parsed.
pub fn description(name: &str) -> Result<Description> {
    Description::from_toml_str(text(name).ok_or_else(|| unknown(name))?)
}

/// A preset, built. (`my-hoan-2019`'s file is the description that the
/// paper's flat parameters, `hydroarm::paper::Params::default()`, build.)
pub fn arm(name: &str) -> Result<Arm> {
    Arm::from_description(description(name)?)
}

impl Default for Arm {
    /// The paper's arm (the `my-hoan-2019` preset).
    fn default() -> Self {
        arm(NAMES[0]).expect("the shipped presets are valid (a test builds each)")
    }
}

impl Arm {
    /// A preset by name ([`NAMES`]).
    ///
    /// ```
    /// use hydroarm::Arm;
    /// let crane = Arm::preset("patu-655-crane").unwrap();
    /// assert!(crane.slews() && crane.links() == 2);
    /// let err = Arm::preset("no-such-arm").unwrap_err();
    /// assert!(err.to_string().contains("compact-excavator")); // names the valid ones
    /// ```
    pub fn preset(name: &str) -> Result<Self> {
        arm(name)
    }
}

fn unknown(name: &str) -> Error {
    Error::InvalidDescription {
        field: "preset".into(),
        value: format!("{name:?}"),
        requirement: format!("must be one of {}", NAMES.join(", ")),
    }
}
