//! Run outputs on disk: `events.csv`, `trajectory.csv`, `summary.json`, written under
//! temporary names and renamed when complete, so an interrupted run never leaves a file that
//! looks finished. A run that fails part-way keeps `trajectory.partial.csv` and
//! `events.partial.csv`, and its `summary.json` says `"status": "failed"`.

use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use super::csv_number as num;
use super::outdir::{claim, DirLock, Layout, OutputDirError, RUN_FILES};
use super::rows::{EventRow, TrajectoryRow};
use super::storage::{tmp_name, Storage, StorageFile};
use super::{resolved_toml, simulate, Provenance, RunFailure, RunOptions, RunResult, Sink};
use crate::assemble::{AssembleError, ClosedLoop};
use crate::config::{PlantConfig, Scenario};

/// Why `run_to_dir` could not produce outputs at all.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The scenario does not assemble into a closed loop.
    #[error(transparent)]
    Assemble(#[from] AssembleError),
    /// The output directory cannot be used (see [`claim`](super::claim)); nothing was
    /// simulated.
    #[error("output directory `{}` {problem}: {source}; nothing was simulated", path.display())]
    OutputDir {
        /// The directory.
        path: PathBuf,
        /// What is wrong with it, e.g. `is not a directory`, `is not writable`.
        problem: &'static str,
        /// What the operating system said.
        source: io::Error,
    },
    /// The caller stopped the run ([`run_to_dir_until`]): the temporary files were removed
    /// and the directory's earlier outputs left as they were.
    #[error("the run was interrupted; nothing was written")]
    Interrupted,
    /// Writing a file failed after the run.
    #[error("writing `{}`: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        source: io::Error,
    },
}

/// The files a finished run wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputFiles {
    /// `events.csv` (or `events.partial.csv`).
    pub events: PathBuf,
    /// `trajectory.csv` (or `trajectory.partial.csv`).
    pub trajectory: PathBuf,
    /// `summary.json`.
    pub summary: PathBuf,
}

/// Streams rows into two CSV files.
pub struct CsvSink {
    events: BufWriter<StorageFile>,
    trajectory: BufWriter<StorageFile>,
    free_flyers: bool,
    /// Runs with stops: the contact columns (`detail`; `contact1, contact2, lambda1, lambda2`).
    contacts: bool,
}

impl CsvSink {
    /// Creates both files with their headers. `free_flyers` selects the column set.
    pub fn create(events: &Path, trajectory: &Path, free_flyers: bool) -> io::Result<Self> {
        Self::create_on(&Storage::disk(), events, trajectory, free_flyers)
    }

    /// [`CsvSink::create`] through `storage`.
    pub fn create_on(
        storage: &Storage,
        events: &Path,
        trajectory: &Path,
        free_flyers: bool,
    ) -> io::Result<Self> {
        Self::create_with_contacts(storage, events, trajectory, free_flyers, false)
    }

    /// [`CsvSink::create_on`], with the contact columns if `contacts` (a free-flyer run with
    /// stops, docs/outputs.md).
    pub fn create_with_contacts(
        storage: &Storage,
        events: &Path,
        trajectory: &Path,
        free_flyers: bool,
        contacts: bool,
    ) -> io::Result<Self> {
        let mut ev = BufWriter::new(storage.create(events)?);
        let mut tr = BufWriter::new(storage.create(trajectory)?);
        let contacts = contacts && free_flyers;
        if contacts {
            writeln!(ev, "t,kind,actuator,value,detail,x0,v0,x1,v1,x2,v2")?;
            writeln!(
                tr,
                "t,x0,v0,x1,v1,x2,v2,x_des,e0,d1,d2,c1,c2,u1,u2,u10,u02,contact1,contact2,lambda1,lambda2"
            )?;
        } else if free_flyers {
            writeln!(ev, "t,kind,actuator,value,x0,v0,x1,v1,x2,v2")?;
            writeln!(tr, "t,x0,v0,x1,v1,x2,v2,x_des,e0,d1,d2,c1,c2,u1,u2,u10,u02")?;
        } else {
            writeln!(ev, "t,kind,actuator,value,x,v")?;
            writeln!(tr, "t,x,v,x_des,e0,c1,c2,u1,u2")?;
        }
        Ok(Self {
            events: ev,
            trajectory: tr,
            free_flyers,
            contacts,
        })
    }

    /// Flushes both files to the device; the first error, after trying both (so that each
    /// file holds every byte that fits).
    pub fn finish(mut self) -> io::Result<()> {
        let ev = self
            .events
            .flush()
            .and_then(|()| self.events.get_ref().sync_all());
        let tr = self
            .trajectory
            .flush()
            .and_then(|()| self.trajectory.get_ref().sync_all());
        ev.and(tr)
    }
}

impl Sink for CsvSink {
    fn trajectory(&mut self, r: &TrajectoryRow) -> io::Result<()> {
        let s = &r.signals;
        let mut line = num(r.t);
        for v in &r.state {
            line.push(',');
            line.push_str(&num(*v));
        }
        let tail: &[f64] = if self.free_flyers {
            &[
                s.x_des,
                s.e0,
                s.distances[0],
                s.distances[1],
                s.commands[0],
                s.commands[1],
                s.thrust[0],
                s.thrust[1],
                s.manipulators[0],
                s.manipulators[1],
            ]
        } else {
            &[
                s.x_des,
                s.e0,
                s.commands[0],
                s.commands[1],
                s.thrust[0],
                s.thrust[1],
            ]
        };
        for v in tail {
            line.push(',');
            line.push_str(&num(*v));
        }
        if self.contacts {
            for c in s.contact {
                line.push(',');
                line.push_str(c.name());
            }
            for v in s.constraints {
                line.push(',');
                line.push_str(&num(v));
            }
        }
        writeln!(self.trajectory, "{line}")
    }

    fn event(&mut self, r: &EventRow) -> io::Result<()> {
        let mut line = format!(
            "{},{},{},{}",
            num(r.t),
            r.kind.name(),
            r.actuator,
            num(r.value)
        );
        if self.contacts {
            line.push(',');
            line.push_str(&num(r.detail));
        }
        for v in &r.state {
            line.push(',');
            line.push_str(&num(*v));
        }
        writeln!(self.events, "{line}")
    }
}

impl From<OutputDirError> for RunError {
    fn from(e: OutputDirError) -> Self {
        RunError::OutputDir {
            path: e.path,
            problem: e.problem,
            source: e.source,
        }
    }
}

/// Bytes reserved in `.summary.json.tmp` before the run, so that the summary of a run whose
/// disk filled up can still be written: a summary is about 2 KiB, its error message at most
/// a few hundred bytes more.
pub const SUMMARY_RESERVE: usize = 16 * 1024;

/// Runs `scenario` and writes its outputs into `dir` (created if needed), on the real disk.
/// See [`run_to_dir_on`].
pub fn run_to_dir(
    scenario: &Scenario,
    dir: &Path,
    options: RunOptions,
) -> Result<(RunResult, OutputFiles), RunError> {
    run_to_dir_on(scenario, dir, options, &Storage::disk())
}

/// [`run_to_dir`] recording `provenance` in `summary.json` and `scenario.toml`.
pub fn run_to_dir_with(
    scenario: &Scenario,
    dir: &Path,
    options: RunOptions,
    provenance: &Provenance,
) -> Result<(RunResult, OutputFiles), RunError> {
    claim_and_run(
        scenario,
        dir,
        options,
        &Storage::disk(),
        provenance,
        &|| false,
    )
}

/// [`run_to_dir_with`], stopped as soon as `interrupted()` says so (asked after every
/// accepted step, e.g. for a pending Ctrl-C): then nothing is renamed into place, the
/// temporary files are removed, the directory's earlier outputs are left as they were, and
/// the error is [`RunError::Interrupted`].
pub fn run_to_dir_until(
    scenario: &Scenario,
    dir: &Path,
    options: RunOptions,
    provenance: &Provenance,
    interrupted: &dyn Fn() -> bool,
) -> Result<(RunResult, OutputFiles), RunError> {
    claim_and_run(
        scenario,
        dir,
        options,
        &Storage::disk(),
        provenance,
        interrupted,
    )
}

/// [`run_to_dir`] with every byte written through `storage` (a [`Storage::full_after`] in
/// tests of the disk-full path). Assembles the closed loop, then [claims](super::claim) `dir`
/// for [`RUN_FILES`] (its lock is held until the outputs are in place); see [`run_in`].
pub fn run_to_dir_on(
    scenario: &Scenario,
    dir: &Path,
    options: RunOptions,
    storage: &Storage,
) -> Result<(RunResult, OutputFiles), RunError> {
    claim_and_run(
        scenario,
        dir,
        options,
        storage,
        &Provenance::default(),
        &|| false,
    )
}

/// Assembles the closed loop (so a scenario that cannot run touches no directory), claims
/// `dir` for [`RUN_FILES`] and runs into it: the one path of [`run_to_dir_with`] and
/// [`run_to_dir_on`].
fn claim_and_run(
    scenario: &Scenario,
    dir: &Path,
    options: RunOptions,
    storage: &Storage,
    provenance: &Provenance,
    interrupted: &dyn Fn() -> bool,
) -> Result<(RunResult, OutputFiles), RunError> {
    ClosedLoop::from_scenario(scenario, options.stream)?;
    let lock = claim(
        dir,
        Layout {
            files: RUN_FILES,
            dirs: &[],
        },
    )?;
    run_in_until(scenario, &lock, options, storage, provenance, interrupted)
}

/// Runs `scenario` into the directory claimed by `lock`.
///
/// Order of work, so that nothing on disk ever looks finished when it is not, also when a
/// write fails (a full disk) at any point:
/// 1. create both CSV files under temporary names (`.events.csv.tmp`,
///    `.trajectory.csv.tmp`) and reserve [`SUMMARY_RESERVE`] bytes in `.summary.json.tmp`:
///    any failure here is [`RunError::OutputDir`], before anything is simulated, and an
///    earlier run's outputs are left as they were;
/// 2. simulate, streaming rows into the temporary files; a failed write stops the run, which
///    then counts as failed ([`RunFailure::Io`]), as does a failure to flush at the end;
/// 3. remove the outputs of an earlier run that this one contradicts (its `summary.json`,
///    and its `events.csv`/`trajectory.csv` if this run failed, or its partial files if it
///    did not), then rename the CSV files to their final names (`*.partial.csv` for a failed
///    run, holding every row that reached the disk) and write `summary.json` last, into the
///    reserved bytes, so that it can be written on a full disk.
pub fn run_in(
    scenario: &Scenario,
    lock: &DirLock,
    options: RunOptions,
    storage: &Storage,
) -> Result<(RunResult, OutputFiles), RunError> {
    run_in_with(scenario, lock, options, storage, &Provenance::default())
}

/// [`run_in`] with `provenance` in `summary.json`, and the resolved scenario in
/// `scenario.toml`: written as `.scenario.toml.tmp` in step 1 (beside the reserve of the
/// summary) and renamed into place after the CSV files, before `summary.json`.
pub fn run_in_with(
    scenario: &Scenario,
    lock: &DirLock,
    options: RunOptions,
    storage: &Storage,
    provenance: &Provenance,
) -> Result<(RunResult, OutputFiles), RunError> {
    run_in_until(scenario, lock, options, storage, provenance, &|| false)
}

/// A [`CsvSink`] that also stops the run when `interrupted()` says so, remembering that it did.
struct Interruptible<'a> {
    sink: CsvSink,
    interrupted: &'a dyn Fn() -> bool,
    fired: std::cell::Cell<bool>,
}

impl Sink for Interruptible<'_> {
    fn trajectory(&mut self, r: &TrajectoryRow) -> io::Result<()> {
        self.sink.trajectory(r)
    }
    fn event(&mut self, r: &EventRow) -> io::Result<()> {
        self.sink.event(r)
    }
    fn should_stop(&self) -> bool {
        let stop = (self.interrupted)();
        self.fired.set(self.fired.get() || stop);
        stop
    }
    fn stop_reason(&self) -> Option<String> {
        self.fired.get().then(|| "interrupted".to_owned())
    }
}

/// [`run_in_with`], stopped by `interrupted` as [`run_to_dir_until`] describes.
fn run_in_until(
    scenario: &Scenario,
    lock: &DirLock,
    options: RunOptions,
    storage: &Storage,
    provenance: &Provenance,
    interrupted: &dyn Fn() -> bool,
) -> Result<(RunResult, OutputFiles), RunError> {
    let dir = lock.dir();
    let free_flyers = matches!(scenario.plant, PlantConfig::FreeFlyers(_));
    let final_events = dir.join("events.csv");
    let final_traj = dir.join("trajectory.csv");
    let partial_events = dir.join("events.partial.csv");
    let partial_traj = dir.join("trajectory.partial.csv");
    let summary = dir.join("summary.json");
    let (tmp_events, tmp_traj, tmp_summary) = (
        tmp_name(&final_events),
        tmp_name(&final_traj),
        tmp_name(&summary),
    );
    let resolved = dir.join("scenario.toml");
    let tmp_resolved = tmp_name(&resolved);
    let remove_tmp = || {
        for t in [&tmp_events, &tmp_traj, &tmp_summary, &tmp_resolved] {
            let _ = fs::remove_file(t);
        }
    };
    let contacts = free_flyers && scenario.manipulators.stops;
    let prepared =
        CsvSink::create_with_contacts(storage, &tmp_events, &tmp_traj, free_flyers, contacts)
            .and_then(|s| {
                let mut reserve = storage.create(&tmp_summary)?;
                reserve.write_all(&[b' '; SUMMARY_RESERVE])?;
                // The resolved scenario is known before the run: written now, renamed into place
                // with the outputs, so that a disk filled by the run cannot keep it from the disk.
                let mut f = storage.create(&tmp_resolved)?;
                f.write_all(
                    format!("{}{}", provenance.header, resolved_toml(scenario)).as_bytes(),
                )?;
                f.sync_all()?;
                Ok((s, reserve))
            });
    let (sink, mut reserve) = match prepared {
        Ok(p) => p,
        Err(source) => {
            remove_tmp();
            return Err(RunError::OutputDir {
                path: dir.to_path_buf(),
                problem: "cannot hold the temporary output files",
                source,
            });
        }
    };
    let werr = |path: &Path| {
        let path = path.to_path_buf();
        move |source| RunError::Write { path, source }
    };
    let mut sink = Interruptible {
        sink,
        interrupted,
        fired: std::cell::Cell::new(false),
    };
    let mut result = match simulate(scenario, options, &mut sink) {
        Ok(r) => r,
        Err(e) => {
            drop(sink);
            remove_tmp();
            return Err(e.into());
        }
    };
    if sink.fired.get() {
        drop((sink, reserve));
        remove_tmp();
        return Err(RunError::Interrupted);
    }
    if let Err(e) = sink.sink.finish() {
        if result.failure.is_none() {
            let failure = RunFailure::Io(e.to_string());
            result.summary.status = "failed";
            result.summary.error = Some(format!("writing outputs failed: {failure}"));
            result.failure = Some(failure);
        }
    }
    let (events, trajectory, stale) = if result.failure.is_some() {
        (partial_events, partial_traj, [final_events, final_traj])
    } else {
        (final_events, final_traj, [partial_events, partial_traj])
    };
    // An earlier run's files would contradict this one; its summary goes first, so that an
    // interruption from here on leaves CSV files without a summary, never a mismatched pair.
    for old in std::iter::once(&summary).chain(&stale) {
        match fs::remove_file(old) {
            Err(e) if e.kind() != io::ErrorKind::NotFound => {
                remove_tmp();
                return Err(werr(old)(e));
            }
            _ => {}
        }
    }
    fs::rename(&tmp_events, &events).map_err(werr(&events))?;
    fs::rename(&tmp_traj, &trajectory).map_err(werr(&trajectory))?;
    fs::rename(&tmp_resolved, &resolved).map_err(werr(&resolved))?;
    result.summary.scenario_sha256 = provenance.scenario_sha256.clone();
    result.summary.warnings = provenance.warnings.clone();
    let mut json =
        serde_json::to_string_pretty(&result.summary).expect("a summary always serialises");
    json.push('\n');
    let written = reserve
        .overwrite(json.as_bytes())
        .and_then(|()| reserve.sync_all())
        .and_then(|()| fs::rename(&tmp_summary, &summary));
    if let Err(e) = written {
        let _ = fs::remove_file(&tmp_summary);
        return Err(werr(&summary)(e));
    }
    Ok((
        result,
        OutputFiles {
            events,
            trajectory,
            summary,
        },
    ))
}
