//! `oosim compare`: scenarios side by side into `report.md` and `report.html`.

use std::path::PathBuf;
use std::process::ExitCode;

use crate::exit;

/// Compares `paths` into `out` (default `compare/`).
pub fn compare(paths: &[PathBuf], out: Option<PathBuf>, quiet: bool) -> ExitCode {
    let mut scenarios = Vec::new();
    let mut ok = true;
    for p in paths {
        match super::load::load(p) {
            Some(s) => scenarios.push(s),
            None => ok = false,
        }
    }
    if !ok {
        return ExitCode::from(exit::USAGE);
    }
    let out = out.unwrap_or_else(|| PathBuf::from("compare"));
    let Some(_lock) = super::paper::claim_report_dir(&out) else {
        return ExitCode::from(exit::USAGE);
    };
    let bar = super::paper::progress(scenarios.len(), quiet);
    let result = oosim_report::compare::compare(&scenarios, &|label| {
        bar.set_message(label.to_string());
        bar.inc(1);
    });
    bar.finish_and_clear();
    match result {
        Ok(report) => super::paper::finish(&report.document, &out, &report.failed, quiet),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(exit::USAGE)
        }
    }
}
