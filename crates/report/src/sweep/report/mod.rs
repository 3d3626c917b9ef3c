//! The sweep report: `report.md` (plots as files under `plots/`) and a self-contained
//! `report.html` (plots inline), both from `sweep.json` and `runs.csv` alone, so that a
//! sweep and the merge of its shards write the same report.

mod grid;
mod markup;
mod monte_carlo;

use super::meta::SweepMeta;
use super::plot;
use super::rows::{RunsTable, METRICS};

use crate::stats::quantile_sorted;
pub use markup::write_report;
use markup::Block;

/// Metrics with histograms, and scatter plots against each parameter.
const KEY_METRICS: &[&str] = &[
    "max_abs_body_error",
    "rms_body_error",
    "thruster_impulse",
    "manipulator_energy",
];

/// Four significant digits, or an exponent for very small or large numbers.
fn sig(x: f64) -> String {
    if !x.is_finite() {
        return "-".to_owned();
    }
    if x == 0.0 {
        return "0".to_owned();
    }
    if (1e-3..1e5).contains(&x.abs()) {
        let d = (3 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.d$}")
    } else {
        format!("{x:.3e}")
    }
}

/// The sweep's metadata and rows.
struct Data<'a> {
    meta: &'a SweepMeta,
    t: &'a RunsTable,
}

impl Data<'_> {
    fn col(&self, name: &str) -> Option<usize> {
        self.t.column(name)
    }
    fn num(&self, row: &[String], name: &str) -> Option<f64> {
        self.col(name).and_then(|c| row[c].parse::<f64>().ok())
    }
    fn field<'r>(&self, row: &'r [String], name: &str) -> &'r str {
        self.col(name).map_or("", |c| row[c].as_str())
    }
    fn rows_of<'s>(&'s self, base: &'s str) -> impl Iterator<Item = &'s Vec<String>> + 's {
        self.t
            .rows
            .iter()
            .filter(move |r| self.field(r, "base") == base)
    }
    /// The rows of `base` that started (status `ok` or `failed`).
    fn ok_rows<'s>(&'s self, base: &'s str) -> impl Iterator<Item = &'s Vec<String>> + 's {
        self.rows_of(base)
            .filter(|r| !matches!(self.field(r, "status"), "invalid" | "timeout"))
    }
    fn params_text(&self, row: &[String]) -> String {
        self.meta
            .params
            .iter()
            .map(|p| format!("{p} = {}", self.field(row, p)))
            .collect::<Vec<_>>()
            .join(", ")
    }
    fn rerun(&self, row: &[String]) -> String {
        let k = self.field(row, "run");
        format!(
            "oosim sweep {} --only {k} --out rerun_{k}",
            self.meta.sweep_file
        )
    }
}

fn build(d: &Data<'_>) -> Vec<Block> {
    let m = d.meta;
    let mut b = Vec::new();
    b.push(Block::H(1, format!("Sweep `{}`", m.name)));
    let count = |s: &str| {
        d.t.rows
            .iter()
            .filter(|r| d.field(r, "status") == s)
            .count()
    };
    let mode = match m.seed {
        Some(seed) => format!("Monte Carlo, seed {seed}"),
        None => "grid".to_owned(),
    };
    b.push(Block::P(format!(
        "{mode}; {} runs of `{}` over {} base{} ({}); parameters: {}. Status: {} ok, {} failed part-way, {} invalid{}. Fingerprint `{}`.",
        d.t.rows.len(),
        m.sweep_file,
        m.bases.len(),
        if m.bases.len() == 1 { "" } else { "s" },
        m.bases.join(", "),
        if m.params.is_empty() { "none".to_owned() } else { m.params.iter().map(|p| format!("`{p}`")).collect::<Vec<_>>().join(", ") },
        count("ok"),
        count("failed"),
        count("invalid"),
        match count("timeout") {
            0 => String::new(),
            n => format!(", {n} stopped at the wall-clock limit"),
        },
        m.fingerprint,
    )));
    if d.t.rows.len() as u64 != m.runs_total {
        b.push(Block::P(format!(
            "This directory holds {} of the sweep's {} runs{}.",
            d.t.rows.len(),
            m.runs_total,
            m.shard.map_or(String::new(), |s| format!(
                " (shard {}/{})",
                s.index, s.count
            ))
        )));
    }

    for base in &m.bases {
        if m.bases.len() > 1 {
            b.push(Block::H(2, format!("Base `{base}`")));
        }
        quantiles(d, base, &mut b);
        if m.seed.is_some() {
            monte_carlo::intervals(d, base, &mut b);
        } else {
            reach(d, base, &mut b);
            grid::heatmaps(d, base, &mut b);
        }
        let slug = |s: &str| s.replace(|c: char| !c.is_ascii_alphanumeric() && c != '_', "_");
        for metric in KEY_METRICS {
            let v: Vec<f64> = d.ok_rows(base).filter_map(|r| d.num(r, metric)).collect();
            if v.iter().any(|x| *x != 0.0) {
                let unit = METRICS
                    .iter()
                    .find(|x| x.name == *metric)
                    .map_or("", |x| x.unit);
                b.push(Block::Svg(
                    format!("hist_{}_{metric}", slug(base)),
                    plot::histogram(
                        &format!("{metric} ({base})"),
                        &format!("{metric} [{unit}]"),
                        &v,
                        30,
                    ),
                ));
            }
        }
    }

    scatters(d, &mut b);
    if m.seed.is_some() {
        for base in &m.bases {
            monte_carlo::drivers(d, base, &mut b);
        }
    }
    if m.bases.len() > 1 {
        comparison(d, &mut b);
    }
    worst(d, &mut b);
    b
}

fn quantiles(d: &Data<'_>, base: &str, b: &mut Vec<Block>) {
    let mut rows = Vec::new();
    for metric in METRICS {
        if matches!(metric.name, "within_reach" | "reach") {
            continue;
        }
        let mut v: Vec<f64> = d
            .ok_rows(base)
            .filter_map(|r| d.num(r, metric.name))
            .collect();
        if v.is_empty() {
            continue;
        }
        v.sort_by(f64::total_cmp);
        let mut r = vec![metric.name.to_owned(), metric.unit.to_owned()];
        r.extend([0.0, 0.05, 0.5, 0.95, 1.0].map(|q| sig(quantile_sorted(&v, q))));
        r.push(v.len().to_string());
        rows.push(r);
    }
    if rows.is_empty() {
        b.push(Block::P("No run produced metrics.".to_owned()));
        return;
    }
    b.push(Block::H(
        3,
        "Metric quantiles (runs that started)".to_owned(),
    ));
    b.push(Block::Table(
        [
            "metric", "unit", "min", "5 %", "50 %", "95 %", "max", "runs",
        ]
        .map(String::from)
        .to_vec(),
        rows,
    ));
}

fn reach(d: &Data<'_>, base: &str, b: &mut Vec<Block>) {
    let with_reach: Vec<&Vec<String>> = d
        .ok_rows(base)
        .filter(|r| !d.field(r, "reach").is_empty())
        .collect();
    if with_reach.is_empty() {
        return;
    }
    let out = with_reach
        .iter()
        .filter(|r| d.field(r, "within_reach") == "false")
        .count();
    b.push(Block::P(format!(
        "Reach: {out} of {} runs left (0, reach) at some time (`within_reach = false`).",
        with_reach.len()
    )));
}

/// The y value of a scatter plot, from a row.
type YOf = fn(&Data<'_>, &[String]) -> Option<f64>;

fn scatters(d: &Data<'_>, b: &mut Vec<Block>) {
    let m = d.meta;
    let numeric: Vec<&String> = m
        .params
        .iter()
        .filter(|p| {
            d.t.rows.iter().all(|r| {
                let f = d.field(r, p);
                f.is_empty() || f.parse::<f64>().is_ok()
            }) && d.t.rows.iter().any(|r| !d.field(r, p).is_empty())
        })
        .collect();
    if numeric.is_empty() {
        return;
    }
    b.push(Block::H(2, "Metrics against parameters".to_owned()));
    let reach = d.t.rows.iter().find_map(|r| d.num(r, "reach"));
    let mut ys: Vec<(&str, Option<f64>, YOf)> = vec![
        ("max_abs_body_error", None, |d, r| {
            d.num(r, "max_abs_body_error")
        }),
        ("thruster_impulse", None, |d, r| {
            d.num(r, "thruster_impulse")
        }),
    ];
    if reach.is_some() {
        ys.push(("smallest distance min(d1, d2)", Some(0.0), |d, r| {
            Some(d.num(r, "distance_min_1")?.min(d.num(r, "distance_min_2")?))
        }));
        ys.push(("largest distance max(d1, d2)", reach, |d, r| {
            Some(d.num(r, "distance_max_1")?.max(d.num(r, "distance_max_2")?))
        }));
    }
    for (i, p) in numeric.iter().enumerate() {
        for (j, (label, hline, f)) in ys.iter().enumerate() {
            let series: Vec<(String, Vec<(f64, f64)>)> = m
                .bases
                .iter()
                .map(|base| {
                    let pts = d
                        .ok_rows(base)
                        .filter_map(|r| Some((d.num(r, p)?, f(d, r)?)))
                        .collect();
                    (base.clone(), pts)
                })
                .collect();
            if series.iter().all(|(_, s)| s.is_empty()) {
                continue;
            }
            b.push(Block::Svg(
                format!("scatter_{i}_{j}"),
                plot::scatter(&format!("{label} vs {p}"), p, label, &series, *hline),
            ));
        }
    }
}

/// Per sample (grid point or draw): every base side by side, with the ratio to the first.
fn comparison(d: &Data<'_>, b: &mut Vec<Block>) {
    let m = d.meta;
    let first = &m.bases[0];
    b.push(Block::H(
        2,
        format!("Bases compared, per sample (ratios to `{first}`)"),
    ));
    let mut h: Vec<String> = vec!["sample".into()];
    h.extend(m.params.iter().cloned());
    for base in &m.bases {
        h.push(format!("{base} max |e0| [m]"));
        h.push(format!("{base} impulse [N s]"));
    }
    for base in &m.bases[1..] {
        h.push(format!("{base}/{first} max |e0|"));
        h.push(format!("{base}/{first} impulse"));
        h.push(format!("{base} better on both"));
    }
    let mut samples: Vec<u64> =
        d.t.rows
            .iter()
            .filter_map(|r| d.field(r, "sample").parse().ok())
            .collect();
    samples.sort_unstable();
    samples.dedup();
    let mut rows = Vec::new();
    let mut wins = vec![[0usize; 3]; m.bases.len()];
    for s in samples.iter().take(400) {
        let of = |base: &str| {
            d.t.rows
                .iter()
                .find(|r| d.field(r, "sample") == s.to_string() && d.field(r, "base") == base)
        };
        let Some(r0) = of(first) else { continue };
        let mut r = vec![s.to_string()];
        r.extend(m.params.iter().map(|p| d.field(r0, p).to_owned()));
        let metric = |row: Option<&Vec<String>>, k: &str| row.and_then(|x| d.num(x, k));
        for base in &m.bases {
            let row = of(base);
            r.push(metric(row, "max_abs_body_error").map_or("-".into(), sig));
            r.push(metric(row, "thruster_impulse").map_or("-".into(), sig));
        }
        let (e0, i0) = (
            metric(Some(r0), "max_abs_body_error"),
            metric(Some(r0), "thruster_impulse"),
        );
        for (bi, base) in m.bases.iter().enumerate().skip(1) {
            let row = of(base);
            let re = metric(row, "max_abs_body_error")
                .zip(e0)
                .map(|(a, z)| a / z);
            let ri = metric(row, "thruster_impulse").zip(i0).map(|(a, z)| a / z);
            r.push(re.map_or("-".into(), sig));
            r.push(ri.map_or("-".into(), sig));
            let better = re.zip(ri).is_some_and(|(a, c)| a < 1.0 && c < 1.0);
            wins[bi][0] += usize::from(re.is_some_and(|a| a < 1.0));
            wins[bi][1] += usize::from(ri.is_some_and(|a| a < 1.0));
            wins[bi][2] += usize::from(better);
            r.push(if better { "yes" } else { "no" }.into());
        }
        rows.push(r);
    }
    for (bi, base) in m.bases.iter().enumerate().skip(1) {
        let [e, i, both] = wins[bi];
        b.push(Block::P(format!(
            "`{base}` against `{first}` over {} samples: smaller max body error in {e}, smaller thruster impulse in {i}, both in {both}; the rows marked `no` are where it stops beating `{first}`.",
            rows.len()
        )));
    }
    if samples.len() > 400 {
        b.push(Block::P(format!(
            "The first 400 of {} samples.",
            samples.len()
        )));
    }
    b.push(Block::Table(h, rows));
}

fn worst(d: &Data<'_>, b: &mut Vec<Block>) {
    b.push(Block::H(2, "Worst runs".to_owned()));
    b.push(Block::P(
        "Each re-runs alone with its full outputs (events.csv, trajectory.csv, summary.json) by the command beside it.".to_owned(),
    ));
    let h: Vec<String> = ["run", "base", "parameters", "value", "re-run"]
        .map(String::from)
        .to_vec();
    let line = |r: &Vec<String>, v: String| {
        vec![
            d.field(r, "run").to_owned(),
            d.field(r, "base").to_owned(),
            d.params_text(r),
            v,
            format!("`{}`", d.rerun(r)),
        ]
    };
    for (metric, title) in [
        ("max_abs_body_error", "largest max |e0| (m)"),
        ("thruster_impulse", "largest thruster impulse (N s)"),
    ] {
        let mut rows: Vec<(&Vec<String>, f64)> =
            d.t.rows
                .iter()
                .filter_map(|r| Some((r, d.num(r, metric)?)))
                .collect();
        rows.sort_by(|a, c| c.1.total_cmp(&a.1));
        if rows.is_empty() {
            continue;
        }
        b.push(Block::H(3, format!("By {title}")));
        b.push(Block::Table(
            h.clone(),
            rows.iter().take(5).map(|(r, v)| line(r, sig(*v))).collect(),
        ));
    }
    // Out of reach: by how far the worse distance left (0, reach).
    let mut out: Vec<(&Vec<String>, f64)> =
        d.t.rows
            .iter()
            .filter(|r| d.field(r, "within_reach") == "false")
            .filter_map(|r| {
                let reach = d.num(r, "reach")?;
                let lo = d.num(r, "distance_min_1")?.min(d.num(r, "distance_min_2")?);
                let hi = d.num(r, "distance_max_1")?.max(d.num(r, "distance_max_2")?);
                Some((r, (hi - reach).max(-lo)))
            })
            .collect();
    out.sort_by(|a, c| c.1.total_cmp(&a.1));
    if !out.is_empty() {
        b.push(Block::H(
            3,
            format!("Out of reach ({} runs; by how far, m)", out.len()),
        ));
        b.push(Block::Table(
            h.clone(),
            out.iter().take(10).map(|(r, v)| line(r, sig(*v))).collect(),
        ));
    }
    let bad: Vec<&Vec<String>> =
        d.t.rows
            .iter()
            .filter(|r| d.field(r, "status") != "ok")
            .collect();
    if !bad.is_empty() {
        b.push(Block::H(
            3,
            format!("Failed or invalid ({} runs)", bad.len()),
        ));
        b.push(Block::Table(
            h,
            bad.iter()
                .take(10)
                .map(|r| {
                    line(
                        r,
                        format!("{}: {}", d.field(r, "status"), d.field(r, "error")),
                    )
                })
                .collect(),
        ));
    }
}
