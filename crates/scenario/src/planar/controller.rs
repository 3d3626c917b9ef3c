//! `[controller]` of a planar scenario: its checks (each naming its key path) and the law it
//! describes. `kind = "backstepping"` takes `body_gain`, `robot_gains` and `thrust_law`;
//! `kind = "pd_on_off"` takes `kp` and `kd`; a key of the other kind is refused.

use oosim_controllers::planar::{PlanarBackstepping, PlanarPd};

use super::build::PlanarControl;
use super::config::{ControllerSection, PlanarScenario};
use super::validate::Findings;
use crate::diagnostic::ErrorClass;

const BACKSTEPPING_KEYS: &str = "body_gain, robot_gains and thrust_law";
const PD_KEYS: &str = "kp and kd";

/// Checks `[controller]` of `s` into `f`.
pub(super) fn check(s: &PlanarScenario, f: &mut Findings) {
    let c = &s.controller;
    let n = s.plant.robots.len();
    let missing = |f: &mut Findings, key: &str, kind: &str, allowed: &str| {
        f.push(
            ErrorClass::MissingKey,
            format!("controller.{key}"),
            format!("`controller.{key}` is required for kind = \"{kind}\""),
            String::new(),
            allowed,
        )
    };
    let foreign = |f: &mut Findings, key: &str, kind: &str, allowed: &str| {
        f.push(
            ErrorClass::Conflict,
            format!("controller.{key}"),
            format!("`controller.{key}` has no meaning for kind = \"{kind}\""),
            key.to_owned(),
            allowed,
        )
    };
    match c.kind.as_str() {
        "backstepping" => {
            for (key, given) in [("kp", c.kp.is_some()), ("kd", c.kd.is_some())] {
                if given {
                    foreign(f, key, "backstepping", BACKSTEPPING_KEYS);
                }
            }
            match c.body_gain {
                Some(k) => f.positive("controller.body_gain", k, "1/s"),
                None => missing(f, "body_gain", "backstepping", "a gain in 1/s, > 0"),
            }
            let Some(gains) = &c.robot_gains else {
                missing(f, "robot_gains", "backstepping", "one gain per robot (1/s)");
                return;
            };
            if gains.len() != n {
                f.push(
                    ErrorClass::WrongLength,
                    "controller.robot_gains".into(),
                    format!(
                        "`controller.robot_gains` has {} gains for {n} robots",
                        gains.len()
                    ),
                    format!("{} elements", gains.len()),
                    "one gain per robot (1/s)",
                );
            }
            for (j, k) in gains.iter().enumerate() {
                f.positive(&format!("controller.robot_gains[{j}]"), *k, "1/s");
            }
        }
        "pd_on_off" => {
            for (key, given) in [
                ("body_gain", c.body_gain.is_some()),
                ("robot_gains", c.robot_gains.is_some()),
                ("thrust_law", c.thrust_law.is_some()),
            ] {
                if given {
                    foreign(f, key, "pd_on_off", PD_KEYS);
                }
            }
            for (key, gains, unit) in [
                ("kp", c.kp, "N/m (x, y) and N m/rad (theta)"),
                ("kd", c.kd, "N s/m (x, y) and N m s/rad (theta)"),
            ] {
                let Some(gains) = gains else {
                    missing(f, key, "pd_on_off", "three gains [x, y, theta], >= 0");
                    continue;
                };
                for (a, k) in gains.into_iter().enumerate() {
                    let path = format!("controller.{key}[{a}]");
                    f.number(&path, k, k >= 0.0, &format!(">= 0 {unit}"));
                }
            }
        }
        other => f.push(
            ErrorClass::UnknownVariant,
            "controller.kind".into(),
            format!("unknown planar controller kind \"{other}\""),
            format!("\"{other}\""),
            "backstepping or pd_on_off",
        ),
    }
}

/// The law of a checked `[controller]` (an error names a missing key otherwise).
pub(super) fn control_of(c: &ControllerSection) -> Result<PlanarControl, String> {
    Ok(match c.kind.as_str() {
        "pd_on_off" => PlanarControl::Pd(PlanarPd {
            kp: c.kp.ok_or("kp")?,
            kd: c.kd.ok_or("kd")?,
        }),
        _ => PlanarControl::Backstepping(PlanarBackstepping {
            body_gain: c.body_gain.ok_or("body_gain")?,
            robot_gains: c.robot_gains.clone().ok_or("robot_gains")?,
            law: c.thrust_law.unwrap_or_default(),
        }),
    })
}
