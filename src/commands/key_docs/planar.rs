//! The lines of the planar schema's keys (`[plant] kind = "planar"`, docs/scenarios.md,
//! "Planar scenarios") whose meaning differs from the 1-D key of the same path, or that only
//! the planar schema has. Keys the planar schema shares with 1-D (top level, `[solver]`, most
//! of `[controller]`, the reference kinds' keys) keep their lines in [`super::KEY_DOCS`].

use super::{of, optional, KeyDoc};

/// Every planar-only line.
pub const PLANAR_KEY_DOCS: &[KeyDoc] = &[
    of(
        "planar",
        "plant.body.mass",
        "passive body mass m0, kg; > 0",
    ),
    of(
        "planar",
        "plant.body.inertia",
        "body moment of inertia I0 about its centre of mass, kg m^2; > 0",
    ),
    of(
        "planar",
        "plant.body.shape",
        "body outline, centred on its centre of mass: \"circle\" (with radius) or \"rectangle\" (with width and height)",
    ),
    of(
        "planar",
        "plant.body.radius",
        "circle radius, m; > 0; only with shape = \"circle\"",
    ),
    of(
        "planar",
        "plant.body.width",
        "rectangle extent along the body's x, m; > 0; only with shape = \"rectangle\"",
    ),
    of(
        "planar",
        "plant.body.height",
        "rectangle extent along the body's y, m; > 0; only with shape = \"rectangle\"",
    ),
    of("planar", "plant.robots.mass", "robot mass mj, kg; > 0"),
    of(
        "planar",
        "plant.robots.inertia",
        "robot moment of inertia Ij about its centre of mass, kg m^2; > 0",
    ),
    of(
        "planar",
        "plant.robots.footprint_radius",
        "radius of the robot's disc (what another robot's plume may hit; sets the default layout), m; > 0",
    ),
    of(
        "planar",
        "plant.robots.grasp",
        "grasp point [x, y] on the body's outline, body frame, m",
    ),
    of(
        "planar",
        "plant.robots.base_offset",
        "robot centre of mass minus grasp point [x, y] in the nominal configuration, body frame, m; length in (0, reach)",
    ),
    of(
        "planar",
        "plant.robots.attitude_deg",
        "nominal attitude of the robot relative to the body, degrees; finite; default 0",
    ),
    of(
        "planar",
        "plant.robots.reach",
        "manipulator reach (largest base-to-grasp distance), m; > 0",
    ),
    of(
        "planar",
        "plant.robots.force_limit",
        "manipulator force limit, N; > 0",
    ),
    optional(
        Some("planar"),
        "plant.robots.torque_limit",
        "manipulator torque limit, N m; > 0: a firm grasp; absent = a point grasp (no torque)",
    ),
    optional(
        Some("planar"),
        "plant.robots.thrusters",
        "the robot's thrusters, [[plant.robots.thrusters]] tables (robot frame); absent = the default eight at thrusters.force",
    ),
    optional(
        Some("planar"),
        "plant.robots.wheel",
        "the robot's reaction wheel, a [plant.robots.wheel] table; absent = no wheel",
    ),
    of(
        "planar",
        "plant.robots.wheel.torque_limit",
        "largest wheel torque L, N m; > 0",
    ),
    optional(
        Some("planar"),
        "plant.robots.wheel.inertia",
        "rotor inertia about its axis, kg m^2; > 0; needed by speed_limit; absent = not modelled",
    ),
    optional(
        Some("planar"),
        "plant.robots.wheel.momentum_limit",
        "largest wheel momentum relative to the robot, N m s; > 0; absent = unlimited; not with speed_limit",
    ),
    optional(
        Some("planar"),
        "plant.robots.wheel.speed_limit",
        "largest wheel speed relative to the robot, rad/s; > 0; the momentum limit is inertia x speed_limit",
    ),
    optional(
        Some("planar"),
        "plant.robots.wheel.unload_gain",
        "unloading gain ku, 1/s; >= 0; default 0.1: the wheel is commanded the robot's torque plus ku h",
    ),
    of(
        "planar",
        "plant.robots.thrusters.position",
        "thruster position [x, y] from the robot's centre of mass, robot frame, m; finite",
    ),
    of(
        "planar",
        "plant.robots.thrusters.direction",
        "thrust direction [dx, dy], robot frame (normalised; the exhaust leaves the other way); not zero",
    ),
    optional(
        Some("planar"),
        "plant.robots.thrusters.force",
        "this thruster's force, N; > 0; absent = thrusters.force",
    ),
    of(
        "planar",
        "thrusters.force",
        "force of every thruster without its own, N; > 0; default 50",
    ),
    of(
        "planar",
        "thrusters.trigger",
        "allocation deadband ft of every thruster, N; >= 0 and at least half of each thruster's scaled wrench; default 40",
    ),
    of(
        "planar",
        "thrusters.hysteresis",
        "allocation switching cost h (on at ft + h, off at ft - h), N; >= 0; default 0",
    ),
    of(
        "planar",
        "thrusters.min_on_time",
        "minimum on-time of every valve, s; >= 0; default 0 (ideal relays)",
    ),
    of("planar", "thrusters.lag", "valve lag of every thruster, s; >= 0; default 0"),
    of(
        "planar",
        "thrusters.plume_half_angle",
        "half-angle of the exhaust cone of the plume rule, degrees; in (0, 90); default 15",
    ),
    of(
        "planar",
        "thrusters.plume_length",
        "length of the exhaust cone of the plume rule, m; > 0; default 2",
    ),
    of(
        "planar",
        "allocation.torque_length",
        "torque length l (torques are divided by it before comparison with forces), m; > 0; default 1",
    ),
    of(
        "planar",
        "allocation.propellant_weight",
        "propellant weight lambda (cost per newton of open thrust), N; >= 0; default 0",
    ),
    of(
        "planar",
        "controller.thrust_law",
        "robots' feed-forward: \"paper\" (none, as eq. 8 is printed) or \"consistent\"; backstepping only; default \"paper\"",
    ),
    of(
        "planar",
        "reference.kind",
        "desired motion on this axis: \"trapezoid\", \"sine\", \"hold\" or \"waypoints\" (times and positions inline; no file)",
    ),
    optional(
        Some("waypoints"),
        "reference.file",
        "CSV of waypoints (header t,x or t,x,v), relative to the scenario, instead of times/positions",
    )
    .unless("planar"),
    of(
        "planar",
        "solver.method",
        "engine: \"auto\" or \"dp5\" (both Dormand-Prince; \"exact\" is refused: the loop rotates)",
    ),
    of(
        "planar",
        "output.step",
        "trajectory.csv grid spacing, s; > 0; default 0.1",
    ),
];
