//! One run: `oosim_scenario::run::simulate` into memory with the GIL released, the rows
//! kept as columns and handed to Python as raw little-endian `f64` bytes that numpy wraps
//! without a copy, and `run_to_dir` for the CLI's files.

use std::cell::{Cell, RefCell};
use std::io;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use oosim_scenario::config::PlantConfig;
use oosim_scenario::run::{self, EventRow, MemorySink, RunOptions, Sink, Summary, TrajectoryRow};
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use crate::convert::json_to_py;
use crate::errors::Fields;
use crate::scenario::PyScenario;

/// Trajectory columns of a run of free flyers, as in trajectory.csv.
const TRAJ_FREE_FLYERS: &[&str] = &[
    "t", "x0", "v0", "x1", "v1", "x2", "v2", "x_des", "e0", "d1", "d2", "c1", "c2", "u1", "u2",
    "u10", "u02",
];
/// Trajectory columns of a run of the rigid body.
const TRAJ_RIGID: &[&str] = &["t", "x", "v", "x_des", "e0", "c1", "c2", "u1", "u2"];
/// Numeric event columns (after `kind` and `actuator`) of free flyers.
const EVENT_FREE_FLYERS: &[&str] = &["t", "value", "x0", "v0", "x1", "v1", "x2", "v2"];
/// Numeric event columns of the rigid body.
const EVENT_RIGID: &[&str] = &["t", "value", "x", "v"];

/// How often (wall time) a run looks for a pending Ctrl-C.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Ctrl-C during a run with the GIL released: after an accepted step, once every
/// [`SIGNAL_POLL`], the GIL is taken for `check_signals`; the exception a signal handler
/// raised (`KeyboardInterrupt` for Ctrl-C) is kept and stops the run, and [`simulate`]
/// raises it once the integrator has returned.
#[derive(Default)]
struct Interrupt {
    next: Cell<Option<Instant>>,
    error: RefCell<Option<PyErr>>,
}

impl Interrupt {
    /// Whether the run should stop: a signal handler raised (now or earlier).
    fn poll(&self) -> bool {
        if self.error.borrow().is_some() {
            return true;
        }
        let now = Instant::now();
        if self.next.get().is_some_and(|next| now < next) {
            return false;
        }
        self.next.set(Some(now + SIGNAL_POLL));
        match Python::attach(|py| py.check_signals()) {
            Ok(()) => false,
            Err(e) => {
                *self.error.borrow_mut() = Some(e);
                true
            }
        }
    }
}

/// A [`Sink`] that keeps the rows as columns, ready for numpy: one `Vec<f64>` per numeric
/// column (no allocation per row), the event kinds and actuators as static strings.
struct ColumnSink {
    free_flyers: bool,
    trajectory: Vec<Vec<f64>>,
    events: Vec<Vec<f64>>,
    kinds: Vec<&'static str>,
    actuators: Vec<&'static str>,
    interrupt: Interrupt,
}

impl ColumnSink {
    fn new(free_flyers: bool) -> Self {
        let (traj, ev) = if free_flyers {
            (TRAJ_FREE_FLYERS, EVENT_FREE_FLYERS)
        } else {
            (TRAJ_RIGID, EVENT_RIGID)
        };
        Self {
            free_flyers,
            trajectory: vec![Vec::new(); traj.len()],
            events: vec![Vec::new(); ev.len()],
            kinds: Vec::new(),
            actuators: Vec::new(),
            interrupt: Interrupt::default(),
        }
    }
}

impl Sink for ColumnSink {
    fn trajectory(&mut self, r: &TrajectoryRow) -> io::Result<()> {
        let s = &r.signals;
        let mut cols = self.trajectory.iter_mut();
        let mut push = |v: f64| cols.next().expect("one column per value").push(v);
        push(r.t);
        r.state.iter().for_each(|&v| push(v));
        push(s.x_des);
        push(s.e0);
        if self.free_flyers {
            push(s.distances[0]);
            push(s.distances[1]);
        }
        push(s.commands[0]);
        push(s.commands[1]);
        push(s.thrust[0]);
        push(s.thrust[1]);
        if self.free_flyers {
            push(s.manipulators[0]);
            push(s.manipulators[1]);
        }
        Ok(())
    }

    fn event(&mut self, r: &EventRow) -> io::Result<()> {
        self.events[0].push(r.t);
        self.events[1].push(r.value);
        for (col, &v) in self.events[2..].iter_mut().zip(&r.state) {
            col.push(v);
        }
        self.kinds.push(r.kind.name());
        self.actuators.push(r.actuator);
        Ok(())
    }

    fn should_stop(&self) -> bool {
        self.interrupt.poll()
    }

    fn stop_reason(&self) -> Option<String> {
        self.interrupt
            .error
            .borrow()
            .as_ref()
            .map(|_| "interrupted (Ctrl-C)".to_owned())
    }
}

/// Columns as a dict for Python: `names`, `rows`, and `data`, the columns one after the
/// other as little-endian `f64` bytes.
fn columns_to_py<'py>(
    py: Python<'py>,
    names: &[&str],
    cols: &[Vec<f64>],
) -> PyResult<Bound<'py, PyDict>> {
    let rows = cols.first().map_or(0, Vec::len);
    let d = PyDict::new(py);
    d.set_item("names", names.to_vec())?;
    d.set_item("rows", rows)?;
    let bytes = PyBytes::new_with(py, 8 * rows * cols.len(), |buf| {
        for (chunk, v) in buf.chunks_exact_mut(8).zip(cols.iter().flatten()) {
            chunk.copy_from_slice(&v.to_le_bytes());
        }
        Ok(())
    })?;
    d.set_item("data", bytes)?;
    Ok(d)
}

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
/// (the reason a run stopped part-way, or None), `trajectory` and `events` as columns.
/// Ctrl-C stops the run within about [`SIGNAL_POLL`] and raises `KeyboardInterrupt`.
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
    let free_flyers = matches!(sc.plant, PlantConfig::FreeFlyers(_));
    let (result, sink) = py
        .detach(|| {
            let mut sink = ColumnSink::new(free_flyers);
            run::simulate(sc, options, &mut sink).map(|r| (r, sink))
        })
        .map_err(|e| assemble_error(scenario, e))?;
    if let Some(e) = sink.interrupt.error.take() {
        return Err(e);
    }
    let mut result = result;
    result.summary.scenario_sha256 = scenario.provenance.scenario_sha256.clone();
    result.summary.warnings = scenario.provenance.warnings.clone();
    let (traj_names, event_names) = if free_flyers {
        (TRAJ_FREE_FLYERS, EVENT_FREE_FLYERS)
    } else {
        (TRAJ_RIGID, EVENT_RIGID)
    };
    let d = PyDict::new(py);
    d.set_item("summary", summary_dict(py, &result.summary)?)?;
    d.set_item("failure", result.failure.map(|f| f.to_string()))?;
    d.set_item("free_flyers", free_flyers)?;
    d.set_item(
        "trajectory",
        columns_to_py(py, traj_names, &sink.trajectory)?,
    )?;
    let ev = columns_to_py(py, event_names, &sink.events)?;
    ev.set_item("kind", sink.kinds)?;
    ev.set_item("actuator", sink.actuators)?;
    d.set_item("events", ev)?;
    Ok(d)
}

/// Runs `scenario` into `dir` exactly as `oosim run --out dir` does (events.csv,
/// trajectory.csv, summary.json; `*.partial.csv` for a run that failed part-way). Returns
/// `(summary, failure, [events, trajectory, summary paths])`.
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
    match py.detach(|| run::run_to_dir_with(sc, &dir, options, &scenario.provenance)) {
        Ok((result, files)) => Ok((
            summary_dict(py, &result.summary)?,
            result.failure.map(|f| f.to_string()),
            vec![files.events, files.trajectory, files.summary],
        )),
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
