//! Sharing a robot's torque command between its reaction wheel and its thrusters
//! (docs/planar.md, "Reaction wheels").
//!
//! The wheel is a proportional actuator: it gives the robot the commanded torque `Tc`
//! (N m, counter-clockwise positive) saturated at its torque limit `L`,
//!
//! ```text
//! q = clamp(Tc, -L, L)       (the wheel's torque on the robot; the wheel itself gets -q)
//! ```
//!
//! and only the rest `Tc - q` goes to the on-off allocation, beside the force command. The
//! clamp's corners `|Tc| = L` are kinks of the closed loop's right-hand side (guards that cut
//! the step, like the manipulators' force limits). The wheel's momentum relative to the robot
//! obeys `h' = -q`. With a momentum limit `H`, a wheel whose `|h|` has reached `H` is **full**
//! on the side `s = sign h`: it may only unload, `q` keeps the sign of `s` (`h' = -q` moves
//! `h` back towards zero),
//!
//! ```text
//! q = clamp(Tc, 0, L)   (full at +H),    q = clamp(Tc, -L, 0)   (full at -H)
//! ```
//!
//! so the torque the wheel can no longer give goes to the thrusters, and the wheel is free
//! again where `s Tc` rises through zero (the command turns to unloading it).

/// The wheel's torque on its robot `q` (N m) for the robot's torque command `command`
/// (N m), the wheel's torque limit `limit` (N m) and `full`: `0` for a wheel that may turn
/// either way, `+1` (`-1`) for one full at `+H` (`-H`) that may only unload.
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
    }
}
