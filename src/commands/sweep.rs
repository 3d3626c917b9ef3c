//! `oosim sweep`: a grid or Monte Carlo over a base scenario, in parallel, into runs.csv and
//! a report; `--shard K/N` for a slice of a cluster job array, `--resume` after an
//! interruption, `--only K` to re-run one run with its full outputs, `--emit K` to print its
//! scenario.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};
use oosim_report::sweep::{self, ExecOptions, RunDone, Shard, Sweep};
use oosim_scenario::run::{
    claim, resolved_toml, run_in_with, Layout, Provenance, RunError, RunOptions, Storage, RUN_FILES,
};

use crate::exit;

/// Exit status of a sweep stopped by Ctrl-C (128 + SIGINT, as shells report it).
pub const INTERRUPTED: u8 = 130;

/// What `oosim sweep` was asked to do (its command-line arguments).
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// The sweep file (TOML, see docs/sweeps.md).
    pub sweep: PathBuf,
    /// Output directory (default: out/sweeps/NAME for the sweep named NAME, or its
    /// shard_K_of_N).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run only the K-th of N disjoint slices (run indices k with k % N == K - 1).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Worker threads (default: all cores).
    #[arg(long, short)]
    pub jobs: Option<usize>,
    /// Continue the runs.csv in the output directory, skipping its runs.
    #[arg(long)]
    pub resume: bool,
    /// Re-run run K alone with its full outputs (events, trajectory, summary, scenario).
    #[arg(long, value_name = "K", conflicts_with_all = ["shard", "resume", "emit"])]
    pub only: Option<u64>,
    /// Print the scenario TOML of run K and exit.
    #[arg(long, value_name = "K", conflicts_with_all = ["shard", "resume"])]
    pub emit: Option<u64>,
    /// Wall-clock limit per run (s): a run still going after this long is stopped and
    /// recorded with status `timeout`, and the sweep goes on.
    #[arg(long, value_name = "SECONDS", value_parser = parse_timeout)]
    pub run_timeout: Option<Duration>,
    /// Print nothing but errors (and no progress bar).
    #[arg(long, short)]
    pub quiet: bool,
}

/// A positive, finite number of seconds.
fn parse_timeout(text: &str) -> Result<Duration, String> {
    let bad = || format!("`{text}` is not a number of seconds > 0 (e.g. 60 or 2.5)");
    let s: f64 = text.trim().parse().map_err(|_| bad())?;
    if s.is_nan() || s <= 0.0 {
        return Err(bad());
    }
    Duration::try_from_secs_f64(s).map_err(|_| bad())
}

fn load(path: &Path) -> Option<Sweep> {
    match Sweep::from_path(path) {
        Ok(s) => {
            // The bases' warnings, as `oosim run` prints them; sweep.json records them too.
            for (_, warnings) in sweep::base_warnings(&s) {
                for w in &warnings {
                    eprintln!("{}", super::load::Rendered(w));
                }
            }
            Some(s)
        }
        Err(e) => {
            eprintln!("{}", super::load::Rendered(&e));
            None
        }
    }
}

/// Runs `oosim sweep`.
pub fn sweep(args: SweepArgs) -> ExitCode {
    let Some(sw) = load(&args.sweep) else {
        return ExitCode::from(exit::USAGE);
    };
    let shard = match args.shard.as_deref().map(Shard::parse).transpose() {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(exit::USAGE);
        }
    };
    if let Some(k) = args.emit.or(args.only) {
        if k >= sw.runs() {
            eprintln!(
                "error: run {k} does not exist: sweep `{}` has runs 0 to {}",
                sw.name,
                sw.runs().saturating_sub(1)
            );
            return ExitCode::from(exit::USAGE);
        }
    }
    if let Some(k) = args.emit {
        let spec = sw.spec(k);
        return match sw.scenario(&spec, true) {
            Ok(scenario) => {
                print!("{}{}", run_header(&sw, &spec), resolved_toml(&scenario));
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: run {k}: {e}");
                ExitCode::from(exit::USAGE)
            }
        };
    }
    let base_dir = match oosim_scenario::out_dir_under(&Path::new("out").join("sweeps"), &sw.name) {
        Ok(dir) => dir,
        Err(e) => {
            eprintln!("error: {}: {e}", args.sweep.display());
            return ExitCode::from(exit::USAGE);
        }
    };
    if let Some(k) = args.only {
        let dir = args
            .out
            .unwrap_or_else(|| base_dir.join(format!("run_{k}")));
        return only(&sw, k, &dir, args.quiet);
    }
    let dir = args.out.unwrap_or_else(|| match shard {
        Some(s) => base_dir.join(format!("shard_{}_of_{}", s.index, s.count)),
        None => base_dir,
    });

    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = Arc::clone(&stop);
        // A second Ctrl-C ends at once; the rows written so far are complete lines or a
        // partial last line that --resume drops.
        let handler = ctrlc::set_handler(move || {
            if stop.swap(true, Ordering::SeqCst) {
                std::process::exit(i32::from(INTERRUPTED));
            }
            eprintln!("\ninterrupt: finishing the runs in flight (Ctrl-C again to quit at once)");
        });
        if let Err(e) = handler {
            eprintln!(
                "warning: cannot catch Ctrl-C ({e}); an interrupted sweep still keeps its rows"
            );
        }
    }
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(0)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{msg} [{elapsed_precise}] {wide_bar} {pos}/{len} runs ({per_sec}, ETA {eta})",
        )
        .expect("a valid template"),
    );
    bar.set_message(sw.name.clone());
    let started = AtomicBool::new(false);
    let failed = AtomicU64::new(0);
    let on_done = |d: &RunDone| {
        if !started.swap(true, Ordering::SeqCst) {
            bar.set_length(d.planned);
            bar.set_position(d.finished.saturating_sub(1));
            bar.reset_eta();
        }
        if d.status != sweep::Status::Ok {
            failed.fetch_add(1, Ordering::Relaxed);
        }
        bar.inc(1);
    };
    let opts = ExecOptions {
        jobs: args.jobs,
        shard,
        resume: args.resume,
        run_timeout: args.run_timeout,
        storage: Storage::disk(),
    };
    let result = sweep::execute(&sw, &dir, &opts, &stop, &on_done);
    bar.finish_and_clear();
    let outcome = match result {
        Ok(o) => o,
        Err(
            e @ (sweep::ExecError::Exists { .. }
            | sweep::ExecError::Mismatch { .. }
            | sweep::ExecError::OutputDir(_)),
        ) => {
            eprintln!("error: {e}");
            return ExitCode::from(exit::USAGE);
        }
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(exit::RUN_FAILED);
        }
    };
    let done = outcome.skipped + outcome.ran;
    if outcome.interrupted {
        eprintln!(
            "interrupted: {done} of {} runs are in {}; continue with:\n  oosim sweep {} --out {}{} --resume",
            outcome.planned,
            dir.join("runs.csv").display(),
            args.sweep.display(),
            dir.display(),
            shard.map_or(String::new(), |s| format!(" --shard {}/{}", s.index, s.count)),
        );
        return ExitCode::from(INTERRUPTED);
    }
    let report = match sweep::write_report(&dir) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: writing the report: {e}");
            return ExitCode::from(exit::RUN_FAILED);
        }
    };
    if !args.quiet {
        println!(
            "{}: {} runs ({} this time, {} resumed) on {} threads in {:.2} s ({:.1} runs/s); {} failed part-way, {} invalid{}",
            sw.name,
            done,
            outcome.ran,
            outcome.skipped,
            outcome.jobs,
            outcome.wall_seconds,
            if outcome.wall_seconds > 0.0 { outcome.ran as f64 / outcome.wall_seconds } else { 0.0 },
            outcome.failed,
            outcome.invalid,
            match outcome.timed_out {
                0 => String::new(),
                n => format!(", {n} stopped at --run-timeout"),
            }
        );
        println!(
            "wrote {}, {}, {}",
            dir.join("runs.csv").display(),
            dir.join("report.md").display(),
            report.display()
        );
    }
    ExitCode::SUCCESS
}

/// The comment line that starts a sweep run's `scenario.toml` (and `--emit K`): which run of
/// which sweep, base and noise stream.
fn run_header(sw: &Sweep, spec: &sweep::RunSpec) -> String {
    sw.scenario_text(spec, true)
        .ok()
        .and_then(|text| text.lines().next().map(|l| format!("{l}\n")))
        .unwrap_or_default()
}

/// `--only K`: the run alone, with events.csv, trajectory.csv, summary.json and its
/// scenario.toml, on the same noise stream as in the sweep (written into it as
/// `sensor.stream`, so the file alone replays the run).
fn only(sw: &Sweep, k: u64, dir: &Path, quiet: bool) -> ExitCode {
    let spec = sw.spec(k);
    let scenario = match sw.scenario(&spec, true) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: run {k}: {e}");
            return ExitCode::from(exit::USAGE);
        }
    };
    // The noise stream is in the run's scenario (`sensor.stream`), as its scenario.toml says.
    let options = RunOptions {
        stream: 0,
        reproducible: true,
    };
    if let Err(e) = oosim_scenario::assemble::ClosedLoop::from_scenario(&scenario, options.stream) {
        eprintln!("error: run {k}: {e}");
        return ExitCode::from(exit::USAGE);
    }
    let lock = match claim(
        dir,
        Layout {
            files: RUN_FILES,
            dirs: &[],
        },
    ) {
        Ok(l) => l,
        Err(e) => {
            eprintln!("error: run {k}: {e}; nothing was simulated");
            return ExitCode::from(exit::USAGE);
        }
    };
    // The resolved scenario, under a comment saying which run of which sweep it is.
    let header = match sw.scenario_text(&spec, true) {
        Ok(text) => text
            .lines()
            .next()
            .map(|l| format!("{l}\n"))
            .unwrap_or_default(),
        Err(_) => String::new(),
    };
    let provenance = Provenance {
        header,
        ..Provenance::default()
    };
    match run_in_with(&scenario, &lock, options, &Storage::disk(), &provenance) {
        Ok((result, files)) => {
            super::run::warn_reach(&result.summary);
            if !quiet {
                super::run::print_summary(&result.summary, result.solver_seconds);
                println!(
                    "wrote {}, {}, {}, {}",
                    files.events.display(),
                    files.trajectory.display(),
                    files.summary.display(),
                    dir.join("scenario.toml").display()
                );
            }
            match result.failure {
                None => ExitCode::SUCCESS,
                Some(f) => {
                    eprintln!(
                        "error: run {k} failed at t = {} s: {f}",
                        result.summary.t_end
                    );
                    ExitCode::from(exit::RUN_FAILED)
                }
            }
        }
        Err(e @ RunError::Write { .. }) => {
            eprintln!("error: run {k}: {e}");
            ExitCode::from(exit::RUN_FAILED)
        }
        Err(e) => {
            eprintln!("error: run {k}: {e}");
            ExitCode::from(exit::USAGE)
        }
    }
}
