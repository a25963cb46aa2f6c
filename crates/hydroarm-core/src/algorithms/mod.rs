//! The algorithms on a compiled arm (docs/model.md §3–8): each file one idea,
//! each an `impl Arm` block over the kinematic pass ([`crate::pass`]) and the
//! compiled model ([`crate::model`]).
//!
//! - [`closure`]: loop closure z(q), its rates and R;
//! - [`kinematics`]: named points, the tool's pose, Jacobian and rates;
//! - [`mass`]: the mass and centre of mass of a pose (tipping);
//! - [`derivatives`]: exact ∂τ/∂(q, q̇, q̈) and ∂q̈/∂(q, q̇, τ), one pass of
//!   the real-time code over dual numbers;
//! - [`linearize`]: A, B of the force-driven arm and their zero-order-hold
//!   pair, from the exact derivatives;
//! - [`payload`]: ∂τ/∂m_p, the payload mass's share of inverse dynamics;
//! - [`regressor`]: τq = Y(q, q̇, q̈) π, linear in the inertial parameters;
//! - [`identify`]: least squares for π (or a payload mass) from samples;
//! - [`ik`]: inverse kinematics, every branch;
//! - [`dynamics`]: inverse and forward dynamics, λ, pin forces, energies;
//! - `rnea`: the recursive Newton–Euler route for arms with local loops;
//! - [`state`]: the per-call state at (q, q̇) — closure, energies, M̄, bias —
//!   filled once and read by several calls;
//! - [`check_route`]: the redundant-coordinate matrices M(s), C(s, ṡ)ṡ, g(s),
//!   Φ on an open tree, projected with R — the independent check route;
//! - `build`: compiling a description into an arm (the assembly scan, the
//!   mass check) and arm files.

pub(crate) mod build;
pub mod check_route;
pub mod closure;
pub mod derivatives;
pub mod dynamics;
pub mod identify;
pub mod ik;
pub mod kinematics;
pub mod linearize;
pub mod mass;
pub mod payload;
pub mod regressor;
pub(crate) mod rnea;
pub mod state;
