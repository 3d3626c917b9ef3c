//! `oosim run`: one scenario to events.csv, trajectory.csv, summary.json, and a one-screen
//! summary on the terminal.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use oosim_scenario::run::{run_to_dir_with, RunError, RunOptions, Summary};

use crate::exit;

/// Runs `path` into `out` (default `out/<name>`).
pub fn run(path: &Path, out: Option<PathBuf>, reproducible: bool, quiet: bool) -> ExitCode {
    if super::run_planar::is_planar_file(path) {
        return super::run_planar::run(path, out, quiet);
    }
    let Some((scenario, provenance)) = super::load::load_with_provenance(path) else {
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
    match run_to_dir_with(
        &scenario,
        &dir,
        RunOptions {
            stream: 0,
            reproducible,
        },
        &provenance,
    ) {
        Ok((result, files)) => {
            warn_reach(&result.summary);
            if !quiet {
                print_summary(&result.summary, result.solver_seconds);
                println!(
                    "wrote {}, {}, {}, {}",
                    files.events.display(),
                    files.trajectory.display(),
                    files.summary.display(),
                    dir.join("scenario.toml").display()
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

/// One warning line on stderr if the robots left the manipulator reach: which distance, when
/// it first left `(0, reach)` and how many times it did.
pub fn warn_reach(s: &Summary) {
    if let (Some(v), Some(reach)) = (&s.first_reach_violation, s.reach) {
        let side = if v.value <= 0.5 * reach {
            "reached 0 (the robot touches the body)"
        } else {
            "exceeded the reach"
        };
        eprintln!(
            "warning: {}: the robots leave the manipulator reach: {} {side}, {} = {} m (reach {} m), first at t = {} s; {} violation{} in all",
            s.name,
            v.distance,
            v.distance,
            v.value,
            reach,
            v.t,
            s.reach_violations,
            if s.reach_violations == 1 { "" } else { "s" }
        );
    }
}

/// The one-screen summary; `solver_seconds` is the measured wall time of the simulation (s),
/// which the summary itself holds as 0 when reproducible bytes were asked for.
pub fn print_summary(s: &Summary, solver_seconds: f64) {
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
            match (s.within_reach, &s.contacts) {
                (true, _) => "",
                // With stops the distances cannot leave the stroke: an arm reached one of its ends.
                (false, Some(_)) => "   AT A STOP",
                (false, None) => "   OUT OF REACH",
            }
        );
    }
    if let Some(c) = &s.contacts {
        println!(
            "  contacts       impacts [{}, {}] (largest {:.6} N s, {:.6} J dissipated), accumulations [{}, {}], locked [{:.6}, {:.6}] s, out of contact [{:.6}, {:.6}] s, contacts lost [{}, {}]",
            c.impacts[0],
            c.impacts[1],
            c.largest_impact_impulse,
            c.impact_energy_dissipated,
            c.accumulations[0],
            c.accumulations[1],
            c.time_locked[0],
            c.time_locked[1],
            c.time_out_of_contact[0],
            c.time_out_of_contact[1],
            c.contact_losses[0],
            c.contact_losses[1],
        );
    }
    println!(
        "  integrator     {} steps ({} rejected), {} rhs evaluations, {} events, {:.3} ms",
        s.steps,
        s.rejected_steps,
        s.rhs_evals,
        s.events,
        solver_seconds * 1e3
    );
}
