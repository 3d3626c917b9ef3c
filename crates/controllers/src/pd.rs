//! The on-off PD baseline for the rigid assembly (paper eq. 3 and 4).
//!
//! `e = xd - x` (note the sign, opposite to the free-flyer `e0`), `s = Kp e + Kd e'`;
//! thruster 1 is on iff `s >= ft`, thruster 2 iff `s <= -ft` (eq. 3, 4), realised by
//! [`crate::Thruster`] with `c = s`.

use oosim_plants::rigid_body::{V, X};
use oosim_plants::Desired;
use serde::{Deserialize, Serialize};

use crate::error::{check, ControllerError};

/// On-off PD gains (eq. 3, 4), in newton units.
///
/// The paper's eq. 13 (`KD = KP^2`) is written in normalised units. Backstepping on
/// `m x'' = u` gives `u = m K e' + m K^2 e`, that is `kp = m K^2` (N/m) and `kd = m K`
/// (N s/m), so that `kd^2 = m kp` (docs/model.md, "On-off PD baseline"); [`OnOffPd::from_backstepping_gain`] builds that.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OnOffPd {
    /// Proportional gain `Kp` (N/m), finite and >= 0.
    pub kp: f64,
    /// Derivative gain `Kd` (N s/m), finite and >= 0.
    pub kd: f64,
}

impl OnOffPd {
    /// Validated gains `kp` (N/m) and `kd` (N s/m).
    pub fn new(kp: f64, kd: f64) -> Result<Self, ControllerError> {
        let pd = Self { kp, kd };
        pd.validate()?;
        Ok(pd)
    }

    /// Gains from a normalised backstepping gain `k` (1/s) for a body of mass `mass` (kg):
    /// `kp = m k^2`, `kd = m k` (eq. 13 in newton units, docs/model.md).
    pub fn from_backstepping_gain(mass: f64, k: f64) -> Result<Self, ControllerError> {
        check(
            mass.is_finite() && mass > 0.0,
            "mass",
            mass,
            "finite and > 0 kg",
        )?;
        check(k.is_finite() && k > 0.0, "k", k, "finite and > 0 1/s")?;
        Self::new(mass * k * k, mass * k)
    }

    /// Checks the gains: finite and >= 0.
    pub fn validate(&self) -> Result<(), ControllerError> {
        check(
            self.kp.is_finite() && self.kp >= 0.0,
            "kp",
            self.kp,
            "finite and >= 0 N/m",
        )?;
        check(
            self.kd.is_finite() && self.kd >= 0.0,
            "kd",
            self.kd,
            "finite and >= 0 N s/m",
        )
    }

    /// `[e, e']` (m, m/s) with `e = xd - x` (eq. 3) from the rigid-body state `[x, v]`.
    #[inline]
    pub fn errors(x: &[f64], desired: &Desired) -> [f64; 2] {
        [desired.position - x[X], desired.velocity - x[V]]
    }

    /// The switching function `s = kp e + kd e'` (N), eq. 3 and 4.
    #[inline]
    pub fn switching(&self, e: f64, de: f64) -> f64 {
        self.kp * e + self.kd * de
    }

    /// Its exact rate `s' = kp e' + kd e''` (N/s), with `e'' = ad - a` (m/s^2).
    #[inline]
    pub fn switching_rate(&self, de: f64, dde: f64) -> f64 {
        self.kp * de + self.kd * dde
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use oosim_plants::RigidBody;

    #[test]
    fn backstepping_conversion() {
        let pd = OnOffPd::from_backstepping_gain(580.0, 0.5).unwrap();
        assert_eq!((pd.kp, pd.kd), (145.0, 290.0));
        assert!((pd.kd * pd.kd - 580.0 * pd.kp).abs() < 1e-9);
        assert!(OnOffPd::from_backstepping_gain(0.0, 0.5).is_err());
        assert!(OnOffPd::new(-1.0, 1.0).is_err());
    }

    /// Proportional PD on `m x'' = s` with `kp = m K^2`, `kd = m K` gives `e'' = -K e' - K^2 e`
    /// for a constant reference: the backstepping closed loop.
    #[test]
    fn proportional_pd_gives_the_backstepping_error_dynamics() {
        let (m, k) = (580.0, 0.7);
        let pd = OnOffPd::from_backstepping_gain(m, k).unwrap();
        let body = RigidBody::new(m).unwrap();
        let d = Desired {
            position: 2.0,
            velocity: 0.0,
            acceleration: 0.0,
        };
        let x = [0.3, -0.4];
        let [e, de] = OnOffPd::errors(&x, &d);
        assert_eq!([e, de], [1.7, 0.4]);
        let s = pd.switching(e, de);
        let dde = d.acceleration - body.acceleration(s, 0.0);
        assert!((dde - (-k * de - k * k * e)).abs() < 1e-12);
    }

    #[test]
    fn switching_rate_matches_finite_difference() {
        let pd = OnOffPd::new(120.0, 300.0).unwrap();
        // e(t) = cos(t) + t^2: e' = -sin t + 2t, e'' = -cos t + 2.
        let s = |t: f64| pd.switching(t.cos() + t * t, -t.sin() + 2.0 * t);
        let t = 0.8;
        let h = 1e-5;
        let fd = (s(t + h) - s(t - h)) / (2.0 * h);
        let exact = pd.switching_rate(-t.sin() + 2.0 * t, -t.cos() + 2.0);
        assert!((fd - exact).abs() < 1e-6 * exact.abs(), "{fd} vs {exact}");
    }
}
