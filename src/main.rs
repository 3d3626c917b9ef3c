//! `oosim`: the command-line program. Thin: parses arguments, calls the library crates,
//! renders errors and chooses the exit status (0 success, 1 a run that failed part-way,
//! 2 bad input or usage).
#![warn(missing_docs)]

mod commands;
mod exit;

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
        /// Output directory (default: out/<scenario name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write solver_seconds = 0, so identical inputs give identical bytes.
        #[arg(long)]
        reproducible: bool,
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
    }
}
