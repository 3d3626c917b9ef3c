//! Desired body trajectories `xd(t)` (paper Section V).

use oosim_plants::Desired;
use serde::{Deserialize, Serialize};

use crate::error::{check, ControllerError};

/// A desired trajectory for the body position `xd(t)` (m), with its derivatives.
///
/// Deserializes from a table with a `kind` tag: `kind = "trapezoid" | "sine" | "hold"`.
/// Build through the constructors or call [`Reference::validate`] after deserializing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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

    /// Checks every parameter: all finite, `ramp_time > 0`, `cruise_time >= 0`.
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
        }
    }

    /// The trapezoid's four corners (s): start, end of ramp, end of cruise, end of braking.
    /// Piece selection and [`Reference::next_breakpoint`] both use these very numbers, so the
    /// integrator landing on a corner sees the piece that starts there.
    #[inline]
    fn corners(start: f64, ramp_time: f64, cruise_time: f64) -> [f64; 4] {
        let t1 = start + ramp_time;
        let t2 = t1 + cruise_time;
        [start, t1, t2, t2 + ramp_time]
    }

    /// `[xd, xd', xd'', xd''']` (m, m/s, m/s^2, m/s^3) at time `t` (s). At a corner of the
    /// trapezoid every value is that of the piece starting there.
    #[inline]
    pub fn derivatives(&self, t: f64) -> [f64; 4] {
        match *self {
            Self::Trapezoid {
                accel: a,
                ramp_time,
                cruise_time,
                start,
                origin,
            } => {
                let [t0, t1, t2, t3] = Self::corners(start, ramp_time, cruise_time);
                let vmax = a * ramp_time;
                let x1 = origin + 0.5 * a * ramp_time * ramp_time;
                let x2 = x1 + vmax * cruise_time;
                if t < t0 {
                    [origin, 0.0, 0.0, 0.0]
                } else if t < t1 {
                    let s = t - t0;
                    [origin + 0.5 * a * s * s, a * s, a, 0.0]
                } else if t < t2 {
                    [x1 + vmax * (t - t1), vmax, 0.0, 0.0]
                } else if t < t3 {
                    let s = t - t2;
                    [x2 + vmax * s - 0.5 * a * s * s, vmax - a * s, -a, 0.0]
                } else {
                    [x2 + 0.5 * vmax * ramp_time, 0.0, 0.0, 0.0]
                }
            }
            Self::Sine {
                amplitude,
                omega,
                phase,
                offset,
            } => {
                let (sin, cos) = (omega * t + phase).sin_cos();
                let w2 = omega * omega;
                [
                    offset + amplitude * sin,
                    amplitude * omega * cos,
                    -amplitude * w2 * sin,
                    -amplitude * w2 * omega * cos,
                ]
            }
            Self::Hold { position } => [position, 0.0, 0.0, 0.0],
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

    /// The smooth piece of the reference at `t` (s) as a linear exosystem (see [`Exosystem`]),
    /// with its state at `t`. The piece is selected as in [`Reference::derivatives`] (at a
    /// corner of the trapezoid, the piece starting there), so for every `t`,
    /// `exosystem(t).derivatives()` equals `derivatives(t)` up to rounding.
    pub fn exosystem(&self, t: f64) -> Exosystem {
        match *self {
            Self::Trapezoid { .. } | Self::Hold { .. } => {
                // Polynomial pieces: w = [xd, xd'] (m, m/s), w1' = w2, w2' = a (the piece's
                // constant acceleration, m/s^2).
                let [x, v, a, _] = self.derivatives(t);
                Exosystem {
                    state: [x, v],
                    matrix: [[0.0, 1.0, 0.0], [0.0, 0.0, a]],
                    outputs: [
                        [1.0, 0.0, 0.0],
                        [0.0, 1.0, 0.0],
                        [0.0, 0.0, a],
                        [0.0, 0.0, 0.0],
                    ],
                }
            }
            Self::Sine {
                amplitude,
                omega,
                phase,
                offset,
            } => {
                // A harmonic oscillator: w = [sin(omega t + phase), cos(omega t + phase)]
                // (dimensionless), w1' = omega w2, w2' = -omega w1. The output coefficients are
                // formed as in `derivatives`, so both give the same products.
                let (sin, cos) = (omega * t + phase).sin_cos();
                let w2 = omega * omega;
                Exosystem {
                    state: [sin, cos],
                    matrix: [[0.0, omega, 0.0], [-omega, 0.0, 0.0]],
                    outputs: [
                        [amplitude, 0.0, offset],
                        [0.0, amplitude * omega, 0.0],
                        [-amplitude * w2, 0.0, 0.0],
                        [0.0, -amplitude * w2 * omega, 0.0],
                    ],
                }
            }
        }
    }

    /// The first corner strictly after `t` (s) where the acceleration jumps, or `None`.
    /// The integrator should stop there exactly (a time event) and re-evaluate any command
    /// that depends on `ad`. A trapezoid whose cruise is zero long has one corner there, not two.
    pub fn next_breakpoint(&self, t: f64) -> Option<f64> {
        match *self {
            Self::Trapezoid {
                ramp_time,
                cruise_time,
                start,
                ..
            } => Self::corners(start, ramp_time, cruise_time)
                .into_iter()
                .find(|&c| c > t),
            Self::Sine { .. } | Self::Hold { .. } => None,
        }
    }
}

/// One smooth piece of a reference as a linear exosystem: a state `w` of two components
/// whose flow and outputs are affine in `[w1, w2, 1]`,
///
/// ```text
/// w' = matrix [w1, w2, 1]^T,    [xd, xd', xd'', xd''']^T = outputs [w1, w2, 1]^T
/// ```
///
/// so that a closed loop that is affine in `xd` and its derivatives is linear in a state
/// augmented with `w` and a constant 1. Trapezoid and hold: `w = [xd, xd']` (m, m/s),
/// polynomial pieces with the piece's constant acceleration in the matrix. Sine:
/// `w = [sin(omega t + phase), cos(omega t + phase)]` (dimensionless), a harmonic oscillator
/// at `omega` (rad/s). The piece is valid until [`Reference::next_breakpoint`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exosystem {
    /// `w` at the instant the piece was taken for (units of the components, see above).
    pub state: [f64; 2],
    /// Rows of `w1'` and `w2'` over `[w1, w2, 1]` (units of `w` per second).
    pub matrix: [[f64; 3]; 2],
    /// Rows of `xd` (m), `xd'` (m/s), `xd''` (m/s^2) and `xd'''` (m/s^3) over `[w1, w2, 1]`.
    pub outputs: [[f64; 3]; 4],
}

impl Exosystem {
    /// `[xd, xd', xd'', xd''']` (m, m/s, m/s^2, m/s^3) at the exosystem's state.
    pub fn derivatives(&self) -> [f64; 4] {
        let [w1, w2] = self.state;
        self.outputs.map(|r| r[0] * w1 + r[1] * w2 + r[2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn paper_trapezoid_closed_form_values() {
        let r = Reference::paper_trapezoid();
        assert_eq!(r.position(-1.0), 0.0);
        assert_relative_eq!(r.position(10.0), 2.5, epsilon = 1e-12);
        assert_relative_eq!(r.velocity(10.0), 0.5, epsilon = 1e-12);
        assert_relative_eq!(r.position(30.0), 12.5, epsilon = 1e-12);
        assert_relative_eq!(r.position(50.0), 22.5, epsilon = 1e-12);
        assert_relative_eq!(
            r.position(55.0),
            22.5 + 0.5 * 5.0 - 0.5 * 0.05 * 25.0,
            epsilon = 1e-12
        );
        assert_relative_eq!(r.velocity(55.0), 0.25, epsilon = 1e-12);
        assert_relative_eq!(r.position(60.0), 25.0, epsilon = 1e-12);
        assert_relative_eq!(r.position(1e4), 25.0, epsilon = 1e-12);
        assert_eq!(r.velocity(1e4), 0.0);
        assert_eq!(r.acceleration(5.0), 0.05);
        assert_eq!(r.acceleration(20.0), 0.0);
        assert_eq!(r.acceleration(55.0), -0.05);
        assert_eq!(r.jerk(5.0), 0.0);
    }

    #[test]
    fn trapezoid_breakpoints_and_corner_values() {
        let r = Reference::trapezoid(0.05, 10.0, 40.0, 2.0, 1.0).unwrap();
        assert_eq!(r.next_breakpoint(-5.0), Some(2.0));
        assert_eq!(r.next_breakpoint(2.0), Some(12.0));
        assert_eq!(r.next_breakpoint(11.999), Some(12.0));
        assert_eq!(r.next_breakpoint(12.0), Some(52.0));
        assert_eq!(r.next_breakpoint(52.0), Some(62.0));
        assert_eq!(r.next_breakpoint(62.0), None);
        // At a corner the value is the piece that starts there.
        assert_eq!(r.acceleration(2.0), 0.05);
        assert_eq!(r.acceleration(12.0), 0.0);
        assert_eq!(r.acceleration(52.0), -0.05);
        assert_eq!(r.acceleration(62.0), 0.0);
        assert_relative_eq!(r.position(62.0), 26.0, epsilon = 1e-12);
    }

    #[test]
    fn trapezoid_is_continuous_in_position_and_velocity_at_corners() {
        let r = Reference::trapezoid(-0.3, 1.7, 0.9, 0.35, -2.0).unwrap();
        let mut t = f64::NEG_INFINITY;
        let mut n = 0;
        while let Some(c) = r.next_breakpoint(t) {
            let eps = 1e-9;
            let (lo, hi) = (r.derivatives(c - eps), r.derivatives(c));
            assert!(
                (lo[0] - hi[0]).abs() < 1e-8,
                "position jumps at {c}: {lo:?} {hi:?}"
            );
            assert!(
                (lo[1] - hi[1]).abs() < 1e-8,
                "velocity jumps at {c}: {lo:?} {hi:?}"
            );
            t = c;
            n += 1;
        }
        assert_eq!(n, 4);
    }

    #[test]
    fn zero_cruise_has_three_distinct_corners() {
        let r = Reference::trapezoid(0.1, 5.0, 0.0, 0.0, 0.0).unwrap();
        assert_eq!(r.next_breakpoint(0.0), Some(5.0));
        assert_eq!(r.next_breakpoint(5.0), Some(10.0));
        assert_relative_eq!(r.position(10.0), 2.5, epsilon = 1e-12);
    }

    /// Velocity, acceleration and jerk are derivatives of the piece they belong to (central
    /// differences away from corners).
    #[test]
    fn derivatives_match_finite_differences() {
        let refs = [
            Reference::sine(5.0, 0.07, 0.3, 1.0).unwrap(),
            Reference::trapezoid(0.05, 10.0, 40.0, 0.0, 0.0).unwrap(),
        ];
        let h = 1e-4;
        for r in refs {
            for &t in &[3.3, 17.0, 55.5, 71.0] {
                let d = |k: usize, t: f64| r.derivatives(t)[k];
                for k in 0..3 {
                    let fd = (d(k, t + h) - d(k, t - h)) / (2.0 * h);
                    assert!(
                        (fd - d(k + 1, t)).abs() < 1e-7 * (1.0 + fd.abs()),
                        "{r:?} k={k} t={t}"
                    );
                }
            }
        }
    }

    #[test]
    fn sine_closed_form() {
        let r = Reference::sine(5.0, 0.07, 0.0, 0.0).unwrap();
        let t = std::f64::consts::FRAC_PI_2 / 0.07;
        assert_relative_eq!(r.position(t), 5.0, epsilon = 1e-12);
        assert_relative_eq!(r.velocity(0.0), 0.35, epsilon = 1e-15);
        assert_relative_eq!(r.acceleration(t), -5.0 * 0.0049, epsilon = 1e-15);
        assert_relative_eq!(r.jerk(0.0), -5.0 * 0.07f64.powi(3), epsilon = 1e-15);
        assert_eq!(r.next_breakpoint(0.0), None);
        let d = r.desired(t);
        assert_eq!(
            [d.position, d.velocity, d.acceleration],
            r.derivatives(t)[..3]
        );
    }

    /// The exosystem's outputs are the reference's derivatives, and its flow is their
    /// derivative (`d/dt (outputs [w; 1]) = outputs [w'; 0]` is the next derivative), checked
    /// against the closed forms on every kind of piece, corners included.
    #[test]
    fn exosystem_reproduces_the_derivatives_and_their_rates() {
        let refs = [
            Reference::sine(5.0, 0.07, 0.3, 1.0).unwrap(),
            Reference::trapezoid(0.05, 10.0, 40.0, 0.0, 0.0).unwrap(),
            Reference::trapezoid(-0.3, 1.7, 0.9, 0.35, -2.0).unwrap(),
            Reference::hold(3.0).unwrap(),
        ];
        for r in refs {
            for &t in &[-1.0, 0.0, 0.35, 3.3, 10.0, 17.0, 55.5, 71.0] {
                let e = r.exosystem(t);
                let d = r.derivatives(t);
                let got = e.derivatives();
                for k in 0..4 {
                    let tol = 1e-14 * (1.0 + d[k].abs());
                    assert!((got[k] - d[k]).abs() <= tol, "{r:?} t={t} k={k}");
                }
                let z = [e.state[0], e.state[1], 1.0];
                let dw = e
                    .matrix
                    .map(|row| row[0] * z[0] + row[1] * z[1] + row[2] * z[2]);
                for k in 0..3 {
                    let row = e.outputs[k];
                    let rate = row[0] * dw[0] + row[1] * dw[1];
                    let tol = 1e-14 * (1.0 + d[k + 1].abs());
                    assert!((rate - d[k + 1]).abs() <= tol, "{r:?} t={t} k={k}");
                }
            }
        }
    }

    #[test]
    fn hold_is_constant() {
        let r = Reference::hold(3.0).unwrap();
        assert_eq!(r.derivatives(12.0), [3.0, 0.0, 0.0, 0.0]);
        assert_eq!(r.next_breakpoint(0.0), None);
    }

    #[test]
    fn constructors_reject_bad_values() {
        assert_eq!(
            Reference::trapezoid(0.05, 0.0, 40.0, 0.0, 0.0),
            Err(ControllerError::InvalidParameter {
                name: "ramp_time",
                value: 0.0,
                expected: "finite and > 0 s"
            })
        );
        assert!(Reference::trapezoid(0.05, 10.0, -1.0, 0.0, 0.0).is_err());
        assert!(Reference::sine(f64::NAN, 0.07, 0.0, 0.0).is_err());
        assert!(Reference::hold(f64::INFINITY).is_err());
    }

    #[test]
    fn serde_shape() {
        let r: Reference = serde_json::from_str(
            r#"{"kind":"trapezoid","accel":0.05,"ramp_time":10,"cruise_time":40,"start":0}"#,
        )
        .unwrap();
        assert_eq!(r, Reference::paper_trapezoid());
        let bad = serde_json::from_str::<Reference>(r#"{"kind":"hold","position":1,"extra":2}"#);
        assert!(bad.is_err());
    }
}
