//! The backstepping structure carried to the plane (docs/planar.md, "Control").
//!
//! Body: pose error `e0 = (x0 - xd, y0 - yd, theta0 - thetad)`, `S0 = e0' + K0 e0`, desired
//! body wrench (inertial force, torque about the centre of mass)
//! `W0 = M0 (ad - K0 S0)`, `M0 = diag(m0, m0, I0)`.
//!
//! Grasps: the manipulators' wrenches on the robots `u = (f1, tau1, ..., fN, tauN)` act on the
//! body as `-G u`, with robot `i`'s block `Gi = [[1, 0, 0], [0, 1, 0], [-ay, ax, 1]]`
//! (`a = R(theta0) gi`; a point grasp has no torque column). The distribution is
//! `u = -G+ W0 + u_int`, `G+ = G^T (G G^T)^-1`.
//!
//! Robots: robot `j`'s error is its nominal pose minus its pose,
//! `ej = (r0 + R(theta0)(gj + bj) - rj, theta0 + phij - thetaj)`, `Sj = ej' + Kj ej`, and its
//! correction wrench `Tj = Mj Kj Sj`. The internal (squeeze) term applies each `Tj` to robot
//! `j` through its manipulator and balances it on the others by the smallest wrenches that
//! leave the body unloaded: `-G_{-j}+ Gj Tj` (skipped, leaving the correction to robot `j`'s
//! thrusters, where `G_{-j} G_{-j}^T` is singular, for instance with one robot).
//!
//! Thrusters: robot `j` should accelerate as if rigidly attached to the body's commanded
//! motion, plus its correction: `Mj aj = Mj aj_des + Tj`, with
//! `aj_des = (A + alpha x rhoj - omega0^2 rhoj, alpha)`, `rhoj = R(theta0)(gj + bj)` (the
//! nominal offset of its centre of mass from the body's),
//! `(A, alpha) = ff ad - K0 S0` (`ff = 0` for [`ThrustLaw::Paper`], `1` for
//! [`ThrustLaw::Consistent`]). Its thrusters are asked for the rest:
//! `cj = Mj aj_des + Tj - Uj`, `Uj = (fj, tauj + (pj - rj) x fj)` the manipulator's wrench on
//! the robot, rotated into the robot frame for the allocation.
//!
//! Along one line (grasps on the body's `x` axis, the motion along `x`, no rotation) these are
//! the one-dimensional law of `crate::backstepping` term by term (docs/model.md).

use oosim_plants::planar::{
    add, block, cross, rotate, spin, sub, PlanarPlant, OMEGA, THETA, VX, VY, X, Y,
};
use oosim_plants::Desired;
use serde::{Deserialize, Serialize};

use crate::backstepping::ThrustLaw;
use crate::error::{check, ControllerError};

/// Gains and thrust law of the planar backstepping controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanarBackstepping {
    /// Body gain `K0` (1/s), > 0, on every axis.
    pub body_gain: f64,
    /// Robot gains `Kj` (1/s), > 0, one per robot.
    pub robot_gains: Vec<f64>,
    /// The robots' feed-forward (default `paper`).
    #[serde(default)]
    pub law: ThrustLaw,
}

/// What the controller asks of one robot at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RobotCommand {
    /// Manipulator force on the robot `fj` (N, inertial), before any limit.
    pub grasp_force: [f64; 2],
    /// Manipulator torque on the robot `tauj` (N m), zero for a point grasp.
    pub grasp_torque: f64,
    /// Thrust wrench command `(Fx, Fy, T)` in the robot frame (N, N, N m): the allocation's input.
    pub thrust: [f64; 3],
}

/// The length `w` (m) that weighs a firm grasp's moment against its force in the
/// distribution: the minimum-norm split is over `(f, m / w)`, so at `w = 0.1 m` a body torque
/// goes almost entirely into forces at the robots' lever arms (which the robots' thrusters
/// deliver as forces) rather than into moments the robots' thrusters would have to cancel.
pub const MOMENT_LENGTH: f64 = 0.1;

/// The moment length `w` (m) of a firm grasp whose robot has a reaction wheel: the wheel
/// gives the moment without propellant, so the split puts a body torque mostly into the
/// wheeled robots' moments (a moment weighs like a force at 10 m) rather than into forces at
/// their lever arms, which their thrusters would have to deliver.
pub const WHEEL_MOMENT_LENGTH: f64 = 10.0;

/// `Gi Gi^T` of one grasp with arm `a` (m) and moment length `w` (m; 0 for a point grasp,
/// which has no moment column).
pub(super) fn grasp_gram(a: [f64; 2], w: f64) -> [[f64; 3]; 3] {
    let w2 = w * w;
    let t = a[0] * a[0] + a[1] * a[1] + w2;
    [[1.0, 0.0, -a[1]], [0.0, 1.0, a[0]], [-a[1], a[0], t]]
}

/// `Gi^T lambda` (with the moment column's weight `w^2`, m^2; `w = 0` for a point grasp):
/// the wrench `(fx, fy, m)` of one grasp (`m = 0` for a point grasp).
pub(super) fn grasp_transpose(a: [f64; 2], w: f64, l: [f64; 3]) -> [f64; 3] {
    let w2 = w * w;
    [l[0] - a[1] * l[2], l[1] + a[0] * l[2], w2 * l[2]]
}

/// `Gi w` for a grasp wrench `w = (fx, fy, m)`: the wrench about the body's centre (less sign).
fn grasp_apply(a: [f64; 2], firm: bool, w: [f64; 3]) -> [f64; 3] {
    let m = if firm { w[2] } else { 0.0 };
    [w[0], w[1], cross(a, [w[0], w[1]]) + m]
}

/// Solves the symmetric 3x3 system `m z = b` by Cramer's rule, `None` if `|det|` is below
/// `1e-12` of the product of the diagonal (numerically singular).
pub(super) fn solve3(m: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&m);
    let scale = (m[0][0] * m[1][1] * m[2][2]).abs();
    if d.is_nan() || d.abs() <= 1e-12 * scale {
        return None;
    }
    let mut z = [0.0; 3];
    for (col, zc) in z.iter_mut().enumerate() {
        let mut mc = m;
        for r in 0..3 {
            mc[r][col] = b[r];
        }
        *zc = det(&mc) / d;
    }
    Some(z)
}

fn add3(a: &mut [f64; 3], b: [f64; 3]) {
    for j in 0..3 {
        a[j] += b[j];
    }
}

impl PlanarBackstepping {
    /// Checks the gains against the plant's robot count.
    pub fn validate(&self, robots: usize) -> Result<(), ControllerError> {
        check(
            self.body_gain.is_finite() && self.body_gain > 0.0,
            "K0",
            self.body_gain,
            "finite and > 0 1/s",
        )?;
        check(
            self.robot_gains.len() == robots,
            "robot gains",
            self.robot_gains.len() as f64,
            "one per robot",
        )?;
        for &k in &self.robot_gains {
            check(k.is_finite() && k > 0.0, "Kj", k, "finite and > 0 1/s")?;
        }
        Ok(())
    }

    /// Whether the grasp matrix of `plant` has full rank (a wrench can be distributed):
    /// true with one firm grasp, or two point grasps at distinct points.
    pub fn distributable(plant: &PlanarPlant) -> bool {
        let x = plant.nominal_state([0.0; 3]);
        let lengths: Vec<f64> = plant
            .robots
            .iter()
            .map(|r| Self::moment_length(r, true))
            .collect();
        solve3(Self::gram(plant, &x, &lengths, None), [1.0, 1.0, 1.0]).is_some()
    }

    fn gram(
        plant: &PlanarPlant,
        x: &[f64],
        lengths: &[f64],
        without: Option<usize>,
    ) -> [[f64; 3]; 3] {
        let mut m = [[0.0; 3]; 3];
        for (i, &w) in lengths.iter().enumerate().take(plant.robot_count()) {
            if Some(i) == without {
                continue;
            }
            let g = grasp_gram(Self::arm(plant, x, i), w);
            for a in 0..3 {
                for b in 0..3 {
                    m[a][b] += g[a][b];
                }
            }
        }
        m
    }

    /// The moment length `w` (m) of a robot's grasp in the distribution: 0 for a point grasp
    /// (no moment column), [`WHEEL_MOMENT_LENGTH`] for a firm grasp by a robot whose reaction
    /// wheel can take torque (`wheel_free`: it is not full), [`MOMENT_LENGTH`] for other firm
    /// grasps (a full wheel's robot is split like one without a wheel).
    fn moment_length(r: &oosim_plants::planar::PlanarRobot, wheel_free: bool) -> f64 {
        match (r.torque_limit, r.wheel.is_some() && wheel_free) {
            (None, _) => 0.0,
            (Some(_), true) => WHEEL_MOMENT_LENGTH,
            (Some(_), false) => MOMENT_LENGTH,
        }
    }

    /// The arm of robot `i`'s grasp in the distribution (m): for a firm grasp the robot's
    /// centre of mass from the body's, `rj - r0` (its wrench is a force at the robot's centre
    /// of mass and a moment `m`); for a point grasp the grasp point, `R(theta0) gj`.
    fn arm(plant: &PlanarPlant, x: &[f64], i: usize) -> [f64; 2] {
        if plant.robots[i].torque_limit.is_some() {
            let k = block(i + 1);
            sub([x[k + X], x[k + Y]], [x[X], x[Y]])
        } else {
            rotate(x[THETA], plant.robots[i].grasp)
        }
    }

    /// The controller's outputs for every robot into `out` (length `N`), from the plant
    /// (true masses), the state `x` (plant layout) and the body's desired `x`, `y`, `theta`
    /// motion (m, rad and their rates), every wheel free.
    pub fn output(
        &self,
        plant: &PlanarPlant,
        x: &[f64],
        desired: &[Desired; 3],
        out: &mut [RobotCommand],
    ) {
        self.output_with_wheels(plant, x, desired, |_| true, out);
    }

    /// [`PlanarBackstepping::output`] with `wheel_free(j)` telling whether robot `j`'s wheel
    /// (if any) can take torque; a full one's grasp is split with [`MOMENT_LENGTH`].
    pub fn output_with_wheels(
        &self,
        plant: &PlanarPlant,
        x: &[f64],
        desired: &[Desired; 3],
        wheel_free: impl Fn(usize) -> bool,
        out: &mut [RobotCommand],
    ) {
        let k0 = self.body_gain;
        let b = &plant.body;
        let theta0 = x[THETA];
        let pose = [x[X], x[Y], x[THETA]];
        let rate = [x[VX], x[VY], x[OMEGA]];
        let inertia0 = [b.mass, b.mass, b.inertia];
        let mut s0 = [0.0; 3];
        let mut w0 = [0.0; 3];
        let mut a_cmd = [0.0; 3];
        let ff = match self.law {
            ThrustLaw::Paper => 0.0,
            ThrustLaw::Consistent => 1.0,
        };
        for j in 0..3 {
            let d = &desired[j];
            s0[j] = (rate[j] - d.velocity) + k0 * (pose[j] - d.position);
            w0[j] = inertia0[j] * (d.acceleration - k0 * s0[j]);
            a_cmd[j] = ff * d.acceleration - k0 * s0[j];
        }
        let n = plant.robot_count();
        let arms: Vec<[f64; 2]> = (0..n).map(|i| Self::arm(plant, x, i)).collect();
        let firm: Vec<bool> = plant
            .robots
            .iter()
            .map(|r| r.torque_limit.is_some())
            .collect();
        let lengths: Vec<f64> = plant
            .robots
            .iter()
            .enumerate()
            .map(|(j, r)| Self::moment_length(r, wheel_free(j)))
            .collect();
        // u = -G+ W0.
        let lambda = solve3(
            Self::gram(plant, x, &lengths, None),
            [-w0[0], -w0[1], -w0[2]],
        )
        .unwrap_or([0.0; 3]);
        let mut u: Vec<[f64; 3]> = (0..n)
            .map(|i| grasp_transpose(arms[i], lengths[i], lambda))
            .collect();
        // Corrections Tj and the internal term.
        let mut corr = vec![[0.0; 3]; n];
        for (j, r) in plant.robots.iter().enumerate() {
            let k = block(j + 1);
            let offset = rotate(theta0, add(r.grasp, r.base_offset));
            let nominal = add([x[X], x[Y]], offset);
            let nominal_v = add([x[VX], x[VY]], spin(x[OMEGA], offset));
            let e = sub(nominal, [x[k + X], x[k + Y]]);
            let de = sub(nominal_v, [x[k + VX], x[k + VY]]);
            let eth = theta0 + r.attitude - x[k + THETA];
            let deth = x[OMEGA] - x[k + OMEGA];
            let kj = self.robot_gains[j];
            corr[j] = [
                r.mass * kj * (de[0] + kj * e[0]),
                r.mass * kj * (de[1] + kj * e[1]),
                r.inertia * kj * (deth + kj * eth),
            ];
        }
        if n > 1 {
            for j in 0..n {
                let own = if firm[j] {
                    corr[j]
                } else {
                    [corr[j][0], corr[j][1], 0.0]
                };
                let load = grasp_apply(arms[j], firm[j], own);
                if let Some(l) = solve3(
                    Self::gram(plant, x, &lengths, Some(j)),
                    [-load[0], -load[1], -load[2]],
                ) {
                    add3(&mut u[j], own);
                    for i in (0..n).filter(|&i| i != j) {
                        add3(&mut u[i], grasp_transpose(arms[i], lengths[i], l));
                    }
                }
            }
        }
        for (j, r) in plant.robots.iter().enumerate() {
            let k = block(j + 1);
            let rho = rotate(theta0, add(r.grasp, r.base_offset));
            let w2 = x[OMEGA] * x[OMEGA];
            let alpha_rho = spin(a_cmd[2], rho);
            let a_des = [
                a_cmd[0] + alpha_rho[0] - w2 * rho[0],
                a_cmd[1] + alpha_rho[1] - w2 * rho[1],
                a_cmd[2],
            ];
            let f = [u[j][0], u[j][1]];
            let lever = plant.grasp_lever(x, j);
            // The arm's moment on the robot about its centre of mass: `m` for a firm grasp
            // (the grasp torque is `tau = m - (pj - rj) x f`), `(pj - rj) x f` for a point one.
            let (moment, grasp_torque) = if firm[j] {
                (u[j][2], u[j][2] - cross(lever, f))
            } else {
                (cross(lever, f), 0.0)
            };
            let manip = [f[0], f[1], moment];
            let c = [
                r.mass * a_des[0] + corr[j][0] - manip[0],
                r.mass * a_des[1] + corr[j][1] - manip[1],
                r.inertia * a_des[2] + corr[j][2] - manip[2],
            ];
            let local = rotate(-x[k + THETA], [c[0], c[1]]);
            out[j] = RobotCommand {
                grasp_force: f,
                grasp_torque,
                thrust: [local[0], local[1], c[2]],
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use oosim_plants::planar::{PlanarBody, PlanarRobot, RobotInput, Shape};

    fn plant(n: usize) -> PlanarPlant {
        let spots = [
            ([-1.0, 0.2], [-1.3, 0.1]),
            ([1.0, -0.1], [1.2, 0.3]),
            ([0.3, 0.6], [0.1, 1.4]),
            ([-0.4, -0.6], [0.0, -1.5]),
        ];
        let robots = spots[..n]
            .iter()
            .enumerate()
            .map(|(i, &(grasp, base_offset))| PlanarRobot {
                mass: 80.0 + 10.0 * i as f64,
                inertia: 9.0 + i as f64,
                footprint_radius: 0.4,
                grasp,
                base_offset,
                attitude: 0.2 * i as f64,
                reach: 3.0,
                force_limit: 1e4,
                torque_limit: if i == 2 { None } else { Some(1e3) },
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

    fn disturbed(p: &PlanarPlant) -> Vec<f64> {
        let mut x = p.nominal_state([0.4, -0.3, 0.5]);
        for (j, v) in x.iter_mut().enumerate() {
            *v += 0.03 * ((j * 37 % 11) as f64 - 5.0);
        }
        x
    }

    fn desired() -> [Desired; 3] {
        [
            Desired {
                position: 0.1,
                velocity: 0.05,
                acceleration: 0.01,
            },
            Desired {
                position: -0.2,
                velocity: -0.02,
                acceleration: 0.02,
            },
            Desired {
                position: 0.3,
                velocity: 0.01,
                acceleration: -0.005,
            },
        ]
    }

    /// Applies the commands as exact (proportional) thrust and manipulator wrenches.
    fn accelerations(p: &PlanarPlant, law: ThrustLaw, x: &[f64]) -> (Vec<f64>, PlanarBackstepping) {
        let n = p.robot_count();
        let c = PlanarBackstepping {
            body_gain: 1.5,
            robot_gains: (0..n).map(|j| 0.8 + 0.1 * j as f64).collect(),
            law,
        };
        let mut out = vec![RobotCommand::default(); n];
        c.output(p, x, &desired(), &mut out);
        let inputs: Vec<RobotInput> = out
            .iter()
            .map(|o| RobotInput {
                thrust: [o.thrust[0], o.thrust[1]],
                torque: o.thrust[2],
                grasp_force: o.grasp_force,
                grasp_torque: o.grasp_torque,
                wheel_torque: 0.0,
            })
            .collect();
        let mut dx = vec![0.0; p.dim()];
        p.flow(x, &inputs, &mut dx);
        (dx, c)
    }

    #[test]
    fn body_obeys_its_error_dynamics_with_proportional_actuators() {
        // e0'' = -K0 S0 on every axis, for 1 to 4 robots and both laws.
        for n in 1..=4 {
            for law in [ThrustLaw::Paper, ThrustLaw::Consistent] {
                let p = plant(n);
                let x = disturbed(&p);
                let (dx, c) = accelerations(&p, law, &x);
                let (pose, rate) = ([x[X], x[Y], x[THETA]], [x[VX], x[VY], x[OMEGA]]);
                for (j, d) in desired().iter().enumerate() {
                    let s0 = rate[j] - d.velocity + c.body_gain * (pose[j] - d.position);
                    let want = d.acceleration - c.body_gain * s0;
                    assert!(
                        (dx[VX + j] - want).abs() < 1e-12,
                        "n={n} axis {j}: {} vs {want}",
                        dx[VX + j]
                    );
                }
            }
        }
    }

    #[test]
    fn consistent_law_gives_every_robot_its_error_dynamics() {
        // With the consistent law the robots' errors obey ej'' = -Kj Sj (translation and
        // attitude), computed by finite differences of the nominal pose along the flow.
        let p = plant(3);
        let x = disturbed(&p);
        let (dx, c) = accelerations(&p, ThrustLaw::Consistent, &x);
        let h = 1e-5;
        let err = |x: &[f64], j: usize| {
            let r = &p.robots[j];
            let k = block(j + 1);
            let nominal = add([x[X], x[Y]], rotate(x[THETA], add(r.grasp, r.base_offset)));
            let e = sub(nominal, [x[k + X], x[k + Y]]);
            [e[0], e[1], x[THETA] + r.attitude - x[k + THETA]]
        };
        // Second derivative along the exact flow: x(t +- h) by a second-order Taylor step.
        let step = |s: f64| -> Vec<f64> {
            (0..p.dim())
                .map(|i| {
                    x[i] + s * dx[i]
                        + if i % 6 < 3 {
                            0.5 * s * s * dx[i + 3]
                        } else {
                            0.0
                        }
                })
                .collect()
        };
        let (xp, xm) = (step(h), step(-h));
        for j in 0..3 {
            let (e, ep, em) = (err(&x, j), err(&xp, j), err(&xm, j));
            let kj = c.robot_gains[j];
            for a in 0..3 {
                let de = (ep[a] - em[a]) / (2.0 * h);
                let dde = (ep[a] - 2.0 * e[a] + em[a]) / (h * h);
                let want = -kj * (de + kj * e[a]);
                assert!(
                    (dde - want).abs() < 1e-4,
                    "robot {j} axis {a}: {dde} vs {want}"
                );
            }
        }
    }
}
