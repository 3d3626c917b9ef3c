//! The passive body held by two free-flying robots (paper Section III, eq. 5 and 6).
//!
//! Positions are measured along one line, `+x` to the right. The left robot (1) sits at
//! `x1 < x0`, the right robot (2) at `x2 > x0`. Each robot carries one thruster pointing away
//! from the body, so thruster 1 pushes `+x` (`u1 >= 0`) and thruster 2 pushes `-x` (`u2 <= 0`).
//! Manipulator 1 applies `+u10` to robot 1 and `-u10` to the body; manipulator 2 applies
//! `+u02` to robot 2 and `-u02` to the body (a firm, bidirectional grasp).

use serde::{Deserialize, Serialize};

use crate::{positive, PlantError};

/// Index of the body position `x0` (m) in the state vector.
pub const X0: usize = 0;
/// Index of the body velocity `v0 = x0'` (m/s) in the state vector.
pub const V0: usize = 1;
/// Index of the left robot position `x1` (m) in the state vector.
pub const X1: usize = 2;
/// Index of the left robot velocity `v1 = x1'` (m/s) in the state vector.
pub const V1: usize = 3;
/// Index of the right robot position `x2` (m) in the state vector.
pub const X2: usize = 4;
/// Index of the right robot velocity `v2 = x2'` (m/s) in the state vector.
pub const V2: usize = 5;
/// Number of state components of the plant: `[x0, v0, x1, v1, x2, v2]` (m, m/s, ...).
pub const DIM: usize = 6;

/// Physical parameters of the body held by two free-flyers (paper Section III and V).
///
/// The paper's values (Section V) are `m0 = 400 kg`, `m1 = m2 = 90 kg`, `xm = 3 m`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeFlyers {
    /// Mass of the passive body, `m0` (kg).
    pub body_mass: f64,
    /// Masses of the left and right robots, `[m1, m2]` (kg).
    pub robot_masses: [f64; 2],
    /// Manipulator reach `xm` (m): the nominal robot-body distance is `xm / 2` (eq. 6).
    pub reach: f64,
}

/// The four forces acting in the free-flyer plant (N), paper eq. 5.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Forces {
    /// Thruster force on the left robot, `u1` (N); `0` or `+fm` in on-off mode.
    pub u1: f64,
    /// Thruster force on the right robot, `u2` (N); `0` or `-fm` in on-off mode.
    pub u2: f64,
    /// Manipulator 1 force, `u10` (N): `+u10` on the left robot, `-u10` on the body.
    pub u10: f64,
    /// Manipulator 2 force, `u02` (N): `+u02` on the right robot, `-u02` on the body.
    pub u02: f64,
}

/// The desired motion of the body at one instant: `xd`, `vd = xd'`, `ad = xd''`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Desired {
    /// Desired body position `xd` (m).
    pub position: f64,
    /// Desired body velocity `vd` (m/s).
    pub velocity: f64,
    /// Desired body acceleration `ad` (m/s^2).
    pub acceleration: f64,
}

/// The error variables of eq. 6 (as corrected) and their rates.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ErrorState {
    /// `[e0, e1, e2]` (m): `e0 = x0 - xd`, `e1 = x0 - x1 - xm/2`, `e2 = x2 - x0 - xm/2`.
    pub e: [f64; 3],
    /// `[e0', e1', e2']` (m/s): `v0 - vd`, `v0 - v1`, `v2 - v0`.
    pub de: [f64; 3],
}

impl FreeFlyers {
    /// Number of state components, the same as [`DIM`].
    pub const DIM: usize = DIM;

    /// A validated plant: masses `m0` (kg), `[m1, m2]` (kg) and reach `xm` (m), all finite
    /// and strictly positive.
    pub fn new(body_mass: f64, robot_masses: [f64; 2], reach: f64) -> Result<Self, PlantError> {
        let plant = Self {
            body_mass,
            robot_masses,
            reach,
        };
        plant.validate()?;
        Ok(plant)
    }

    /// The paper's plant (Section V): `m0 = 400 kg`, `m1 = m2 = 90 kg`, `xm = 3 m`.
    pub fn paper() -> Self {
        Self {
            body_mass: 400.0,
            robot_masses: [90.0, 90.0],
            reach: 3.0,
        }
    }

    /// Checks every parameter (for values built from public fields or deserialized).
    pub fn validate(&self) -> Result<(), PlantError> {
        if !positive(self.body_mass) {
            return Err(PlantError::BodyMass {
                value: self.body_mass,
            });
        }
        for (index, &value) in self.robot_masses.iter().enumerate() {
            if !positive(value) {
                return Err(PlantError::RobotMass { index, value });
            }
        }
        if !positive(self.reach) {
            return Err(PlantError::Reach { value: self.reach });
        }
        Ok(())
    }

    /// `[m0, m1, m2]` (kg), the order the controllers take masses in.
    #[inline]
    pub fn masses(&self) -> [f64; 3] {
        [self.body_mass, self.robot_masses[0], self.robot_masses[1]]
    }

    /// `m0 + m1 + m2` (kg): the mass of the equivalent rigid assembly (eq. 2).
    #[inline]
    pub fn total_mass(&self) -> f64 {
        self.body_mass + self.robot_masses[0] + self.robot_masses[1]
    }

    /// The default initial state: everything at rest, the body at `0 m`, the robots at
    /// `-xm/2` and `+xm/2` (m), so that every error variable of eq. 6 with `xd = 0` is zero.
    pub fn initial_state(&self) -> [f64; DIM] {
        let mut x = [0.0; DIM];
        x[X1] = -0.5 * self.reach;
        x[X2] = 0.5 * self.reach;
        x
    }

    /// The accelerations `[a0, a1, a2]` (m/s^2) under `forces` (eq. 5, corrected):
    /// `m1 a1 = u1 + u10`, `m0 a0 = -u10 - u02`, `m2 a2 = u2 + u02`.
    #[inline]
    pub fn accelerations(&self, forces: &Forces) -> [f64; 3] {
        let [m0, m1, m2] = self.masses();
        [
            -(forces.u10 + forces.u02) / m0,
            (forces.u1 + forces.u10) / m1,
            (forces.u2 + forces.u02) / m2,
        ]
    }

    /// The flow of the plant: writes `dx[0..DIM]` (m/s, m/s^2) from `x[0..DIM]` and `forces`
    /// (eq. 5). Components of `x` and `dx` beyond [`DIM`] are left alone, so the plant can be
    /// the head of a larger closed-loop state. Panics if either slice is shorter than [`DIM`].
    #[inline]
    pub fn flow(&self, x: &[f64], forces: &Forces, dx: &mut [f64]) {
        let [a0, a1, a2] = self.accelerations(forces);
        dx[X0] = x[V0];
        dx[V0] = a0;
        dx[X1] = x[V1];
        dx[V1] = a1;
        dx[X2] = x[V2];
        dx[V2] = a2;
    }

    /// The robot-body distances `[d1, d2]` (m): `d1 = x0 - x1`, `d2 = x2 - x0`. The grasp is
    /// feasible while both stay in `(0, xm)`.
    #[inline]
    pub fn distances(&self, x: &[f64]) -> [f64; 2] {
        [x[X0] - x[X1], x[X2] - x[X0]]
    }

    /// The error variables of eq. 6 and their rates, from the state `x` (m, m/s) and the
    /// desired motion `desired` (its acceleration is not used). The third line of eq. 6 is
    /// misprinted as `e1` in the paper; it is `e2 = x2 - x0 - xm/2`.
    #[inline]
    pub fn errors(&self, x: &[f64], desired: &Desired) -> ErrorState {
        let half = 0.5 * self.reach;
        ErrorState {
            e: [
                x[X0] - desired.position,
                x[X0] - x[X1] - half,
                x[X2] - x[X0] - half,
            ],
            de: [x[V0] - desired.velocity, x[V0] - x[V1], x[V2] - x[V0]],
        }
    }

    /// The error accelerations `[e0'', e1'', e2'']` (m/s^2) from the body and robot
    /// accelerations `[a0, a1, a2]` (m/s^2) and the desired acceleration `ad` (m/s^2):
    /// `a0 - ad`, `a0 - a1`, `a2 - a0`.
    #[inline]
    pub fn error_accelerations(&self, accelerations: &[f64; 3], ad: f64) -> [f64; 3] {
        let [a0, a1, a2] = *accelerations;
        [a0 - ad, a0 - a1, a2 - a0]
    }

    /// The matrix `B` (1/kg) of the error dynamics (eq. 5, corrected):
    /// `[e0'', e1'', e2'']^T = B [u1, u10, u02, u2]^T - [ad, 0, 0]^T`.
    ///
    /// Row 2 (the `e1''` row) has `-(m0 + m1)/(m0 m1)` in the `u10` column, where the paper
    /// prints `+`; rows 1 and 3 are as printed.
    pub fn error_dynamics_matrix(&self) -> [[f64; 4]; 3] {
        let [m0, m1, m2] = self.masses();
        [
            [0.0, -1.0 / m0, -1.0 / m0, 0.0],
            [-1.0 / m1, -(m0 + m1) / (m0 * m1), -1.0 / m0, 0.0],
            [0.0, 1.0 / m0, (m0 + m2) / (m0 * m2), 1.0 / m2],
        ]
    }

    /// The mechanical power of each manipulator `[P1, P2]` (W): `P1 = u10 (v1 - v0)`,
    /// `P2 = u02 (v2 - v0)`. Positive when the manipulator does work on the pair it connects.
    #[inline]
    pub fn manipulator_powers(&self, x: &[f64], forces: &Forces) -> [f64; 2] {
        [forces.u10 * (x[V1] - x[V0]), forces.u02 * (x[V2] - x[V0])]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn forces() -> impl Strategy<Value = Forces> {
        (
            -100.0..100.0f64,
            -100.0..100.0f64,
            -500.0..500.0f64,
            -500.0..500.0f64,
        )
            .prop_map(|(u1, u2, u10, u02)| Forces { u1, u2, u10, u02 })
    }

    fn plant() -> impl Strategy<Value = FreeFlyers> {
        (10.0..1000.0f64, 10.0..200.0f64, 10.0..200.0f64, 0.5..5.0f64)
            .prop_map(|(m0, m1, m2, xm)| FreeFlyers::new(m0, [m1, m2], xm).unwrap())
    }

    #[test]
    fn constructor_rejects_bad_values_and_carries_them() {
        assert_eq!(
            FreeFlyers::new(0.0, [90.0, 90.0], 3.0),
            Err(PlantError::BodyMass { value: 0.0 })
        );
        assert_eq!(
            FreeFlyers::new(400.0, [90.0, -1.0], 3.0),
            Err(PlantError::RobotMass {
                index: 1,
                value: -1.0
            })
        );
        assert!(matches!(
            FreeFlyers::new(400.0, [90.0, 90.0], f64::NAN),
            Err(PlantError::Reach { value }) if value.is_nan()
        ));
        assert_eq!(
            FreeFlyers::new(400.0, [90.0, 90.0], 3.0),
            Ok(FreeFlyers::paper())
        );
        let msg = PlantError::RobotMass {
            index: 0,
            value: -2.5,
        }
        .to_string();
        assert!(msg.contains("robot 1") && msg.contains("-2.5"), "{msg}");
    }

    #[test]
    fn initial_state_has_zero_errors_and_half_reach_distances() {
        let p = FreeFlyers::paper();
        let x = p.initial_state();
        assert_eq!(x, [0.0, 0.0, -1.5, 0.0, 1.5, 0.0]);
        assert_eq!(p.distances(&x), [1.5, 1.5]);
        let err = p.errors(&x, &Desired::default());
        assert_eq!(err, ErrorState::default());
    }

    #[test]
    fn errors_follow_eq6_on_a_hand_computed_state() {
        let p = FreeFlyers::paper();
        let x = [2.0, 0.3, 0.1, -0.2, 3.9, 0.7];
        let d = Desired {
            position: 1.5,
            velocity: 0.5,
            acceleration: 0.05,
        };
        let err = p.errors(&x, &d);
        // e0 = 2 - 1.5, e1 = 2 - 0.1 - 1.5, e2 = 3.9 - 2 - 1.5
        assert_relative_eq!(err.e[0], 0.5, epsilon = 1e-15);
        assert_relative_eq!(err.e[1], 0.4, epsilon = 1e-15);
        assert_relative_eq!(err.e[2], 0.4, epsilon = 1e-15);
        assert_relative_eq!(err.de[0], -0.2, epsilon = 1e-15);
        assert_relative_eq!(err.de[1], 0.5, epsilon = 1e-15);
        assert_relative_eq!(err.de[2], 0.4, epsilon = 1e-15);
    }

    #[test]
    fn flow_writes_only_the_plant_head() {
        let p = FreeFlyers::paper();
        let x = [0.0, 1.0, -1.5, 2.0, 1.5, 3.0, 42.0];
        let mut dx = [f64::NAN; 7];
        let f = Forces {
            u1: 50.0,
            u2: 0.0,
            u10: 40.0,
            u02: -40.0,
        };
        p.flow(&x, &f, &mut dx);
        assert_eq!(&dx[..6], &[1.0, 0.0, 2.0, 1.0, 3.0, -40.0 / 90.0]);
        assert!(dx[6].is_nan());
    }

    proptest! {
        /// Internal manipulator forces cancel: total momentum changes only by the thrust.
        #[test]
        fn momentum_changes_by_thrust_only(p in plant(), f in forces()) {
            let [m0, m1, m2] = p.masses();
            let [a0, a1, a2] = p.accelerations(&f);
            let lhs = m0 * a0 + m1 * a1 + m2 * a2;
            prop_assert!((lhs - (f.u1 + f.u2)).abs() <= 1e-9 * (1.0 + f.u1.abs() + f.u2.abs() + f.u10.abs() + f.u02.abs()));
        }

        /// The corrected matrix of eq. 5 reproduces the error accelerations computed from the
        /// body and robot accelerations.
        #[test]
        fn error_matrix_agrees_with_accelerations(p in plant(), f in forces(), ad in -1.0..1.0f64) {
            let b = p.error_dynamics_matrix();
            let u = [f.u1, f.u10, f.u02, f.u2];
            let direct = p.error_accelerations(&p.accelerations(&f), ad);
            for (i, row) in b.iter().enumerate() {
                let via_matrix: f64 = row.iter().zip(&u).map(|(bij, uj)| bij * uj).sum::<f64>()
                    - if i == 0 { ad } else { 0.0 };
                prop_assert!((via_matrix - direct[i]).abs() <= 1e-12 * (1.0 + direct[i].abs() + 10.0),
                    "row {i}: {via_matrix} vs {direct:?}");
            }
        }

        /// Error rates are the time derivatives of the errors: a first-order step along the
        /// flow moves `e` by `h e'` (exactly, since e is affine in x).
        #[test]
        fn error_rates_are_derivatives(p in plant(), f in forces(),
            x in prop::array::uniform6(-5.0..5.0f64), vd in -1.0..1.0f64) {
            let d = Desired { position: 0.3, velocity: vd, acceleration: 0.0 };
            let mut dx = [0.0; DIM];
            p.flow(&x, &f, &mut dx);
            let h = 1e-3;
            let x2: Vec<f64> = x.iter().zip(&dx).map(|(a, b)| a + h * b).collect();
            let d2 = Desired { position: d.position + h * vd, ..d };
            let (e1, e2) = (p.errors(&x, &d), p.errors(&x2, &d2));
            for i in 0..3 {
                prop_assert!(((e2.e[i] - e1.e[i]) / h - e1.de[i]).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn paper_row2_sign_is_corrected() {
        let p = FreeFlyers::paper();
        let b = p.error_dynamics_matrix();
        assert_relative_eq!(
            b[1][1],
            -(400.0 + 90.0) / (400.0 * 90.0),
            max_relative = 1e-15
        );
        // A pure u10 pulls robot 1 towards +x and the body towards -x: e1 = x0 - x1 shrinks.
        let a = p.accelerations(&Forces {
            u10: 1.0,
            ..Forces::default()
        });
        assert!(p.error_accelerations(&a, 0.0)[1] < 0.0);
    }

    #[test]
    fn manipulator_powers_sign() {
        let p = FreeFlyers::paper();
        let x = [0.0, 0.1, -1.5, 0.3, 1.5, -0.2];
        let f = Forces {
            u10: 10.0,
            u02: 20.0,
            ..Forces::default()
        };
        let [p1, p2] = p.manipulator_powers(&x, &f);
        assert_relative_eq!(p1, 10.0 * 0.2, epsilon = 1e-14);
        assert_relative_eq!(p2, 20.0 * -0.3, epsilon = 1e-14);
    }
}
