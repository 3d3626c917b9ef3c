//! The tables of the paper report.

use oosim_scenario::Scenario;

use super::jobs::{self, FIG05, FIG07, FIG11AC, FIG11BD};
use super::DEFAULT_ISP;
use crate::analytic::{AnalyticCycle, PdValve};
use crate::claims::{rms_body_error, total_energy, RunSet};
use crate::doc::{Document, Table};
use crate::format::{num, ratio};
use crate::limit_cycle::{analyze, LimitCycle, LimitCycleConfig, NoCycleReason};
use crate::rounding::{body_error_is_zero, body_error_text, body_error_why};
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
            body_error_text(r, s.max_abs_body_error),
            body_error_text(r, s.rms_body_error),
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

/// PD on-off against manipulators (Fig. 11's pair); `src` names the scenario directory.
pub fn comparison(d: &mut Document, set: &RunSet<'_>, src: &str) {
    d.h2("On-off PD against manipulators (the runs of Fig. 11)");
    let (Some(pd), Some(m)) = (set.get(FIG11AC), set.get(FIG11BD)) else {
        d.para(format!(
            "Not run: `{src}` lacks `{FIG11AC}` or `{FIG11BD}`."
        ));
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
    // Body errors: where one is zero to rounding, no ratio to its noise.
    let error_row = |t: &mut Table, q: &str, x: f64, y: f64| {
        let cells = [body_error_text(pd, x), body_error_text(m, y)];
        let r = match (body_error_is_zero(pd), body_error_is_zero(m)) {
            (false, true) => "unbounded (zero to rounding)".to_string(),
            (true, _) => "n/a".to_string(),
            (false, false) => num(ratio(x, y)),
        };
        t.row(&[q.to_string(), cells[0].clone(), cells[1].clone(), r]);
    };
    error_row(
        &mut t,
        "max abs body error (m)",
        a.max_abs_body_error,
        b.max_abs_body_error,
    );
    let (ra, _) = rms_body_error(pd);
    let (rb, rows) = rms_body_error(m);
    error_row(
        &mut t,
        if rows && !body_error_is_zero(m) {
            "RMS body error (m; manipulators from the rows, the quadrature prints 0)"
        } else {
            "RMS body error (m)"
        },
        ra,
        rb,
    );
    error_row(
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
    if body_error_is_zero(m) {
        d.para(format!(
            "\"Zero to rounding\": with exact mass estimates the backstepping law gives the body `e0'' = -K0 S0`, so starting on the reference it keeps `e0 = 0`; the run's {} is rounding (docs/reports.md gives the rule).",
            body_error_why(m)
        ));
    }
    d.para(format!(
        "The 100 s runs end 40 s after the last corner of the reference: too short for on-off PD's cycle, whose drift velocity after the deceleration is small. The extended holds (same scenarios, duration {} s) show it. The closed form predicts the PD's cycle from the drift velocity alone (docs/reports.md).",
        num(jobs::LONG_HOLD)
    ));
}

/// Every run with its status and integrator figures; `src` names the scenario directory.
pub fn all_runs(d: &mut Document, runs: &[Run], scenarios: &[Scenario], src: &str) {
    d.h2("All runs");
    let known = [jobs::FIG03, FIG05, FIG07, jobs::FIG09, FIG11AC, FIG11BD];
    let others: Vec<&Scenario> = scenarios
        .iter()
        .filter(|s| !known.contains(&s.name.as_str()))
        .collect();
    if !others.is_empty() {
        d.para(format!(
            "Scenarios under `{src}` that no figure uses: {}.",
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
            body_error_text(r, s.max_abs_body_error),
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
