//! `[plant]`: the mechanical system.

use serde::{Deserialize, Serialize};

/// The mechanical system, chosen by `kind` (paper eq. 1 for `rigid_body`, eq. 5 for
/// `free_flyers`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PlantConfig {
    /// A passive body held by two free-flying robots with manipulators (paper eq. 5).
    FreeFlyers(FreeFlyersConfig),
    /// One rigid assembly moved by on-off thrusters only (paper eq. 1).
    RigidBody(RigidBodyConfig),
}

impl Default for PlantConfig {
    fn default() -> Self {
        PlantConfig::FreeFlyers(FreeFlyersConfig::default())
    }
}

impl PlantConfig {
    /// The `kind` string of this plant, as written in TOML.
    pub fn kind(&self) -> &'static str {
        match self {
            PlantConfig::FreeFlyers(_) => "free_flyers",
            PlantConfig::RigidBody(_) => "rigid_body",
        }
    }

    /// Total mass of everything the thrusters move, in kg: m0 + m1 + m2, or the rigid mass.
    pub fn total_mass(&self) -> f64 {
        match self {
            PlantConfig::FreeFlyers(p) => p.body_mass + p.robot_masses[0] + p.robot_masses[1],
            PlantConfig::RigidBody(p) => p.body_mass,
        }
    }

    /// The manipulator reach x_m in metres, or `0` for a rigid body (which has none).
    pub fn reach(&self) -> f64 {
        match self {
            PlantConfig::FreeFlyers(p) => p.reach,
            PlantConfig::RigidBody(_) => 0.0,
        }
    }
}

/// `kind = "free_flyers"`: body of mass m0 held by robots of masses m1 (left) and m2 (right).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FreeFlyersConfig {
    /// Mass m0 of the passive body, in kg (default: `400.0`; > 0).
    pub body_mass: f64,
    /// Masses [m1, m2] of the left and right robots, in kg (default: `[90.0, 90.0]`; > 0).
    pub robot_masses: [f64; 2],
    /// Manipulator reach x_m, in m: each robot-body distance must stay in (0, x_m)
    /// (default: `3.0`; > 0).
    pub reach: f64,
}

impl Default for FreeFlyersConfig {
    fn default() -> Self {
        Self {
            body_mass: 400.0,
            robot_masses: [90.0, 90.0],
            reach: 3.0,
        }
    }
}

/// `kind = "rigid_body"`: the body and both robots as one rigid assembly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RigidBodyConfig {
    /// Mass m of the whole assembly, in kg (default: `580.0`, the paper's 400 + 2 x 90; > 0).
    pub body_mass: f64,
}

impl Default for RigidBodyConfig {
    fn default() -> Self {
        Self { body_mass: 580.0 }
    }
}
