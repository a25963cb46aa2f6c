//! Integration tests of hydroarm-core, one module per idea.
mod common;
mod reference;
mod closure;
mod integrate;
mod dynamics;
mod ik;
mod simulate;
mod properties;
mod properties_sim;
mod found_bugs;
mod soak_bugs;
mod threads;
mod description_messages;
mod integrate_shared;
