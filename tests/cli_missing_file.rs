//! A scenario or sweep file that does not exist: the operating system's reason is printed
//! once (the headline quotes it; no second `╰─▶` line repeats it), with exit status 2.

mod common;

use common::{fresh_dir, oosim};

fn check(args: &[&str], headline: &str) {
    let out = oosim(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(headline), "{args:?}: {err}");
    assert_eq!(
        err.matches("No such file or directory").count(),
        1,
        "{args:?}: the reason appears once: {err}"
    );
}

#[test]
fn run_on_a_missing_file_prints_the_reason_once_and_writes_nothing() {
    let dir = fresh_dir("missing", "run");
    check(
        &[
            "run",
            "no/such/scenario.toml",
            "--out",
            dir.to_str().unwrap(),
        ],
        "cannot read scenario file `no/such/scenario.toml`: No such file or directory",
    );
    assert!(
        !dir.exists(),
        "no output directory for a file that cannot be read"
    );
}

#[test]
fn validate_on_a_missing_file_prints_the_reason_once() {
    check(
        &["validate", "no/such/scenario.toml"],
        "cannot read scenario file `no/such/scenario.toml`",
    );
}

#[test]
fn sweep_on_a_missing_file_prints_the_reason_once() {
    check(
        &["sweep", "no/such/sweep.toml"],
        "cannot read `no/such/sweep.toml`: No such file or directory",
    );
}
