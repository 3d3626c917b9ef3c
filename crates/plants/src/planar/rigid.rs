//! The rigid assembly: the body and every robot locked in the nominal configuration and moved
//! as one rigid body (docs/planar.md, "On-off PD baseline"). It is the plane's counterpart of
//! the one-dimensional `RigidBody` of the paper's eq. 2, the plant of the on-off PD baseline.
//!
//! With `M = m0 + sum_j mj`, the combined centre of mass `cb = sum_j mj (gj + bj) / M` (body
//! frame, m, measured from the body's centre of mass) and the combined inertia about it
//! `Ic = I0 + m0 |cb|^2 + sum_j (Ij + mj |gj + bj - cb|^2)` (kg m^2), the thrusters' total
//! force `F` (inertial, N) and their total moment about the combined centre of mass `Tc`
//! (N m) give
//!
//! ```text
//! M c''        = F
//! Ic theta''   = Tc
//! ```
//!
//! and every point `q` of the assembly at body-frame offset `s` from the combined centre of
//! mass (the body's centre: `s = -cb`; robot `j`'s: `s = gj + bj - cb`) accelerates as
//! `q'' = c'' + theta'' x R(theta0) s - omega^2 R(theta0) s`.

use super::dynamics::RobotInput;
use super::geometry::PlanarPlant;
use super::{add, block, cross, rotate, spin, sub, OMEGA, THETA, VX, VY, X, Y};

/// The body and robots of a [`PlanarPlant`] locked rigidly in the nominal configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidAssembly {
    /// Combined mass `M` (kg).
    pub mass: f64,
    /// Combined inertia `Ic` about the combined centre of mass (kg m^2).
    pub inertia: f64,
    /// The combined centre of mass `cb` from the body's centre of mass, body frame (m).
    pub centre: [f64; 2],
    /// Per robot: its centre of mass from the combined one, body frame, `gj + bj - cb` (m).
    pub offsets: Vec<[f64; 2]>,
    /// Per robot: its attitude relative to the body `phi_j` (rad).
    pub attitudes: Vec<f64>,
}

impl RigidAssembly {
    /// The assembly of `plant` (assumed valid) in its nominal configuration.
    pub fn new(plant: &PlanarPlant) -> Self {
        let mass = plant.total_mass();
        let mut moment = [0.0; 2];
        for r in &plant.robots {
            let p = add(r.grasp, r.base_offset);
            moment = add(moment, [r.mass * p[0], r.mass * p[1]]);
        }
        let centre = [moment[0] / mass, moment[1] / mass];
        let sq = |v: [f64; 2]| v[0] * v[0] + v[1] * v[1];
        let offsets: Vec<[f64; 2]> = plant
            .robots
            .iter()
            .map(|r| sub(add(r.grasp, r.base_offset), centre))
            .collect();
        let inertia = plant.body.inertia
            + plant.body.mass * sq(centre)
            + plant
                .robots
                .iter()
                .zip(&offsets)
                .map(|(r, s)| r.inertia + r.mass * sq(*s))
                .sum::<f64>();
        Self {
            mass,
            inertia,
            centre,
            offsets,
            attitudes: plant.robots.iter().map(|r| r.attitude).collect(),
        }
    }

    /// A wrench `(Fx, Fy, T)` on robot `j` given in the robot frame about its centre of mass
    /// (N, N, N m) as a wrench on the assembly in the body frame about the combined centre of
    /// mass: `(R(phi_j) F, T + sj x R(phi_j) F)`.
    pub fn body_wrench(&self, j: usize, w: [f64; 3]) -> [f64; 3] {
        let f = rotate(self.attitudes[j], [w[0], w[1]]);
        [f[0], f[1], w[2] + cross(self.offsets[j], f)]
    }

    /// The flow of the locked assembly in the planar plant's state layout: writes
    /// `dx[0..6 (N + 1)]` from `x` and the robots' thrust and torque (`inputs`; their grasp
    /// fields are ignored: the arms are locked). The linear and angular accelerations are
    /// those of the whole assembly under the thrusters' total force and moment; every block
    /// gets the rigid acceleration of its own centre of mass (the body's attitude and rate
    /// define the rotation), its rates its own velocity.
    pub fn flow(&self, x: &[f64], inputs: &[RobotInput], dx: &mut [f64]) {
        let theta0 = x[THETA];
        let mut force = [0.0; 2];
        let mut torque = 0.0;
        for (j, u) in inputs.iter().enumerate().take(self.offsets.len()) {
            let w = self.body_wrench(j, [u.thrust[0], u.thrust[1], u.torque]);
            force = add(force, rotate(theta0, [w[0], w[1]]));
            torque += w[2];
        }
        let accel = [force[0] / self.mass, force[1] / self.mass];
        let alpha = torque / self.inertia;
        let w2 = x[OMEGA] * x[OMEGA];
        let body_offset = [-self.centre[0], -self.centre[1]];
        for (b, s) in std::iter::once(body_offset)
            .chain(self.offsets.iter().copied())
            .enumerate()
        {
            let k = block(b);
            let r = rotate(theta0, s);
            let tangential = spin(alpha, r);
            dx[k + X] = x[k + VX];
            dx[k + Y] = x[k + VY];
            dx[k + THETA] = x[k + OMEGA];
            dx[k + VX] = accel[0] + tangential[0] - w2 * r[0];
            dx[k + VY] = accel[1] + tangential[1] - w2 * r[1];
            dx[k + OMEGA] = alpha;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{PlanarBody, PlanarRobot, Shape};
    use super::*;

    fn plant() -> PlanarPlant {
        let spots = [
            ([-1.0, 0.2], [-1.3, 0.1], 0.3),
            ([1.0, -0.1], [1.2, 0.3], -0.5),
            ([0.3, 0.6], [0.1, 1.4], 1.1),
        ];
        let robots = spots
            .iter()
            .enumerate()
            .map(|(i, &(grasp, base_offset, attitude))| PlanarRobot {
                mass: 80.0 + 10.0 * i as f64,
                inertia: 9.0 + i as f64,
                footprint_radius: 0.4,
                grasp,
                base_offset,
                attitude,
                reach: 3.0,
                force_limit: 1e4,
                torque_limit: Some(1e3),
                wheel: None,
            })
            .collect();
        PlanarPlant::new(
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
        .unwrap()
    }

    /// A nominal (rigidly consistent) moving state: pose `(0.4, -0.2, 0.7)`, body velocity
    /// `(0.3, -0.1)` m/s, rate 0.25 rad/s.
    fn moving_state(p: &PlanarPlant) -> Vec<f64> {
        let mut x = p.nominal_state([0.4, -0.2, 0.7]);
        let (v0, omega) = ([0.3, -0.1], 0.25);
        for b in 0..=p.robot_count() {
            let k = block(b);
            let r = sub([x[k + X], x[k + Y]], [x[X], x[Y]]);
            let v = add(v0, spin(omega, r));
            x[k + VX] = v[0];
            x[k + VY] = v[1];
            x[k + OMEGA] = omega;
        }
        x
    }

    fn inputs() -> Vec<RobotInput> {
        [
            ([30.0, -12.0], 4.0),
            ([-7.0, 25.0], -2.5),
            ([11.0, 3.0], 1.5),
        ]
        .iter()
        .map(|&(thrust, torque)| RobotInput {
            thrust,
            torque,
            ..RobotInput::default()
        })
        .collect()
    }

    /// The locked assembly is the free plant driven by the arm forces that keep every robot
    /// on its nominal point: from the rigid accelerations solve each robot's equations for
    /// `fj` and `tauj`, apply them to the free plant, and the body must get the same
    /// acceleration (the body's row is the test: it sees only the arm forces).
    #[test]
    fn locked_flow_equals_the_free_plant_under_the_constraint_forces() {
        let p = plant();
        let a = RigidAssembly::new(&p);
        let x = moving_state(&p);
        let u = inputs();
        let mut rigid = vec![0.0; p.dim()];
        a.flow(&x, &u, &mut rigid);
        let mut held = u.clone();
        for (j, (r, h)) in p.robots.iter().zip(held.iter_mut()).enumerate() {
            let k = block(j + 1);
            let thrust = rotate(x[k + THETA], h.thrust);
            let f = [
                r.mass * rigid[k + VX] - thrust[0],
                r.mass * rigid[k + VY] - thrust[1],
            ];
            let lever = p.grasp_lever(&x, j);
            h.grasp_force = f;
            h.grasp_torque = r.inertia * rigid[k + OMEGA] - h.torque - cross(lever, f);
        }
        let mut free = vec![0.0; p.dim()];
        p.flow(&x, &held, &mut free);
        for i in 0..p.dim() {
            assert!(
                (free[i] - rigid[i]).abs() < 1e-12 * (1.0 + rigid[i].abs()),
                "component {i}: free {} vs locked {}",
                free[i],
                rigid[i]
            );
        }
        // Momentum balance of the whole: sum m a = total thrust.
        let mut total = [0.0; 2];
        for (j, h) in u.iter().enumerate() {
            total = add(total, rotate(x[block(j + 1) + THETA], h.thrust));
        }
        let mut ma = [p.body.mass * rigid[VX], p.body.mass * rigid[VY]];
        for (j, r) in p.robots.iter().enumerate() {
            let k = block(j + 1);
            ma = add(ma, [r.mass * rigid[k + VX], r.mass * rigid[k + VY]]);
        }
        assert!((ma[0] - total[0]).abs() < 1e-11 && (ma[1] - total[1]).abs() < 1e-11);
    }

    /// Mass, centre and inertia from their definitions, against the parallel-axis sum about
    /// the origin: `sum (I_b + m_b |q_b|^2) - M |cb|^2`.
    #[test]
    fn combined_inertia_is_the_parallel_axis_sum() {
        let p = plant();
        let a = RigidAssembly::new(&p);
        let mut about_origin = p.body.inertia;
        for r in &p.robots {
            let q = add(r.grasp, r.base_offset);
            about_origin += r.inertia + r.mass * (q[0] * q[0] + q[1] * q[1]);
        }
        let c = a.centre;
        let want = about_origin - a.mass * (c[0] * c[0] + c[1] * c[1]);
        assert!((a.inertia - want).abs() < 1e-12 * want);
        assert_eq!(a.mass, 400.0 + 80.0 + 90.0 + 100.0);
    }
}
