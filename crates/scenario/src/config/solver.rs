//! `[solver]`: integrator tolerances.

use serde::{Deserialize, Serialize};

/// The integrator settings a scenario may change; the rest keep the defaults of
/// [`oosim_hybrid::SolverConfig`]. Tolerances are scalars: the state layout (and any
/// quadrature components the assembly adds) is not part of the file format.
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
}

impl Default for SolverSection {
    fn default() -> Self {
        Self {
            rtol: 1e-9,
            atol: 1e-12,
            h_max: None,
        }
    }
}
