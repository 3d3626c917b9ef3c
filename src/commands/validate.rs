//! `oosim validate`: check files without running them.

use std::path::PathBuf;
use std::process::ExitCode;

use oosim_scenario::assemble::ClosedLoop;

use crate::exit;

/// Validates every file; exit 2 if any is invalid.
pub fn validate(paths: &[PathBuf]) -> ExitCode {
    let mut ok = true;
    for path in paths {
        if super::run_planar::is_planar_file(path) {
            match super::run_planar::load(path) {
                Some((s, _)) => println!("{}: ok ({}, planar)", path.display(), s.name),
                None => ok = false,
            }
            continue;
        }
        match super::load::load(path) {
            Some(s) => match ClosedLoop::from_scenario(&s, 0) {
                Ok(_) => println!("{}: ok ({})", path.display(), s.name),
                Err(e) => {
                    eprintln!("{}: {e}", path.display());
                    ok = false;
                }
            },
            None => ok = false,
        }
    }
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(exit::USAGE)
    }
}
