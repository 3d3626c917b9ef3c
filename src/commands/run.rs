//! `oosim run`: one scenario to events.csv, trajectory.csv, summary.json, and a one-screen
//! summary on the terminal.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use oosim_scenario::run::{run_to_dir, RunError, RunOptions, Summary};

use crate::exit;

/// Runs `path` into `out` (default `out/<name>`).
pub fn run(path: &Path, out: Option<PathBuf>, reproducible: bool, quiet: bool) -> ExitCode {
    let Some(scenario) = super::load::load(path) else {
        return ExitCode::from(exit::USAGE);
    };
    let dir = match out {
        Some(dir) => dir,
        None => match oosim_scenario::out_dir_under(Path::new("out"), &scenario.name) {
            Ok(dir) => dir,
            Err(e) => {
                eprintln!("error: {}: {e}", path.display());
                return ExitCode::from(exit::USAGE);
            }
        },
    };
    match run_to_dir(
        &scenario,
        &dir,
        RunOptions {
            stream: 0,
            reproducible,
        },
    ) {
        Ok((result, files)) => {
            if !quiet {
                print_summary(&result.summary);
                println!(
                    "wrote {}, {}, {}",
                    files.events.display(),
                    files.trajectory.display(),
                    files.summary.display()
                );
            }
            if result.failure.is_none() {
                return ExitCode::SUCCESS;
            }
            let why = result.summary.error.as_deref().unwrap_or("unknown failure");
            eprintln!("error: {}: the run failed: {why}", path.display());
            eprintln!(
                "  the partial outputs up to t = {} s are kept as {} and {}; {} says \"status\": \"failed\"",
                result.summary.t_end,
                files.events.display(),
                files.trajectory.display(),
                files.summary.display()
            );
            ExitCode::from(exit::RUN_FAILED)
        }
        Err(e @ (RunError::Assemble(_) | RunError::OutputDir { .. })) => {
            eprintln!("error: {}: {e}", path.display());
            ExitCode::from(exit::USAGE)
        }
        Err(e) => {
            eprintln!("error: {}: {e}", path.display());
            ExitCode::from(exit::RUN_FAILED)
        }
    }
}

/// The one-screen summary.
pub fn print_summary(s: &Summary) {
    println!("{} ({}, t = {} s)", s.name, s.status, s.t_end);
    println!(
        "  body error     max |e0| {:.6e} m   rms {:.6e} m   final {:.6e} m",
        s.max_abs_body_error, s.rms_body_error, s.final_body_error
    );
    println!(
        "  thrusters      impulse {:.6} N s   firings {} ({} + {})   on-time [{:.4}, {:.4}] s   work {:.6} J",
        s.thruster_impulse, s.firings, s.firings_each[0], s.firings_each[1], s.thruster_on_time[0], s.thruster_on_time[1], s.thruster_work
    );
    if let Some(m) = s.propellant_mass {
        println!("  propellant     {m:.6} kg");
    }
    if s.sliding_phases > 0 {
        println!(
            "  sliding        {} phases, {:.6} s (ideal relay: Filippov duty-cycle averaging)",
            s.sliding_phases, s.sliding_time
        );
    }
    if let (Some(min), Some(max), Some(reach)) = (s.distance_min, s.distance_max, s.reach) {
        println!(
            "  manipulators   energy {:.6} J (with recuperation {:.6} J)   d1 in [{:.4}, {:.4}] m   d2 in [{:.4}, {:.4}] m   reach {} m{}",
            s.manipulator_energy,
            s.manipulator_energy_recuperated,
            min[0],
            max[0],
            min[1],
            max[1],
            reach,
            if s.within_reach { "" } else { "   OUT OF REACH" }
        );
    }
    println!(
        "  integrator     {} steps ({} rejected), {} rhs evaluations, {} events, {:.3} ms",
        s.steps,
        s.rejected_steps,
        s.rhs_evals,
        s.events,
        s.solver_seconds * 1e3
    );
}
