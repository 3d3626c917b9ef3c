//! One run: `oosim_scenario::run::simulate` into memory with the GIL released, the rows
//! handed to Python as columns (raw little-endian `f64` buffers that numpy wraps without a
//! copy per value), and `run_to_dir` for the CLI's files.

use std::path::PathBuf;

use oosim_scenario::config::PlantConfig;
use oosim_scenario::run::{self, MemorySink, RunOptions, Summary};
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use crate::convert::json_to_py;
use crate::errors::Fields;
use crate::scenario::PyScenario;

/// Trajectory columns of a run of free flyers, as in trajectory.csv.
const TRAJ_FREE_FLYERS: &[&str] = &[
    "t", "x0", "v0", "x1", "v1", "x2", "v2", "x_des", "e0", "d1", "d2", "u1", "u2", "u10", "u02",
];
/// Trajectory columns of a run of the rigid body.
const TRAJ_RIGID: &[&str] = &["t", "x", "v", "x_des", "e0", "u1", "u2"];
/// Numeric event columns (after `kind` and `actuator`) of free flyers.
const EVENT_FREE_FLYERS: &[&str] = &["t", "value", "x0", "v0", "x1", "v1", "x2", "v2"];
/// Numeric event columns of the rigid body.
const EVENT_RIGID: &[&str] = &["t", "value", "x", "v"];

/// Columns stored one after the other (column-major), each `rows` long.
struct Columns {
    names: &'static [&'static str],
    data: Vec<f64>,
    rows: usize,
}

impl Columns {
    fn new(names: &'static [&'static str], rows: usize) -> Self {
        Self {
            names,
            data: vec![0.0; names.len() * rows],
            rows,
        }
    }

    fn set(&mut self, col: usize, row: usize, v: f64) {
        self.data[col * self.rows + row] = v;
    }

    fn to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("names", self.names.to_vec())?;
        d.set_item("rows", self.rows)?;
        let bytes: Vec<u8> = self.data.iter().flat_map(|v| v.to_le_bytes()).collect();
        d.set_item("data", PyBytes::new(py, &bytes))?;
        Ok(d)
    }
}

fn trajectory_columns(sink: &MemorySink, free_flyers: bool) -> Columns {
    let names = if free_flyers {
        TRAJ_FREE_FLYERS
    } else {
        TRAJ_RIGID
    };
    let mut c = Columns::new(names, sink.trajectory.len());
    for (i, r) in sink.trajectory.iter().enumerate() {
        let s = &r.signals;
        let mut col = 0;
        let mut push = |v: f64| {
            c.set(col, i, v);
            col += 1;
        };
        push(r.t);
        r.state.iter().for_each(|&v| push(v));
        push(s.x_des);
        push(s.e0);
        if free_flyers {
            push(s.distances[0]);
            push(s.distances[1]);
        }
        push(s.thrust[0]);
        push(s.thrust[1]);
        if free_flyers {
            push(s.manipulators[0]);
            push(s.manipulators[1]);
        }
    }
    c
}

fn event_columns(
    sink: &MemorySink,
    free_flyers: bool,
) -> (Columns, Vec<&'static str>, Vec<&'static str>) {
    let names = if free_flyers {
        EVENT_FREE_FLYERS
    } else {
        EVENT_RIGID
    };
    let mut c = Columns::new(names, sink.events.len());
    let mut kinds = Vec::with_capacity(sink.events.len());
    let mut actuators = Vec::with_capacity(sink.events.len());
    for (i, r) in sink.events.iter().enumerate() {
        c.set(0, i, r.t);
        c.set(1, i, r.value);
        for (k, &v) in r.state.iter().enumerate() {
            c.set(2 + k, i, v);
        }
        kinds.push(r.kind.name());
        actuators.push(r.actuator);
    }
    (c, kinds, actuators)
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
    let (result, traj, (events, kinds, actuators)) = py
        .detach(|| {
            let mut sink = MemorySink::default();
            run::simulate(sc, options, &mut sink).map(|r| {
                (
                    r,
                    trajectory_columns(&sink, free_flyers),
                    event_columns(&sink, free_flyers),
                )
            })
        })
        .map_err(|e| assemble_error(scenario, e))?;
    let d = PyDict::new(py);
    d.set_item("summary", summary_dict(py, &result.summary)?)?;
    d.set_item("failure", result.failure.map(|f| f.to_string()))?;
    d.set_item("free_flyers", free_flyers)?;
    d.set_item("trajectory", traj.to_py(py)?)?;
    let ev = events.to_py(py)?;
    ev.set_item("kind", kinds)?;
    ev.set_item("actuator", actuators)?;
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
    match py.detach(|| run::run_to_dir(sc, &dir, options)) {
        Ok((result, files)) => Ok((
            summary_dict(py, &result.summary)?,
            result.failure.map(|f| f.to_string()),
            vec![files.events, files.trajectory, files.summary],
        )),
        Err(e @ run::RunError::Assemble(_)) => Err(assemble_error(scenario, e)),
        Err(e) => Err(PyOSError::new_err(e.to_string())),
    }
}
