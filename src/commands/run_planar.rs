//! `oosim run` and `oosim validate` on a planar scenario (`[plant] kind = "planar"`): the same
//! outputs and exit codes as the one-dimensional run.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use oosim_scenario::planar::{run_planar_to_dir, PlanarScenario};
use oosim_scenario::run::{Provenance, RunError};

use super::load::Rendered;
use crate::exit;

/// Whether the file at `path` is a planar scenario (an unreadable or non-UTF-8 file is not:
/// the one-dimensional loader reports it).
pub fn is_planar_file(path: &Path) -> bool {
    oosim_scenario::read_input_file(path)
        .ok()
        .and_then(|b| String::from_utf8(b).ok())
        .is_some_and(|s| oosim_scenario::planar::is_planar(&s))
}

/// Loads a planar scenario, printing its located error (exit status 2 follows) if it is invalid.
pub fn load(path: &Path) -> Option<(PlanarScenario, Vec<u8>)> {
    match PlanarScenario::from_path(path) {
        Ok(x) => Some(x),
        Err(e) => {
            eprintln!("{}", Rendered(&e));
            None
        }
    }
}

/// Runs the planar scenario at `path` into `out` (default `out/<name>`).
pub fn run(path: &Path, out: Option<PathBuf>, quiet: bool) -> ExitCode {
    let Some((scenario, bytes)) = load(path) else {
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
    match run_planar_to_dir(&scenario, &dir, &Provenance::of_file(&bytes, &[])) {
        Ok((s, files)) => {
            if !quiet {
                println!(
                    "{}: planar, {} robots, t_end = {} s, {} firings, impulse {:.6} N s, {} thrusters disabled by plume",
                    s.name,
                    s.robots,
                    s.t_end,
                    s.firings,
                    s.thruster_impulse,
                    s.disabled_thrusters.len()
                );
                println!(
                    "wrote {}, {}, {}",
                    files.events.display(),
                    files.trajectory.display(),
                    files.summary.display()
                );
            }
            match s.error {
                None => ExitCode::SUCCESS,
                Some(why) => {
                    eprintln!("error: {}: the run failed: {why}", path.display());
                    ExitCode::from(exit::RUN_FAILED)
                }
            }
        }
        Err(e @ RunError::OutputDir { .. }) => {
            eprintln!("error: {}: {e}", path.display());
            ExitCode::from(exit::USAGE)
        }
        Err(e) => {
            eprintln!("error: {}: {e}", path.display());
            ExitCode::from(exit::RUN_FAILED)
        }
    }
}
