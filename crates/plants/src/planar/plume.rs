//! Plume safety: a thruster whose exhaust cone meets the passive body or another robot's
//! footprint in the nominal configuration is disabled.
//!
//! In the plane the exhaust cone is a circular sector: apex at the thruster, axis along the
//! exhaust (opposite to the thrust direction), half-angle `alpha` in `(0, 90)` degrees and
//! length `L` (m). Touching counts as meeting. The sector is convex, so:
//!
//! - it meets a disc of radius `r` about `c` iff the distance from `c` to the sector is at most
//!   `r`; that distance is `max(|c - a| - L, 0)` when `c - a` lies within `alpha` of the axis,
//!   otherwise the distance to the nearer of the two straight edges;
//! - it meets a rectangle iff the apex lies in the rectangle, a corner of the rectangle lies
//!   in the sector, or an edge of one crosses an edge (segment or arc) of the other.

use serde::{Deserialize, Serialize};

use super::error::{check, PlanarError};
use super::geometry::{PlanarPlant, Shape};
use super::thrusters::ThrusterMount;
use super::{add, cross, dot, norm, rotate, sub};

/// The exhaust cone's size.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlumeCone {
    /// Half-angle `alpha` (rad), in `(0, pi/2)`.
    pub half_angle: f64,
    /// Length `L` (m), > 0.
    pub length: f64,
}

impl Default for PlumeCone {
    /// 15 degrees and 2 m.
    fn default() -> Self {
        Self {
            half_angle: 15f64.to_radians(),
            length: 2.0,
        }
    }
}

/// What a disabled thruster's plume meets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "hits", content = "robot", rename_all = "snake_case")]
pub enum PlumeHit {
    /// The passive body.
    Body,
    /// The footprint of robot `j` (0-based).
    Robot(usize),
}

/// A thruster disabled by the plume rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Disabled {
    /// The robot it sits on (0-based).
    pub robot: usize,
    /// Its index in that robot's thruster list (0-based).
    pub thruster: usize,
    /// What its plume meets first (the body before robots, robots in order).
    pub hits: PlumeHit,
}

impl PlumeCone {
    /// Checks the half-angle and the length.
    pub fn validate(&self) -> Result<(), PlanarError> {
        check(
            self.half_angle.is_finite()
                && self.half_angle > 0.0
                && self.half_angle < std::f64::consts::FRAC_PI_2,
            || "plume_half_angle".into(),
            self.half_angle.to_degrees(),
            "in (0, 90) degrees",
        )?;
        check(
            self.length.is_finite() && self.length > 0.0,
            || "plume_length".into(),
            self.length,
            "finite and > 0 m",
        )
    }

    /// The two straight edges' far ends for apex `apex` and unit exhaust axis `axis`.
    fn edges(&self, apex: [f64; 2], axis: [f64; 2]) -> [[f64; 2]; 2] {
        let l = self.length;
        let up = rotate(self.half_angle, axis);
        let down = rotate(-self.half_angle, axis);
        [
            add(apex, [l * up[0], l * up[1]]),
            add(apex, [l * down[0], l * down[1]]),
        ]
    }

    fn within_angle(&self, axis: [f64; 2], v: [f64; 2]) -> bool {
        dot(v, axis) >= norm(v) * self.half_angle.cos()
    }

    /// Whether the point `p` lies in the sector (edges included).
    pub fn contains(&self, apex: [f64; 2], axis: [f64; 2], p: [f64; 2]) -> bool {
        let v = sub(p, apex);
        norm(v) <= self.length && self.within_angle(axis, v)
    }

    /// The distance (m) from `p` to the sector with apex `apex` and unit axis `axis`.
    pub fn distance(&self, apex: [f64; 2], axis: [f64; 2], p: [f64; 2]) -> f64 {
        let v = sub(p, apex);
        if self.within_angle(axis, v) {
            return (norm(v) - self.length).max(0.0);
        }
        let [e1, e2] = self.edges(apex, axis);
        segment_distance(p, apex, e1).min(segment_distance(p, apex, e2))
    }

    /// Whether the sector meets the disc of radius `radius` (m) about `centre`.
    pub fn meets_disc(
        &self,
        apex: [f64; 2],
        axis: [f64; 2],
        centre: [f64; 2],
        radius: f64,
    ) -> bool {
        self.distance(apex, axis, centre) <= radius
    }

    /// Whether the sector meets the axis-aligned rectangle `|x| <= w/2`, `|y| <= h/2` (in the
    /// same frame as `apex` and `axis`).
    pub fn meets_rectangle(&self, apex: [f64; 2], axis: [f64; 2], width: f64, height: f64) -> bool {
        let (hw, hh) = (0.5 * width, 0.5 * height);
        if apex[0].abs() <= hw && apex[1].abs() <= hh {
            return true;
        }
        let corners = [[hw, hh], [-hw, hh], [-hw, -hh], [hw, -hh]];
        if corners.iter().any(|&c| self.contains(apex, axis, c)) {
            return true;
        }
        let [e1, e2] = self.edges(apex, axis);
        (0..4).any(|k| {
            let (p, q) = (corners[k], corners[(k + 1) % 4]);
            segments_meet(apex, e1, p, q)
                || segments_meet(apex, e2, p, q)
                || self.arc_meets_segment(apex, axis, p, q)
        })
    }

    /// Whether the sector's arc (radius `L` about the apex, within `alpha` of the axis) meets
    /// the segment `pq`.
    fn arc_meets_segment(&self, apex: [f64; 2], axis: [f64; 2], p: [f64; 2], q: [f64; 2]) -> bool {
        // |p - apex + s (q - p)|^2 = L^2, s in [0, 1].
        let d = sub(q, p);
        let f = sub(p, apex);
        let a = dot(d, d);
        let b = 2.0 * dot(f, d);
        let c = dot(f, f) - self.length * self.length;
        let disc = b * b - 4.0 * a * c;
        if a == 0.0 || disc < 0.0 {
            return false;
        }
        let root = disc.sqrt();
        [(-b - root) / (2.0 * a), (-b + root) / (2.0 * a)]
            .iter()
            .filter(|s| (0.0..=1.0).contains(*s))
            .any(|&s| self.within_angle(axis, add(f, [s * d[0], s * d[1]])))
    }
}

/// The distance (m) from `p` to the segment `ab`.
fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let ab = sub(b, a);
    let len2 = dot(ab, ab);
    let s = if len2 > 0.0 {
        (dot(sub(p, a), ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    norm(sub(p, add(a, [s * ab[0], s * ab[1]])))
}

/// Whether the closed segments `ab` and `cd` share a point.
fn segments_meet(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let o1 = cross(sub(b, a), sub(c, a));
    let o2 = cross(sub(b, a), sub(d, a));
    let o3 = cross(sub(d, c), sub(a, c));
    let o4 = cross(sub(d, c), sub(b, c));
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    let on = |p: [f64; 2], q: [f64; 2], r: [f64; 2], o: f64| {
        o == 0.0
            && r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    on(a, b, c, o1) || on(a, b, d, o2) || on(c, d, a, o3) || on(c, d, b, o4)
}

/// The plume rule in the nominal configuration (body at the origin, attitude 0; the rule does
/// not depend on the body's pose): for every robot `i` and every mount in `thrusters[i]`, the
/// exhaust cone from the thruster's nominal position along `-R(theta_i) d` is checked against
/// the body's outline, then against every other robot's footprint disc. Returns the disabled
/// thrusters in robot then thruster order. A robot's own footprint is never checked (every
/// thruster sits on it).
pub fn plume_check(
    plant: &PlanarPlant,
    thrusters: &[Vec<ThrusterMount>],
    cone: &PlumeCone,
) -> Vec<Disabled> {
    let poses: Vec<[f64; 3]> = (0..plant.robot_count())
        .map(|i| plant.nominal_robot_pose([0.0; 3], i))
        .collect();
    let mut out = Vec::new();
    for (i, mounts) in thrusters.iter().enumerate().take(poses.len()) {
        let pose = poses[i];
        for (k, m) in mounts.iter().enumerate() {
            let apex = add([pose[0], pose[1]], rotate(pose[2], m.position));
            let d = rotate(pose[2], m.direction);
            let axis = [-d[0], -d[1]];
            let body = match plant.body.shape {
                Shape::Circle { radius } => cone.meets_disc(apex, axis, [0.0, 0.0], radius),
                Shape::Rectangle { width, height } => {
                    cone.meets_rectangle(apex, axis, width, height)
                }
            };
            let hits = if body {
                Some(PlumeHit::Body)
            } else {
                (0..poses.len())
                    .filter(|&j| j != i)
                    .find(|&j| {
                        let p = poses[j];
                        cone.meets_disc(apex, axis, [p[0], p[1]], plant.robots[j].footprint_radius)
                    })
                    .map(PlumeHit::Robot)
            };
            if let Some(hits) = hits {
                out.push(Disabled {
                    robot: i,
                    thruster: k,
                    hits,
                });
            }
        }
    }
    out
}
