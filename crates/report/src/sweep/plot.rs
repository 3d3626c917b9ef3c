//! Small SVG plots for the sweep report (plotters' SVG backend; text is laid out with
//! plotters' built-in estimate, so no system font is needed).

use plotters::coord::Shift;
use plotters::prelude::*;

const W: u32 = 520;
const H: u32 = 340;
const COLORS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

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

fn tick(x: f64) -> String {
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

/// A histogram of `values` with `bins` equal bins.
pub fn histogram(title: &str, x_label: &str, values: &[f64], bins: usize) -> String {
    let Some((lo, hi)) = bounds(values.iter().copied()) else {
        return String::new();
    };
    let bins = bins.max(1);
    let width = (hi - lo) / bins as f64;
    let mut counts = vec![0u32; bins];
    for &v in values.iter().filter(|v| v.is_finite()) {
        let i = (((v - lo) / width) as usize).min(bins - 1);
        counts[i] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1);
    draw(|root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(40)
            .y_label_area_size(48)
            .build_cartesian_2d(lo..hi, 0u32..top + top / 10 + 1)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc("runs")
            .x_label_formatter(&|x| tick(*x))
            .x_labels(6)
            .draw()?;
        chart.draw_series(counts.iter().enumerate().map(|(i, &c)| {
            let x0 = lo + width * i as f64;
            Rectangle::new([(x0, 0), (x0 + width, c)], COLORS[0].mix(0.7).filled())
        }))?;
        Ok(())
    })
}

/// Scatter plots of `(x, y)` series, one colour per series, with a legend when there are
/// several; `hline` draws a dashed horizontal reference (a reach limit, say).
pub fn scatter(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
    hline: Option<f64>,
) -> String {
    let xs = series.iter().flat_map(|(_, p)| p.iter().map(|q| q.0));
    let ys = series
        .iter()
        .flat_map(|(_, p)| p.iter().map(|q| q.1))
        .chain(hline);
    let (Some((x0, x1)), Some((y0, y1))) = (bounds(xs), bounds(ys)) else {
        return String::new();
    };
    draw(|root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .x_label_formatter(&|x| tick(*x))
            .y_label_formatter(&|y| tick(*y))
            .x_labels(6)
            .y_labels(6)
            .draw()?;
        if let Some(h) = hline {
            chart.draw_series(DashedLineSeries::new(
                [(x0, h), (x1, h)],
                6,
                4,
                BLACK.stroke_width(1),
            ))?;
        }
        for (i, (label, pts)) in series.iter().enumerate() {
            let c = COLORS[i % COLORS.len()];
            let s = chart.draw_series(
                pts.iter()
                    .filter(|p| p.0.is_finite() && p.1.is_finite())
                    .map(move |&p| Circle::new(p, 2, c.mix(0.6).filled())),
            )?;
            if series.len() > 1 {
                s.label(label.as_str())
                    .legend(move |(x, y)| Circle::new((x + 8, y), 3, c.filled()));
            }
        }
        if series.len() > 1 {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()?;
        }
        Ok(())
    })
}
