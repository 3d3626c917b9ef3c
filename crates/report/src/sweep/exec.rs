//! Running a sweep: a rayon pool, one row appended and flushed per finished run, resume,
//! a stop flag for Ctrl-C, and the deterministic rewrite at the end.

use std::collections::HashSet;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use oosim_scenario::run::{simulate, NullSink, RunOptions};
use rayon::prelude::*;
use serde::Serialize;

use super::meta::{Shard, SweepMeta};
use super::plan::RunSpec;
use super::rows::{header, row, RunsTable, Status};
use super::spec::Sweep;

/// How to run a sweep.
#[derive(Debug, Clone, Default)]
pub struct ExecOptions {
    /// Worker threads (default: all cores).
    pub jobs: Option<usize>,
    /// Run only this slice.
    pub shard: Option<Shard>,
    /// Continue the runs.csv in the directory, skipping its rows.
    pub resume: bool,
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
    let start = Instant::now();
    let (status, error, summary) = match sweep.scenario(spec, false) {
        Err(e) => (Status::Invalid, Some(e), None),
        Ok(scenario) => {
            let options = RunOptions {
                stream: sweep.noise_stream(spec),
                reproducible: true,
            };
            match simulate(&scenario, options, &mut NullSink) {
                Err(e) => (Status::Invalid, Some(e.to_string()), None),
                Ok(r) => match r.failure {
                    None => (Status::Ok, None, Some(r.summary)),
                    Some(f) => (Status::Failed, Some(f.to_string()), Some(r.summary)),
                },
            }
        }
    };
    let r = row(sweep, spec, status, error.as_deref(), summary.as_ref());
    (r, status, start.elapsed().as_secs_f64())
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
    std::fs::create_dir_all(dir).map_err(io(dir))?;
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
        done = table
            .run_indices()
            .map_err(ExecError::Io)?
            .into_iter()
            .collect();
        // Drop a partial last line before appending.
        table.write_atomic(&csv_path).map_err(io(&csv_path))?;
    } else if csv_path.exists() {
        return Err(ExecError::Exists {
            dir: dir.to_owned(),
        });
    } else {
        RunsTable {
            header: head.clone(),
            rows: Vec::new(),
        }
        .write_atomic(&csv_path)
        .map_err(io(&csv_path))?;
    }
    meta.write(dir).map_err(io(dir))?;

    let planned: Vec<u64> = (0..sweep.runs())
        .filter(|&k| opts.shard.is_none_or(|s| s.contains(k)))
        .collect();
    let todo: Vec<u64> = planned
        .iter()
        .copied()
        .filter(|k| !done.contains(k))
        .collect();
    let file = OpenOptions::new()
        .append(true)
        .open(&csv_path)
        .map_err(io(&csv_path))?;
    let writer: Mutex<csv::Writer<File>> = Mutex::new(
        csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(file),
    );
    let write_error: Mutex<Option<String>> = Mutex::new(None);
    let counts = [AtomicU64::new(0), AtomicU64::new(0), AtomicU64::new(0)];
    let seconds: Mutex<(f64, f64)> = Mutex::new((0.0, 0.0));

    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(j) = opts.jobs {
        builder = builder.num_threads(j.max(1));
    }
    let pool = builder
        .build()
        .map_err(|e| ExecError::Pool(e.to_string()))?;
    let jobs = pool.current_num_threads();
    let skipped = (planned.len() - todo.len()) as u64;
    let start = Instant::now();
    pool.install(|| {
        todo.par_iter().with_max_len(1).for_each(|&k| {
            if stop.load(Ordering::Relaxed) {
                return;
            }
            let spec = sweep.spec(k);
            let (r, status, secs) = run_one(sweep, &spec);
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
            let c = match status {
                Status::Ok => 0,
                Status::Failed => 1,
                Status::Invalid => 2,
            };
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
                planned: planned.len() as u64,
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
        planned: planned.len() as u64,
        skipped: planned.len() as u64 - todo.len() as u64,
        ran,
        failed: counts[1].load(Ordering::Relaxed),
        invalid: counts[2].load(Ordering::Relaxed),
        interrupted: (ran as usize) < todo.len(),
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
    super::write_atomic(&timing_path, t.as_bytes()).map_err(io(&timing_path))?;
    if outcome.interrupted {
        return Ok(outcome);
    }
    let mut table = RunsTable::read(&csv_path).map_err(ExecError::Io)?;
    table.sort().map_err(ExecError::Io)?;
    table.write_atomic(&csv_path).map_err(io(&csv_path))?;
    meta.complete = true;
    meta.write(dir).map_err(io(dir))?;
    Ok(outcome)
}

fn shard_text(s: Option<Shard>) -> String {
    s.map_or("none (the whole sweep)".to_owned(), |s| {
        format!("{}/{}", s.index, s.count)
    })
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let name = path
        .file_name()
        .map_or("out".into(), |n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.tmp"));
    {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}
