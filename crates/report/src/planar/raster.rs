//! Firing rasters: per robot one row per enabled thruster, a bar over every interval in which
//! it fired, the intervals paired from the run's `thruster_on` / `thruster_off` events.

use super::data::{on_intervals, PlanarRun};
use super::drawing::{actuator, robot_color};
use crate::plot::canvas::Canvas;
use crate::plot::shapes::{self, Style};

/// Height of one raster row (px).
const ROW: f64 = 22.0;

/// Robot `j`'s raster as an SVG document. Each bar is a `rect` of class `on` with its
/// thruster in `data-actuator` and its interval in `data-on` and `data-off` (s, the events'
/// times as written), its `x` and `width` the same interval on the time axis.
pub fn raster(run: &PlanarRun, j: usize) -> String {
    let enabled = &run.model.enabled()[j];
    let rows = enabled.len().max(1);
    let height = 34.0 + 42.0 + ROW * rows as f64;
    let t_end = run.t_end();
    let mut c = Canvas::with_margin(
        640,
        height.round() as u32,
        (0.0, t_end),
        (0.0, rows as f64),
        false,
        [84.0, 16.0, 34.0, 42.0],
    );
    c.title(&format!("robot{} firings", j + 1));
    // Row `i` (top first) spans y in [rows - 1 - i, rows - i]; its label at the centre.
    let labels: Vec<(f64, String)> = enabled
        .iter()
        .enumerate()
        .map(|(i, &k)| (rows as f64 - i as f64 - 0.5, format!("thruster{}", k + 1)))
        .collect();
    c.axes("t (s)", "", Some(&labels));
    let col = robot_color(j);
    let mut s = String::new();
    for (i, &k) in enabled.iter().enumerate() {
        let name = actuator(j, k);
        let top = rows as f64 - i as f64 - 0.15;
        let bottom = rows as f64 - i as f64 - 0.85;
        for (on, off) in on_intervals(&run.events, &name, t_end) {
            let a = c.px([on, bottom]);
            let b = c.px([off, top]);
            // A bar at least 1 px wide, so a short pulse shows.
            let b = [b[0].max(a[0] + 1.0), b[1]];
            s += &shapes::rect(
                a,
                b,
                &Style::fill(&col, 1.0),
                &format!(
                    " class=\"on\" data-actuator=\"{name}\" data-on=\"{on}\" data-off=\"{off}\""
                ),
            );
        }
    }
    if enabled.is_empty() {
        let [l, t, r, b] = c.area();
        s += &shapes::text(
            [0.5 * (l + r), 0.5 * (t + b)],
            "no enabled thruster",
            13.0,
            shapes::Anchor::Middle,
            "#444",
        );
    }
    c.push(&s);
    c.finish()
}
