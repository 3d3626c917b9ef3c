//! Running a planar scenario for the report and reading its outputs back: the run writes its
//! usual files (`oosim_scenario::planar::run_planar_to_dir`) into a private temporary
//! directory, the report parses `trajectory.csv` and `events.csv` and removes the directory.
//! The report thus shows exactly what `oosim run` writes.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use oosim_scenario::planar::{
    run_planar_to_dir, PlanarLoop, PlanarScenario, PlanarSetup, PlanarSummary,
};
use oosim_scenario::run::Provenance;
use rayon::prelude::*;

use crate::ReportError;

/// A CSV table of numbers: its header and rows (an empty cell reads as NaN).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Columns {
    /// Column names.
    pub header: Vec<String>,
    /// Rows, each as long as the header.
    pub rows: Vec<Vec<f64>>,
}

impl Columns {
    /// The index of column `name`.
    pub fn col(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// Column `name` as `(t, value)` points (`t` the first column); empty if absent.
    pub fn series(&self, name: &str) -> Vec<(f64, f64)> {
        self.col(name).map_or_else(Vec::new, |c| {
            self.rows.iter().map(|r| (r[0], r[c])).collect()
        })
    }
}

/// One row of `events.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct EventRow {
    /// Time (s).
    pub t: f64,
    /// `thruster_on`, `thruster_off` or `reach`.
    pub kind: String,
    /// `robot<j>.thruster<k>` or `robot<j>`.
    pub actuator: String,
    /// The force (N) of a turn-on, 0 for a turn-off, the distance (m) of a reach event.
    pub value: f64,
}

/// A finished planar run as the report uses it.
#[derive(Debug, Clone)]
pub struct PlanarRun {
    /// The scenario as run.
    pub scenario: PlanarScenario,
    /// Its parts (plant geometry, thruster mounts, plume cone, references).
    pub setup: PlanarSetup,
    /// The closed loop (enabled and disabled thrusters, the references).
    pub model: PlanarLoop,
    /// `summary.json` as returned by the run.
    pub summary: PlanarSummary,
    /// `trajectory.csv` (or `trajectory.partial.csv` of a failed run).
    pub trajectory: Columns,
    /// `events.csv` (or `events.partial.csv`).
    pub events: Vec<EventRow>,
    /// Per body (0 the passive body, `j + 1` robot `j`): the trajectory columns of its `x`,
    /// `y` and `theta`.
    pub pose_columns: Vec<[usize; 3]>,
}

impl PlanarRun {
    /// The pose `(x, y, theta)` (m, m, rad) of body `b` (0 the passive body, `j + 1` robot
    /// `j`) in trajectory row `row`.
    pub fn pose(&self, row: &[f64], b: usize) -> [f64; 3] {
        self.pose_columns[b].map(|c| row[c])
    }

    /// The run's end time (s): where it stopped.
    pub fn t_end(&self) -> f64 {
        self.summary.t_end
    }
}

fn number(cell: &str) -> Result<f64, String> {
    if cell.is_empty() {
        return Ok(f64::NAN);
    }
    cell.parse()
        .map_err(|_| format!("`{cell}` is not a number"))
}

/// Parses a numeric CSV text with a header line.
pub fn parse_columns(text: &str) -> Result<Columns, String> {
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .ok_or("empty file")?
        .split(',')
        .map(String::from)
        .collect();
    let mut rows = Vec::new();
    for (i, l) in lines.enumerate() {
        let row = l
            .split(',')
            .map(number)
            .collect::<Result<Vec<f64>, String>>()
            .map_err(|e| format!("line {}: {e}", i + 2))?;
        if row.len() != header.len() {
            return Err(format!(
                "line {}: {} cells for {} columns",
                i + 2,
                row.len(),
                header.len()
            ));
        }
        rows.push(row);
    }
    Ok(Columns { header, rows })
}

/// Parses `events.csv` (`t,kind,actuator,value,...`).
pub fn parse_events(text: &str) -> Result<Vec<EventRow>, String> {
    let mut out = Vec::new();
    for (i, l) in text.lines().enumerate().skip(1) {
        let c: Vec<&str> = l.split(',').collect();
        if c.len() < 4 {
            return Err(format!("line {}: {} cells", i + 1, c.len()));
        }
        let at = |e: String| format!("line {}: {e}", i + 1);
        out.push(EventRow {
            t: number(c[0]).map_err(at)?,
            kind: c[1].to_owned(),
            actuator: c[2].to_owned(),
            value: number(c[3]).map_err(at)?,
        });
    }
    Ok(out)
}

/// The on-intervals `[on, off)` (s) of `actuator`: each `thruster_on` paired with the next
/// `thruster_off`; a thruster still firing at the end closes at `t_end`.
pub fn on_intervals(events: &[EventRow], actuator: &str, t_end: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut open: Option<f64> = None;
    for e in events.iter().filter(|e| e.actuator == actuator) {
        match (e.kind.as_str(), open) {
            ("thruster_on", None) => open = Some(e.t),
            ("thruster_off", Some(on)) => {
                out.push((on, e.t));
                open = None;
            }
            _ => {}
        }
    }
    if let Some(on) = open {
        out.push((on, t_end));
    }
    out
}

/// A fresh private directory for one run.
fn scratch(name: &str) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let k = COUNTER.fetch_add(1, Ordering::Relaxed);
    std::env::temp_dir().join(format!(
        "oosim-report-planar-{}-{k}-{name}",
        std::process::id()
    ))
}

fn read(path: &Path) -> Result<String, ReportError> {
    std::fs::read_to_string(path).map_err(|source| ReportError::Io {
        path: path.to_owned(),
        source,
    })
}

/// Runs `scenario` (checked by the loader) and reads its outputs back.
pub fn run(scenario: &PlanarScenario) -> Result<PlanarRun, ReportError> {
    let dir = scratch(&scenario.name);
    let result = run_in(scenario, &dir);
    // Best effort: a left-over scratch directory does not change the report.
    let _ = std::fs::remove_dir_all(&dir);
    result
}

fn run_in(scenario: &PlanarScenario, dir: &Path) -> Result<PlanarRun, ReportError> {
    let assemble = |message: String| ReportError::Assemble {
        name: scenario.name.clone(),
        message,
    };
    let setup = scenario.to_setup();
    let (model, _) = PlanarLoop::new(setup.clone()).map_err(|e| assemble(e.to_string()))?;
    let provenance = Provenance::default();
    let (summary, files) =
        run_planar_to_dir(scenario, dir, &provenance).map_err(|e| assemble(e.to_string()))?;
    let trajectory = parse_columns(&read(&files.trajectory)?)
        .map_err(|e| assemble(format!("{}: {e}", files.trajectory.display())))?;
    let events = parse_events(&read(&files.events)?)
        .map_err(|e| assemble(format!("{}: {e}", files.events.display())))?;
    let mut pose_columns = Vec::new();
    for b in 0..=setup.plant.robot_count() {
        let prefix = if b == 0 {
            "body".to_owned()
        } else {
            format!("robot{b}")
        };
        let mut cols = [0; 3];
        for (c, axis) in cols.iter_mut().zip(["x", "y", "theta"]) {
            let name = format!("{prefix}_{axis}");
            *c = trajectory
                .col(&name)
                .ok_or_else(|| assemble(format!("trajectory.csv has no column {name}")))?;
        }
        pose_columns.push(cols);
    }
    Ok(PlanarRun {
        pose_columns,
        scenario: scenario.clone(),
        setup,
        model,
        summary,
        trajectory,
        events,
    })
}

/// Runs every scenario in parallel (rayon), calling `done` with each name as it finishes; the
/// results keep the scenarios' order.
pub fn run_all(
    scenarios: &[PlanarScenario],
    done: &(dyn Fn(&str) + Sync),
) -> Vec<Result<PlanarRun, ReportError>> {
    scenarios
        .par_iter()
        .map(|s| {
            let r = run(s);
            done(&s.name);
            r
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(t: f64, kind: &str, a: &str) -> EventRow {
        EventRow {
            t,
            kind: kind.into(),
            actuator: a.into(),
            value: 0.0,
        }
    }

    #[test]
    fn intervals_pair_each_turn_on_with_the_next_turn_off() {
        let e = vec![
            ev(1.0, "thruster_on", "robot1.thruster1"),
            ev(1.5, "thruster_on", "robot1.thruster2"),
            ev(2.0, "thruster_off", "robot1.thruster1"),
            ev(3.0, "thruster_on", "robot1.thruster1"),
            ev(3.5, "reach", "robot1"),
        ];
        assert_eq!(
            on_intervals(&e, "robot1.thruster1", 10.0),
            vec![(1.0, 2.0), (3.0, 10.0)]
        );
        assert_eq!(on_intervals(&e, "robot1.thruster2", 4.0), vec![(1.5, 4.0)]);
        assert!(on_intervals(&e, "robot2.thruster1", 4.0).is_empty());
    }

    #[test]
    fn columns_parse_and_refuse_ragged_rows() {
        let c = parse_columns("t,a\n0,1\n0.1,\n").unwrap();
        assert_eq!(c.col("a"), Some(1));
        assert!(c.rows[1][1].is_nan());
        let e = parse_columns("t,a\n0,1,2\n").unwrap_err();
        assert!(e.contains("line 2"), "{e}");
    }
}
