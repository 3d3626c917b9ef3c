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
//! - [`sensor`]: mass-estimate errors and seeded velocity noise;
//! - [`planar`]: on-off thruster allocation and the backstepping law in the plane.
//!
//! Units are SI: m, s, kg, N. Every parameter struct has a validating constructor and a
//! `validate` method; failures are a [`ControllerError`] carrying the offending value.
//!
//! One right-hand-side evaluation of the backstepping loop, as a closed-loop model does it:
//!
//! ```
//! use oosim_controllers::{Backstepping, Manipulator, Reference, Side, ThrustLaw, Thruster, ThrusterConfig};
//! use oosim_plants::{Forces, FreeFlyers};
//!
//! let plant = FreeFlyers::paper();
//! let law = Backstepping::new([1.5, 0.8, 0.8], ThrustLaw::Paper).unwrap();
//! let reference = Reference::paper_trapezoid();
//! let mut thr1 = Thruster::new(ThrusterConfig::paper(), Side::Left).unwrap();
//! let manip = Manipulator::default();
//!
//! let (t, x) = (0.0, plant.initial_state());
//! let d = reference.desired(t);
//! let out = law.output(&plant.masses(), &plant.errors(&x, &d), d.acceleration);
//! thr1.reevaluate(t, out.c1); // at t = 0: c1 = m0/2 ad = 10 N < ft, stays off
//! let forces = Forces { u1: thr1.delivered_force(), u2: 0.0, u10: manip.delivered(out.u10), u02: manip.delivered(out.u02) };
//! let mut dx = [0.0; 6];
//! plant.flow(&x, &forces, &mut dx);
//! assert!(!thr1.is_firing());
//! assert!((dx[1] - 0.05).abs() < 1e-12); // the body starts with the reference's acceleration
//! ```
#![warn(missing_docs)]

pub mod backstepping;
mod error;
pub mod manipulator;
pub mod pd;
pub mod planar;
pub mod reference;
pub mod sensor;
pub mod thruster;

pub use backstepping::{Backstepping, BacksteppingOutput, ThrustLaw};
pub use error::ControllerError;
pub use manipulator::Manipulator;
pub use pd::OnOffPd;
pub use reference::{Exosystem, Reference, WaypointData, Waypoints, EXO_COLUMNS, EXO_DIM_MAX};
pub use sensor::{MassErrors, VelocityNoise};
pub use thruster::{GuardDirection, Pwpf, Side, Thruster, ThrusterConfig};
