//! The panels the reports draw from runs.

use crate::plot::{render, Panel, Series};
use crate::rounding::{body_error_is_zero, body_error_scale, ZERO_TO_ROUNDING};
use crate::runs::Run;
use crate::series::{signal, Energies};

const T: &str = "t (s)";

/// Body position and reference (rigid body: `x`; free-flyers: `x0, x1, x2`).
pub fn positions(run: &Run, title: &str) -> String {
    let rows = &run.rows.trajectory;
    let mut p = Panel::new(title, T, "position (m)");
    p = p.with(Series::dashed("x_des", signal(rows, |r| r.signals.x_des)));
    if rows.first().is_some_and(|r| r.state.len() == 6) {
        for (k, name) in [(0, "x0 body"), (2, "x1 left robot"), (4, "x2 right robot")] {
            p = p.with(Series::line(name, signal(rows, |r| r.state[k])));
        }
    } else {
        p = p.with(Series::line("x", signal(rows, |r| r.state[0])));
    }
    render(&p)
}

/// Body tracking error `e0 = x0 - xd`. An error that is zero to rounding
/// ([`crate::rounding`]) is drawn against the band `+-ZERO_TO_ROUNDING * scale` the rule
/// allows, and the title says so, instead of magnifying its noise.
pub fn body_error(run: &Run, title: &str) -> String {
    let mut p = Panel::new(title, T, "e0 = x0 - xd (m)").with(Series::line(
        "e0",
        signal(&run.rows.trajectory, |r| r.signals.e0),
    ));
    if let Some(band) = zero_band(&[run]) {
        p.title = format!("{title}: zero to rounding");
        p = p.y_range(-band, band);
    }
    render(&p)
}

/// The half-width (m) of the band `ZERO_TO_ROUNDING * scale` if every run's body error is
/// zero to rounding, with the largest scale among them; `None` otherwise.
pub fn zero_band(runs: &[&Run]) -> Option<f64> {
    if runs.is_empty() || !runs.iter().all(|r| body_error_is_zero(r)) {
        return None;
    }
    let scale = runs.iter().map(|r| body_error_scale(r)).fold(0.0, f64::max);
    Some(ZERO_TO_ROUNDING * scale)
}

/// Robot-body distances against the reach limits 0 and `xm`.
pub fn distances(run: &Run, title: &str) -> String {
    let rows = &run.rows.trajectory;
    let reach = run.summary().reach.unwrap_or(f64::NAN);
    let p = Panel::new(title, T, "distance (m)")
        .with(Series::line(
            "d1 = x0 - x1",
            signal(rows, |r| r.signals.distances[0]),
        ))
        .with(Series::line(
            "d2 = x2 - x0",
            signal(rows, |r| r.signals.distances[1]),
        ))
        .hline(0.0, "0")
        .hline(reach, "reach xm");
    render(&p)
}

/// Manipulator forces `u10, u02`.
pub fn manipulator_forces(run: &Run, title: &str) -> String {
    let rows = &run.rows.trajectory;
    let p = Panel::new(title, T, "force (N)")
        .with(Series::line(
            "u10",
            signal(rows, |r| r.signals.manipulators[0]),
        ))
        .with(Series::line(
            "u02",
            signal(rows, |r| r.signals.manipulators[1]),
        ));
    render(&p)
}

/// Thruster forces `u1, u2` as step signals.
pub fn thruster_forces(run: &Run, title: &str) -> String {
    let rows = &run.rows.trajectory;
    let p = Panel::new(title, T, "force (N)")
        .with(Series::step("u1", signal(rows, |r| r.signals.thrust[0])))
        .with(Series::step("u2", signal(rows, |r| r.signals.thrust[1])));
    render(&p)
}

/// Phase portrait `(e0, v)` of the rows after `from`.
pub fn phase_portrait(run: &Run, from: f64, title: &str) -> String {
    let pts = run
        .rows
        .trajectory
        .iter()
        .filter(|r| r.t >= from)
        .map(|r| (r.signals.e0, r.state[1]))
        .collect();
    let p = Panel::new(title, "e0 = x - xd (m)", "v (m/s)").with(Series::line("(e0, v)", pts));
    render(&p)
}

/// Cumulative energies (Fig. 11 c, d): thruster work, and for a run with manipulators their
/// energy without and with recuperation and the totals.
pub fn energy(run: &Run, title: &str) -> String {
    let e = Energies::of(&run.rows.trajectory);
    let mut p = Panel::new(title, T, "energy (J)")
        .with(Series::line("thruster work", e.thruster_work.clone()));
    if run.summary().reach.is_some() {
        p = p
            .with(Series::line(
                "manipulators, no recuperation",
                e.manipulator.clone(),
            ))
            .with(Series::line(
                "manipulators, recuperation",
                e.manipulator_recuperated.clone(),
            ))
            .with(Series::line("total, no recuperation", e.total(false)))
            .with(Series::line("total, recuperation", e.total(true)));
    }
    render(&p)
}

/// One signal of several runs overlaid, each in the colour of its position in `runs`.
pub fn overlay(
    runs: &[&Run],
    title: &str,
    y_label: &str,
    f: impl Fn(&Run) -> Vec<(f64, f64)>,
    hlines: &[(f64, &str)],
) -> String {
    let keyed: Vec<(usize, &Run)> = runs.iter().copied().enumerate().collect();
    overlay_keyed(&keyed, title, y_label, f, hlines)
}

/// One signal of several runs overlaid, run `(k, r)` in palette colour `k`: a report that
/// leaves some runs out of a panel keeps every other run's colour.
pub fn overlay_keyed(
    runs: &[(usize, &Run)],
    title: &str,
    y_label: &str,
    f: impl Fn(&Run) -> Vec<(f64, f64)>,
    hlines: &[(f64, &str)],
) -> String {
    render(&overlay_panel(runs, title, y_label, f, hlines))
}

/// The panel of [`overlay_keyed`], for a caller that adjusts it before rendering.
pub fn overlay_panel(
    runs: &[(usize, &Run)],
    title: &str,
    y_label: &str,
    f: impl Fn(&Run) -> Vec<(f64, f64)>,
    hlines: &[(f64, &str)],
) -> Panel {
    let mut p = Panel::new(title, T, y_label);
    for &(k, r) in runs {
        p = p.with(Series::line(r.label.clone(), f(r)).colored(k));
    }
    for &(y, l) in hlines {
        p = p.hline(y, l);
    }
    p
}
