//! `oosim compare`: any scenarios side by side: one metrics table and overlaid plots (body
//! error, distances, thrust, cumulative energy), with each run's hold-phase limit cycle.

use oosim_scenario::Scenario;

use crate::claims::{rms_body_error, total_energy};
use crate::doc::{Document, Table};
use crate::figures::{overlay_keyed, overlay_panel, zero_band};
use crate::format::num;
use crate::paper::tables::{cycle_of, propellant};
use crate::plot::render;
use crate::rounding::{body_error_is_zero, body_error_text, body_error_why};
use crate::runs::{run_all, Run};
use crate::series::{signal, Energies};
use crate::ReportError;

/// The compare report and its runs.
pub struct CompareReport {
    /// The document.
    pub document: Document,
    /// The runs, in argument order.
    pub runs: Vec<Run>,
    /// Labels of runs that failed part-way.
    pub failed: Vec<String>,
}

/// Runs `scenarios` (labelled by name; repeated names get `#2`, `#3`) and compares them.
pub fn compare(
    scenarios: &[Scenario],
    done: &(dyn Fn(&str) + Sync),
) -> Result<CompareReport, ReportError> {
    let mut jobs: Vec<(String, Scenario)> = Vec::new();
    for s in scenarios {
        let same = jobs.iter().filter(|(_, j)| j.name == s.name).count();
        let label = if same == 0 {
            s.name.clone()
        } else {
            format!("{}#{}", s.name, same + 1)
        };
        jobs.push((label, s.clone()));
    }
    let runs = run_all(&jobs, done)
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
    let failed = runs
        .iter()
        .filter(|r| r.result.failure.is_some())
        .map(|r| r.label.clone())
        .collect();
    Ok(CompareReport {
        document: build(&runs),
        runs,
        failed,
    })
}

/// A run named in the caption: `` `label` (description) ``, or only `` `label` `` when the
/// description is empty.
pub fn labelled(label: &str, description: &str) -> String {
    if description.trim().is_empty() {
        format!("`{label}`")
    } else {
        format!("`{label}` ({})", description.trim())
    }
}

/// The document for finished runs.
pub fn build(runs: &[Run]) -> Document {
    let mut d = Document::new("oosim compare");
    d.para(format!(
        "{} scenarios side by side: {}. Integrals are the runs' exact quadratures; the energy plot integrates the 0.1 s rows by the trapezoidal rule. docs/reports.md explains each number.",
        runs.len(),
        runs.iter().map(|r| labelled(&r.label, &r.scenario.description)).collect::<Vec<_>>().join("; ")
    ));
    d.h2("Metrics");
    let mut header = vec!["quantity".to_string()];
    header.extend(runs.iter().map(|r| format!("`{}`", r.label)));
    let mut t = Table::new(&header);
    let mut row = |name: &str, f: &dyn Fn(&Run) -> String| {
        let mut cells = vec![name.to_string()];
        cells.extend(runs.iter().map(f));
        t.row(&cells);
    };
    row("status", &|r| {
        r.summary()
            .error
            .clone()
            .map_or(r.summary().status.into(), |e| format!("failed: {e}"))
    });
    row("plant / controller", &|r| {
        format!(
            "{} / {}",
            r.scenario.plant.kind(),
            r.scenario.controller.kind()
        )
    });
    row("duration (s)", &|r| num(r.summary().t_end));
    row("max abs body error (m)", &|r| {
        body_error_text(r, r.summary().max_abs_body_error)
    });
    row("RMS body error (m)", &|r| {
        body_error_text(r, rms_body_error(r).0)
    });
    row("final body error (m)", &|r| {
        body_error_text(r, r.summary().final_body_error)
    });
    row("thruster impulse (N s)", &|r| {
        num(r.summary().thruster_impulse)
    });
    row("propellant mass (kg)", &|r| {
        let (m, how) = propellant(r);
        format!("{} ({how})", num(m))
    });
    row("firings", &|r| r.summary().firings.to_string());
    row("sliding time (s)", &|r| num(r.summary().sliding_time));
    row("thruster work (J)", &|r| num(r.summary().thruster_work));
    row("manipulator energy, no recuperation (J)", &|r| {
        num(r.summary().manipulator_energy)
    });
    row("manipulator energy, recuperation (J)", &|r| {
        num(r.summary().manipulator_energy_recuperated)
    });
    row("total energy, no recuperation (J)", &|r| {
        num(total_energy(r, false))
    });
    row(
        "distances d1, d2 (m)",
        &|r| match (r.summary().distance_min, r.summary().distance_max) {
            (Some(lo), Some(hi)) => format!(
                "[{}, {}], [{}, {}]",
                num(lo[0]),
                num(hi[0]),
                num(lo[1]),
                num(hi[1])
            ),
            _ => "n/a".into(),
        },
    );
    row("within reach", &|r| match r.summary().reach {
        Some(_) if r.summary().within_reach => "yes".into(),
        Some(_) => format!("**no** ({} violations)", r.summary().reach_violations),
        None => "n/a".into(),
    });
    row("hold-phase limit cycle", &|r| match cycle_of(r) {
        Ok(c) => format!(
            "period {} s, amplitude {} m, {} N s per cycle, {} firings/s",
            num(c.period),
            num(c.amplitude),
            num(c.impulse_per_cycle),
            num(c.firing_frequency)
        ),
        Err(e) => format!("none: {e}"),
    });
    row("integrator steps / rhs evaluations", &|r| {
        format!("{} / {}", r.summary().steps, r.summary().rhs_evals)
    });
    d.table(t);
    let zero: Vec<String> = runs
        .iter()
        .filter(|r| body_error_is_zero(r))
        .map(|r| format!("`{}` ({})", r.label, body_error_why(r)))
        .collect();
    if !zero.is_empty() {
        d.para(format!(
            "\"Zero to rounding\": the body error is zero analytically and what remains is rounding (docs/reports.md gives the rule): {}.",
            zero.join("; ")
        ));
    }
    d.h2("Overlaid signals");
    // Each run keeps its colour (its argument position) in every panel, also where some
    // runs are left out (the distances of runs without manipulators).
    let refs: Vec<(usize, &Run)> = runs.iter().enumerate().collect();
    let mut body = overlay_panel(
        &refs,
        "(a) body error",
        "e0 (m)",
        |r| signal(&r.rows.trajectory, |x| x.signals.e0),
        &[],
    );
    let all: Vec<&Run> = runs.iter().collect();
    if let Some(band) = zero_band(&all) {
        body.title.push_str(": zero to rounding in every run");
        body = body.y_range(-band, band);
    }
    let mut panels = vec![render(&body)];
    let with_reach: Vec<(usize, &Run)> = refs
        .iter()
        .copied()
        .filter(|(_, r)| r.summary().reach.is_some())
        .collect();
    if let Some(reach) = with_reach.first().and_then(|(_, r)| r.summary().reach) {
        panels.push(overlay_keyed(
            &with_reach,
            "(b) distance d1",
            "d1 (m)",
            |r| signal(&r.rows.trajectory, |x| x.signals.distances[0]),
            &[(0.0, "0"), (reach, "reach")],
        ));
        panels.push(overlay_keyed(
            &with_reach,
            "(c) distance d2",
            "d2 (m)",
            |r| signal(&r.rows.trajectory, |x| x.signals.distances[1]),
            &[(0.0, "0"), (reach, "reach")],
        ));
    }
    panels.push(overlay_keyed(
        &refs,
        "net thrust u1 + u2",
        "force (N)",
        |r| {
            signal(&r.rows.trajectory, |x| {
                x.signals.thrust[0] + x.signals.thrust[1]
            })
        },
        &[],
    ));
    panels.push(overlay_keyed(
        &refs,
        "cumulative energy, no recuperation",
        "energy (J)",
        |r| Energies::of(&r.rows.trajectory).total(false),
        &[],
    ));
    d.figure("compare", "Overlaid: body error, robot-body distances (runs with manipulators), net thrust, cumulative energy (thruster work + manipulator energy without recuperation).", panels);
    d
}
