//! A conservative planar test system (test helper): every manipulator a linear spring of
//! stiffness `k` (N/m) between the robot's centre of mass and its nominal base point
//! `qi = r0 + R(theta0)(gi + bi)` on the body (force `fi = -k (ri - qi)` on the robot at its
//! centre of mass, hence the arm torque `taui = -(pi - ri) x fi` that cancels its lever
//! moment, the reaction at `qi`; potential `k |ri - qi|^2 / 2`), and on every robot with a
//! reaction wheel a wheel torque that is a smooth function of the state,
//! `tau_w = 0.8 sin(theta_j - theta0 - phi_j) + 0.3 omega_j - 0.05 h`. Nothing external acts:
//! the total angular momentum (wheels included) is an invariant, and without wheels so is the
//! energy.
#![allow(dead_code)]

use oosim_hybrid::{HybridModel, Jump, JumpAction, SolverConfig, Tolerance};
use oosim_plants::planar::{
    add, block, cross, rotate, sub, PlanarBody, PlanarPlant, PlanarRobot, ReactionWheel,
    RobotInput, Shape, OMEGA, THETA, X, Y,
};

/// The test plate: 400 kg, 130 kg m^2, a 2 m x 1.2 m rectangle.
pub fn plate() -> PlanarBody {
    PlanarBody {
        mass: 400.0,
        inertia: 130.0,
        shape: Shape::Rectangle {
            width: 2.0,
            height: 1.2,
        },
    }
}

/// The test disc: 400 kg, 130 kg m^2, radius 1 m.
pub fn disc() -> PlanarBody {
    PlanarBody {
        mass: 400.0,
        inertia: 130.0,
        shape: Shape::Circle { radius: 1.0 },
    }
}

/// A test robot: 90 kg, 11 kg m^2, footprint radius 0.5 m, reach 3 m, force limit 500 N,
/// a firm grasp (torque limit 100 N m); grasp and base offset (m, body frame), attitude
/// (rad) relative to the body, and its wheel as given.
pub fn robot(
    grasp: [f64; 2],
    base_offset: [f64; 2],
    attitude: f64,
    wheel: Option<ReactionWheel>,
) -> PlanarRobot {
    PlanarRobot {
        mass: 90.0,
        inertia: 11.0,
        footprint_radius: 0.5,
        grasp,
        base_offset,
        attitude,
        reach: 3.0,
        force_limit: 500.0,
        torque_limit: Some(100.0),
        wheel,
    }
}

/// DP5 at rtol 1e-13, atol 1e-16: the conservation checks' setting.
pub fn tight() -> SolverConfig {
    SolverConfig {
        rtol: Tolerance::Scalar(1e-13),
        atol: Tolerance::Scalar(1e-16),
        ..SolverConfig::default()
    }
}

/// The plant held by spring arms (and driven by its wheels' internal torques).
pub struct SpringArms {
    pub plant: PlanarPlant,
    /// Spring stiffness `k` (N/m).
    pub k: f64,
}

impl SpringArms {
    /// Every robot's input at the state `x`.
    pub fn inputs(&self, x: &[f64]) -> Vec<RobotInput> {
        (0..self.plant.robot_count())
            .map(|i| {
                let r = &self.plant.robots[i];
                let q = add([x[X], x[Y]], rotate(x[THETA], add(r.grasp, r.base_offset)));
                let b = block(i + 1);
                let stretch = sub([x[b + X], x[b + Y]], q);
                let f = [-self.k * stretch[0], -self.k * stretch[1]];
                let wheel_torque = self.plant.wheel_index(i).map_or(0.0, |w| {
                    0.8 * (x[b + THETA] - x[THETA] - r.attitude).sin() + 0.3 * x[b + OMEGA]
                        - 0.05 * x[w]
                });
                RobotInput {
                    grasp_force: f,
                    grasp_torque: -cross(self.plant.grasp_lever(x, i), f),
                    wheel_torque,
                    ..Default::default()
                }
            })
            .collect()
    }

    /// Kinetic energy of the bodies plus the springs' potential (J).
    pub fn energy(&self, x: &[f64]) -> f64 {
        let potential: f64 = self
            .inputs(x)
            .iter()
            .map(|u| 0.5 * (u.grasp_force[0].powi(2) + u.grasp_force[1].powi(2)) / self.k)
            .sum();
        self.plant.kinetic_energy(x) + potential
    }
}

impl HybridModel for SpringArms {
    type Mode = ();
    fn dim(&self) -> usize {
        self.plant.dim()
    }
    fn flow(&self, _t: f64, x: &[f64], _m: &(), dx: &mut [f64]) {
        self.plant.flow(x, &self.inputs(x), dx);
    }
    fn jump(&mut self, _c: Jump, _t: f64, _x: &mut [f64], _m: &mut ()) -> JumpAction {
        JumpAction::Continue
    }
}
