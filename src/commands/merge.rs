//! `oosim merge`: the shards of one sweep into one runs.csv and report.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use oosim_report::sweep;

use crate::exit;

/// Merges `dirs` into `out`; `force` replaces a sweep already in `out`.
pub fn merge(dirs: &[PathBuf], out: &Path, force: bool, quiet: bool) -> ExitCode {
    let meta = match sweep::merge_with(dirs, out, force) {
        Ok(m) => m,
        Err(e @ sweep::MergeError::Write(_)) => {
            eprintln!("error: {e}");
            return ExitCode::from(exit::RUN_FAILED);
        }
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(exit::USAGE);
        }
    };
    match sweep::write_report(out) {
        Ok(report) => {
            if !quiet {
                println!(
                    "{}: merged {} runs from {} director{} into {}; report {}",
                    meta.name,
                    meta.runs_total,
                    dirs.len(),
                    if dirs.len() == 1 { "y" } else { "ies" },
                    out.join("runs.csv").display(),
                    report.display()
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: writing the report: {e}");
            ExitCode::from(exit::RUN_FAILED)
        }
    }
}
