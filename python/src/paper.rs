//! `oosim.paper`: the paper report, as `oosim paper` makes it.

use std::path::{Path, PathBuf};

use oosim_scenario::Scenario;
use pyo3::exceptions::{PyOSError, PyRuntimeError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::scenario_error;

/// Every `*.toml` of `dir`, in name order, loaded; the first error raised.
fn load_dir(dir: &Path) -> PyResult<Vec<Scenario>> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| PyOSError::new_err(format!("reading {}: {e}", dir.display())))?;
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    if paths.is_empty() {
        return Err(PyOSError::new_err(format!(
            "no scenario (*.toml) in {}",
            dir.display()
        )));
    }
    paths
        .iter()
        .map(|p| {
            Scenario::from_path(p)
                .map(|l| l.scenario)
                .map_err(|e| scenario_error(&e))
        })
        .collect()
}

/// Runs every scenario of `scenarios` (and the report's variants) with the GIL released and
/// writes `report.md` and `report.html` into `out`. Returns a dict: `markdown`, `html` (the
/// paths), `runs` (how many), `failed` (labels of runs that failed part-way).
#[pyfunction]
#[pyo3(signature = (out = PathBuf::from("report"), scenarios = PathBuf::from("scenarios/paper")))]
pub fn paper<'py>(
    py: Python<'py>,
    out: PathBuf,
    scenarios: PathBuf,
) -> PyResult<Bound<'py, PyDict>> {
    let loaded = load_dir(&scenarios)?;
    let report = py
        .detach(|| oosim_report::paper::paper(&loaded, &|_| {}))
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let [md, html] = py
        .detach(|| report.document.write(&out))
        .map_err(|e| PyOSError::new_err(e.to_string()))?;
    let d = PyDict::new(py);
    d.set_item("markdown", md)?;
    d.set_item("html", html)?;
    d.set_item("runs", report.runs.len())?;
    d.set_item("failed", report.failed)?;
    Ok(d)
}
