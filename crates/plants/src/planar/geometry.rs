//! The passive body, the robots and the plant's nominal configuration.

use serde::{Deserialize, Serialize};

use super::error::{check, PlanarError};
use super::wheel::ReactionWheel;
use super::{add, block, norm, rotate, sub, BODY_DIM, MAX_ROBOTS, OMEGA, THETA, VX, VY, X, Y};

/// Relative tolerance for "on the boundary" (of the body's size).
const BOUNDARY_TOLERANCE: f64 = 1e-9;

/// The passive body's outline in its own frame, centred on its centre of mass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Shape {
    /// A disc of radius `radius` (m).
    Circle {
        /// Radius (m), > 0.
        radius: f64,
    },
    /// An axis-aligned rectangle (in the body frame) `width` along body `x`, `height` along
    /// body `y` (m).
    Rectangle {
        /// Extent along the body's `x` axis (m), > 0.
        width: f64,
        /// Extent along the body's `y` axis (m), > 0.
        height: f64,
    },
}

impl Shape {
    /// A length that sets the scale of the shape (m): the radius or the half-diagonal.
    pub fn size(&self) -> f64 {
        match *self {
            Shape::Circle { radius } => radius,
            Shape::Rectangle { width, height } => 0.5 * width.hypot(height),
        }
    }

    /// Checks the dimensions.
    pub fn validate(&self) -> Result<(), PlanarError> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        match *self {
            Shape::Circle { radius } => check(
                ok(radius),
                || "body.radius".into(),
                radius,
                "finite and > 0 m",
            ),
            Shape::Rectangle { width, height } => {
                check(ok(width), || "body.width".into(), width, "finite and > 0 m")?;
                check(
                    ok(height),
                    || "body.height".into(),
                    height,
                    "finite and > 0 m",
                )
            }
        }
    }

    /// The signed distance (m) of the point `p` (body frame) from the outline: negative
    /// inside, zero on the boundary, positive outside.
    pub fn signed_distance(&self, p: [f64; 2]) -> f64 {
        match *self {
            Shape::Circle { radius } => norm(p) - radius,
            Shape::Rectangle { width, height } => {
                let qx = p[0].abs() - 0.5 * width;
                let qy = p[1].abs() - 0.5 * height;
                let outside = norm([qx.max(0.0), qy.max(0.0)]);
                outside + qx.max(qy).min(0.0)
            }
        }
    }

    /// Whether `p` (body frame) lies on the outline, to `1e-9` of [`Shape::size`].
    pub fn on_boundary(&self, p: [f64; 2]) -> bool {
        self.signed_distance(p).abs() <= BOUNDARY_TOLERANCE * self.size()
    }
}

/// The passive body: a rigid body in the plane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlanarBody {
    /// Mass `m0` (kg), > 0.
    pub mass: f64,
    /// Moment of inertia about its centre of mass `I0` (kg m^2), > 0.
    pub inertia: f64,
    /// Outline, in the body frame.
    pub shape: Shape,
}

/// One robot: a rigid body holding the passive body at a grasp point through a manipulator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlanarRobot {
    /// Mass `mi` (kg), > 0.
    pub mass: f64,
    /// Moment of inertia about its centre of mass `Ii` (kg m^2), > 0.
    pub inertia: f64,
    /// Radius of the disc that contains the robot (m), > 0: what another robot's plume may hit.
    pub footprint_radius: f64,
    /// The grasp point `gi` on the body's outline, in the body frame (m).
    pub grasp: [f64; 2],
    /// The nominal base offset `bi` (m, body frame): the robot's centre of mass minus the
    /// grasp point in the nominal configuration. `0 < |bi| < reach`.
    pub base_offset: [f64; 2],
    /// The robot's nominal attitude relative to the body `phi_i` (rad): `theta_i = theta_0 +
    /// phi_i` in the nominal configuration. (default 0)
    #[serde(default)]
    pub attitude: f64,
    /// Manipulator reach (m), > 0: the base-to-grasp distance must stay in `(0, reach)`.
    pub reach: f64,
    /// Largest manipulator force magnitude (N), > 0.
    pub force_limit: f64,
    /// With a firm grasp, the largest manipulator torque magnitude (N m), > 0; `None` for a
    /// point grasp that transmits no torque.
    pub torque_limit: Option<f64>,
    /// The robot's reaction wheel, if it has one (docs/planar.md, "Reaction wheels").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel: Option<ReactionWheel>,
}

/// The passive body and its robots.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanarPlant {
    /// The passive body.
    pub body: PlanarBody,
    /// The robots, 1 to [`MAX_ROBOTS`].
    pub robots: Vec<PlanarRobot>,
}

fn positive(v: f64) -> bool {
    v.is_finite() && v > 0.0
}

impl PlanarPlant {
    /// A validated plant.
    pub fn new(body: PlanarBody, robots: Vec<PlanarRobot>) -> Result<Self, PlanarError> {
        let plant = Self { body, robots };
        plant.validate()?;
        Ok(plant)
    }

    /// Checks every parameter: positive masses, inertias, radii, reaches and limits; 1 to 6
    /// robots; each grasp point on the body's outline; each nominal base offset within reach.
    pub fn validate(&self) -> Result<(), PlanarError> {
        let b = &self.body;
        check(
            positive(b.mass),
            || "body.mass".into(),
            b.mass,
            "finite and > 0 kg",
        )?;
        check(
            positive(b.inertia),
            || "body.inertia".into(),
            b.inertia,
            "finite and > 0 kg m^2",
        )?;
        b.shape.validate()?;
        let n = self.robots.len();
        check(
            (1..=MAX_ROBOTS).contains(&n),
            || "robots".into(),
            n as f64,
            "1 to 6 robots",
        )?;
        for (i, r) in self.robots.iter().enumerate() {
            let key = |k: &'static str| move || format!("robots[{i}].{k}");
            check(positive(r.mass), key("mass"), r.mass, "finite and > 0 kg")?;
            check(
                positive(r.inertia),
                key("inertia"),
                r.inertia,
                "finite and > 0 kg m^2",
            )?;
            check(
                positive(r.footprint_radius),
                key("footprint_radius"),
                r.footprint_radius,
                "finite and > 0 m",
            )?;
            check(positive(r.reach), key("reach"), r.reach, "finite and > 0 m")?;
            check(
                positive(r.force_limit),
                key("force_limit"),
                r.force_limit,
                "finite and > 0 N",
            )?;
            if let Some(tl) = r.torque_limit {
                check(positive(tl), key("torque_limit"), tl, "finite and > 0 N m")?;
            }
            check(
                r.attitude.is_finite(),
                key("attitude"),
                r.attitude,
                "finite (rad)",
            )?;
            let d = b.shape.signed_distance(r.grasp);
            check(
                r.grasp.iter().all(|v| v.is_finite()) && b.shape.on_boundary(r.grasp),
                key("grasp"),
                d,
                "a point on the body's outline (the value is its distance from it, m)",
            )?;
            let reach = norm(r.base_offset);
            check(
                reach > 0.0 && reach < r.reach,
                key("base_offset"),
                reach,
                "of length in (0, reach) m",
            )?;
            if let Some(w) = &r.wheel {
                w.validate(i)?;
            }
        }
        Ok(())
    }

    /// Number of robots `N`.
    pub fn robot_count(&self) -> usize {
        self.robots.len()
    }

    /// Number of state components, `6 (N + 1)` plus one momentum per reaction wheel.
    pub fn dim(&self) -> usize {
        self.rigid_dim() + self.wheel_count()
    }

    /// The total mass `m0 + sum mi` (kg).
    pub fn total_mass(&self) -> f64 {
        self.body.mass + self.robots.iter().map(|r| r.mass).sum::<f64>()
    }

    /// The grasp point of robot `i` in the inertial frame (m) for the state `x`:
    /// `r0 + R(theta0) gi`.
    pub fn grasp_point(&self, x: &[f64], i: usize) -> [f64; 2] {
        add([x[X], x[Y]], rotate(x[THETA], self.robots[i].grasp))
    }

    /// The base-to-grasp vector of robot `i` (m, inertial): grasp point minus the robot's
    /// centre of mass. Its length must stay within `(0, reach)`.
    pub fn grasp_lever(&self, x: &[f64], i: usize) -> [f64; 2] {
        let k = block(i + 1);
        sub(self.grasp_point(x, i), [x[k + X], x[k + Y]])
    }

    /// The nominal pose `(x, y, theta)` of robot `i` (m, m, rad) when the body is at `pose0`:
    /// `ri = r0 + R(theta0)(gi + bi)`, `theta_i = theta0 + phi_i`.
    pub fn nominal_robot_pose(&self, pose0: [f64; 3], i: usize) -> [f64; 3] {
        let r = &self.robots[i];
        let p = add(
            [pose0[0], pose0[1]],
            rotate(pose0[2], add(r.grasp, r.base_offset)),
        );
        [p[0], p[1], pose0[2] + r.attitude]
    }

    /// The nominal configuration at rest with the body at `pose0` (m, m, rad): every robot
    /// at its nominal pose, every rate and wheel momentum zero. Length [`PlanarPlant::dim`].
    pub fn nominal_state(&self, pose0: [f64; 3]) -> Vec<f64> {
        let mut x = vec![0.0; self.dim()];
        x[X] = pose0[0];
        x[Y] = pose0[1];
        x[THETA] = pose0[2];
        for i in 0..self.robots.len() {
            let p = self.nominal_robot_pose(pose0, i);
            let k = block(i + 1);
            x[k + X] = p[0];
            x[k + Y] = p[1];
            x[k + THETA] = p[2];
        }
        debug_assert!(x.iter().skip(VX).step_by(BODY_DIM).all(|v| *v == 0.0));
        debug_assert!(x.iter().skip(VY).step_by(BODY_DIM).all(|v| *v == 0.0));
        debug_assert!(x.iter().skip(OMEGA).step_by(BODY_DIM).all(|v| *v == 0.0));
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot(grasp: [f64; 2], base_offset: [f64; 2]) -> PlanarRobot {
        PlanarRobot {
            mass: 90.0,
            inertia: 10.0,
            footprint_radius: 0.5,
            grasp,
            base_offset,
            attitude: 0.0,
            reach: 3.0,
            force_limit: 200.0,
            torque_limit: Some(50.0),
            wheel: None,
        }
    }

    fn body(shape: Shape) -> PlanarBody {
        PlanarBody {
            mass: 400.0,
            inertia: 100.0,
            shape,
        }
    }

    #[test]
    fn rectangle_signed_distance_is_the_closed_form() {
        let s = Shape::Rectangle {
            width: 2.0,
            height: 1.0,
        };
        assert_eq!(s.signed_distance([0.0, 0.0]), -0.5);
        assert_eq!(s.signed_distance([1.0, 0.2]), 0.0);
        assert_eq!(s.signed_distance([4.0, 4.5]), 5.0); // (3, 4) from the corner
        assert!(s.on_boundary([-0.3, -0.5]));
        assert!(!s.on_boundary([-0.3, -0.49]));
    }

    #[test]
    fn validation_names_the_robot_and_key() {
        let shape = Shape::Circle { radius: 1.0 };
        let ok = PlanarPlant::new(body(shape), vec![robot([-1.0, 0.0], [-1.5, 0.0])]);
        assert!(ok.is_ok());
        let off = PlanarPlant::new(
            body(shape),
            vec![
                robot([-1.0, 0.0], [-1.5, 0.0]),
                robot([0.9, 0.0], [1.5, 0.0]),
            ],
        );
        match off {
            Err(PlanarError::InvalidParameter { name, value, .. }) => {
                assert_eq!(name, "robots[1].grasp");
                assert!((value + 0.1).abs() < 1e-12);
            }
            other => panic!("{other:?}"),
        }
        let far = PlanarPlant::new(body(shape), vec![robot([-1.0, 0.0], [-3.0, 0.0])]);
        assert!(
            matches!(far, Err(PlanarError::InvalidParameter { name, .. }) if name == "robots[0].base_offset")
        );
        let none = PlanarPlant::new(body(shape), vec![]);
        assert!(
            matches!(none, Err(PlanarError::InvalidParameter { name, .. }) if name == "robots")
        );
    }

    #[test]
    fn nominal_configuration_rotates_with_the_body() {
        let shape = Shape::Rectangle {
            width: 2.0,
            height: 2.0,
        };
        let mut r = robot([1.0, 0.0], [1.5, 0.0]);
        r.attitude = 0.25;
        let plant = PlanarPlant::new(body(shape), vec![r]).unwrap();
        let half_pi = std::f64::consts::FRAC_PI_2;
        let x = plant.nominal_state([1.0, 2.0, half_pi]);
        // gi + bi = (2.5, 0) rotated by 90 degrees is (0, 2.5).
        assert!((x[6] - 1.0).abs() < 1e-15 && (x[7] - 4.5).abs() < 1e-15);
        assert_eq!(x[8], half_pi + 0.25);
        let lever = plant.grasp_lever(&x, 0);
        assert!((norm(lever) - 1.5).abs() < 1e-15);
    }
}
