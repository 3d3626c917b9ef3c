//! `[thrusters]`: the two on-off thrusters and their valves.

use serde::{Deserialize, Serialize};

/// The on-off thrusters: thruster1 pushes +x (on the left robot), thruster2 pushes -x (on the
/// right robot). Thruster i is on while its command passes `trigger` (paper eq. 4 and 9), with
/// the valve effects below.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ThrustersConfig {
    /// Force f_m of an open thruster, in N (default: `50.0`; > 0).
    pub force: f64,
    /// Trigger level f_t of the commanded force, in N (default: `40.0`; > 0).
    pub trigger: f64,
    /// Schmitt-trigger half-width h, in N: on at `trigger + h`, off at `trigger - h`
    /// (default: `0.0`; >= 0 and < `trigger`).
    pub hysteresis: f64,
    /// Shortest time a thruster stays on once fired, in s; the minimum impulse bit is
    /// `force * min_on_time` (default: `0.0`; >= 0).
    pub min_on_time: f64,
    /// Delays [thruster1, thruster2] between command and thrust, in s (default: `[0.0, 0.0]`;
    /// >= 0).
    pub lag: [f64; 2],
    /// Specific impulse, in s, to convert impulse to propellant mass = impulse / (isp g0)
    /// (default: none, no propellant mass is reported; > 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub isp: Option<f64>,
}

impl Default for ThrustersConfig {
    fn default() -> Self {
        Self {
            force: 50.0,
            trigger: 40.0,
            hysteresis: 0.0,
            min_on_time: 0.0,
            lag: [0.0, 0.0],
            isp: None,
        }
    }
}
