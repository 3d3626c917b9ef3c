//! # oosim-plants: equations of motion
//!
//! Two one-dimensional plants from the paper, written as plain functions of `f64` state
//! slices and `Copy` parameter structs, with no allocation, so that a closed-loop model can call
//! them in every right-hand-side evaluation:
//!
//! - [`FreeFlyers`]: a passive body (mass `m0`) firmly grasped by two free-flying robots
//!   (masses `m1`, `m2`) through proportional manipulators, the robots carrying on-off
//!   thrusters (paper Section III, eq. 5 and 6, as corrected in `docs/model.md`);
//! - [`RigidBody`]: the rigid assembly driven by thrusters only (paper eq. 2);
//! - [`planar`]: the planar family, a rigid body moved in the plane by 1 to 6 robots with
//!   thruster mounts, the plume rule and grasps (docs/planar.md).
//!
//! Units are SI throughout: metres, seconds, kilograms, newtons. The plants know nothing of the
//! controller, the integrator or the file formats.
#![warn(missing_docs)]

mod error;
pub mod free_flyers;
pub mod planar;
pub mod rigid_body;

pub use error::PlantError;
pub use free_flyers::{Desired, ErrorState, Forces, FreeFlyers};
pub use rigid_body::RigidBody;

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(value: f64) -> bool {
    value.is_finite() && value > 0.0
}
