//! One run: `oosim_scenario::run::simulate` into memory with the GIL released, the rows
//! kept as columns (`crate::columns`) and handed to Python as raw bytes that numpy wraps
//! without a copy, and `run_to_dir` for the CLI's files; both stop on Ctrl-C.

use std::path::PathBuf;

use oosim_scenario::run::{self, MemorySink, RunOptions, Summary};
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::columns::{ColumnSink, Layout};
use crate::convert::json_to_py;
use crate::errors::Fields;
use crate::interrupt::Interrupt;
use crate::scenario::PyScenario;

/// The summary as a dict with the keys and `f64` values of summary.json.
pub fn summary_dict(py: Python<'_>, s: &Summary) -> PyResult<Py<PyAny>> {
    let json = serde_json::to_value(s)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    json_to_py(py, &json)
}

fn assemble_error(scenario: &PyScenario, e: impl std::fmt::Display) -> PyErr {
    let message = e.to_string();
    Fields {
        headline: format!("{}: {message}", scenario.file),
        file: Some(scenario.file.clone()),
        report: format!("{}: {message}", scenario.file),
        message,
        ..Fields::default()
    }
    .into_err()
}

/// Runs `scenario` into memory with the GIL released. Returns a dict: `summary`, `failure`
/// (the reason a run stopped part-way, or None), `trajectory` and `events` as columns
/// (`ColumnSink`'s tables). Ctrl-C stops the run within about 50 ms and raises
/// `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (scenario, stream = 0, reproducible = false))]
pub fn simulate<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    stream: u64,
    reproducible: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let options = RunOptions {
        stream,
        reproducible,
    };
    let sc = &scenario.scenario;
    let (result, sink) = py
        .detach(|| {
            let mut sink = ColumnSink::new(Layout::of(sc));
            run::simulate(sc, options, &mut sink).map(|r| (r, sink))
        })
        .map_err(|e| assemble_error(scenario, e))?;
    if let Some(e) = sink.interrupt.take() {
        return Err(e);
    }
    let mut result = result;
    result.summary.scenario_sha256 = scenario.provenance.scenario_sha256.clone();
    result.summary.warnings = scenario.provenance.warnings.clone();
    let d = PyDict::new(py);
    d.set_item("summary", summary_dict(py, &result.summary)?)?;
    d.set_item("failure", result.failure.map(|f| f.to_string()))?;
    d.set_item("trajectory", sink.trajectory_to_py(py)?)?;
    d.set_item("events", sink.events_to_py(py)?)?;
    Ok(d)
}

/// Runs `scenario` into `dir` exactly as `oosim run --out dir` does (events.csv,
/// trajectory.csv, summary.json, scenario.toml; `*.partial.csv` for a run that failed
/// part-way). Returns `(summary, failure, [events, trajectory, summary paths])`. Ctrl-C
/// stops the run within about 50 ms and raises `KeyboardInterrupt`, the temporary files
/// removed and the directory's earlier outputs left as they were.
#[pyfunction]
#[pyo3(signature = (scenario, dir, stream = 0, reproducible = false))]
pub fn run_to_dir(
    py: Python<'_>,
    scenario: &PyScenario,
    dir: PathBuf,
    stream: u64,
    reproducible: bool,
) -> PyResult<(Py<PyAny>, Option<String>, Vec<PathBuf>)> {
    let options = RunOptions {
        stream,
        reproducible,
    };
    let sc = &scenario.scenario;
    let (outcome, interrupt) = py.detach(|| {
        let interrupt = Interrupt::default();
        let outcome = run::run_to_dir_until(sc, &dir, options, &scenario.provenance, &|| {
            interrupt.poll()
        });
        (outcome, interrupt)
    });
    match outcome {
        Ok((result, files)) => Ok((
            summary_dict(py, &result.summary)?,
            result.failure.map(|f| f.to_string()),
            vec![files.events, files.trajectory, files.summary],
        )),
        Err(run::RunError::Interrupted) => Err(interrupt
            .take()
            .expect("only a signal handler's exception interrupts")),
        Err(e @ run::RunError::Assemble(_)) => Err(assemble_error(scenario, e)),
        Err(e) => Err(PyOSError::new_err(e.to_string())),
    }
}

/// The reference of the overhead benchmark (python/bench/overhead.py): the wall time (s) of
/// each of `repeats` calls of `oosim_scenario::run::simulate` from Rust, rows kept in a
/// `MemorySink` (`keep_rows`) or discarded (`NullSink`), with no Python object built.
#[pyfunction]
#[pyo3(signature = (scenario, repeats, keep_rows = true))]
pub fn rust_run_seconds(
    py: Python<'_>,
    scenario: &PyScenario,
    repeats: usize,
    keep_rows: bool,
) -> PyResult<Vec<f64>> {
    let sc = &scenario.scenario;
    py.detach(|| {
        (0..repeats)
            .map(|_| {
                let start = std::time::Instant::now();
                let r = if keep_rows {
                    let mut sink = MemorySink::default();
                    let r = run::simulate(sc, RunOptions::default(), &mut sink);
                    std::hint::black_box(&sink);
                    r
                } else {
                    run::simulate(sc, RunOptions::default(), &mut run::NullSink)
                };
                std::hint::black_box(&r);
                r.map(|_| start.elapsed().as_secs_f64())
            })
            .collect::<Result<Vec<f64>, _>>()
    })
    .map_err(|e| assemble_error(scenario, e))
}
