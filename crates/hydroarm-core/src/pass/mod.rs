//! The kinematic pass (docs/model.md §3–5): for strokes d and their rates it
//! closes every loop in closed form, link by link, and carries each frame's
//! partial velocities, velocity and acceleration. Every algorithm that needs
//! positions, rates or partials of the chain goes through it.

pub(crate) mod kane;
pub(crate) mod triangle;
