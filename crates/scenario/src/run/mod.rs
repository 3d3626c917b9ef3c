//! Running a scenario: the closed loop through the hybrid integrator, its rows into a
//! [`Sink`], its figures into a [`Summary`].

mod fault;
mod files;
mod metrics;
mod number;
mod outdir;
mod provenance;
mod recorder;
mod rows;
mod storage;
mod summary;

use std::time::Instant;

use oosim_hybrid::{HybridModel, SimError, Simulator, Stats};

pub use fault::component_name;
pub use files::{
    run_in, run_in_with, run_to_dir, run_to_dir_on, run_to_dir_until, run_to_dir_with, CsvSink,
    OutputFiles, RunError, SUMMARY_RESERVE,
};
pub use metrics::{rest_from, MetricFigures, Metrics, BAND_FRACTION, BAND_WITHOUT_STEP};
pub use number::csv_number;
pub use outdir::{claim, lock_input, DirLock, Layout, OutputDirError, LOCK_FILE, RUN_FILES};
pub use provenance::{resolved_toml, sha256_hex, Provenance, WarningRecord, OOSIM_VERSION};
pub use recorder::{MemorySink, NullSink, Sink};
pub use rows::{classify, classify_rows, EventRow, EventRowKind, TrajectoryRow};
pub use storage::{tmp_name, Storage, StorageFile};
pub use summary::{ContactSummary, ReachViolation, Summary};

use crate::assemble::{AssembleError, ClosedLoop, Quadrature};
use crate::config::{Engine, Scenario};
use recorder::Recorder;

/// How to run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunOptions {
    /// Added (modulo 2^64) to the scenario's `sensor.stream` to pick the noise stream: 0 runs
    /// the scenario as written.
    pub stream: u64,
    /// Write `solver_seconds = 0` so that identical inputs give identical bytes.
    pub reproducible: bool,
}

/// The result of a run that could be assembled: its summary, and the integrator's failure if
/// it failed part-way (the summary then covers the partial run and says `"failed"`).
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The figures.
    pub summary: Summary,
    /// Why the run stopped early, if it did.
    pub failure: Option<RunFailure>,
    /// The measured wall time of the simulation alone (s), also when the summary was asked
    /// for reproducible bytes (and says 0).
    pub solver_seconds: f64,
}

/// Why a run stopped before its end.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RunFailure {
    /// The integrator failed (non-finite state, step underflow, Zeno, ...).
    #[error("{0}")]
    Integrator(#[from] SimError),
    /// Writing an output failed.
    #[error("writing outputs: {0}")]
    Io(String),
    /// The sink stopped the run ([`Sink::should_stop`]), e.g. at a wall-clock limit.
    #[error("{0}")]
    Stopped(String),
}

/// Runs `scenario` and feeds its rows to `sink`.
pub fn simulate<S: Sink>(
    scenario: &Scenario,
    options: RunOptions,
    sink: &mut S,
) -> Result<RunResult, AssembleError> {
    let (mut model, mut x, mut mode) = ClosedLoop::from_scenario(scenario, options.stream)?;
    // `solver.method` against what was assembled (the loader rejects "exact" on a loop that
    // is not affine first, with the file position).
    let engine = scenario
        .solver
        .method
        .engine(model.affine().is_ok())
        .map_err(AssembleError::Combination)?;
    let solver = scenario.to_solver_config();
    let metrics = Metrics::new(
        &model,
        scenario.output.settling_band,
        solver.event_rtol,
        solver.max_root_iterations,
    );
    let mut sim = Simulator::new(solver);
    let mut recorder = Recorder::new(sink, scenario.output.step, scenario.duration, metrics);
    let start = Instant::now();
    let result = match engine {
        Engine::Exact => sim.run_affine(
            &mut model,
            0.0,
            &mut x,
            &mut mode,
            scenario.duration,
            &mut recorder,
        ),
        Engine::Dp5 => sim.run(
            &mut model,
            0.0,
            &mut x,
            &mut mode,
            scenario.duration,
            &mut recorder,
        ),
    };
    let wall = start.elapsed().saturating_sub(recorder.sink_time);
    let stats = sim.stats();
    let (t_end, failure) = match result {
        Ok(outcome) => (
            outcome.t,
            recorder
                .io_error
                .take()
                .map(|e| RunFailure::Io(e.to_string()))
                .or_else(|| recorder.stop_reason().map(RunFailure::Stopped)),
        ),
        Err(e) => (e.time().unwrap_or(0.0), Some(RunFailure::Integrator(e))),
    };
    // The end point is an extremum candidate too.
    let end_signals = model.signals(t_end.min(scenario.duration), &x, &mode, None);
    let mut ex = recorder.extrema.clone();
    ex.max_abs_e0 = ex.max_abs_e0.max(end_signals.e0.abs());
    if model.reach().is_some() {
        for k in 0..2 {
            ex.d_min[k] = ex.d_min[k].min(end_signals.distances[k]);
            ex.d_max[k] = ex.d_max[k].max(end_signals.distances[k]);
        }
    }
    let q = |qq: Quadrature| model.quadrature_index(qq).map_or(0.0, |i| x[i]);
    let impulse = [q(Quadrature::Impulse1), q(Quadrature::Impulse2)];
    let total_impulse = impulse[0] + impulse[1];
    let reach = model.reach();
    let summary = Summary {
        name: scenario.name.clone(),
        oosim_version: OOSIM_VERSION,
        scenario_sha256: None,
        warnings: Vec::new(),
        status: if failure.is_some() { "failed" } else { "ok" },
        error: failure
            .as_ref()
            .map(|f| fault::explain(f, &model, scenario, recorder.last_event.as_ref())),
        t_end,
        max_abs_body_error: ex.max_abs_e0,
        rms_body_error: if t_end > 0.0 {
            (q(Quadrature::BodyErrorSquared).max(0.0) / t_end).sqrt()
        } else {
            end_signals.e0.abs()
        },
        final_body_error: end_signals.e0,
        thruster_impulse: total_impulse,
        thruster_impulse_each: impulse,
        propellant_mass: scenario
            .thrusters
            .isp
            .map(|isp| total_impulse / (isp * oosim_controllers::thruster::G0)),
        firings: ex.firings[0] + ex.firings[1],
        firings_each: ex.firings,
        thruster_on_time: [q(Quadrature::OnTime1), q(Quadrature::OnTime2)],
        sliding_phases: ex.sliding_phases,
        sliding_time: ex.sliding_time,
        thruster_work: q(Quadrature::ThrusterWork),
        manipulator_energy: q(Quadrature::ManipulatorEnergy),
        manipulator_energy_recuperated: q(Quadrature::ManipulatorEnergyRecuperated),
        distance_min: reach.map(|_| ex.d_min),
        distance_max: reach.map(|_| ex.d_max),
        reach,
        reach_violations: ex.reach_violations,
        first_reach_violation: ex
            .first_violation
            .map(|(t, distance, value)| ReachViolation { t, distance, value }),
        within_reach: reach
            .is_none_or(|r| ex.d_min.iter().all(|&d| d > 0.0) && ex.d_max.iter().all(|&d| d < r))
            && model
                .contacts()
                .is_none_or(|_| ex.contacts.stayed_in_stroke()),
        contacts: model.contacts().map(|_| ex.contacts.clone()),
        metrics: recorder
            .metrics
            .figures(&model, t_end.min(scenario.duration), &x),
        engine: engine.name(),
        steps: stats.steps,
        rejected_steps: stats.rejected_steps,
        rhs_evals: stats.rhs_evals,
        events: stats.events,
        solver_seconds: if options.reproducible {
            0.0
        } else {
            wall.as_secs_f64()
        },
    };
    let _ = model.dim();
    Ok(RunResult {
        summary,
        failure,
        solver_seconds: wall.as_secs_f64(),
    })
}

/// The integrator statistics of a summary, for callers that want them as one value.
pub fn stats_of(summary: &Summary) -> Stats {
    Stats {
        steps: summary.steps,
        rejected_steps: summary.rejected_steps,
        rhs_evals: summary.rhs_evals,
        events: summary.events,
        ..Stats::default()
    }
}
