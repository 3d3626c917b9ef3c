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

// The classes behind the fixtures: every array, every section, every way out of `out/`,
// every kind of file that is not a regular one.

/// A minimal valid scenario (the default plant and controller).
const MINIMAL: &str =
    "name = \"t\"\nduration = 10.0\n[reference]\nkind = \"hold\"\nposition = 0.5\n";

/// The rigid body with on-off PD and a trapezoid: the other kinds of the tagged sections.
const RIGID: &str = "name = \"t\"\nduration = 10.0\n[plant]\nkind = \"rigid_body\"\n\
                     [controller]\nkind = \"pd_on_off\"\nkp = 100.0\nkd = 400.0\n\
                     [reference]\nkind = \"trapezoid\"\naccel = 0.01\nramp_time = 2.0\ncruise_time = 1.0\n";

/// The scenario's full value tree, defaults filled in, as the loader produced it.
fn tree(src: &str) -> toml::Table {
    let loaded = Scenario::from_toml_str(src, "base.toml").unwrap();
    toml::Table::try_from(&loaded.scenario).unwrap()
}

fn load_tree(t: &toml::Table) -> Result<oosim_scenario::Loaded, oosim_scenario::ScenarioError> {
    Scenario::from_toml_str(&toml::to_string(t).unwrap(), "edited.toml")
}

#[test]
fn every_array_of_the_schema_refuses_extra_elements_of_any_type() {
    let mut checked = Vec::new();
    for base in [MINIMAL, RIGID] {
        let t = tree(base);
        for (section, value) in &t {
            let toml::Value::Table(s) = value else {
                continue;
            };
            for (key, v) in s {
                let toml::Value::Array(a) = v else { continue };
                let path = format!("{section}.{key}");
                for extra in [toml::Value::String("x".into()), a[0].clone()] {
                    let mut edited = t.clone();
                    let mut longer = a.clone();
                    longer.push(extra);
                    edited[section.as_str()][key.as_str()] = toml::Value::Array(longer);
                    let err = load_tree(&edited).expect_err(&path);
                    assert_eq!(err.class(), WrongLength, "{path}: {err}");
                    assert_eq!(err.path(), Some(path.as_str()), "{err}");
                }
                checked.push(path);
            }
        }
    }
    // The arrays of both plants and controllers, and the thrusters' lags, were all reached.
    for p in [
        "thrusters.lag",
        "plant.robot_masses",
        "controller.gains",
        "controller.mass_errors",
        "controller.manipulator_efficiency",
    ] {
        assert!(
            checked.iter().any(|c| c == p),
            "{p} not reached: {checked:?}"
        );
    }
}

#[test]
fn every_section_written_as_an_array_is_refused_whatever_its_length() {
    let mut sections = 0;
    for base in [MINIMAL, RIGID] {
        let t = tree(base);
        for (section, value) in &t {
            if !value.is_table() {
                continue;
            }
            sections += 1;
            for n in [0usize, 2, 7] {
                let mut edited = t.clone();
                edited[section.as_str()] =
                    toml::Value::Array((1..=n).map(|i| toml::Value::Float(i as f64)).collect());
                let err = load_tree(&edited).expect_err(section);
                assert_eq!(err.class(), WrongType, "{section} with {n}: {err}");
                assert_eq!(err.path(), Some(section.as_str()), "{err}");
                assert!(err.to_string().contains("must be a table"), "{err}");
            }
        }
    }
    assert!(sections >= 16, "{sections}");
}

#[test]
fn names_that_leave_the_output_directory_are_refused() {
    let long = "n".repeat(256);
    for bad in [
        "..",
        ".",
        "",
        "  ",
        "../x",
        "a/b",
        "/abs",
        "a\\b",
        "a\tb",
        long.as_str(),
    ] {
        let src = MINIMAL.replace("name = \"t\"", &format!("name = {bad:?}"));
        let err = Scenario::from_toml_str(&src, "n.toml").expect_err(bad);
        assert_eq!(
            (err.class(), err.path()),
            (OutOfRange, Some("name")),
            "{bad:?}: {err}"
        );
    }
    for good in ["t", "a.b", "..a", "fig 5", &"n".repeat(255)] {
        let src = MINIMAL.replace("name = \"t\"", &format!("name = {good:?}"));
        assert!(Scenario::from_toml_str(&src, "n.toml").is_ok(), "{good:?}");
        assert_eq!(
            oosim_scenario::out_dir_under(std::path::Path::new("out"), good).unwrap(),
            std::path::Path::new("out").join(good)
        );
    }
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir =
        std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("bad_fixtures-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn read_error(path: &std::path::Path) -> String {
    match Scenario::from_path(path) {
        Err(e @ oosim_scenario::ScenarioError::Read { .. }) => e.to_string(),
        other => panic!("{}: {other:?}", path.display()),
    }
}

#[test]
fn only_regular_files_are_read() {
    let dir = scratch("irregular");
    assert!(read_error(&dir).contains("it is a directory, not a regular file"));
    #[cfg(unix)]
    {
        assert!(read_error(std::path::Path::new("/dev/null")).contains("a character device"));
        let fifo = dir.join("fifo.toml");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            // No writer: opening it would block forever; it must be refused unopened.
            assert!(read_error(&fifo).contains("a FIFO (named pipe)"));
        }
    }
}

#[test]
fn files_above_the_size_limit_are_refused_before_parsing() {
    let dir = scratch("size");
    let limit = oosim_scenario::MAX_INPUT_BYTES as usize;
    // Exactly at the limit: read and parsed (a valid scenario padded with a comment).
    let mut at = MINIMAL.to_owned() + "#";
    at.push_str(&" ".repeat(limit - at.len() - 1));
    at.push('\n');
    assert_eq!(at.len(), limit);
    std::fs::write(dir.join("at.toml"), &at).unwrap();
    assert!(Scenario::from_path(&dir.join("at.toml")).is_ok());
    // One byte more, even of blanks: refused, with the limit named.
    at.push('\n');
    std::fs::write(dir.join("over.toml"), &at).unwrap();
    let text = read_error(&dir.join("over.toml"));
    assert!(
        text.contains(&format!(
            "{} bytes, more than the limit of {limit}",
            limit + 1
        )),
        "{text}"
    );
}

#[test]
fn invalid_utf8_is_located_by_line_and_character_column() {
    let mut third = "x = 1\n[thrusters]\nforce = \"\u{e9}\u{e9}"
        .as_bytes()
        .to_vec();
    third.extend_from_slice(b"\xc3\"\n"); // a truncated two-byte sequence
                                          // (bytes, line, column in characters, key path)
    let cases: [(Vec<u8>, usize, usize, &str); 3] = [
        (b"\xff".to_vec(), 1, 1, ""),
        (b"name = \"t\xe9\"\n".to_vec(), 1, 10, "name"),
        (third, 3, 12, "thrusters.force"),
    ];
    for (bytes, line, column, path) in cases {
        let err = Scenario::from_toml_bytes(&bytes, "u.toml").unwrap_err();
        assert_eq!(err.class(), Syntax);
        assert_eq!(
            (err.line(), err.column(), err.path()),
            (Some(line), Some(column), Some(path)),
            "{err}"
        );
        assert!(err.to_string().contains("invalid UTF-8"), "{err}");
    }
}

#[test]
fn duplicate_keys_and_table_headers_are_named() {
    let table = format!("{MINIMAL}[thrusters]\nforce = 60.0\n[thrusters]\ntrigger = 30.0\n");
    let err = Scenario::from_toml_str(&table, "d.toml").unwrap_err();
    assert_eq!((err.class(), err.path()), (Syntax, Some("thrusters")));
    assert!(
        err.to_string().contains("duplicate table `[thrusters]`"),
        "{err}"
    );
    assert!(err.to_string().contains("first on line 6"), "{err}");
    let key = format!("{MINIMAL}[thrusters]\nforce = 60.0\nforce = 61.0\n");
    let err = Scenario::from_toml_str(&key, "d.toml").unwrap_err();
    assert_eq!((err.class(), err.path()), (Syntax, Some("thrusters.force")));
    assert!(
        err.to_string().contains("duplicate key `thrusters.force`"),
        "{err}"
    );
    assert!(err.to_string().contains("first on line 7"), "{err}");
}

#[test]
fn work_beyond_max_steps_is_refused_up_front_and_raising_the_limit_allows_it() {
    // duration / sample_period samples and duration / h_max steps, each at least one step,
    // against solver.max_steps = 1000.
    let with = |extra: &str| format!("{MINIMAL}{extra}");
    let sampled = |p: f64, max: u64| {
        with(&format!(
            "[controller]\nkind = \"backstepping\"\nsample_period = {p:e}\n[solver]\nmax_steps = {max}\nzeno_window = 0.0\n"
        ))
    };
    assert!(Scenario::from_toml_str(&sampled(0.01, 1000), "s.toml").is_ok()); // 1000 samples
    let err = Scenario::from_toml_str(&sampled(0.0099, 1000), "s.toml").unwrap_err();
    assert_eq!(
        (err.class(), err.path()),
        (Conflict, Some("controller.sample_period"))
    );
    assert!(Scenario::from_toml_str(&sampled(0.0099, 2000), "s.toml").is_ok());
    let h = |h: f64, max: u64| with(&format!("[solver]\nh_max = {h:e}\nmax_steps = {max}\n"));
    assert!(Scenario::from_toml_str(&h(0.01, 1000), "h.toml").is_ok());
    let err = Scenario::from_toml_str(&h(0.0099, 1000), "h.toml").unwrap_err();
    assert_eq!((err.class(), err.path()), (Conflict, Some("solver.h_max")));
}

#[test]
fn settings_longer_than_the_run_warn_naming_their_key() {
    use oosim_scenario::WarningClass::*;
    let warnings = |extra: &str| {
        let src = format!("{MINIMAL}{extra}");
        Scenario::from_toml_str(&src, "w.toml")
            .unwrap()
            .warnings
            .into_iter()
            .map(|w| (w.class, w.location.path))
            .collect::<Vec<_>>()
    };
    // At the run's length: warned; just below: silent.
    assert_eq!(
        warnings("[thrusters]\nmin_on_time = 10.0\n"),
        [(MinOnTimeTooLong, "thrusters.min_on_time".to_owned())]
    );
    assert!(warnings("[thrusters]\nmin_on_time = 9.99\n").is_empty());
    assert_eq!(
        warnings("[thrusters]\nlag = [10.0, 0.0]\n"),
        [(LagTooLong, "thrusters.lag[0]".to_owned())]
    );
    assert_eq!(
        warnings("[thrusters]\nlag = [0.0, 12.0]\n"),
        [(LagTooLong, "thrusters.lag[1]".to_owned())]
    );
    assert!(warnings("[thrusters]\nlag = [9.9, 9.9]\n").is_empty());
    let trapezoid = |start: f64, cruise: f64| {
        let src = format!(
            "name = \"t\"\nduration = 10.0\n[reference]\nkind = \"trapezoid\"\naccel = 0.001\n\
             ramp_time = 2.0\ncruise_time = {cruise:?}\nstart = {start:?}\n"
        );
        Scenario::from_toml_str(&src, "r.toml")
            .unwrap()
            .warnings
            .into_iter()
            .map(|w| (w.class, w.location.path))
            .collect::<Vec<_>>()
    };
    assert_eq!(
        trapezoid(10.0, 0.0),
        [(ReferenceStartsAfterEnd, "reference.start".to_owned())]
    );
    // Ends at 1 + 4 + 5 = 10 s: exactly in time; 0.5 s more cruise is after the end.
    assert!(trapezoid(1.0, 5.0).is_empty());
    assert_eq!(
        trapezoid(1.0, 5.5),
        [(ReferenceEndsAfterRun, "reference".to_owned())]
    );
}
