//! The figure sections of the paper report.

use super::jobs::{self, FIG03, FIG09, FIG11AC, FIG11BD};
use crate::claims::RunSet;
use crate::doc::Document;
use crate::figures;
use crate::format::num;
use crate::limit_cycle::{analyze, LimitCycleConfig};
use crate::rounding::{body_error_is_zero, body_error_why};
use crate::runs::Run;
use crate::series::signal;

fn missing(d: &mut Document, src: &str, name: &str) {
    d.para(format!("Not run: `{src}` has no scenario named `{name}`."));
}

/// `` `name`: description. ``, or `` `name`. `` for an empty description.
fn described(name: &str, description: &str) -> String {
    if description.trim().is_empty() {
        format!("`{name}`.")
    } else {
        format!("`{name}`: {}.", description.trim())
    }
}

fn failure_note(d: &mut Document, run: &Run) {
    if let Some(f) = &run.result.failure {
        d.para(format!(
            "**The run failed at t = {} s**: {f}. The plots show the partial run.",
            num(run.summary().t_end)
        ));
    }
}

/// Fig. 3: on-off PD response and its limit cycle.
pub fn fig03(d: &mut Document, set: &RunSet<'_>, src: &str) {
    d.h2("Fig. 3: on-off PD response and its limit cycle");
    let Some(run) = set.get(FIG03) else {
        return missing(d, src, FIG03);
    };
    failure_note(d, run);
    d.para(described(FIG03, &run.scenario.description));
    let lc = analyze(
        &run.rows.events,
        &run.rows.trajectory,
        run.summary().t_end,
        &LimitCycleConfig::default(),
    );
    let from = lc
        .as_ref()
        .map_or(run.summary().t_end / 3.0, |c| c.converged_since);
    d.figure(
        "fig03",
        "Fig. 3 reproduced: (a) position and set point, (b) thruster forces, (c) the hold's phase portrait from the first converged firing on: drifts at constant velocity joined by 0.1 s pulses.",
        vec![
            figures::positions(run, "(a) position"),
            figures::thruster_forces(run, "(b) thruster forces"),
            figures::phase_portrait(run, from, "(c) limit cycle, phase portrait"),
        ],
    );
    super::tables::cycle_vs_analytic(d, run, lc.as_ref().ok());
}

/// Figs. 5-6 or 7-8: response and forces of a backstepping run.
pub fn backstepping(
    d: &mut Document,
    set: &RunSet<'_>,
    src: &str,
    name: &str,
    title: &str,
    resp: &str,
    forces: &str,
) {
    d.h2(title);
    let Some(run) = set.get(name) else {
        return missing(d, src, name);
    };
    failure_note(d, run);
    d.para(described(name, &run.scenario.description));
    response_and_forces(d, run, resp, forces);
}

fn response_and_forces(d: &mut Document, run: &Run, resp: &str, forces: &str) {
    let s = run.summary();
    d.figure(
        resp,
        format!(
            "{}: (a) positions of the body and both robots, (b) body tracking error, (c) robot-body distances against the reach limits 0 and {} m.",
            fig_name(resp),
            num(s.reach.unwrap_or(f64::NAN))
        ),
        vec![
            figures::positions(run, "(a) positions"),
            figures::body_error(run, "(b) body tracking error"),
            figures::distances(run, "(c) robot-body distances"),
        ],
    );
    d.figure(
        forces,
        format!(
            "{}: (a) manipulator forces, (b) thruster forces ({} firings, impulse {} N s).",
            fig_name(forces),
            s.firings,
            num(s.thruster_impulse)
        ),
        vec![
            figures::manipulator_forces(run, "(a) manipulator forces"),
            figures::thruster_forces(run, "(b) thruster forces"),
        ],
    );
}

fn fig_name(id: &str) -> String {
    format!(
        "Fig. {}",
        id.trim_start_matches("fig").trim_start_matches('0')
    )
}

/// Figs. 9-10 and the noise sensitivity.
pub fn robust(d: &mut Document, set: &RunSet<'_>, src: &str) {
    d.h2("Figs. 9-10: the robustness case");
    let Some(run) = set.get(FIG09) else {
        return missing(d, src, FIG09);
    };
    failure_note(d, run);
    d.para(described(FIG09, &run.scenario.description));
    response_and_forces(d, run, "fig09", "fig10");
    let s = run.summary();
    if !s.within_reach {
        let lo = s.distance_min.unwrap_or([f64::NAN; 2]);
        let hi = s.distance_max.unwrap_or([f64::NAN; 2]);
        d.para(format!(
            "**Finding**: with the paper's velocity-noise variance of {} m^2/s^2 drawn at each 100 Hz controller sample, the robots leave the manipulators' reach: d1 in [{}, {}] m and d2 in [{}, {}] m against (0, {}) m, {} violation(s). The thrusters chatter at the sample rate ({} firings, {} N s against {} N s without the inaccuracies). The paper's Figs. 9-10 show the distances in reach; the paper gives no sample rate and no units for the variance, and a smaller effective noise reproduces its figure (below).",
            num(run.scenario.sensor.velocity_noise_variance),
            num(lo[0]), num(hi[0]), num(lo[1]), num(hi[1]),
            num(s.reach.unwrap_or(f64::NAN)),
            s.reach_violations,
            s.firings,
            num(s.thruster_impulse),
            set.get(jobs::FIG05).map_or("n/a".into(), |r| num(r.summary().thruster_impulse)),
        ));
    }
    let mut variants: Vec<&Run> = vec![run];
    variants.extend(
        jobs::NOISE_VARIANCES
            .iter()
            .filter_map(|&v| set.get(&jobs::noise_label(v))),
    );
    if variants.len() > 1 {
        let reach = s.reach.unwrap_or(f64::NAN);
        let d1 = figures::overlay(
            &variants,
            "(a) d1 against noise variance",
            "d1 (m)",
            |r| signal(&r.rows.trajectory, |x| x.signals.distances[0]),
            &[(0.0, "0"), (reach, "reach")],
        );
        let d2 = figures::overlay(
            &variants,
            "(b) d2 against noise variance",
            "d2 (m)",
            |r| signal(&r.rows.trajectory, |x| x.signals.distances[1]),
            &[(0.0, "0"), (reach, "reach")],
        );
        let e0 = figures::overlay(
            &variants,
            "(c) body error against noise variance",
            "e0 (m)",
            |r| signal(&r.rows.trajectory, |x| x.signals.e0),
            &[],
        );
        d.figure(
            "fig09_noise",
            "Sensitivity of the robustness case to the velocity-noise variance (all other inaccuracies kept): (a) d1, (b) d2, (c) body error.",
            vec![d1, d2, e0],
        );
        super::tables::noise_table(d, &variants);
    }
}

/// Fig. 11 a-d.
pub fn fig11(d: &mut Document, set: &RunSet<'_>, src: &str) {
    d.h2("Fig. 11: without (a, c) and with (b, d) manipulators");
    let (Some(pd), Some(m)) = (set.get(FIG11AC), set.get(FIG11BD)) else {
        return missing(d, src, &format!("{FIG11AC}` or `{FIG11BD}"));
    };
    failure_note(d, pd);
    failure_note(d, m);
    d.para(format!(
        "{} {} Energy: thruster work `integral |u v| dt` (the paper's chemical energy) and manipulator energy `integral P dt` with `P = u10 (v1 - v0) + u02 (v2 - v0)`, without recuperation (only `P > 0` counts, braking is dissipated) and with it (negative power is recovered).",
        described(FIG11AC, &pd.scenario.description),
        described(FIG11BD, &m.scenario.description)
    ));
    let scales = if body_error_is_zero(m) {
        format!(
            "(b) is zero to rounding ({}): its axis is the band the rule allows, not the noise.",
            body_error_why(m)
        )
    } else {
        "Note the scales of (a) and (b).".to_owned()
    };
    d.figure(
        "fig11",
        format!("Fig. 11 reproduced: body error (a) without and (b) with manipulators; consumed energy (c) without and (d) with manipulators, with and without recuperation. {scales}"),
        vec![
            figures::body_error(pd, "(a) body error, on-off PD"),
            figures::body_error(m, "(b) body error, manipulators"),
            figures::energy(pd, "(c) energy, on-off PD"),
            figures::energy(m, "(d) energy, manipulators"),
        ],
    );
}
