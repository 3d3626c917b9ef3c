//! The planar scenario schema (`[plant] kind = "planar"`), docs/scenarios.md "Planar
//! scenarios". Every table refuses unknown keys; semantic checks name the key path.

use serde::{Deserialize, Serialize};

use crate::config::{Method, ReferenceConfig, SolverSection};

/// A planar scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanarScenario {
    /// Scenario name (names the output directory).
    pub name: String,
    /// Simulated time (s), > 0.
    pub duration: f64,
    /// Free text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// The body and the robots.
    pub plant: PlantSection,
    /// Valve parameters shared by every thruster, and the plume cone.
    #[serde(default)]
    pub thrusters: ThrustersSection,
    /// The allocation's torque length and propellant weight.
    #[serde(default)]
    pub allocation: AllocationSection,
    /// The control law.
    pub controller: ControllerSection,
    /// The body's references per axis.
    pub reference: ReferenceSection,
    /// Integrator settings (as for the 1-D scenarios; `method = "exact"` is refused).
    #[serde(default)]
    pub solver: SolverSection,
    /// Output sampling.
    #[serde(default)]
    pub output: OutputSection,
}

/// `[plant]` of a planar scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantSection {
    /// Must be `"planar"`.
    pub kind: String,
    /// The passive body.
    pub body: BodySection,
    /// The robots, 1 to 6 (`[[plant.robots]]`).
    pub robots: Vec<RobotSection>,
}

/// `[plant.body]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySection {
    /// Mass `m0` (kg), > 0.
    pub mass: f64,
    /// Moment of inertia `I0` (kg m^2), > 0.
    pub inertia: f64,
    /// `"circle"` (needs `radius`) or `"rectangle"` (needs `width`, `height`).
    pub shape: String,
    /// Circle radius (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Rectangle extent along the body's `x` (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<f64>,
    /// Rectangle extent along the body's `y` (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<f64>,
}

/// One `[[plant.robots]]` entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    /// Mass (kg), > 0.
    pub mass: f64,
    /// Moment of inertia (kg m^2), > 0.
    pub inertia: f64,
    /// Footprint radius (m), > 0.
    pub footprint_radius: f64,
    /// Grasp point on the body's outline, body frame (m).
    pub grasp: [f64; 2],
    /// Nominal base offset from the grasp point, body frame (m), length in `(0, reach)`.
    pub base_offset: [f64; 2],
    /// Nominal attitude relative to the body (degrees). (default 0)
    #[serde(default)]
    pub attitude_deg: f64,
    /// Manipulator reach (m), > 0.
    pub reach: f64,
    /// Manipulator force limit (N), > 0.
    pub force_limit: f64,
    /// Manipulator torque limit (N m), > 0: a firm grasp; absent: a point grasp.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_limit: Option<f64>,
    /// The robot's thrusters (robot frame); absent: the default layout of eight at
    /// `[thrusters] force`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thrusters: Option<Vec<MountSection>>,
    /// The robot's reaction wheel (`[plant.robots.wheel]`); absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel: Option<WheelSection>,
}

/// `[plant.robots.wheel]`: a robot's reaction wheel (docs/planar.md, "Reaction wheels").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelSection {
    /// Largest wheel torque (N m), > 0.
    pub torque_limit: f64,
    /// The rotor's inertia about its axis (kg m^2), > 0. (default none)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<f64>,
    /// Largest wheel momentum relative to the robot (N m s), > 0. (default none: unlimited)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub momentum_limit: Option<f64>,
    /// Largest wheel speed relative to the robot (rad/s), > 0: the momentum limit
    /// `inertia x speed_limit`; needs `inertia`, excludes `momentum_limit`. (default none)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_limit: Option<f64>,
    /// Unloading gain `ku` (1/s), >= 0: the wheel is commanded the robot's torque plus
    /// `ku h`, the thrusters the rest. (default 0.1)
    #[serde(default = "default_unload_gain")]
    pub unload_gain: f64,
}

fn default_unload_gain() -> f64 {
    0.1
}

impl WheelSection {
    /// The plant's wheel: the momentum limit given, or the speed limit times the inertia.
    pub fn to_wheel(&self) -> oosim_plants::planar::ReactionWheel {
        oosim_plants::planar::ReactionWheel {
            torque_limit: self.torque_limit,
            inertia: self.inertia,
            momentum_limit: self
                .momentum_limit
                .or_else(|| self.speed_limit.zip(self.inertia).map(|(s, i)| s * i)),
        }
    }
}

/// One thruster of a robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MountSection {
    /// Position relative to the robot's centre of mass (m, robot frame).
    pub position: [f64; 2],
    /// Thrust direction (robot frame), normalised; the exhaust leaves the other way.
    pub direction: [f64; 2],
    /// Force (N), > 0. (default `[thrusters] force`)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force: Option<f64>,
}

/// `[thrusters]` of a planar scenario: the valve of every thruster and the plume cone.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ThrustersSection {
    /// Default thruster force (N), > 0. (default 50)
    pub force: f64,
    /// Trigger `ft` (N), >= 0: the allocation's deadband. (default 40)
    pub trigger: f64,
    /// Hysteresis half-width (N), >= 0. (default 0)
    pub hysteresis: f64,
    /// Minimum on-time (s), >= 0. (default 0)
    pub min_on_time: f64,
    /// Lag (s), >= 0. (default 0)
    pub lag: f64,
    /// Specific impulse (s), > 0, for the propellant mass. (default none)
    #[serde(skip_serializing_if = "Option::is_none")]
    pub isp: Option<f64>,
    /// Exhaust cone half-angle (degrees), in (0, 90). (default 15)
    pub plume_half_angle: f64,
    /// Exhaust cone length (m), > 0. (default 2)
    pub plume_length: f64,
}

impl Default for ThrustersSection {
    fn default() -> Self {
        Self {
            force: 50.0,
            trigger: 40.0,
            hysteresis: 0.0,
            min_on_time: 0.0,
            lag: 0.0,
            isp: None,
            plume_half_angle: 15.0,
            plume_length: 2.0,
        }
    }
}

/// `[allocation]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AllocationSection {
    /// Torque length (m), > 0. (default 1)
    pub torque_length: f64,
    /// Propellant weight (N), >= 0. (default 0)
    pub propellant_weight: f64,
}

impl Default for AllocationSection {
    fn default() -> Self {
        Self {
            torque_length: 1.0,
            propellant_weight: 0.0,
        }
    }
}

/// `[controller]` of a planar scenario: `kind = "backstepping"` takes `body_gain`,
/// `robot_gains` and `thrust_law`; `kind = "pd_on_off"` (the on-off PD baseline on the locked
/// assembly) takes `kp` and `kd`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSection {
    /// `"backstepping"` or `"pd_on_off"`.
    pub kind: String,
    /// Body gain `K0` (1/s), > 0 (backstepping).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body_gain: Option<f64>,
    /// Robot gains `Kj` (1/s), > 0, one per robot (backstepping).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot_gains: Option<Vec<f64>>,
    /// `"paper"` or `"consistent"` (backstepping). (default `"paper"`)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thrust_law: Option<oosim_controllers::ThrustLaw>,
    /// PD proportional gains `[x, y, theta]` (N/m, N/m, N m/rad), >= 0 (pd_on_off).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kp: Option<[f64; 3]>,
    /// PD derivative gains `[x, y, theta]` (N s/m, N s/m, N m s/rad), >= 0 (pd_on_off).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kd: Option<[f64; 3]>,
}

/// `[reference]`: `[reference.x]`, `[reference.y]`, `[reference.theta]`, each a 1-D
/// reference (`theta` in radians, its rates in rad/s and rad/s^2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSection {
    /// `x_d(t)` (m).
    pub x: ReferenceConfig,
    /// `y_d(t)` (m).
    pub y: ReferenceConfig,
    /// `theta_d(t)` (rad).
    pub theta: ReferenceConfig,
}

/// `[output]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OutputSection {
    /// Trajectory sampling step (s), > 0. (default 0.1)
    pub step: f64,
}

impl Default for OutputSection {
    fn default() -> Self {
        Self { step: 0.1 }
    }
}

impl PlanarScenario {
    /// The integrator's configuration from `[solver]`, as for a 1-D scenario.
    pub fn solver_config(&self) -> oosim_hybrid::SolverConfig {
        self.solver.to_solver_config()
    }
}

/// Whether `method` may run a planar loop: `auto` and `dp5` (both the DP5 engine).
pub(crate) fn method_allowed(method: Method) -> bool {
    method != Method::Exact
}
