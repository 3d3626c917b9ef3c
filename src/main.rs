//! `oosim`: the command-line program. Thin: parses arguments, calls the library crates,
//! renders errors and chooses the exit status (0 success, 1 a run that failed part-way,
//! 2 bad input or usage).
#![warn(missing_docs)]

mod commands;
mod exit;
mod malloc;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Event-driven hybrid simulation of a passive object moved by cooperating free-flying robots.
#[derive(Debug, Parser)]
#[command(name = "oosim", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run one scenario and write events.csv, trajectory.csv and summary.json.
    Run {
        /// The scenario file (TOML).
        scenario: PathBuf,
        /// Output directory (default: out/NAME for the scenario named NAME).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write solver_seconds = 0, so identical inputs give identical bytes.
        #[arg(long)]
        reproducible: bool,
        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Write a complete scenario with every key and its default, to start a study from.
    Init {
        /// The file to write (refused if it exists, unless --force).
        file: PathBuf,
        /// The plant: "free_flyers" (body and two robots), "rigid_body" or "planar" (a disc
        /// and two robots in the plane).
        #[arg(long, default_value = "free_flyers")]
        kind: String,
        /// Overwrite an existing file.
        #[arg(long)]
        force: bool,
    },
    /// Run a grid or Monte Carlo sweep over a base scenario into runs.csv and a report.
    Sweep(commands::sweep::SweepArgs),
    /// Join the shards of one sweep into one runs.csv and report.
    Merge {
        /// The shard directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory.
        #[arg(long, default_value = "merged")]
        out: PathBuf,
        /// Replace a sweep already in the output directory (never one of the inputs).
        #[arg(long)]
        force: bool,
        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Reproduce the paper: run every scenario under scenarios/paper (and variants) into
    /// report.md and a self-contained report.html.
    Paper {
        /// Output directory (default: report/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Directory of the paper's scenarios (default: scenarios/paper).
        #[arg(long)]
        scenarios: Option<PathBuf>,
        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Run scenarios side by side: one metrics table and overlaid plots (report.md, report.html).
    Compare {
        /// The scenario files (TOML).
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
        /// Output directory (default: compare/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Check a scenario file without running it.
    Validate {
        /// The scenario files (TOML).
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
    },
}

fn main() -> ExitCode {
    // Before any thread exists: glibc sizes its malloc arenas then.
    malloc::cap_arenas();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(exit::USAGE)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    match cli.command {
        Command::Run {
            scenario,
            out,
            reproducible,
            quiet,
        } => commands::run::run(&scenario, out, reproducible, quiet),
        Command::Validate { scenarios } => commands::validate::validate(&scenarios),
        Command::Paper {
            out,
            scenarios,
            quiet,
        } => commands::paper::paper(scenarios, out, quiet),
        Command::Compare {
            scenarios,
            out,
            quiet,
        } => commands::compare::compare(&scenarios, out, quiet),
        Command::Init { file, kind, force } => commands::init::init(&file, &kind, force),
        Command::Sweep(args) => commands::sweep::sweep(args),
        Command::Merge {
            dirs,
            out,
            force,
            quiet,
        } => commands::merge::merge(&dirs, &out, force, quiet),
    }
}
