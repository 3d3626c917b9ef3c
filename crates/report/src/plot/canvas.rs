//! A picture in data coordinates: a plotting area mapped onto pixels (optionally with equal
//! scales, for maps in metres), a frame with ticks and labels, and the elements of
//! [`super::shapes`] placed in data or pixel coordinates.

use std::fmt::Write as _;

use super::shapes::{self, n, text, Anchor, Style};
use super::tick;

/// Room around the plotting area (px): left, right, top, bottom.
const MARGIN: [f64; 4] = [64.0, 16.0, 34.0, 42.0];

/// A picture under construction.
#[derive(Debug, Clone, PartialEq)]
pub struct Canvas {
    width: f64,
    height: f64,
    x: (f64, f64),
    y: (f64, f64),
    margin: [f64; 4],
    body: String,
}

/// About `count` round tick values covering `[lo, hi]`: steps of 1, 2 or 5 times a power of ten.
pub fn nice_ticks(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / count.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    // A bound that is a multiple of the step up to rounding is a tick.
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// The height (px) of a map `width` px wide with `margin` that shows `x` and `y` at equal
/// scales without widening `y`, kept within `[min_height, max_height]`: a long, flat path gets
/// a flat picture.
pub fn map_height(
    width: u32,
    (min_height, max_height): (u32, u32),
    x: (f64, f64),
    y: (f64, f64),
    margin: [f64; 4],
) -> u32 {
    let aw = f64::from(width) - margin[0] - margin[1];
    let ratio = (y.1 - y.0) / (x.1 - x.0);
    let h = if ratio.is_finite() && ratio > 0.0 {
        aw * ratio + margin[2] + margin[3]
    } else {
        f64::from(max_height)
    };
    (h.ceil() as u32).clamp(min_height, max_height)
}

impl Canvas {
    /// An equal-scale map `width` px wide showing `x` and `y`, its height from
    /// [`map_height`] within `heights` (px).
    pub fn map(
        width: u32,
        heights: (u32, u32),
        x: (f64, f64),
        y: (f64, f64),
        margin: [f64; 4],
    ) -> Self {
        let h = map_height(width, heights, x, y, margin);
        Self::with_margin(width, h, x, y, true, margin)
    }

    /// The default margins (px: left, right, top, bottom).
    pub const MARGIN: [f64; 4] = MARGIN;

    /// A `width` x `height` px picture whose plotting area shows `x` and `y` (data units).
    /// With `equal`, the shorter range is widened about its centre so that one data unit is
    /// as many pixels along both axes (a map).
    pub fn new(width: u32, height: u32, x: (f64, f64), y: (f64, f64), equal: bool) -> Self {
        Self::with_margin(width, height, x, y, equal, MARGIN)
    }

    /// [`Canvas::new`] with its own margins (px: left, right, top, bottom).
    pub fn with_margin(
        width: u32,
        height: u32,
        x: (f64, f64),
        y: (f64, f64),
        equal: bool,
        margin: [f64; 4],
    ) -> Self {
        let widen = |r: (f64, f64)| {
            if r.1 > r.0 && r.0.is_finite() && r.1.is_finite() {
                r
            } else {
                let c = if r.0.is_finite() { r.0 } else { 0.0 };
                (c - 0.5, c + 0.5)
            }
        };
        let (mut x, mut y) = (widen(x), widen(y));
        let (w, h) = (f64::from(width), f64::from(height));
        if equal {
            let aw = w - margin[0] - margin[1];
            let ah = h - margin[2] - margin[3];
            let s = (aw / (x.1 - x.0)).min(ah / (y.1 - y.0));
            let grow = |r: (f64, f64), px: f64| {
                let c = 0.5 * (r.0 + r.1);
                let half = 0.5 * px / s;
                (c - half, c + half)
            };
            x = grow(x, aw);
            y = grow(y, ah);
        }
        Self {
            width: w,
            height: h,
            x,
            y,
            margin,
            body: String::new(),
        }
    }

    /// Pixels per data unit along x and along y.
    pub fn scale(&self) -> (f64, f64) {
        (
            (self.width - self.margin[0] - self.margin[1]) / (self.x.1 - self.x.0),
            (self.height - self.margin[2] - self.margin[3]) / (self.y.1 - self.y.0),
        )
    }

    /// The pixel position of the data point `p` (y grows upwards in data, downwards in px).
    pub fn px(&self, p: [f64; 2]) -> [f64; 2] {
        let (sx, sy) = self.scale();
        [
            self.margin[0] + (p[0] - self.x.0) * sx,
            self.height - self.margin[3] - (p[1] - self.y.0) * sy,
        ]
    }

    /// The `transform` attribute value that maps data coordinates to pixels, for a group
    /// whose elements are given in data units (strokes then need
    /// `vector-effect="non-scaling-stroke"`, which every [`Style`] sets).
    pub fn data_transform(&self) -> String {
        let (sx, sy) = self.scale();
        let o = self.px([0.0, 0.0]);
        format!("matrix({} 0 0 {} {} {})", n(sx), n(-sy), n(o[0]), n(o[1]))
    }

    /// The plotting area in px: left, top, right, bottom.
    pub fn area(&self) -> [f64; 4] {
        [
            self.margin[0],
            self.margin[2],
            self.width - self.margin[1],
            self.height - self.margin[3],
        ]
    }

    /// Appends raw SVG.
    pub fn push(&mut self, svg: &str) {
        self.body.push_str(svg);
        self.body.push('\n');
    }

    /// The title above the plotting area.
    pub fn title(&mut self, title: &str) {
        let t = text(
            [0.5 * self.width, 22.0],
            title,
            17.0,
            Anchor::Middle,
            "#222",
        );
        self.push(&t);
    }

    /// A frame around the plotting area with a light grid, ticks and labels on both axes
    /// (`y_ticks`: fixed labelled rows instead of numbers, for a raster).
    pub fn axes(&mut self, x_label: &str, y_label: &str, y_ticks: Option<&[(f64, String)]>) {
        let [l, t, r, b] = self.area();
        let grid = Style::stroke("#e6e6e6", 1.0);
        let mut s = String::new();
        for v in nice_ticks(self.x.0, self.x.1, 8) {
            let p = self.px([v, self.y.0])[0];
            s += &shapes::line([p, t], [p, b], &grid, "");
            s += &text([p, b + 16.0], &tick(v), 13.0, Anchor::Middle, "#444");
        }
        let rows: Vec<(f64, String)> = match y_ticks {
            Some(rows) => rows.to_vec(),
            None => nice_ticks(self.y.0, self.y.1, 6)
                .into_iter()
                .map(|v| (v, tick(v)))
                .collect(),
        };
        for (v, label) in rows {
            let p = self.px([self.x.0, v])[1];
            s += &shapes::line([l, p], [r, p], &grid, "");
            s += &text([l - 5.0, p + 4.0], &label, 13.0, Anchor::End, "#444");
        }
        s += &shapes::rect([l, t], [r, b], &Style::stroke("#888", 1.0), "");
        s += &text(
            [0.5 * (l + r), self.height - 6.0],
            x_label,
            14.0,
            Anchor::Middle,
            "#222",
        );
        let _ = write!(
            s,
            "<text x=\"14\" y=\"{}\" font-family=\"sans-serif\" font-size=\"14\" text-anchor=\"middle\" fill=\"#222\" transform=\"rotate(-90 14 {})\">{}</text>",
            n(0.5 * (t + b)),
            n(0.5 * (t + b)),
            crate::doc::escape(y_label)
        );
        self.push(&s);
    }

    /// The SVG document: a white background, then everything pushed, clipped to nothing
    /// (elements may draw into the margins).
    pub fn finish(self) -> String {
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n<rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n{}</svg>\n",
            self.body,
            w = n(self.width),
            h = n(self.height)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        assert_eq!(
            nice_ticks(0.0, 10.0, 5),
            vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]
        );
        // (1.2 + 0.37) / 6 = 0.26: the next round step is 0.5.
        assert_eq!(nice_ticks(-0.37, 1.2, 6), vec![0.0, 0.5, 1.0]);
        let t = nice_ticks(-0.37, 1.2, 8);
        let want = [-0.2, 0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2];
        assert_eq!(t.len(), want.len(), "{t:?}");
        assert!(
            t.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12),
            "{t:?}"
        );
    }

    #[test]
    fn an_equal_canvas_has_one_scale_and_maps_corners_to_the_area() {
        let c = Canvas::new(640, 480, (0.0, 10.0), (0.0, 1.0), true);
        let (sx, sy) = c.scale();
        assert!((sx - sy).abs() < 1e-12, "{sx} {sy}");
        let [l, _, r, b] = c.area();
        let p = c.px([0.0, 0.5]);
        assert!((p[0] - l).abs() < 1e-9);
        assert!((c.px([10.0, 0.5])[0] - r).abs() < 1e-9);
        // y = 0.5 is the centre of the widened y range.
        assert!((p[1] - (b - 0.5 * (b - c.area()[1]))).abs() < 1e-9);
    }
}
