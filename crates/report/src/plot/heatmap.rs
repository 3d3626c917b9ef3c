//! A heatmap of a two-parameter grid as SVG, laid out by hand (no plotters): column `i` is the
//! `i`-th value of the first parameter from the left, row `j` the `j`-th value of the second
//! from the bottom, so that every cell's place follows from [`HeatmapLayout::cell`] alone.
//! Colours run from dark purple (smallest) to yellow (largest) along viridis; the colour scale
//! is logarithmic when the values span more than two decades (the rule of the sweep plots'
//! axes). A cell with no value (an invalid run) is light grey.

use std::fmt::Write as _;

use super::log_axis;
use crate::doc::escape;

/// Pixel width of a heatmap.
pub const WIDTH: u32 = 560;
/// Pixel height of a heatmap.
pub const HEIGHT: u32 = 380;

/// Where the cells go: the plotting rectangle, in px from the top left.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeatmapLayout {
    /// Left edge of the first column.
    pub left: f64,
    /// Top edge of the last row.
    pub top: f64,
    /// Right edge of the last column.
    pub right: f64,
    /// Bottom edge of the first row.
    pub bottom: f64,
}

/// The layout of every heatmap: room left for the row labels, below for the column labels,
/// right for the colour bar.
pub const LAYOUT: HeatmapLayout = HeatmapLayout {
    left: 96.0,
    top: 36.0,
    right: WIDTH as f64 - 120.0,
    bottom: HEIGHT as f64 - 56.0,
};

impl HeatmapLayout {
    /// Cell `(i, j)` of an `nx` by `ny` grid: `(x, y, width, height)` in px, `x, y` its top
    /// left corner. Column 0 is at the left, row 0 at the bottom.
    pub fn cell(&self, i: usize, j: usize, nx: usize, ny: usize) -> (f64, f64, f64, f64) {
        let w = (self.right - self.left) / nx.max(1) as f64;
        let h = (self.bottom - self.top) / ny.max(1) as f64;
        (
            self.left + i as f64 * w,
            self.bottom - (j + 1) as f64 * h,
            w,
            h,
        )
    }
}

/// Viridis at 0, 1/4, 1/2, 3/4 and 1.
const VIRIDIS: [(f64, f64, f64); 5] = [
    (68.0, 1.0, 84.0),
    (59.0, 82.0, 139.0),
    (33.0, 145.0, 140.0),
    (94.0, 201.0, 98.0),
    (253.0, 231.0, 37.0),
];

/// The colour at `t` in [0, 1] (linear between the viridis anchors), as `#rrggbb`.
pub fn color(t: f64) -> String {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.5
    };
    let s = t * 4.0;
    let k = (s.floor() as usize).min(3);
    let f = s - k as f64;
    let (a, b) = (VIRIDIS[k], VIRIDIS[k + 1]);
    let c = |x: f64, y: f64| (x + (y - x) * f).round() as u8;
    format!("#{:02x}{:02x}{:02x}", c(a.0, b.0), c(a.1, b.1), c(a.2, b.2))
}

/// The grid's values to colour positions: `t(v)` in [0, 1], linear or in `log10 v`.
struct Scale {
    log: bool,
    lo: f64,
    hi: f64,
}

impl Scale {
    fn of(values: &[f64]) -> Option<Self> {
        let log = log_axis(values.iter().copied());
        let f = |v: f64| if log { v.log10() } else { v };
        let (lo, hi) = values
            .iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(f(v)), b.max(f(v)))
            });
        (lo <= hi).then_some(Self { log, lo, hi })
    }
    fn t(&self, v: f64) -> f64 {
        let x = if self.log { v.log10() } else { v };
        if self.hi > self.lo {
            (x - self.lo) / (self.hi - self.lo)
        } else {
            0.5
        }
    }
    fn value(&self, t: f64) -> f64 {
        let x = self.lo + t * (self.hi - self.lo);
        if self.log {
            10f64.powf(x)
        } else {
            x
        }
    }
}

/// A heatmap: columns `xs` (first parameter, left to right), rows `ys` (second parameter,
/// bottom to top), `value(i, j)` the metric at column `i`, row `j` (`None`: no value).
/// `label` prints a value in the cells, their tooltips and the colour bar.
#[allow(clippy::too_many_arguments)]
pub fn heatmap(
    title: &str,
    x_label: &str,
    y_label: &str,
    value_label: &str,
    xs: &[String],
    ys: &[String],
    value: &dyn Fn(usize, usize) -> Option<f64>,
    label: &dyn Fn(f64) -> String,
) -> String {
    let (nx, ny) = (xs.len(), ys.len());
    let values: Vec<f64> = (0..ny)
        .flat_map(|j| (0..nx).map(move |i| (i, j)))
        .filter_map(|(i, j)| value(i, j))
        .collect();
    if nx == 0 || ny == 0 {
        return String::new();
    }
    let scale = Scale::of(&values);
    let l = LAYOUT;
    let mut s = String::new();
    let _ = write!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{WIDTH}\" height=\"{HEIGHT}\" viewBox=\"0 0 {WIDTH} {HEIGHT}\" font-family=\"sans-serif\">\n<rect width=\"{WIDTH}\" height=\"{HEIGHT}\" fill=\"#ffffff\"/>\n<text x=\"{}\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">{}</text>\n",
        WIDTH / 2,
        escape(title)
    );
    for (j, yv) in ys.iter().enumerate() {
        for (i, xv) in xs.iter().enumerate() {
            let (x, y, w, h) = l.cell(i, j, nx, ny);
            let v = value(i, j);
            let t = v.zip(scale.as_ref()).map(|(v, sc)| sc.t(v));
            let fill = t.map_or("#dddddd".to_owned(), color);
            let text = v.map_or("no value".to_owned(), label);
            let _ = writeln!(
                s,
                "<rect class=\"cell\" x=\"{x:.2}\" y=\"{y:.2}\" width=\"{w:.2}\" height=\"{h:.2}\" fill=\"{fill}\" stroke=\"#ffffff\" stroke-width=\"0.5\"><title>{} = {}, {} = {}: {}</title></rect>",
                escape(x_label),
                escape(xv),
                escape(y_label),
                escape(yv),
                escape(&text)
            );
            if w >= 44.0 && h >= 16.0 {
                let ink = if t.is_some_and(|t| t > 0.6) {
                    "#000000"
                } else {
                    "#ffffff"
                };
                let ink = if t.is_none() { "#555555" } else { ink };
                let _ = writeln!(
                    s,
                    "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"middle\" font-size=\"10\" fill=\"{ink}\">{}</text>",
                    x + w / 2.0,
                    y + h / 2.0 + 3.5,
                    escape(&v.map_or("-".to_owned(), label))
                );
            }
        }
    }
    // Column labels every `step` columns so that they do not overlap (about 48 px each).
    let (_, _, cw, ch) = l.cell(0, 0, nx, ny);
    let xstep = (48.0 / cw).ceil().max(1.0) as usize;
    for (i, xv) in xs.iter().enumerate().step_by(xstep) {
        let (x, _, w, _) = l.cell(i, 0, nx, ny);
        let _ = writeln!(
            s,
            "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"middle\" font-size=\"11\">{}</text>",
            x + w / 2.0,
            l.bottom + 15.0,
            escape(xv)
        );
    }
    let ystep = (14.0 / ch).ceil().max(1.0) as usize;
    for (j, yv) in ys.iter().enumerate().step_by(ystep) {
        let (_, y, _, h) = l.cell(0, j, nx, ny);
        let _ = writeln!(
            s,
            "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"end\" font-size=\"11\">{}</text>",
            l.left - 6.0,
            y + h / 2.0 + 4.0,
            escape(yv)
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"middle\" font-size=\"13\">{}</text>",
        (l.left + l.right) / 2.0,
        l.bottom + 38.0,
        escape(x_label)
    );
    let (yx, yy) = (16.0, (l.top + l.bottom) / 2.0);
    let _ = writeln!(
        s,
        "<text x=\"{yx}\" y=\"{yy:.2}\" text-anchor=\"middle\" font-size=\"13\" transform=\"rotate(-90, {yx}, {yy:.2})\">{}</text>",
        escape(y_label)
    );
    if let Some(sc) = &scale {
        colour_bar(&mut s, sc, value_label, label);
    }
    s.push_str("</svg>\n");
    s
}

/// The colour bar right of the cells: 40 strips from the smallest value (bottom) to the
/// largest (top), labelled at both ends and the middle.
fn colour_bar(s: &mut String, sc: &Scale, value_label: &str, label: &dyn Fn(f64) -> String) {
    let l = LAYOUT;
    let (x, w) = (l.right + 16.0, 14.0);
    let n = 40;
    let h = (l.bottom - l.top) / n as f64;
    for k in 0..n {
        let t = (k as f64 + 0.5) / n as f64;
        let _ = writeln!(
            s,
            "<rect x=\"{x:.2}\" y=\"{:.2}\" width=\"{w}\" height=\"{:.2}\" fill=\"{}\"/>",
            l.bottom - (k + 1) as f64 * h,
            h + 0.3,
            color(t)
        );
    }
    let ends: &[f64] = if sc.hi > sc.lo {
        &[0.0, 0.5, 1.0]
    } else {
        &[0.5]
    };
    for &t in ends {
        let _ = writeln!(
            s,
            "<text x=\"{:.2}\" y=\"{:.2}\" font-size=\"10\">{}</text>",
            x + w + 4.0,
            l.bottom - t * (l.bottom - l.top) + 3.5,
            escape(&label(sc.value(t)))
        );
    }
    let (cx, cy) = (WIDTH as f64 - 8.0, (l.top + l.bottom) / 2.0);
    let _ = writeln!(
        s,
        "<text x=\"{cx}\" y=\"{cy:.2}\" text-anchor=\"middle\" font-size=\"11\" transform=\"rotate(-90, {cx}, {cy:.2})\">{}{}</text>",
        escape(value_label),
        if sc.log { " (log colour scale)" } else { "" }
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Cell {
        x: f64,
        y: f64,
        w: f64,
        h: f64,
        fill: String,
        title: String,
    }

    fn cells(svg: &str) -> Vec<Cell> {
        svg.split("<rect class=\"cell\"")
            .skip(1)
            .map(|c| {
                let attr = |name: &str| -> String {
                    let at = c.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
                    c[at..].split('"').next().unwrap().to_owned()
                };
                let f = |name: &str| attr(name).parse::<f64>().unwrap();
                let t0 = c.find("<title>").unwrap() + 7;
                Cell {
                    x: f("x"),
                    y: f("y"),
                    w: f("width"),
                    h: f("height"),
                    fill: attr("fill"),
                    title: c[t0..c.find("</title>").unwrap()].to_owned(),
                }
            })
            .collect()
    }

    /// A 3 by 2 grid of `v = 10 i + j`: column i from the left, row j from the bottom, the
    /// smallest value dark purple, the largest yellow, the cells tiling the plotting area.
    #[test]
    fn cells_are_placed_by_column_and_row() {
        let xs: Vec<String> = ["0.5", "1", "1.5"].map(String::from).to_vec();
        let ys: Vec<String> = ["10", "20"].map(String::from).to_vec();
        let svg = heatmap(
            "t",
            "K",
            "kp",
            "e",
            &xs,
            &ys,
            &|i, j| Some((10 * i + j) as f64),
            &|v| format!("{v}"),
        );
        let c = cells(&svg);
        assert_eq!(c.len(), 6);
        let (pw, ph) = (LAYOUT.right - LAYOUT.left, LAYOUT.bottom - LAYOUT.top);
        for cell in &c {
            // The title names the cell's parameters and value; the geometry must agree.
            let (i, j) = (
                xs.iter()
                    .position(|x| cell.title.contains(&format!("K = {x},")))
                    .unwrap(),
                ys.iter()
                    .position(|y| cell.title.contains(&format!("kp = {y}:")))
                    .unwrap(),
            );
            assert!(
                cell.title.ends_with(&format!(": {}", 10 * i + j)),
                "{}",
                cell.title
            );
            assert!((cell.x - (LAYOUT.left + i as f64 * pw / 3.0)).abs() < 0.01);
            assert!((cell.y - (LAYOUT.bottom - (j + 1) as f64 * ph / 2.0)).abs() < 0.01);
            assert!((cell.w - pw / 3.0).abs() < 0.01 && (cell.h - ph / 2.0).abs() < 0.01);
        }
        let fill = |v: &str| {
            c.iter()
                .find(|x| x.title.ends_with(&format!(": {v}")))
                .unwrap()
                .fill
                .clone()
        };
        assert_eq!(fill("0"), "#440154");
        assert_eq!(fill("21"), "#fde725");
        // Row 1 lies above row 0, column 2 right of column 0.
        let at = |v: &str| {
            c.iter()
                .find(|x| x.title.ends_with(&format!(": {v}")))
                .unwrap()
        };
        assert!(at("1").y < at("0").y && at("20").x > at("0").x);
    }

    #[test]
    fn a_missing_cell_is_grey_and_a_log_scale_is_said() {
        let xs: Vec<String> = ["a", "b"].map(String::from).to_vec();
        let ys: Vec<String> = vec!["c".into()];
        let svg = heatmap(
            "t",
            "p",
            "q",
            "err",
            &xs,
            &ys,
            &|i, _| (i == 0).then_some(1.0),
            &|v| format!("{v}"),
        );
        let c = cells(&svg);
        assert_eq!(c[1].fill, "#dddddd");
        assert!(c[1].title.ends_with("no value"));
        let log = heatmap(
            "t",
            "p",
            "q",
            "err",
            &xs,
            &ys,
            &|i, _| Some(if i == 0 { 1e-6 } else { 1.0 }),
            &|v| format!("{v}"),
        );
        assert!(log.contains("(log colour scale)"));
        assert!(!svg.contains("(log colour scale)"));
    }

    #[test]
    fn colours_follow_viridis() {
        assert_eq!(color(0.0), "#440154");
        assert_eq!(color(0.5), "#21918c");
        assert_eq!(color(1.0), "#fde725");
        assert_eq!(color(2.0), "#fde725");
    }
}
