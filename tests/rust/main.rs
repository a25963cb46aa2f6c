//! Integration tests of hydroarm-core, one module per idea.
mod common;
mod reference;
mod closure;
mod dynamics;
mod ik;
mod properties;
mod found_bugs;
mod threads;
