//! Run outputs on disk: `events.csv`, `trajectory.csv`, `summary.json`, written under
//! temporary names and renamed when complete, so an interrupted run never leaves a file that
//! looks finished. A run that fails part-way keeps `trajectory.partial.csv` and
//! `events.partial.csv`, and its `summary.json` says `"status": "failed"`.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use super::csv_number as num;
use super::rows::{EventRow, TrajectoryRow};
use super::{simulate, RunOptions, RunResult, Sink};
use crate::assemble::{AssembleError, ClosedLoop};
use crate::config::{PlantConfig, Scenario};

/// Why `run_to_dir` could not produce outputs at all.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The scenario does not assemble into a closed loop.
    #[error(transparent)]
    Assemble(#[from] AssembleError),
    /// The output directory cannot be used; nothing was simulated.
    #[error("output directory `{}` {problem}: {source}; nothing was simulated", path.display())]
    OutputDir {
        /// The directory.
        path: PathBuf,
        /// What is wrong with it, e.g. `is not a directory`, `is not writable`.
        problem: &'static str,
        /// What the operating system said.
        source: io::Error,
    },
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
    events: BufWriter<File>,
    trajectory: BufWriter<File>,
    free_flyers: bool,
}

impl CsvSink {
    /// Creates both files with their headers. `free_flyers` selects the column set.
    pub fn create(events: &Path, trajectory: &Path, free_flyers: bool) -> io::Result<Self> {
        let mut ev = BufWriter::new(File::create(events)?);
        let mut tr = BufWriter::new(File::create(trajectory)?);
        if free_flyers {
            writeln!(ev, "t,kind,actuator,value,x0,v0,x1,v1,x2,v2")?;
            writeln!(tr, "t,x0,v0,x1,v1,x2,v2,x_des,e0,d1,d2,u1,u2,u10,u02")?;
        } else {
            writeln!(ev, "t,kind,actuator,value,x,v")?;
            writeln!(tr, "t,x,v,x_des,e0,u1,u2")?;
        }
        Ok(Self {
            events: ev,
            trajectory: tr,
            free_flyers,
        })
    }

    /// Flushes both files.
    pub fn finish(mut self) -> io::Result<()> {
        self.events.flush()?;
        self.trajectory.flush()?;
        self.events.get_ref().sync_all()?;
        self.trajectory.get_ref().sync_all()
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
                s.thrust[0],
                s.thrust[1],
                s.manipulators[0],
                s.manipulators[1],
            ]
        } else {
            &[s.x_des, s.e0, s.thrust[0], s.thrust[1]]
        };
        for v in tail {
            line.push(',');
            line.push_str(&num(*v));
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
        for v in &r.state {
            line.push(',');
            line.push_str(&num(*v));
        }
        writeln!(self.events, "{line}")
    }
}

/// Checks that `dir` exists or can be made, and is writable, before anything is simulated.
/// Writability is probed with a file of a name no other process uses, created and removed.
pub fn prepare_dir(dir: &Path) -> Result<(), RunError> {
    let err = |problem, source| RunError::OutputDir {
        path: dir.to_path_buf(),
        problem,
        source,
    };
    if dir.exists() && !dir.is_dir() {
        let source = io::Error::new(io::ErrorKind::AlreadyExists, "a file of that name exists");
        return Err(err("is not a directory", source));
    }
    fs::create_dir_all(dir).map_err(|e| {
        let problem = if e.kind() == io::ErrorKind::NotADirectory {
            "cannot be created: a component of its path is a file, not a directory"
        } else {
            "cannot be created"
        };
        err(problem, e)
    })?;
    let probe = dir.join(format!(".oosim-write-probe-{}", std::process::id()));
    fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .map_err(|e| err("is not writable", e))?;
    fs::remove_file(&probe).map_err(|e| err("is not writable", e))?;
    Ok(())
}

/// Writes `bytes` to `path` through a temporary name in the same directory.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RunError> {
    let tmp = tmp_name(path);
    let werr = |source| RunError::Write {
        path: path.to_path_buf(),
        source,
    };
    {
        let mut f = File::create(&tmp).map_err(werr)?;
        f.write_all(bytes).map_err(werr)?;
        f.sync_all().map_err(werr)?;
    }
    fs::rename(&tmp, path).map_err(werr)
}

fn tmp_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp"))
}

/// Runs `scenario` and writes its outputs into `dir` (created if needed).
///
/// Order of work, so that nothing on disk ever looks finished when it is not:
/// 1. assemble the closed loop (a scenario that cannot be assembled leaves no directory);
/// 2. check the directory and create both CSV files under temporary names
///    (`.events.csv.tmp`, `.trajectory.csv.tmp`): any failure here is [`RunError::OutputDir`],
///    before anything is simulated;
/// 3. simulate, streaming rows into the temporary files;
/// 4. remove the outputs of an earlier run that this one contradicts (its `summary.json`,
///    and its `events.csv`/`trajectory.csv` if this run failed, or its partial files if it
///    did not), then rename the CSV files to their final names (`*.partial.csv` for a failed
///    run) and write `summary.json` last, through a temporary name too.
pub fn run_to_dir(
    scenario: &Scenario,
    dir: &Path,
    options: RunOptions,
) -> Result<(RunResult, OutputFiles), RunError> {
    ClosedLoop::from_scenario(scenario, options.stream)?;
    prepare_dir(dir)?;
    let free_flyers = matches!(scenario.plant, PlantConfig::FreeFlyers(_));
    let final_events = dir.join("events.csv");
    let final_traj = dir.join("trajectory.csv");
    let partial_events = dir.join("events.partial.csv");
    let partial_traj = dir.join("trajectory.partial.csv");
    let (tmp_events, tmp_traj) = (tmp_name(&final_events), tmp_name(&final_traj));
    let remove_tmp = || {
        let _ = fs::remove_file(&tmp_events);
        let _ = fs::remove_file(&tmp_traj);
    };
    let mut sink = match CsvSink::create(&tmp_events, &tmp_traj, free_flyers) {
        Ok(sink) => sink,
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
    let result = match simulate(scenario, options, &mut sink) {
        Ok(r) => r,
        Err(e) => {
            drop(sink);
            remove_tmp();
            return Err(e.into());
        }
    };
    if let Err(e) = sink.finish() {
        remove_tmp();
        return Err(werr(&final_traj)(e));
    }
    let summary = dir.join("summary.json");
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
    let mut json =
        serde_json::to_string_pretty(&result.summary).expect("a summary always serialises");
    json.push('\n');
    write_atomic(&summary, json.as_bytes())?;
    Ok((
        result,
        OutputFiles {
            events,
            trajectory,
            summary,
        },
    ))
}
