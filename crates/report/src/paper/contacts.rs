//! What the reach claim means physically: the paper's sine from rest and the robustness case
//! with the stroke ends as physical stops (impacts, locks; docs/contacts.md)
//! beside the paper's flag-only reach.

use oosim_scenario::Scenario;

use super::jobs::{FIG07, FIG09};
use crate::claims::RunSet;
use crate::doc::{Document, Table};
use crate::format::num;

/// Label of a contact variant: the scenario `name`, from rest if `from_rest`, with `stops`.
pub fn label(name: &str, from_rest: bool, stops: bool) -> String {
    format!(
        "{name}{}/{}",
        if from_rest { "/from_rest" } else { "" },
        if stops { "stops" } else { "flag_only" }
    )
}

/// The variants: Figs. 7-8's sine started from rest, flag-only and with stops, and Figs. 9-10
/// with stops (the file itself is the flag-only run).
pub fn jobs(scenarios: &[Scenario]) -> Vec<(String, Scenario)> {
    let mut out = Vec::new();
    if let Some(s) = scenarios.iter().find(|s| s.name == FIG07) {
        for stops in [false, true] {
            let mut v = s.clone();
            v.initial.v0 = Some(0.0);
            v.initial.v1 = Some(0.0);
            v.initial.v2 = Some(0.0);
            v.manipulators.stops = stops;
            out.push((label(FIG07, true, stops), v));
        }
    }
    if let Some(s) = scenarios.iter().find(|s| s.name == FIG09) {
        let mut v = s.clone();
        v.manipulators.stops = true;
        out.push((label(FIG09, false, true), v));
    }
    out
}

fn pair(v: Option<[f64; 2]>) -> String {
    v.map_or("n/a".into(), |[a, b]| format!("{}, {}", num(a), num(b)))
}

/// The section: one row per run, flag-only beside stops.
pub fn section(d: &mut Document, set: &RunSet<'_>) {
    let rows = [
        (label(FIG07, true, false), "sine from rest, flag-only"),
        (label(FIG07, true, true), "sine from rest, stops"),
        (FIG09.to_owned(), "robustness case, flag-only"),
        (label(FIG09, false, true), "robustness case, stops"),
    ];
    if rows.iter().all(|(l, _)| set.get(l).is_none()) {
        return;
    }
    d.h2("The reach as a physical limit");
    d.para("The paper treats the manipulators' reach as a condition to check: a robot that leaves it only raises a flag, and the run goes on with a state that cannot exist (a robot through the body). With `[manipulators] stops = true` (grasp, restitution 0) the stroke ends are stops: a robot that reaches the body hits it (a plastic impact, momentum conserved) and locks to it until the constraint force would pull; a robot at full extension is held by its grasp the same way. The runs below are the paper's sine started from rest (`initial` velocities 0 instead of the reference's 0.35 m/s) and the robustness case of Figs. 9-10, each both ways.");
    let mut t = Table::new(&[
        "run",
        "d min (m)",
        "d max (m)",
        "reach violations",
        "impacts",
        "largest impulse (N s)",
        "dissipated (J)",
        "time locked (s)",
        "max abs e0 (m)",
        "thruster impulse (N s)",
    ]);
    for (l, what) in &rows {
        let Some(run) = set.get(l) else { continue };
        let s = run.summary();
        let c = s.contacts.as_ref();
        t.row(&[
            format!("{what} (`{l}`)"),
            pair(s.distance_min),
            pair(s.distance_max),
            s.reach_violations.to_string(),
            c.map_or("n/a".into(), |c| {
                format!("{}, {}", c.impacts[0], c.impacts[1])
            }),
            c.map_or("n/a".into(), |c| num(c.largest_impact_impulse)),
            c.map_or("n/a".into(), |c| num(c.impact_energy_dissipated)),
            c.map_or("n/a".into(), |c| pair(Some(c.time_locked))),
            num(s.max_abs_body_error),
            num(s.thruster_impulse),
        ]);
    }
    d.table(t);
    d.para("Pairs are `[arm1, arm2]` (`d1, d2`). With stops the distances stay in `[0, reach]` by construction; what the flag-only run reports as a violation is, physically, a collision of a robot with the body and a stretch of time with both moving as one, and the body error and propellant change with it.");
}
