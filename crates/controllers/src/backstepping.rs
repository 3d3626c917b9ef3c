//! The backstepping controller of the free-flyer system (paper eq. 7 and 8, as corrected in docs/model.md).
//!
//! With `S_i = e_i' + K_i e_i` and `ad = xd''`, the manipulator forces (eq. 7) are
//!
//! ```text
//! u10 = m0/2 K0 S0 + m1 K1 S1 + m2 K2 S2 - m0/2 ad
//! u02 = m0/2 K0 S0 - m1 K1 S1 - m2 K2 S2 - m0/2 ad
//! ```
//!
//! and the proportional thrust commands `c1`, `c2` follow eq. 8 either as printed
//! ([`ThrustLaw::Paper`]) or with the feed-forward that makes every error obey
//! `e_i'' = -K_i S_i` ([`ThrustLaw::Consistent`]). The on-off thrusters of eq. 9 compare these
//! commands with a threshold ([`crate::thruster`]).

use oosim_plants::ErrorState;
use serde::{Deserialize, Serialize};

use crate::error::{check, ControllerError};

/// Which feed-forward the thrust commands `c1`, `c2` carry (eq. 8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ThrustLaw {
    /// Eq. 8 as printed: `c1 = m0/2 ad - m2 K2 S2 - (m0/2 + m1) K0 S0`,
    /// `c2 = m0/2 ad + m1 K1 S1 - (m0/2 + m2) K0 S0`. With proportional thrusters,
    /// `e1'' = -K1 S1 + ad` and `e2'' = -K2 S2 - ad`. Used to reproduce the paper's figures.
    #[default]
    Paper,
    /// The consistent law: `c1 = (m0/2 + m1) ad - m2 K2 S2 - (m0/2 + m1) K0 S0`,
    /// `c2 = (m0/2 + m2) ad + m1 K1 S1 - (m0/2 + m2) K0 S0`. With proportional thrusters,
    /// every `e_i'' = -K_i e_i' - K_i^2 e_i` exactly.
    Consistent,
}

/// The controller's outputs at one instant (N).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BacksteppingOutput {
    /// Manipulator 1 force command `u10` (N), eq. 7.
    pub u10: f64,
    /// Manipulator 2 force command `u02` (N), eq. 7.
    pub u02: f64,
    /// Proportional thrust command for thruster 1, `c1` (N), eq. 8; on-off per eq. 9.
    pub c1: f64,
    /// Proportional thrust command for thruster 2, `c2` (N), eq. 8; on-off per eq. 9.
    pub c2: f64,
}

/// The backstepping controller: gains and the thrust law (eq. 7 and 8).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Backstepping {
    /// `[K0, K1, K2]` (1/s), each finite and > 0. The paper uses `[1.5, 0.8, 0.8]`.
    pub gains: [f64; 3],
    /// The thrust feed-forward. (default: `paper`)
    #[serde(default)]
    pub law: ThrustLaw,
}

impl Backstepping {
    /// A validated controller with gains `[K0, K1, K2]` (1/s).
    pub fn new(gains: [f64; 3], law: ThrustLaw) -> Result<Self, ControllerError> {
        let c = Self { gains, law };
        c.validate()?;
        Ok(c)
    }

    /// Checks the gains: each finite and > 0 (1/s).
    pub fn validate(&self) -> Result<(), ControllerError> {
        const NAMES: [&str; 3] = ["K0", "K1", "K2"];
        for (name, &k) in NAMES.iter().zip(&self.gains) {
            check(k.is_finite() && k > 0.0, name, k, "finite and > 0 1/s")?;
        }
        Ok(())
    }

    /// `S_i = e_i' + K_i e_i` (m/s) from `e` (m) and `e'` (m/s).
    #[inline]
    pub fn sliding_variables(&self, e: &[f64; 3], de: &[f64; 3]) -> [f64; 3] {
        let k = self.gains;
        [
            de[0] + k[0] * e[0],
            de[1] + k[1] * e[1],
            de[2] + k[2] * e[2],
        ]
    }

    /// The linear map shared by [`Self::output`] and [`Self::output_rate`]: eq. 7 and 8 are
    /// linear in `(S, ad)`, so their time derivatives are the same map applied to `(S', ad')`.
    #[inline]
    fn map(&self, masses: &[f64; 3], s: &[f64; 3], ad: f64) -> BacksteppingOutput {
        let [m0, m1, m2] = *masses;
        let k = self.gains;
        let h = 0.5 * m0;
        let (t0, t1, t2) = (k[0] * s[0], m1 * k[1] * s[1], m2 * k[2] * s[2]);
        let (ff1, ff2) = match self.law {
            ThrustLaw::Paper => (h, h),
            ThrustLaw::Consistent => (h + m1, h + m2),
        };
        BacksteppingOutput {
            u10: h * t0 + t1 + t2 - h * ad,
            u02: h * t0 - t1 - t2 - h * ad,
            c1: ff1 * ad - t2 - (h + m1) * t0,
            c2: ff2 * ad + t1 - (h + m2) * t0,
        }
    }

    /// Manipulator forces (eq. 7) and thrust commands (eq. 8, per [`Self::law`]) (N), from
    /// the mass estimates `[m0, m1, m2]` (kg), the errors and their rates (m, m/s) and the
    /// desired acceleration `ad` (m/s^2).
    #[inline]
    pub fn output(&self, masses: &[f64; 3], errors: &ErrorState, ad: f64) -> BacksteppingOutput {
        self.map(masses, &self.sliding_variables(&errors.e, &errors.de), ad)
    }

    /// The exact time derivatives `(u10', u02', c1', c2')` (N/s) of [`Self::output`] within a
    /// smooth piece, from the error rates `e'` (m/s), the error accelerations `e''` (m/s^2,
    /// from the plant under the current forces) and the reference jerk `xd'''` (m/s^3).
    ///
    /// These are the exact guard rates of the thruster switching surfaces (and of the
    /// manipulator-power kinks). `c1'` depends on `e0''` and `e2''` only, neither of which
    /// involves `u1`, so thruster 1 does not chatter against its own surface (docs/model.md); the
    /// same holds for `c2'` and `u2`.
    #[inline]
    pub fn output_rate(
        &self,
        masses: &[f64; 3],
        de: &[f64; 3],
        dde: &[f64; 3],
        jerk: f64,
    ) -> BacksteppingOutput {
        self.map(masses, &self.sliding_variables(de, dde), jerk)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use oosim_plants::{Desired, Forces, FreeFlyers};
    use proptest::prelude::*;

    fn state() -> impl Strategy<Value = ([f64; 6], Desired)> {
        (
            prop::array::uniform6(-3.0..3.0f64),
            (-5.0..5.0f64, -1.0..1.0f64, -0.5..0.5f64),
        )
            .prop_map(|(x, (p, v, a))| {
                (
                    x,
                    Desired {
                        position: p,
                        velocity: v,
                        acceleration: a,
                    },
                )
            })
    }

    fn gains() -> impl Strategy<Value = [f64; 3]> {
        prop::array::uniform3(0.1..3.0f64)
    }

    /// Closed loop with proportional thrusters (u1 = c1, u2 = c2) and exact masses.
    fn error_accels(
        plant: &FreeFlyers,
        law: ThrustLaw,
        k: [f64; 3],
        x: &[f64; 6],
        d: &Desired,
    ) -> ([f64; 3], [f64; 3], ErrorState) {
        let c = Backstepping::new(k, law).unwrap();
        let err = plant.errors(x, d);
        let out = c.output(&plant.masses(), &err, d.acceleration);
        let f = Forces {
            u1: out.c1,
            u2: out.c2,
            u10: out.u10,
            u02: out.u02,
        };
        let dde = plant.error_accelerations(&plant.accelerations(&f), d.acceleration);
        let s = c.sliding_variables(&err.e, &err.de);
        (dde, s, err)
    }

    fn tol(scale: f64) -> f64 {
        1e-10 * (1.0 + scale)
    }

    proptest! {
        #[test]
        fn consistent_law_gives_exact_error_dynamics(
            (x, d) in state(), k in gains(),
            m in (50.0..800.0f64, 20.0..200.0f64, 20.0..200.0f64),
        ) {
            let plant = FreeFlyers::new(m.0, [m.1, m.2], 3.0).unwrap();
            let (dde, _, err) = error_accels(&plant, ThrustLaw::Consistent, k, &x, &d);
            for i in 0..3 {
                let want = -k[i] * err.de[i] - k[i] * k[i] * err.e[i];
                prop_assert!((dde[i] - want).abs() < tol(want.abs()), "i={i}: {} vs {want}", dde[i]);
            }
        }

        #[test]
        fn paper_law_leaves_plus_minus_ad_residuals(
            (x, d) in state(), k in gains(),
            m in (50.0..800.0f64, 20.0..200.0f64, 20.0..200.0f64),
        ) {
            let plant = FreeFlyers::new(m.0, [m.1, m.2], 3.0).unwrap();
            let (dde, s, _) = error_accels(&plant, ThrustLaw::Paper, k, &x, &d);
            let ad = d.acceleration;
            let want = [-k[0] * s[0], -k[1] * s[1] + ad, -k[2] * s[2] - ad];
            for i in 0..3 {
                prop_assert!((dde[i] - want[i]).abs() < tol(want[i].abs()), "i={i}");
            }
        }

        /// c1' does not depend on u1, nor c2' on u2 (docs/model.md, "Exact rates").
        #[test]
        fn own_thrust_does_not_move_own_command(
            (x, d) in state(), k in gains(), u1 in 0.0..50.0f64, u2 in -50.0..0.0f64,
        ) {
            let plant = FreeFlyers::paper();
            let c = Backstepping::new(k, ThrustLaw::Consistent).unwrap();
            let err = plant.errors(&x, &d);
            let out = c.output(&plant.masses(), &err, d.acceleration);
            let rate = |u1: f64, u2: f64| {
                let f = Forces { u1, u2, u10: out.u10, u02: out.u02 };
                let dde = plant.error_accelerations(&plant.accelerations(&f), d.acceleration);
                c.output_rate(&plant.masses(), &err.de, &dde, 0.0)
            };
            let (a, b) = (rate(0.0, u2), rate(u1, u2));
            prop_assert!((a.c1 - b.c1).abs() < 1e-9);
            let (a, b) = (rate(u1, 0.0), rate(u1, u2));
            prop_assert!((a.c2 - b.c2).abs() < 1e-9);
        }
    }

    #[test]
    fn hand_computed_output() {
        // m = [400, 90, 90], K = [1.5, 0.8, 0.8]; S = [1, 2, -1], ad = 0.05.
        let c = Backstepping::new([1.5, 0.8, 0.8], ThrustLaw::Paper).unwrap();
        let err = ErrorState {
            e: [1.0, 2.0, -1.0],
            de: [-0.5, 0.4, -0.2],
        };
        let s = c.sliding_variables(&err.e, &err.de);
        assert!(
            (s[0] - 1.0).abs() < 1e-15 && (s[1] - 2.0).abs() < 1e-15 && (s[2] + 1.0).abs() < 1e-15
        );
        let m = [400.0, 90.0, 90.0];
        let o = c.output(&m, &err, 0.05);
        // u10 = 200*1.5 + 90*0.8*2 + 90*0.8*(-1) - 200*0.05 = 300 + 144 - 72 - 10
        assert!((o.u10 - 362.0).abs() < 1e-12);
        // u02 = 300 - 144 + 72 - 10
        assert!((o.u02 - 218.0).abs() < 1e-12);
        // c1 = 200*0.05 + 72 - 290*1.5 = 10 + 72 - 435
        assert!((o.c1 + 353.0).abs() < 1e-12);
        // c2 = 10 + 144 - 435
        assert!((o.c2 + 281.0).abs() < 1e-12);
        let oc = Backstepping {
            law: ThrustLaw::Consistent,
            ..c
        }
        .output(&m, &err, 0.05);
        assert!((oc.c1 - (o.c1 + 90.0 * 0.05)).abs() < 1e-12);
        assert!((oc.c2 - (o.c2 + 90.0 * 0.05)).abs() < 1e-12);
        assert_eq!((oc.u10, oc.u02), (o.u10, o.u02));
    }

    /// Along a smooth, arbitrary trajectory `x(t)` (closed form) and a sine reference, the
    /// rates match central differences of the outputs.
    #[test]
    fn rates_match_finite_differences_along_a_trajectory() {
        let plant = FreeFlyers::new(380.0, [85.0, 97.0], 3.0).unwrap();
        let m = plant.masses();
        let r = crate::Reference::sine(5.0, 0.07, 0.4, 0.0).unwrap();
        // x_i(t) = p_i + A_i sin(w_i t) + B_i t^2: derivatives in closed form.
        let p = [0.1, -1.4, 1.6];
        let amp = [0.3, 0.2, -0.25];
        let w = [0.9, 1.3, 0.7];
        let b = [0.01, -0.02, 0.015];
        let traj = |t: f64| {
            let mut x = [0.0; 6];
            let mut acc = [0.0; 3];
            for i in 0..3 {
                let (s, c) = (w[i] * t).sin_cos();
                x[2 * i] = p[i] + amp[i] * s + b[i] * t * t;
                x[2 * i + 1] = amp[i] * w[i] * c + 2.0 * b[i] * t;
                acc[i] = -amp[i] * w[i] * w[i] * s + 2.0 * b[i];
            }
            (x, acc)
        };
        for law in [ThrustLaw::Paper, ThrustLaw::Consistent] {
            let c = Backstepping::new([1.5, 0.8, 0.6], law).unwrap();
            let out = |t: f64| {
                let (x, _) = traj(t);
                let d = r.desired(t);
                c.output(&m, &plant.errors(&x, &d), d.acceleration)
            };
            for &t in &[0.0, 3.7, 12.5, 40.0] {
                let (x, acc) = traj(t);
                let d = r.desired(t);
                let err = plant.errors(&x, &d);
                let dde = plant.error_accelerations(&acc, d.acceleration);
                let rate = c.output_rate(&m, &err.de, &dde, r.jerk(t));
                let h = 1e-4;
                let (hi, lo) = (out(t + h), out(t - h));
                let fd = [
                    (hi.u10 - lo.u10) / (2.0 * h),
                    (hi.u02 - lo.u02) / (2.0 * h),
                    (hi.c1 - lo.c1) / (2.0 * h),
                    (hi.c2 - lo.c2) / (2.0 * h),
                ];
                let exact = [rate.u10, rate.u02, rate.c1, rate.c2];
                for (f, e) in fd.iter().zip(&exact) {
                    assert!(
                        (f - e).abs() < 1e-6 * (1.0 + e.abs()),
                        "{law:?} t={t}: {fd:?} vs {exact:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn validation_and_serde() {
        assert!(matches!(
            Backstepping::new([1.5, 0.0, 0.8], ThrustLaw::Paper),
            Err(ControllerError::InvalidParameter { name: "K1", value, .. }) if value == 0.0
        ));
        assert_eq!(
            serde_json::to_string(&ThrustLaw::Consistent).unwrap(),
            r#""consistent""#
        );
        assert_eq!(
            serde_json::from_str::<ThrustLaw>(r#""paper""#).unwrap(),
            ThrustLaw::Paper
        );
        let c: Backstepping = serde_json::from_str(r#"{"gains":[1.5,0.8,0.8]}"#).unwrap();
        assert_eq!(c.law, ThrustLaw::Paper);
    }
}
