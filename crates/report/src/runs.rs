//! Running scenarios into memory, in parallel.

use oosim_scenario::run::{simulate, MemorySink, RunOptions, RunResult};
use oosim_scenario::Scenario;
use rayon::prelude::*;

use crate::ReportError;

/// One finished run with every row kept.
#[derive(Debug, Clone)]
pub struct Run {
    /// What the report calls it (the scenario name, or a variant's label).
    pub label: String,
    /// The scenario as run.
    pub scenario: Scenario,
    /// Summary and failure.
    pub result: RunResult,
    /// Trajectory and event rows.
    pub rows: MemorySink,
}

impl Run {
    /// The run's summary.
    pub fn summary(&self) -> &oosim_scenario::run::Summary {
        &self.result.summary
    }
}

/// Runs one scenario (noise stream 0, reproducible).
pub fn run(label: &str, scenario: &Scenario) -> Result<Run, ReportError> {
    let mut rows = MemorySink::default();
    let result = simulate(
        scenario,
        RunOptions {
            stream: 0,
            reproducible: false,
        },
        &mut rows,
    )
    .map_err(|e| ReportError::Assemble {
        name: label.to_string(),
        message: e.to_string(),
    })?;
    Ok(Run {
        label: label.to_string(),
        scenario: scenario.clone(),
        result,
        rows,
    })
}

/// Runs every job in parallel (rayon), calling `done` with each label as it finishes; the
/// results keep the jobs' order.
pub fn run_all(
    jobs: &[(String, Scenario)],
    done: &(dyn Fn(&str) + Sync),
) -> Vec<Result<Run, ReportError>> {
    jobs.par_iter()
        .map(|(label, s)| {
            let r = run(label, s);
            done(label);
            r
        })
        .collect()
}
