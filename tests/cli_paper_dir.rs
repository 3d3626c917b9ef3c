//! `oosim paper` started where there is no scenarios/paper (outside the repository), or with
//! a `--scenarios` directory that does not exist: one clear message naming `--scenarios`,
//! exit status 2, nothing written.

use std::process::Command;

mod common;

use common::{fresh_dir, BIN};

#[test]
fn paper_outside_the_repository_says_how_to_point_it_at_the_scenarios() {
    let cwd = fresh_dir("cli_paper_dir", "outside");
    std::fs::create_dir_all(&cwd).unwrap();
    let run = |args: &[&str]| {
        Command::new(BIN)
            .args(args)
            .current_dir(&cwd)
            .env("NO_COLOR", "1")
            .output()
            .unwrap()
    };
    let out = run(&["paper", "--quiet"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("scenarios/paper") && err.contains("`--scenarios DIR`"),
        "{err}"
    );
    assert!(!err.contains("No such file or directory"), "{err}");
    let out = run(&["paper", "--scenarios", "nowhere", "--quiet"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("the scenario directory nowhere does not exist"),
        "{err}"
    );
    // Nothing written.
    assert_eq!(std::fs::read_dir(&cwd).unwrap().count(), 0);
    std::fs::remove_dir_all(&cwd).unwrap();
}
