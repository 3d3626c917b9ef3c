//! The scenario schema: one struct per TOML section, with serde on the structs themselves.
//!
//! Every section except `[reference]` may be omitted; its defaults are the paper's Section V
//! values. The required keys are `name`, `duration` and the `[reference]` table (with its
//! `kind` and the parameters of that kind). See `docs/scenarios.md`.

mod controller;
mod initial;
mod manipulators;
mod output;
mod plant;
mod reference;
mod sensor;
mod solver;
mod thrusters;

pub use controller::{BacksteppingConfig, ControllerConfig, PdOnOffConfig, ThrustLaw};
pub use initial::{InitialConfig, InitialState};
pub use manipulators::{Contact, ManipulatorsConfig};
pub use output::OutputConfig;
pub use plant::{FreeFlyersConfig, PlantConfig, RigidBodyConfig};
pub use reference::{HoldConfig, ReferenceConfig, SineConfig, TrapezoidConfig, WaypointsConfig};
pub use sensor::SensorConfig;
pub(crate) use solver::method_conflict;
pub use solver::{Engine, Method, SolverSection, AUTO_CHOOSES_EXACT, GUARD_SAMPLES_MAX};
pub use thrusters::{Modulator, PerThruster, ThrustersConfig};

use serde::{Deserialize, Serialize};

/// A whole scenario file.
///
/// `name`, `duration` and `[reference]` are required; every other section may be omitted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name of the scenario, used to name its outputs (required).
    pub name: String,
    /// Simulated time span, in seconds, starting at t = 0 (required; > 0).
    pub duration: f64,
    /// Free text describing the scenario (default: empty).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// The mechanical system (default: the paper's body held by two free-flyers).
    #[serde(default)]
    pub plant: PlantConfig,
    /// The on-off thrusters (default: the paper's 50 N thrusters triggered at 40 N).
    #[serde(default)]
    pub thrusters: ThrustersConfig,
    /// The control law (default: the paper's backstepping controller).
    #[serde(default)]
    pub controller: ControllerConfig,
    /// The velocity measurement (default: noise-free).
    #[serde(default)]
    pub sensor: SensorConfig,
    /// The arms' contact model: grasp or push, restitution, stops (default: grasp, 0, stops).
    #[serde(default)]
    pub manipulators: ManipulatorsConfig,
    /// The desired body trajectory x_d(t) (required).
    pub reference: ReferenceConfig,
    /// The initial state (default: at rest, body at 0, robots at -reach/2 and +reach/2).
    #[serde(default)]
    pub initial: InitialConfig,
    /// Tolerances of the integrator (default: rtol 1e-9, atol 1e-12).
    #[serde(default)]
    pub solver: SolverSection,
    /// The trajectory output grid (default: every 0.1 s).
    #[serde(default)]
    pub output: OutputConfig,
}

impl Scenario {
    /// The integrator configuration: [`oosim_hybrid::SolverConfig::default`] with this
    /// scenario's tolerances, limits, guard sampling and, when given, its largest step.
    pub fn to_solver_config(&self) -> oosim_hybrid::SolverConfig {
        self.solver.to_solver_config()
    }

    /// The initial state, with the defaults of [`InitialConfig`] filled in for this plant.
    pub fn initial_state(&self) -> InitialState {
        self.initial.resolve(self.plant.reach())
    }
}
