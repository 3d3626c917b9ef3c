//! Small SVG plots for the sweep report: histograms and scatter plots (plotters' SVG backend;
//! text is laid out with plotters' built-in estimate, so no system font is needed) and grid
//! heatmaps are in [`crate::plot::heatmap`].
//!
//! Axes are logarithmic where the values span decades ([`log_axis`]); legends sit in a margin
//! right of the plotting area, so they never cover a point.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::plot::log_axis;

/// Width of a plot (px).
pub const W: u32 = 560;
/// Height of a plot (px).
pub const H: u32 = 340;
/// Width of the legend margin right of a scatter plot's plotting area (px).
pub const LEGEND_W: u32 = 130;
const COLORS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// A linear or logarithmic axis: values are drawn at `to(v)` (`log10 v` on a log axis).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Axis {
    log: bool,
}

impl Axis {
    fn of(values: impl IntoIterator<Item = f64>) -> Self {
        Self {
            log: log_axis(values),
        }
    }
    fn to(self, v: f64) -> f64 {
        if self.log {
            v.log10()
        } else {
            v
        }
    }
    /// Tick label at plotted position `p`.
    fn label(self, p: f64) -> String {
        if self.log {
            if (p - p.round()).abs() < 1e-9 {
                format!("1e{}", p.round() as i32)
            } else {
                tick(10f64.powf(p))
            }
        } else {
            tick(p)
        }
    }
    fn desc(self, label: &str) -> String {
        if self.log {
            format!("{label} (log scale)")
        } else {
            label.to_owned()
        }
    }
    /// Tick count: one per decade on a log axis.
    fn ticks(self, lo: f64, hi: f64) -> usize {
        if self.log {
            ((hi - lo).ceil() as usize + 1).clamp(2, 10)
        } else {
            6
        }
    }
}

fn bounds(v: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if lo > hi {
        return None;
    }
    if lo == hi {
        let pad = if lo == 0.0 { 1.0 } else { lo.abs() * 0.05 };
        return Some((lo - pad, hi + pad));
    }
    let pad = (hi - lo) * 0.04;
    Some((lo - pad, hi + pad))
}

/// A compact tick or cell label: `0`, `0.25`, `1.5e-3`.
pub fn tick(x: f64) -> String {
    // Axis positions near zero are rounding noise of the range (1.7e-18 for 0).
    if x.abs() < 1e-12 {
        "0".to_owned()
    } else if x.abs() >= 1e4 || x.abs() < 1e-2 {
        format!("{x:.1e}")
    } else {
        let s = format!("{x:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    }
}

fn draw<F>(f: F) -> String
where
    F: FnOnce(
        &DrawingArea<SVGBackend<'_>, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<std::io::Error>>,
{
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (W, H)).into_drawing_area();
        let ok = root.fill(&WHITE).is_ok() && f(&root).is_ok() && root.present().is_ok();
        if !ok {
            drop(root);
            return String::new();
        }
    }
    svg
}

/// A histogram of `values` with `bins` equal bins (equal in `log10` on a log axis).
pub fn histogram(title: &str, x_label: &str, values: &[f64], bins: usize) -> String {
    let axis = Axis::of(values.iter().copied());
    let vals: Vec<f64> = values
        .iter()
        .filter(|v| v.is_finite())
        .map(|&v| axis.to(v))
        .collect();
    let Some((lo, hi)) = bounds(vals.iter().copied()) else {
        return String::new();
    };
    let bins = bins.max(1);
    let width = (hi - lo) / bins as f64;
    let mut counts = vec![0u32; bins];
    for &v in &vals {
        let i = (((v - lo) / width) as usize).min(bins - 1);
        counts[i] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1);
    let x_desc = axis.desc(x_label);
    draw(|root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(40)
            .y_label_area_size(48)
            .build_cartesian_2d(lo..hi, 0u32..top + top / 10 + 1)?;
        chart
            .configure_mesh()
            .x_desc(x_desc.as_str())
            .y_desc("runs")
            .x_label_formatter(&|x| axis.label(*x))
            .x_labels(axis.ticks(lo, hi))
            .draw()?;
        chart.draw_series(counts.iter().enumerate().map(|(i, &c)| {
            let x0 = lo + width * i as f64;
            Rectangle::new([(x0, 0), (x0 + width, c)], COLORS[0].mix(0.7).filled())
        }))?;
        Ok(())
    })
}

/// The legend's frame when `entries` series share a scatter plot: inside the right margin of
/// width [`LEGEND_W`], left of which lies the whole plotting area. `(x0, y0, x1, y1)` in px.
pub fn legend_box(entries: usize) -> (i32, i32, i32, i32) {
    let x0 = (W - LEGEND_W) as i32 + 6;
    (x0, 40, W as i32 - 6, 40 + 10 + 18 * entries as i32)
}

/// Scatter plots of `(x, y)` series, one colour per series; with several, a legend in the
/// right margin ([`legend_box`]). `hline` draws a dashed horizontal reference (a reach limit,
/// say). Either axis is logarithmic by [`log_axis`] on its values.
pub fn scatter(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
    hline: Option<f64>,
) -> String {
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let ax = Axis::of(series.iter().flat_map(|(_, p)| p.iter().map(|q| q.0)));
    let ay = Axis::of(series.iter().flat_map(|(_, p)| p.iter().map(|q| q.1)));
    // A reference at or below zero has no place on a log axis.
    let hline = hline.filter(|h| !ay.log || *h > 0.0).map(|h| ay.to(h));
    let pts: Vec<Vec<(f64, f64)>> = series
        .iter()
        .map(|(_, p)| {
            p.iter()
                .filter(finite)
                .map(|&(x, y)| (ax.to(x), ay.to(y)))
                .collect()
        })
        .collect();
    let xs = pts.iter().flatten().map(|q| q.0);
    let ys = pts.iter().flatten().map(|q| q.1).chain(hline);
    let (Some((x0, x1)), Some((y0, y1))) = (bounds(xs), bounds(ys)) else {
        return String::new();
    };
    let legend = series.len() > 1;
    let (x_desc, y_desc) = (ax.desc(x_label), ay.desc(y_label));
    draw(|root| {
        let (plot_area, legend_area) = if legend {
            let (a, b) = root.split_horizontally(W - LEGEND_W);
            (a, Some(b))
        } else {
            (root.clone(), None)
        };
        let mut chart = ChartBuilder::on(&plot_area)
            .caption(title, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc(x_desc.as_str())
            .y_desc(y_desc.as_str())
            .x_label_formatter(&|x| ax.label(*x))
            .y_label_formatter(&|y| ay.label(*y))
            .x_labels(ax.ticks(x0, x1))
            .y_labels(ay.ticks(y0, y1))
            .draw()?;
        if let Some(h) = hline {
            chart.draw_series(DashedLineSeries::new(
                [(x0, h), (x1, h)],
                6,
                4,
                BLACK.stroke_width(1),
            ))?;
        }
        for (i, p) in pts.iter().enumerate() {
            let c = COLORS[i % COLORS.len()];
            chart.draw_series(
                p.iter()
                    .map(move |&q| Circle::new(q, 2, c.mix(0.6).filled())),
            )?;
        }
        if let Some(area) = legend_area {
            // The legend area's own coordinates start at the split; the frame is given in
            // the whole plot's pixels.
            let (bx0, by0, bx1, by1) = legend_box(series.len());
            let off = (W - LEGEND_W) as i32;
            area.draw(&Rectangle::new(
                [(bx0 - off, by0), (bx1 - off, by1)],
                BLACK.stroke_width(1),
            ))?;
            for (i, (label, _)) in series.iter().enumerate() {
                let c = COLORS[i % COLORS.len()];
                let y = by0 + 14 + 18 * i as i32;
                area.draw(&Circle::new((bx0 - off + 10, y), 3, c.filled()))?;
                area.draw(&Text::new(
                    label.clone(),
                    (bx0 - off + 20, y - 6),
                    ("sans-serif", 13),
                ))?;
            }
        }
        Ok(())
    })
}

#[cfg(test)]
#[path = "plot_tests.rs"]
mod tests;
