//! A run whose robots leave the manipulator reach prints one warning line naming the distance,
//! the first violation's time and value, besides the summary's `OUT OF REACH` flag; a run that
//! stays inside prints none. `oosim sweep --only K` prints the solver time it measured.

use std::fs;

mod common;

use common::{fresh_dir, oosim};

/// Column `name` of a CSV header line.
fn column(header: &str, name: &str) -> usize {
    header.split(',').position(|c| c == name).expect(name)
}

#[test]
fn leaving_the_reach_prints_one_warning_with_the_first_violation() {
    let dir = fresh_dir("reach", "leaves");
    let out = oosim(&[
        "run",
        "tests/fixtures/reach/leaves_reach.toml",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0));
    let err = String::from_utf8_lossy(&out.stderr);
    let warnings: Vec<&str> = err
        .lines()
        .filter(|l| l.contains("leave the manipulator reach"))
        .collect();
    assert_eq!(warnings.len(), 1, "{err}");
    let w = warnings[0];
    assert!(w.starts_with("warning: leaves_reach: "), "{w}");
    assert!(w.contains("distance1 reached 0"), "{w}");
    // The time printed is the first reach_violation row of events.csv.
    let events = fs::read_to_string(dir.join("events.csv")).unwrap();
    let first = events
        .lines()
        .find(|l| l.split(',').nth(1) == Some("reach_violation"))
        .expect("a reach_violation row");
    let t: f64 = first.split(',').next().unwrap().parse().unwrap();
    assert!(w.contains(&format!("first at t = {t} s")), "{w} vs {first}");
    // Independently, on the output grid: d1 is positive at the row before t and negative
    // at the first row after it (the crossing is where the grid brackets it).
    let traj = fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = traj.lines();
    let header = lines.next().unwrap();
    let (ct, cd) = (column(header, "t"), column(header, "d1"));
    let rows: Vec<(f64, f64)> = lines
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            (f[ct], f[cd])
        })
        .collect();
    let before = rows.iter().rev().find(|r| r.0 < t).unwrap();
    let after = rows.iter().find(|r| r.0 > t).unwrap();
    assert!(before.1 > 0.0 && after.1 < 0.0, "{before:?} {after:?}");
    assert!(after.0 - before.0 <= 0.1 + 1e-9);
    assert!(rows.iter().filter(|r| r.0 < t).all(|r| r.1 > 0.0));
    let out_text = String::from_utf8_lossy(&out.stdout);
    assert!(out_text.contains("OUT OF REACH"), "{out_text}");
}

#[test]
fn a_run_inside_the_reach_prints_no_reach_warning() {
    let dir = fresh_dir("reach", "inside");
    let out = oosim(&[
        "run",
        "scenarios/paper/fig11bd_manipulators_trapezoid.toml",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0));
    assert!(!String::from_utf8_lossy(&out.stderr).contains("manipulator reach"));
}

#[test]
fn sweep_only_prints_the_measured_solver_time() {
    let dir = fresh_dir("reach", "only");
    let out = oosim(&[
        "sweep",
        "scenarios/sweeps/trigger_gain_grid.toml",
        "--only",
        "1",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().find(|l| l.contains("integrator")).unwrap();
    let ms: f64 = line
        .rsplit("events, ")
        .next()
        .unwrap()
        .trim_end_matches(" ms")
        .parse()
        .unwrap();
    assert!(ms > 0.0, "{line}");
    // The files stay reproducible: summary.json still says 0.
    let summary = fs::read_to_string(dir.join("summary.json")).unwrap();
    assert!(summary.contains("\"solver_seconds\": 0.0"), "{summary}");
}

/// With stops the distances cannot leave the stroke: the terminal summary says the run reached
/// a stop (not "OUT OF REACH") and prints a contacts line with the summary's figures.
#[test]
fn a_run_with_stops_prints_its_contacts_and_no_out_of_reach_flag() {
    let dir = fresh_dir("reach", "stops");
    let out = oosim(&[
        "run",
        "tests/fixtures/reach/pressing_stop.toml",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(!text.contains("OUT OF REACH"), "{text}");
    assert!(text.contains("AT A STOP"), "{text}");
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let impacts = &summary["contacts"]["impacts"];
    assert_eq!(impacts, &serde_json::json!([1, 0]), "{summary}");
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("contacts"))
        .unwrap_or_else(|| panic!("no contacts line: {text}"));
    assert!(line.contains("impacts [1, 0]"), "{line}");
    assert!(!String::from_utf8_lossy(&out.stderr).contains("leave the manipulator reach"));
}
