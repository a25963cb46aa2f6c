//! Maps of what an arm can do (docs/model.md §11): lift capacity (load
//! charts, ISO 10567) and digging forces (ISO 6015), from the holding
//! forces of the rigid-body model, the cylinders' relief pressures and the
//! carrier's tipping lines.
//!
//! - `limits`: the limits shared by both — each cylinder's holding range
//!   and each tipping line's overturning moment, affine in a load, solved
//!   for the largest load exactly;
//! - [`capacity`]: the lift capacity at a pose and at a point of the arm
//!   plane (the tool pitch fixed or free);
//! - [`digging`]: the force the tool point applies when one cylinder pushes
//!   at its relief pressure, and the limit that binds it.

pub mod capacity;
pub mod digging;
pub(crate) mod limits;
pub use limits::Chamber;
