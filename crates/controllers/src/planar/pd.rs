//! The on-off PD baseline carried to the plane (docs/planar.md, "On-off PD baseline"): the
//! body and robots locked into one rigid assembly, a PD law on the body's pose error giving
//! the assembly's wrench command, and that command allocated over the robots' thrusters.
//!
//! Per inertial axis `a` (`x`, `y`, `theta`), with the one-dimensional sign (`e = xd - x`,
//! paper eq. 3, 4): `Wa = kp_a (xd_a - x_a) + kd_a (xd_a' - x_a')`. The force `(Wx, Wy)`
//! (inertial, N) is rotated into the body frame, `R(-theta0) (Wx, Wy)`; the torque `Wtheta`
//! (N m) is about the assembly's combined centre of mass. The allocation compares this wrench
//! with the thrusters' wrenches on the assembly (body frame, about the combined centre).
//!
//! Where the robots together keep more enabled thrusters than the exhaustive allocation takes
//! ([`super::MAX_ALLOCATED`]), [`WrenchShare`] splits the command into one wrench per robot
//! (the minimum-norm split over the robots' force and weighted moment, as the backstepping
//! law distributes the body wrench) and each robot allocates its own share.

use oosim_plants::planar::{rotate, RigidAssembly, OMEGA, THETA, VX, VY, X, Y};
use oosim_plants::Desired;
use serde::{Deserialize, Serialize};

use super::backstepping::{grasp_gram, grasp_transpose, solve3, MOMENT_LENGTH};
use crate::error::{check, ControllerError};

/// Gains of the planar on-off PD, per inertial axis `(x, y, theta)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanarPd {
    /// `kp` (N/m, N/m, N m/rad), each finite and >= 0.
    pub kp: [f64; 3],
    /// `kd` (N s/m, N s/m, N m s/rad), each finite and >= 0.
    pub kd: [f64; 3],
}

impl PlanarPd {
    /// Checks the gains.
    pub fn validate(&self) -> Result<(), ControllerError> {
        for &k in &self.kp {
            check(k.is_finite() && k >= 0.0, "kp", k, "finite and >= 0")?;
        }
        for &k in &self.kd {
            check(k.is_finite() && k >= 0.0, "kd", k, "finite and >= 0")?;
        }
        Ok(())
    }

    /// The gains that backstepping with gain `k` (1/s) gives on `M c'' = W`, axis by axis
    /// (`kp = M k^2`, `kd = M k`, with `M = (mass, mass, inertia)`, kg and kg m^2), so that a
    /// proportional actuator gives `e'' = -k e' - k^2 e` on every axis (docs/model.md).
    pub fn from_backstepping_gain(mass: f64, inertia: f64, k: f64) -> Self {
        let m = [mass, mass, inertia];
        Self {
            kp: m.map(|m| m * k * k),
            kd: m.map(|m| m * k),
        }
    }

    /// The assembly's wrench command in the body frame `(Fx, Fy, T)` (N, N, N m) at the plant
    /// state `x` (planar layout; the body's block is read) for the body's desired motion.
    pub fn command(&self, x: &[f64], desired: &[Desired; 3]) -> [f64; 3] {
        let pose = [x[X], x[Y], x[THETA]];
        let rate = [x[VX], x[VY], x[OMEGA]];
        let w: [f64; 3] = std::array::from_fn(|a| {
            let d = &desired[a];
            self.kp[a] * (d.position - pose[a]) + self.kd[a] * (d.velocity - rate[a])
        });
        let f = rotate(-x[THETA], [w[0], w[1]]);
        [f[0], f[1], w[2]]
    }
}

/// The minimum-norm split of an assembly wrench into one wrench per robot.
///
/// Robot `j`'s wrench `(fj, mj)` (body frame, N, and N m about its centre of mass) adds
/// `Gj (fj, mj / w) = (fj, sj x fj + mj)` to the assembly's wrench about the combined centre
/// of mass (`sj` its offset, `w` = [`MOMENT_LENGTH`]). The split minimises
/// `sum_j |fj|^2 + (mj / w)^2` subject to `sum_j Gj (fj, mj / w) = W`, i.e.
/// `(fj, mj / w) = Gj^T (sum_i Gi Gi^T)^-1 W`: a torque goes mostly into forces at the robots'
/// lever arms. Every `Gj` is invertible (`det = w`), so the sum is always invertible.
#[derive(Debug, Clone, PartialEq)]
pub struct WrenchShare {
    offsets: Vec<[f64; 2]>,
    attitudes: Vec<f64>,
    /// `(sum_i Gi Gi^T)^-1`, by columns.
    inverse: [[f64; 3]; 3],
}

impl WrenchShare {
    /// The split for the robots of `assembly`.
    pub fn new(assembly: &RigidAssembly) -> Self {
        let mut gram = [[0.0; 3]; 3];
        for s in &assembly.offsets {
            let g = grasp_gram(*s, MOMENT_LENGTH);
            for a in 0..3 {
                for b in 0..3 {
                    gram[a][b] += g[a][b];
                }
            }
        }
        let unit = |i: usize| std::array::from_fn(|k| f64::from(u8::from(k == i)));
        let inverse =
            [0, 1, 2].map(|i| solve3(gram, unit(i)).expect("sum of Gj Gj^T is positive definite"));
        Self {
            offsets: assembly.offsets.clone(),
            attitudes: assembly.attitudes.clone(),
            inverse,
        }
    }

    /// Robot `j`'s share of the assembly wrench `w` (body frame, N, N, N m), in the robot's
    /// own frame `(Fx, Fy, T)` (N, N, N m about its centre of mass): the input of its
    /// allocation.
    pub fn share(&self, j: usize, w: [f64; 3]) -> [f64; 3] {
        let l: [f64; 3] = std::array::from_fn(|r| (0..3).map(|c| self.inverse[c][r] * w[c]).sum());
        let g = grasp_transpose(self.offsets[j], MOMENT_LENGTH, l);
        let f = rotate(-self.attitudes[j], [g[0], g[1]]);
        [f[0], f[1], g[2]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use oosim_plants::planar::{cross, PlanarBody, PlanarPlant, PlanarRobot, Shape};

    fn assembly() -> RigidAssembly {
        let spots = [
            ([-1.0, 0.2], [-1.3, 0.1], 0.3),
            ([1.0, -0.1], [1.2, 0.3], -0.5),
            ([0.3, 0.6], [0.1, 1.4], 1.1),
        ];
        let robots = spots
            .iter()
            .map(|&(grasp, base_offset, attitude)| PlanarRobot {
                mass: 90.0,
                inertia: 10.0,
                footprint_radius: 0.4,
                grasp,
                base_offset,
                attitude,
                reach: 3.0,
                force_limit: 1e4,
                torque_limit: None,
                wheel: None,
            })
            .collect();
        let plant = PlanarPlant::new(
            PlanarBody {
                mass: 400.0,
                inertia: 120.0,
                shape: Shape::Rectangle {
                    width: 2.0,
                    height: 1.2,
                },
            },
            robots,
        )
        .unwrap();
        RigidAssembly::new(&plant)
    }

    /// The shares, taken back to the assembly, sum to the command; and they are orthogonal
    /// (in the weighted norm) to the wrenches that leave the assembly unloaded, which is what
    /// makes them the minimum-norm split.
    #[test]
    fn shares_rebuild_the_command_with_the_least_norm() {
        let a = assembly();
        let share = WrenchShare::new(&a);
        let w = [35.0, -12.0, 18.0];
        let shares: Vec<[f64; 3]> = (0..3).map(|j| share.share(j, w)).collect();
        let mut total = [0.0; 3];
        for (j, s) in shares.iter().enumerate() {
            let b = a.body_wrench(j, *s);
            for k in 0..3 {
                total[k] += b[k];
            }
        }
        for k in 0..3 {
            assert!((total[k] - w[k]).abs() < 1e-12, "{total:?} vs {w:?}");
        }
        // Body-frame shares (force, moment / w) of every robot.
        let body: Vec<[f64; 3]> = shares
            .iter()
            .enumerate()
            .map(|(j, s)| {
                let f = rotate(a.attitudes[j], [s[0], s[1]]);
                [f[0], f[1], s[2] / MOMENT_LENGTH]
            })
            .collect();
        let w2 = MOMENT_LENGTH;
        for (i, j) in [(0, 1), (1, 2), (0, 2)] {
            for d in [[1.0, 0.0], [0.0, 1.0]] {
                // Robot i pushes d, robot j pulls it back and cancels the couple.
                let m = -cross(
                    [
                        a.offsets[i][0] - a.offsets[j][0],
                        a.offsets[i][1] - a.offsets[j][1],
                    ],
                    d,
                );
                let inner =
                    body[i][0] * d[0] + body[i][1] * d[1] - body[j][0] * d[0] - body[j][1] * d[1]
                        + body[j][2] * m / w2;
                assert!(inner.abs() < 1e-10, "pair ({i}, {j}) along {d:?}: {inner}");
            }
            let pure = body[i][2] - body[j][2];
            assert!(pure.abs() < 1e-10, "moment pair ({i}, {j}): {pure}");
        }
    }

    /// The command is the inertial PD rotated into the body frame, with the 1-D sign.
    #[test]
    fn command_is_the_inertial_pd_in_the_body_frame() {
        let pd = PlanarPd::from_backstepping_gain(580.0, 300.0, 1.5);
        assert_eq!(pd.kp, [1305.0, 1305.0, 675.0]);
        assert_eq!(pd.kd, [870.0, 870.0, 450.0]);
        let mut x = vec![0.0; 6];
        x[..6].copy_from_slice(&[0.2, -0.1, 0.6, 0.05, 0.02, -0.01]);
        let desired = [0.3, 0.1, 0.4].map(|p| Desired {
            position: p,
            velocity: 0.01,
            acceleration: 0.5,
        });
        let c = pd.command(&x, &desired);
        let f = rotate(x[THETA], [c[0], c[1]]);
        let want = [
            1305.0 * 0.1 + 870.0 * (0.01 - 0.05),
            1305.0 * 0.2 + 870.0 * (0.01 - 0.02),
            675.0 * -0.2 + 450.0 * (0.01 + 0.01),
        ];
        for (got, want) in [f[0], f[1], c[2]].iter().zip(want) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
    }
}
