//! The checks of each section: physical ranges, finiteness, and the combinations within and
//! across sections that cannot mean what they say.

use super::{num, Checker, RTOL_RANGE};
use crate::config::{
    ControllerConfig, PerThruster, PlantConfig, ReferenceConfig, Scenario, GUARD_SAMPLES_MAX,
};
use crate::diagnostic::{ErrorClass, WarningClass};

pub(super) fn check_plant(c: &mut Checker, plant: &PlantConfig) {
    match plant {
        PlantConfig::FreeFlyers(p) => {
            c.positive("plant.body_mass", p.body_mass, "body mass m0, kg");
            c.positive(
                "plant.robot_masses[0]",
                p.robot_masses[0],
                "left robot mass m1, kg",
            );
            c.positive(
                "plant.robot_masses[1]",
                p.robot_masses[1],
                "right robot mass m2, kg",
            );
            c.positive("plant.reach", p.reach, "manipulator reach, m");
        }
        PlantConfig::RigidBody(p) => {
            c.positive("plant.body_mass", p.body_mass, "assembly mass, kg")
        }
    }
}

pub(super) fn check_thrusters(c: &mut Checker, s: &Scenario) {
    let t = &s.thrusters;
    let names = ["thruster1", "thruster2"];
    for i in t.force.indices() {
        let what = match t.force {
            PerThruster::Both(_) => "thrust f_m, N".to_owned(),
            PerThruster::Each(_) => format!("{} thrust f_m, N", names[i]),
        };
        c.positive(&t.force.path("thrusters.force", i), t.force.get(i), &what);
    }
    for i in t.trigger.indices() {
        let what = match t.trigger {
            PerThruster::Both(_) => "trigger level f_t, N".to_owned(),
            PerThruster::Each(_) => format!("{} trigger level f_t, N", names[i]),
        };
        c.positive(
            &t.trigger.path("thrusters.trigger", i),
            t.trigger.get(i),
            &what,
        );
    }
    c.non_negative(
        "thrusters.hysteresis",
        t.hysteresis,
        "Schmitt half-width, N",
    );
    c.non_negative("thrusters.min_on_time", t.min_on_time, "minimum on-time, s");
    c.non_negative("thrusters.lag[0]", t.lag[0], "thruster1 lag, s");
    c.non_negative("thrusters.lag[1]", t.lag[1], "thruster2 lag, s");
    if let Some(isp) = t.isp {
        c.positive("thrusters.isp", isp, "specific impulse, s");
    }
    // The lowest trigger bounds the hysteresis; one message for the pair.
    let trigger = t.trigger.each()[0].min(t.trigger.each()[1]);
    let trigger_text = match t.trigger {
        PerThruster::Both(v) => format!("`thrusters.trigger` = {} N", num(v)),
        PerThruster::Each(_) => format!("the lower `thrusters.trigger` = {} N", num(trigger)),
    };
    if t.hysteresis.is_finite() && trigger > 0.0 && t.hysteresis >= trigger {
        let message = format!(
            "`thrusters.hysteresis` = {} N is not below {trigger_text}: the switch-off level \
             trigger - hysteresis would be <= 0, so a thruster, once on, never turns off",
            num(t.hysteresis),
        );
        c.conflict(
            "thrusters.hysteresis",
            message,
            num(t.hysteresis),
            &format!("0 <= hysteresis < trigger = {}", num(trigger)),
        );
    }
    let pairs = match (t.trigger, t.force) {
        (PerThruster::Both(_), PerThruster::Both(_)) => 0..1,
        _ => 0..2,
    };
    for i in pairs {
        let (trigger, force) = (t.trigger.get(i), t.force.get(i));
        if trigger.is_finite() && force > 0.0 && trigger > force {
            let (tp, fp) = (
                t.trigger.path("thrusters.trigger", i),
                t.force.path("thrusters.force", i),
            );
            let message = format!(
                "`{tp}` = {} N is above `{fp}` = {} N: a thruster fires only when asked for \
                 more than it can give",
                num(trigger),
                num(force)
            );
            c.warn(WarningClass::TriggerAboveForce, &tp, message);
        }
    }
}

pub(super) fn check_controller(c: &mut Checker, s: &Scenario) {
    let period_path = "controller.sample_period";
    match &s.controller {
        ControllerConfig::Backstepping(b) => {
            for (i, name) in ["K0", "K1", "K2"].iter().enumerate() {
                c.positive(
                    &format!("controller.gains[{i}]"),
                    b.gains[i],
                    &format!("gain {name}, 1/s"),
                );
            }
            c.non_negative(period_path, b.sample_period, "sample period, s");
            if let Some(m) = b.mass_estimates {
                for (i, who) in ["body m0", "left robot m1", "right robot m2"]
                    .iter()
                    .enumerate()
                {
                    c.positive(
                        &format!("controller.mass_estimates[{i}]"),
                        m[i],
                        &format!("estimate of the {who} mass, kg"),
                    );
                }
                if b.mass_errors.iter().any(|e| *e != 0.0) {
                    let message = format!(
                        "`controller.mass_estimates` and `controller.mass_errors` = [{}] both set the controller's \
                         mass estimates: give one or the other",
                        b.mass_errors.map(num).join(", ")
                    );
                    c.conflict(
                        "controller.mass_estimates",
                        message,
                        format!("[{}]", m.map(num).join(", ")),
                        "either `mass_estimates` (kg) or a nonzero `mass_errors`, not both",
                    );
                }
            }
            for (i, who) in ["body", "left robot", "right robot"].iter().enumerate() {
                let v = b.mass_errors[i];
                c.range(
                    &format!("controller.mass_errors[{i}]"),
                    v,
                    v > -1.0,
                    "> -1 (an estimate above 0 kg)",
                    &format!("relative error of the {who} mass estimate"),
                );
            }
            for (i, who) in ["left", "right"].iter().enumerate() {
                let v = b.manipulator_efficiency[i];
                c.range(
                    &format!("controller.manipulator_efficiency[{i}]"),
                    v,
                    v > 0.0 && v <= 1.0,
                    "in (0, 1]",
                    &format!("{who} manipulator efficiency"),
                );
            }
            if let Some(limit) = b.manipulator_force_limit {
                c.positive(
                    "controller.manipulator_force_limit",
                    limit,
                    "manipulator force limit, N",
                );
            }
            if let PlantConfig::RigidBody(_) = s.plant {
                c.conflict(
                    "controller.kind",
                    "`controller.kind` = \"backstepping\" needs manipulators, but `plant.kind` = \"rigid_body\" has none"
                        .to_owned(),
                    "\"backstepping\"".to_owned(),
                    "\"pd_on_off\" for plant.kind = \"rigid_body\", or plant.kind = \"free_flyers\"",
                );
            }
        }
        ControllerConfig::PdOnOff(p) => {
            c.positive("controller.kp", p.kp, "proportional gain, N/m");
            c.non_negative("controller.kd", p.kd, "derivative gain, N s/m");
            c.non_negative(period_path, p.sample_period, "sample period, s");
            if let PlantConfig::FreeFlyers(_) = s.plant {
                c.conflict(
                    "controller.kind",
                    "`controller.kind` = \"pd_on_off\" controls a rigid assembly with thrusters only, but \
                     `plant.kind` = \"free_flyers\" also needs manipulator forces"
                        .to_owned(),
                    "\"pd_on_off\"".to_owned(),
                    "\"backstepping\" for plant.kind = \"free_flyers\", or plant.kind = \"rigid_body\"",
                );
            }
        }
    }
    let period = s.controller.sample_period();
    if period.is_finite() && s.duration.is_finite() && s.duration > 0.0 && period >= s.duration {
        let message = format!(
            "`controller.sample_period` = {} s is not shorter than `duration` = {} s: the controller would sample once",
            num(period),
            num(s.duration)
        );
        c.conflict(
            period_path,
            message,
            num(period),
            &format!(
                "0 (continuous) or 0 < sample_period < duration = {}",
                num(s.duration)
            ),
        );
    }
}

pub(super) fn check_sensor(c: &mut Checker, s: &Scenario) {
    let var = s.sensor.velocity_noise_variance;
    c.non_negative(
        "sensor.velocity_noise_variance",
        var,
        "velocity noise variance, m^2/s^2",
    );
    if var.is_finite() && var > 0.0 && s.controller.sample_period() == 0.0 {
        let message = format!(
            "`sensor.velocity_noise_variance` = {} m^2/s^2 needs a sampled controller: with \
             `controller.sample_period` = 0 (continuous time) white noise has no meaning; set \
             `controller.sample_period` > 0 (e.g. 0.01 s), and noise is drawn once per sample",
            num(var)
        );
        c.conflict(
            "sensor.velocity_noise_variance",
            message,
            num(var),
            "0 with continuous-time control, or set controller.sample_period > 0",
        );
    }
}

pub(super) fn check_reference(c: &mut Checker, s: &Scenario) {
    match &s.reference {
        ReferenceConfig::Trapezoid(r) => {
            c.finite("reference.accel", r.accel, "ramp acceleration, m/s^2");
            c.positive("reference.ramp_time", r.ramp_time, "ramp duration, s");
            c.non_negative("reference.cruise_time", r.cruise_time, "cruise duration, s");
            c.non_negative("reference.start", r.start, "start time, s");
        }
        ReferenceConfig::Sine(r) => {
            c.finite("reference.amplitude", r.amplitude, "amplitude, m");
            c.positive("reference.omega", r.omega, "angular frequency, rad/s");
            c.finite("reference.phase", r.phase, "phase, rad");
            c.finite("reference.offset", r.offset, "offset, m");
        }
        ReferenceConfig::Hold(r) => c.finite("reference.position", r.position, "set point, m"),
        ReferenceConfig::Waypoints(w) => super::waypoints::check_waypoints(c, w, s.duration),
    }
    let mass = s.plant.total_mass();
    let force = s.thrusters.force.each()[0].min(s.thrusters.force.each()[1]);
    let accel = s.reference.peak_acceleration();
    if accel.is_finite() && mass.is_finite() && force > 0.0 && mass * accel > force {
        let path = match s.reference {
            ReferenceConfig::Sine(_) => "reference.omega",
            ReferenceConfig::Waypoints(_) => "reference.positions",
            _ => "reference.accel",
        };
        let message = format!(
            "`{path}`: the reference's peak acceleration {} m/s^2 needs {} N on the {} kg assembly, more than one \
             thruster gives ({}{} N): the body will fall behind",
            num(accel),
            num(mass * accel),
            num(mass),
            if s.thrusters.force.uniform().is_some() { "`thrusters.force` = " } else { "the weaker `thrusters.force` = " },
            num(force)
        );
        c.warn(WarningClass::ReferenceTooFast, path, message);
    }
}

/// The reference's initial velocity, in m/s.
fn reference_start_speed(r: &ReferenceConfig) -> f64 {
    match r {
        ReferenceConfig::Sine(r) => r.amplitude * r.omega * r.phase.cos(),
        ReferenceConfig::Waypoints(w) => w.interpolant().map_or(0.0, |w| {
            oosim_controllers::Reference::Waypoints(w).velocity(0.0)
        }),
        _ => 0.0,
    }
}

pub(super) fn check_initial(c: &mut Checker, s: &Scenario) {
    let i = &s.initial;
    let keys = [
        ("x0", i.x0),
        ("v0", i.v0),
        ("x1", i.x1),
        ("v1", i.v1),
        ("x2", i.x2),
        ("v2", i.v2),
    ];
    for (key, value) in keys {
        if let Some(v) = value {
            c.finite(
                &format!("initial.{key}"),
                v,
                if key.starts_with('x') {
                    "position, m"
                } else {
                    "velocity, m/s"
                },
            );
        }
    }
    match &s.plant {
        PlantConfig::RigidBody(_) => {
            for (key, value) in &keys[2..] {
                if let Some(v) = value {
                    let path = format!("initial.{key}");
                    let message = format!("`{path}` describes a robot, but `plant.kind` = \"rigid_body\" has only x0 and v0");
                    c.conflict(
                        &path,
                        message,
                        num(*v),
                        "only `x0` and `v0` for plant.kind = \"rigid_body\"",
                    );
                }
            }
        }
        PlantConfig::FreeFlyers(p) => {
            let st = i.resolve(p.reach);
            if !(p.reach > 0.0 && [st.x0, st.x1, st.x2].iter().all(|v| v.is_finite())) {
                return;
            }
            let sides = [
                (
                    "d1 = x0 - x1",
                    st.x0 - st.x1,
                    if i.x1.is_some() {
                        "initial.x1"
                    } else {
                        "initial.x0"
                    },
                ),
                (
                    "d2 = x2 - x0",
                    st.x2 - st.x0,
                    if i.x2.is_some() {
                        "initial.x2"
                    } else {
                        "initial.x0"
                    },
                ),
            ];
            for (what, d, path) in sides {
                if !(d > 0.0 && d < p.reach) {
                    let message = format!(
                        "`{path}`: initial distance {what} = {} m is outside (0, reach) = (0, {}) m: the manipulator \
                         cannot hold the body",
                        num(d),
                        num(p.reach)
                    );
                    c.conflict(
                        path,
                        message,
                        format!("{what} = {} m", num(d)),
                        &format!("0 < {what} < {}", num(p.reach)),
                    );
                }
            }
            // A reference that starts moving while the assembly is at rest must be caught up
            // by thrust; meanwhile the manipulators drag the body ahead of the robots by about
            // m dv^2 / (2 f_m). If that alone exceeds the slack of half the reach, say so.
            let dv = (reference_start_speed(&s.reference) - st.v0).abs();
            let mass = s.plant.total_mass();
            let force = s.thrusters.force.each()[0].min(s.thrusters.force.each()[1]);
            if dv.is_finite() && force > 0.0 && mass * dv * dv / (2.0 * force) > p.reach / 2.0 {
                let message = format!(
                    "`reference`: the reference starts at {} m/s relative to the body: catching up with {} N takes about {} s, \
                     during which the robots drift about {} m from the body, more than half the reach ({} m)",
                    num(dv),
                    num(force),
                    num(mass * dv / force),
                    num(mass * dv * dv / (2.0 * force)),
                    num(p.reach / 2.0)
                );
                c.warn(WarningClass::ReferenceStartsMoving, "reference", message);
            }
        }
    }
}

pub(super) fn check_solver(c: &mut Checker, s: &Scenario) {
    if let Some((message, found, allowed)) = crate::config::method_conflict(s) {
        c.conflict("solver.method", message, found, allowed);
    }
    let (lo, hi) = RTOL_RANGE;
    let rtol = s.solver.rtol;
    c.range(
        "solver.rtol",
        rtol,
        (lo..=hi).contains(&rtol),
        &format!("in [{}, {}]", num(lo), num(hi)),
        "relative tolerance",
    );
    let atol = s.solver.atol;
    c.range(
        "solver.atol",
        atol,
        atol > 0.0 && atol <= 1.0,
        "in (0, 1]",
        "absolute tolerance",
    );
    if let Some(h) = s.solver.h_max {
        c.positive("solver.h_max", h, "largest step, s");
    }
    if s.solver.max_steps == 0 {
        c.error(
            ErrorClass::OutOfRange,
            "solver.max_steps",
            "`solver.max_steps` (largest number of step attempts) = 0 is out of range: must be >= 1".to_owned(),
            "0".to_owned(),
            ">= 1",
        );
    }
    if s.solver.zeno_max_jumps == 0 {
        c.error(
            ErrorClass::OutOfRange,
            "solver.zeno_max_jumps",
            "`solver.zeno_max_jumps` (jumps allowed within `solver.zeno_window`) = 0 is out of range: must be >= 1".to_owned(),
            "0".to_owned(),
            ">= 1",
        );
    }
    c.non_negative(
        "solver.zeno_window",
        s.solver.zeno_window,
        "Zeno guard window, s",
    );
    // Every sample is a jump for the Zeno guard: a sampling so fast that more than
    // zeno_max_jumps samples fit into zeno_window stops every run at its start.
    let (period, jumps, window) = (
        s.controller.sample_period(),
        s.solver.zeno_max_jumps,
        s.solver.zeno_window,
    );
    if period > 0.0 && period.is_finite() && window.is_finite() && period * jumps as f64 <= window {
        let message = format!(
            "`controller.sample_period` = {} s samples more than `solver.zeno_max_jumps` = {jumps} times within `solver.zeno_window` = {} s: every sample is a jump, so the run would stop as Zeno behaviour at once",
            num(period),
            num(window)
        );
        c.conflict(
            "controller.sample_period",
            message,
            num(period),
            &format!(
                "sample_period > zeno_window / zeno_max_jumps = {} s, or raise solver.zeno_max_jumps",
                num(window / jumps as f64)
            ),
        );
    }
    let samples = s.solver.guard_samples;
    if samples > GUARD_SAMPLES_MAX {
        c.error(
            ErrorClass::OutOfRange,
            "solver.guard_samples",
            format!("`solver.guard_samples` (guard samples per step) = {samples} is out of range: must be in [0, {GUARD_SAMPLES_MAX}]"),
            samples.to_string(),
            &format!("in [0, {GUARD_SAMPLES_MAX}]"),
        );
    }
}
