//! SVG elements for pictures that are not line plots: polygons, circles, arrows, sectors,
//! crosses, rectangles and text, as element strings.
//!
//! Coordinates are in whatever frame the element is placed in: pixels for a flat picture, or
//! metres inside a group whose `transform` maps a body's frame to pixels (a [`Style`] then
//! keeps its stroke width in pixels with `vector-effect="non-scaling-stroke"`). Numbers are
//! written with at most four decimals, so the same input gives the same bytes.

use std::fmt::Write as _;

/// A number for an SVG attribute: at most four decimals, trailing zeros dropped, `-0` as `0`.
pub fn n(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

/// How an element is stroked and filled.
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    /// Stroke colour (`none` for no outline).
    pub stroke: String,
    /// Fill colour (`none` for no fill).
    pub fill: String,
    /// Stroke width (px).
    pub width: f64,
    /// Opacity of the fill, in `[0, 1]`.
    pub fill_opacity: f64,
    /// Dashed outline.
    pub dashed: bool,
}

impl Style {
    /// An outline of `width` px in `color`, no fill.
    pub fn stroke(color: &str, width: f64) -> Self {
        Self {
            stroke: color.into(),
            fill: "none".into(),
            width,
            fill_opacity: 1.0,
            dashed: false,
        }
    }

    /// A fill in `color` at `opacity`, no outline.
    pub fn fill(color: &str, opacity: f64) -> Self {
        Self {
            stroke: "none".into(),
            fill: color.into(),
            width: 0.0,
            fill_opacity: opacity,
            dashed: false,
        }
    }

    /// The same style, also filled in `color` at `opacity`.
    pub fn filled(mut self, color: &str, opacity: f64) -> Self {
        self.fill = color.into();
        self.fill_opacity = opacity;
        self
    }

    /// The same style, dashed.
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }

    fn attrs(&self) -> String {
        let mut s = format!(" stroke=\"{}\" fill=\"{}\"", self.stroke, self.fill);
        if self.stroke != "none" {
            let _ = write!(
                s,
                " stroke-width=\"{}\" vector-effect=\"non-scaling-stroke\" stroke-linejoin=\"round\"",
                n(self.width)
            );
        }
        if self.fill != "none" && self.fill_opacity < 1.0 {
            let _ = write!(s, " fill-opacity=\"{}\"", n(self.fill_opacity));
        }
        if self.dashed {
            s.push_str(" stroke-dasharray=\"6 4\"");
        }
        s
    }
}

fn points(pts: &[[f64; 2]]) -> String {
    pts.iter()
        .map(|p| format!("{},{}", n(p[0]), n(p[1])))
        .collect::<Vec<_>>()
        .join(" ")
}

/// A closed polygon through `pts`; `extra` is inserted verbatim as further attributes
/// (e.g. ` class="body"`).
pub fn polygon(pts: &[[f64; 2]], style: &Style, extra: &str) -> String {
    format!(
        "<polygon points=\"{}\"{}{extra}/>",
        points(pts),
        style.attrs()
    )
}

/// An open polyline through `pts`.
pub fn polyline(pts: &[[f64; 2]], style: &Style, extra: &str) -> String {
    format!(
        "<polyline points=\"{}\"{}{extra}/>",
        points(pts),
        style.attrs()
    )
}

/// A circle of radius `r` about `c`.
pub fn circle(c: [f64; 2], r: f64, style: &Style, extra: &str) -> String {
    format!(
        "<circle cx=\"{}\" cy=\"{}\" r=\"{}\"{}{extra}/>",
        n(c[0]),
        n(c[1]),
        n(r),
        style.attrs()
    )
}

/// A segment from `a` to `b`.
pub fn line(a: [f64; 2], b: [f64; 2], style: &Style, extra: &str) -> String {
    format!(
        "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\"{}{extra}/>",
        n(a[0]),
        n(a[1]),
        n(b[0]),
        n(b[1]),
        style.attrs()
    )
}

/// The triangle of an arrow head at `tip` pointing along the unit vector `u`, `len` long and
/// `len` wide (in the frame's units).
pub fn arrow_head(tip: [f64; 2], u: [f64; 2], len: f64) -> [[f64; 2]; 3] {
    let back = [tip[0] - len * u[0], tip[1] - len * u[1]];
    let side = [-u[1] * 0.5 * len, u[0] * 0.5 * len];
    [
        tip,
        [back[0] + side[0], back[1] + side[1]],
        [back[0] - side[0], back[1] - side[1]],
    ]
}

/// An arrow from `tail` to `tip` with a head `head` long, as a group carrying `extra`.
pub fn arrow(tail: [f64; 2], tip: [f64; 2], head: f64, style: &Style, extra: &str) -> String {
    let (dx, dy) = (tip[0] - tail[0], tip[1] - tail[1]);
    let len = dx.hypot(dy);
    let u = if len > 0.0 {
        [dx / len, dy / len]
    } else {
        [1.0, 0.0]
    };
    let head_style = Style::fill(&style.stroke, 1.0);
    format!(
        "<g{extra}>{}{}</g>",
        line(tail, tip, style, ""),
        polygon(&arrow_head(tip, u, head.min(len)), &head_style, "")
    )
}

/// The corners of a circular sector with apex `apex`, axis along the unit vector `axis`,
/// half-angle `half` (rad) and radius `length`: the apex, then the arc in 16 pieces.
pub fn sector_points(apex: [f64; 2], axis: [f64; 2], half: f64, length: f64) -> Vec<[f64; 2]> {
    let a0 = axis[1].atan2(axis[0]);
    let mut pts = vec![apex];
    for k in 0..=16 {
        let a = a0 - half + 2.0 * half * f64::from(k) / 16.0;
        pts.push([apex[0] + length * a.cos(), apex[1] + length * a.sin()]);
    }
    pts
}

/// A circular sector (a plume cone in the plane), see [`sector_points`].
pub fn sector(
    apex: [f64; 2],
    axis: [f64; 2],
    half: f64,
    length: f64,
    style: &Style,
    extra: &str,
) -> String {
    polygon(&sector_points(apex, axis, half, length), style, extra)
}

/// A cross (two diagonals) of half-size `h` about `c`, as a group carrying `extra`.
pub fn cross(c: [f64; 2], h: f64, style: &Style, extra: &str) -> String {
    format!(
        "<g{extra}>{}{}</g>",
        line([c[0] - h, c[1] - h], [c[0] + h, c[1] + h], style, ""),
        line([c[0] - h, c[1] + h], [c[0] + h, c[1] - h], style, "")
    )
}

/// The rectangle between the corners `a` and `b` (any order).
pub fn rect(a: [f64; 2], b: [f64; 2], style: &Style, extra: &str) -> String {
    format!(
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"{}{extra}/>",
        n(a[0].min(b[0])),
        n(a[1].min(b[1])),
        n((b[0] - a[0]).abs()),
        n((b[1] - a[1]).abs()),
        style.attrs()
    )
}

/// Where a text's anchor point sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// Text starts at the point.
    Start,
    /// Text is centred on the point.
    Middle,
    /// Text ends at the point.
    End,
}

/// Text at `p` (px: text is never placed in a flipped frame), `size` px, escaped.
pub fn text(p: [f64; 2], s: &str, size: f64, anchor: Anchor, color: &str) -> String {
    let a = match anchor {
        Anchor::Start => "start",
        Anchor::Middle => "middle",
        Anchor::End => "end",
    };
    format!(
        "<text x=\"{}\" y=\"{}\" font-family=\"sans-serif\" font-size=\"{}\" text-anchor=\"{a}\" fill=\"{color}\">{}</text>",
        n(p[0]),
        n(p[1]),
        n(size),
        crate::doc::escape(s)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_stable() {
        assert_eq!(n(1.0), "1");
        assert_eq!(n(-0.00001), "0");
        assert_eq!(n(2.123456), "2.1235");
        assert_eq!(n(-3.5), "-3.5");
    }

    #[test]
    fn a_sector_spans_twice_its_half_angle_at_its_length() {
        let half = 15f64.to_radians();
        let pts = sector_points([1.0, 2.0], [0.0, -1.0], half, 2.0);
        assert_eq!(pts[0], [1.0, 2.0]);
        for p in &pts[1..] {
            let (dx, dy) = (p[0] - 1.0, p[1] - 2.0);
            assert!((dx.hypot(dy) - 2.0).abs() < 1e-12);
            // Within the half-angle of the axis (0, -1).
            assert!((-dy / 2.0).acos() <= half + 1e-12);
        }
        let (first, last) = (pts[1], pts[17]);
        let spread = (first[0] - last[0]).hypot(first[1] - last[1]);
        assert!((spread - 2.0 * 2.0 * half.sin()).abs() < 1e-12);
    }

    #[test]
    fn an_arrow_head_points_along_its_arrow() {
        let h = arrow_head([1.0, 0.0], [1.0, 0.0], 0.2);
        assert_eq!(h[0], [1.0, 0.0]);
        assert!((h[1][0] - 0.8).abs() < 1e-12 && (h[1][1] - 0.1).abs() < 1e-12);
        assert!((h[2][1] + 0.1).abs() < 1e-12);
    }
}
