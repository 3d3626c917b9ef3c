//! `[controller]`: the control law.

use serde::{Deserialize, Serialize};

/// The control law, chosen by `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControllerConfig {
    /// Backstepping on the body held by free-flyers (paper eq. 7-9); needs `plant.kind =
    /// "free_flyers"`.
    Backstepping(BacksteppingConfig),
    /// On-off PD thruster control of a rigid assembly (paper eq. 2-4); needs `plant.kind =
    /// "rigid_body"`.
    PdOnOff(PdOnOffConfig),
}

impl Default for ControllerConfig {
    fn default() -> Self {
        ControllerConfig::Backstepping(BacksteppingConfig::default())
    }
}

impl ControllerConfig {
    /// The `kind` string of this controller, as written in TOML.
    pub fn kind(&self) -> &'static str {
        match self {
            ControllerConfig::Backstepping(_) => "backstepping",
            ControllerConfig::PdOnOff(_) => "pd_on_off",
        }
    }

    /// The controller's sample period in s (`0` = continuous-time).
    pub fn sample_period(&self) -> f64 {
        match self {
            ControllerConfig::Backstepping(c) => c.sample_period,
            ControllerConfig::PdOnOff(c) => c.sample_period,
        }
    }
}

/// Which thruster command of the backstepping controller to use (see docs/model.md, "Backstepping controller"): `"paper"`
/// (eq. 8 as printed, the default) or `"consistent"` (the re-derived feed-forward). The
/// controllers crate's type, so the file and the controller keep one shape.
pub use oosim_controllers::ThrustLaw;

/// `kind = "backstepping"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BacksteppingConfig {
    /// Gains [K0, K1, K2], in 1/s (default: `[1.5, 0.8, 0.8]`; > 0).
    pub gains: [f64; 3],
    /// Thruster command law (default: `"paper"`).
    pub thrust_law: ThrustLaw,
    /// Sample period of the controller in s, `0` = continuous-time (default: `0.0`; >= 0).
    pub sample_period: f64,
    /// Relative errors of the mass estimates [body, left, right]: estimate = true x (1 + error)
    /// (default: `[0.0, 0.0, 0.0]`; > -1). Ignored when [`mass_estimates`](Self::mass_estimates)
    /// is given; the two together with a nonzero error are a conflict.
    pub mass_errors: [f64; 3],
    /// The controller's mass estimates [m0, m1, m2] stated directly, in kg, in place of
    /// `mass_errors` (default: none, the estimates follow from `mass_errors`; each > 0 and
    /// finite). They stay fixed when a sweep varies the true masses.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_estimates: Option<[f64; 3]>,
    /// Fraction of the commanded force each manipulator [left, right] delivers
    /// (default: `[1.0, 1.0]`; in (0, 1]).
    pub manipulator_efficiency: [f64; 2],
    /// Saturation of each manipulator force, in N (default: none, unlimited; > 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub manipulator_force_limit: Option<f64>,
    /// Internal squeeze added to both arm commands in compression, in N: `u10 -= preload`,
    /// `u02 += preload`, net zero on the body, carried by the robots (default: `0.0`; >= 0 with
    /// push contacts; below the force limit). docs/contacts.md, "Preload".
    pub preload: f64,
}

impl BacksteppingConfig {
    /// The controller's mass estimates [m0, m1, m2] in kg for the true masses `masses` (kg):
    /// `mass_estimates` when given, else `masses x (1 + mass_errors)`.
    pub fn estimates(
        &self,
        masses: [f64; 3],
    ) -> Result<[f64; 3], oosim_controllers::ControllerError> {
        match self.mass_estimates {
            Some(m) => {
                const NAMES: [&str; 3] = [
                    "mass_estimates[0]",
                    "mass_estimates[1]",
                    "mass_estimates[2]",
                ];
                for (name, v) in NAMES.into_iter().zip(m) {
                    if !(v.is_finite() && v > 0.0) {
                        return Err(oosim_controllers::ControllerError::InvalidParameter {
                            name,
                            value: v,
                            expected: "finite and > 0 kg",
                        });
                    }
                }
                Ok(m)
            }
            None => {
                let e = self.mass_errors;
                Ok(oosim_controllers::MassErrors::new(e[0], [e[1], e[2]])?.estimate(masses))
            }
        }
    }
}

impl Default for BacksteppingConfig {
    fn default() -> Self {
        Self {
            gains: [1.5, 0.8, 0.8],
            thrust_law: ThrustLaw::Paper,
            sample_period: 0.0,
            mass_errors: [0.0; 3],
            mass_estimates: None,
            manipulator_efficiency: [1.0, 1.0],
            manipulator_force_limit: None,
            preload: 0.0,
        }
    }
}

/// `kind = "pd_on_off"`: s = kp e + kd e' with e = x_d - x; thruster1 on iff s >= f_t,
/// thruster2 on iff s <= -f_t (paper eq. 3-4). `kp` and `kd` are required.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PdOnOffConfig {
    /// Proportional gain, in N/m (required; > 0).
    pub kp: f64,
    /// Derivative gain, in N s/m (required; >= 0).
    pub kd: f64,
    /// Sample period of the controller in s, `0` = continuous-time (default: `0.0`; >= 0).
    #[serde(default)]
    pub sample_period: f64,
}
