//! The tables of the paper report.

use oosim_scenario::config::{ControllerConfig, ThrustLaw};
use oosim_scenario::run::EventRowKind;
use oosim_scenario::Scenario;

use super::jobs::{self, FIG05, FIG07, FIG11AC, FIG11BD};
use super::DEFAULT_ISP;
use crate::analytic::{AnalyticCycle, PdValve};
use crate::claims::{rms_body_error, total_energy, RunSet};
use crate::doc::{Document, Table};
use crate::format::{num, ratio};
use crate::limit_cycle::{analyze, LimitCycle, LimitCycleConfig, NoCycleReason};
use crate::runs::Run;

/// The limit cycle of a run's hold phase.
pub fn cycle_of(run: &Run) -> Result<LimitCycle, NoCycleReason> {
    analyze(
        &run.rows.events,
        &run.rows.trajectory,
        run.summary().t_end,
        &LimitCycleConfig::default(),
    )
}

/// The closed form beside a simulated cycle: the family member through the simulated turn-on
/// (minimum impulse), or the attracting symmetric cycle (hysteresis).
pub fn analytic_for(run: &Run, lc: Option<&LimitCycle>) -> Option<(AnalyticCycle, &'static str)> {
    let v = PdValve::from_scenario(&run.scenario).ok()?;
    if v.min_on_time > 0.0 && v.min_on_time_dominates() {
        let c = lc?;
        v.min_impulse_cycle_through(c.pattern[0], c.state_at_on[1])
            .ok()
            .map(|a| (a, "member through the simulated turn-on"))
    } else {
        v.symmetric_cycle()
            .ok()
            .map(|a| (a, "symmetric, attracting"))
    }
}

/// Propellant mass (kg) and how it was obtained.
pub fn propellant(run: &Run) -> (f64, String) {
    let s = run.summary();
    match (s.propellant_mass, run.scenario.thrusters.isp) {
        (Some(m), Some(isp)) => (m, format!("Isp {} s", num(isp))),
        _ => (
            s.thruster_impulse / (DEFAULT_ISP * oosim_scenario::G0),
            format!("Isp {DEFAULT_ISP} s assumed: cold gas, the scenario sets no thrusters.isp"),
        ),
    }
}

/// Fig. 3's cycle against the closed form.
pub fn cycle_vs_analytic(d: &mut Document, run: &Run, lc: Option<&LimitCycle>) {
    let Some(c) = lc else {
        d.para(format!(
            "No limit cycle converged: {}.",
            cycle_of(run).err().map_or(String::new(), |e| e.to_string())
        ));
        return;
    };
    let valve = PdValve::from_scenario(&run.scenario).ok();
    let member = analytic_for(run, Some(c));
    let sym = valve.and_then(|v| v.symmetric_cycle().ok());
    let mut t = Table::new(&[
        "",
        "simulated",
        "closed form (member through the simulated turn-on)",
        "closed form (symmetric member)",
    ]);
    let cell = |a: Option<&AnalyticCycle>, f: &dyn Fn(&AnalyticCycle) -> f64| {
        a.map_or("n/a".into(), |a| num(f(a)))
    };
    let m = member.as_ref().map(|x| &x.0);
    let sy = sym.as_ref();
    t.row(&[
        "period (s)".into(),
        num(c.period),
        cell(m, &|a| a.period),
        cell(sy, &|a| a.period),
    ]);
    t.row(&[
        "amplitude, half peak-to-peak e0 (m)".into(),
        num(c.amplitude),
        cell(m, &|a| a.amplitude),
        cell(sy, &|a| a.amplitude),
    ]);
    t.row(&[
        "e0 range (m)".into(),
        format!("[{}, {}]", num(c.e0_range[0]), num(c.e0_range[1])),
        m.map_or("n/a".into(), |a| {
            format!("[{}, {}]", num(a.e0_range[0]), num(a.e0_range[1]))
        }),
        sy.map_or("n/a".into(), |a| {
            format!("[{}, {}]", num(a.e0_range[0]), num(a.e0_range[1]))
        }),
    ]);
    t.row(&[
        "impulse per cycle (N s)".into(),
        num(c.impulse_per_cycle),
        cell(m, &|a| a.impulse_per_cycle),
        cell(sy, &|a| a.impulse_per_cycle),
    ]);
    t.row(&[
        "firings per second (1/s)".into(),
        num(c.firing_frequency),
        cell(m, &|a| a.firing_frequency),
        cell(sy, &|a| a.firing_frequency),
    ]);
    t.row(&[
        "drift velocities (m/s)".into(),
        "".into(),
        m.map_or("n/a".into(), |a| {
            format!(
                "{} / {}",
                num(a.drift_velocities[0]),
                num(a.drift_velocities[1])
            )
        }),
        sy.map_or("n/a".into(), |a| {
            format!(
                "{} / {}",
                num(a.drift_velocities[0]),
                num(a.drift_velocities[1])
            )
        }),
    ]);
    d.table(t);
    d.para(format!(
        "The cycle converged from t = {} s on ({} periods repeat within 1e-3; period spread {}). With a minimum on-time every pulse is exactly one minimum impulse bit, so the return map on the drift velocity is the identity: each drift velocity in (-dv, 0) is its own periodic orbit and the transient picks one. The simulated one is not the symmetric member (drift at -+dv/2, the shortest period) but the member through its own turn-on state, which the closed form reproduces (docs/reports.md derives it).",
        num(c.converged_since),
        c.periods_observed,
        num(c.period_spread)
    ));
}

/// The noise sensitivity of Figs. 9-10.
pub fn noise_table(d: &mut Document, runs: &[&Run]) {
    let mut t = Table::new(&[
        "noise variance (m^2/s^2)",
        "max abs e0 (m)",
        "RMS e0 (m)",
        "d1 range (m)",
        "d2 range (m)",
        "within reach",
        "firings",
        "impulse (N s)",
        "manipulator energy (J)",
    ]);
    for r in runs {
        let s = r.summary();
        let lo = s.distance_min.unwrap_or([f64::NAN; 2]);
        let hi = s.distance_max.unwrap_or([f64::NAN; 2]);
        t.row(&[
            num(r.scenario.sensor.velocity_noise_variance),
            num(s.max_abs_body_error),
            num(s.rms_body_error),
            format!("[{}, {}]", num(lo[0]), num(hi[0])),
            format!("[{}, {}]", num(lo[1]), num(hi[1])),
            if s.within_reach {
                "yes".into()
            } else {
                format!("**no** ({} violations)", s.reach_violations)
            },
            s.firings.to_string(),
            num(s.thruster_impulse),
            num(s.manipulator_energy),
        ]);
    }
    d.table(t);
}

fn cycle_cells(run: Option<&Run>) -> [String; 3] {
    let Some(run) = run else {
        return ["not run".into(), "".into(), "".into()];
    };
    match cycle_of(run) {
        Ok(c) => [
            format!(
                "{} s ({} firings per cycle, {} periods seen)",
                num(c.period),
                c.pattern.len(),
                c.periods_observed
            ),
            format!("{} m", num(c.amplitude)),
            format!("{} N s", num(c.impulse_per_cycle)),
        ],
        Err(e) => [format!("none: {e}"), "n/a".into(), "n/a".into()],
    }
}

/// PD on-off against manipulators (Fig. 11's pair).
pub fn comparison(d: &mut Document, set: &RunSet<'_>) {
    d.h2("On-off PD against manipulators (the runs of Fig. 11)");
    let (Some(pd), Some(m)) = (set.get(FIG11AC), set.get(FIG11BD)) else {
        d.para("Not run: the Fig. 11 scenarios are missing.");
        return;
    };
    let (a, b) = (pd.summary(), m.summary());
    let mut t = Table::new(&[
        "quantity",
        &format!("on-off PD (`{FIG11AC}`)"),
        &format!("manipulators (`{FIG11BD}`)"),
        "ratio PD / manipulators",
    ]);
    let row = |t: &mut Table, q: &str, x: f64, y: f64| {
        t.row(&[q.to_string(), num(x), num(y), num(ratio(x, y))])
    };
    row(
        &mut t,
        "max abs body error (m)",
        a.max_abs_body_error,
        b.max_abs_body_error,
    );
    let (ra, _) = rms_body_error(pd);
    let (rb, rows) = rms_body_error(m);
    row(
        &mut t,
        if rows {
            "RMS body error (m; manipulators from the rows, the quadrature prints 0)"
        } else {
            "RMS body error (m)"
        },
        ra,
        rb,
    );
    row(
        &mut t,
        "final body error (m)",
        a.final_body_error,
        b.final_body_error,
    );
    row(
        &mut t,
        "thruster impulse (N s)",
        a.thruster_impulse,
        b.thruster_impulse,
    );
    let (pa, how_a) = propellant(pd);
    let (pb, how_b) = propellant(m);
    row(&mut t, &format!("propellant mass (kg), {how_a}"), pa, pb);
    t.row(&[
        "firings".to_string(),
        a.firings.to_string(),
        b.firings.to_string(),
        num(ratio(a.firings as f64, b.firings as f64)),
    ]);
    row(
        &mut t,
        "thruster work (J)",
        a.thruster_work,
        b.thruster_work,
    );
    row(
        &mut t,
        "manipulator energy, no recuperation (J)",
        a.manipulator_energy,
        b.manipulator_energy,
    );
    row(
        &mut t,
        "manipulator energy, recuperation (J)",
        a.manipulator_energy_recuperated,
        b.manipulator_energy_recuperated,
    );
    row(
        &mut t,
        "total energy, no recuperation (J)",
        total_energy(pd, false),
        total_energy(m, false),
    );
    row(
        &mut t,
        "total energy, recuperation (J)",
        total_energy(pd, true),
        total_energy(m, true),
    );
    let _ = how_b;
    let ca = cycle_cells(Some(pd));
    let cb = cycle_cells(Some(m));
    let la = cycle_cells(set.get(&jobs::hold_label(FIG11AC)));
    let lb = cycle_cells(set.get(&jobs::hold_label(FIG11BD)));
    let names = [
        "hold-phase limit-cycle period",
        "hold-phase limit-cycle amplitude",
        "hold-phase impulse per cycle",
    ];
    for k in 0..3 {
        t.row(&[
            format!("{} (the {} s run)", names[k], num(a.t_end)),
            ca[k].clone(),
            cb[k].clone(),
            String::new(),
        ]);
    }
    for k in 0..3 {
        t.row(&[
            format!("{} (hold extended to {} s)", names[k], num(jobs::LONG_HOLD)),
            la[k].clone(),
            lb[k].clone(),
            String::new(),
        ]);
    }
    d.table(t);
    d.para(format!(
        "The 100 s runs end 40 s after the last corner of the reference: too short for on-off PD's cycle, whose drift velocity after the deceleration is small. The extended holds (same scenarios, duration {} s) show it. The closed form predicts the PD's cycle from the drift velocity alone (docs/reports.md).",
        num(jobs::LONG_HOLD)
    ));
}

fn law_name(s: &Scenario) -> &'static str {
    match &s.controller {
        ControllerConfig::Backstepping(c) => match c.thrust_law {
            ThrustLaw::Paper => "paper",
            ThrustLaw::Consistent => "consistent",
        },
        ControllerConfig::PdOnOff(_) => "n/a",
    }
}

/// The printed thrust law against the consistent one.
pub fn thrust_laws(d: &mut Document, set: &RunSet<'_>) {
    d.h2("Thrust laws: as printed (\"paper\") and consistent");
    d.para("Eq. 8 as printed misses `m1 ad` in c1 and `m2 ad` in c2 (shared/MODEL.md); the consistent law restores them. Same scenarios, only `controller.thrust_law` switched in code.");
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
                num(s.max_abs_body_error),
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
                num(a.max_abs_body_error - b.max_abs_body_error),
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
    let force = run.scenario.thrusters.force;
    let rows = &run.rows.trajectory;
    let mut on = 0.0;
    for w in rows.windows(2) {
        let mid = 0.5 * (w[0].t + w[1].t);
        if spans.iter().any(|&(a, b)| mid > a && mid < b) {
            let u = |r: &oosim_scenario::run::TrajectoryRow| {
                (r.signals.thrust[0].abs() + r.signals.thrust[1].abs()) / force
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

/// The valve study.
pub fn valve_study(d: &mut Document, set: &RunSet<'_>) {
    d.h2("The PD baseline's limit cycle against the valve model");
    let Some(base) = set.get(jobs::FIG03) else {
        d.para("Not run: `fig03_pd_limit_cycle` is missing.");
        return;
    };
    d.para(format!(
        "Fig. 3's hold (580 kg, kp {} N/m, kd {} N s/m, fm {} N, ft {} N, set point 1 m from rest at 0) with one valve effect at a time on an ideal relay, {} s each. Simulated cycles from the return map on the firings; closed forms where they exist (continuous-time, lag-free): hysteresis alone gives an attracting symmetric cycle, a minimum on-time a neutral family (the member through the simulated turn-on is printed).",
        match &base.scenario.controller { ControllerConfig::PdOnOff(c) => num(c.kp), _ => "n/a".into() },
        match &base.scenario.controller { ControllerConfig::PdOnOff(c) => num(c.kd), _ => "n/a".into() },
        num(base.scenario.thrusters.force),
        num(base.scenario.thrusters.trigger),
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

/// Every run with its status and integrator figures.
pub fn all_runs(d: &mut Document, runs: &[Run], scenarios: &[Scenario]) {
    d.h2("All runs");
    let known = [jobs::FIG03, FIG05, FIG07, jobs::FIG09, FIG11AC, FIG11BD];
    let others: Vec<&Scenario> = scenarios
        .iter()
        .filter(|s| !known.contains(&s.name.as_str()))
        .collect();
    if !others.is_empty() {
        d.para(format!(
            "Scenarios under `scenarios/paper/` that no figure uses: {}.",
            others
                .iter()
                .map(|s| format!("`{}`", s.name))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let mut t = Table::new(&[
        "run",
        "status",
        "t end (s)",
        "max abs e0 (m)",
        "impulse (N s)",
        "firings",
        "steps",
        "rhs evaluations",
        "events",
        "solver time (ms)",
    ]);
    for r in runs {
        let s = r.summary();
        t.row(&[
            format!("`{}`", r.label),
            s.error
                .clone()
                .map_or(s.status.to_string(), |e| format!("{}: {e}", s.status)),
            num(s.t_end),
            num(s.max_abs_body_error),
            num(s.thruster_impulse),
            s.firings.to_string(),
            s.steps.to_string(),
            s.rhs_evals.to_string(),
            s.events.to_string(),
            num(s.solver_seconds * 1e3),
        ]);
    }
    d.table(t);
}
