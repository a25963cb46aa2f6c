//! Integration tests of hydroarm-core, one module per topic: each holds
//! the checks on the paper's arm and, in its `general` submodule, those on
//! every preset and a few hundred random arms of the class (docs/model.md),
//! each against an independent route. One binary keeps linking cheap.
//!
//! `cargo test --test core general` runs the general checks alone;
//! `HYDROARM_FULL=1` raises their per-random-arm state counts to the full
//! 1000; `--nocapture` prints the worst error of every check.
mod common;
mod finite;
mod reference;
mod arms;
mod closure;
mod integrate;
mod dynamics;
mod ik;
mod simulate;
mod hydraulics;
mod presets;
mod properties;
mod properties_sim;
mod found_bugs;
mod soak_bugs;
mod threads;
mod description_messages;
mod integrate_shared;
mod stiffness;
mod charts;
mod hydraulic_data;
mod payload;
mod derivatives;
mod regressor;
