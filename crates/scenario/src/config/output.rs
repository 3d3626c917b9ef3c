//! `[output]`: what the run records.

use serde::{Deserialize, Serialize};

/// The trajectory output grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OutputConfig {
    /// Spacing of the uniform trajectory grid, in s; `0` records events only
    /// (default: `0.1`; >= 0).
    pub step: f64,
}

impl Default for OutputConfig {
    fn default() -> Self {
        Self { step: 0.1 }
    }
}
