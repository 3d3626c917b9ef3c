//! The pulse-width pulse-frequency (PWPF) modulator: a first-order lag filter of the command
//! minus the thruster's own output, and a Schmitt trigger on the filter's output.
//!
//! For one thruster with command `c` (N) and delivered force `u` (N; `0` or `+fm` for
//! thruster 1, `0` or `-fm` for thruster 2), the filter state `f` (N) obeys
//!
//! ```text
//! tau f' = km (c - u) - f
//! ```
//!
//! and the valve switches on `f` instead of `c`: thruster 1 turns on when `f` rises to `u_on`
//! and off when it falls to `u_off`; thruster 2 turns on at `f = -u_on` and off at
//! `f = -u_off`. That is the valve of [`super::Thruster`] with trigger `(u_on + u_off) / 2` and
//! hysteresis `(u_on - u_off) / 2` acting on `f` ([`Pwpf::valve`]). The feedback of the output
//! makes the duty cycle grow with `|c|`: for a constant command the valve pulses at the
//! closed-form times of [`Pwpf::off_time`] and [`Pwpf::on_time`].

use serde::{Deserialize, Serialize};

use super::ThrusterConfig;
use crate::error::{check, ControllerError};

/// The modulator's parameters (one set for both thrusters).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pwpf {
    /// Filter gain `km` (1), > 0.
    pub km: f64,
    /// Filter time constant `tau` (s), > 0.
    pub tau: f64,
    /// Schmitt on-threshold `u_on` (N, on the filter output), > `u_off`.
    pub u_on: f64,
    /// Schmitt off-threshold `u_off` (N), > 0 and < `u_on`.
    pub u_off: f64,
}

impl Pwpf {
    /// A validated modulator; see the fields for the units and ranges.
    pub fn new(km: f64, tau: f64, u_on: f64, u_off: f64) -> Result<Self, ControllerError> {
        check(km.is_finite() && km > 0.0, "km", km, "finite and > 0")?;
        check(tau.is_finite() && tau > 0.0, "tau", tau, "finite and > 0 s")?;
        check(
            u_off.is_finite() && u_off > 0.0,
            "u_off",
            u_off,
            "finite and > 0 N",
        )?;
        check(
            u_on.is_finite() && u_on > u_off,
            "u_on",
            u_on,
            "finite and > u_off (N)",
        )?;
        Ok(Self {
            km,
            tau,
            u_on,
            u_off,
        })
    }

    /// The filter's rate `f' = (km (c - u) - f) / tau` (N/s) for command `c` (N), delivered
    /// force `u` (N) and filter state `f` (N).
    #[inline]
    pub fn rate(&self, f: f64, c: f64, u: f64) -> f64 {
        (self.km * (c - u) - f) / self.tau
    }

    /// The valve that switches on the filter output: `base` with trigger
    /// `(u_on + u_off) / 2` and hysteresis `(u_on - u_off) / 2` (on at `u_on`, off at `u_off`);
    /// force, minimum on-time, lag and specific impulse are `base`'s.
    pub fn valve(&self, base: ThrusterConfig) -> ThrusterConfig {
        ThrusterConfig {
            trigger: 0.5 * (self.u_on + self.u_off),
            hysteresis: 0.5 * (self.u_on - self.u_off),
            ..base
        }
    }

    /// The time (s) the filter takes, with the thruster off, to rise from `u_off` to `u_on`
    /// under a constant command `c` (N, of the thruster's sign: `|c|` is used):
    /// `tau ln((km |c| - u_off) / (km |c| - u_on))`, or `None` if `km |c| <= u_on` (the
    /// thruster never fires again).
    pub fn off_time(&self, c: f64) -> Option<f64> {
        let r = self.km * c.abs();
        (r > self.u_on).then(|| self.tau * ((r - self.u_off) / (r - self.u_on)).ln())
    }

    /// The time (s) the filter takes, with the thruster on (force `fm` N), to fall from `u_on`
    /// to `u_off` under a constant command `c` (N): `tau ln((u_on - km (|c| - fm)) /
    /// (u_off - km (|c| - fm)))`, or `None` if `km (|c| - fm) >= u_off` (it stays on).
    pub fn on_time(&self, c: f64, fm: f64) -> Option<f64> {
        let r = self.km * (c.abs() - fm);
        (r < self.u_off).then(|| self.tau * ((self.u_on - r) / (self.u_off - r)).ln())
    }

    /// The duty cycle `on / (on + off)` (1) of the pulse train under a constant command `c`
    /// (N) with force `fm` (N): 0 if the thruster never fires, 1 if it never turns off.
    pub fn duty_cycle(&self, c: f64, fm: f64) -> f64 {
        match (self.on_time(c, fm), self.off_time(c)) {
            (_, None) => 0.0,
            (None, Some(_)) => 1.0,
            (Some(on), Some(off)) => on / (on + off),
        }
    }

    /// The first turn-on (s) from a filter at rest (`f = 0` at `t = 0`) under a constant
    /// command `c` (N): `tau ln(km |c| / (km |c| - u_on))`, or `None` if `km |c| <= u_on`.
    pub fn first_on(&self, c: f64) -> Option<f64> {
        let r = self.km * c.abs();
        (r > self.u_on).then(|| self.tau * (r / (r - self.u_on)).ln())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_parameters() {
        assert!(Pwpf::new(0.0, 0.1, 30.0, 10.0).is_err());
        assert!(Pwpf::new(1.0, -0.1, 30.0, 10.0).is_err());
        assert!(Pwpf::new(1.0, 0.1, 10.0, 10.0).is_err());
        assert!(Pwpf::new(1.0, 0.1, 30.0, 0.0).is_err());
        assert!(Pwpf::new(1.0, f64::NAN, 30.0, 10.0).is_err());
        assert!(Pwpf::new(2.0, 0.1, 30.0, 10.0).is_ok());
    }

    /// The closed forms against the filter's solution `f(t) = f_inf + (f0 - f_inf) e^(-t/tau)`
    /// evaluated at the claimed times, and the duty cycle's limits.
    #[test]
    fn closed_forms_solve_the_filter() {
        let p = Pwpf::new(2.0, 0.3, 30.0, 10.0).unwrap();
        let (c, fm) = (25.0, 50.0);
        let f = |f0: f64, f_inf: f64, t: f64| f_inf + (f0 - f_inf) * (-t / p.tau).exp();
        let off = p.off_time(c).unwrap();
        assert!((f(p.u_off, p.km * c, off) - p.u_on).abs() < 1e-12);
        let on = p.on_time(c, fm).unwrap();
        assert!((f(p.u_on, p.km * (c - fm), on) - p.u_off).abs() < 1e-12);
        let first = p.first_on(c).unwrap();
        assert!((f(0.0, p.km * c, first) - p.u_on).abs() < 1e-12);
        assert!((p.duty_cycle(c, fm) - on / (on + off)).abs() < 1e-15);
        // Thruster 2: a negative command gives the same pulse train.
        assert_eq!(p.off_time(-c), Some(off));
        // Below u_on / km the thruster never fires; the duty grows with the command.
        assert_eq!(p.off_time(14.0), None);
        assert_eq!(p.duty_cycle(14.0, fm), 0.0);
        assert!(p.duty_cycle(40.0, fm) > p.duty_cycle(25.0, fm));
        // A command above fm + u_off / km holds the thruster on.
        assert_eq!(p.on_time(56.0, fm), None);
        assert_eq!(p.duty_cycle(56.0, fm), 1.0);
        let v = p.valve(ThrusterConfig {
            force: fm,
            ..ThrusterConfig::paper()
        });
        assert_eq!(
            (v.trigger + v.hysteresis, v.trigger - v.hysteresis),
            (30.0, 10.0)
        );
        assert_eq!(v.force, fm);
    }
}
