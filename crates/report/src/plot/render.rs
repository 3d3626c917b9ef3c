//! Drawing a [`Panel`] with plotters.

use plotters::prelude::*;

use super::{decimate, drop_repeats, tick, Panel, SeriesStyle, HEIGHT, WIDTH};

/// Series colours (colour-blind friendly, Okabe-Ito).
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(230, 159, 0),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

/// Palette colour `index` (modulo its length) as `#rrggbb`, for pictures drawn without
/// plotters in the same colours as the plots.
pub fn color(index: usize) -> String {
    let c = PALETTE[index % PALETTE.len()];
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

/// A tick value that is zero up to rounding (relative to the axis span) prints as 0.
fn snap(v: f64, span: f64) -> f64 {
    if v.abs() < 1e-9 * span.abs() {
        0.0
    } else {
        v
    }
}

/// A generous estimate of the legend's size in px (14 px text: about 7.5 px a character,
/// 19 px a line, the marker and padding), so that the corner chosen for it is empty also where
/// plotters lays it out a little larger than estimated.
fn legend_size(panel: &Panel) -> (i32, i32) {
    let chars = panel
        .series
        .iter()
        .map(|s| s.name.chars().count())
        .max()
        .unwrap_or(0) as f64;
    (
        (44.0 + 7.5 * chars) as i32,
        12 + 19 * panel.series.len() as i32,
    )
}

/// The corner of the plotting area (`x`, `y` pixel ranges) where a legend of `size` covers
/// the fewest samples of the series (`pixels`: each series' points in px, its segments sampled
/// every 3 px, so a long flat step counts where it runs). Ties go to upper right, upper left,
/// lower right, lower left, in that order.
pub fn legend_corner(
    (x, y): (std::ops::Range<i32>, std::ops::Range<i32>),
    (w, h): (i32, i32),
    pixels: &[Vec<(i32, i32)>],
) -> SeriesLabelPosition {
    // plotters insets a corner legend by 5 px.
    let boxes = [
        (SeriesLabelPosition::UpperRight, x.end - 5 - w, y.start + 5),
        (SeriesLabelPosition::UpperLeft, x.start + 5, y.start + 5),
        (
            SeriesLabelPosition::LowerRight,
            x.end - 5 - w,
            y.end - 5 - h,
        ),
        (SeriesLabelPosition::LowerLeft, x.start + 5, y.end - 5 - h),
    ];
    let covered = |bx: i32, by: i32| -> usize {
        let inside = |px: f64, py: f64| {
            px >= f64::from(bx)
                && px <= f64::from(bx + w)
                && py >= f64::from(by)
                && py <= f64::from(by + h)
        };
        let mut n = 0;
        for pts in pixels {
            if let [only] = pts[..] {
                n += usize::from(inside(f64::from(only.0), f64::from(only.1)));
            }
            for seg in pts.windows(2) {
                let (a, b) = (seg[0], seg[1]);
                let (dx, dy) = (f64::from(b.0 - a.0), f64::from(b.1 - a.1));
                let steps = ((dx.hypot(dy) / 3.0).ceil() as usize).max(1);
                for k in 0..=steps {
                    let t = k as f64 / steps as f64;
                    n += usize::from(inside(f64::from(a.0) + t * dx, f64::from(a.1) + t * dy));
                }
            }
        }
        n
    };
    let mut best = (usize::MAX, SeriesLabelPosition::UpperRight);
    for (pos, bx, by) in boxes {
        let c = covered(bx, by);
        if c < best.0 {
            best = (c, pos);
        }
    }
    best.1
}

/// Renders `panel` as an SVG document (`<svg ...>...</svg>`).
pub fn render(panel: &Panel) -> String {
    let mut svg = String::new();
    if let Err(e) = draw(panel, &mut svg) {
        return format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{WIDTH}\" height=\"40\"><text x=\"4\" y=\"20\">plot failed: {}</text></svg>",
            crate::doc::escape(&e)
        );
    }
    svg
}

fn draw(panel: &Panel, out: &mut String) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<std::io::Error>| e.to_string();
    type Prepared<'a> = (usize, &'a super::Series, Vec<(f64, f64)>);
    let series: Vec<Prepared<'_>> = panel
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .collect();
            let pts = match s.style {
                SeriesStyle::Step => drop_repeats(&pts),
                _ => pts,
            };
            (i, s, decimate(&pts, WIDTH as usize / 4))
        })
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (_, _, pts) in &series {
        for &(x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    for &(y, _) in &panel.hlines {
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !(x0.is_finite() && x1.is_finite()) || x0 >= x1 {
        (x0, x1) = if x0.is_finite() {
            (x0, x0 + 1.0)
        } else {
            (0.0, 1.0)
        };
    }
    if !(y0.is_finite() && y1.is_finite()) {
        (y0, y1) = (-1.0, 1.0);
    }
    let span = y1 - y0;
    let pad = if span > 0.0 {
        0.06 * span
    } else {
        y0.abs().max(1.0) * 0.5
    };
    let (y0, y1) = match panel.y_range {
        Some((lo, hi)) if lo < hi => (lo, hi),
        _ => (y0 - pad, y1 + pad),
    };
    let root = SVGBackend::with_string(out, (WIDTH, HEIGHT)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(&panel.title, ("sans-serif", 19))
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .x_labels(8)
        .y_labels(6)
        .max_light_lines(2)
        .x_label_formatter(&|v| tick(snap(*v, x1 - x0)))
        .y_label_formatter(&|v| tick(snap(*v, y1 - y0)))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(err)?;
    for &(y, ref label) in &panel.hlines {
        let grey = RGBColor(120, 120, 120);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(x0, y), (x1, y)],
                4,
                4,
                grey.stroke_width(1),
            ))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(Text::new(
                label.clone(),
                (x0 + 0.01 * (x1 - x0), y),
                ("sans-serif", 13).into_font().color(&grey),
            )))
            .map_err(err)?;
    }
    // The series in pixels, for the legend's corner.
    let pixels: Vec<Vec<(i32, i32)>> = series
        .iter()
        .map(|(_, _, pts)| pts.iter().map(|p| chart.backend_coord(p)).collect())
        .collect();
    for (i, s, pts) in series {
        let color = PALETTE[s.color.unwrap_or(i) % PALETTE.len()];
        let style = color.stroke_width(if s.style == SeriesStyle::Dashed { 1 } else { 2 });
        let drawn = match s.style {
            SeriesStyle::Dashed => chart.draw_series(DashedLineSeries::new(pts, 6, 4, style)),
            _ => chart.draw_series(LineSeries::new(pts, style)),
        }
        .map_err(err)?;
        drawn.label(s.name.clone()).legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
        });
    }
    if !panel.series.is_empty() {
        let corner = legend_corner(
            chart.plotting_area().get_pixel_range(),
            legend_size(panel),
            &pixels,
        );
        chart
            .configure_series_labels()
            .position(corner)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(err)?;
    }
    root.present().map_err(err)?;
    Ok(())
}
