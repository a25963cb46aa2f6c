//! # hydroarm
//!
//! Kinematics, dynamics and hydraulics of hydraulic manipulators: serial
//! arms whose joints are driven by hydraulic cylinders, each cylinder
//! closing a small loop with the links it joins — directly (a triangle) or
//! through a four-bar linkage (an excavator's bucket). `docs/model.md` of
//! the repository states the model; the paper's arm (My & Hoan, 2019) is
//! one preset of it and the default everywhere.
//!
//! An arm is data: a [`Description`] (TOML or JSON), validated and compiled
//! into an [`Arm`]. Coordinates (docs/model.md §1): q = (θ1, d_1 … d_K) —
//! the slew angle (if the arm slews) and each cylinder's stroke — and z the
//! dependent joint, cylinder and linkage angles. SI units, radians.
//!
//! Every model function is a method of [`Arm`]. The real-time ones
//! (closure, kinematics, inverse and forward dynamics, energies, pin
//! forces, RK45 steps) neither allocate on the heap nor panic; a state the
//! mechanism cannot take is an [`Error`], never a NaN.
//!
//! # Example
//!
//! A preset, inverse and forward dynamics, and a simulation under a force
//! law (here the gravity forces, which hold the arm where it starts):
//!
//! ```
//! use hydroarm::simulate::{SimOptions, SimStatus};
//! use hydroarm::{Arm, Coords};
//!
//! let arm = Arm::preset("compact-excavator")?;     // slew, boom, stick, bucket cylinder
//! let q = [0.0, 0.2, 0.25, 0.2];                   // rad, m, m, m
//! let qd = [0.1, 0.01, -0.02, 0.0];                // rad/s, m/s, m/s, m/s
//! let qdd = [0.0; 4];
//! let tau = arm.inverse_dynamics(&q, &qd, &qdd)?;  // N·m, N, N, N
//! assert!(arm.forward_dynamics(&q, &qd, &tau)?.max_abs_diff(&qdd) < 1e-9);
//!
//! let hold = |_t: f64, q: &Coords, _qd: &Coords| arm.gravity(q);
//! let sim = arm.simulate(hold, (0.0, 0.5), &q, &[0.0; 4], &SimOptions::default())?;
//! assert!(matches!(sim.status, SimStatus::Completed));
//! assert!(sim.q_final.max_abs_diff(&q) < 1e-6);
//! # Ok::<(), hydroarm::Error>(())
//! ```
#![deny(missing_docs)]
#![cfg_attr(not(feature = "std"), no_std)]

extern crate alloc;

// Layers, each using only those below it (docs/architecture.md):
// prelude, fixed, planar, error, files (std) → description → model → pass → algorithms,
// hydraulics → integrate → simulate → presets → paper.
mod prelude;
pub mod fixed;
mod scalar;
mod planar;
mod error;
#[cfg(feature = "std")]
mod files;
pub mod description;
mod model;
mod pass;
mod algorithms;
pub mod hydraulics;
pub mod charts;
pub mod integrate;
pub mod simulate;
pub mod presets;
pub mod paper;

pub use algorithms::{check_route, closure, derivatives, dynamics, identify, ik, kinematics, linearize, mass, regressor, state};

pub use closure::Closure;
pub use fixed::{AsCoords, CoordMatrix, Coords, Dependent, FixedMat, FixedVec, PointJacobian, MAX_COORDS, MAX_DEPENDENT, MAX_LINKS};
pub use description::{Description, Payload, Side, Warning};
pub use dynamics::{Energy, PinForces};
pub use derivatives::{ForwardDynamicsDerivatives, InverseDynamicsDerivatives};
pub use linearize::{InputMatrix, Linearization, StateMatrix};
pub use error::{Error, LoopRef, Name, Result, Triangle, Unreachable};
pub use ik::{Elbow, IkPathError, IkSolution, IkSolutions, Method, Reach};
pub use hydraulics::inverse::HydraulicForces;
pub use hydraulics::rhs::{Command, HState};
pub use simulate::{ValveSimOptions, ValveSimulation};
pub use kinematics::Points;
pub use check_route::{NewtonSolve, Projected};
pub use charts::capacity::{Capacity, RatedBy};
pub use charts::digging::{DigLimit, DiggingForce};
pub use charts::Chamber;
pub use mass::CenterOfMass;
pub use regressor::Regressor;
pub use identify::{Identification, Identifier, IdentifyOptions, Sample, Unknowns};
pub use model::arm::Arm;
pub use state::State;
pub use paper::{AssemblyMode, Params};

pub use nalgebra;

/// 2-vector of f64.
pub type Vector2 = nalgebra::Vector2<f64>;
/// 3-vector of f64: points, forces, the paper's q.
pub type Vector3 = nalgebra::Vector3<f64>;
/// 4×4 matrix of f64 (poses).
pub type Matrix4 = nalgebra::Matrix4<f64>;

/// The README's Rust example, compiled and run as a doc test.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
