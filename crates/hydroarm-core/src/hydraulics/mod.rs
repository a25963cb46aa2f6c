//! The hydraulic algorithms (docs/model.md §10): what the cylinders' chambers,
//! valves and pump add to the rigid-body model, on the compiled data of
//! `crate::model::hydraulics`.
//!
//! - [`laws`]: the constitutive laws — chamber volumes, the oil's pressure-
//!   dependent stiffness, friction, end-stop cushions, orifice and relief
//!   flows;
//! - [`inverse`]: hydraulic inverse dynamics — the pressures, flows and
//!   power a motion needs (real-time safe);
//! - [`rhs`]: the valve-driven model's state and its derivative.
//!
//! The valve-driven simulation is in [`crate::simulate`], beside the
//! force-driven one.

pub mod inverse;
pub mod laws;
pub mod rhs;
