//! What a failed run means in the terms of its scenario file: the state component by name
//! instead of an index, and the keys to change.
//!
//! The integrator's [`SimError`] speaks of components, guards and step sizes; a researcher
//! editing a scenario needs `v1` (left robot velocity) and "raise `solver.zeno_max_jumps` or give
//! the valve a `thrusters.min_on_time`".

use oosim_hybrid::SimError;

use super::rows::EventRow;
use super::RunFailure;
use crate::assemble::{ClosedLoop, Quadrature};
use crate::config::Scenario;
use crate::validate::num;

/// The name and meaning of state component `i` of `model`.
pub fn component_name(model: &ClosedLoop, i: usize) -> (&'static str, &'static str) {
    const FREE_FLYERS: [(&str, &str); 6] = [
        ("x0", "body position, m"),
        ("v0", "body velocity, m/s"),
        ("x1", "left robot position, m"),
        ("v1", "left robot velocity, m/s"),
        ("x2", "right robot position, m"),
        ("v2", "right robot velocity, m/s"),
    ];
    const RIGID: [(&str, &str); 2] = [
        ("x", "assembly position, m"),
        ("v", "assembly velocity, m/s"),
    ];
    let plant: &[(&str, &str)] = if model.reach().is_some() {
        &FREE_FLYERS
    } else {
        &RIGID
    };
    if let Some(&named) = plant.get(i) {
        return named;
    }
    match model.quadratures().get(i - plant.len()) {
        Some(Quadrature::Impulse1) => ("impulse1", "integral |u1| dt, N s"),
        Some(Quadrature::Impulse2) => ("impulse2", "integral |u2| dt, N s"),
        Some(Quadrature::OnTime1) => ("on_time1", "thruster1 on-time, s"),
        Some(Quadrature::OnTime2) => ("on_time2", "thruster2 on-time, s"),
        Some(Quadrature::ThrusterWork) => ("thruster_work", "integral |u v| dt, J"),
        Some(Quadrature::BodyErrorSquared) => ("body_error_squared", "integral e0^2 dt, m^2 s"),
        Some(Quadrature::ManipulatorEnergy) => ("manipulator_energy", "integral max(P, 0) dt, J"),
        Some(Quadrature::ManipulatorEnergyRecuperated) => {
            ("manipulator_energy_recuperated", "integral P dt, J")
        }
        None => ("?", "unknown component"),
    }
}

/// The message of a failed run: what happened, when, where, and what to try, naming the
/// scenario's keys. `last_event` is the last row written before the failure, if any.
pub fn explain(
    failure: &RunFailure,
    model: &ClosedLoop,
    scenario: &Scenario,
    last_event: Option<&EventRow>,
) -> String {
    let e = match failure {
        RunFailure::Integrator(e) => e,
        RunFailure::Io(msg) => return format!("writing outputs failed: {msg}"),
        RunFailure::Stopped(msg) => return msg.clone(),
    };
    let s = &scenario.solver;
    let last = last_event
        .filter(|r| !r.actuator.is_empty())
        .map(|r| {
            format!(
                " (the last event row: {} {} at t = {} s)",
                r.actuator,
                r.kind.name(),
                r.t
            )
        })
        .unwrap_or_default();
    match e {
        SimError::NonFiniteState {
            time,
            component,
            value,
        } => {
            let (name, what) = component_name(model, *component);
            let sampled = if scenario.controller.sample_period() > 0.0 {
                format!(
                    "a sampled loop is unstable when a gain times `controller.sample_period` (= {} s) is too large: lower `controller.gains` or shorten the period; ",
                    num(scenario.controller.sample_period())
                )
            } else {
                "lower `controller.gains`; ".to_owned()
            };
            format!(
                "non-finite state at t = {time} s: component {component} `{name}` ({what}) is {value}: the closed loop diverged. Try: {sampled}check masses and `controller.mass_errors` for extreme values; or tighten `solver.rtol` / set `solver.h_max`"
            )
        }
        SimError::StepSizeUnderflow { time, h } => {
            let resolution = 16.0 * f64::EPSILON * time.abs().max(1.0);
            let advice = match s.h_max {
                Some(h_max) if h_max <= resolution => format!(
                    "`solver.h_max` = {} s is below what the time t = {time} s can resolve ({} s): raise it or remove it",
                    num(h_max),
                    num(resolution)
                ),
                _ => "the closed loop is too stiff or too violent for the tolerances: relax `solver.rtol` / `solver.atol`, or lower `controller.gains`".to_owned(),
            };
            format!(
                "step size underflow at t = {time} s: h = {} s, below the time resolution {} s. Try: {advice}",
                num(*h),
                num(resolution)
            )
        }
        SimError::Zeno {
            surface,
            time,
            count,
            window,
        } => zeno(surface, *time, *count, *window, scenario, &last),
        SimError::TooManySteps { time, max_steps } => format!(
            "too many steps: {max_steps} step attempts by t = {time} s of {} s. Try: raise `solver.max_steps`, relax `solver.rtol`, or raise `solver.h_max`",
            num(scenario.duration)
        ),
        other => format!("the integrator stopped: {other}"),
    }
}

/// The Zeno message; the advice depends on what makes the jumps: controller samples when
/// they alone would fill a good part of the window, the thruster valves otherwise.
fn zeno(
    surface: &str,
    time: f64,
    count: usize,
    window: f64,
    scenario: &Scenario,
    last: &str,
) -> String {
    let s = &scenario.solver;
    let t = &scenario.thrusters;
    let period = scenario.controller.sample_period();
    let head = format!(
        "Zeno accumulation at t = {time} s: {count} jumps within {} s, the last on `{surface}`{last}",
        num(window)
    );
    let limits = format!(
        "raise `solver.zeno_max_jumps` (now {}) or shorten `solver.zeno_window` (now {} s)",
        s.zeno_max_jumps,
        num(s.zeno_window)
    );
    if period > 0.0 && window / period >= 0.5 * count as f64 {
        format!(
            "{head}: the controller samples every {} s, so samples alone nearly fill the window. Try: a longer `controller.sample_period`, or {limits}",
            num(period)
        )
    } else {
        format!(
            "{head}: the thrusters switch faster than any valve can, and the run stops rather than crawl. Try: `thrusters.hysteresis` > 0 or a `thrusters.min_on_time` / `thrusters.lag` a real valve has (now {} s and [{}, {}] s); or, if the switching is genuine, {limits}",
            num(t.min_on_time),
            num(t.lag[0]),
            num(t.lag[1]),
        )
    }
}
