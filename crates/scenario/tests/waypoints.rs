//! `[reference] kind = "waypoints"`: inline points or a CSV file (relative to the scenario),
//! the loader's located errors, both engines on a waypoint run, and
//! `scenarios/examples/waypoints_sine.toml` (the paper's sine sampled once a second) against
//! the sine run itself.

mod common;
#[path = "support/switchings.rs"]
mod switchings;

use std::path::PathBuf;

use oosim_scenario::config::{Method, ReferenceConfig};
use oosim_scenario::run::resolved_toml;
use oosim_scenario::{ErrorClass, Scenario};
use switchings::{max_gap, thruster_switchings, Switching};

fn load(path: &str) -> Scenario {
    Scenario::from_path(&common::workspace_root().join(path))
        .unwrap_or_else(|e| panic!("{path}: {e}"))
        .scenario
}

fn switchings(s: &Scenario) -> Vec<Switching> {
    thruster_switchings(s).0
}

/// The waypoints of the example sample the paper's sine once a second, and its run fires the
/// thrusters as the sine run does: the same 118 switchings in the same order, within 2e-5 s
/// (measured: 9.0e-6 s at most, 9.6e-7 s the median, at the default rtol 1e-9).
#[test]
fn waypoints_sampling_the_sine_reproduce_the_sine_runs_firings() {
    let wp = load("scenarios/examples/waypoints_sine.toml");
    let sine = load("scenarios/paper/fig07_08_sine.toml");
    let ReferenceConfig::Waypoints(w) = &wp.reference else {
        panic!("not waypoints")
    };
    let (t, x) = (w.times.as_ref().unwrap(), w.positions.as_ref().unwrap());
    assert_eq!(t.len(), 181);
    for (&t, &x) in t.iter().zip(x) {
        assert_eq!(t.fract(), 0.0);
        assert!((x - 5.0 * (0.07 * t).sin()).abs() < 1e-15, "t = {t}");
    }
    let (a, b) = (switchings(&wp), switchings(&sine));
    assert_eq!(b.len(), 118);
    let gap = max_gap(&a, &b);
    let mut gaps: Vec<f64> = a.iter().zip(&b).map(|(x, y)| (x.0 - y.0).abs()).collect();
    gaps.sort_by(f64::total_cmp);
    eprintln!(
        "waypoints vs sine: {} switchings, max gap {gap:.3e} s, median {:.3e} s",
        a.len(),
        gaps[gaps.len() / 2]
    );
    assert!(gap < 2e-5, "{gap}");
}

/// DP5 and the exact engine on a waypoint run (60 s of the example, 60 waypoints as time
/// events): the same switchings, times within 1e-9 s (DP5 at rtol 1e-12; measured 6.8e-11 s).
#[test]
fn both_engines_give_the_same_switchings_on_waypoints() {
    let mut s = load("scenarios/examples/waypoints_sine.toml");
    s.duration = 60.0;
    s.output.step = 0.0;
    s.solver.rtol = 1e-12;
    s.solver.method = Method::Dp5;
    let dp5 = switchings(&s);
    s.solver.method = Method::Exact;
    let exact = switchings(&s);
    assert!(dp5.len() >= 20, "{dp5:?}");
    let gap = max_gap(&dp5, &exact);
    eprintln!("dp5 vs exact on waypoints: max gap {gap:.3e} s");
    assert!(gap < 1e-9, "{gap}");
}

/// A fresh directory under the target directory for one test's files.
fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("data")).unwrap();
    dir
}

const HEAD: &str = "name = \"wp\"\nduration = 4.0\n\n[plant]\nkind = \"rigid_body\"\nbody_mass = 100.0\n\n\
                    [controller]\nkind = \"pd_on_off\"\nkp = 20.0\nkd = 40.0\n\n[reference]\nkind = \"waypoints\"\n";

/// `file` is read relative to the scenario file; its points become the scenario's, so the
/// resolved scenario holds them inline and loads (anywhere) to the same scenario.
#[test]
fn a_csv_file_relative_to_the_scenario_gives_the_inline_points() {
    let dir = scratch("waypoints_csv");
    std::fs::write(
        dir.join("data/p.csv"),
        "# three points\nt,x,v\n0,0,0\n1.5, 0.5 ,0.25\n4,1,0\n",
    )
    .unwrap();
    let path = dir.join("s.toml");
    std::fs::write(&path, format!("{HEAD}file = \"data/p.csv\"\n")).unwrap();
    let from_file = Scenario::from_path(&path).unwrap().scenario;
    let inline = Scenario::from_toml_str(
        &format!("{HEAD}times = [0.0, 1.5, 4.0]\npositions = [0.0, 0.5, 1.0]\nvelocities = [0.0, 0.25, 0.0]\n"),
        "inline.toml",
    )
    .unwrap()
    .scenario;
    assert_eq!(from_file, inline);
    let resolved = resolved_toml(&from_file);
    assert!(!resolved.contains("file ="), "{resolved}");
    let again = Scenario::from_toml_str(&resolved, "elsewhere/scenario.toml")
        .unwrap()
        .scenario;
    assert_eq!(again, from_file);
}

fn error_of(dir: &std::path::Path, reference: &str) -> oosim_scenario::ScenarioError {
    let path = dir.join("s.toml");
    std::fs::write(&path, format!("{HEAD}{reference}")).unwrap();
    Scenario::from_path(&path).expect_err("rejected")
}

/// A missing file is a read error at `reference.file` in the scenario; a malformed file names
/// its own line; inline and file together conflict.
#[test]
fn waypoint_file_faults_are_located() {
    let dir = scratch("waypoints_faults");
    let e = error_of(&dir, "file = \"data/none.csv\"\n");
    assert_eq!(e.class(), ErrorClass::Read);
    assert_eq!(e.path(), Some("reference.file"));
    assert_eq!(e.line(), Some(15));
    let text = e.to_string();
    assert!(
        text.contains("none.csv") && text.contains("s.toml:15:"),
        "{text}"
    );

    std::fs::write(dir.join("data/bad.csv"), "t,x\n0,0\n1,1\n2,x2\n").unwrap();
    let e = error_of(&dir, "file = \"data/bad.csv\"\n");
    assert_eq!(e.class(), ErrorClass::WrongType);
    assert_eq!((e.line(), e.column()), (Some(4), Some(3)));
    let text = e.to_string();
    assert!(
        text.contains("bad.csv:4:3") && text.contains("line 4"),
        "{text}"
    );

    std::fs::write(dir.join("data/back.csv"), "t,x\n0,0\n2,1\n1,2\n").unwrap();
    let e = error_of(&dir, "file = \"data/back.csv\"\n");
    assert_eq!((e.class(), e.line()), (ErrorClass::OutOfRange, Some(4)));

    std::fs::write(dir.join("data/ok.csv"), "t,x\n0,0\n2,1\n").unwrap();
    let e = error_of(&dir, "file = \"data/ok.csv\"\ntimes = [0.0, 1.0]\n");
    assert_eq!(
        (e.class(), e.path()),
        (ErrorClass::Conflict, Some("reference.file"))
    );
}

/// Inline points: monotone times, equal lengths, at least 2, finite, both keys present; each
/// at its key.
#[test]
fn inline_waypoint_faults_are_located() {
    let cases = [
        (
            "times = [0.0, 2.0, 2.0]\npositions = [0.0, 1.0, 2.0]\n",
            ErrorClass::OutOfRange,
            "reference.times[2]",
        ),
        (
            "times = [0.0, 2.0, 3.0]\npositions = [0.0, 1.0]\n",
            ErrorClass::WrongLength,
            "reference.positions",
        ),
        (
            "times = [0.0, 2.0]\npositions = [0.0, 1.0]\nvelocities = [1.0]\n",
            ErrorClass::WrongLength,
            "reference.velocities",
        ),
        (
            "times = [0.0]\npositions = [0.0]\n",
            ErrorClass::WrongLength,
            "reference.times",
        ),
        (
            "times = [0.0, 1.0]\npositions = [0.0, nan]\n",
            ErrorClass::NotFinite,
            "reference.positions[1]",
        ),
        (
            "times = [0.0, 1.0]\n",
            ErrorClass::MissingKey,
            "reference.positions",
        ),
        ("", ErrorClass::MissingKey, "reference.times"),
        (
            "times = [0.0, 1.0]\npositions = [0.0, 1.0]\nspeed = 2.0\n",
            ErrorClass::UnknownKey,
            "reference.speed",
        ),
    ];
    for (text, class, path) in cases {
        let e = Scenario::from_toml_str(&format!("{HEAD}{text}"), "w.toml").expect_err(text);
        assert_eq!((e.class(), e.path()), (class, Some(path)), "{text}: {e}");
        // Every one of these keys is written on line 14 or later, in the [reference] table.
        assert!(e.line().unwrap() >= 13, "{text}: {e}");
    }
}

/// A last waypoint after the end of the run is a warning (`reference_ends_after_run`), at
/// `reference.times`; one at the end is not.
#[test]
fn waypoints_ending_after_the_run_warn() {
    let text =
        |last: f64| format!("{HEAD}times = [0.0, 2.0, {last:?}]\npositions = [0.0, 1.0, 2.0]\n");
    let loaded = Scenario::from_toml_str(&text(8.0), "w.toml").unwrap();
    let w: Vec<_> = loaded
        .warnings
        .iter()
        .map(|w| (w.class, w.location.path.as_str()))
        .collect();
    assert_eq!(
        w,
        [(
            oosim_scenario::WarningClass::ReferenceEndsAfterRun,
            "reference.times"
        )]
    );
    assert!(loaded.warnings[0]
        .message
        .contains("last waypoint is at 8 s"));
    assert!(Scenario::from_toml_str(&text(4.0), "w.toml")
        .unwrap()
        .warnings
        .is_empty());
}
