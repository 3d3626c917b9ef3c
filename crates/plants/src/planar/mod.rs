//! The planar family: a passive rigid body moved in the plane by `N` free-flying robots
//! (1 to 6), each holding it at a grasp point through a manipulator and carrying its own
//! on-off thrusters (docs/planar.md).
//!
//! Every body (the passive body, index 0, and robot `i`, index `i + 1`) is a rigid body in
//! the plane with pose `(x, y, theta)` (m, m, rad) and rates `(vx, vy, omega)` (m/s, m/s,
//! rad/s) in the inertial frame; `theta` is measured counter-clockwise from the inertial `+x`
//! axis. A vector given "in the body frame" or "in the robot frame" is rotated into the
//! inertial frame by `R(theta)` of that body ([`rotate`]).
//!
//! - [`geometry`]: the body's shape, the robots, the plant and its nominal configuration;
//! - [`dynamics`]: the equations of motion, momenta, energy and manipulator power;
//! - [`thrusters`]: thruster mounts (position, direction, force) and the default layout;
//! - [`plume`]: exhaust cones and the plume-safety rule that disables thrusters;
//! - [`rigid`]: the body and robots locked into one rigid assembly (the PD baseline's plant);
//! - [`wheel`]: the robots' optional reaction wheels and their momenta in the state.
//!
//! Like the one-dimensional plants it knows no controller and no integrator.

pub mod dynamics;
mod error;
pub mod geometry;
pub mod plume;
pub mod rigid;
pub mod thrusters;
pub mod wheel;

pub use dynamics::RobotInput;
pub use error::PlanarError;
pub use geometry::{PlanarBody, PlanarPlant, PlanarRobot, Shape};
pub use plume::{plume_check, Disabled, PlumeCone, PlumeHit};
pub use rigid::RigidAssembly;
pub use thrusters::{default_layout, ThrusterMount};
pub use wheel::ReactionWheel;

/// Number of state components per rigid body: `[x, y, theta, vx, vy, omega]`.
pub const BODY_DIM: usize = 6;
/// Offset of the position `x` (m) within one body's block.
pub const X: usize = 0;
/// Offset of the position `y` (m) within one body's block.
pub const Y: usize = 1;
/// Offset of the attitude `theta` (rad, counter-clockwise from inertial `+x`).
pub const THETA: usize = 2;
/// Offset of the velocity `vx` (m/s).
pub const VX: usize = 3;
/// Offset of the velocity `vy` (m/s).
pub const VY: usize = 4;
/// Offset of the angular rate `omega` (rad/s, counter-clockwise positive).
pub const OMEGA: usize = 5;
/// Largest number of robots a planar plant may have.
pub const MAX_ROBOTS: usize = 6;

/// Index of the first component of body `b` (0 = the passive body, `i + 1` = robot `i`).
#[inline]
pub const fn block(b: usize) -> usize {
    BODY_DIM * b
}

/// The vector `v` rotated counter-clockwise by `theta` (rad): `R(theta) v`.
#[inline]
pub fn rotate(theta: f64, v: [f64; 2]) -> [f64; 2] {
    let (s, c) = theta.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

/// The planar cross product `a x b = ax by - ay bx` (the `z` component of the 3-D one).
#[inline]
pub fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// `omega x r` for a rotation rate `omega` (rad/s) about `z`: `(-omega ry, omega rx)`.
#[inline]
pub fn spin(omega: f64, r: [f64; 2]) -> [f64; 2] {
    [-omega * r[1], omega * r[0]]
}

/// The Euclidean norm of `v`.
#[inline]
pub fn norm(v: [f64; 2]) -> f64 {
    v[0].hypot(v[1])
}

/// `a - b`.
#[inline]
pub fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

/// `a + b`.
#[inline]
pub fn add(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] + b[0], a[1] + b[1]]
}

/// `a . b`.
#[inline]
pub fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
