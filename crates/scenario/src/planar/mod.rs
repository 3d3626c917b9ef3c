//! The planar family's closed loop: a passive body moved in the plane by `N` robots with
//! on-off thrusters (allocated per robot) and manipulators at the grasps, assembled into one
//! [`oosim_hybrid::HybridModel`] for the DP5 engine (docs/planar.md).
//!
//! It shares the valve model (`oosim_controllers::Thruster`), the references and the
//! integrator with the one-dimensional loop of [`crate::assemble`]; what is planar (the plant,
//! the plume rule, the allocation, the control law) lives in `oosim_plants::planar` and
//! `oosim_controllers::planar`.

mod build;
pub mod config;
mod controller;
mod load;
mod model;
mod record;
mod run;
mod validate;
mod wheels;

pub use build::{PlanarControl, PlanarLoop, PlanarSetup, RobotThrusters, SetupError};
pub use config::PlanarScenario;
pub use load::is_planar;
pub use model::{PlanarGuard, PlanarMode};
pub use run::{
    resolved_toml, run_planar_to_dir, DisabledRecord, PlanarSummary, ThrusterRecord, WheelRecord,
};
pub use wheels::TorqueSplit;
