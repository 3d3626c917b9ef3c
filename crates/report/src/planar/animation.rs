//! The animated SVG of a planar manoeuvre: SMIL animations only (no script), so the report
//! stays self-contained. The body and the robots move along keyframes taken from the
//! trajectory rows, the arms follow, and each enabled thruster's flame shows while it fires.

use std::fmt::Write as _;

use super::configuration::{bounds, extent, MAP_SIZE};
use super::data::{on_intervals, PlanarRun};
use super::drawing::{self, actuator, FLAME};
use crate::plot::canvas::Canvas;
use crate::plot::shapes::{self, n, text, Anchor, Style};

/// Most keyframes an animation takes from the trajectory.
pub const FRAMES: usize = 300;

/// Wall-clock length of one loop of the animation (s), whatever the run's duration.
pub const LOOP_SECONDS: f64 = 10.0;

/// The trajectory rows used as keyframes: at most [`FRAMES`], evenly spread over the rows
/// (`round(k (rows - 1) / (FRAMES - 1))`), first and last row included.
pub fn keyframe_rows(rows: usize) -> Vec<usize> {
    if rows <= FRAMES {
        return (0..rows).collect();
    }
    let mut out: Vec<usize> = (0..FRAMES)
        .map(|k| ((k * (rows - 1)) as f64 / (FRAMES - 1) as f64).round() as usize)
        .collect();
    out.dedup();
    out
}

/// A key time: the fraction of the run (six decimals).
fn key(t: f64, t0: f64, span: f64) -> String {
    let f = if span > 0.0 { (t - t0) / span } else { 0.0 };
    let s = format!("{:.6}", f.clamp(0.0, 1.0));
    s.trim_end_matches('0').trim_end_matches('.').to_owned()
}

fn repeat() -> String {
    format!("dur=\"{}s\" repeatCount=\"indefinite\"", n(LOOP_SECONDS))
}

/// `translate` then `rotate` keyframes of body `b` (0 the passive body, `j + 1` robot `j`):
/// two `animateTransform` elements (the second `additive="sum"`).
fn motion(run: &PlanarRun, frames: &[usize], keys: &str, b: usize) -> String {
    let rows = &run.trajectory.rows;
    let (mut tr, mut rot) = (Vec::new(), Vec::new());
    for &i in frames {
        let p = run.pose(&rows[i], b);
        tr.push(format!("{} {}", n(p[0]), n(p[1])));
        rot.push(n(p[2].to_degrees()));
    }
    format!(
        "<animateTransform attributeName=\"transform\" type=\"translate\" calcMode=\"linear\" keyTimes=\"{keys}\" values=\"{}\" {r}/><animateTransform attributeName=\"transform\" type=\"rotate\" additive=\"sum\" calcMode=\"linear\" keyTimes=\"{keys}\" values=\"{}\" {r}/>",
        tr.join(";"),
        rot.join(";"),
        r = repeat()
    )
}

/// The `opacity` keyframes (discrete) of a flame that shows over `intervals` (s).
fn flashes(intervals: &[(f64, f64)], t0: f64, span: f64) -> String {
    let mut steps: Vec<(String, u8)> = vec![("0".into(), 0)];
    for &(on, off) in intervals {
        for (t, v) in [(on, 1), (off, 0)] {
            let k = key(t, t0, span);
            match steps.last_mut() {
                Some(last) if last.0 == k => last.1 = v,
                _ => steps.push((k, v)),
            }
        }
    }
    let keys: Vec<&str> = steps.iter().map(|s| s.0.as_str()).collect();
    let values: Vec<String> = steps.iter().map(|s| s.1.to_string()).collect();
    format!(
        "<animate attributeName=\"opacity\" calcMode=\"discrete\" keyTimes=\"{}\" values=\"{}\" {}/>",
        keys.join(";"),
        values.join(";"),
        repeat()
    )
}

/// The animation of `run` as an SVG document. The body's group carries
/// `data-keyframe-span="t0 t1"`: the run times (s) that key times 0 and 1 stand for.
pub fn animation(run: &PlanarRun) -> String {
    let rows = &run.trajectory.rows;
    let nr = run.setup.plant.robot_count();
    let frames = keyframe_rows(rows.len());
    let (t0, t1) = match (frames.first(), frames.last()) {
        (Some(&a), Some(&b)) => (rows[a][0], rows[b][0]),
        _ => (0.0, 0.0),
    };
    let span = t1 - t0;
    let keys: Vec<String> = frames.iter().map(|&i| key(rows[i][0], t0, span)).collect();
    let keys = keys.join(";");
    let mut pts = Vec::new();
    for &i in &frames {
        let poses: Vec<[f64; 3]> = (0..=nr).map(|b| run.pose(&rows[i], b)).collect();
        pts.extend(extent(run, &poses, false));
    }
    let (x, y) = bounds(pts, 0.3);
    let mut c = Canvas::map(
        MAP_SIZE.0,
        (340, MAP_SIZE.1 + 40),
        x,
        y,
        [64.0, 16.0, 34.0, 82.0],
    );
    c.title(&format!(
        "{}: {} s of motion in {} s, looping",
        run.scenario.name,
        crate::plot::tick(span),
        n(LOOP_SECONDS)
    ));
    c.axes("x (m)", "y (m)", None);
    let mut s = format!("<g transform=\"{}\">", c.data_transform());
    // The body's reference path, still.
    let reference: Vec<[f64; 2]> = frames
        .iter()
        .map(|&i| {
            let d = run.model.desired_at(rows[i][0], &[]);
            [d[0], d[1]]
        })
        .collect();
    s += &shapes::polyline(&reference, &Style::stroke("#999", 1.0).dashed(), "");
    let _ = write!(
        s,
        "<g class=\"body-motion\" data-keyframe-span=\"{t0} {t1}\">{}{}</g>",
        motion(run, &frames, &keys, 0),
        drawing::body(run, 0.8)
    );
    for j in 0..nr {
        // The arm: from the grasp point to the robot's centre, both ends keyframed.
        let (mut x1, mut y1, mut x2, mut y2) = (vec![], vec![], vec![], vec![]);
        for &i in &frames {
            let g = drawing::grasp_at(run, run.pose(&rows[i], 0), j);
            let p = run.pose(&rows[i], j + 1);
            x1.push(n(g[0]));
            y1.push(n(g[1]));
            x2.push(n(p[0]));
            y2.push(n(p[1]));
        }
        let _ = write!(
            s,
            "<line stroke=\"{}\" stroke-width=\"3\" vector-effect=\"non-scaling-stroke\">",
            drawing::BODY
        );
        for (attr, v) in [("x1", &x1), ("y1", &y1), ("x2", &x2), ("y2", &y2)] {
            let _ = write!(
                s,
                "<animate attributeName=\"{attr}\" calcMode=\"linear\" keyTimes=\"{keys}\" values=\"{}\" {}/>",
                v.join(";"),
                repeat()
            );
        }
        s.push_str("</line>");
        let _ = write!(
            s,
            "<g class=\"robot-motion\" data-robot=\"robot{}\">{}",
            j + 1,
            motion(run, &frames, &keys, j + 1)
        );
        let radius = run.setup.plant.robots[j].footprint_radius;
        for &k in &run.model.enabled()[j] {
            let m = &run.setup.thrusters[j].mounts[k];
            let name = actuator(j, k);
            let _ = write!(
                s,
                "<g class=\"flame\" data-actuator=\"{name}\" opacity=\"0\">{}{}</g>",
                flashes(&on_intervals(&run.events, &name, run.t_end()), t0, span),
                shapes::polygon(&drawing::flame(m, radius), &Style::fill(FLAME, 0.95), "")
            );
        }
        s += &drawing::robot(run, j);
        s.push_str("</g>");
    }
    s.push_str("</g>");
    c.push(&s);
    // The clock: a bar that fills over one loop.
    let [l, _, r, b] = c.area();
    let y = b + 30.0;
    let mut s = shapes::rect([l, y], [r, y + 8.0], &Style::stroke("#888", 1.0), "");
    let _ = write!(
        s,
        "<rect x=\"{}\" y=\"{}\" width=\"0\" height=\"8\" fill=\"#888\"><animate attributeName=\"width\" from=\"0\" to=\"{}\" {}/></rect>",
        n(l),
        n(y),
        n(r - l),
        repeat()
    );
    s += &text(
        [l, y + 22.0],
        &format!("t = {} s", crate::plot::tick(t0)),
        12.0,
        Anchor::Start,
        "#444",
    );
    s += &text(
        [r, y + 22.0],
        &format!("{} s", crate::plot::tick(t1)),
        12.0,
        Anchor::End,
        "#444",
    );
    c.push(&s);
    c.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keyframes_are_spread_evenly_and_keep_both_ends() {
        assert_eq!(keyframe_rows(3), vec![0, 1, 2]);
        let k = keyframe_rows(1001);
        assert_eq!(k.len(), FRAMES);
        assert_eq!((k[0], *k.last().unwrap()), (0, 1000));
        assert!(k.windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn a_flame_shows_exactly_over_its_intervals() {
        let a = flashes(&[(0.0, 1.0), (5.0, 5.5)], 0.0, 10.0);
        assert!(a.contains("keyTimes=\"0;0.1;0.5;0.55\""), "{a}");
        assert!(a.contains("values=\"1;0;1;0\""), "{a}");
    }
}
