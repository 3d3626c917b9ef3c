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
//! With a momentum limit `H`, a wheel whose `|h|` has reached `H` is **full** on the side
//! `s = sign h`: it may only unload, `q` keeps the sign of `s` (`h' = -q` moves `h` back
//! towards zero), in both clamps,
//!
//! ```text
//! clamp(u, 0, L)   (full at +H),    clamp(u, -L, 0)   (full at -H)
//! ```
//!
//! so the torque the wheel can no longer give goes to the thrusters, and the wheel is free
//! again where `s (Tc - Tt)` rises through zero (the robot's need turns to unloading it).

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

    /// The torque `Ta = Tc - clamp(Tc + ku h)` (N m) the allocation is asked for, for the
    /// robot's torque command `torque` (N m), the wheel's momentum `momentum` (N m s) and
    /// `full` (see [`wheel_torque`]).
    #[inline]
    pub fn allocated(&self, torque: f64, momentum: f64, full: i8) -> f64 {
        let share = torque + self.unload_gain * momentum;
        torque - wheel_torque(share, self.torque_limit, full)
    }

    /// The wheel's torque on the robot `q = clamp(Tc - Tt)` (N m) for the robot's torque
    /// command `torque` (N m), the firing thrusters' torque `thrusters` (N m) and `full`.
    #[inline]
    pub fn torque(&self, torque: f64, thrusters: f64, full: i8) -> f64 {
        wheel_torque(torque - thrusters, self.torque_limit, full)
    }
}

/// `command` (N m) clamped to the wheel's torque limit `limit` (N m) as `full` allows: `0`
/// for a wheel that may turn either way (`[-L, L]`), `+1` (`-1`) for one full at `+H` (`-H`)
/// that may only unload (`[0, L]`, `[-L, 0]`).
#[inline]
pub fn wheel_torque(command: f64, limit: f64, full: i8) -> f64 {
    match full {
        0 => command.clamp(-limit, limit),
        s if s > 0 => command.clamp(0.0, limit),
        _ => command.clamp(-limit, 0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wheel_gives_the_command_within_its_limit_and_only_unloads_when_full() {
        assert_eq!(wheel_torque(0.3, 0.5, 0), 0.3);
        assert_eq!(wheel_torque(-0.8, 0.5, 0), -0.5);
        assert_eq!(wheel_torque(0.8, 0.5, 0), 0.5);
        // Full at +H: h' = -q may not be positive, so q >= 0.
        assert_eq!(wheel_torque(-0.3, 0.5, 1), 0.0);
        assert_eq!(wheel_torque(0.3, 0.5, 1), 0.3);
        assert_eq!(wheel_torque(0.9, 0.5, 1), 0.5);
        assert_eq!(wheel_torque(0.3, 0.5, -1), 0.0);
        assert_eq!(wheel_torque(-0.9, 0.5, -1), -0.5);
        // The allocation's share: h = 2 N m s at 0.25 1/s shifts the wheel's share by 0.5 N m.
        let law = WheelLaw {
            torque_limit: 1.0,
            unload_gain: 0.25,
        };
        assert_eq!(law.allocated(0.2, 2.0, 0), -0.5);
        // Above the limit the allocation gets the excess.
        assert_eq!(law.allocated(1.8, 0.0, 0), 0.8);
        assert_eq!(law.allocated(-0.8, 2.0, 1), -0.8);
        // The wheel makes up what the thrusters' torque leaves, within its limit.
        assert_eq!(law.torque(0.5, 2.0, 0), -1.0);
        assert_eq!(law.torque(0.5, -0.25, 0), 0.75);
        assert_eq!(law.torque(0.5, 2.0, 1), 0.0);
        assert!(law.validate().is_ok());
        assert!(WheelLaw {
            unload_gain: -1.0,
            ..law
        }
        .validate()
        .is_err());
    }
}
