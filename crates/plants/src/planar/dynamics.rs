//! The planar equations of motion (docs/planar.md).
//!
//! Robot `i` (mass `mi`, inertia `Ii`, centre of mass `ri`, attitude `theta_i`) feels its
//! thrusters' force `R(theta_i) Fi` (robot-frame `Fi`, N) and torque `Ti` (N m), the reaction
//! `-tau_wi` of its wheel if it has one (`hi' = tau_wi`, [`super::wheel`]) and the
//! manipulator's force `fi` (inertial, N) and torque `taui` (N m). The
//! manipulator is a massless arm from the robot's centre of mass to the grasp point
//! `pi = r0 + R(theta0) gi`; it applies `-fi` at `pi` and `-taui` to the body, so its moment
//! about the robot's centre of mass is `taui + (pi - ri) x fi`:
//!
//! ```text
//! mi ri''      = R(theta_i) Fi + fi
//! Ii theta_i'' = Ti - tau_wi + taui + (pi - ri) x fi
//! hi'          = tau_wi
//! m0 r0''      = - sum_i fi
//! I0 theta_0'' = - sum_i ( R(theta0) gi x fi + taui )
//! ```
//!
//! The manipulator forces are internal: the total linear momentum changes only by the
//! thrusters' forces and the total angular momentum about the origin (wheels included) only
//! by their moments ([`PlanarPlant::angular_momentum`]): the wheels' torques are internal too.

use super::geometry::PlanarPlant;
use super::{add, block, cross, dot, rotate, spin, sub, OMEGA, THETA, VX, VY, X, Y};

/// What acts on one robot during a right-hand-side evaluation.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RobotInput {
    /// Sum of the thrusters' forces `Fi` in the robot frame (N).
    pub thrust: [f64; 2],
    /// Torque of the thrusters about the robot's centre of mass `Ti` (N m, counter-clockwise
    /// positive).
    pub torque: f64,
    /// The wheel torque `tau_w` (N m): the rate of the robot's wheel momentum; the robot gets
    /// `-tau_w`. Ignored for a robot without a wheel.
    pub wheel_torque: f64,
    /// Manipulator force on the robot `fi` (N, inertial frame); the body gets `-fi` at the
    /// grasp point.
    pub grasp_force: [f64; 2],
    /// Manipulator torque on the robot `taui` (N m); the body gets `-taui`. Zero for a point
    /// grasp.
    pub grasp_torque: f64,
}

impl PlanarPlant {
    /// The flow: writes `dx[0..dim()]` (m/s, rad/s, m/s^2, rad/s^2, and N m for the wheels'
    /// momenta) from `x[0..dim()]` and one [`RobotInput`] per robot. Components beyond
    /// [`PlanarPlant::dim`] are left alone. Panics if a slice is too short.
    pub fn flow(&self, x: &[f64], inputs: &[RobotInput], dx: &mut [f64]) {
        let body = &self.body;
        let theta0 = x[THETA];
        let mut force0 = [0.0; 2];
        let mut torque0 = 0.0;
        let mut wheel = self.rigid_dim();
        for (i, (robot, u)) in self.robots.iter().zip(inputs).enumerate() {
            let k = block(i + 1);
            let arm0 = rotate(theta0, robot.grasp);
            let grasp = add([x[X], x[Y]], arm0);
            let lever = sub(grasp, [x[k + X], x[k + Y]]);
            let thrust = rotate(x[k + THETA], u.thrust);
            let f = u.grasp_force;
            dx[k + X] = x[k + VX];
            dx[k + Y] = x[k + VY];
            dx[k + THETA] = x[k + OMEGA];
            dx[k + VX] = (thrust[0] + f[0]) / robot.mass;
            dx[k + VY] = (thrust[1] + f[1]) / robot.mass;
            let reaction = if robot.wheel.is_some() {
                dx[wheel] = u.wheel_torque;
                wheel += 1;
                u.wheel_torque
            } else {
                0.0
            };
            dx[k + OMEGA] =
                (u.torque - reaction + u.grasp_torque + cross(lever, f)) / robot.inertia;
            force0 = sub(force0, f);
            torque0 -= cross(arm0, f) + u.grasp_torque;
        }
        dx[X] = x[VX];
        dx[Y] = x[VY];
        dx[THETA] = x[OMEGA];
        dx[VX] = force0[0] / body.mass;
        dx[VY] = force0[1] / body.mass;
        dx[OMEGA] = torque0 / body.inertia;
    }

    fn bodies(&self) -> impl Iterator<Item = (usize, f64, f64)> + '_ {
        std::iter::once((0, self.body.mass, self.body.inertia)).chain(
            self.robots
                .iter()
                .enumerate()
                .map(|(i, r)| (block(i + 1), r.mass, r.inertia)),
        )
    }

    /// Total linear momentum `sum m v` (kg m/s, inertial).
    pub fn linear_momentum(&self, x: &[f64]) -> [f64; 2] {
        self.bodies().fold([0.0; 2], |p, (k, m, _)| {
            [p[0] + m * x[k + VX], p[1] + m * x[k + VY]]
        })
    }

    /// Total angular momentum about the inertial origin `sum (m r x v + I omega) + sum h`
    /// (kg m^2/s), the wheels' momenta `h` included.
    pub fn angular_momentum(&self, x: &[f64]) -> f64 {
        let bodies: f64 = self
            .bodies()
            .map(|(k, m, inertia)| {
                m * cross([x[k + X], x[k + Y]], [x[k + VX], x[k + VY]]) + inertia * x[k + OMEGA]
            })
            .sum();
        bodies + x[self.rigid_dim()..self.dim()].iter().sum::<f64>()
    }

    /// Total kinetic energy of the rigid bodies `sum (m |v|^2 + I omega^2) / 2` (J), the
    /// wheels' spin relative to their robots left out.
    pub fn kinetic_energy(&self, x: &[f64]) -> f64 {
        self.bodies()
            .map(|(k, m, inertia)| {
                let v = [x[k + VX], x[k + VY]];
                0.5 * (m * dot(v, v) + inertia * x[k + OMEGA] * x[k + OMEGA])
            })
            .sum()
    }

    /// The inertial velocity of robot `i`'s grasp point on the body (m/s):
    /// `v0 + omega0 x R(theta0) gi`.
    pub fn grasp_velocity(&self, x: &[f64], i: usize) -> [f64; 2] {
        let arm0 = rotate(x[THETA], self.robots[i].grasp);
        add([x[VX], x[VY]], spin(x[OMEGA], arm0))
    }

    /// The power (W) manipulator `i` puts into the robots and the body: the rate of work of
    /// its force and torque on robot `i` minus that of their reactions on the body,
    /// `fi . (vi - v_pi) + taui (omega_i - omega0) + ((pi - ri) x fi) omega_i`.
    pub fn manipulator_power(&self, x: &[f64], i: usize, force: [f64; 2], torque: f64) -> f64 {
        let k = block(i + 1);
        let lever = self.grasp_lever(x, i);
        let dv = sub([x[k + VX], x[k + VY]], self.grasp_velocity(x, i));
        dot(force, dv) + torque * (x[k + OMEGA] - x[OMEGA]) + cross(lever, force) * x[k + OMEGA]
    }
}

#[cfg(test)]
mod tests {
    use super::super::{PlanarBody, PlanarRobot, ReactionWheel, Shape};
    use super::*;

    fn plant() -> PlanarPlant {
        let robot = |grasp: [f64; 2], base_offset: [f64; 2]| PlanarRobot {
            mass: 90.0,
            inertia: 12.0,
            footprint_radius: 0.5,
            grasp,
            base_offset,
            attitude: 0.3,
            reach: 3.0,
            force_limit: 200.0,
            torque_limit: Some(50.0),
            wheel: None,
        };
        PlanarPlant::new(
            PlanarBody {
                mass: 400.0,
                inertia: 150.0,
                shape: Shape::Rectangle {
                    width: 2.0,
                    height: 1.0,
                },
            },
            vec![robot([-1.0, 0.2], [-1.4, 0.3]), {
                let mut r = robot([0.4, 0.5], [0.2, 1.4]);
                r.wheel = Some(ReactionWheel {
                    torque_limit: 5.0,
                    inertia: None,
                    momentum_limit: None,
                });
                r
            }],
        )
        .unwrap()
    }

    fn state(p: &PlanarPlant) -> Vec<f64> {
        (0..p.dim())
            .map(|j| ((j * 7919) % 13) as f64 / 7.0 - 0.8)
            .collect()
    }

    #[test]
    fn manipulator_forces_and_wheels_conserve_both_momenta() {
        // d/dt of the momenta from the flow: only thrusters' forces and moments change them
        // (robot 2's wheel torque is internal: the robot gets -tau_w, the wheel +tau_w).
        let p = plant();
        let x = state(&p);
        let inputs = [
            RobotInput {
                grasp_force: [30.0, -12.0],
                grasp_torque: 4.0,
                // No wheel on robot 1: ignored.
                wheel_torque: 7.0,
                ..Default::default()
            },
            RobotInput {
                grasp_force: [-7.0, 25.0],
                grasp_torque: -9.0,
                wheel_torque: -3.5,
                ..Default::default()
            },
        ];
        let mut dx = vec![0.0; p.dim()];
        p.flow(&x, &inputs, &mut dx);
        let mut dp = [0.0; 2];
        let mut dl = 0.0;
        for (k, m, inertia) in p.bodies() {
            dp = [dp[0] + m * dx[k + VX], dp[1] + m * dx[k + VY]];
            // d/dt (m r x v) = m r x a (v x v = 0)
            dl +=
                m * cross([x[k + X], x[k + Y]], [dx[k + VX], dx[k + VY]]) + inertia * dx[k + OMEGA];
        }
        let w = p.wheel_index(1).unwrap();
        assert_eq!((w, p.dim(), p.wheel_index(0)), (18, 19, None));
        assert_eq!(dx[w], -3.5);
        dl += dx[w];
        assert!(dp[0].abs() < 1e-12 && dp[1].abs() < 1e-12, "{dp:?}");
        assert!(dl.abs() < 1e-11, "{dl}");
        // The wheel's reaction alone: robot 2's rate changes by +3.5 / I.
        let mut alone = inputs;
        alone[1].grasp_force = [0.0; 2];
        alone[1].grasp_torque = 0.0;
        alone[0] = RobotInput::default();
        p.flow(&x, &alone, &mut dx);
        assert_eq!(dx[12 + OMEGA], 3.5 / 12.0);
    }

    #[test]
    fn manipulator_power_is_the_rate_of_kinetic_energy() {
        // With thrusters off, dK/dt = sum of the manipulators' powers.
        let p = plant();
        let x = state(&p);
        let f = [[30.0, -12.0], [-7.0, 25.0]];
        let tau = [4.0, -9.0];
        let inputs: Vec<RobotInput> = (0..2)
            .map(|i| RobotInput {
                grasp_force: f[i],
                grasp_torque: tau[i],
                ..Default::default()
            })
            .collect();
        let mut dx = vec![0.0; p.dim()];
        p.flow(&x, &inputs, &mut dx);
        let dk: f64 = p
            .bodies()
            .map(|(k, m, inertia)| {
                m * (x[k + VX] * dx[k + VX] + x[k + VY] * dx[k + VY])
                    + inertia * x[k + OMEGA] * dx[k + OMEGA]
            })
            .sum();
        let power: f64 = (0..2)
            .map(|i| p.manipulator_power(&x, i, f[i], tau[i]))
            .sum();
        assert!(
            (dk - power).abs() < 1e-11 * power.abs().max(1.0),
            "{dk} vs {power}"
        );
    }

    #[test]
    fn thrust_is_rotated_by_the_robot_attitude() {
        let p = plant();
        let mut x = p.nominal_state([0.0, 0.0, 0.0]);
        x[6 + THETA] = std::f64::consts::FRAC_PI_2;
        let inputs = [
            RobotInput {
                thrust: [90.0, 0.0],
                torque: 24.0,
                ..Default::default()
            },
            RobotInput::default(),
        ];
        let mut dx = vec![0.0; p.dim()];
        p.flow(&x, &inputs, &mut dx);
        assert!(dx[6 + VX].abs() < 1e-15 && (dx[6 + VY] - 1.0).abs() < 1e-15);
        assert_eq!(dx[6 + OMEGA], 2.0);
        assert_eq!(dx[VX..=OMEGA], [0.0, 0.0, 0.0]);
    }
}
