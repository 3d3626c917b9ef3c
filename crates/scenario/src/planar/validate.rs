//! Checks of a planar scenario, each naming its key path (located in the file by the loader),
//! and the translation of a checked scenario into a [`PlanarSetup`].

use oosim_controllers::planar::{AllocationConfig, PlanarBackstepping, MAX_ALLOCATED};
use oosim_controllers::{Reference, ThrusterConfig};
use oosim_plants::planar::{
    default_layout, plume_check, PlanarBody, PlanarPlant, PlanarRobot, PlumeCone, RigidAssembly,
    Shape, ThrusterMount, MAX_ROBOTS,
};

use super::build::{PlanarControl, PlanarSetup, RobotThrusters};
use super::config::{method_allowed, PlanarScenario, RobotSection};
use crate::config::ReferenceConfig;
use crate::diagnostic::ErrorClass;
use crate::validate::Finding;

pub(super) struct Findings(pub(super) Vec<Finding>);

impl Findings {
    pub(super) fn push(
        &mut self,
        class: ErrorClass,
        path: String,
        message: String,
        found: String,
        allowed: &str,
    ) {
        self.0.push(Finding {
            class,
            path,
            message,
            found,
            allowed: allowed.to_owned(),
        });
    }

    /// `value` at `path` must satisfy `ok` (`allowed` in words, with the unit).
    pub(super) fn number(&mut self, path: &str, value: f64, ok: bool, allowed: &str) {
        if !value.is_finite() {
            self.push(
                ErrorClass::NotFinite,
                path.into(),
                format!("`{path}` must be a finite number"),
                format!("{value}"),
                allowed,
            );
        } else if !ok {
            self.push(
                ErrorClass::OutOfRange,
                path.into(),
                format!("`{path}` = {value} is out of range"),
                format!("{value}"),
                allowed,
            );
        }
    }

    pub(super) fn positive(&mut self, path: &str, value: f64, unit: &str) {
        self.number(path, value, value > 0.0, &format!("> 0 {unit}"));
    }

    pub(super) fn non_negative(&mut self, path: &str, value: f64, unit: &str) {
        self.number(path, value, value >= 0.0, &format!(">= 0 {unit}"));
    }
}

/// The body's shape from `[plant.body]`, if its keys are consistent.
fn shape_of(s: &PlanarScenario, f: &mut Findings) -> Option<Shape> {
    let b = &s.plant.body;
    let missing = |f: &mut Findings, key: &str, shape: &str| {
        f.push(
            ErrorClass::MissingKey,
            format!("plant.body.{key}"),
            format!("`plant.body.{key}` is required for shape = \"{shape}\""),
            String::new(),
            "a length in m, > 0",
        )
    };
    let extra = |f: &mut Findings, key: &str, shape: &str| {
        f.push(
            ErrorClass::Conflict,
            format!("plant.body.{key}"),
            format!("`plant.body.{key}` has no meaning for shape = \"{shape}\""),
            key.to_owned(),
            if shape == "circle" {
                "radius"
            } else {
                "width and height"
            },
        )
    };
    match b.shape.as_str() {
        "circle" => {
            for (k, v) in [("width", b.width), ("height", b.height)] {
                if v.is_some() {
                    extra(f, k, "circle");
                }
            }
            let Some(r) = b.radius else {
                missing(f, "radius", "circle");
                return None;
            };
            f.positive("plant.body.radius", r, "m");
            Some(Shape::Circle { radius: r })
        }
        "rectangle" => {
            if b.radius.is_some() {
                extra(f, "radius", "rectangle");
            }
            let (Some(w), Some(h)) = (b.width, b.height) else {
                for (k, v) in [("width", b.width), ("height", b.height)] {
                    if v.is_none() {
                        missing(f, k, "rectangle");
                    }
                }
                return None;
            };
            f.positive("plant.body.width", w, "m");
            f.positive("plant.body.height", h, "m");
            Some(Shape::Rectangle {
                width: w,
                height: h,
            })
        }
        other => {
            f.push(
                ErrorClass::UnknownVariant,
                "plant.body.shape".into(),
                format!("unknown body shape \"{other}\""),
                format!("\"{other}\""),
                "one of: circle, rectangle",
            );
            None
        }
    }
}

fn robot_of(r: &RobotSection) -> PlanarRobot {
    PlanarRobot {
        mass: r.mass,
        inertia: r.inertia,
        footprint_radius: r.footprint_radius,
        grasp: r.grasp,
        base_offset: r.base_offset,
        attitude: r.attitude_deg.to_radians(),
        reach: r.reach,
        force_limit: r.force_limit,
        torque_limit: r.torque_limit,
        wheel: r.wheel.as_ref().map(|w| w.to_wheel()),
    }
}

fn reference_of(r: &ReferenceConfig) -> Result<Reference, oosim_controllers::ControllerError> {
    match r {
        ReferenceConfig::Trapezoid(r) => {
            Reference::trapezoid(r.accel, r.ramp_time, r.cruise_time, r.start, 0.0)
        }
        ReferenceConfig::Sine(r) => Reference::sine(r.amplitude, r.omega, r.phase, r.offset),
        ReferenceConfig::Hold(r) => Reference::hold(r.position),
        // Planar files give waypoints inline: the planar loader reads no CSV `file`.
        ReferenceConfig::Waypoints(w) => match (&w.times, &w.positions, &w.file) {
            (Some(t), Some(x), None) => {
                Reference::waypoints(t.clone(), x.clone(), w.velocities.clone())
            }
            _ => Err(oosim_controllers::ControllerError::InvalidParameter {
                name: "waypoints",
                value: f64::NAN,
                expected:
                    "given inline as `times` and `positions` (a planar file reads no CSV `file`)",
            }),
        },
    }
}

/// Every check of a planar scenario, in file order.
pub(crate) fn check(s: &PlanarScenario) -> Vec<Finding> {
    let mut f = Findings(Vec::new());
    // As for a 1-D file: the name becomes the output directory out/NAME.
    if let Some(why) = crate::out_name::name_fault(&s.name) {
        f.push(
            ErrorClass::OutOfRange,
            "name".into(),
            format!(
                "`name` = {:?} cannot name the output directory out/NAME: {why}",
                s.name
            ),
            format!("{:?}", s.name),
            crate::out_name::PLAIN_NAME,
        );
    }
    f.positive("duration", s.duration, "s");
    if s.plant.kind != "planar" {
        f.push(
            ErrorClass::UnknownVariant,
            "plant.kind".into(),
            format!("unknown plant kind \"{}\"", s.plant.kind),
            format!("\"{}\"", s.plant.kind),
            "planar",
        );
    }
    f.positive("plant.body.mass", s.plant.body.mass, "kg");
    f.positive("plant.body.inertia", s.plant.body.inertia, "kg m^2");
    let shape = shape_of(s, &mut f);
    let n = s.plant.robots.len();
    if !(1..=MAX_ROBOTS).contains(&n) {
        f.push(
            ErrorClass::WrongLength,
            "plant.robots".into(),
            format!("`plant.robots` has {n} robots"),
            format!("{n}"),
            "1 to 6 robots",
        );
    }
    for (i, r) in s.plant.robots.iter().enumerate() {
        let p = |k: &str| format!("plant.robots[{i}].{k}");
        f.positive(&p("mass"), r.mass, "kg");
        f.positive(&p("inertia"), r.inertia, "kg m^2");
        f.positive(&p("footprint_radius"), r.footprint_radius, "m");
        f.positive(&p("reach"), r.reach, "m");
        f.positive(&p("force_limit"), r.force_limit, "N");
        if let Some(t) = r.torque_limit {
            f.positive(&p("torque_limit"), t, "N m");
        }
        f.number(&p("attitude_deg"), r.attitude_deg, true, "finite degrees");
        if let Some(shape) = shape.filter(|sh| sh.validate().is_ok()) {
            let d = shape.signed_distance(r.grasp);
            if r.grasp.iter().any(|v| !v.is_finite()) || !shape.on_boundary(r.grasp) {
                f.push(
                    ErrorClass::OutOfRange,
                    p("grasp"),
                    format!(
                        "`{}` = [{}, {}] is not on the body's outline ({d} m from it)",
                        p("grasp"),
                        r.grasp[0],
                        r.grasp[1]
                    ),
                    format!("[{}, {}]", r.grasp[0], r.grasp[1]),
                    "a point on the body's outline (body frame, m)",
                );
            }
        }
        let len = r.base_offset[0].hypot(r.base_offset[1]);
        f.number(
            &p("base_offset"),
            len,
            len > 0.0 && len < r.reach,
            "a vector of length in (0, reach) m",
        );
        if let Some(ts) = &r.thrusters {
            if ts.is_empty() {
                f.push(
                    ErrorClass::WrongLength,
                    p("thrusters"),
                    format!("`{}` is empty", p("thrusters")),
                    "0 thrusters".into(),
                    "at least one thruster, or no key for the default eight",
                );
            }
            for (k, t) in ts.iter().enumerate() {
                let q = |key: &str| format!("plant.robots[{i}].thrusters[{k}].{key}");
                let dl = t.direction[0].hypot(t.direction[1]);
                f.number(
                    &q("direction"),
                    dl,
                    dl > 0.0,
                    "a non-zero vector (robot frame)",
                );
                f.number(
                    &q("position"),
                    t.position[0].hypot(t.position[1]),
                    true,
                    "finite (m, robot frame)",
                );
                if let Some(force) = t.force {
                    f.positive(&q("force"), force, "N");
                }
            }
        }
    }
    super::wheels::check(s, &mut f);
    let th = &s.thrusters;
    f.positive("thrusters.force", th.force, "N");
    f.non_negative("thrusters.trigger", th.trigger, "N");
    f.non_negative("thrusters.hysteresis", th.hysteresis, "N");
    f.non_negative("thrusters.min_on_time", th.min_on_time, "s");
    f.non_negative("thrusters.lag", th.lag, "s");
    if let Some(isp) = th.isp {
        f.positive("thrusters.isp", isp, "s");
    }
    f.number(
        "thrusters.plume_half_angle",
        th.plume_half_angle,
        th.plume_half_angle > 0.0 && th.plume_half_angle < 90.0,
        "in (0, 90) degrees",
    );
    f.positive("thrusters.plume_length", th.plume_length, "m");
    f.positive("allocation.torque_length", s.allocation.torque_length, "m");
    f.non_negative(
        "allocation.propellant_weight",
        s.allocation.propellant_weight,
        "N",
    );
    super::controller::check(s, &mut f);
    for (axis, r) in [
        ("x", &s.reference.x),
        ("y", &s.reference.y),
        ("theta", &s.reference.theta),
    ] {
        if let ReferenceConfig::Waypoints(w) = r {
            if w.file.is_some() || w.times.is_none() || w.positions.is_none() {
                f.push(
                    ErrorClass::Conflict,
                    format!("reference.{axis}"),
                    format!("`reference.{axis}`: a planar file gives its waypoints inline, as `times` and `positions` (it reads no CSV `file`)"),
                    "waypoints".into(),
                    "inline `times` and `positions` (and optional `velocities`)",
                );
                continue;
            }
        }
        if let Err(e) = reference_of(r) {
            f.push(
                ErrorClass::OutOfRange,
                format!("reference.{axis}"),
                format!("`reference.{axis}`: {e}"),
                r.kind().into(),
                "a valid reference (docs/scenarios.md)",
            );
        }
    }
    if !method_allowed(s.solver.method) {
        f.push(
            ErrorClass::Conflict,
            "solver.method".into(),
            "`solver.method` = \"exact\" needs a closed loop that is affine within each mode, and a planar loop is not (it rotates)".into(),
            "\"exact\"".into(),
            "\"dp5\" or \"auto\" (both run the DP5 engine here)",
        );
    }
    f.positive("solver.rtol", s.solver.rtol, "");
    f.positive("solver.atol", s.solver.atol, "");
    f.positive("output.step", s.output.step, "s");
    if f.0.is_empty() {
        plant_level(s, &mut f);
    }
    f.0
}

/// Checks that need the whole plant: the grasp matrix's rank, the enabled thrusters' count.
fn plant_level(s: &PlanarScenario, f: &mut Findings) {
    let Ok(setup) = to_setup_unchecked(s) else {
        return;
    };
    let pd = matches!(setup.controller, PlanarControl::Pd(_));
    if !pd && !PlanarBackstepping::distributable(&setup.plant) {
        f.push(
            ErrorClass::Conflict,
            "plant.robots".into(),
            "the grasps cannot distribute a body wrench: give one robot a torque_limit (a firm grasp) or use two distinct grasp points".into(),
            "point grasps only".into(),
            "a firm grasp, or two point grasps at distinct points",
        );
    }
    let mounts: Vec<Vec<ThrusterMount>> =
        setup.thrusters.iter().map(|t| t.mounts.clone()).collect();
    let disabled = plume_check(&setup.plant, &mounts, &setup.plume);
    // The deadband |w~| (2 ft - |w~|) of each thruster must not be negative, or thrusters
    // whose wrenches cancel would fire together at zero command (docs/model.md). The wrench
    // is the one its allocation compares: on its robot, or (the PD's single allocation) on
    // the locked assembly about the combined centre of mass.
    let enabled_total = mounts.iter().map(Vec::len).sum::<usize>() - disabled.len();
    let assembly = (pd && enabled_total <= MAX_ALLOCATED).then(|| RigidAssembly::new(&setup.plant));
    let l = s.allocation.torque_length;
    let mut widest = 0.0f64;
    for (j, ms) in mounts.iter().enumerate() {
        for (k, m) in ms.iter().enumerate() {
            let w = match &assembly {
                None => m.wrench(),
                Some(_) if disabled.iter().any(|d| d.robot == j && d.thruster == k) => continue,
                Some(a) => a.body_wrench(j, m.wrench()),
            };
            widest = widest.max((w[0] * w[0] + w[1] * w[1] + (w[2] / l).powi(2)).sqrt());
        }
    }
    if s.thrusters.trigger < 0.5 * widest {
        let frame = if assembly.is_some() {
            " on the locked assembly"
        } else {
            ""
        };
        f.push(
            ErrorClass::Conflict,
            "thrusters.trigger".into(),
            format!(
                "`thrusters.trigger` = {} N is below half the largest thruster wrench{frame} |(F, T / torque_length)| = {widest} N: thrusters whose wrenches cancel would fire together at zero command",
                s.thrusters.trigger
            ),
            format!("{}", s.thrusters.trigger),
            "at least half of every thruster's scaled wrench (N); raise the trigger or allocation.torque_length",
        );
    }
    for (j, m) in mounts.iter().enumerate() {
        let on = m.len() - disabled.iter().filter(|d| d.robot == j).count();
        if on > MAX_ALLOCATED {
            f.push(
                ErrorClass::Conflict,
                format!("plant.robots[{j}].thrusters"),
                format!("robot {j} keeps {on} thrusters after the plume rule; the exhaustive allocation takes at most {MAX_ALLOCATED}"),
                format!("{on} enabled thrusters"),
                "at most 12 enabled thrusters per robot",
            );
        }
    }
}

fn to_setup_unchecked(s: &PlanarScenario) -> Result<PlanarSetup, String> {
    let b = &s.plant.body;
    let shape = match b.shape.as_str() {
        "circle" => Shape::Circle {
            radius: b.radius.ok_or("radius")?,
        },
        _ => Shape::Rectangle {
            width: b.width.ok_or("width")?,
            height: b.height.ok_or("height")?,
        },
    };
    let robots: Vec<PlanarRobot> = s.plant.robots.iter().map(robot_of).collect();
    let plant = PlanarPlant::new(
        PlanarBody {
            mass: b.mass,
            inertia: b.inertia,
            shape,
        },
        robots,
    )
    .map_err(|e| e.to_string())?;
    let th = &s.thrusters;
    let valve = |force: f64| ThrusterConfig {
        force,
        trigger: th.trigger,
        hysteresis: th.hysteresis,
        min_on_time: th.min_on_time,
        lag: th.lag,
        isp: th.isp,
    };
    let mut thrusters = Vec::new();
    for r in &s.plant.robots {
        let mounts = match &r.thrusters {
            None => default_layout(r.footprint_radius, th.force).map_err(|e| e.to_string())?,
            Some(ts) => ts
                .iter()
                .map(|t| ThrusterMount::new(t.position, t.direction, t.force.unwrap_or(th.force)))
                .collect::<Result<_, _>>()
                .map_err(|e| e.to_string())?,
        };
        let valves = mounts.iter().map(|m| valve(m.force)).collect();
        thrusters.push(RobotThrusters { mounts, valves });
    }
    let refs = [&s.reference.x, &s.reference.y, &s.reference.theta];
    let references = [0, 1, 2].map(|a| reference_of(refs[a]));
    let [Ok(x), Ok(y), Ok(theta)] = references else {
        return Err("reference".into());
    };
    Ok(PlanarSetup {
        plant,
        thrusters,
        plume: PlumeCone {
            half_angle: th.plume_half_angle.to_radians(),
            length: th.plume_length,
        },
        allocation: AllocationConfig {
            torque_length: s.allocation.torque_length,
            propellant_weight: s.allocation.propellant_weight,
        },
        controller: super::controller::control_of(&s.controller)?,
        references: [x, y, theta],
        wheel_unload_gains: s
            .plant
            .robots
            .iter()
            .map(|r| r.wheel.as_ref().map_or(0.0, |w| w.unload_gain))
            .collect(),
    })
}

impl PlanarScenario {
    /// The closed loop's parts. Only for a scenario the planar checks found nothing wrong with (the
    /// loader's output): panics otherwise.
    pub fn to_setup(&self) -> PlanarSetup {
        to_setup_unchecked(self).unwrap_or_else(|e| panic!("planar scenario not validated: {e}"))
    }
}
