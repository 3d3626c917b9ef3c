//! Paths shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// The workspace root (two levels above this crate).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Every `.toml` file under `dir` (relative to the workspace root), recursively, sorted.
pub fn toml_files(dir: &str) -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in
            std::fs::read_dir(dir).unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()))
        {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "toml") {
                out.push(path);
            }
        }
    }
    let mut out = Vec::new();
    walk(&workspace_root().join(dir), &mut out);
    out.sort();
    out
}

/// Every one-dimensional scenario file under `scenarios/`: all `.toml` files except the sweep
/// files of `scenarios/sweeps/` (`oosim sweep`) and the planar files of `scenarios/planar/`
/// (`tests/planar_*.rs`), which have schemas of their own.
pub fn scenario_files() -> Vec<PathBuf> {
    let sweeps = workspace_root().join("scenarios/sweeps");
    let planar = workspace_root().join("scenarios/planar");
    toml_files("scenarios")
        .into_iter()
        .filter(|p| !p.starts_with(&sweeps) && !p.starts_with(&planar))
        .collect()
}
