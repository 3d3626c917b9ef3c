//! The studies of the paper report built from variants of the paper's scenarios: the printed
//! thrust law against the consistent one, and Fig. 3's hold against the valve model.

use oosim_scenario::config::{ControllerConfig, ThrustLaw};
use oosim_scenario::run::EventRowKind;
use oosim_scenario::Scenario;

use super::jobs::{self, FIG05, FIG07};
use super::tables::{analytic_for, cycle_of};
use crate::analytic::PdValve;
use crate::claims::RunSet;
use crate::doc::{Document, Table};
use crate::format::num;
use crate::rounding::{body_error_is_zero, body_error_text};
use crate::runs::Run;

fn law_name(s: &Scenario) -> &'static str {
    match &s.controller {
        ControllerConfig::Backstepping(c) => match c.thrust_law {
            ThrustLaw::Paper => "paper",
            ThrustLaw::Consistent => "consistent",
        },
        ControllerConfig::PdOnOff(_) => "n/a",
    }
}

/// The printed thrust law against the consistent one; `src` names the scenario directory.
pub fn thrust_laws(d: &mut Document, set: &RunSet<'_>, src: &str) {
    d.h2("Thrust laws: as printed (\"paper\") and consistent");
    if set.get(FIG05).is_none() && set.get(FIG07).is_none() {
        d.para(format!(
            "Not run: `{src}` has neither `{FIG05}` nor `{FIG07}`, the runs this comparison switches between the two laws."
        ));
        return;
    }
    d.para("Eq. 8 as printed misses `m1 ad` in c1 and `m2 ad` in c2, which leaves residuals `+ad` and `-ad` in the robots' errors `e1''` and `e2''` (docs/model.md, \"Backstepping controller\"); the consistent law restores them. Same scenarios, only `controller.thrust_law` switched in code.");
    let mut t = Table::new(&[
        "scenario",
        "thrust law",
        "max abs e0 (m)",
        "firings",
        "impulse (N s)",
        "thruster work (J)",
        "manipulator energy (J)",
        "d1 range (m)",
        "d2 range (m)",
        "within reach",
    ]);
    let mut figs = Vec::new();
    for name in [FIG05, FIG07] {
        let pair: Vec<&Run> = [set.get(name), set.get(&jobs::consistent_label(name))]
            .into_iter()
            .flatten()
            .collect();
        for r in &pair {
            let s = r.summary();
            let lo = s.distance_min.unwrap_or([f64::NAN; 2]);
            let hi = s.distance_max.unwrap_or([f64::NAN; 2]);
            t.row(&[
                format!("`{name}`"),
                law_name(&r.scenario).into(),
                body_error_text(r, s.max_abs_body_error),
                s.firings.to_string(),
                num(s.thruster_impulse),
                num(s.thruster_work),
                num(s.manipulator_energy),
                format!("[{}, {}]", num(lo[0]), num(hi[0])),
                format!("[{}, {}]", num(lo[1]), num(hi[1])),
                if s.within_reach { "yes" } else { "**no**" }.into(),
            ]);
        }
        if let [p, c] = pair[..] {
            let (a, b) = (p.summary(), c.summary());
            t.row(&[
                format!("`{name}`"),
                "cost of the typo (paper - consistent)".into(),
                if body_error_is_zero(p) && body_error_is_zero(c) {
                    "zero to rounding (both)".into()
                } else {
                    num(a.max_abs_body_error - b.max_abs_body_error)
                },
                format!("{:+}", a.firings as i64 - b.firings as i64),
                num(a.thruster_impulse - b.thruster_impulse),
                num(a.thruster_work - b.thruster_work),
                num(a.manipulator_energy - b.manipulator_energy),
                String::new(),
                String::new(),
                String::new(),
            ]);
            let reach = a.reach.unwrap_or(f64::NAN);
            figs.push(crate::figures::overlay(
                &pair,
                &format!("{name}: distances, both laws"),
                "distance (m)",
                |r| crate::series::signal(&r.rows.trajectory, |x| x.signals.distances[0]),
                &[(0.0, "0"), (reach, "reach")],
            ));
        }
    }
    d.table(t);
    if !figs.is_empty() {
        d.figure(
            "thrust_laws",
            "d1 under the printed and the consistent thrust law: (a) trapezoid, (b) sine.",
            figs,
        );
    }
}

/// Sliding of a run: (time, duty-cycle mean over the sliding spans).
fn sliding(run: &Run) -> Option<(f64, f64)> {
    let s = run.summary();
    if s.sliding_phases == 0 {
        return None;
    }
    let mut spans = Vec::new();
    let mut since = None;
    for e in &run.rows.events {
        match e.kind {
            EventRowKind::SlidingStart => since = Some(e.t),
            EventRowKind::SlidingEnd => spans.extend(since.take().map(|t0| (t0, e.t))),
            _ => {}
        }
    }
    spans.extend(since.map(|t0| (t0, s.t_end)));
    let force = run.scenario.thrusters.force.each();
    let rows = &run.rows.trajectory;
    let mut on = 0.0;
    for w in rows.windows(2) {
        let mid = 0.5 * (w[0].t + w[1].t);
        if spans.iter().any(|&(a, b)| mid > a && mid < b) {
            let u = |r: &oosim_scenario::run::TrajectoryRow| {
                if force[0] == force[1] {
                    (r.signals.thrust[0].abs() + r.signals.thrust[1].abs()) / force[0]
                } else {
                    r.signals.thrust[0].abs() / force[0] + r.signals.thrust[1].abs() / force[1]
                }
            };
            on += 0.5 * (u(&w[0]) + u(&w[1])) * (w[1].t - w[0].t);
        }
    }
    Some((
        s.sliding_time,
        if s.sliding_time > 0.0 {
            on / s.sliding_time
        } else {
            f64::NAN
        },
    ))
}

/// For a sampled run, the time of its last controller sample if the samples stop early.
pub fn samples_stop(run: &Run) -> Option<f64> {
    let ts = run.scenario.controller.sample_period();
    if ts <= 0.0 {
        return None;
    }
    let last = run
        .rows
        .events
        .iter()
        .rev()
        .find(|e| e.kind == EventRowKind::Sample)
        .map_or(0.0, |e| e.t);
    (last < run.summary().t_end - 2.0 * ts).then_some(last)
}

/// The valve study; `src` names the scenario directory.
pub fn valve_study(d: &mut Document, set: &RunSet<'_>, src: &str) {
    d.h2("The PD baseline's limit cycle against the valve model");
    let Some(base) = set.get(jobs::FIG03) else {
        d.para(format!(
            "Not run: `{src}` has no scenario named `{}`.",
            jobs::FIG03
        ));
        return;
    };
    d.para(format!(
        "Fig. 3's hold (580 kg, kp {} N/m, kd {} N s/m, fm {} N, ft {} N, set point 1 m from rest at 0) with one valve effect at a time on an ideal relay, {} s each. Simulated cycles from the return map on the firings; closed forms where they exist (continuous-time, lag-free): hysteresis alone gives an attracting symmetric cycle, a minimum on-time a neutral family (the member through the simulated turn-on is printed).",
        match &base.scenario.controller { ControllerConfig::PdOnOff(c) => num(c.kp), _ => "n/a".into() },
        match &base.scenario.controller { ControllerConfig::PdOnOff(c) => num(c.kd), _ => "n/a".into() },
        num(base.scenario.thrusters.force.get(0)),
        num(base.scenario.thrusters.trigger.get(0)),
        num(jobs::VALVE_DURATION)
    ));
    let mut t = Table::new(&[
        "valve",
        "firings",
        "impulse (N s)",
        "sliding",
        "period (s)",
        "amplitude (m)",
        "impulse per cycle (N s)",
        "firings per s",
        "closed form: period (s)",
        "closed form: amplitude (m)",
        "closed form: impulse per cycle (N s)",
        "note",
    ]);
    let mut shown = Vec::new();
    for (case, _) in jobs::valve_cases(&base.scenario) {
        let Some(run) = set.get(&case.label) else {
            continue;
        };
        let s = run.summary();
        let lc = cycle_of(run);
        let slide = sliding(run).map_or("none".into(), |(time, duty)| {
            format!("{} s at mean duty {}", num(time), num(duty))
        });
        let (p, a, i, f) = match &lc {
            Ok(c) => (
                num(c.period),
                num(c.amplitude),
                num(c.impulse_per_cycle),
                num(c.firing_frequency),
            ),
            Err(_) => ("none".into(), "n/a".into(), "n/a".into(), "n/a".into()),
        };
        let an = analytic_for(run, lc.as_ref().ok());
        let (ap, aa, ai) =
            an.as_ref()
                .map_or(("n/a".into(), "n/a".into(), "n/a".into()), |(c, how)| {
                    (
                        format!("{} ({how})", num(c.period)),
                        num(c.amplitude),
                        num(c.impulse_per_cycle),
                    )
                });
        let mut note = match &lc {
            Ok(c) => format!(
                "converged from {} s, {} periods",
                num(c.converged_since),
                c.periods_observed
            ),
            Err(e) => e.to_string(),
        };
        if case.kind == "min_on_time" {
            if let Ok(v) = PdValve::from_scenario(&run.scenario) {
                if let Ok(sym) = v.symmetric_cycle() {
                    note.push_str(&format!(
                        "; symmetric member: {} s, {} m",
                        num(sym.period),
                        num(sym.amplitude)
                    ));
                }
            }
        }
        if let Some(last) = samples_stop(run) {
            note.push_str(&format!("; **simulator anomaly**: the controller samples stop at {} s (thrust then frozen; final e0 {} m), reported to the integrator owners", num(last), num(s.final_body_error)));
        }
        t.row(&[
            case.valve.clone(),
            s.firings.to_string(),
            num(s.thruster_impulse),
            slide,
            p,
            a,
            i,
            f,
            ap,
            aa,
            ai,
            note,
        ]);
        if [
            "valve/ideal",
            "valve/hysteresis=10",
            "valve/min_on_time=0.1",
            "valve/lag=0.1",
            "valve/sample_period=0.01",
        ]
        .contains(&case.label.as_str())
        {
            shown.push(run);
        }
    }
    d.table(t);
    if !shown.is_empty() {
        let clip = |r: &Run| {
            crate::series::signal(&r.rows.trajectory, |x| x.signals.e0)
                .into_iter()
                .filter(|p| p.0 >= 20.0 && p.0 <= 300.0)
                .collect()
        };
        d.figure("valve", "Body error of Fig. 3's hold for five valve models, from 20 s (after the first overshoot) to 300 s.", vec![crate::figures::overlay(&shown, "body error against the valve model", "e0 (m)", clip, &[])]);
    }
}
