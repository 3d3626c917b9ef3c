//! `[thrusters] modulator` and the PWPF keys `km`, `tau`, `u_on`, `u_off`.

use super::{num, Checker};
use crate::config::{Modulator, Scenario, ThrustersConfig};

/// With `"pwpf"`: each parameter in range, `u_off < u_on`, continuous-time control. With
/// `"relay"`: the PWPF keys left at their defaults (a value set there would do nothing).
pub(super) fn check_modulator(c: &mut Checker, s: &Scenario) {
    let t = &s.thrusters;
    let keys = [
        ("km", t.km, "PWPF filter gain, 1"),
        ("tau", t.tau, "PWPF filter time constant, s"),
        ("u_on", t.u_on, "PWPF on-threshold, N"),
        ("u_off", t.u_off, "PWPF off-threshold, N"),
    ];
    match t.modulator {
        Modulator::Relay => {
            for ((key, value, _), default) in keys.into_iter().zip(ThrustersConfig::PWPF_DEFAULTS) {
                if value != default {
                    c.conflict(
                        &format!("thrusters.{key}"),
                        format!(
                            "`thrusters.{key}` = {} is a parameter of the PWPF modulator, but `thrusters.modulator` is \"relay\": \
                             set `modulator = \"pwpf\"` or remove the key",
                            num(value)
                        ),
                        num(value),
                        &format!("the default {} with modulator = \"relay\"", num(default)),
                    );
                }
            }
        }
        Modulator::Pwpf => {
            for (key, value, what) in keys {
                c.positive(&format!("thrusters.{key}"), value, what);
            }
            if t.u_on.is_finite() && t.u_off.is_finite() && t.u_off > 0.0 && t.u_on <= t.u_off {
                c.conflict(
                    "thrusters.u_on",
                    format!(
                        "`thrusters.u_on` = {} N is not above `thrusters.u_off` = {} N: the Schmitt trigger needs u_on > u_off",
                        num(t.u_on),
                        num(t.u_off)
                    ),
                    num(t.u_on),
                    &format!("> u_off = {} N", num(t.u_off)),
                );
            }
            let period = s.controller.sample_period();
            if period > 0.0 {
                c.conflict(
                    "thrusters.modulator",
                    format!(
                        "`thrusters.modulator` = \"pwpf\" filters a continuous-time command, but `controller.sample_period` = {} s",
                        num(period)
                    ),
                    "\"pwpf\"".to_owned(),
                    "\"relay\" with a sampled controller, or controller.sample_period = 0 with \"pwpf\"",
                );
            }
        }
    }
}
