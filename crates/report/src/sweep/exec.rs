//! Running a sweep: a rayon pool, one row appended and flushed per finished run, resume,
//! a stop flag for Ctrl-C, a wall-clock limit per run, and the deterministic rewrite at the
//! end.

use std::cell::Cell;
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use oosim_scenario::run::{
    claim, simulate, Layout, OutputDirError, RunFailure, RunOptions, Sink, Storage, StorageFile,
};
use rayon::prelude::*;
use serde::Serialize;

use super::meta::{Shard, SweepMeta};
use super::plan::RunSpec;
use super::resume::checked_runs;
use super::rows::{header, row, RunsTable, Status};
use super::spec::Sweep;

/// The files a sweep writes into its directory (temporary names included).
pub const SWEEP_FILES: &[&str] = &[
    "runs.csv",
    "sweep.json",
    "timing.json",
    "report.md",
    "report.html",
    ".runs.csv.tmp",
    ".sweep.json.tmp",
    ".timing.json.tmp",
    ".report.md.tmp",
    ".report.html.tmp",
];

/// The subdirectories a sweep writes (its report's plots).
pub const SWEEP_DIRS: &[&str] = &["plots"];

/// What a sweep writes, for [`claim`].
pub(crate) const SWEEP_LAYOUT: Layout<'static> = Layout {
    files: SWEEP_FILES,
    dirs: SWEEP_DIRS,
};

/// How to run a sweep.
#[derive(Debug, Clone, Default)]
pub struct ExecOptions {
    /// Worker threads (default: all cores).
    pub jobs: Option<usize>,
    /// Run only this slice.
    pub shard: Option<Shard>,
    /// Continue the runs.csv in the directory, skipping its rows.
    pub resume: bool,
    /// Wall-clock limit per run: a run still going after this long is stopped and recorded
    /// with status `timeout` (no metrics), and the sweep goes on. `None`: no limit.
    pub run_timeout: Option<Duration>,
    /// Where the files go (the disk; a byte budget in tests of the disk-full path).
    pub storage: Storage,
}

/// Why a sweep could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExecError {
    /// The directory already holds a sweep and `--resume` was not given.
    #[error("{} already holds a sweep's runs.csv: pass --resume to continue it, or choose another --out", dir.display())]
    Exists {
        /// The directory.
        dir: PathBuf,
    },
    /// `--resume` on a directory of another sweep, shard or schema.
    #[error("cannot resume in {}: {reason}", dir.display())]
    Mismatch {
        /// The directory.
        dir: PathBuf,
        /// What differs.
        reason: String,
    },
    /// The output directory cannot be used (in use by another oosim process, an output name
    /// taken by a directory, ...); nothing was run.
    #[error("{0}; nothing was run")]
    OutputDir(#[from] OutputDirError),
    /// A file could not be read or written.
    #[error("{0}")]
    Io(String),
    /// The thread pool could not be built.
    #[error("thread pool: {0}")]
    Pool(String),
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> ExecError + '_ {
    move |e| ExecError::Io(format!("{}: {e}", path.display()))
}

/// A finished run, as the progress callback sees it.
#[derive(Debug, Clone)]
pub struct RunDone {
    /// The run index.
    pub run: u64,
    /// How it ended.
    pub status: Status,
    /// Rows of the slice in runs.csv now, this one and resumed ones included.
    pub finished: u64,
    /// Runs in the slice.
    pub planned: u64,
}

/// What a call to [`execute`] did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExecOutcome {
    /// Runs in the slice.
    pub planned: u64,
    /// Rows already in runs.csv when it started (resume).
    pub skipped: u64,
    /// Runs done in this call.
    pub ran: u64,
    /// Rows of this call that failed part-way.
    pub failed: u64,
    /// Rows of this call whose scenario was rejected.
    pub invalid: u64,
    /// Rows of this call stopped at the wall-clock limit.
    pub timed_out: u64,
    /// Whether the stop flag ended it early (runs.csv then holds the finished rows, unsorted).
    pub interrupted: bool,
    /// Wall time of this call's runs (s).
    pub wall_seconds: f64,
    /// Threads used.
    pub jobs: usize,
}

/// `timing.json`: the numbers that vary from machine to machine, kept out of runs.csv.
#[derive(Debug, Serialize)]
struct Timing<'a> {
    #[serde(flatten)]
    outcome: &'a ExecOutcome,
    runs_per_second: f64,
    run_seconds_mean: f64,
    run_seconds_max: f64,
}

/// Runs one run of the sweep: its row, and the seconds it took.
pub fn run_one(sweep: &Sweep, spec: &RunSpec) -> (Vec<String>, Status, f64) {
    run_one_within(sweep, spec, None)
}

/// [`run_one`], stopped after `limit` of wall-clock time: the row then has status `timeout`,
/// a message saying so and no metrics (how far a stopped run got depends on the machine, and
/// runs.csv does not).
pub fn run_one_within(
    sweep: &Sweep,
    spec: &RunSpec,
    limit: Option<Duration>,
) -> (Vec<String>, Status, f64) {
    let start = Instant::now();
    let (status, error, summary) = match sweep.scenario(spec, false) {
        Err(e) => (Status::Invalid, Some(e), None),
        Ok(scenario) => {
            let options = RunOptions {
                // The noise stream is in the scenario (`sensor.stream`).
                stream: 0,
                reproducible: true,
            };
            let mut sink = Deadline {
                at: limit.map(|l| start + l),
                limit,
                tripped: Cell::new(false),
            };
            match simulate(&scenario, options, &mut sink) {
                Err(e) => (Status::Invalid, Some(e.to_string()), None),
                Ok(r) => match r.failure {
                    None => (Status::Ok, None, Some(r.summary)),
                    Some(RunFailure::Stopped(msg)) => (Status::Timeout, Some(msg), None),
                    Some(f) => (Status::Failed, Some(f.to_string()), Some(r.summary)),
                },
            }
        }
    };
    let r = row(sweep, spec, status, error.as_deref(), summary.as_ref());
    (r, status, start.elapsed().as_secs_f64())
}

/// A sink that keeps no rows and asks the run to stop once its wall-clock limit has passed.
struct Deadline {
    at: Option<Instant>,
    limit: Option<Duration>,
    tripped: Cell<bool>,
}

impl Sink for Deadline {
    fn trajectory(&mut self, _: &oosim_scenario::run::TrajectoryRow) -> std::io::Result<()> {
        Ok(())
    }
    fn event(&mut self, _: &oosim_scenario::run::EventRow) -> std::io::Result<()> {
        Ok(())
    }
    fn keeps_rows(&self) -> bool {
        false
    }
    fn should_stop(&self) -> bool {
        let late = self.at.is_some_and(|at| Instant::now() >= at);
        if late {
            self.tripped.set(true);
        }
        late
    }
    fn stop_reason(&self) -> Option<String> {
        let limit = self.limit.filter(|_| self.tripped.get())?;
        Some(format!(
            "stopped at the wall-clock limit of {} s per run (--run-timeout): re-run it alone with `oosim sweep SWEEP --only K` to see how far it gets",
            limit.as_secs_f64()
        ))
    }
}

/// Runs the sweep (or its slice) into `dir`: `sweep.json` first, then one row of
/// `runs.csv` per finished run, appended and flushed; when every run is done, runs.csv is
/// rewritten sorted by run index and `timing.json` written. Setting `stop` makes workers
/// take no new run; the rows finished so far stay, and `--resume` continues.
pub fn execute(
    sweep: &Sweep,
    dir: &Path,
    opts: &ExecOptions,
    stop: &AtomicBool,
    on_done: &(dyn Fn(&RunDone) + Sync),
) -> Result<ExecOutcome, ExecError> {
    let _lock = claim(dir, SWEEP_LAYOUT)?;
    let storage = &opts.storage;
    let csv_path = dir.join("runs.csv");
    let mut meta = SweepMeta::new(sweep, opts.shard);
    let head = header(sweep);
    let mut done: HashSet<u64> = HashSet::new();
    if opts.resume && csv_path.exists() {
        let old = SweepMeta::read(dir).map_err(|reason| ExecError::Mismatch {
            dir: dir.to_owned(),
            reason,
        })?;
        let differs = if old.fingerprint != meta.fingerprint {
            Some(format!(
                "it holds sweep `{}` with fingerprint {}, this is `{}` with {} (the sweep file or a base scenario changed)",
                old.name, old.fingerprint, meta.name, meta.fingerprint
            ))
        } else if old.shard != meta.shard {
            Some(format!(
                "it holds shard {}, this is shard {}",
                shard_text(old.shard),
                shard_text(meta.shard)
            ))
        } else {
            None
        };
        if let Some(reason) = differs {
            return Err(ExecError::Mismatch {
                dir: dir.to_owned(),
                reason,
            });
        }
        let table = RunsTable::read(&csv_path).map_err(ExecError::Io)?;
        if table.header != head {
            return Err(ExecError::Mismatch {
                dir: dir.to_owned(),
                reason: "runs.csv has other columns".to_owned(),
            });
        }
        done = checked_runs(sweep, opts.shard, &table)
            .map_err(|reason| ExecError::Mismatch {
                dir: dir.to_owned(),
                reason,
            })?
            .into_iter()
            .collect();
        // Drop a partial last line before appending.
        table
            .write_atomic_on(storage, &csv_path)
            .map_err(io(&csv_path))?;
    } else if csv_path.exists() {
        return Err(ExecError::Exists {
            dir: dir.to_owned(),
        });
    } else {
        RunsTable {
            header: head.clone(),
            rows: Vec::new(),
        }
        .write_atomic_on(storage, &csv_path)
        .map_err(io(&csv_path))?;
    }
    meta.write_on(storage, dir).map_err(io(dir))?;

    // The plan is walked lazily (it may hold up to `MAX_RUNS` runs): no list of its indices is
    // kept, only the set of rows a resumed file already holds (checked to lie in the shard).
    let in_shard = move |k: u64| opts.shard.is_none_or(|s| s.contains(k));
    let planned = (0..sweep.runs()).filter(|&k| in_shard(k)).count() as u64;
    let skipped = done.iter().filter(|&&k| in_shard(k)).count() as u64;
    let todo = planned - skipped;
    let file = storage.append(&csv_path).map_err(io(&csv_path))?;
    let writer: Mutex<csv::Writer<StorageFile>> = Mutex::new(
        csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(file),
    );
    let write_error: Mutex<Option<String>> = Mutex::new(None);
    let counts = Status::ALL.map(|_| AtomicU64::new(0));
    let seconds: Mutex<(f64, f64)> = Mutex::new((0.0, 0.0));

    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(j) = opts.jobs {
        builder = builder.num_threads(j.max(1));
    }
    let pool = builder
        .build()
        .map_err(|e| ExecError::Pool(e.to_string()))?;
    let jobs = pool.current_num_threads();
    let start = Instant::now();
    pool.install(|| {
        let runs = usize::try_from(sweep.runs()).expect("plans are bounded by MAX_RUNS");
        (0..runs)
            .into_par_iter()
            .with_max_len(1)
            .map(|k| k as u64)
            .filter(|&k| in_shard(k) && !done.contains(&k))
            .for_each(|k| {
                if stop.load(Ordering::Relaxed) {
                    return;
                }
                let spec = sweep.spec(k);
                let (r, status, secs) = run_one_within(sweep, &spec, opts.run_timeout);
                {
                    let mut w = writer.lock().expect("writer lock");
                    let res = w
                        .write_record(&r)
                        .and_then(|()| w.flush().map_err(Into::into));
                    if let Err(e) = res {
                        write_error
                            .lock()
                            .expect("lock")
                            .get_or_insert(format!("{}: {e}", csv_path.display()));
                        stop.store(true, Ordering::Relaxed);
                        return;
                    }
                }
                let c = Status::ALL.iter().position(|&s| s == status).unwrap_or(0);
                counts[c].fetch_add(1, Ordering::Relaxed);
                {
                    let mut s = seconds.lock().expect("lock");
                    s.0 += secs;
                    s.1 = s.1.max(secs);
                }
                let finished = skipped
                    + counts
                        .iter()
                        .map(|c| c.load(Ordering::Relaxed))
                        .sum::<u64>();
                on_done(&RunDone {
                    run: k,
                    status,
                    finished,
                    planned,
                });
            });
    });
    let wall = start.elapsed().as_secs_f64();
    drop(writer);
    if let Some(e) = write_error.into_inner().expect("lock") {
        return Err(ExecError::Io(e));
    }
    let ran: u64 = counts.iter().map(|c| c.load(Ordering::Relaxed)).sum();
    let outcome = ExecOutcome {
        planned,
        skipped,
        ran,
        failed: counts[1].load(Ordering::Relaxed),
        invalid: counts[2].load(Ordering::Relaxed),
        timed_out: counts[3].load(Ordering::Relaxed),
        interrupted: ran < todo,
        wall_seconds: wall,
        jobs,
    };
    let (sum, max) = seconds.into_inner().expect("lock");
    let timing = Timing {
        outcome: &outcome,
        runs_per_second: if wall > 0.0 { ran as f64 / wall } else { 0.0 },
        run_seconds_mean: if ran > 0 { sum / ran as f64 } else { 0.0 },
        run_seconds_max: max,
    };
    let mut t = serde_json::to_string_pretty(&timing).map_err(|e| ExecError::Io(e.to_string()))?;
    t.push('\n');
    let timing_path = dir.join("timing.json");
    storage
        .write_atomic(&timing_path, t.as_bytes())
        .map_err(io(&timing_path))?;
    if outcome.interrupted {
        return Ok(outcome);
    }
    let mut table = RunsTable::read(&csv_path).map_err(ExecError::Io)?;
    table.sort().map_err(ExecError::Io)?;
    table
        .write_atomic_on(storage, &csv_path)
        .map_err(io(&csv_path))?;
    meta.complete = true;
    meta.write_on(storage, dir).map_err(io(dir))?;
    Ok(outcome)
}

fn shard_text(s: Option<Shard>) -> String {
    s.map_or("none (the whole sweep)".to_owned(), |s| {
        format!("{}/{}", s.index, s.count)
    })
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename;
/// on failure the temporary file is removed and `path` left as it was.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    Storage::disk().write_atomic(path, bytes)
}
