//! Integration tests of hydroarm-core, one module per idea.
mod common;
mod closure;
mod ik;
