//! `kind = "trapezoid"`: a trapezoidal velocity profile (paper Section V, Fig. 5).

use super::exosystem::Exosystem;

/// The trapezoid's parameters (see [`super::Reference::Trapezoid`] for their meaning).
#[derive(Debug, Clone, Copy)]
pub(super) struct Trapezoid {
    /// Acceleration of the first ramp (m/s^2).
    pub accel: f64,
    /// Duration of each ramp (s).
    pub ramp_time: f64,
    /// Duration of the cruise (s).
    pub cruise_time: f64,
    /// Time the first ramp begins (s).
    pub start: f64,
    /// Position held before `start` (m).
    pub origin: f64,
}

impl Trapezoid {
    /// The four corners (s): start, end of ramp, end of cruise, end of braking. Piece
    /// selection and [`Trapezoid::next_breakpoint`] both use these very numbers, so the
    /// integrator landing on a corner sees the piece that starts there.
    #[inline]
    fn corners(&self) -> [f64; 4] {
        let t1 = self.start + self.ramp_time;
        let t2 = t1 + self.cruise_time;
        [self.start, t1, t2, t2 + self.ramp_time]
    }

    /// `[xd, xd', xd'', xd''']` (m, m/s, m/s^2, m/s^3) at `t` (s); at a corner, the piece
    /// starting there.
    #[inline]
    pub fn derivatives(&self, t: f64) -> [f64; 4] {
        let (a, origin, ramp) = (self.accel, self.origin, self.ramp_time);
        let [t0, t1, t2, t3] = self.corners();
        let vmax = a * ramp;
        let x1 = origin + 0.5 * a * ramp * ramp;
        let x2 = x1 + vmax * self.cruise_time;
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
            [x2 + 0.5 * vmax * ramp, 0.0, 0.0, 0.0]
        }
    }

    /// The piece at `t` as a constant-acceleration exosystem, `w = [xd, xd']`.
    pub fn exosystem(&self, t: f64) -> Exosystem {
        let [x, v, a, _] = self.derivatives(t);
        Exosystem::constant_acceleration(x, v, a)
    }

    /// The first corner strictly after `t` (s). A trapezoid whose cruise is zero long has one
    /// corner there, not two.
    pub fn next_breakpoint(&self, t: f64) -> Option<f64> {
        self.corners().into_iter().find(|&c| c > t)
    }
}
