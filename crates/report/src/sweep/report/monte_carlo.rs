//! The Monte Carlo part of the sweep report: means with bootstrap percentile intervals, the
//! fraction of runs that leave the reach with its Wilson score interval, and which drawn
//! parameters drive each output (Spearman's rank correlation).

use super::{sig, Block, Data};
use crate::stats::{
    bootstrap_mean, mean, spearman, wilson, BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED, Z95,
};

/// How an output is read from a row of runs.csv.
#[derive(Clone, Copy)]
pub(super) enum Of {
    /// The column of that name.
    Column(&'static str),
    /// `min(distance_min_1, distance_min_2)`.
    SmallestDistance,
    /// `max(distance_max_1, distance_max_2)`.
    LargestDistance,
    /// `min(smallest distance, reach - largest distance)`.
    ReachMargin,
}

/// An output of a run, from its row of runs.csv.
pub(super) struct Output {
    /// As printed.
    pub(super) name: &'static str,
    /// Its unit.
    pub(super) unit: &'static str,
    /// How it is read.
    of: Of,
}

impl Output {
    /// The output printed as `name` in `unit`, read as `of`.
    const fn new(name: &'static str, unit: &'static str, of: Of) -> Self {
        Self { name, unit, of }
    }

    /// The output that is the column `name` itself.
    const fn column(name: &'static str, unit: &'static str) -> Self {
        Self::new(name, unit, Of::Column(name))
    }

    /// Its value in row `r` (`None`: an empty field).
    pub(super) fn of(&self, d: &Data<'_>, r: &[String]) -> Option<f64> {
        let smallest = || Some(d.num(r, "distance_min_1")?.min(d.num(r, "distance_min_2")?));
        let largest = || Some(d.num(r, "distance_max_1")?.max(d.num(r, "distance_max_2")?));
        match self.of {
            Of::Column(c) => d.num(r, c),
            Of::SmallestDistance => smallest(),
            Of::LargestDistance => largest(),
            Of::ReachMargin => Some(smallest()?.min(d.num(r, "reach")? - largest()?)),
        }
    }
}

/// The outputs the intervals and the ranking cover.
pub(super) const OUTPUTS: &[Output] = &[
    Output::column("max_abs_body_error", "m"),
    Output::column("rms_body_error", "m"),
    Output::column("thruster_impulse", "N s"),
    Output::column("firings", ""),
    Output::column("thruster_work", "J"),
    Output::column("manipulator_energy", "J"),
    Output::new("smallest distance min(d1, d2)", "m", Of::SmallestDistance),
    Output::new("largest distance max(d1, d2)", "m", Of::LargestDistance),
    Output::new("reach margin min(d, xm - d)", "m", Of::ReachMargin),
];

/// Means with their 95 % bootstrap intervals, and the reach fraction with its Wilson
/// interval, over the runs of `base` that started.
pub(super) fn intervals(d: &Data<'_>, base: &str, b: &mut Vec<Block>) {
    let rows: Vec<&Vec<String>> = d.ok_rows(base).collect();
    if rows.is_empty() {
        return;
    }
    b.push(Block::H(
        3,
        "Means with 95 % confidence intervals".to_owned(),
    ));
    let with_reach: Vec<&&Vec<String>> = rows
        .iter()
        .filter(|r| !d.field(r, "reach").is_empty())
        .collect();
    if !with_reach.is_empty() {
        let n = with_reach.len() as u64;
        let k = with_reach
            .iter()
            .filter(|r| d.field(r, "within_reach") == "false")
            .count() as u64;
        if let Some((lo, hi)) = wilson(k, n, Z95) {
            b.push(Block::P(format!(
                "Leaving the reach: {k} of {n} runs left (0, reach) at some time (`within_reach = false`): fraction {}, Wilson score 95 % interval [{}, {}].",
                sig(k as f64 / n as f64),
                sig(lo),
                sig(hi)
            )));
        }
    }
    let mut table = Vec::new();
    for o in OUTPUTS {
        let v: Vec<f64> = rows
            .iter()
            .filter_map(|r| o.of(d, r))
            .filter(|x| x.is_finite())
            .collect();
        let Some((lo, hi)) = bootstrap_mean(&v, 0.95, BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED) else {
            continue;
        };
        table.push(vec![
            o.name.to_owned(),
            o.unit.to_owned(),
            sig(mean(&v)),
            format!("[{}, {}]", sig(lo), sig(hi)),
            v.len().to_string(),
        ]);
    }
    b.push(Block::P(format!(
        "Each mean's interval is the bootstrap percentile interval: {BOOTSTRAP_RESAMPLES} resamples of the runs with replacement, drawn by ChaCha8 from the fixed seed {BOOTSTRAP_SEED:#x}, and the 2.5 % and 97.5 % quantiles of their means; the seed is fixed so that the report is the same bytes each time it is written."
    )));
    b.push(Block::Table(
        [
            "output",
            "unit",
            "mean",
            "95 % interval of the mean",
            "runs",
        ]
        .map(String::from)
        .to_vec(),
        table,
    ));
}

/// A drawn parameter as numbers: its values, or a two-valued choice coded 0 and 1 in sorted
/// order (`consistent` = 0, `paper` = 1). `None` for other non-numeric parameters.
fn coded(d: &Data<'_>, rows: &[&Vec<String>], p: &str) -> Option<(Vec<f64>, String, String)> {
    let fields: Vec<&str> = rows.iter().map(|r| d.field(r, p)).collect();
    if let Some(v) = fields
        .iter()
        .map(|f| f.parse::<f64>().ok())
        .collect::<Option<Vec<f64>>>()
    {
        return Some((v, format!("`{p}`"), format!("`{p}`")));
    }
    let mut levels: Vec<&str> = fields.clone();
    levels.sort_unstable();
    levels.dedup();
    if levels.len() != 2 {
        return None;
    }
    let v = fields
        .iter()
        .map(|f| if *f == levels[0] { 0.0 } else { 1.0 })
        .collect();
    Some((
        v,
        format!("`{p}` (`{}` = 0, `{}` = 1)", levels[0], levels[1]),
        format!("`{p}`"),
    ))
}

/// Which drawn parameters drive each output: Spearman's rank correlation of every output
/// with every parameter, over the runs of `base` that started.
pub(super) fn drivers(d: &Data<'_>, base: &str, b: &mut Vec<Block>) {
    let rows: Vec<&Vec<String>> = d.ok_rows(base).collect();
    let params: Vec<(Vec<f64>, String, String)> = d
        .meta
        .params
        .iter()
        .filter_map(|p| coded(d, &rows, p))
        .collect();
    if params.is_empty() || rows.len() < 3 {
        return;
    }
    let n = rows.len();
    let threshold = Z95 / ((n - 1) as f64).sqrt();
    let title = if d.meta.bases.len() > 1 {
        format!("What drives each output (`{base}`)")
    } else {
        "What drives each output".to_owned()
    };
    b.push(Block::H(2, title));
    let skipped: Vec<String> = d
        .meta
        .params
        .iter()
        .filter(|p| coded(d, &rows, p).is_none())
        .map(|p| format!("`{p}`"))
        .collect();
    b.push(Block::P(format!(
        "Spearman's rank correlation rho of each output with each drawn parameter over the {n} runs that started (ties take the average of their ranks). Under independence |rho| exceeds z/sqrt(n - 1) = {} only about 5 % of the time; such values are marked `*`, and the strongest of them is named.{}",
        sig(threshold),
        if skipped.is_empty() {
            String::new()
        } else {
            format!(
                " Not ranked (more than two non-numeric values): {}.",
                skipped.join(", ")
            )
        }
    )));
    let mut header = vec!["output".to_owned()];
    header.extend(params.iter().map(|(_, name, _)| name.clone()));
    header.push("strongest".to_owned());
    let mut table = Vec::new();
    for o in OUTPUTS {
        let ys: Vec<Option<f64>> = rows.iter().map(|r| o.of(d, r)).collect();
        if ys.iter().all(Option::is_none) {
            continue;
        }
        let mut line = vec![o.name.to_owned()];
        let mut best: Option<(f64, &str)> = None;
        for (x, _, name) in &params {
            let (xs, yv): (Vec<f64>, Vec<f64>) = x
                .iter()
                .zip(&ys)
                .filter_map(|(a, y)| y.filter(|y| y.is_finite()).map(|y| (*a, y)))
                .unzip();
            let rho = spearman(&xs, &yv);
            line.push(rho.map_or("n/a".to_owned(), |r| {
                let strong = r.abs() > Z95 / ((xs.len().max(2) - 1) as f64).sqrt();
                if strong && best.is_none_or(|(b, _)| r.abs() > b.abs()) {
                    best = Some((r, name));
                }
                format!("{r:+.3}{}", if strong { " *" } else { "" })
            }));
        }
        line.push(best.map_or("none".to_owned(), |(_, name)| name.to_owned()));
        table.push(line);
    }
    b.push(Block::Table(header, table));
}
