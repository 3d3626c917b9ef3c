//! The warnings of `tests/fixtures/warnings/`: `oosim run` prints each (class, file, line,
//! column, key path) on stderr and the run goes on with status 0, also under `--quiet`.

mod common;

use common::{oosim, root, stderr};

/// A fresh, not yet existing directory for this suite.
fn fresh_dir(name: &str) -> std::path::PathBuf {
    common::fresh_dir("cli_warnings", name)
}

/// (file stem, warning class, line, column, key path)
const WARNINGS: &[(&str, &str, usize, usize, &str)] = &[
    (
        "trigger_above_force",
        "trigger_above_force",
        7,
        11,
        "thrusters.trigger",
    ),
    (
        "output_step_too_long",
        "output_step_too_long",
        10,
        8,
        "output.step",
    ),
    (
        "reference_too_fast",
        "reference_too_fast",
        7,
        9,
        "reference.accel",
    ),
    (
        "reference_starts_moving",
        "reference_starts_moving",
        5,
        1,
        "reference",
    ),
    (
        "min_on_time_too_long",
        "min_on_time_too_long",
        10,
        15,
        "thrusters.min_on_time",
    ),
    ("lag_too_long", "lag_too_long", 10, 13, "thrusters.lag[1]"),
    (
        "reference_starts_after_end",
        "reference_starts_after_end",
        10,
        9,
        "reference.start",
    ),
    (
        "reference_ends_after_run",
        "reference_ends_after_run",
        5,
        1,
        "reference",
    ),
];

#[test]
fn warnings_print_and_the_run_goes_on() {
    let on_disk = std::fs::read_dir(root().join("tests/fixtures/warnings"))
        .unwrap()
        .count();
    assert_eq!(
        on_disk,
        WARNINGS.len(),
        "a warning fixture is not in WARNINGS"
    );
    let mut problems = Vec::new();
    for &(stem, class, line, column, path) in WARNINGS {
        let file = format!("tests/fixtures/warnings/{stem}.toml");
        let out = fresh_dir(&format!("warn-{stem}"));
        let o = oosim(&["run", &file, "--out", out.to_str().unwrap()]);
        let text = stderr(&o);
        if o.status.code() != Some(0) {
            problems.push(format!("{stem}: exit {:?}\n{text}", o.status.code()));
        }
        for s in [
            format!("{file}:{line}:{column}: warning: `{path}`"),
            format!("oosim::scenario::warning::{class}"),
        ] {
            if !text.contains(&s) {
                problems.push(format!("{stem}: no {s:?} in\n{text}"));
            }
        }
        for f in ["events.csv", "trajectory.csv", "summary.json"] {
            if !out.join(f).is_file() {
                problems.push(format!("{stem}: no {f}"));
            }
        }
        let summary = std::fs::read_to_string(out.join("summary.json")).unwrap_or_default();
        if !summary.contains("\"status\": \"ok\"") {
            problems.push(format!("{stem}: summary {summary}"));
        }
        // validate prints the same warning and succeeds.
        let v = oosim(&["validate", &file]);
        if v.status.code() != Some(0) || !stderr(&v).contains(&format!("{file}:{line}:{column}")) {
            problems.push(format!("{stem}: validate {:?} {}", v.status, stderr(&v)));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn quiet_runs_still_print_warnings() {
    let out = fresh_dir("quiet");
    let o = oosim(&[
        "run",
        "-q",
        "tests/fixtures/warnings/trigger_above_force.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0));
    assert!(o.stdout.is_empty());
    assert!(stderr(&o).contains("warning: `thrusters.trigger`"));
}

/// The warning examples of docs/faults.md are the binary's output: every line
/// `STEM.toml:LINE:COLUMN: warning: ...` of the docs whose `STEM.toml` is a fixture of
/// `tests/fixtures/warnings/` is, to the letter, the headline `oosim validate` prints for it.
#[test]
fn the_warning_examples_of_the_docs_are_what_oosim_prints() {
    let docs = std::fs::read_to_string(root().join("docs/faults.md")).unwrap();
    let fixtures = root().join("tests/fixtures/warnings");
    let mut checked = 0;
    let mut problems = Vec::new();
    for (i, line) in docs.lines().enumerate() {
        let Some((stem, _)) = line.split_once(".toml:") else {
            continue;
        };
        let plain = !stem.is_empty() && stem.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !plain
            || !line.contains(": warning: ")
            || !fixtures.join(format!("{stem}.toml")).is_file()
        {
            continue;
        }
        let file = format!("tests/fixtures/warnings/{stem}.toml");
        let printed = stderr(&oosim(&["validate", &file]));
        if !printed.lines().any(|l| {
            l.trim_start().trim_start_matches("⚠ ") == format!("tests/fixtures/warnings/{line}")
        }) {
            problems.push(format!(
                "docs/faults.md:{}: {line:?} is not printed; oosim printed\n{printed}",
                i + 1
            ));
        }
        checked += 1;
    }
    assert!(
        checked >= 4,
        "only {checked} warning examples found in docs/faults.md"
    );
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
