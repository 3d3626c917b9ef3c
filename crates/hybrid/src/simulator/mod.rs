//! The event-driven loop and its two propagators.
//!
//! One loop (`run_loop.rs`) advances a segment, brackets the guard crossings on it, cuts it
//! at the earliest event, applies the reset map, detects sliding, counts jumps for Zeno and
//! lands on time events exactly; what differs between the adaptive Dormand–Prince stepper
//! ([`Simulator::run`]) and the exact propagator of affine segments
//! ([`Simulator::run_affine`]) is only how a segment is propagated, how its continuous
//! extension is evaluated and how crossings are bracketed on it (`engine.rs`).
//!
//! - `core`: the state a run shares (model, observer, mode, guards, counters, reports, Zeno);
//! - `run_loop`: the loop; `guards`: the active set and arming at an instant;
//! - `group`: event groups, reset maps, time events; `sliding_phase`: Filippov phases;
//! - `dp5`: the Dormand–Prince propagator; [`crate::exact`]: the exact one.

use serde::Serialize;

use crate::affine::AffineModel;
use crate::config::SolverConfig;
use crate::error::SimError;
use crate::model::HybridModel;
use crate::observer::Observer;
use crate::stats::Stats;

mod core;
mod dp5;
pub(crate) mod engine;
mod group;
mod guards;
pub(crate) mod run_loop;
mod sliding_phase;

pub(crate) use self::core::Core;
use dp5::Dp5;
use run_loop::Run;

/// Why a run ended without failing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case", tag = "reason")]
pub enum EndReason {
    /// The end time was reached.
    ReachedEnd,
    /// A terminal guard fired.
    Terminal {
        /// Guard index.
        guard: usize,
        /// Guard name.
        name: &'static str,
    },
    /// The model's reset map asked to stop ([`crate::JumpAction::Stop`]).
    Stopped,
    /// The observer asked to stop ([`Observer::should_stop`]).
    Interrupted,
}

/// The result of a successful run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Outcome {
    /// Time reached (s).
    pub t: f64,
    /// Why the run ended.
    pub reason: EndReason,
    /// What it cost.
    pub stats: Stats,
}

/// Owns the solver configuration and runs models. See the crate docs for the algorithm.
#[derive(Debug, Clone, Default)]
pub struct Simulator {
    config: SolverConfig,
    stats: Stats,
    exact: crate::exact::ExactSettings,
}

impl Simulator {
    /// A simulator with this configuration.
    pub fn new(config: SolverConfig) -> Self {
        Self {
            config,
            stats: Stats::default(),
            exact: crate::exact::ExactSettings::default(),
        }
    }

    /// The exact engine's settings ([`Simulator::run_affine`]).
    pub fn set_exact_settings(&mut self, settings: crate::exact::ExactSettings) {
        self.exact = settings;
    }

    /// The configuration.
    pub fn config(&self) -> &SolverConfig {
        &self.config
    }

    /// The statistics of the last run, also when it failed.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Integrates `model` from `(t0, x, mode)` to `t_end` (s), reporting to `observer`.
    ///
    /// On return `x` and `mode` hold the final state; on failure, the last accepted state
    /// (the partial run up to the failure has been reported to the observer).
    pub fn run<M: HybridModel, O: Observer<M>>(
        &mut self,
        model: &mut M,
        t0: f64,
        x: &mut [f64],
        mode: &mut M::Mode,
        t_end: f64,
        observer: &mut O,
    ) -> Result<Outcome, SimError> {
        let n = check_start(&self.config, model, t0, x, t_end)?;
        let core = Core::new(&self.config, model, observer, mode, n);
        let eng = Dp5::new(&self.config, n);
        let mut run = Run { core, eng };
        let result = run.integrate(t0, x, t_end);
        self.stats = run.core.stats;
        result
    }

    /// Integrates the affine `model` from `(t0, x, mode)` to `t_end` (s) with the exact
    /// propagator: each segment is `z(t0 + s) = expm(M s) z(t0)` on the augmented state, and
    /// every guard crossing is isolated with a certificate (see [`crate::exact`]). Same
    /// semantics, errors and event records as [`Simulator::run`]; the tolerances and step
    /// controls of the configuration are not used, the event, Zeno and iteration settings are.
    pub fn run_affine<M: AffineModel, O: Observer<M>>(
        &mut self,
        model: &mut M,
        t0: f64,
        x: &mut [f64],
        mode: &mut M::Mode,
        t_end: f64,
        observer: &mut O,
    ) -> Result<Outcome, SimError> {
        let n = check_start(&self.config, model, t0, x, t_end)?;
        let (nz, q) = (model.augmented_dim(), model.quadrature_start());
        if nz <= q || q > n {
            return Err(SimError::InvalidStart {
                what: format!(
                    "augmented state has {nz} components, fewer than the {q} state components \
                     before the quadratures plus the constant 1"
                ),
            });
        }
        let eng = crate::exact::Exact::new(&*model, self.exact);
        let core = Core::new(&self.config, model, observer, mode, n);
        let mut run = Run { core, eng };
        let result = run.integrate(t0, x, t_end);
        self.stats = run.core.stats;
        result
    }
}

/// Validates the configuration and the start of a run; returns the model's dimension.
fn check_start<M: HybridModel>(
    config: &SolverConfig,
    model: &M,
    t0: f64,
    x: &[f64],
    t_end: f64,
) -> Result<usize, SimError> {
    let n = model.dim();
    config.validate(n)?;
    if x.len() != n {
        return Err(SimError::InvalidStart {
            what: format!("state has {} components, the model {}", x.len(), n),
        });
    }
    if !(t0.is_finite() && t_end.is_finite() && t_end >= t0) {
        return Err(SimError::InvalidStart {
            what: format!("time span [{t0}, {t_end}] s"),
        });
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(SimError::InvalidStart {
            what: format!("initial state component {i} is {}", x[i]),
        });
    }
    Ok(n)
}
