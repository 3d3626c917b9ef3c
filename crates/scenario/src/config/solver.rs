//! `[solver]`: integrator tolerances and the limits that stop a run that cannot go on.

use serde::{Deserialize, Serialize};

/// The integrator settings a scenario may change; the rest keep the defaults of
/// [`oosim_hybrid::SolverConfig`]. Tolerances are scalars: the state layout (and any
/// quadrature components the assembly adds) is not part of the file format.
///
/// The limits (`max_steps`, `zeno_max_jumps` within `zeno_window`) are what turns a run that
/// cannot finish into a failed run with partial outputs instead of a hang; their defaults are
/// those of [`oosim_hybrid::SolverConfig::default`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolverSection {
    /// Relative tolerance of the local error (default: `1e-9`; in [1e-14, 1e-2]).
    pub rtol: f64,
    /// Absolute tolerance of the local error (default: `1e-12`; in (0, 1]).
    pub atol: f64,
    /// Largest step, in s (default: none, bounded by the run only; > 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub h_max: Option<f64>,
    /// Largest number of step attempts (accepted plus rejected) before the run fails with
    /// "too many steps" (default: `100_000_000`; >= 1).
    pub max_steps: u64,
    /// Zeno guard: more than this many jumps within `zeno_window` stop the run
    /// (default: `200`; >= 1).
    pub zeno_max_jumps: usize,
    /// Zeno guard window, in s (default: `1e-6`; >= 0, finite).
    pub zeno_window: f64,
    /// Interior points of each step at which the guards are sampled, on top of both ends, so
    /// that two crossings within one step are caught (default: `4`; in [0, 64]); a step cut
    /// short by a time event keeps the spacing of the step the integrator chose.
    pub guard_samples: usize,
    /// How the components' local error estimates combine: `"max"` (every component of the
    /// state within `atol + rtol |y|` in every step) or `"rms"` (their root mean square, the
    /// classic `dopri5` norm, which lets one component carry up to `sqrt(dim)` times that).
    /// Default: `"max"`: the thruster commands depend on a few components, and with the
    /// root mean square over the plant and the quadratures their errors, hence the
    /// switching times, are several times larger at the same `rtol` (docs/integrator.md).
    pub error_norm: oosim_hybrid::ErrorNorm,
    /// Which engine propagates the closed loop: `"exact"` (segment by segment with the
    /// matrix exponential of the loop's affine description; only for a loop that is affine
    /// within each mode, else the file is rejected), `"dp5"` (the adaptive Dormand-Prince
    /// integrator) or `"auto"` (exact where the assembled loop is affine, DP5 otherwise).
    /// Default: `"auto"`.
    pub method: Method,
}

/// `solver.method`: the engine a scenario asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The exact engine; a validation error on a loop that is not affine.
    Exact,
    /// The adaptive Dormand-Prince 5(4) integrator.
    Dp5,
    /// Exact where the assembled loop is affine, DP5 otherwise.
    #[default]
    Auto,
}

/// The engine that ran (`summary.json`'s `engine`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Engine {
    /// Exact propagation of the affine segments.
    Exact,
    /// The adaptive Dormand-Prince 5(4) integrator.
    Dp5,
}

impl Engine {
    /// The name `summary.json` writes.
    pub fn name(self) -> &'static str {
        match self {
            Engine::Exact => "exact",
            Engine::Dp5 => "dp5",
        }
    }
}

/// Whether `"auto"` picks the exact engine for an affine loop. Not yet: every scenario file
/// runs with `Simulator::run_affine` (same event kinds as DP5 on all but
/// `examples/ideal_relay_pd.toml`, where the exact engine stays on its sliding surface to the
/// end), but it is still slower than DP5 at the files' `rtol` on most of them
/// (docs/exact_engine.md, "Costs measured"), so the default stays DP5 until it is at DP5's cost
/// or better.
pub const AUTO_CHOOSES_EXACT: bool = false;

impl Method {
    /// The engine this method selects for a loop that is (`affine`) or is not affine, or
    /// `Err` for `"exact"` on a loop that is not.
    pub fn engine(self, affine: bool) -> Result<Engine, &'static str> {
        match (self, affine) {
            (Method::Exact, false) => {
                Err("the exact engine needs a loop that is affine within each mode")
            }
            (Method::Exact, true) => Ok(Engine::Exact),
            // Until the exact engine meets its bar on every scenario file (see
            // docs/scenarios.md), "auto" keeps the DP5 integrator.
            (Method::Auto, true) if !AUTO_CHOOSES_EXACT => Ok(Engine::Dp5),
            (Method::Auto, true) => Ok(Engine::Exact),
            (Method::Dp5, _) | (Method::Auto, false) => Ok(Engine::Dp5),
        }
    }
}

/// The validation finding for `solver.method`, if any: `"exact"` on a scenario whose assembled
/// loop is not affine. A scenario that does not assemble is left to the other checks.
/// Returns the message, the value found and what is allowed.
pub(crate) fn method_conflict(s: &super::Scenario) -> Option<(String, String, &'static str)> {
    if s.solver.method != Method::Exact {
        return None;
    }
    let (model, _, _) = crate::assemble::ClosedLoop::from_scenario(s, 0).ok()?;
    let why = model.affine().err()?;
    Some((
        format!(
            "`solver.method` = \"exact\" needs a closed loop that is affine within each mode, and this one is not: {}",
            why.0
        ),
        "\"exact\"".to_owned(),
        "\"dp5\" or \"auto\" (exact where the loop is affine)",
    ))
}

/// The largest accepted `solver.guard_samples`: each sample costs one evaluation of every
/// guard per step.
pub const GUARD_SAMPLES_MAX: usize = 64;

impl SolverSection {
    /// The integrator configuration: [`oosim_hybrid::SolverConfig::default`] with these
    /// tolerances, limits, guard sampling and, when given, the largest step (s).
    pub fn to_solver_config(&self) -> oosim_hybrid::SolverConfig {
        let s = self;
        let mut config = oosim_hybrid::SolverConfig::with_tolerances(s.rtol, s.atol);
        if let Some(h_max) = s.h_max {
            config.h_max = h_max;
        }
        config.max_steps = s.max_steps;
        config.zeno_max_jumps = s.zeno_max_jumps;
        config.zeno_window = s.zeno_window;
        config.guard_samples = s.guard_samples;
        config.error_norm = s.error_norm;
        config
    }
}

impl Default for SolverSection {
    fn default() -> Self {
        let d = oosim_hybrid::SolverConfig::default();
        Self {
            rtol: 1e-9,
            atol: 1e-12,
            h_max: None,
            max_steps: d.max_steps,
            zeno_max_jumps: d.zeno_max_jumps,
            zeno_window: d.zeno_window,
            guard_samples: d.guard_samples,
            error_norm: oosim_hybrid::ErrorNorm::Max,
            method: Method::Auto,
        }
    }
}
