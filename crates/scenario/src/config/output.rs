//! `[output]`: what the run records.

use serde::{Deserialize, Serialize};

/// The trajectory output grid, and the band of the settling time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OutputConfig {
    /// Spacing of the uniform trajectory grid, in s; `0` records events only
    /// (default: `0.1`; >= 0).
    pub step: f64,
    /// Half-width of the band around zero body error that `settling_time` in summary.json
    /// measures, in m (> 0; default when absent: 2 % of the reference's step, or 0.01 m
    /// when the reference has no step, as a sine; docs/outputs.md, "Metrics").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub settling_band: Option<f64>,
}

impl Default for OutputConfig {
    fn default() -> Self {
        Self {
            step: 0.1,
            settling_band: None,
        }
    }
}
