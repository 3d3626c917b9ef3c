//! Sharing a robot's torque command between its reaction wheel and its thrusters
//! (docs/planar.md, "Reaction wheels").
//!
//! The wheel is a proportional actuator with a torque limit `L` (N m). For the robot's torque
//! command `Tc` (N m, counter-clockwise positive) the on-off allocation is asked, beside the
//! force command, for the torque the wheel cannot give plus an unloading torque:
//!
//! ```text
//! Ta = Tc - clamp(Tc + ku h, -L, L)
//! ```
//!
//! (`h` the wheel's momentum relative to the robot, N m s; `ku` the unloading gain, 1/s):
//! beyond the limit the excess, and while the wheel is not saturated `-ku h`. The thrusters
//! give that where it costs nothing, in the choice between subsets that deliver the same
//! force with opposite torques; without it (`ku = 0`) the choice is a tie, always settled the
//! same way, and the wheel integrates the thrusters' torque until it is full (docs/planar.md).
//! The wheel then gives the robot what the firing thrusters' torque `Tt` leaves of the
//! command, within its limit:
//!
//! ```text
//! q = clamp(Tc - Tt, -L, L)   (the wheel's torque on the robot; the wheel gets -q, h' = -q)
//! ```
//!
//! so that the robot feels exactly `Tc` while `|Tc - Tt| <= L`: the thrusters' torques (a
//! single thruster of a face fired for a force also turns the robot) are cancelled, not left
//! to the attitude feedback. The corners `|Tc - Tt| = L` are kinks of the closed loop's
//! right-hand side (guards that cut the step, like the manipulators' force limits); `Ta`
//! enters only the allocation's margin, which is a guard, not the flow.
//!
//! With a momentum limit `H`, a wheel whose `|h|` has reached `H` while loading is **full**:
//! it gives no torque (`q = 0`, `h` held at `+-H`), the allocation is asked for the whole
//! `Tc`, and the grasp split treats its robot as one without a wheel
//! ([`super::PlanarBackstepping::output_with_wheels`]), so the thrusters take over. It is free
//! again where, were it free, it would unload: `s (Tc - Tt)` rising through zero, `s = sign h`
//! and `Tc` the command of the split with the wheel free.

use serde::{Deserialize, Serialize};

use crate::error::{check, ControllerError};

/// A robot's wheel as its law sees it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelLaw {
    /// Torque limit `L` (N m), > 0.
    pub torque_limit: f64,
    /// Unloading gain `ku` (1/s), >= 0.
    pub unload_gain: f64,
}

impl WheelLaw {
    /// Checks the limit and the gain.
    pub fn validate(&self) -> Result<(), ControllerError> {
        check(
            self.torque_limit.is_finite() && self.torque_limit > 0.0,
            "wheel torque_limit",
            self.torque_limit,
            "finite and > 0 N m",
        )?;
        check(
            self.unload_gain.is_finite() && self.unload_gain >= 0.0,
            "wheel unload_gain",
            self.unload_gain,
            "finite and >= 0 1/s",
        )
    }

    /// The torque `Ta = Tc - clamp(Tc + ku h, -L, L)` (N m) the allocation is asked for, for
    /// the robot's torque command `torque` (N m) and the wheel's momentum `momentum`
    /// (N m s); the whole `Tc` while the wheel is `full`.
    #[inline]
    pub fn allocated(&self, torque: f64, momentum: f64, full: bool) -> f64 {
        if full {
            return torque;
        }
        let share = torque + self.unload_gain * momentum;
        torque - share.clamp(-self.torque_limit, self.torque_limit)
    }

    /// The wheel's torque on the robot `q = clamp(Tc - Tt, -L, L)` (N m) for the robot's
    /// torque command `torque` (N m) and the firing thrusters' torque `thrusters` (N m); 0
    /// while the wheel is `full`.
    #[inline]
    pub fn torque(&self, torque: f64, thrusters: f64, full: bool) -> f64 {
        if full {
            return 0.0;
        }
        (torque - thrusters).clamp(-self.torque_limit, self.torque_limit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wheel_gives_what_the_thrusters_leave_within_its_limit_and_nothing_when_full() {
        let law = WheelLaw {
            torque_limit: 1.0,
            unload_gain: 0.25,
        };
        // The allocation's share: h = 2 N m s at 0.25 1/s shifts the wheel's share by 0.5 N m.
        assert_eq!(law.allocated(0.25, 2.0, false), -0.5);
        // Above the limit the allocation gets the excess; a full wheel leaves it everything.
        assert_eq!(law.allocated(1.8, 0.0, false), 0.8);
        assert_eq!(law.allocated(-1.8, 0.0, false), -0.8);
        assert_eq!(law.allocated(-0.8, 2.0, true), -0.8);
        // The wheel makes up what the thrusters' torque leaves, within its limit.
        assert_eq!(law.torque(0.5, 2.0, false), -1.0);
        assert_eq!(law.torque(0.5, -0.25, false), 0.75);
        assert_eq!(law.torque(0.5, 0.0, true), 0.0);
        assert!(law.validate().is_ok());
        assert!(WheelLaw {
            unload_gain: -1.0,
            ..law
        }
        .validate()
        .is_err());
    }
}
