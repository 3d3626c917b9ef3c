//! The planar section's text and tables, and where its scenarios come from: every `*.toml` of
//! the directory `planar` beside the paper's scenarios (`scenarios/planar/` beside
//! `scenarios/paper/`).

use std::path::{Path, PathBuf};

use oosim_scenario::planar::PlanarScenario;

use super::data::PlanarRun;
use super::{animation, configuration, plots, raster};
use crate::doc::{Document, Table};
use crate::format::num;
use crate::paper::DEFAULT_ISP;

/// The planar scenarios a report shows, or why it shows none.
#[derive(Debug, Clone)]
pub struct PlanarInput {
    /// Where they were looked for.
    pub dir: PathBuf,
    /// The loaded scenarios in file-name order, or why there are none (the section then
    /// says "Not run" and this reason).
    pub scenarios: Result<Vec<PlanarScenario>, String>,
}

impl PlanarInput {
    /// No planar scenarios, for `reason`.
    pub fn none(dir: &Path, reason: impl Into<String>) -> Self {
        Self {
            dir: dir.to_owned(),
            scenarios: Err(reason.into()),
        }
    }

    /// The scenarios of [`sibling_dir`]`(paper_dir)`: every `*.toml` there, or the reason there
    /// are none (no such directory, no file, a file that does not load).
    pub fn beside(paper_dir: &Path) -> Self {
        let dir = sibling_dir(paper_dir);
        let scenarios = load_dir(&dir);
        Self { dir, scenarios }
    }

    /// Scenarios loaded from `dir` (file-name order); refused if a name is not a plain file
    /// name or two share one (it names their figures' files).
    pub fn from_loaded(dir: &Path, scenarios: Vec<PlanarScenario>) -> Result<Self, String> {
        unique_names(&scenarios)?;
        Ok(Self {
            dir: dir.to_owned(),
            scenarios: Ok(scenarios),
        })
    }

    /// The scenarios to run (none if they could not be loaded).
    pub fn loaded(&self) -> &[PlanarScenario] {
        self.scenarios.as_deref().unwrap_or(&[])
    }
}

/// The directory `planar` beside `paper_dir` (`scenarios/paper` gives `scenarios/planar`).
pub fn sibling_dir(paper_dir: &Path) -> PathBuf {
    match (paper_dir.file_name(), paper_dir.parent()) {
        (Some(_), Some(parent)) => parent.join("planar"),
        _ => paper_dir.join("..").join("planar"),
    }
}

/// The `*.toml` files of `dir` in name order.
pub fn toml_files(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    Ok(paths)
}

/// Every planar scenario of `dir`, or why not: the directory is missing, holds no `*.toml`,
/// a file does not load (its located error), a name is not a plain file name or two files
/// share one.
pub fn load_dir(dir: &Path) -> Result<Vec<PlanarScenario>, String> {
    if !dir.is_dir() {
        return Err(format!("there is no directory `{}`", dir.display()));
    }
    let files = toml_files(dir).map_err(|e| format!("reading `{}`: {e}", dir.display()))?;
    if files.is_empty() {
        return Err(format!("`{}` holds no scenario (*.toml)", dir.display()));
    }
    let mut out: Vec<PlanarScenario> = Vec::new();
    for p in &files {
        let (s, _) = PlanarScenario::from_path(p).map_err(|e| e.to_string())?;
        out.push(s);
    }
    unique_names(&out)?;
    Ok(out)
}

/// Refuses a name that is not a plain file name (it names the scenario's figure files) and
/// two scenarios of the same name.
fn unique_names(scenarios: &[PlanarScenario]) -> Result<(), String> {
    for (i, s) in scenarios.iter().enumerate() {
        if let Some(why) = oosim_scenario::name_fault(&s.name) {
            return Err(format!(
                "the planar scenario name {:?} cannot name its figures' files: {why}; allowed: {}",
                s.name,
                oosim_scenario::PLAIN_NAME
            ));
        }
        if scenarios[..i].iter().any(|o| o.name == s.name) {
            return Err(format!(
                "two planar scenarios are named `{}`: each needs its own name (it names its figures' files)",
                s.name
            ));
        }
    }
    Ok(())
}

/// The worst figures of one robot over the run's output rows.
struct RobotFigures {
    enabled: usize,
    impulse: f64,
    firings: u64,
    reach_margin: f64,
    force_max: f64,
    force_rms: f64,
    torque_max: f64,
}

fn robot_figures(run: &PlanarRun, j: usize) -> RobotFigures {
    let prefix = format!("robot{}.", j + 1);
    let prefix = prefix.as_str();
    let mine = || {
        run.summary
            .thrusters
            .iter()
            .filter(move |t| t.actuator.starts_with(prefix))
    };
    let reach = run.setup.plant.robots[j].reach;
    let (mut margin, mut fmax, mut f2, mut tmax, mut count) =
        (f64::INFINITY, 0.0f64, 0.0, 0.0f64, 0usize);
    for row in &run.trajectory.rows {
        let g = super::drawing::grasp_at(run, run.pose(row, 0), j);
        let p = run.pose(row, j + 1);
        margin = margin.min(reach - (g[0] - p[0]).hypot(g[1] - p[1]));
        if let Some((f, t)) = plots::wrench_error(run, row, j) {
            fmax = fmax.max(f);
            tmax = tmax.max(t);
            f2 += f * f;
            count += 1;
        }
    }
    RobotFigures {
        enabled: run.model.enabled()[j].len(),
        impulse: mine().map(|t| t.impulse).sum(),
        firings: mine().map(|t| t.firings).sum(),
        reach_margin: margin,
        force_max: fmax,
        force_rms: if count > 0 {
            (f2 / count as f64).sqrt()
        } else {
            f64::NAN
        },
        torque_max: tmax,
    }
}

/// The largest body position error `|(x, y) - (xd, yd)|` (m) and attitude error
/// `|theta - thetad|` (rad) over the output rows.
pub fn worst_body_errors(run: &PlanarRun) -> (f64, f64) {
    let (mut ep, mut ea) = (0.0f64, 0.0f64);
    for row in &run.trajectory.rows {
        let p = run.pose(row, 0);
        let d = run.model.desired_at(row[0], &[]);
        ep = ep.max((p[0] - d[0]).hypot(p[1] - d[1]));
        ea = ea.max((p[2] - d[2]).abs());
    }
    (ep, ea)
}

/// The specific impulse (s) the propellant figures use, and how it was chosen.
fn isp(run: &PlanarRun) -> (f64, String) {
    match run.scenario.thrusters.isp {
        Some(isp) => (isp, format!("Isp {} s", num(isp))),
        None => (
            DEFAULT_ISP,
            format!("Isp {DEFAULT_ISP} s assumed (cold gas: the scenario sets no thrusters.isp)"),
        ),
    }
}

fn overview(d: &mut Document, runs: &[PlanarRun]) {
    let mut t = Table::new(&[
        "scenario",
        "robots",
        "disabled thrusters",
        "t end (s)",
        "firings",
        "impulse (N s)",
        "worst position error (m)",
        "worst attitude error (deg)",
        "worst reach margin (m)",
        "status",
    ]);
    for run in runs {
        let s = &run.summary;
        let (ep, ea) = worst_body_errors(run);
        let margin = (0..s.robots)
            .map(|j| robot_figures(run, j).reach_margin)
            .fold(f64::INFINITY, f64::min);
        t.row(&[
            format!("`{}`", s.name),
            s.robots.to_string(),
            s.disabled_thrusters.len().to_string(),
            num(s.t_end),
            s.firings.to_string(),
            num(s.thruster_impulse),
            num(ep),
            num(ea.to_degrees()),
            num(margin),
            s.status.to_owned(),
        ]);
    }
    d.table(t);
}

fn scenario(d: &mut Document, run: &PlanarRun) {
    let s = &run.summary;
    let name = &s.name;
    d.h3(format!("Planar: `{name}`"));
    let description = run.scenario.description.as_deref().unwrap_or("").trim();
    if !description.is_empty() {
        d.para(format!("{description}."));
    }
    if let Some(e) = &s.error {
        d.para(format!(
            "**The run failed at t = {} s**: {e}. The figures show the partial run.",
            num(s.t_end)
        ));
    }
    d.figure(
        &format!("planar_{name}_config"),
        format!(
            "Configuration at t = 0: the body at the references' start, every robot at its nominal pose, arms from grasp point to robot; thrusters as arrows along their thrust, plume cones ({} deg half-angle, {} m) as sectors; the plume rule's disabled thrusters in red, crossed.",
            num(run.setup.plume.half_angle.to_degrees()),
            num(run.setup.plume.length)
        ),
        vec![configuration::picture(run)],
    );
    if s.disabled_thrusters.is_empty() {
        d.para("No thruster is disabled by the plume rule.");
    } else {
        let mut t = Table::new(&["disabled thruster", "reason"]);
        for x in &s.disabled_thrusters {
            t.row(&[format!("`{}`", x.actuator), x.reason.clone()]);
        }
        d.table(t);
    }
    let [force, torque] = plots::wrench_errors(run);
    d.figure(
        &format!("planar_{name}_motion"),
        "(a) XY paths of the body (black), its reference (dashed) and the robots, with the body's outline and the robots' footprints at five instants; (b) attitudes: the body and its reference, each robot less its nominal offset phij; (c), (d) the allocation's error per robot, command minus the chosen subset's wrench (robot frame), force and torque.",
        vec![plots::paths(run), plots::attitude(run), force, torque],
    );
    d.figure(
        &format!("planar_{name}_firing"),
        "Firing rasters, one per robot: a row per enabled thruster, a bar over each interval from its `thruster_on` to its `thruster_off` event.",
        (0..s.robots).map(|j| raster::raster(run, j)).collect(),
    );
    let (isp, how) = isp(run);
    let mut t = Table::new(&[
        "robot",
        "enabled thrusters",
        "impulse (N s)",
        "propellant (kg)",
        "firings",
        "worst reach margin (m)",
        "max force error (N)",
        "RMS force error (N)",
        "max torque error (N m)",
    ]);
    for j in 0..s.robots {
        let f = robot_figures(run, j);
        t.row(&[
            format!("robot{}", j + 1),
            f.enabled.to_string(),
            num(f.impulse),
            num(f.impulse / (isp * oosim_scenario::G0)),
            f.firings.to_string(),
            num(f.reach_margin),
            num(f.force_max),
            num(f.force_rms),
            num(f.torque_max),
        ]);
    }
    d.table(t);
    wheels(d, run);
    let (ep, ea) = worst_body_errors(run);
    d.para(format!(
        "Propellant from the impulse with {how}. Body: worst position error {} m, worst attitude error {} deg over the output rows; RMS {} m and {} rad (quadratures); thruster work {} J, manipulator energy {} J.",
        num(ep),
        num(ea.to_degrees()),
        num(s.rms_position_error),
        num(s.rms_attitude_error),
        num(s.thruster_work),
        num(s.manipulator_energy)
    ));
    d.animation(
        &format!("{name}_animation.svg"),
        format!(
            "Animation of `{name}` (SMIL, no script): {} s of run in {} s, looping; the body and the robots move through {} keyframes from the trajectory, flames show the firing thrusters.",
            num(run.t_end()),
            num(animation::LOOP_SECONDS),
            animation::keyframe_rows(run.trajectory.rows.len()).len()
        ),
        animation::animation(run),
    );
}

/// The reaction wheels' table, where the scenario has any: limits, the peak momentum and speed
/// over the run (summary.json) and how often a wheel filled.
fn wheels(d: &mut Document, run: &PlanarRun) {
    if run.summary.wheels.is_empty() {
        return;
    }
    let mut t = Table::new(&[
        "wheel",
        "torque limit (N m)",
        "momentum limit (N m s)",
        "peak momentum (N m s)",
        "peak speed (rad/s)",
        "final momentum (N m s)",
        "times full",
    ]);
    for (w, (_, wheel, _)) in run.summary.wheels.iter().zip(run.setup.plant.wheels()) {
        let limit = wheel.momentum_limit.map_or("none".to_owned(), num);
        let speed = w.peak_speed.map_or("(no inertia)".to_owned(), num);
        t.row(&[
            format!("`{}.wheel`", w.robot),
            num(wheel.torque_limit),
            limit,
            num(w.peak_momentum),
            speed,
            num(w.final_momentum),
            w.full_events.to_string(),
        ]);
    }
    d.table(t);
}

/// The planar section: an overview table, then per scenario its figures, tables and
/// animation; "Not run" with the reason when `input` has no scenarios.
pub fn section(d: &mut Document, input: &PlanarInput, runs: &[PlanarRun]) {
    d.h2("Planar manipulation");
    let dir = input.dir.display();
    let scenarios = match &input.scenarios {
        Ok(s) => s,
        Err(reason) => {
            d.para(format!(
                "Not run: {reason}. The planar scenarios are read from the directory `planar` beside the paper's scenarios (`{dir}/`)."
            ));
            return;
        }
    };
    d.para(format!(
        "The {} scenarios of `{dir}/`, each run as `oosim run` runs it (the figures and numbers below read its `trajectory.csv`, `events.csv` and `summary.json`). Every body moves in the plane; each robot fires the subset of its enabled thrusters the on-off allocation picks. How each figure and number is computed: docs/reports.md, \"The planar section\".",
        scenarios.len()
    ));
    overview(d, runs);
    for run in runs {
        scenario(d, run);
    }
}
