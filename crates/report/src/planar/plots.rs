//! The planar run's plots: XY paths with the body's outline at a few instants, every body's
//! attitude against the reference, and the allocation's wrench error per robot.

use super::configuration::{bounds, extent, to_world, MAP_SIZE};
use super::data::PlanarRun;
use super::drawing::{self, pose_transform, robot_color, robot_palette, BODY};
use crate::plot::canvas::Canvas;
use crate::plot::shapes::{self, text, Anchor, Style};
use crate::plot::{render, Panel, Series};

/// Instants at which the paths picture draws the body's outline: five, evenly spaced from the
/// start to the end of the run (s).
pub fn outline_times(t_end: f64) -> [f64; 5] {
    [0.0, 0.25, 0.5, 0.75, 1.0].map(|f| f * t_end)
}

/// The trajectory row nearest to `t` (s).
pub fn row_at(run: &PlanarRun, t: f64) -> Option<&[f64]> {
    let rows = &run.trajectory.rows;
    let k = rows.partition_point(|r| r[0] < t);
    let candidates = [k.checked_sub(1), Some(k)];
    candidates
        .into_iter()
        .flatten()
        .filter_map(|i| rows.get(i))
        .min_by(|a, b| (a[0] - t).abs().total_cmp(&(b[0] - t).abs()))
        .map(Vec::as_slice)
}

/// Every `stride`-th point and the last, at most about `max` points.
fn thin<T: Clone>(v: &[T], max: usize) -> Vec<T> {
    let stride = v.len().div_ceil(max.max(1)).max(1);
    let mut out: Vec<T> = v.iter().step_by(stride).cloned().collect();
    if let Some(last) = v.last() {
        if !(v.len() - 1).is_multiple_of(stride) {
            out.push(last.clone());
        }
    }
    out
}

/// XY paths of the body (black), its reference (dashed) and each robot (its colour), with the
/// body's outline and the robots' footprints at `t = 0, T/4, T/2, 3T/4, T`.
pub fn paths(run: &PlanarRun) -> String {
    let rows = &run.trajectory.rows;
    let n = run.setup.plant.robot_count();
    let mut pts = Vec::new();
    let mut instants = Vec::new();
    for t in outline_times(run.t_end()) {
        if let Some(r) = row_at(run, t) {
            let poses: Vec<[f64; 3]> = (0..=n).map(|b| run.pose(r, b)).collect();
            pts.extend(extent(run, &poses, false));
            instants.push((r[0], poses));
        }
    }
    let path = |b: usize| -> Vec<[f64; 2]> {
        let p: Vec<[f64; 2]> = rows
            .iter()
            .map(|r| {
                let q = run.pose(r, b);
                [q[0], q[1]]
            })
            .collect();
        thin(&p, 600)
    };
    let reference: Vec<[f64; 2]> = thin(rows, 600)
        .iter()
        .map(|r| {
            let d = run.model.desired_at(r[0], &[]);
            [d[0], d[1]]
        })
        .collect();
    let paths: Vec<Vec<[f64; 2]>> = (0..=n).map(path).collect();
    pts.extend(paths.iter().flatten().copied());
    let (x, y) = bounds(pts, 0.2);
    let mut c = Canvas::map(MAP_SIZE.0, (300, MAP_SIZE.1), x, y, Canvas::MARGIN);
    c.title("XY paths, outlines at five instants");
    c.axes("x (m)", "y (m)", None);
    let mut s = format!("<g transform=\"{}\">", c.data_transform());
    for (k, (_, poses)) in instants.iter().enumerate() {
        let last = k + 1 == instants.len();
        let opacity = if last { 0.45 } else { 0.15 };
        s += &format!("<g transform=\"{}\">", pose_transform(poses[0]));
        let outline = drawing::body_outline(&run.setup.plant.body.shape);
        s += &shapes::polygon(
            &outline,
            &Style::stroke(BODY, 1.0).filled("#bdbdbd", opacity),
            " class=\"outline\"",
        );
        let size = run.setup.plant.body.shape.size();
        s += &shapes::line([0.0, 0.0], [0.6 * size, 0.0], &Style::stroke(BODY, 1.0), "");
        s.push_str("</g>");
        for j in 0..n {
            let p = poses[j + 1];
            let col = robot_color(j);
            let r = run.setup.plant.robots[j].footprint_radius;
            s += &shapes::circle(
                [p[0], p[1]],
                r,
                &Style::stroke(&col, 1.0).filled(&col, 0.06),
                "",
            );
            let g = drawing::grasp_at(run, poses[0], j);
            s += &shapes::line(g, [p[0], p[1]], &Style::stroke("#999", 1.0), "");
        }
    }
    s += &shapes::polyline(
        &reference,
        &Style::stroke("#888", 1.5).dashed(),
        " class=\"reference\"",
    );
    for (b, p) in paths.iter().enumerate() {
        let col = if b == 0 {
            "#000".to_owned()
        } else {
            robot_color(b - 1)
        };
        s += &shapes::polyline(
            p,
            &Style::stroke(&col, 2.0),
            &format!(" class=\"path\" data-body=\"{b}\""),
        );
    }
    s.push_str("</g>");
    c.push(&s);
    // Each instant's time at the tip of the body's x-axis tick, unless it would overprint an
    // earlier label (a body that only turns a little, or does not move).
    let size = run.setup.plant.body.shape.size();
    let mut placed: Vec<[f64; 2]> = Vec::new();
    for (t, poses) in &instants {
        let at = c.px(to_world(poses[0], [0.6 * size, 0.0]));
        if placed
            .iter()
            .any(|p| (p[0] - at[0]).abs() < 48.0 && (p[1] - at[1]).abs() < 13.0)
        {
            continue;
        }
        placed.push(at);
        let label = format!("t = {} s", crate::plot::tick(*t));
        c.push(&text(
            [at[0] + 3.0, at[1] - 3.0],
            &label,
            11.0,
            Anchor::Start,
            "#333",
        ));
    }
    // Legend (px), upper left.
    let [l, t, _, _] = c.area();
    let mut entries = vec![
        ("body".to_owned(), "#000".to_owned(), false),
        ("body reference".to_owned(), "#888".to_owned(), true),
    ];
    entries.extend((0..n).map(|j| (format!("robot{}", j + 1), robot_color(j), false)));
    let mut s = shapes::rect(
        [l + 6.0, t + 6.0],
        [l + 136.0, t + 14.0 + 17.0 * entries.len() as f64],
        &Style::stroke("#b4b4b4", 1.0).filled("#fff", 0.85),
        "",
    );
    for (k, (name, col, dashed)) in entries.iter().enumerate() {
        let y = t + 20.0 + 17.0 * k as f64;
        let mut st = Style::stroke(col, 2.0);
        if *dashed {
            st = st.dashed();
        }
        s += &shapes::line([l + 12.0, y], [l + 34.0, y], &st, "");
        s += &text([l + 40.0, y + 4.0], name, 12.0, Anchor::Start, "#222");
    }
    c.push(&s);
    c.finish()
}

/// Every body's attitude (deg) against time: the body and its reference `thetad` (dashed),
/// and each robot less its nominal offset `phij` (so all track `thetad`).
pub fn attitude(run: &PlanarRun) -> String {
    let rows = &run.trajectory.rows;
    let deg = f64::to_degrees;
    let body: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r[0], deg(run.pose(r, 0)[2])))
        .collect();
    let reference: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r[0], deg(run.model.desired_at(r[0], &[])[2])))
        .collect();
    let mut p = Panel::new("attitude", "t (s)", "theta (deg)")
        .with(Series::line("body", body).colored(6))
        .with(Series::dashed("body reference", reference).colored(6));
    for (j, robot) in run.setup.plant.robots.iter().enumerate() {
        let pts = rows
            .iter()
            .map(|r| (r[0], deg(run.pose(r, j + 1)[2] - robot.attitude)))
            .collect();
        p = p.with(
            Series::line(format!("robot{} - phi{}", j + 1, j + 1), pts).colored(robot_palette(j)),
        );
    }
    render(&p)
}

/// The allocation's error of robot `j` in a trajectory row: `|F_cmd - F_alloc|` (N) and
/// `|T_cmd - T_alloc|` (N m), robot frame; `None` if the columns are missing.
pub fn wrench_error(run: &PlanarRun, row: &[f64], j: usize) -> Option<(f64, f64)> {
    let col = |name: &str| run.trajectory.col(&format!("robot{}_{name}", j + 1));
    let v = |name: &str| col(name).map(|c| row[c]);
    let fx = v("cmd_fx")? - v("alloc_fx")?;
    let fy = v("cmd_fy")? - v("alloc_fy")?;
    let tz = v("cmd_tz")? - v("alloc_tz")?;
    Some((fx.hypot(fy), tz.abs()))
}

/// Two panels: per robot the force error `|F_cmd - F_alloc|` (N) and the torque error
/// `|T_cmd - T_alloc|` (N m) against time.
pub fn wrench_errors(run: &PlanarRun) -> [String; 2] {
    let mut force = Panel::new("allocation force error", "t (s)", "|F cmd - F alloc| (N)");
    let mut torque = Panel::new(
        "allocation torque error",
        "t (s)",
        "|T cmd - T alloc| (N m)",
    );
    for j in 0..run.setup.plant.robot_count() {
        let errors: Vec<(f64, (f64, f64))> = run
            .trajectory
            .rows
            .iter()
            .filter_map(|r| wrench_error(run, r, j).map(|e| (r[0], e)))
            .collect();
        let name = format!("robot{}", j + 1);
        force = force.with(
            Series::line(&name, errors.iter().map(|&(t, e)| (t, e.0)).collect())
                .colored(robot_palette(j)),
        );
        torque = torque.with(
            Series::line(&name, errors.iter().map(|&(t, e)| (t, e.1)).collect())
                .colored(robot_palette(j)),
        );
    }
    [render(&force), render(&torque)]
}
