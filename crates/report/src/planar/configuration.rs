//! The configuration picture: the body at the references' start, every robot at its nominal
//! pose, arms from grasp to robot, every thruster as an arrow along its thrust, plume cones as
//! sectors, and the thrusters the plume rule disabled in red with a cross.

use super::data::PlanarRun;
use super::drawing::{self, pose_transform, BODY, DISABLED, ENABLED, PLUME};
use crate::plot::canvas::Canvas;
use crate::plot::shapes::{self, sector_points, text, Anchor, Style};

/// Width and height of a planar map picture (px).
pub const MAP_SIZE: (u32, u32) = (640, 520);

/// The poses `(x, y, theta)` of the body and the robots (m, m, rad) at the nominal start.
pub fn nominal_poses(run: &PlanarRun) -> Vec<[f64; 3]> {
    let z = run.model.initial_state(0.0);
    (0..=run.setup.plant.robot_count())
        .map(|b| [z[6 * b], z[6 * b + 1], z[6 * b + 2]])
        .collect()
}

/// A bounding box `(x range, y range)` of `points`, padded by `pad` (m).
pub fn bounds(points: impl IntoIterator<Item = [f64; 2]>, pad: f64) -> ((f64, f64), (f64, f64)) {
    let (mut x, mut y) = (
        (f64::INFINITY, f64::NEG_INFINITY),
        (f64::INFINITY, f64::NEG_INFINITY),
    );
    for p in points {
        if p[0].is_finite() && p[1].is_finite() {
            x = (x.0.min(p[0]), x.1.max(p[0]));
            y = (y.0.min(p[1]), y.1.max(p[1]));
        }
    }
    ((x.0 - pad, x.1 + pad), (y.0 - pad, y.1 + pad))
}

/// A point of a body's frame at `pose`, in the inertial frame.
pub fn to_world(pose: [f64; 3], p: [f64; 2]) -> [f64; 2] {
    let (s, c) = pose[2].sin_cos();
    [pose[0] + c * p[0] - s * p[1], pose[1] + s * p[0] + c * p[1]]
}

/// The outline points of everything the picture draws at `poses` (m, inertial): the body,
/// the footprints and, with `cones`, the plume cones.
pub fn extent(run: &PlanarRun, poses: &[[f64; 3]], cones: bool) -> Vec<[f64; 2]> {
    let mut pts: Vec<[f64; 2]> = drawing::body_outline(&run.setup.plant.body.shape)
        .into_iter()
        .map(|p| to_world(poses[0], p))
        .collect();
    let cone = run.setup.plume;
    for (j, r) in run.setup.plant.robots.iter().enumerate() {
        let pose = poses[j + 1];
        let f = r.footprint_radius;
        for k in 0..8 {
            let a = std::f64::consts::TAU * f64::from(k) / 8.0;
            pts.push(to_world(pose, [f * a.cos(), f * a.sin()]));
        }
        if cones {
            for m in &run.setup.thrusters[j].mounts {
                let axis = [-m.direction[0], -m.direction[1]];
                for p in sector_points(m.position, axis, cone.half_angle, cone.length) {
                    pts.push(to_world(pose, p));
                }
            }
        }
    }
    pts
}

/// A small legend (px) in the upper left corner of `canvas`'s plotting area.
fn legend(canvas: &mut Canvas) {
    let [l, t, _, _] = canvas.area();
    let (x, y) = (l + 8.0, t + 8.0);
    let mut s = shapes::rect(
        [x, y],
        [x + 168.0, y + 82.0],
        &Style::stroke("#b4b4b4", 1.0).filled("#fff", 0.85),
        "",
    );
    let row = |k: usize| y + 16.0 + 19.0 * k as f64;
    let markers = [
        shapes::arrow(
            [x + 8.0, row(0)],
            [x + 30.0, row(0)],
            7.0,
            &Style::stroke(ENABLED, 1.5),
            "",
        ),
        shapes::cross([x + 19.0, row(1)], 5.0, &Style::stroke(DISABLED, 2.0), ""),
        shapes::rect(
            [x + 8.0, row(2) - 5.0],
            [x + 30.0, row(2) + 5.0],
            &Style::fill(PLUME, 0.35),
            "",
        ),
        shapes::circle([x + 19.0, row(3)], 3.0, &Style::fill("#000", 1.0), ""),
    ];
    let labels = [
        "thruster (thrust)",
        "disabled by plume rule",
        "plume cone",
        "grasp point, arm",
    ];
    for (k, (marker, label)) in markers.iter().zip(labels).enumerate() {
        s += marker;
        s += &text([x + 38.0, row(k) + 4.0], label, 12.0, Anchor::Start, "#222");
    }
    canvas.push(&s);
}

/// The configuration picture of `run` as an SVG document.
pub fn picture(run: &PlanarRun) -> String {
    let poses = nominal_poses(run);
    let (x, y) = bounds(extent(run, &poses, true), 0.2);
    let mut c = Canvas::map(MAP_SIZE.0, (300, MAP_SIZE.1), x, y, Canvas::MARGIN);
    c.title(&format!("{}: configuration at t = 0", run.scenario.name));
    c.axes("x (m)", "y (m)", None);
    let mut s = format!("<g transform=\"{}\">", c.data_transform());
    let n = run.setup.plant.robot_count();
    for j in 0..n {
        s += &format!("<g transform=\"{}\">", pose_transform(poses[j + 1]));
        s += &drawing::plumes(run, j);
        s.push_str("</g>");
    }
    s += &format!("<g transform=\"{}\">", pose_transform(poses[0]));
    s += &drawing::body(run, 0.8);
    s.push_str("</g>");
    for j in 0..n {
        let g = drawing::grasp_at(run, poses[0], j);
        let p = poses[j + 1];
        s += &shapes::line(g, [p[0], p[1]], &Style::stroke(BODY, 3.0), " class=\"arm\"");
        s += &format!("<g transform=\"{}\">", pose_transform(p));
        s += &drawing::robot(run, j);
        s.push_str("</g>");
    }
    s.push_str("</g>");
    c.push(&s);
    for j in 0..n {
        let p = poses[j + 1];
        let r = run.setup.plant.robots[j].footprint_radius;
        // Outside the robot, on the side away from the body.
        let (dx, dy) = (p[0] - poses[0][0], p[1] - poses[0][1]);
        let len = dx.hypot(dy);
        let u = if len > 0.0 {
            [dx / len, dy / len]
        } else {
            [0.0, -1.0]
        };
        let at = c.px([p[0] + 1.25 * r * u[0], p[1] + 1.25 * r * u[1]]);
        let label = text(
            [at[0] + 20.0 * u[0], at[1] - 8.0 * u[1] + 4.0],
            &format!("robot{}", j + 1),
            13.0,
            Anchor::Middle,
            &drawing::robot_color(j),
        );
        c.push(&label);
    }
    legend(&mut c);
    c.finish()
}
