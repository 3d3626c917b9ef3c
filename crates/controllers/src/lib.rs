//! # oosim-controllers: references, control laws, actuators and sensors
//!
//! The discrete and algebraic parts of the paper's closed loops, written for a closed-loop
//! hybrid model to call in every right-hand-side and guard evaluation (plain `f64`,
//! `[f64; N]`, `Copy` values, no allocation):
//!
//! - [`reference`](mod@reference): desired body trajectories `xd(t)` with their derivatives and corners;
//! - [`backstepping`]: the free-flyer controller (eq. 7, 8), as printed or consistent, with the
//!   exact rates of its outputs;
//! - [`pd`]: the on-off PD baseline for the rigid assembly (eq. 3, 4);
//! - [`thruster`]: the on-off valve (eq. 9) with Schmitt trigger, minimum on-time and lag;
//! - [`manipulator`]: proportional manipulator force actuators with efficiency and saturation;
//! - [`sensor`]: mass-estimate errors and seeded velocity noise.
//!
//! Units are SI: m, s, kg, N. Every parameter struct has a validating constructor and a
//! `validate` method; failures are a [`ControllerError`] carrying the offending value.
#![warn(missing_docs)]

pub mod backstepping;
mod error;
pub mod manipulator;
pub mod pd;
pub mod reference;
pub mod sensor;
pub mod thruster;

pub use backstepping::{Backstepping, BacksteppingOutput, ThrustLaw};
pub use error::ControllerError;
pub use manipulator::Manipulator;
pub use pd::OnOffPd;
pub use reference::Reference;
pub use sensor::{MassErrors, VelocityNoise};
pub use thruster::{GuardDirection, Side, Thruster, ThrusterConfig};
