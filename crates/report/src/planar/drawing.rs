//! The parts of a planar configuration in their own frames (metres, y up): the body's outline
//! with its grasp points, and a robot's footprint with its thrusters and plume cones. The
//! configuration picture places them with fixed transforms, the animation with animated ones,
//! so both draw the same shapes.

use oosim_plants::planar::{Shape, ThrusterMount};

use super::data::PlanarRun;
use crate::plot::color;
use crate::plot::shapes::{self, Style};

/// Colour of an enabled thruster's arrow.
pub const ENABLED: &str = "#1f3f8f";
/// Colour of a disabled thruster (arrow, cross, cone).
pub const DISABLED: &str = "#d62728";
/// Colour of an enabled thruster's plume cone.
pub const PLUME: &str = "#56b4e9";
/// Colour of a firing thruster's flame in the animation.
pub const FLAME: &str = "#ff8c00";
/// Colour of the body.
pub const BODY: &str = "#555555";

/// `robot<j>.thruster<k>` (1-based), the name the run's files use.
pub fn actuator(j: usize, k: usize) -> String {
    format!("robot{}.thruster{}", j + 1, k + 1)
}

/// The palette index of robot `j` in every planar figure: 1 to 5, then 7 (the palette's
/// black, 6, is the body's).
pub fn robot_palette(j: usize) -> usize {
    if j < 5 {
        j + 1
    } else {
        j + 2
    }
}

/// The colour of robot `j` in every planar figure (`#rrggbb`).
pub fn robot_color(j: usize) -> String {
    color(robot_palette(j))
}

/// The body's outline in its frame (m): the rectangle's corners, or the circle as 72 points.
pub fn body_outline(shape: &Shape) -> Vec<[f64; 2]> {
    match *shape {
        Shape::Circle { radius } => (0..72)
            .map(|k| {
                let a = std::f64::consts::TAU * f64::from(k) / 72.0;
                [radius * a.cos(), radius * a.sin()]
            })
            .collect(),
        Shape::Rectangle { width, height } => {
            let (w, h) = (0.5 * width, 0.5 * height);
            vec![[w, h], [-w, h], [-w, -h], [w, -h]]
        }
    }
}

/// `translate(x y) rotate(deg)`: a frame at `pose` `(x, y, theta)` (m, m, rad) inside a
/// group in data coordinates.
pub fn pose_transform(pose: [f64; 3]) -> String {
    format!(
        "translate({} {}) rotate({})",
        shapes::n(pose[0]),
        shapes::n(pose[1]),
        shapes::n(pose[2].to_degrees())
    )
}

/// The body in its frame: outline, a tick along its `x` axis (its attitude), and the grasp
/// points.
pub fn body(run: &PlanarRun, fill_opacity: f64) -> String {
    let shape = &run.setup.plant.body.shape;
    let style = Style::stroke(BODY, 1.5).filled("#bdbdbd", fill_opacity);
    let mut s = shapes::polygon(&body_outline(shape), &style, " class=\"body\"");
    let size = shape.size();
    s += &shapes::line([0.0, 0.0], [0.5 * size, 0.0], &Style::stroke(BODY, 1.0), "");
    for r in &run.setup.plant.robots {
        s += &shapes::circle(
            r.grasp,
            0.035 * size,
            &Style::fill("#000", 1.0),
            " class=\"grasp\"",
        );
    }
    s
}

/// A thruster's arrow along its thrust direction from its mount (robot frame), crossed out if
/// disabled; the group carries its `data-actuator` name and the class `thruster enabled` or
/// `thruster disabled`.
fn thruster(m: &ThrusterMount, radius: f64, name: &str, enabled: bool) -> String {
    let len = 0.4 * radius;
    let tip = [
        m.position[0] + len * m.direction[0],
        m.position[1] + len * m.direction[1],
    ];
    let (c, class) = if enabled {
        (ENABLED, "enabled")
    } else {
        (DISABLED, "disabled")
    };
    let mut s = format!("<g class=\"thruster {class}\" data-actuator=\"{name}\">");
    s += &shapes::arrow(m.position, tip, 0.18 * radius, &Style::stroke(c, 1.5), "");
    if !enabled {
        s += &shapes::cross(m.position, 0.13 * radius, &Style::stroke(c, 2.0), "");
    }
    s.push_str("</g>");
    s
}

/// Whether robot `j`'s `k`-th thruster (index in its full list) is enabled.
pub fn is_enabled(run: &PlanarRun, j: usize, k: usize) -> bool {
    run.model.enabled()[j].contains(&k)
}

/// Robot `j`'s plume cones in its frame: one sector per thruster from its mount along the
/// exhaust, light blue if enabled, red if the plume rule disabled it.
pub fn plumes(run: &PlanarRun, j: usize) -> String {
    let cone = run.setup.plume;
    let mut s = String::new();
    for (k, m) in run.setup.thrusters[j].mounts.iter().enumerate() {
        let (c, class, alpha) = if is_enabled(run, j, k) {
            (PLUME, "plume enabled", 0.10)
        } else {
            (DISABLED, "plume disabled", 0.14)
        };
        let style = Style::fill(c, alpha);
        s += &shapes::sector(
            m.position,
            [-m.direction[0], -m.direction[1]],
            cone.half_angle,
            cone.length,
            &style,
            &format!(" class=\"{class}\" data-actuator=\"{}\"", actuator(j, k)),
        );
    }
    s
}

/// Robot `j` in its frame: footprint, a tick along its `x` axis, and every thruster.
pub fn robot(run: &PlanarRun, j: usize) -> String {
    let r = run.setup.plant.robots[j].footprint_radius;
    let c = robot_color(j);
    let mut s = shapes::circle(
        [0.0, 0.0],
        r,
        &Style::stroke(&c, 1.5).filled(&c, 0.18),
        &format!(" class=\"robot\" data-robot=\"robot{}\"", j + 1),
    );
    s += &shapes::line([0.0, 0.0], [0.6 * r, 0.0], &Style::stroke(&c, 1.0), "");
    for (k, m) in run.setup.thrusters[j].mounts.iter().enumerate() {
        s += &thruster(m, r, &actuator(j, k), is_enabled(run, j, k));
    }
    s
}

/// The flame of robot `j`'s thruster `m` (robot frame): a triangle out of the mount along
/// the exhaust, drawn while it fires.
pub fn flame(m: &ThrusterMount, radius: f64) -> Vec<[f64; 2]> {
    let d = m.direction;
    let len = 0.7 * radius;
    let w = 0.14 * radius;
    let p = m.position;
    vec![
        [p[0] + w * -d[1], p[1] + w * d[0]],
        [p[0] - len * d[0], p[1] - len * d[1]],
        [p[0] - w * -d[1], p[1] - w * d[0]],
    ]
}

/// The inertial grasp point of robot `j` (m) when the body is at `pose`.
pub fn grasp_at(run: &PlanarRun, pose: [f64; 3], j: usize) -> [f64; 2] {
    let g = run.setup.plant.robots[j].grasp;
    let (s, c) = pose[2].sin_cos();
    [pose[0] + c * g[0] - s * g[1], pose[1] + s * g[0] + c * g[1]]
}
