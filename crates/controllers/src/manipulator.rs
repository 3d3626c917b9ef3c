//! The manipulator force actuators (paper eq. 7 and Section V's robustness case).

use serde::{Deserialize, Serialize};

use crate::error::{check, ControllerError};

/// A proportional manipulator force actuator: delivered = `efficiency` x commanded, then
/// clipped to `±force_limit`. The paper's robustness case (Section V, Fig. 9) has one
/// manipulator at `efficiency = 0.9`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manipulator {
    /// Fraction of the commanded force delivered, in `(0, 1]` (dimensionless). (default: 1)
    #[serde(default = "one")]
    pub efficiency: f64,
    /// Symmetric saturation of the delivered force (N), > 0. (default: none)
    #[serde(default)]
    pub force_limit: Option<f64>,
}

fn one() -> f64 {
    1.0
}

impl Default for Manipulator {
    fn default() -> Self {
        Self {
            efficiency: 1.0,
            force_limit: None,
        }
    }
}

impl Manipulator {
    /// A validated actuator: `efficiency` in `(0, 1]`, `force_limit` (N) > 0 if given.
    pub fn new(efficiency: f64, force_limit: Option<f64>) -> Result<Self, ControllerError> {
        let m = Self {
            efficiency,
            force_limit,
        };
        m.validate()?;
        Ok(m)
    }

    /// Checks the parameters against the ranges in the field docs.
    pub fn validate(&self) -> Result<(), ControllerError> {
        check(
            self.efficiency > 0.0 && self.efficiency <= 1.0,
            "efficiency",
            self.efficiency,
            "in (0, 1]",
        )?;
        if let Some(limit) = self.force_limit {
            check(
                limit.is_finite() && limit > 0.0,
                "force_limit",
                limit,
                "finite and > 0 N",
            )?;
        }
        Ok(())
    }

    /// The delivered force (N) for a commanded force `commanded` (N, from eq. 7).
    #[inline]
    pub fn delivered(&self, commanded: f64) -> f64 {
        let f = self.efficiency * commanded;
        match self.force_limit {
            Some(limit) => f.clamp(-limit, limit),
            None => f,
        }
    }

    /// `d(delivered)/d(commanded)` (dimensionless): `efficiency` inside the limit, 0 when
    /// saturated. Multiplies a command rate (N/s) into a delivered-force rate.
    #[inline]
    pub fn gain(&self, commanded: f64) -> f64 {
        match self.force_limit {
            Some(limit) if (self.efficiency * commanded).abs() >= limit => 0.0,
            _ => self.efficiency,
        }
    }

    /// The distance to saturation, `limit - |efficiency x commanded|` (N): positive inside,
    /// zero on the kink, `None` without a limit. A closed-loop model can watch it as a kink
    /// guard of the flow.
    #[inline]
    pub fn saturation_margin(&self, commanded: f64) -> Option<f64> {
        self.force_limit
            .map(|limit| limit - (self.efficiency * commanded).abs())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn efficiency_scales_and_limit_clips() {
        let m = Manipulator::new(0.9, Some(100.0)).unwrap();
        assert!((m.delivered(50.0) - 45.0).abs() < 1e-12);
        assert_eq!(m.delivered(200.0), 100.0);
        assert_eq!(m.delivered(-200.0), -100.0);
        assert_eq!(m.gain(50.0), 0.9);
        assert_eq!(m.gain(-200.0), 0.0);
        assert!((m.saturation_margin(50.0).unwrap() - 55.0).abs() < 1e-12);
        assert_eq!(Manipulator::default().delivered(-7.5), -7.5);
        assert_eq!(Manipulator::default().saturation_margin(1.0), None);
    }

    #[test]
    fn gain_is_the_derivative() {
        let m = Manipulator::new(0.8, Some(10.0)).unwrap();
        for &c in &[-20.0, -5.0, 3.0, 11.0, 30.0] {
            let h = 1e-6;
            let fd = (m.delivered(c + h) - m.delivered(c - h)) / (2.0 * h);
            assert!((fd - m.gain(c)).abs() < 1e-6, "c = {c}");
        }
    }

    #[test]
    fn validation() {
        assert!(Manipulator::new(0.0, None).is_err());
        assert!(Manipulator::new(1.1, None).is_err());
        assert!(Manipulator::new(f64::NAN, None).is_err());
        assert!(Manipulator::new(1.0, Some(0.0)).is_err());
        let m: Manipulator = serde_json::from_str("{}").unwrap();
        assert_eq!(m, Manipulator::default());
    }
}
