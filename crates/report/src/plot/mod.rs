//! Line plots as SVG strings (plotters' SVG backend; no fonts needed: text stays `<text>`).
//!
//! A [`Panel`] holds several [`Series`] (lines or step signals), horizontal reference lines and
//! axis labels with units. Series are decimated to a few points per pixel column
//! ([`decimate`]) so that a 0.1 s grid over minutes stays a small SVG.

pub mod canvas;
mod decimate;
pub mod heatmap;
mod render;
pub mod shapes;

pub use decimate::{decimate, drop_repeats};
pub use render::{color, render};

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesStyle {
    /// Straight segments between the points.
    Line,
    /// A piecewise-constant signal (thrust): the points hold both sides of each switching, so
    /// it is drawn as given, after dropping repeated values.
    Step,
    /// A dashed line (references such as `xd`).
    Dashed,
}

/// One curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// `(x, y)` points in x order.
    pub points: Vec<(f64, f64)>,
    /// Line, step or dashed.
    pub style: SeriesStyle,
    /// Palette index of its colour; `None`: its position among the panel's series. A report
    /// that shows one run in several panels gives it the same index in each.
    pub color: Option<usize>,
}

impl Series {
    /// A line series.
    pub fn line(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            name: name.into(),
            points,
            style: SeriesStyle::Line,
            color: None,
        }
    }

    /// A step series (piecewise-constant signal).
    pub fn step(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            name: name.into(),
            points,
            style: SeriesStyle::Step,
            color: None,
        }
    }

    /// A dashed series.
    pub fn dashed(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            name: name.into(),
            points,
            style: SeriesStyle::Dashed,
            color: None,
        }
    }

    /// The same series drawn in palette colour `index`.
    pub fn colored(mut self, index: usize) -> Self {
        self.color = Some(index);
        self
    }
}

/// One plot: series, reference lines, labels.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Caption above the plot.
    pub title: String,
    /// x-axis label with its unit, e.g. `t (s)`.
    pub x_label: String,
    /// y-axis label with its unit.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Horizontal reference lines `(y, label)`, drawn dotted (reach limits 0 and `xm`).
    pub hlines: Vec<(f64, String)>,
    /// A fixed y range `(low, high)` in the y unit, instead of the data's (a quantity that is
    /// zero to rounding is drawn against the band the rule allows, not its noise).
    pub y_range: Option<(f64, f64)>,
}

impl Panel {
    /// An empty panel with its title and axis labels.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Self::default()
        }
    }

    /// Adds a series.
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// Fixes the y range to `[low, high]`.
    pub fn y_range(mut self, low: f64, high: f64) -> Self {
        self.y_range = Some((low, high));
        self
    }

    /// Adds a horizontal reference line.
    pub fn hline(mut self, y: f64, label: &str) -> Self {
        self.hlines.push((y, label.into()));
        self
    }
}

/// Pixel size of a panel.
pub const WIDTH: u32 = 640;
/// Pixel height of a panel.
pub const HEIGHT: u32 = 300;

/// Decades (factor `10^LOG_DECADES` between the largest and smallest value) beyond which an
/// axis is logarithmic.
pub const LOG_DECADES: f64 = 2.0;

/// Whether an axis over `values` is logarithmic: every finite value is positive and the
/// largest is more than `10^LOG_DECADES` (100) times the smallest. A parameter swept as
/// `[1e-3, 1e-2, 1e-1, 1]` gets a log axis; `[0, 1e-2, 1]` (a zero) and `[1, 50]` do not.
pub fn log_axis(values: impl IntoIterator<Item = f64>) -> bool {
    let (mut lo, mut hi, mut n) = (f64::INFINITY, f64::NEG_INFINITY, 0usize);
    for v in values.into_iter().filter(|v| v.is_finite()) {
        if v <= 0.0 {
            return false;
        }
        lo = lo.min(v);
        hi = hi.max(v);
        n += 1;
    }
    n >= 2 && hi / lo > 10f64.powf(LOG_DECADES)
}

/// Compact tick labels: `0`, `0.25`, `1.5e-10`, `2e4`.
pub fn tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.1e}");
        return s.replace(".0e", "e");
    }
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_compact() {
        assert_eq!(tick(0.0), "0");
        assert_eq!(tick(0.25), "0.25");
        assert_eq!(tick(100.0), "100");
        assert_eq!(tick(1.5e-10), "1.5e-10");
        assert_eq!(tick(-2e6), "-2e6");
    }

    /// `(x, y, width, height)` of the legend's frame: the rect plotters strokes in the
    /// legend's border colour.
    fn legend_frame(svg: &str) -> (f64, f64, f64, f64) {
        let r = svg
            .split("<rect")
            .skip(1)
            .find(|r| r.to_ascii_lowercase().contains("stroke=\"#b4b4b4\""))
            .expect("a legend");
        let attr = |name: &str| -> f64 {
            let at = r.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
            r[at..].split('"').next().unwrap().parse().unwrap()
        };
        (attr("x"), attr("y"), attr("width"), attr("height"))
    }

    /// Every polyline vertex of an SVG, and points every pixel along its segments.
    fn line_samples(svg: &str) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        for p in svg.split("<polyline").skip(1) {
            let at = p.find(" points=\"").unwrap() + 9;
            let pts: Vec<(f64, f64)> = p[at..]
                .split('"')
                .next()
                .unwrap()
                .split_whitespace()
                .map(|xy| {
                    let (x, y) = xy.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect();
            for w in pts.windows(2) {
                let n = ((w[1].0 - w[0].0).hypot(w[1].1 - w[0].1).ceil() as usize).max(1);
                for k in 0..=n {
                    let t = k as f64 / n as f64;
                    out.push((
                        w[0].0 + t * (w[1].0 - w[0].0),
                        w[0].1 + t * (w[1].1 - w[0].1),
                    ));
                }
            }
        }
        out
    }

    /// A diagonal from lower left to upper right and a thrust that is 0 along the bottom but
    /// for one pulse: only the upper left corner is empty, and the legend goes there, covering
    /// no sample of any line.
    #[test]
    fn the_legend_takes_the_emptiest_corner() {
        let diag: Vec<(f64, f64)> = (0..=100).map(|i| (i as f64, i as f64)).collect();
        let step = vec![
            (0.0, 0.0),
            (50.0, 0.0),
            (50.0, 10.0),
            (51.0, 10.0),
            (51.0, 0.0),
            (100.0, 0.0),
        ];
        let p = Panel::new("t", "t (s)", "y")
            .with(Series::line("diagonal line", diag))
            .with(Series::step("thrust", step));
        let svg = render(&p);
        let (x, y, w, h) = legend_frame(&svg);
        let lines = line_samples(&svg);
        assert!(lines.len() > 500);
        let inside: Vec<&(f64, f64)> = lines
            .iter()
            .filter(|(px, py)| *px >= x && *px <= x + w && *py >= y && *py <= y + h)
            .collect();
        // The legend's own sample lines (18 px each) are the only lines inside its frame.
        assert!(
            inside.len() <= 2 * 19,
            "{} samples under the legend",
            inside.len()
        );
        assert!(
            x < f64::from(WIDTH) / 2.0 && y < f64::from(HEIGHT) / 2.0,
            "upper left: {x}, {y}"
        );
    }

    #[test]
    fn a_panel_renders_to_a_small_svg_with_its_labels() {
        let pts: Vec<(f64, f64)> = (0..100_000)
            .map(|i| (i as f64 * 0.001, (i as f64 * 0.001).sin()))
            .collect();
        let thrust: Vec<(f64, f64)> = (0..1000)
            .flat_map(|i| {
                let t = i as f64 * 0.1;
                let u = if i % 20 < 3 { 50.0 } else { 0.0 };
                [(t, u), (t + 0.1, u)]
            })
            .collect();
        let p = Panel::new("Response", "t (s)", "x (m)")
            .with(Series::line("x0", pts))
            .with(Series::step("u1", thrust))
            .hline(0.0, "0")
            .hline(3.0, "reach");
        let svg = render(&p);
        assert!(svg.starts_with("<svg"), "{}", &svg[..100.min(svg.len())]);
        assert!(svg.contains("t (s)") && svg.contains("x (m)") && svg.contains("Response"));
        assert!(svg.contains("\nx0\n") && svg.contains("\nu1\n"), "legend");
        assert!(svg.len() < 120_000, "{} bytes", svg.len());
    }
}
