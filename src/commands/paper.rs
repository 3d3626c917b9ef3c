//! `oosim paper`: every scenario under `scenarios/paper/` and every planar scenario under
//! `scenarios/planar/` beside it into `report.md` and `report.html`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use oosim_report::planar::PlanarInput;
use oosim_scenario::run::{claim, DirLock, Layout};
use oosim_scenario::Scenario;

use crate::exit;

/// The progress bar for `n` runs (drawn only on a terminal).
pub fn progress(n: usize, quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(n as u64);
    if let Ok(style) =
        ProgressStyle::with_template("{spinner} {pos}/{len} runs {wide_bar} {elapsed} {msg}")
    {
        bar.set_style(style);
    }
    bar
}

/// Loads every `*.toml` of `dir` in name order; `None` (after printing why) if any fails.
pub fn load_dir(dir: &Path) -> Option<Vec<Scenario>> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) => {
            eprintln!("error: reading {}: {e}", dir.display());
            return None;
        }
    };
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    if paths.is_empty() {
        eprintln!("error: no scenario (*.toml) in {}", dir.display());
        return None;
    }
    let mut out = Vec::new();
    let mut ok = true;
    for p in &paths {
        match super::load::load(p) {
            Some(s) => out.push(s),
            None => ok = false,
        }
    }
    ok.then_some(out)
}

/// What `paper` and `compare` write into their directory (the report's own temporary names
/// are `NAME.tmp`).
const REPORT_LAYOUT: Layout<'static> = Layout {
    files: &[
        "report.md",
        "report.html",
        "report.md.tmp",
        "report.html.tmp",
    ],
    dirs: &["figures"],
};

/// Claims the report directory `out` before anything is run (see
/// `oosim_scenario::run::claim`); on failure prints why and returns `None`.
pub fn claim_report_dir(out: &Path) -> Option<DirLock> {
    match claim(out, REPORT_LAYOUT) {
        Ok(lock) => Some(lock),
        Err(e) => {
            eprintln!("error: {e}; nothing was run");
            None
        }
    }
}

/// Writes a report document and tells where; the exit status from its failed runs.
pub fn finish(
    doc: &oosim_report::doc::Document,
    out: &Path,
    failed: &[String],
    quiet: bool,
) -> ExitCode {
    match doc.write(out) {
        Ok([md, html]) => {
            if !quiet {
                println!("wrote {} and {}", md.display(), html.display());
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(exit::RUN_FAILED);
        }
    }
    if failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        eprintln!(
            "error: {} run(s) failed part-way: {}",
            failed.len(),
            failed.join(", ")
        );
        ExitCode::from(exit::RUN_FAILED)
    }
}

/// The planar scenarios beside the paper's directory `dir` (`scenarios/planar` beside
/// `scenarios/paper`): every `*.toml` there, each loaded with its located diagnostic printed
/// on failure (`None`: exit status 2). Without that directory, or with no file in it, the
/// report's planar section says "Not run" and why.
fn planar_input(dir: &Path) -> Option<PlanarInput> {
    let planar = oosim_report::planar::sibling_dir(dir);
    let files = match oosim_report::planar::toml_files(&planar) {
        Ok(f) if !f.is_empty() => f,
        _ => return Some(PlanarInput::beside(dir)),
    };
    let mut loaded = Vec::new();
    let mut ok = true;
    for p in &files {
        match super::run_planar::load(p) {
            Some((s, _)) => loaded.push(s),
            None => ok = false,
        }
    }
    if !ok {
        return None;
    }
    match PlanarInput::from_loaded(&planar, loaded) {
        Ok(input) => Some(input),
        Err(e) => {
            eprintln!("error: {}: {e}", planar.display());
            None
        }
    }
}

/// Runs the paper's scenarios from `scenarios` (default `scenarios/paper`) and the planar
/// scenarios beside them into `out` (default `report/`).
pub fn paper(scenarios: Option<PathBuf>, out: Option<PathBuf>, quiet: bool) -> ExitCode {
    let given = scenarios.is_some();
    let dir = scenarios.unwrap_or_else(|| PathBuf::from(oosim_report::paper::DEFAULT_SCENARIOS));
    let out = out.unwrap_or_else(|| PathBuf::from("report"));
    if !dir.is_dir() {
        eprintln!(
            "error: {}",
            oosim_report::paper::scenarios_not_found(&dir, given)
        );
        return ExitCode::from(exit::USAGE);
    }
    let Some(loaded) = load_dir(&dir) else {
        return ExitCode::from(exit::USAGE);
    };
    let Some(planar) = planar_input(&dir) else {
        return ExitCode::from(exit::USAGE);
    };
    let Some(_lock) = claim_report_dir(&out) else {
        return ExitCode::from(exit::USAGE);
    };
    let start = Instant::now();
    let runs = oosim_report::paper::job_count(&loaded) + planar.loaded().len();
    let bar = progress(runs, quiet);
    let result = oosim_report::paper::paper_with(&dir, &loaded, &planar, &|label| {
        bar.set_message(label.to_string());
        bar.inc(1);
    });
    bar.finish_and_clear();
    match result {
        Ok(report) => {
            let code = finish(&report.document, &out, &report.failed, quiet);
            if !quiet {
                println!(
                    "{} runs in {:.2} s",
                    report.runs.len() + report.planar.len(),
                    start.elapsed().as_secs_f64()
                );
            }
            code
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(exit::USAGE)
        }
    }
}
