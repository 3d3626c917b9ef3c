//! Imperfect knowledge: mass estimates and velocity-measurement noise (paper Section V,
//! robustness case, Fig. 9 and 10).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::error::{check, ControllerError};

/// Relative errors of the controller's mass estimates: `estimate = true x (1 + error)`, each
/// error > -1 (dimensionless). The paper's robustness case uses 15 % on the body, 10 % and 5 %
/// on the robots.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassErrors {
    /// Relative error of the body mass estimate (dimensionless). (default: 0)
    #[serde(default)]
    pub body: f64,
    /// Relative errors of the robot mass estimates `[robot 1, robot 2]`. (default: `[0, 0]`)
    #[serde(default)]
    pub robots: [f64; 2],
}

impl MassErrors {
    /// Validated relative errors, each finite and > -1.
    pub fn new(body: f64, robots: [f64; 2]) -> Result<Self, ControllerError> {
        let m = Self { body, robots };
        m.validate()?;
        Ok(m)
    }

    /// Checks that each error is finite and > -1 (so each estimate stays positive).
    pub fn validate(&self) -> Result<(), ControllerError> {
        const NAMES: [&str; 3] = ["body", "robots[0]", "robots[1]"];
        for (name, e) in NAMES.iter().zip(self.as_array()) {
            check(e.is_finite() && e > -1.0, name, e, "finite and > -1")?;
        }
        Ok(())
    }

    fn as_array(&self) -> [f64; 3] {
        [self.body, self.robots[0], self.robots[1]]
    }

    /// The estimates `[m0, m1, m2] x (1 + error)` (kg) of the true masses `[m0, m1, m2]` (kg).
    pub fn estimate(&self, masses: [f64; 3]) -> [f64; 3] {
        let e = self.as_array();
        [
            masses[0] * (1.0 + e[0]),
            masses[1] * (1.0 + e[1]),
            masses[2] * (1.0 + e[2]),
        ]
    }
}

/// Gaussian noise on the three measured velocities `v0, v1, v2`: each sample is an independent
/// `N(0, variance)` draw (m/s). The paper's robustness case uses `variance = 0.04 m^2/s^2`.
///
/// A sample is meant to be drawn at each controller sample and held until the next (noise in
/// continuous time has no meaning for an ODE). The stream is a ChaCha8 generator seeded by
/// `(seed, stream)`, so run `k` of a sweep uses stream `k` and results do not depend on the
/// number of threads or the order in which runs execute.
#[derive(Debug, Clone)]
pub struct VelocityNoise {
    rng: ChaCha8Rng,
    normal: Normal<f64>,
    variance: f64,
}

impl VelocityNoise {
    /// A noise source of the given `variance` (m^2/s^2, finite and >= 0), seeded with
    /// `ChaCha8Rng::seed_from_u64(seed)` then `set_stream(stream)`.
    pub fn new(variance: f64, seed: u64, stream: u64) -> Result<Self, ControllerError> {
        check(
            variance.is_finite() && variance >= 0.0,
            "variance",
            variance,
            "finite and >= 0 m^2/s^2",
        )?;
        let normal =
            Normal::new(0.0, variance.sqrt()).map_err(|_| ControllerError::InvalidParameter {
                name: "variance",
                value: variance,
                expected: "finite and >= 0 m^2/s^2",
            })?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        Ok(Self {
            rng,
            normal,
            variance,
        })
    }

    /// The variance (m^2/s^2).
    pub fn variance(&self) -> f64 {
        self.variance
    }

    /// The next noise vector `[n0, n1, n2]` (m/s).
    pub fn sample(&mut self) -> [f64; 3] {
        if self.variance == 0.0 {
            return [0.0; 3];
        }
        let n = &self.normal;
        let r = &mut self.rng;
        [n.sample(r), n.sample(r), n.sample(r)]
    }

    /// The measured velocities: `v + sample()` (m/s) for the true `[v0, v1, v2]` (m/s).
    pub fn measure(&mut self, v: [f64; 3]) -> [f64; 3] {
        let n = self.sample();
        [v[0] + n[0], v[1] + n[1], v[2] + n[2]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mass_estimates() {
        let e = MassErrors::new(0.15, [0.10, -0.05]).unwrap();
        let est = e.estimate([400.0, 90.0, 90.0]);
        assert!((est[0] - 460.0).abs() < 1e-12);
        assert!((est[1] - 99.0).abs() < 1e-12);
        assert!((est[2] - 85.5).abs() < 1e-12);
        assert!(MassErrors::new(-1.0, [0.0, 0.0]).is_err());
        assert!(matches!(
            MassErrors::new(0.0, [0.0, f64::NAN]),
            Err(ControllerError::InvalidParameter {
                name: "robots[1]",
                ..
            })
        ));
        assert_eq!(
            MassErrors::default().estimate([1.0, 2.0, 3.0]),
            [1.0, 2.0, 3.0]
        );
    }

    #[test]
    fn same_seed_and_stream_give_the_same_sequence() {
        let mut a = VelocityNoise::new(0.04, 7, 3).unwrap();
        let mut b = VelocityNoise::new(0.04, 7, 3).unwrap();
        let mut other_stream = VelocityNoise::new(0.04, 7, 4).unwrap();
        let mut other_seed = VelocityNoise::new(0.04, 8, 3).unwrap();
        let (sa, sb) = (a.sample(), b.sample());
        assert_eq!(sa, sb);
        assert_ne!(sa, other_stream.sample());
        assert_ne!(sa, other_seed.sample());
        // A clone continues the same sequence independently.
        let mut c = a.clone();
        for _ in 0..10 {
            assert_eq!(a.sample(), c.sample());
        }
        let v = [1.0, 2.0, 3.0];
        let n = b.clone().sample();
        assert_eq!(b.measure(v), [v[0] + n[0], v[1] + n[1], v[2] + n[2]]);
    }

    #[test]
    fn sample_moments_match_the_variance() {
        let var = 0.04;
        let mut noise = VelocityNoise::new(var, 2024, 0).unwrap();
        let n = 60_000;
        let mut sum = [0.0; 3];
        let mut sq = [0.0; 3];
        let mut cross = 0.0;
        for _ in 0..n {
            let s = noise.sample();
            for i in 0..3 {
                sum[i] += s[i];
                sq[i] += s[i] * s[i];
            }
            cross += s[0] * s[1];
        }
        let nf = n as f64;
        for i in 0..3 {
            let mean = sum[i] / nf;
            let sample_var = sq[i] / nf - mean * mean;
            // Standard errors: sqrt(var/n) = 8e-4 for the mean, var sqrt(2/n) = 2.3e-4 for
            // the variance; allow about 5 of them.
            assert!(mean.abs() < 4e-3, "component {i}: mean {mean}");
            assert!(
                (sample_var - var).abs() < 1.2e-3,
                "component {i}: variance {sample_var}"
            );
        }
        // The components are independent: their covariance is near zero.
        assert!((cross / nf).abs() < 1e-3, "covariance {}", cross / nf);
    }

    #[test]
    fn zero_variance_is_silent_and_negative_is_rejected() {
        let mut z = VelocityNoise::new(0.0, 1, 1).unwrap();
        assert_eq!(z.sample(), [0.0; 3]);
        assert!(VelocityNoise::new(-0.1, 1, 1).is_err());
        assert!(VelocityNoise::new(f64::INFINITY, 1, 1).is_err());
    }
}
