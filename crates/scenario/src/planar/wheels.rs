//! The reaction wheels in the planar loop (docs/planar.md, "Reaction wheels"): the checks of
//! `[plant.robots.wheel]`, the wheel's law as the loop reads it, and the full/free rule at
//! the momentum limit applied after every jump.

use oosim_controllers::planar::{RobotCommand, WheelLaw};
use oosim_plants::planar::MAX_ROBOTS;
use oosim_plants::Desired;

use super::build::{Law, PlanarLoop};
use super::config::PlanarScenario;
use super::model::{PlanarGuard, PlanarMode};
use super::validate::Findings;
use crate::diagnostic::ErrorClass;

/// The robots' `[plant.robots.wheel]` tables: positive limits and inertia, a speed limit only
/// with the inertia and not beside a momentum limit, and the backstepping controller.
pub(super) fn check(s: &PlanarScenario, f: &mut Findings) {
    for (i, w) in s
        .plant
        .robots
        .iter()
        .enumerate()
        .filter_map(|(i, r)| r.wheel.as_ref().map(|w| (i, w)))
    {
        let p = |k: &str| format!("plant.robots[{i}].wheel.{k}");
        f.positive(&p("torque_limit"), w.torque_limit, "N m");
        f.non_negative(&p("unload_gain"), w.unload_gain, "1/s");
        for (key, value, unit) in [
            ("inertia", w.inertia, "kg m^2"),
            ("momentum_limit", w.momentum_limit, "N m s"),
            ("speed_limit", w.speed_limit, "rad/s"),
        ] {
            if let Some(v) = value {
                f.positive(&p(key), v, unit);
            }
        }
        if w.speed_limit.is_some() {
            let why = if w.momentum_limit.is_some() {
                Some("`{}` and `momentum_limit` both limit the momentum: give one")
            } else if w.inertia.is_none() {
                Some("`{}` needs the wheel's `inertia` (the momentum limit is inertia x speed)")
            } else {
                None
            };
            if let Some(why) = why {
                f.push(
                    ErrorClass::Conflict,
                    p("speed_limit"),
                    why.replace("{}", &p("speed_limit")),
                    "speed_limit".into(),
                    "a speed limit (rad/s) with `inertia` and without `momentum_limit`",
                );
            }
        }
        if s.controller.kind == "pd_on_off" {
            f.push(
                ErrorClass::Conflict,
                format!("plant.robots[{i}].wheel"),
                format!("`plant.robots[{i}].wheel`: reaction wheels need kind = \"backstepping\" (the on-off PD baseline allocates its wrench over thrusters only)"),
                "wheel".into(),
                "no wheel under controller.kind = \"pd_on_off\"",
            );
        }
    }
}

/// The margin `d / L` (of the torque limit `L`) by which a full wheel must be asked to unload
/// before it is free again: it then leaves its limit at a non-zero rate, so that the guard
/// watching the limit is armed again (a guard that starts on its surface at zero rate waits
/// until it has left it), and a need that turns back at once is caught there.
pub const UNLOAD_MARGIN: f64 = 1e-2;

/// How robot `j`'s torque is shared at one point ([`PlanarLoop::torque_split`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueSplit {
    /// The controller's torque command `Tc` on the robot (N m).
    pub command: f64,
    /// The torque the allocation is asked for, `Ta = Tc - clamp(Tc + ku h)` (N m).
    pub allocated: f64,
    /// The firing thrusters' torque about the robot's centre of mass `Tt` (N m).
    pub thrusters: f64,
    /// The wheel's torque on the robot `q = clamp(Tc - Tt)` (N m); the wheel gets `-q`.
    pub wheel: f64,
}

impl PlanarLoop {
    /// Robot `j`'s wheel law and momentum `h` (N m s) in `z`, if it has a wheel.
    pub(super) fn wheel(&self, j: usize, z: &[f64]) -> Option<(&WheelLaw, f64)> {
        let law = self.wheel_laws[j].as_ref()?;
        Some((law, z[self.plant.wheel_index(j)?]))
    }

    /// How robot `j`'s torque command is shared between its wheel and its thrusters at
    /// `(t, z)` in `mode`; `None` for a robot without a wheel.
    pub fn torque_split(
        &self,
        t: f64,
        z: &[f64],
        mode: &PlanarMode,
        j: usize,
    ) -> Option<TorqueSplit> {
        self.wheel_laws[j].as_ref()?;
        let s = self.signals(t, z, mode);
        Some(TorqueSplit {
            command: s.commands[j].thrust[2],
            allocated: s.group_commands[j][2],
            thrusters: s.inputs[j].torque,
            wheel: -s.inputs[j].wheel_torque,
        })
    }

    /// Robot `j`'s torque command `Tc` (N m) at the state `z` for the body's desired motion
    /// `desired`, from the grasp split with its wheel free (the other wheels as `mode` has
    /// them): what decides whether a full wheel would unload.
    pub(super) fn free_wheel_command(
        &self,
        z: &[f64],
        mode: &PlanarMode,
        desired: &[Desired; 3],
        j: usize,
    ) -> f64 {
        let Law::Backstepping(c) = &self.law else {
            return 0.0;
        };
        let n = self.plant.robot_count();
        let mut out = [RobotCommand::default(); MAX_ROBOTS];
        let free = |i: usize| i == j || mode.wheels_full[i] == 0;
        c.output_with_wheels(&self.plant, z, desired, free, &mut out[..n]);
        out[j].thrust[2]
    }

    /// Makes robot `j`'s wheel full or free, after a jump, as its momentum `h` and the torque
    /// it would give if free, `u = Tc - Tt` (the split with the wheel free), say: a free wheel
    /// whose `|h|` has reached the limit `H` and would load further (`u h < 0`) becomes full
    /// on the side `s = sign h`, held exactly at `s H`; a full wheel that would unload by more
    /// than [`UNLOAD_MARGIN`] (`s u > d`) is free again. `fired` is the guard that fired, if
    /// any: at its own guard the wheel changes whatever the rounding of the located crossing.
    /// Each change re-allocates every robot's thrusters (the grasp split and the torque the
    /// allocation is asked for jump), which may change `Tt`: hence the repetition (at most
    /// four passes).
    pub(super) fn settle_wheel(
        &self,
        t: f64,
        z: &mut [f64],
        j: usize,
        mode: &mut PlanarMode,
        fired: Option<PlanarGuard>,
    ) {
        let Some(w) = self.plant.robots[j].wheel else {
            return;
        };
        let (Some(limit), Some(i)) = (w.momentum_limit, self.plant.wheel_index(j)) else {
            return;
        };
        let margin = UNLOAD_MARGIN * w.torque_limit;
        for pass in 0..4 {
            let s = self.signals(t, z, mode);
            let u = self.free_wheel_command(z, mode, &s.desired, j) - s.inputs[j].torque;
            let (h, full) = (z[i], mode.wheels_full[j]);
            let at = |g: PlanarGuard| pass == 0 && fired == Some(g);
            if full == 0 {
                let at_limit = at(PlanarGuard::WheelFull(j)) || h.abs() >= limit;
                if !(at_limit && u * h < 0.0) {
                    return;
                }
                let side: i8 = if h > 0.0 { 1 } else { -1 };
                mode.wheels_full[j] = side;
                z[i] = f64::from(side) * limit;
            } else if at(PlanarGuard::WheelUnloads(j)) || f64::from(full) * u > margin {
                mode.wheels_full[j] = 0;
            } else {
                return;
            }
            // The grasp split changes with the wheel's state: every robot's command jumps.
            self.reallocate(t, z, mode);
        }
    }
}
