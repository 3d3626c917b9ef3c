//! The rigid assembly moved by thrusters only (paper eq. 2): `m x'' = u1 + u2`.

use serde::{Deserialize, Serialize};

use crate::{positive, PlantError};

/// Index of the position `x` (m) in the rigid-body state vector.
pub const X: usize = 0;
/// Index of the velocity `v = x'` (m/s) in the rigid-body state vector.
pub const V: usize = 1;
/// Number of state components of the rigid body: `[x, v]` (m, m/s).
pub const DIM: usize = 2;

/// A rigid body of mass `m` on a line, pushed by two thrusters (paper eq. 2).
///
/// For the paper's comparison (Section V, Fig. 11) the mass is that of the whole assembly,
/// `m0 + m1 + m2` ([`crate::FreeFlyers::total_mass`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigidBody {
    /// The mass `m` (kg).
    pub mass: f64,
}

impl RigidBody {
    /// Number of state components, the same as [`DIM`].
    pub const DIM: usize = DIM;

    /// A validated rigid body of mass `mass` (kg, finite and > 0).
    pub fn new(mass: f64) -> Result<Self, PlantError> {
        let body = Self { mass };
        body.validate()?;
        Ok(body)
    }

    /// Checks the mass (for values built from the public field or deserialized).
    pub fn validate(&self) -> Result<(), PlantError> {
        if positive(self.mass) {
            Ok(())
        } else {
            Err(PlantError::Mass { value: self.mass })
        }
    }

    /// The default initial state: at rest at `0 m`.
    pub fn initial_state(&self) -> [f64; DIM] {
        [0.0; DIM]
    }

    /// The acceleration `(u1 + u2) / m` (m/s^2) under thruster forces `u1`, `u2` (N), eq. 2.
    #[inline]
    pub fn acceleration(&self, u1: f64, u2: f64) -> f64 {
        (u1 + u2) / self.mass
    }

    /// The flow: writes `dx[0..DIM]` (m/s, m/s^2) from `x[0..DIM]` and the thruster forces
    /// `u1`, `u2` (N), eq. 2. Components beyond [`DIM`] are left alone. Panics if either slice
    /// is shorter than [`DIM`].
    #[inline]
    pub fn flow(&self, x: &[f64], u1: f64, u2: f64, dx: &mut [f64]) {
        dx[X] = x[V];
        dx[V] = self.acceleration(u1, u2);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validates_mass() {
        assert_eq!(RigidBody::new(-3.0), Err(PlantError::Mass { value: -3.0 }));
        assert!(RigidBody::new(f64::INFINITY).is_err());
        assert_eq!(RigidBody::new(580.0).unwrap().mass, 580.0);
    }

    #[test]
    fn flow_has_eq2_layout_and_sign() {
        // x' = v, v' = (50 - 20)/580; the trailing component is not touched.
        let body = RigidBody::new(580.0).unwrap();
        let mut dx = [0.0; 3];
        let x = [1.0, 2.0, 7.0];
        body.flow(&x, 50.0, -20.0, &mut dx);
        assert_eq!(dx[..2], [2.0, 30.0 / 580.0]);
        assert_eq!(dx[2], 0.0);
        assert_eq!(body.initial_state(), [0.0, 0.0]);
    }
}
