//! Desired body trajectories `xd(t)` (paper Section V), one file per kind: `trapezoid.rs`,
//! `sine.rs`, `waypoints.rs` ([`Waypoints`]; the hold is a constant); each smooth piece as an
//! [`Exosystem`].

mod exosystem;
mod sine;
mod trapezoid;
mod waypoints;

pub use exosystem::{Exosystem, EXO_COLUMNS, EXO_DIM_MAX};
pub use waypoints::{WaypointData, Waypoints};

use oosim_plants::Desired;
use serde::{Deserialize, Serialize};

use crate::error::{check, ControllerError};
use trapezoid::Trapezoid;

/// A desired trajectory for the body position `xd(t)` (m), with its derivatives.
///
/// Deserializes from a table with a `kind` tag: `kind = "trapezoid" | "sine" | "hold" |
/// "waypoints"`. Build through the constructors or call [`Reference::validate`] after
/// deserializing (waypoints are validated as they are deserialized).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Reference {
    /// A trapezoidal velocity profile (paper Section V, Fig. 5): hold at `origin` before
    /// `start`, accelerate at `accel` for `ramp_time`, cruise at `accel * ramp_time` for
    /// `cruise_time`, decelerate at `-accel` for `ramp_time`, then hold. The paper's profile is
    /// `accel = 0.05 m/s^2`, `ramp_time = 10 s`, `cruise_time = 40 s`; it ends 25 m further on.
    Trapezoid {
        /// Acceleration of the first ramp (m/s^2); negative moves towards `-x`.
        accel: f64,
        /// Duration of each ramp (s), > 0.
        ramp_time: f64,
        /// Duration of the constant-velocity part (s), >= 0.
        cruise_time: f64,
        /// Time the first ramp begins (s).
        start: f64,
        /// Position held before `start` (m). (default: 0)
        #[serde(default)]
        origin: f64,
    },
    /// A sinusoid `xd = offset + amplitude sin(omega t + phase)` (paper Section V, Fig. 7:
    /// amplitude 5 m, omega 0.07 rad/s).
    Sine {
        /// Amplitude (m).
        amplitude: f64,
        /// Angular frequency (rad/s).
        omega: f64,
        /// Phase at `t = 0` (rad).
        phase: f64,
        /// Centre of the oscillation (m).
        offset: f64,
    },
    /// A constant position (m).
    Hold {
        /// The position held (m).
        position: f64,
    },
    /// Waypoints joined by a C2 piecewise quintic (see [`Waypoints`]); each waypoint is a
    /// breakpoint.
    Waypoints(Waypoints),
}

impl Reference {
    /// A validated trapezoid; see [`Reference::Trapezoid`] for the units.
    pub fn trapezoid(
        accel: f64,
        ramp_time: f64,
        cruise_time: f64,
        start: f64,
        origin: f64,
    ) -> Result<Self, ControllerError> {
        let r = Self::Trapezoid {
            accel,
            ramp_time,
            cruise_time,
            start,
            origin,
        };
        r.validate()?;
        Ok(r)
    }

    /// The paper's trapezoid (Section V): 0.05 m/s^2 for 10 s, 40 s at 0.5 m/s, 10 s braking,
    /// starting at `t = 0` from 0 m.
    pub fn paper_trapezoid() -> Self {
        Self::Trapezoid {
            accel: 0.05,
            ramp_time: 10.0,
            cruise_time: 40.0,
            start: 0.0,
            origin: 0.0,
        }
    }

    /// A validated sinusoid; see [`Reference::Sine`] for the units.
    pub fn sine(
        amplitude: f64,
        omega: f64,
        phase: f64,
        offset: f64,
    ) -> Result<Self, ControllerError> {
        let r = Self::Sine {
            amplitude,
            omega,
            phase,
            offset,
        };
        r.validate()?;
        Ok(r)
    }

    /// A validated constant position (m).
    pub fn hold(position: f64) -> Result<Self, ControllerError> {
        let r = Self::Hold { position };
        r.validate()?;
        Ok(r)
    }

    /// Validated waypoints; see [`Waypoints::new`] for the units and checks.
    pub fn waypoints(
        times: Vec<f64>,
        positions: Vec<f64>,
        velocities: Option<Vec<f64>>,
    ) -> Result<Self, ControllerError> {
        Ok(Self::Waypoints(Waypoints::new(
            times, positions, velocities,
        )?))
    }

    /// Checks every parameter: all finite, `ramp_time > 0`, `cruise_time >= 0` (waypoints are
    /// checked when they are built).
    pub fn validate(&self) -> Result<(), ControllerError> {
        match *self {
            Self::Trapezoid {
                accel,
                ramp_time,
                cruise_time,
                start,
                origin,
            } => {
                check(accel.is_finite(), "accel", accel, "finite (m/s^2)")?;
                check(
                    ramp_time.is_finite() && ramp_time > 0.0,
                    "ramp_time",
                    ramp_time,
                    "finite and > 0 s",
                )?;
                check(
                    cruise_time.is_finite() && cruise_time >= 0.0,
                    "cruise_time",
                    cruise_time,
                    "finite and >= 0 s",
                )?;
                check(start.is_finite(), "start", start, "finite (s)")?;
                check(origin.is_finite(), "origin", origin, "finite (m)")
            }
            Self::Sine {
                amplitude,
                omega,
                phase,
                offset,
            } => {
                check(amplitude.is_finite(), "amplitude", amplitude, "finite (m)")?;
                check(omega.is_finite(), "omega", omega, "finite (rad/s)")?;
                check(phase.is_finite(), "phase", phase, "finite (rad)")?;
                check(offset.is_finite(), "offset", offset, "finite (m)")
            }
            Self::Hold { position } => {
                check(position.is_finite(), "position", position, "finite (m)")
            }
            Self::Waypoints(_) => Ok(()),
        }
    }

    /// The trapezoid's parameters, if this is one.
    #[inline]
    fn as_trapezoid(&self) -> Option<Trapezoid> {
        match *self {
            Self::Trapezoid {
                accel,
                ramp_time,
                cruise_time,
                start,
                origin,
            } => Some(Trapezoid {
                accel,
                ramp_time,
                cruise_time,
                start,
                origin,
            }),
            _ => None,
        }
    }

    /// `[xd, xd', xd'', xd''']` (m, m/s, m/s^2, m/s^3) at time `t` (s). At a breakpoint
    /// (a corner of the trapezoid, a waypoint) every value is that of the piece starting there.
    #[inline]
    pub fn derivatives(&self, t: f64) -> [f64; 4] {
        match self {
            Self::Trapezoid { .. } => self.as_trapezoid().map_or([0.0; 4], |r| r.derivatives(t)),
            &Self::Sine {
                amplitude,
                omega,
                phase,
                offset,
            } => sine::derivatives(amplitude, omega, phase, offset, t),
            &Self::Hold { position } => [position, 0.0, 0.0, 0.0],
            Self::Waypoints(w) => w.derivatives(t),
        }
    }

    /// The desired position `xd(t)` (m).
    #[inline]
    pub fn position(&self, t: f64) -> f64 {
        self.derivatives(t)[0]
    }

    /// The desired velocity `xd'(t)` (m/s).
    #[inline]
    pub fn velocity(&self, t: f64) -> f64 {
        self.derivatives(t)[1]
    }

    /// The desired acceleration `ad = xd''(t)` (m/s^2); piecewise constant for the trapezoid.
    #[inline]
    pub fn acceleration(&self, t: f64) -> f64 {
        self.derivatives(t)[2]
    }

    /// The jerk `xd'''(t)` (m/s^3) within a smooth piece (zero everywhere for the trapezoid,
    /// whose acceleration only jumps at the corners).
    #[inline]
    pub fn jerk(&self, t: f64) -> f64 {
        self.derivatives(t)[3]
    }

    /// Position, velocity and acceleration at `t` (s), as the plants take them.
    #[inline]
    pub fn desired(&self, t: f64) -> Desired {
        let [position, velocity, acceleration, _] = self.derivatives(t);
        Desired {
            position,
            velocity,
            acceleration,
        }
    }

    /// The number of exosystem components this reference uses (the same for all its pieces):
    /// 2 for the trapezoid, the sine and the hold, 5 ([`EXO_DIM_MAX`]) for waypoints.
    pub fn exo_dim(&self) -> usize {
        match self {
            Self::Trapezoid { .. } | Self::Sine { .. } | Self::Hold { .. } => 2,
            Self::Waypoints(_) => EXO_DIM_MAX,
        }
    }

    /// The smooth piece of the reference at `t` (s) as a linear exosystem (see [`Exosystem`]),
    /// with its state at `t`. The piece is selected as in [`Reference::derivatives`] (at a
    /// breakpoint, the piece starting there), so for every `t`,
    /// `exosystem(t).derivatives()` equals `derivatives(t)` up to rounding.
    pub fn exosystem(&self, t: f64) -> Exosystem {
        match self {
            Self::Trapezoid { .. } => self
                .as_trapezoid()
                .map_or(Exosystem::zero(2), |r| r.exosystem(t)),
            &Self::Hold { position } => Exosystem::constant_acceleration(position, 0.0, 0.0),
            &Self::Sine {
                amplitude,
                omega,
                phase,
                offset,
            } => sine::exosystem(amplitude, omega, phase, offset, t),
            Self::Waypoints(w) => w.exosystem(t),
        }
    }

    /// The first breakpoint strictly after `t` (s) where a piece ends (a corner of the
    /// trapezoid, where the acceleration jumps; a waypoint, where the jerk does), or `None`.
    /// The integrator should stop there exactly (a time event) and re-evaluate any command
    /// that depends on `ad`. A trapezoid whose cruise is zero long has one corner there, not two.
    pub fn next_breakpoint(&self, t: f64) -> Option<f64> {
        match self {
            Self::Trapezoid { .. } => self.as_trapezoid().and_then(|r| r.next_breakpoint(t)),
            Self::Sine { .. } | Self::Hold { .. } => None,
            Self::Waypoints(w) => w.next_breakpoint(t),
        }
    }
}

#[cfg(test)]
mod tests;
