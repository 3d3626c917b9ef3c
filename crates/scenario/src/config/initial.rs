//! `[initial]`: the initial state.

use serde::{Deserialize, Serialize};

/// Initial positions (m) and velocities (m/s); each key may be omitted. For a rigid body only
/// `x0` and `v0` apply.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InitialConfig {
    /// Body position, in m (default: `0.0`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub x0: Option<f64>,
    /// Body velocity, in m/s (default: `0.0`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub v0: Option<f64>,
    /// Left robot position, in m (default: `x0 - reach/2`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub x1: Option<f64>,
    /// Left robot velocity, in m/s (default: `0.0`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub v1: Option<f64>,
    /// Right robot position, in m (default: `x0 + reach/2`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub x2: Option<f64>,
    /// Right robot velocity, in m/s (default: `0.0`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub v2: Option<f64>,
}

/// A fully specified initial state (m, m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialState {
    /// Body position.
    pub x0: f64,
    /// Body velocity.
    pub v0: f64,
    /// Left robot position.
    pub x1: f64,
    /// Left robot velocity.
    pub v1: f64,
    /// Right robot position.
    pub x2: f64,
    /// Right robot velocity.
    pub v2: f64,
}

impl InitialConfig {
    /// Fills in the defaults: at rest, the body at 0 and the robots at `x0 -+ reach/2`, i.e.
    /// where the error variables e1 and e2 of paper eq. 6 vanish.
    pub fn resolve(&self, reach: f64) -> InitialState {
        let x0 = self.x0.unwrap_or(0.0);
        InitialState {
            x0,
            v0: self.v0.unwrap_or(0.0),
            x1: self.x1.unwrap_or(x0 - reach / 2.0),
            v1: self.v1.unwrap_or(0.0),
            x2: self.x2.unwrap_or(x0 + reach / 2.0),
            v2: self.v2.unwrap_or(0.0),
        }
    }
}
