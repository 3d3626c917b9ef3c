//! The on-off thruster valve (paper eq. 3, 4 and 9), one state machine per thruster.
//!
//! A thruster turns a proportional command `c` (N) into an on-off force. The *command* is
//! decided by a Schmitt trigger on `c`: thruster 1 ([`Side::Left`], pushes `+x`) is commanded on
//! when `c >= ft + h` and off again when `c < ft - h`; thruster 2 ([`Side::Right`], pushes `-x`)
//! mirrors it (`c <= -(ft + h)` on, `c > -(ft - h)` off). A turn-off before the minimum on-time
//! has elapsed is deferred to its end and decided then. The *delivered* force follows the
//! command after a pure delay, the lag.
//!
//! The closed-loop model drives it like this: watch [`Thruster::guard`] as an event function
//! in the [`Thruster::guard_direction`] and call [`Thruster::on_crossing`] when it fires; land on
//! [`Thruster::next_time_event`] and call [`Thruster::on_time`] there; call
//! [`Thruster::reevaluate`] at `t = 0`, wherever `c` jumps (reference corners) and at controller
//! samples. Use [`Thruster::delivered_force`] in the flow.
//!
//! With `h = 0`, no minimum on-time and no lag the valve is an ideal relay: right after a
//! switch the guard is exactly zero and, if the flow on the new side pushes `c` straight back,
//! the surface is a Filippov sliding mode (docs/model.md, "Valve model"). The valve does not try to resolve that:
//! the integrator detects it and slides with the equivalent control (or stops with a
//! diagnostic). Hysteresis, a minimum on-time or a lag each make switching isolated in time.

use serde::{Deserialize, Serialize};

use crate::error::{check, ControllerError};

mod pending;
mod pwpf;
use pending::{Pending, PendingQueue};
pub use pwpf::Pwpf;

/// Standard gravity `g0` (m/s^2), for propellant mass `impulse / (Isp g0)`.
pub const G0: f64 = 9.80665;

/// Parameters of one thruster valve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrusterConfig {
    /// Force of the open thruster `fm` (N), > 0. The paper uses 50 N.
    pub force: f64,
    /// Trigger level `ft` (N), >= 0: the dead band of eq. 3, 4 and 9. The paper uses 40 N.
    pub trigger: f64,
    /// Schmitt-trigger half-width `h` (N), >= 0: on at `ft + h`, off at `ft - h`. (default: 0)
    #[serde(default)]
    pub hysteresis: f64,
    /// Minimum on-time (s), >= 0: the valve stays commanded on at least this long. (default: 0)
    #[serde(default)]
    pub min_on_time: f64,
    /// Pure delay from command to delivered force (s), >= 0; shifts both edges. (default: 0)
    #[serde(default)]
    pub lag: f64,
    /// Specific impulse `Isp` (s), > 0, for propellant mass `impulse / (Isp g0)`.
    /// (default: none)
    #[serde(default)]
    pub isp: Option<f64>,
}

impl ThrusterConfig {
    /// The paper's ideal valve (Section V): `fm = 50 N`, `ft = 40 N`, nothing else.
    pub fn paper() -> Self {
        Self {
            force: 50.0,
            trigger: 40.0,
            hysteresis: 0.0,
            min_on_time: 0.0,
            lag: 0.0,
            isp: None,
        }
    }

    /// Checks every parameter against the ranges in the field docs.
    pub fn validate(&self) -> Result<(), ControllerError> {
        check(
            self.force.is_finite() && self.force > 0.0,
            "force",
            self.force,
            "finite and > 0 N",
        )?;
        check(
            self.trigger.is_finite() && self.trigger >= 0.0,
            "trigger",
            self.trigger,
            "finite and >= 0 N",
        )?;
        check(
            self.hysteresis.is_finite() && self.hysteresis >= 0.0,
            "hysteresis",
            self.hysteresis,
            "finite and >= 0 N",
        )?;
        check(
            self.min_on_time.is_finite() && self.min_on_time >= 0.0,
            "min_on_time",
            self.min_on_time,
            "finite and >= 0 s",
        )?;
        check(
            self.lag.is_finite() && self.lag >= 0.0,
            "lag",
            self.lag,
            "finite and >= 0 s",
        )?;
        if let Some(isp) = self.isp {
            check(isp.is_finite() && isp > 0.0, "isp", isp, "finite and > 0 s")?;
        }
        Ok(())
    }

    /// Whether this is the ideal relay (no hysteresis, minimum on-time or lag), which can
    /// slide on its switching surface.
    pub fn is_ideal_relay(&self) -> bool {
        self.hysteresis == 0.0 && self.min_on_time == 0.0 && self.lag == 0.0
    }

    /// Propellant mass (kg) for a delivered `impulse` (N s): `impulse / (Isp g0)`, or `None`
    /// without an `isp`.
    pub fn propellant_mass(&self, impulse: f64) -> Option<f64> {
        self.isp.map(|isp| impulse / (isp * G0))
    }
}

/// Which robot the thruster sits on, hence its direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// Thruster 1 on the left robot: pushes `+x` (`u1 in {0, fm}`), on iff `c1 >= threshold`.
    Left,
    /// Thruster 2 on the right robot: pushes `-x` (`u2 in {-fm, 0}`), on iff `c2 <= -threshold`.
    Right,
}

impl Side {
    /// `+1` for [`Side::Left`], `-1` for [`Side::Right`]: the sign of the delivered force.
    #[inline]
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// The direction in which [`Thruster::guard`] must cross zero for [`Thruster::on_crossing`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GuardDirection {
    /// From negative to >= 0: the valve is commanded off and `c` reaches the on level.
    Rising,
    /// From positive to <= 0: the valve is commanded on and `c` drops below the off level.
    Falling,
}

/// One thruster valve: the commanded state, the delivered state and what is pending between
/// them. Cheap to clone (the integrator clones modes at events): the lag queue is inline up
/// to 16 pending changes and allocates only past that, and `clone_from` reuses that storage.
#[derive(Debug, PartialEq)]
pub struct Thruster {
    config: ThrusterConfig,
    side: Side,
    commanded: bool,
    firing: bool,
    commanded_on_at: f64,
    off_deferred_to: Option<f64>,
    pending: PendingQueue,
    firings: u64,
}

impl Clone for Thruster {
    fn clone(&self) -> Self {
        let mut t = Self {
            config: self.config,
            side: self.side,
            commanded: false,
            firing: false,
            commanded_on_at: 0.0,
            off_deferred_to: None,
            pending: self.pending.clone(),
            firings: 0,
        };
        t.copy_plain_fields(self);
        t
    }

    fn clone_from(&mut self, source: &Self) {
        self.pending.clone_from(&source.pending);
        self.copy_plain_fields(source);
    }
}

impl Thruster {
    /// Copies every field but the lag queue from `source`. (The destructuring names every
    /// field: a new one does not compile until it is copied here.)
    fn copy_plain_fields(&mut self, source: &Self) {
        let Self {
            config,
            side,
            commanded,
            firing,
            commanded_on_at,
            off_deferred_to,
            pending: _,
            firings,
        } = *source;
        self.config = config;
        self.side = side;
        self.commanded = commanded;
        self.firing = firing;
        self.commanded_on_at = commanded_on_at;
        self.off_deferred_to = off_deferred_to;
        self.firings = firings;
    }

    /// A validated valve, commanded off and not firing.
    pub fn new(config: ThrusterConfig, side: Side) -> Result<Self, ControllerError> {
        config.validate()?;
        Ok(Self {
            config,
            side,
            commanded: false,
            firing: false,
            commanded_on_at: f64::NEG_INFINITY,
            off_deferred_to: None,
            pending: PendingQueue::default(),
            firings: 0,
        })
    }

    /// The valve's parameters.
    pub fn config(&self) -> &ThrusterConfig {
        &self.config
    }

    /// The pending deferred turn-off as `(turn-on instant, minimum on-time)` (s, s): it is
    /// due at their sum.
    pub fn deferred_off(&self) -> Option<(f64, f64)> {
        self.off_deferred_to
            .map(|_| (self.commanded_on_at, self.config.min_on_time))
    }

    /// Which robot it sits on.
    pub fn side(&self) -> Side {
        self.side
    }

    /// The current threshold (N): `ft + h` while commanded off, `ft - h` while commanded on.
    #[inline]
    pub fn threshold(&self) -> f64 {
        if self.commanded {
            self.config.trigger - self.config.hysteresis
        } else {
            self.config.trigger + self.config.hysteresis
        }
    }

    /// The signed margin (N) of the command `c` (N), positive where `c` says "on":
    /// `c - thr` for [`Side::Left`], `-c - thr` for [`Side::Right`], with `thr` =
    /// [`Thruster::threshold`] (eq. 9 with a Schmitt trigger).
    #[inline]
    pub fn guard(&self, c: f64) -> f64 {
        self.side.sign() * c - self.threshold()
    }

    /// The rate of [`Thruster::guard`] (N/s) given the rate of the command `c_rate` (N/s).
    #[inline]
    pub fn guard_rate(&self, c_rate: f64) -> f64 {
        self.side.sign() * c_rate
    }

    /// The direction in which the guard fires: rising while commanded off, falling while on.
    #[inline]
    pub fn guard_direction(&self) -> GuardDirection {
        if self.commanded {
            GuardDirection::Falling
        } else {
            GuardDirection::Rising
        }
    }

    /// Whether the valve is commanded on (including a turn-off deferred by the minimum
    /// on-time).
    #[inline]
    pub fn is_commanded_on(&self) -> bool {
        self.commanded
    }

    /// Whether the thruster delivers force now.
    #[inline]
    pub fn is_firing(&self) -> bool {
        self.firing
    }

    /// The delivered force (N): `fm` or 0 for [`Side::Left`], `-fm` or 0 for [`Side::Right`].
    #[inline]
    pub fn delivered_force(&self) -> f64 {
        if self.firing {
            self.side.sign() * self.config.force
        } else {
            0.0
        }
    }

    /// Number of delivered turn-ons so far.
    #[inline]
    pub fn firings(&self) -> u64 {
        self.firings
    }

    /// The end of the minimum on-time (s) at which a deferred turn-off will be decided, if one
    /// is pending.
    #[inline]
    pub fn off_deferred_to(&self) -> Option<f64> {
        self.off_deferred_to
    }

    /// Number of lagged force changes waiting to take effect.
    #[inline]
    pub fn pending_changes(&self) -> usize {
        self.pending.len()
    }

    /// The guard fired at time `t` (s): the command toggles. A turn-off before the minimum
    /// on-time has elapsed is deferred to its end ([`Thruster::on_time`] decides it then); the
    /// delivered force follows at `t + lag`.
    pub fn on_crossing(&mut self, t: f64) {
        if self.commanded {
            self.request_off(t)
        } else {
            self.turn_on(t)
        }
    }

    /// Sets the command at time `t` (s) from the command value `c` (N) directly, through the
    /// current threshold (so hysteresis holds) and the minimum on-time. Call it at `t = 0`, at
    /// reference corners where `c` jumps, and at controller samples.
    pub fn reevaluate(&mut self, t: f64, c: f64) {
        let wants_on = self.guard(c) >= 0.0;
        match (self.commanded, wants_on) {
            (false, true) => self.turn_on(t),
            (true, false) => self.request_off(t),
            (true, true) => self.off_deferred_to = None,
            (false, false) => {}
        }
    }

    /// The earliest time (s) strictly after `t` at which the valve needs [`Thruster::on_time`]:
    /// a lagged force change or the end of a minimum on-time with a deferred turn-off.
    pub fn next_time_event(&self, t: f64) -> Option<f64> {
        let lagged = self.pending.times().find(|&s| s > t);
        let deferred = self.off_deferred_to.filter(|&s| s > t);
        match (lagged, deferred) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// Processes everything due at or before `t` (s): lagged force changes take effect, then a
    /// deferred turn-off is decided against the command value `c` (N) with the on-state
    /// threshold (the valve stays on if `c` still says so).
    pub fn on_time(&mut self, t: f64, c: f64) {
        while let Some(p) = self.pending.pop_front_due(t) {
            self.set_firing(p.on);
        }
        if let Some(due) = self.off_deferred_to {
            if due <= t {
                self.off_deferred_to = None;
                if self.guard(c) < 0.0 {
                    self.turn_off(t);
                }
            }
        }
    }

    fn turn_on(&mut self, t: f64) {
        self.schedule(t, true);
        self.commanded = true;
        self.commanded_on_at = t;
        self.off_deferred_to = None;
    }

    fn request_off(&mut self, t: f64) {
        let earliest = self.commanded_on_at + self.config.min_on_time;
        if t < earliest {
            self.off_deferred_to = Some(earliest);
        } else {
            self.turn_off(t)
        }
    }

    fn turn_off(&mut self, t: f64) {
        self.schedule(t, false);
        self.commanded = false;
        self.off_deferred_to = None;
    }

    /// The delivered force becomes `on` at `t + lag`. Two changes at the same instant cancel
    /// (a zero-width command pulse delivers nothing and counts no firing).
    fn schedule(&mut self, t: f64, on: bool) {
        if self.config.lag == 0.0 {
            self.set_firing(on);
            return;
        }
        let time = t + self.config.lag;
        if !self.pending.pop_back_if_at(time) {
            self.pending.push(Pending { time, on });
        }
    }

    fn set_firing(&mut self, on: bool) {
        if on && !self.firing {
            self.firings += 1;
        }
        self.firing = on;
    }
}

#[cfg(test)]
mod tests;
