//! `oosim run` and `oosim validate` on bad input, through the real binary: every file of
//! `tests/fixtures/bad/` prints its message (file, line:column, key path, what was found and
//! what is allowed, the suggestion) to stderr, exits with status 2 and writes nothing; the
//! warnings of `tests/fixtures/warnings/` print and the run goes on with status 0.

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::process::Command;

use oosim_scenario::Scenario;

mod common;

use common::{oosim, root, stderr, BIN};

/// (file stem, class, line, column, key path, suggestion): independent of the loader, so a
/// change in where an error points fails here as well as in the library's table.
type Row = (
    &'static str,
    &'static str,
    usize,
    usize,
    &'static str,
    Option<&'static str>,
);

const EXPECTED: &[Row] = &[
    (
        "restitution_above_one",
        "out_of_range",
        10,
        15,
        "manipulators.restitution",
        None,
    ),
    (
        "push_negative_preload",
        "conflict",
        14,
        11,
        "controller.preload",
        None,
    ),
    (
        "preload_above_force_limit",
        "conflict",
        15,
        11,
        "controller.preload",
        None,
    ),
    (
        "push_without_stops",
        "conflict",
        10,
        11,
        "manipulators.contact",
        None,
    ),
    ("syntax_error", "syntax", 10, 13, "thrusters.force", None),
    ("duplicate_key", "syntax", 11, 1, "thrusters.trigger", None),
    (
        "unknown_key_trigerr",
        "unknown_key",
        11,
        1,
        "thrusters.trigerr",
        Some("trigger"),
    ),
    (
        "unknown_top_level_key",
        "unknown_key",
        3,
        1,
        "duratoin",
        Some("duration"),
    ),
    (
        "unknown_key_in_plant_kind",
        "unknown_key",
        11,
        1,
        "plant.robot_mases",
        Some("robot_masses"),
    ),
    (
        "unknown_plant_kind",
        "unknown_variant",
        10,
        8,
        "plant.kind",
        Some("free_flyers"),
    ),
    (
        "unknown_thrust_law",
        "unknown_variant",
        11,
        14,
        "controller.thrust_law",
        Some("paper"),
    ),
    (
        "wrong_type_string",
        "wrong_type",
        10,
        11,
        "thrusters.trigger",
        None,
    ),
    (
        "wrong_type_array_element",
        "wrong_type",
        11,
        15,
        "controller.gains[1]",
        None,
    ),
    ("wrong_type_seed", "wrong_type", 10, 8, "sensor.seed", None),
    ("missing_duration", "missing_key", 1, 1, "duration", None),
    ("missing_reference", "missing_key", 1, 1, "reference", None),
    ("missing_kind", "missing_key", 9, 1, "plant.kind", None),
    (
        "pd_on_off_without_kd",
        "missing_key",
        12,
        1,
        "controller.kd",
        None,
    ),
    (
        "robot_masses_length",
        "wrong_length",
        11,
        16,
        "plant.robot_masses",
        None,
    ),
    (
        "gains_length",
        "wrong_length",
        11,
        9,
        "controller.gains",
        None,
    ),
    (
        "negative_robot_mass",
        "out_of_range",
        11,
        23,
        "plant.robot_masses[1]",
        None,
    ),
    (
        "zero_body_mass",
        "out_of_range",
        11,
        13,
        "plant.body_mass",
        None,
    ),
    ("zero_reach", "out_of_range", 11, 9, "plant.reach", None),
    ("zero_force", "out_of_range", 10, 9, "thrusters.force", None),
    ("negative_duration", "out_of_range", 3, 12, "duration", None),
    (
        "negative_sample_period",
        "out_of_range",
        11,
        17,
        "controller.sample_period",
        None,
    ),
    (
        "negative_hysteresis",
        "out_of_range",
        10,
        14,
        "thrusters.hysteresis",
        None,
    ),
    (
        "negative_min_on_time",
        "out_of_range",
        10,
        15,
        "thrusters.min_on_time",
        None,
    ),
    (
        "negative_lag",
        "out_of_range",
        10,
        13,
        "thrusters.lag[1]",
        None,
    ),
    (
        "negative_noise_variance",
        "out_of_range",
        14,
        27,
        "sensor.velocity_noise_variance",
        None,
    ),
    (
        "efficiency_above_one",
        "out_of_range",
        11,
        32,
        "controller.manipulator_efficiency[1]",
        None,
    ),
    (
        "efficiency_zero",
        "out_of_range",
        11,
        27,
        "controller.manipulator_efficiency[0]",
        None,
    ),
    (
        "mass_error_minus_100_percent",
        "out_of_range",
        11,
        16,
        "controller.mass_errors[0]",
        None,
    ),
    (
        "infinite_force",
        "not_finite",
        10,
        9,
        "thrusters.force",
        None,
    ),
    (
        "nan_gain",
        "not_finite",
        11,
        15,
        "controller.gains[1]",
        None,
    ),
    ("rtol_too_small", "out_of_range", 10, 8, "solver.rtol", None),
    ("atol_zero", "out_of_range", 10, 8, "solver.atol", None),
    (
        "zeno_max_jumps_zero",
        "out_of_range",
        10,
        18,
        "solver.zeno_max_jumps",
        None,
    ),
    (
        "sample_period_below_zeno_window",
        "conflict",
        11,
        17,
        "controller.sample_period",
        None,
    ),
    (
        "output_rows_too_many",
        "conflict",
        10,
        8,
        "output.step",
        None,
    ),
    (
        "settling_band_zero",
        "out_of_range",
        10,
        17,
        "output.settling_band",
        None,
    ),
    (
        "noise_without_sampling",
        "conflict",
        10,
        27,
        "sensor.velocity_noise_variance",
        None,
    ),
    (
        "hysteresis_not_below_trigger",
        "conflict",
        11,
        14,
        "thrusters.hysteresis",
        None,
    ),
    (
        "rigid_body_backstepping",
        "conflict",
        13,
        8,
        "controller.kind",
        None,
    ),
    (
        "pd_on_off_free_flyers",
        "conflict",
        10,
        8,
        "controller.kind",
        None,
    ),
    (
        "initial_distance_beyond_reach",
        "conflict",
        11,
        6,
        "initial.x1",
        None,
    ),
    (
        "initial_distance_negative",
        "conflict",
        10,
        6,
        "initial.x2",
        None,
    ),
    (
        "robot_initial_on_rigid_body",
        "conflict",
        18,
        6,
        "initial.x1",
        None,
    ),
    (
        "sample_period_longer_than_run",
        "conflict",
        11,
        17,
        "controller.sample_period",
        None,
    ),
    (
        "array_too_long",
        "wrong_length",
        10,
        7,
        "thrusters.lag",
        None,
    ),
    (
        "array_too_long_in_tagged_section",
        "wrong_length",
        11,
        15,
        "controller.mass_errors",
        None,
    ),
    ("section_as_array", "wrong_type", 2, 13, "thrusters", None),
    ("tagged_section_as_array", "wrong_type", 2, 9, "plant", None),
    ("name_parent_dir", "out_of_range", 2, 8, "name", None),
    ("duplicate_table", "syntax", 12, 2, "thrusters", None),
    ("invalid_utf8", "syntax", 10, 19, "thrusters.force", None),
    (
        "samples_exceed_max_steps",
        "conflict",
        11,
        17,
        "controller.sample_period",
        None,
    ),
    (
        "h_max_exceeds_max_steps",
        "conflict",
        10,
        9,
        "solver.h_max",
        None,
    ),
];

/// A fresh, not yet existing directory for this suite.
fn fresh_dir(name: &str) -> PathBuf {
    common::fresh_dir("cli_errors", name)
}

/// What a rendered error must show; returns the problems found.
fn check_message(stem: &str, text: &str, row: &Row) -> Vec<String> {
    let &(_, class, line, column, path, suggestion) = row;
    let file = format!("tests/fixtures/bad/{stem}.toml");
    let mut problems = Vec::new();
    let mut need = |what: &str, s: String| {
        if !text.contains(&s) {
            problems.push(format!("{stem}: no {what} {s:?} in\n{text}"));
        }
    };
    // The headline is `file:line:column: message` on one line (not wrapped), the snippet
    // header repeats `[file:line:column]`.
    need("headline", format!("{file}:{line}:{column}: "));
    need("snippet header", format!("[{file}:{line}:{column}]"));
    need("key path", format!("`{path}`"));
    need("diagnostic code", format!("oosim::scenario::{class}"));
    if let Some(s) = suggestion {
        need("suggestion", format!("did you mean `{s}`?"));
    }
    // What was found and what is allowed, as the loader describes them.
    let err = Scenario::from_path(&root().join(&file)).expect_err(stem);
    let invalid = err.invalid().expect("the file is readable");
    if !invalid.found.is_empty() && class != "syntax" {
        need("found", invalid.found.clone());
    }
    need("allowed", format!("allowed: {}", invalid.allowed));
    if text.contains('\u{1b}') {
        problems.push(format!("{stem}: colour escape codes with NO_COLOR=1"));
    }
    problems
}

#[test]
fn every_bad_fixture_is_in_the_table() {
    let on_disk: BTreeSet<String> = std::fs::read_dir(root().join("tests/fixtures/bad"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    let in_table: BTreeSet<String> = EXPECTED.iter().map(|r| r.0.to_owned()).collect();
    assert_eq!(in_table.len(), EXPECTED.len(), "duplicate rows");
    assert_eq!(on_disk, in_table);
}

#[test]
fn run_on_every_bad_fixture_prints_the_message_exits_2_and_writes_nothing() {
    let mut problems = Vec::new();
    for row in EXPECTED {
        let stem = row.0;
        let out = fresh_dir(&format!("run-{stem}"));
        let file = format!("tests/fixtures/bad/{stem}.toml");
        let o = oosim(&["run", &file, "--out", out.to_str().unwrap()]);
        let text = stderr(&o);
        if o.status.code() != Some(2) {
            problems.push(format!("{stem}: exit status {:?}", o.status.code()));
        }
        if !o.stdout.is_empty() {
            problems.push(format!("{stem}: stdout not empty"));
        }
        if out.exists() {
            problems.push(format!("{stem}: created {}", out.display()));
        }
        problems.extend(check_message(stem, &text, row));
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn run_on_a_bad_fixture_leaves_an_existing_output_dir_untouched() {
    let out = fresh_dir("existing");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("events.csv"), "earlier run\n").unwrap();
    let o = oosim(&[
        "run",
        "tests/fixtures/bad/zero_force.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let names: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["events.csv"]);
    assert_eq!(
        std::fs::read_to_string(out.join("events.csv")).unwrap(),
        "earlier run\n"
    );
}

#[test]
fn validate_on_every_bad_fixture_prints_the_message_and_exits_2() {
    let mut problems = Vec::new();
    for row in EXPECTED {
        let stem = row.0;
        let file = format!("tests/fixtures/bad/{stem}.toml");
        let o = oosim(&["validate", &file]);
        if o.status.code() != Some(2) {
            problems.push(format!("{stem}: exit status {:?}", o.status.code()));
        }
        problems.extend(check_message(stem, &stderr(&o), row));
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn validate_of_good_and_bad_files_reports_each_and_exits_2() {
    let o = oosim(&[
        "validate",
        "scenarios/examples/minimal.toml",
        "tests/fixtures/bad/unknown_key_trigerr.toml",
        "scenarios/paper/fig03_pd_limit_cycle.toml",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let out = String::from_utf8(o.stdout).unwrap();
    assert!(out.contains("scenarios/examples/minimal.toml: ok"), "{out}");
    assert!(out.contains("fig03_pd_limit_cycle.toml: ok"), "{out}");
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(
        err.contains("unknown_key_trigerr.toml:11:1: unknown key `thrusters.trigerr`"),
        "{err}"
    );
}

#[test]
fn validate_of_good_files_exits_0() {
    let o = oosim(&["validate", "scenarios/examples/minimal.toml"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn a_missing_scenario_file_is_bad_input() {
    let out = fresh_dir("missing");
    let o = oosim(&[
        "run",
        "tests/fixtures/bad/no_such_file.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let text = stderr(&o);
    assert!(
        text.contains("cannot read scenario file `tests/fixtures/bad/no_such_file.toml`"),
        "{text}"
    );
    assert!(!out.exists());
    let o = oosim(&["validate", "tests/fixtures/bad/no_such_file.toml"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn bad_arguments_are_bad_input() {
    let o = oosim(&["run"]);
    assert_eq!(o.status.code(), Some(2));
    let o = oosim(&["frobnicate"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn without_no_color_a_pipe_still_gets_plain_text() {
    // stderr is a pipe here, not a terminal: miette must not colour it either.
    let o = Command::new(BIN)
        .args(["validate", "tests/fixtures/bad/unknown_key_trigerr.toml"])
        .current_dir(root())
        .env_remove("NO_COLOR")
        .env_remove("FORCE_COLOR")
        .env_remove("CLICOLOR_FORCE")
        .output()
        .unwrap();
    let text = stderr(&o);
    assert!(!text.contains('\u{1b}'), "escape codes in {text:?}");
    assert!(text.contains("tests/fixtures/bad/unknown_key_trigerr.toml:11:1: unknown key"));
}
