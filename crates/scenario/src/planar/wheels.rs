//! The reaction wheels in the planar loop (docs/planar.md, "Reaction wheels"): the checks of
//! `[plant.robots.wheel]`, the wheel's law as the loop reads it, and the full/free rule at
//! the momentum limit applied after every jump.

use oosim_controllers::planar::WheelLaw;

use super::build::PlanarLoop;
use super::config::PlanarScenario;
use super::model::PlanarMode;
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

    /// Makes robot `j`'s wheel full or free, after a jump, as its momentum `h` and what it is
    /// asked to give, `u = Tc - Tt`, say: a free wheel whose `|h|` has reached the limit `H`
    /// (`reached`: its guard just fired) and would load further (`u h < 0`) becomes full on
    /// the side `sign h`, held exactly at `+-H`; a full wheel asked to unload (`s u > 0`) is
    /// free again. Each change re-allocates the robot's thrusters (the torque the allocation
    /// is asked for jumps), which may change `Tt`: hence the repetition (at most four
    /// passes).
    pub(super) fn settle_wheel(
        &self,
        t: f64,
        z: &mut [f64],
        j: usize,
        mode: &mut PlanarMode,
        reached: bool,
    ) {
        let limit = self.plant.robots[j].wheel.and_then(|w| w.momentum_limit);
        let (Some(limit), Some(i)) = (limit, self.plant.wheel_index(j)) else {
            return;
        };
        for pass in 0..4 {
            let s = self.signals(t, z, mode);
            let u = s.commands[j].thrust[2] - s.inputs[j].torque;
            let (h, full) = (z[i], mode.wheels_full[j]);
            if full == 0 {
                let at_limit = (reached && pass == 0) || h.abs() >= limit;
                if !(at_limit && u * h < 0.0) {
                    return;
                }
                let side: i8 = if h > 0.0 { 1 } else { -1 };
                mode.wheels_full[j] = side;
                z[i] = f64::from(side) * limit;
            } else if f64::from(full) * u > 0.0 {
                mode.wheels_full[j] = 0;
            } else {
                return;
            }
            self.reallocate_group(t, z, j, mode);
        }
    }
}
