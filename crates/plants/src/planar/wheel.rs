//! A robot's optional reaction wheel (docs/planar.md, "Reaction wheels").
//!
//! The wheel spins about the robot's `z` axis through its centre of mass. Its state is its
//! angular momentum relative to the robot, `hj = Iw Omega_j` (N m s; `Omega_j` the wheel's
//! speed relative to the robot, rad/s), appended to the plant's state after the bodies'
//! blocks ([`PlanarPlant::wheel_index`]). The wheel torque `tau_w` (N m) is the rate of that
//! momentum: the wheel gets `+tau_w`, the robot `-tau_w`,
//!
//! ```text
//! hj'          = tau_w
//! Ij theta_j'' = Tj - tau_w + tauj + (pj - rj) x fj
//! ```
//!
//! with `Ij` the robot's inertia including the wheel's rotor (at rest relative to the robot),
//! so that robot and wheel together carry `Ij omega_j + hj` about the robot's centre of mass
//! and the wheel torque is internal: the total angular momentum
//! `sum (m r x v + I omega) + sum hj` changes only by the thrusters' moments
//! ([`PlanarPlant::angular_momentum`]). (`tau_w` is the motor's torque on the rotor less the
//! `Iw omega_j'` that carries the rotor along with the robot.)

use serde::{Deserialize, Serialize};

use super::error::{check, PlanarError};
use super::geometry::PlanarPlant;
use super::BODY_DIM;

/// A reaction wheel on a robot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReactionWheel {
    /// Largest wheel torque magnitude `|tau_w|` (N m), > 0.
    pub torque_limit: f64,
    /// The rotor's inertia about its axis `Iw` (kg m^2), > 0, if known: it turns the
    /// momentum into the wheel's speed relative to the robot, `Omega = h / Iw` (rad/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<f64>,
    /// Largest momentum magnitude `|h|` (N m s), > 0, if any: where `|h|` reaches it the
    /// wheel stops accelerating (docs/planar.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub momentum_limit: Option<f64>,
}

impl ReactionWheel {
    /// Checks the wheel's parameters; `robot` (0-based) names it in the error.
    pub fn validate(&self, robot: usize) -> Result<(), PlanarError> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        let key = |k: &'static str| move || format!("robots[{robot}].wheel.{k}");
        check(
            ok(self.torque_limit),
            key("torque_limit"),
            self.torque_limit,
            "finite and > 0 N m",
        )?;
        if let Some(i) = self.inertia {
            check(ok(i), key("inertia"), i, "finite and > 0 kg m^2")?;
        }
        if let Some(h) = self.momentum_limit {
            check(ok(h), key("momentum_limit"), h, "finite and > 0 N m s")?;
        }
        Ok(())
    }

    /// The wheel's speed relative to the robot `h / Iw` (rad/s) for the momentum `h`
    /// (N m s), if its inertia is known.
    pub fn speed(&self, momentum: f64) -> Option<f64> {
        self.inertia.map(|i| momentum / i)
    }
}

impl PlanarPlant {
    /// Number of state components of the rigid bodies, `6 (N + 1)`: the wheels' momenta
    /// follow them.
    pub fn rigid_dim(&self) -> usize {
        BODY_DIM * (self.robots.len() + 1)
    }

    /// Number of robots with a reaction wheel.
    pub fn wheel_count(&self) -> usize {
        self.robots.iter().filter(|r| r.wheel.is_some()).count()
    }

    /// Index of robot `i`'s wheel momentum `hi` (N m s) in the state, `None` without a
    /// wheel: the wheels follow the bodies' blocks in robot order.
    pub fn wheel_index(&self, i: usize) -> Option<usize> {
        self.robots[i].wheel.map(|_| {
            self.rigid_dim()
                + self.robots[..i]
                    .iter()
                    .filter(|r| r.wheel.is_some())
                    .count()
        })
    }

    /// The robots with a wheel, with their wheel and the index of its momentum in the state.
    pub fn wheels(&self) -> impl Iterator<Item = (usize, ReactionWheel, usize)> + '_ {
        let base = self.rigid_dim();
        self.robots
            .iter()
            .enumerate()
            .filter_map(|(i, r)| r.wheel.map(|w| (i, w)))
            .enumerate()
            .map(move |(n, (i, w))| (i, w, base + n))
    }
}
