//! Closed-form limit cycles of the on-off PD baseline in a hold.
//!
//! The plant is the double integrator `m x'' = u` holding `xd`, with `e = xd - x`,
//! `s = kp e + kd e' = kp (xd - x) - kd v`; thruster1 (`+fm`) turns on at `s = ft + h` and is
//! commanded off at `s = ft - h`, thruster2 (`-fm`) mirrors it, and a valve that turned on stays
//! on at least `tau` (the minimum impulse bit `fm tau`). Write `a = fm / m`.
//!
//! **One pulse.** Thruster1 turns on with velocity `va < 0` (the body drifts away from the hold
//! towards `-x`). While on, `v` rises by `a t` and `s` falls at `kp v + kd a`. After `t` the
//! body has moved `va t + a t^2 / 2` and `s` has dropped by `kp (va t + a t^2/2) + kd a t`. The
//! pulse lasts `tp = max(tau, th)` where `th` is the time for that drop to reach `2 h`; the
//! velocity jumps by `dv = a tp`. In a symmetric pulse (`va = -dv/2`) the displacement is zero,
//! so the drop is `kd a t` and `th = 2 h / (kd a)`.
//!
//! **The cycle.** Two pulses, one per thruster, with drifts at constant velocities
//! `vb = va + dv > 0` and `va < 0` between them. Thruster1 turns on where `s = ft + h`, i.e. at
//! `x1 = xd - (ft + h + kd va) / kp`; thruster2 where `s = -(ft + h)`, at
//! `x2 = xd + (ft + h - kd vb) / kp`. Their distance `D = x2 - x1 = (2 (ft + h) - kd dv) / kp`
//! does not depend on `va`. Each pulse moves the body by `tp w` with `w = va + dv/2` (the
//! mean velocity in the pulse, the same for both). So the drift towards `+x` covers
//! `D - tp w` at `vb` and the drift back covers `D + tp w` at `-va`:
//!
//! ```text
//! T = 2 tp + (D - tp w) / vb + (D + tp w) / (-va)
//! ```
//!
//! The symmetric member (`va = -dv/2`, `w = 0`) gives `T = 2 tp + 4 D / dv`, the brief's
//! "twice the switching-point distance over dv/2, plus the pulses"; with hysteresis alone it is
//! `T = 4 h / (kd a) + 4 ft kd / (kp h)`. The body turns round inside each pulse, so `e0` runs
//! from `x1 - xd - va^2/(2a)` to `x2 - xd + vb^2/(2a)`. Impulse per cycle: `2 fm tp`.
//!
//! **Which member.** With a minimum on-time that outlasts the hysteresis (`kd a tau >= 2 h`
//! plus the displacement term), every pulse lasts exactly `tau` and changes the velocity by
//! exactly `dv`, whatever the state: the return map on the drift velocity is the identity.
//! Every `va` in `(-dv, 0)` (within the pulse conditions below) is a periodic orbit; the one a
//! run settles on is fixed by its transient, and the symmetric one is the shortest
//! (`T(w) ~ 2 tp + D dv / ((dv/2)^2 - w^2)`). Such a cycle is neutrally stable (multiplier 1):
//! a disturbance moves the body onto a neighbouring orbit. With hysteresis dominating, the pulse
//! length depends on the entry velocity, `dth/dva = -kp th / (kp va + kp a th + kd a)`, and the
//! two-pulse return map has the multiplier `((kd - kp th/2) / (kd + kp th/2))^2 < 1` at the
//! symmetric cycle: an isolated, attracting limit cycle.
//!
//! **Conditions.** A member exists when `va < 0 < vb`, `D > tp |w|`, and each pulse ends on its
//! minimum on-time, i.e. `s` has passed the turn-off level by then:
//! `kd dv - kp tp |w| >= 2 h` (rate feedback ends the pulse). Without rate feedback (`kd = 0`)
//! or without any valve effect (`h = tau = 0`, the ideal relay slides) there is no such cycle.

use oosim_scenario::config::{ControllerConfig, PlantConfig};
use oosim_scenario::Scenario;

/// The baseline's parameters: a double integrator under on-off PD with a Schmitt trigger and a
/// minimum on-time (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdValve {
    /// Mass `m` (kg).
    pub mass: f64,
    /// Proportional gain `kp` (N/m).
    pub kp: f64,
    /// Rate gain `kd` (N s/m).
    pub kd: f64,
    /// Thruster force `fm` (N).
    pub force: f64,
    /// Trigger `ft` (N).
    pub trigger: f64,
    /// Schmitt half-width `h` (N).
    pub hysteresis: f64,
    /// Minimum on-time `tau` (s).
    pub min_on_time: f64,
}

/// Why no closed form applies.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum NoAnalytic {
    /// The scenario is not a continuous-time, lag-free PD hold of a rigid body.
    #[error("no closed form: {0}")]
    NotApplicable(&'static str),
    /// `h = tau = 0`: the ideal relay slides on `s = +-ft`.
    #[error("ideal relay: it slides on s = +-ft, no discrete cycle")]
    IdealRelay,
    /// The requested member violates the conditions (drift directions, pulse length).
    #[error("no periodic orbit through drift velocity {va:.6e} m/s: {why}")]
    NoMember {
        /// The drift velocity asked for (m/s).
        va: f64,
        /// Which condition fails.
        why: &'static str,
    },
}

/// A closed-form cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalyticCycle {
    /// Period `T` (s).
    pub period: f64,
    /// Pulse duration `tp` (s).
    pub pulse_time: f64,
    /// Velocity change per pulse `dv` (m/s).
    pub delta_v: f64,
    /// Drift velocities `[va, vb]` (m/s): towards `-x` before thruster1, towards `+x` after.
    pub drift_velocities: [f64; 2],
    /// Distance `D` between the two turn-on positions (m).
    pub switch_distance: f64,
    /// `[min, max]` of the body error `e0 = x - xd` over the cycle (m).
    pub e0_range: [f64; 2],
    /// Half the peak-to-peak `e0` (m).
    pub amplitude: f64,
    /// Impulse per cycle `2 fm tp` (N s).
    pub impulse_per_cycle: f64,
    /// Turn-ons per second, `2 / T`.
    pub firing_frequency: f64,
    /// Derivative of the two-pulse return map on the drift velocity: 1 for the neutral family
    /// of minimum-impulse cycles, below 1 for an attracting (hysteresis) cycle.
    pub multiplier: f64,
}

impl PdValve {
    /// The parameters of a rigid-body on-off PD scenario, if the closed form applies.
    pub fn from_scenario(s: &Scenario) -> Result<Self, NoAnalytic> {
        let PlantConfig::RigidBody(p) = &s.plant else {
            return Err(NoAnalytic::NotApplicable("not a rigid body"));
        };
        let ControllerConfig::PdOnOff(c) = &s.controller else {
            return Err(NoAnalytic::NotApplicable("not on-off PD"));
        };
        if c.sample_period > 0.0 {
            return Err(NoAnalytic::NotApplicable("sampled control"));
        }
        if s.thrusters.lag.iter().any(|&l| l > 0.0) {
            return Err(NoAnalytic::NotApplicable("valve lag"));
        }
        let (Some(force), Some(trigger)) =
            (s.thrusters.force.uniform(), s.thrusters.trigger.uniform())
        else {
            return Err(NoAnalytic::NotApplicable(
                "thrusters of different force or trigger",
            ));
        };
        Ok(Self {
            mass: p.body_mass,
            kp: c.kp,
            kd: c.kd,
            force,
            trigger,
            hysteresis: s.thrusters.hysteresis,
            min_on_time: s.thrusters.min_on_time,
        })
    }

    fn accel(&self) -> f64 {
        self.force / self.mass
    }

    /// Pulse length of the symmetric cycle: `max(tau, 2 h / (kd a))`.
    fn symmetric_pulse(&self) -> Result<f64, NoAnalytic> {
        if self.hysteresis <= 0.0 && self.min_on_time <= 0.0 {
            return Err(NoAnalytic::IdealRelay);
        }
        if self.kd <= 0.0 {
            return Err(NoAnalytic::NotApplicable("no rate feedback (kd = 0)"));
        }
        Ok(self
            .min_on_time
            .max(2.0 * self.hysteresis / (self.kd * self.accel())))
    }

    /// Whether the minimum on-time sets the pulse (the neutral family) rather than the
    /// hysteresis (an attracting cycle).
    pub fn min_on_time_dominates(&self) -> bool {
        self.kd * self.accel() * self.min_on_time >= 2.0 * self.hysteresis
    }

    /// The symmetric cycle (drift at `-+dv/2`).
    pub fn symmetric_cycle(&self) -> Result<AnalyticCycle, NoAnalytic> {
        let tp = self.symmetric_pulse()?;
        let dv = self.accel() * tp;
        let mut c = self.cycle(tp, -0.5 * dv)?;
        if !self.min_on_time_dominates() {
            let k = 0.5 * self.kp * tp;
            c.multiplier = ((self.kd - k) / (self.kd + k)).powi(2);
        }
        Ok(c)
    }

    /// The member of the minimum-impulse family whose drift towards `-x` (before thruster1
    /// turns on) has velocity `va`.
    pub fn min_impulse_cycle(&self, va: f64) -> Result<AnalyticCycle, NoAnalytic> {
        if !self.min_on_time_dominates() || self.min_on_time <= 0.0 {
            return Err(NoAnalytic::NotApplicable(
                "the hysteresis, not the minimum on-time, sets the pulse",
            ));
        }
        self.cycle(self.min_on_time, va)
    }

    /// The member through the state at a turn-on: `thruster` 0 turns on at drift velocity
    /// `v_on = va`, thruster 1 at `v_on = vb = va + dv`.
    pub fn min_impulse_cycle_through(
        &self,
        thruster: usize,
        v_on: f64,
    ) -> Result<AnalyticCycle, NoAnalytic> {
        let dv = self.accel() * self.min_on_time;
        self.min_impulse_cycle(if thruster == 0 { v_on } else { v_on - dv })
    }

    fn cycle(&self, tp: f64, va: f64) -> Result<AnalyticCycle, NoAnalytic> {
        let a = self.accel();
        let dv = a * tp;
        let vb = va + dv;
        let w = va + 0.5 * dv;
        let on = self.trigger + self.hysteresis;
        let d = (2.0 * on - self.kd * dv) / self.kp;
        let fail = |why| Err(NoAnalytic::NoMember { va, why });
        if !(va < 0.0 && vb > 0.0) {
            return fail("the drifts must head back towards the hold (-dv < va < 0)");
        }
        if d <= tp * w.abs() {
            return fail("the pulses overlap the switching distance");
        }
        let drop = self.kd * dv - self.kp * tp * w.abs();
        if drop < 2.0 * self.hysteresis * (1.0 - 1e-12) {
            return fail("a pulse outlasts its minimum on-time (s has not reached ft - h)");
        }
        let period = 2.0 * tp + (d - tp * w) / vb + (d + tp * w) / (-va);
        let e_lo = -(on + self.kd * va) / self.kp - va * va / (2.0 * a);
        let e_hi = (on - self.kd * vb) / self.kp + vb * vb / (2.0 * a);
        Ok(AnalyticCycle {
            period,
            pulse_time: tp,
            delta_v: dv,
            drift_velocities: [va, vb],
            switch_distance: d,
            e0_range: [e_lo, e_hi],
            amplitude: 0.5 * (e_hi - e_lo),
            impulse_per_cycle: 2.0 * self.force * tp,
            firing_frequency: 2.0 / period,
            multiplier: 1.0,
        })
    }
}

#[cfg(test)]
#[path = "analytic_tests.rs"]
mod tests;
