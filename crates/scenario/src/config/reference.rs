//! `[reference]`: the desired body trajectory x_d(t).

use serde::{Deserialize, Serialize};

/// The desired body position x_d(t), chosen by `kind` (required section).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ReferenceConfig {
    /// Trapezoidal velocity: accelerate, cruise, decelerate, hold.
    Trapezoid(TrapezoidConfig),
    /// x_d = offset + amplitude sin(omega t + phase).
    Sine(SineConfig),
    /// x_d = position for all t.
    Hold(HoldConfig),
    /// Waypoints joined by a C2 piecewise quintic.
    Waypoints(WaypointsConfig),
}

impl ReferenceConfig {
    /// The `kind` string of this reference, as written in TOML.
    pub fn kind(&self) -> &'static str {
        match self {
            ReferenceConfig::Trapezoid(_) => "trapezoid",
            ReferenceConfig::Sine(_) => "sine",
            ReferenceConfig::Hold(_) => "hold",
            ReferenceConfig::Waypoints(_) => "waypoints",
        }
    }

    /// Largest |x_d''| over all time, in m/s^2.
    pub fn peak_acceleration(&self) -> f64 {
        match self {
            ReferenceConfig::Trapezoid(r) => r.accel.abs(),
            ReferenceConfig::Sine(r) => r.amplitude.abs() * r.omega * r.omega,
            ReferenceConfig::Hold(_) => 0.0,
            ReferenceConfig::Waypoints(w) => w.interpolant().map_or(0.0, |w| w.peak(2)),
        }
    }

    /// Largest |x_d'| over all time, in m/s.
    pub fn peak_speed(&self) -> f64 {
        match self {
            ReferenceConfig::Trapezoid(r) => (r.accel * r.ramp_time).abs(),
            ReferenceConfig::Sine(r) => (r.amplitude * r.omega).abs(),
            ReferenceConfig::Hold(_) => 0.0,
            ReferenceConfig::Waypoints(w) => w.interpolant().map_or(0.0, |w| w.peak(1)),
        }
    }
}

/// `kind = "trapezoid"`: x_d = 0 until `start`, then accelerate at `accel` for `ramp_time`,
/// cruise at `accel * ramp_time` for `cruise_time`, decelerate at `-accel` for `ramp_time`,
/// hold. `accel`, `ramp_time` and `cruise_time` are required.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrapezoidConfig {
    /// Acceleration of the ramps, in m/s^2; negative moves towards -x (required; != 0).
    pub accel: f64,
    /// Duration of each ramp, in s (required; > 0).
    pub ramp_time: f64,
    /// Duration of the cruise, in s (required; >= 0).
    pub cruise_time: f64,
    /// Time the first ramp starts, in s (default: `0.0`; >= 0).
    #[serde(default)]
    pub start: f64,
}

/// `kind = "sine"`: x_d = offset + amplitude sin(omega t + phase). `amplitude` and `omega`
/// are required.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SineConfig {
    /// Amplitude, in m (required).
    pub amplitude: f64,
    /// Angular frequency, in rad/s (required; > 0).
    pub omega: f64,
    /// Phase at t = 0, in rad (default: `0.0`).
    #[serde(default)]
    pub phase: f64,
    /// Centre of the oscillation, in m (default: `0.0`).
    #[serde(default)]
    pub offset: f64,
}

/// `kind = "hold"`: a constant set point. `position` is required.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HoldConfig {
    /// Desired body position, in m (required).
    pub position: f64,
}

/// `kind = "waypoints"`: x_d through the points `(times[i], positions[i])` (and
/// `velocities[i]`, if given), joined by a piecewise quintic continuous in position, velocity
/// and acceleration (see `oosim_controllers::Waypoints`). The points are written inline
/// (`times` and `positions` required, `velocities` optional) or read from `file`, a CSV file
/// whose header is `t,x` or `t,x,v`, named relative to the scenario file; one or the other.
/// The loader reads the file into `times`, `positions` and `velocities` and clears `file`, so
/// the resolved scenario holds the points themselves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaypointsConfig {
    /// Waypoint times, in s (strictly increasing, at least 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub times: Option<Vec<f64>>,
    /// Desired body positions at `times`, in m (as many as `times`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub positions: Option<Vec<f64>>,
    /// Desired body velocities at `times`, in m/s (default: estimated from the positions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocities: Option<Vec<f64>>,
    /// A CSV file of the waypoints (header `t,x[,v]`), relative to the scenario file
    /// (instead of `times`, `positions`, `velocities`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
}

impl WaypointsConfig {
    /// The interpolant of the inline points, or `None` if they are absent or invalid.
    pub fn interpolant(&self) -> Option<oosim_controllers::Waypoints> {
        let (t, x) = (self.times.clone()?, self.positions.clone()?);
        oosim_controllers::Waypoints::new(t, x, self.velocities.clone()).ok()
    }
}
