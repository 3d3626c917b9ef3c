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
}

/// The largest accepted `solver.guard_samples`: each sample costs one evaluation of every
/// guard per step.
pub const GUARD_SAMPLES_MAX: usize = 64;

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
        }
    }
}
