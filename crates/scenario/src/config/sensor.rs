//! `[sensor]`: the velocity measurement.

use serde::{Deserialize, Serialize};

/// Measurement of the velocities the controller uses. Positions are exact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorConfig {
    /// Variance of the zero-mean Gaussian noise added to each measured velocity at each
    /// controller sample, in m^2/s^2; needs `controller.sample_period > 0` (default: `0.0`;
    /// >= 0).
    pub velocity_noise_variance: f64,
    /// Seed of the noise generator (default: `1`).
    pub seed: u64,
    /// Stream of the noise generator (ChaCha8's stream for `seed`; default: `0`). A Monte
    /// Carlo sweep writes its sample's index here, so the `scenario.toml` of one of its runs
    /// replays that run's noise on its own.
    pub stream: u64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self {
            velocity_noise_variance: 0.0,
            seed: 1,
            stream: 0,
        }
    }
}
