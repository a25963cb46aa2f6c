//! # hydroarm
//!
//! Kinematics and dynamics of hydraulic manipulators: serial arms whose
//! revolute joints are driven by hydraulic cylinders, each cylinder closing a
//! small loop with the links it joins. The first arm is the one of My & Hoan
//! (2019); `shared/MODEL.md` of the repository states the model.
//!
//! Coordinates (MODEL.md §1): q = (θ1, d4, d7) active, z = (θ2, θ3, θ5, θ6)
//! dependent, s = (q, z). SI units, radians.
//!
//! Every model function is a method of [`Arm`]. None allocates on the heap,
//! none panics; a state the mechanism cannot take is an [`Error`].
#![deny(missing_docs)]

mod arm;
mod bodies;
pub mod closure;
pub mod integrate;
pub mod dynamics;
mod error;
pub mod ik;
pub mod kinematics;
pub mod model;
pub mod params;
pub mod simulate;
pub mod paper;

pub use arm::Arm;
pub use closure::{s_from, Closure, NewtonSolve};
pub use error::{Error, Loop, Result, Unreachable};
pub use dynamics::{Energy, PinForces};
pub use ik::{Elbow, IkPathError, IkSolution, IkSolutions, Reach};
pub use kinematics::Points;
pub use model::Projected;
pub use params::{AssemblyMode, Params};

pub use nalgebra;

/// 2-vector of f64.
pub type Vector2 = nalgebra::Vector2<f64>;
/// 3-vector of f64: q, q̇, q̈, τq, points.
pub type Vector3 = nalgebra::Vector3<f64>;
/// 4-vector of f64: z, λ, f(s).
pub type Vector4 = nalgebra::Vector4<f64>;
/// 7-vector of f64: s, ṡ, s̈, τ.
pub type Vector7 = nalgebra::SVector<f64, 7>;
/// 3×3 matrix of f64.
pub type Matrix3 = nalgebra::Matrix3<f64>;
/// 4×4 matrix of f64.
pub type Matrix4 = nalgebra::Matrix4<f64>;
/// 4×3 matrix of f64 (∂z/∂q).
pub type Matrix4x3 = nalgebra::Matrix4x3<f64>;
/// 4×7 matrix of f64 (Φs).
pub type Matrix4x7 = nalgebra::SMatrix<f64, 4, 7>;
/// 7×3 matrix of f64 (R).
pub type Matrix7x3 = nalgebra::SMatrix<f64, 7, 3>;
/// 7×7 matrix of f64 (M(s)).
pub type Matrix7 = nalgebra::SMatrix<f64, 7, 7>;

/// The README's Rust example, compiled and run as a doc test.
#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
