//! Sweeps from Python: a sweep file loaded once with the texts of its base scenarios kept, so
//! that a worker on another machine can rebuild the identical plan from those texts alone
//! (`SweepPlan.from_sources`), and batches of runs executed through
//! `oosim_report::sweep::run_one` on a rayon pool, with the GIL released and Ctrl-C honoured
//! between runs. Rows and runs.csv text are those of `oosim sweep`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex};

use oosim_report::sweep::{header, run_one, Sweep, SweepError};
use pyo3::exceptions::{PyIndexError, PyRuntimeError};
use pyo3::prelude::*;
use rayon::prelude::*;

use crate::errors::sweep_error;
use crate::interrupt::SIGNAL_POLL;

/// A loaded sweep: its plan, and the texts it was made of.
#[pyclass(module = "oosim._oosim", frozen)]
pub struct SweepPlan {
    sweep: Sweep,
    /// The sweep file's name as given.
    file: String,
    /// The sweep file's text.
    text: String,
    /// Each base as written in the sweep file -> (its resolved path, its text).
    bases: BTreeMap<String, (String, String)>,
}

impl SweepPlan {
    fn build(
        file: &str,
        text: &str,
        mut read: impl FnMut(&str) -> Result<(PathBuf, String), SweepError>,
    ) -> PyResult<Self> {
        let mut bases = BTreeMap::new();
        let sweep = Sweep::from_toml_str(text, Path::new(file), |p| {
            let (path, body) = read(p)?;
            bases.insert(p.to_owned(), (path.display().to_string(), body.clone()));
            Ok((path, body))
        })
        .map_err(|e| sweep_error(&e))?;
        Ok(Self {
            sweep,
            file: file.to_owned(),
            text: text.to_owned(),
            bases,
        })
    }
}

#[pymethods]
impl SweepPlan {
    /// Reads and checks the sweep file at `path` and its base scenarios (relative to it).
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path).map_err(|source| {
            sweep_error(&SweepError::Read {
                path: path.clone(),
                source,
            })
        })?;
        let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
        Self::build(&path.display().to_string(), &text, |p| {
            let full = dir.join(p);
            std::fs::read_to_string(&full)
                .map(|t| (full.clone(), t))
                .map_err(|source| SweepError::Read { path: full, source })
        })
    }

    /// Sweep TOML text whose base paths are relative to `base_dir`; `name` names it in
    /// messages (and is the sweep's default name).
    #[staticmethod]
    #[pyo3(signature = (text, name = "sweep.toml", base_dir = PathBuf::from(".")))]
    fn from_toml(text: &str, name: &str, base_dir: PathBuf) -> PyResult<Self> {
        Self::build(name, text, |p| {
            let full = base_dir.join(p);
            std::fs::read_to_string(&full)
                .map(|t| (full.clone(), t))
                .map_err(|source| SweepError::Read { path: full, source })
        })
    }

    /// The plan rebuilt from `sources()`, reading no file: the same runs, bit for bit.
    #[staticmethod]
    fn from_sources(
        file: &str,
        text: &str,
        bases: BTreeMap<String, (String, String)>,
    ) -> PyResult<Self> {
        Self::build(file, text, |p| match bases.get(p) {
            Some((path, body)) => Ok((PathBuf::from(path), body.clone())),
            None => Err(SweepError::Read {
                path: PathBuf::from(p),
                source: std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    "not among the sources shipped with the sweep",
                ),
            }),
        })
    }

    /// `(file, text, bases)`: everything `from_sources` needs, as plain strings.
    fn sources(&self) -> (String, String, BTreeMap<String, (String, String)>) {
        (self.file.clone(), self.text.clone(), self.bases.clone())
    }

    /// The sweep's name.
    #[getter]
    fn name(&self) -> String {
        self.sweep.name.clone()
    }

    /// Number of runs (samples times bases).
    #[getter]
    fn runs(&self) -> u64 {
        self.sweep.runs()
    }

    /// The fingerprint of the sweep file and its bases (as in sweep.json).
    #[getter]
    fn fingerprint(&self) -> String {
        self.sweep.fingerprint.clone()
    }

    /// The columns of runs.csv.
    fn header(&self) -> Vec<String> {
        header(&self.sweep)
    }

    /// The scenario TOML of run `k`, as `oosim sweep --emit k` prints it.
    fn emit(&self, k: u64) -> PyResult<String> {
        self.check(k)?;
        let spec = self.sweep.spec(k);
        // The run's header comment line, then the scenario as resolved (every default written
        // out), as the CLI prints it.
        let text = self
            .sweep
            .scenario_text(&spec, true)
            .map_err(PyRuntimeError::new_err)?;
        let scenario = self
            .sweep
            .scenario(&spec, true)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let header = text
            .lines()
            .next()
            .map(|l| format!("{l}\n"))
            .unwrap_or_default();
        Ok(format!(
            "{header}{}",
            oosim_scenario::run::resolved_toml(&scenario)
        ))
    }

    /// The rows of runs `indices` (runs.csv fields, in the order given), on `jobs` threads
    /// (default: all cores) with the GIL released. Ctrl-C stops the workers taking new runs;
    /// the runs in flight finish and `KeyboardInterrupt` is raised.
    #[pyo3(signature = (indices, jobs = None))]
    fn run_rows(
        &self,
        py: Python<'_>,
        indices: Vec<u64>,
        jobs: Option<usize>,
    ) -> PyResult<Vec<Vec<String>>> {
        for &k in &indices {
            self.check(k)?;
        }
        let mut builder = rayon::ThreadPoolBuilder::new();
        if let Some(j) = jobs {
            builder = builder.num_threads(j.max(1));
        }
        let pool = builder
            .build()
            .map_err(|e| PyRuntimeError::new_err(format!("thread pool: {e}")))?;
        let stop = AtomicBool::new(false);
        let rows: Mutex<Vec<Option<Vec<String>>>> = Mutex::new(vec![None; indices.len()]);
        let sweep = &self.sweep;
        let mut interrupt = None;
        let finished = (Mutex::new(false), Condvar::new());
        std::thread::scope(|s| {
            let (stop, rows, indices, fin) = (&stop, &rows, &indices, &finished);
            s.spawn(move || {
                pool.install(|| {
                    indices
                        .par_iter()
                        .enumerate()
                        .with_max_len(1)
                        .for_each(|(i, &k)| {
                            if stop.load(Ordering::Relaxed) {
                                return;
                            }
                            let (row, _, _) = run_one(sweep, &sweep.spec(k));
                            rows.lock().expect("rows lock")[i] = Some(row);
                        });
                });
                *fin.0.lock().expect("finished lock") = true;
                fin.1.notify_all();
            });
            loop {
                let done = py.detach(|| {
                    let guard = fin.0.lock().expect("finished lock");
                    let (guard, _) = fin
                        .1
                        .wait_timeout_while(guard, SIGNAL_POLL, |f| !*f)
                        .expect("finished lock");
                    *guard
                });
                if done {
                    break;
                }
                if interrupt.is_none() {
                    if let Err(e) = py.check_signals() {
                        stop.store(true, Ordering::Relaxed);
                        interrupt = Some(e);
                    }
                }
            }
        });
        if let Some(e) = interrupt {
            return Err(e);
        }
        rows.into_inner()
            .expect("rows lock")
            .into_iter()
            .map(|r| r.ok_or_else(|| PyRuntimeError::new_err("a run of the batch did not finish")))
            .collect()
    }

    /// runs.csv as `oosim sweep` writes it: the header, then `rows` sorted by run index.
    fn csv(&self, mut rows: Vec<Vec<String>>) -> PyResult<String> {
        let key = |r: &Vec<String>| {
            r.first()
                .and_then(|k| k.parse::<u64>().ok())
                .unwrap_or(u64::MAX)
        };
        rows.sort_by_key(key);
        let mut w = csv::Writer::from_writer(Vec::new());
        let err = |e: csv::Error| PyRuntimeError::new_err(e.to_string());
        w.write_record(header(&self.sweep)).map_err(err)?;
        for r in &rows {
            w.write_record(r).map_err(err)?;
        }
        let bytes = w
            .into_inner()
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        String::from_utf8(bytes).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    fn __repr__(&self) -> String {
        format!(
            "SweepPlan(name={:?}, runs={}, file={:?})",
            self.sweep.name,
            self.sweep.runs(),
            self.file
        )
    }
}

impl SweepPlan {
    fn check(&self, k: u64) -> PyResult<()> {
        if k >= self.sweep.runs() {
            return Err(PyIndexError::new_err(format!(
                "run {k} does not exist: sweep `{}` has runs 0 to {}",
                self.sweep.name,
                self.sweep.runs().saturating_sub(1)
            )));
        }
        Ok(())
    }
}
