//! Helpers shared by the command-line tests (`tests/cli_*.rs`): the binary, the workspace
//! root, fresh output directories, and reading what a run printed and wrote.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `oosim` binary cargo built for these tests.
pub const BIN: &str = env!("CARGO_BIN_EXE_oosim");

/// The workspace root (scenario paths in the tests are relative to it).
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh, not yet existing directory `<suite>-<name>` under cargo's temporary directory for
/// tests.
pub fn fresh_dir(suite: &str, name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{suite}-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Runs the binary from the workspace root with colour disabled, as a user would ask for it.
pub fn oosim(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(root())
        .env("NO_COLOR", "1")
        .output()
        .expect("oosim runs")
}

/// The files a finished run leaves in its output directory, in name order.
pub const FINISHED_FILES: [&str; 4] = [
    "events.csv",
    "scenario.toml",
    "summary.json",
    "trajectory.csv",
];

/// The files a run that failed part-way leaves in its output directory, in name order.
pub const FAILED_FILES: [&str; 4] = [
    "events.partial.csv",
    "scenario.toml",
    "summary.json",
    "trajectory.partial.csv",
];

/// What the binary printed on standard error (panics unless it is UTF-8).
pub fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).expect("stderr is UTF-8")
}

/// The names of the entries of `dir`, sorted; none where `dir` does not exist.
pub fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

/// The `summary.json` a run wrote into `dir`, parsed.
pub fn summary_json(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    serde_json::from_str(&text).expect("summary.json is JSON")
}
