//! What a run would cost, estimated before it starts, and settings that are each valid but
//! contradict the run's length.
//!
//! The estimates are lower bounds on the integration steps: every controller sample is a time
//! event that ends a step, and no step is longer than `solver.h_max`. A run whose lower bound
//! exceeds `solver.max_steps` would stop with "too many steps" after minutes of work; it is
//! refused at once, naming the key. (The trajectory-row limit, [`super::MAX_TRAJECTORY_ROWS`],
//! is checked with the other output settings.)
//!
//! A thrust acceleration far beyond any spacecraft's makes the on-off limit cycles shorter in
//! proportion: a 1e18 N thruster on a 90 kg robot switches so often that the run stops with
//! "too many steps" after a minute. No closed form bounds the switchings of every loop, so the
//! check is a documented physical range instead: `force / mass` of the body a thruster moves
//! (the robot carrying it, or the rigid assembly) at most [`MAX_THRUST_ACCELERATION`].

use super::{num, Checker};
use crate::config::{PlantConfig, ReferenceConfig, Scenario};

/// The largest thrust acceleration a scenario may ask for (m/s^2): `force / mass` of the body a
/// thruster moves. 1e6 m/s^2 (about 1e5 g) is four orders of magnitude above a chemical
/// thruster on a small spacecraft; at it the paper's loops still finish in well under a second.
pub const MAX_THRUST_ACCELERATION: f64 = 1e6;

/// The mass (kg) that thruster `i` accelerates: its robot, or the rigid assembly.
fn thruster_mass(plant: &PlantConfig, i: usize) -> f64 {
    match plant {
        PlantConfig::FreeFlyers(p) => p.robot_masses[i],
        PlantConfig::RigidBody(p) => p.body_mass,
    }
}
use crate::diagnostic::WarningClass;

/// Refuses runs whose lower bound on the steps exceeds `solver.max_steps`.
pub(super) fn check_work(c: &mut Checker, s: &Scenario) {
    let force = &s.thrusters.force;
    for i in force.indices() {
        let (f, m) = (force.get(i), thruster_mass(&s.plant, i));
        if f.is_finite() && m.is_finite() && m > 0.0 && f / m > MAX_THRUST_ACCELERATION {
            let path = force.path("thrusters.force", i);
            let message = format!(
                "`{path}` = {} N on {} kg is a thrust acceleration of {} m/s^2, more than the limit of {} m/s^2: \
                 the on-off limit cycles shorten in proportion and the run would take minutes before stopping \
                 with \"too many steps\"",
                num(f),
                num(m),
                num(f / m),
                num(MAX_THRUST_ACCELERATION)
            );
            c.conflict(
                &path,
                message,
                num(f),
                &format!(
                    "force <= {} N for this mass",
                    num(MAX_THRUST_ACCELERATION * m)
                ),
            );
        }
    }
    let max_steps = s.solver.max_steps as f64;
    let period = s.controller.sample_period();
    if period > 0.0 && s.duration / period > max_steps {
        let message = format!(
            "`controller.sample_period` = {} s over `duration` = {} s is {} controller samples; every sample ends an \
             integration step, so the run needs more than `solver.max_steps` = {} steps and would stop with \"too many steps\"",
            num(period),
            num(s.duration),
            num((s.duration / period).floor()),
            num(max_steps)
        );
        c.conflict(
            "controller.sample_period",
            message,
            num(period),
            &format!(
                "sample_period >= duration / max_steps = {} s, or raise solver.max_steps",
                num(s.duration / max_steps)
            ),
        );
    }
    if let Some(h_max) = s.solver.h_max {
        if h_max > 0.0 && s.duration / h_max > max_steps {
            let message = format!(
                "`solver.h_max` = {} s over `duration` = {} s is at least {} steps, more than `solver.max_steps` = {}: \
                 the run would stop with \"too many steps\"",
                num(h_max),
                num(s.duration),
                num((s.duration / h_max).floor()),
                num(max_steps)
            );
            c.conflict(
                "solver.h_max",
                message,
                num(h_max),
                &format!(
                    "h_max >= duration / max_steps = {} s, or raise solver.max_steps",
                    num(s.duration / max_steps)
                ),
            );
        }
    }
}

/// Warns of settings that the run's length makes meaningless.
pub(super) fn check_contradictions(c: &mut Checker, s: &Scenario) {
    let d = s.duration;
    let t = &s.thrusters;
    if t.min_on_time > 0.0 && t.min_on_time >= d {
        let message = format!(
            "`thrusters.min_on_time` = {} s is not shorter than `duration` = {} s: a thruster that fires stays on \
             until the end of the run",
            num(t.min_on_time),
            num(d)
        );
        c.warn(
            WarningClass::MinOnTimeTooLong,
            "thrusters.min_on_time",
            message,
        );
    }
    for (i, lag) in t.lag.iter().enumerate() {
        if *lag > 0.0 && *lag >= d {
            let message = format!(
                "`thrusters.lag[{i}]` = {} s is not shorter than `duration` = {} s: thruster{} acts only after the \
                 end of the run, so its impulse is 0",
                num(*lag),
                num(d),
                i + 1
            );
            c.warn(
                WarningClass::LagTooLong,
                &format!("thrusters.lag[{i}]"),
                message,
            );
        }
    }
    if let ReferenceConfig::Trapezoid(r) = &s.reference {
        let end = r.start + 2.0 * r.ramp_time + r.cruise_time;
        if r.start >= d {
            let message = format!(
                "`reference.start` = {} s is not before the end of the run (`duration` = {} s): the reference never \
                 moves, and the run only holds x_d = 0",
                num(r.start),
                num(d)
            );
            c.warn(
                WarningClass::ReferenceStartsAfterEnd,
                "reference.start",
                message,
            );
        } else if end > d {
            let message = format!(
                "`reference`: the trapezoid ends at start + 2 ramp_time + cruise_time = {} s, after the end of the run \
                 (`duration` = {} s): the run stops while the reference still moves",
                num(end),
                num(d)
            );
            c.warn(WarningClass::ReferenceEndsAfterRun, "reference", message);
        }
    }
}
