//! Thruster mounts on a robot: where each thruster sits, where it pushes, how hard.

use serde::{Deserialize, Serialize};

use super::error::{check, PlanarError};
use super::{cross, norm};

/// One thruster on a robot, in the robot frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ThrusterMount {
    /// Where the thruster sits, relative to the robot's centre of mass (m, robot frame).
    pub position: [f64; 2],
    /// The unit direction of the force it delivers on the robot (robot frame); the exhaust
    /// leaves along the opposite direction.
    pub direction: [f64; 2],
    /// Force of the open thruster `fm` (N), > 0.
    pub force: f64,
}

impl ThrusterMount {
    /// A validated mount; `direction` is normalised (it must be finite and non-zero).
    pub fn new(position: [f64; 2], direction: [f64; 2], force: f64) -> Result<Self, PlanarError> {
        let length = norm(direction);
        check(
            length.is_finite() && length > 0.0,
            || "direction".into(),
            length,
            "a finite non-zero vector (the value is its length)",
        )?;
        check(
            position.iter().all(|v| v.is_finite()),
            || "position".into(),
            norm(position),
            "finite (m)",
        )?;
        check(
            force.is_finite() && force > 0.0,
            || "force".into(),
            force,
            "finite and > 0 N",
        )?;
        Ok(Self {
            position,
            direction: [direction[0] / length, direction[1] / length],
            force,
        })
    }

    /// The wrench `(Fx, Fy, T)` of the open thruster on the robot (N, N, N m; robot frame,
    /// moment about the centre of mass): `fm d` and `position x fm d`.
    pub fn wrench(&self) -> [f64; 3] {
        let f = [
            self.force * self.direction[0],
            self.force * self.direction[1],
        ];
        [f[0], f[1], cross(self.position, f)]
    }
}

/// The default layout of eight thrusters of force `force` (N) on a robot of footprint radius
/// `radius` (m): a square of half-side `a = radius / sqrt 2` (its corners on the footprint),
/// two thrusters on each face at `+-a/2` from the face's centre, each exhausting out of its
/// face and so pushing the robot inward. Order: face `+x` (at `y = +a/2`, `-a/2`), face `-x`
/// (`y = +a/2`, `-a/2`), face `+y` (`x = +a/2`, `-a/2`), face `-y` (`x = +a/2`, `-a/2`).
/// The two of a face give opposite torques `+-fm a/2`, so one of a face with the opposite
/// one of the facing face is a pure torque `fm a` and a face pair a pure force `2 fm`.
pub fn default_layout(radius: f64, force: f64) -> Result<Vec<ThrusterMount>, PlanarError> {
    check(
        radius.is_finite() && radius > 0.0,
        || "footprint_radius".into(),
        radius,
        "finite and > 0 m",
    )?;
    let a = radius / std::f64::consts::SQRT_2;
    let b = 0.5 * a;
    let spots: [([f64; 2], [f64; 2]); 8] = [
        ([a, b], [-1.0, 0.0]),
        ([a, -b], [-1.0, 0.0]),
        ([-a, b], [1.0, 0.0]),
        ([-a, -b], [1.0, 0.0]),
        ([b, a], [0.0, -1.0]),
        ([-b, a], [0.0, -1.0]),
        ([b, -a], [0.0, 1.0]),
        ([-b, -a], [0.0, 1.0]),
    ];
    spots
        .iter()
        .map(|&(p, d)| ThrusterMount::new(p, d, force))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_layout_gives_pure_forces_and_torques() {
        let t = default_layout(0.5 * std::f64::consts::SQRT_2, 10.0).unwrap();
        assert_eq!(t.len(), 8);
        let w: Vec<[f64; 3]> = t.iter().map(|m| m.wrench()).collect();
        // a = 0.5, b = 0.25: the two of face +x give torques +-2.5 N m, sum a pure -20 N.
        assert_eq!(w[0], [-10.0, 0.0, 2.5]);
        assert_eq!(w[1], [-10.0, 0.0, -2.5]);
        let pure_torque: Vec<f64> = (0..3).map(|j| w[0][j] + w[3][j]).collect();
        assert_eq!(pure_torque, [0.0, 0.0, 5.0]);
        let total: Vec<f64> = (0..3).map(|j| w.iter().map(|v| v[j]).sum()).collect();
        assert_eq!(total, [0.0, 0.0, 0.0]);
        assert!(default_layout(0.0, 10.0).is_err());
    }

    #[test]
    fn mount_normalises_the_direction() {
        let m = ThrusterMount::new([0.0, 1.0], [3.0, 4.0], 5.0).unwrap();
        assert_eq!(m.direction, [0.6, 0.8]);
        assert_eq!(m.wrench(), [3.0, 4.0, -3.0]);
        assert!(ThrusterMount::new([0.0, 1.0], [0.0, 0.0], 5.0).is_err());
    }
}
