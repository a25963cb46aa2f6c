//! The names every module takes from `alloc` (the standard prelude gives
//! them with `std`; without it they must be imported) and, without `std`,
//! the float functions (`sqrt`, `sin_cos`, `atan2`, `exp`, …) as methods of
//! num-traits' `Float`, computed by libm. With `std` the inherent methods
//! (the platform's) are used, as they always were: the two builds can differ
//! in the last bits of a transcendental function, never in the model.

pub(crate) use alloc::boxed::Box;
pub(crate) use alloc::format;
pub(crate) use alloc::string::{String, ToString};
pub(crate) use alloc::vec;
pub(crate) use alloc::vec::Vec;
#[cfg(not(feature = "std"))]
pub(crate) use num_traits::Float;
