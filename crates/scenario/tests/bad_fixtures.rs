//! Every file in `tests/fixtures/bad/` is rejected with the expected class, 1-based line and
//! column, key path and suggestion.

mod common;

use std::collections::BTreeSet;

use oosim_scenario::{ErrorClass, Scenario};
use ErrorClass::*;

/// (file stem, class, line, column, key path, suggestion)
type Row = (
    &'static str,
    ErrorClass,
    usize,
    usize,
    &'static str,
    Option<&'static str>,
);

const EXPECTED: &[Row] = &[
    (
        "restitution_above_one",
        OutOfRange,
        10,
        15,
        "manipulators.restitution",
        None,
    ),
    (
        "push_negative_preload",
        Conflict,
        14,
        11,
        "controller.preload",
        None,
    ),
    (
        "preload_above_force_limit",
        Conflict,
        15,
        11,
        "controller.preload",
        None,
    ),
    (
        "push_without_stops",
        Conflict,
        10,
        11,
        "manipulators.contact",
        None,
    ),
    ("syntax_error", Syntax, 10, 13, "thrusters.force", None),
    ("duplicate_key", Syntax, 11, 1, "thrusters.trigger", None),
    (
        "unknown_key_trigerr",
        UnknownKey,
        11,
        1,
        "thrusters.trigerr",
        Some("trigger"),
    ),
    (
        "unknown_top_level_key",
        UnknownKey,
        3,
        1,
        "duratoin",
        Some("duration"),
    ),
    (
        "unknown_key_in_plant_kind",
        UnknownKey,
        11,
        1,
        "plant.robot_mases",
        Some("robot_masses"),
    ),
    (
        "unknown_plant_kind",
        UnknownVariant,
        10,
        8,
        "plant.kind",
        Some("free_flyers"),
    ),
    (
        "unknown_thrust_law",
        UnknownVariant,
        11,
        14,
        "controller.thrust_law",
        Some("paper"),
    ),
    (
        "wrong_type_string",
        WrongType,
        10,
        11,
        "thrusters.trigger",
        None,
    ),
    (
        "wrong_type_array_element",
        WrongType,
        11,
        15,
        "controller.gains[1]",
        None,
    ),
    ("wrong_type_seed", WrongType, 10, 8, "sensor.seed", None),
    ("missing_duration", MissingKey, 1, 1, "duration", None),
    ("missing_reference", MissingKey, 1, 1, "reference", None),
    ("missing_kind", MissingKey, 9, 1, "plant.kind", None),
    (
        "pd_on_off_without_kd",
        MissingKey,
        12,
        1,
        "controller.kd",
        None,
    ),
    (
        "robot_masses_length",
        WrongLength,
        11,
        16,
        "plant.robot_masses",
        None,
    ),
    ("gains_length", WrongLength, 11, 9, "controller.gains", None),
    (
        "negative_robot_mass",
        OutOfRange,
        11,
        23,
        "plant.robot_masses[1]",
        None,
    ),
    (
        "zero_body_mass",
        OutOfRange,
        11,
        13,
        "plant.body_mass",
        None,
    ),
    ("zero_reach", OutOfRange, 11, 9, "plant.reach", None),
    ("zero_force", OutOfRange, 10, 9, "thrusters.force", None),
    ("negative_duration", OutOfRange, 3, 12, "duration", None),
    (
        "negative_sample_period",
        OutOfRange,
        11,
        17,
        "controller.sample_period",
        None,
    ),
    (
        "negative_hysteresis",
        OutOfRange,
        10,
        14,
        "thrusters.hysteresis",
        None,
    ),
    (
        "negative_min_on_time",
        OutOfRange,
        10,
        15,
        "thrusters.min_on_time",
        None,
    ),
    ("negative_lag", OutOfRange, 10, 13, "thrusters.lag[1]", None),
    (
        "negative_noise_variance",
        OutOfRange,
        14,
        27,
        "sensor.velocity_noise_variance",
        None,
    ),
    (
        "efficiency_above_one",
        OutOfRange,
        11,
        32,
        "controller.manipulator_efficiency[1]",
        None,
    ),
    (
        "efficiency_zero",
        OutOfRange,
        11,
        27,
        "controller.manipulator_efficiency[0]",
        None,
    ),
    (
        "mass_error_minus_100_percent",
        OutOfRange,
        11,
        16,
        "controller.mass_errors[0]",
        None,
    ),
    ("infinite_force", NotFinite, 10, 9, "thrusters.force", None),
    ("nan_gain", NotFinite, 11, 15, "controller.gains[1]", None),
    ("rtol_too_small", OutOfRange, 10, 8, "solver.rtol", None),
    ("atol_zero", OutOfRange, 10, 8, "solver.atol", None),
    (
        "zeno_max_jumps_zero",
        OutOfRange,
        10,
        18,
        "solver.zeno_max_jumps",
        None,
    ),
    (
        "sample_period_below_zeno_window",
        Conflict,
        11,
        17,
        "controller.sample_period",
        None,
    ),
    ("output_rows_too_many", Conflict, 10, 8, "output.step", None),
    (
        "settling_band_zero",
        OutOfRange,
        10,
        17,
        "output.settling_band",
        None,
    ),
    (
        "noise_without_sampling",
        Conflict,
        10,
        27,
        "sensor.velocity_noise_variance",
        None,
    ),
    (
        "hysteresis_not_below_trigger",
        Conflict,
        11,
        14,
        "thrusters.hysteresis",
        None,
    ),
    (
        "rigid_body_backstepping",
        Conflict,
        13,
        8,
        "controller.kind",
        None,
    ),
    (
        "pd_on_off_free_flyers",
        Conflict,
        10,
        8,
        "controller.kind",
        None,
    ),
    (
        "initial_distance_beyond_reach",
        Conflict,
        11,
        6,
        "initial.x1",
        None,
    ),
    (
        "initial_distance_negative",
        Conflict,
        10,
        6,
        "initial.x2",
        None,
    ),
    (
        "robot_initial_on_rigid_body",
        Conflict,
        18,
        6,
        "initial.x1",
        None,
    ),
    (
        "sample_period_longer_than_run",
        Conflict,
        11,
        17,
        "controller.sample_period",
        None,
    ),
    ("array_too_long", WrongLength, 10, 7, "thrusters.lag", None),
    (
        "array_too_long_in_tagged_section",
        WrongLength,
        11,
        15,
        "controller.mass_errors",
        None,
    ),
    ("section_as_array", WrongType, 2, 13, "thrusters", None),
    ("tagged_section_as_array", WrongType, 2, 9, "plant", None),
    ("name_parent_dir", OutOfRange, 2, 8, "name", None),
    ("duplicate_table", Syntax, 12, 2, "thrusters", None),
    ("invalid_utf8", Syntax, 10, 19, "thrusters.force", None),
    (
        "samples_exceed_max_steps",
        Conflict,
        11,
        17,
        "controller.sample_period",
        None,
    ),
    (
        "h_max_exceeds_max_steps",
        Conflict,
        10,
        9,
        "solver.h_max",
        None,
    ),
];

#[test]
fn every_bad_fixture_is_in_the_table_and_vice_versa() {
    let on_disk: BTreeSet<String> = common::toml_files("tests/fixtures/bad")
        .iter()
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    let in_table: BTreeSet<String> = EXPECTED.iter().map(|e| e.0.to_owned()).collect();
    assert_eq!(in_table.len(), EXPECTED.len(), "duplicate rows in EXPECTED");
    assert_eq!(on_disk, in_table);
}

#[test]
fn every_bad_fixture_starts_with_a_comment_saying_what_is_wrong() {
    for path in common::toml_files("tests/fixtures/bad") {
        let src = String::from_utf8_lossy(&std::fs::read(&path).unwrap()).into_owned();
        let first = src.lines().next().unwrap_or("");
        assert!(
            first.starts_with("# BAD: ") && first.len() > 12,
            "{}: first line {first:?}",
            path.display()
        );
    }
}

#[test]
fn every_bad_fixture_is_rejected_at_the_expected_place() {
    let dir = common::workspace_root().join("tests/fixtures/bad");
    let mut failures = Vec::new();
    for &(stem, class, line, column, path, suggestion) in EXPECTED {
        let file = dir.join(format!("{stem}.toml"));
        let err = match Scenario::from_path(&file) {
            Ok(_) => {
                failures.push(format!("{stem}: accepted"));
                continue;
            }
            Err(e) => e,
        };
        let got = (
            err.class(),
            err.line(),
            err.column(),
            err.path(),
            err.suggestion(),
        );
        let want = (class, Some(line), Some(column), Some(path), suggestion);
        if got != want {
            failures.push(format!("{stem}: got {got:?}, want {want:?}\n    {err}"));
            continue;
        }
        let invalid = err.invalid().unwrap();
        let text = err.to_string();
        // The message names the file, the position and the key path.
        let prefix = format!("{}:{line}:{column}: ", file.display());
        if !text.starts_with(&prefix) || !invalid.message.contains(path) {
            failures.push(format!(
                "{stem}: message {text:?} lacks {prefix:?} or `{path}`"
            ));
        }
        if invalid.allowed.is_empty() {
            failures.push(format!("{stem}: says nothing about what is allowed"));
        }
        // The labelled span lies on the reported line (of the text as shown: bytes that are
        // not UTF-8 as U+FFFD).
        let src = String::from_utf8_lossy(&std::fs::read(&file).unwrap()).into_owned();
        let start = invalid.location.span.start;
        let line_of_span = src[..start].matches('\n').count() + 1;
        if line_of_span != line {
            failures.push(format!("{stem}: span starts on line {line_of_span}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_error_class_is_exercised_by_a_fixture() {
    let classes: BTreeSet<String> = EXPECTED.iter().map(|e| e.1.name().to_owned()).collect();
    for class in [
        Syntax,
        UnknownKey,
        UnknownVariant,
        WrongType,
        MissingKey,
        WrongLength,
        NotFinite,
        OutOfRange,
        Conflict,
    ] {
        assert!(classes.contains(class.name()), "no fixture for {class}");
    }
}
