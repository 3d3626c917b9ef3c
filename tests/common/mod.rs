//! Helpers shared by the command-line tests (`tests/cli_*.rs`): the binary, the workspace
//! root, fresh output directories.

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
