//! The grid part of the sweep report: for a grid of exactly two parameters, one heatmap per
//! output with the first parameter across (its values in file order, left to right) and the
//! second up (bottom to top).

use super::monte_carlo::OUTPUTS;
use super::{sig, Block, Data};
use crate::plot::heatmap::heatmap;

/// The distinct values of column `p` over `rows`, in order of first appearance (a grid's
/// values in file order: the run index walks them in that order).
fn levels(d: &Data<'_>, rows: &[&Vec<String>], p: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for r in rows {
        let f = d.field(r, p);
        if !out.iter().any(|x| x == f) {
            out.push(f.to_owned());
        }
    }
    out
}

/// Heatmaps of every output over a two-parameter grid of `base` (nothing for other grids).
pub(super) fn heatmaps(d: &Data<'_>, base: &str, b: &mut Vec<Block>) {
    let [p, q] = &d.meta.params[..] else {
        return;
    };
    let rows: Vec<&Vec<String>> = d.rows_of(base).collect();
    let (xs, ys) = (levels(d, &rows, p), levels(d, &rows, q));
    if xs.len() < 2 || ys.len() < 2 {
        return;
    }
    let slug = |s: &str| s.replace(|c: char| !c.is_ascii_alphanumeric() && c != '_', "_");
    let mut any = false;
    for (k, o) in OUTPUTS.iter().enumerate() {
        let cell = |i: usize, j: usize| -> Option<f64> {
            rows.iter()
                .filter(|r| !matches!(d.field(r, "status"), "invalid" | "timeout"))
                .find(|r| d.field(r, p) == xs[i] && d.field(r, q) == ys[j])
                .and_then(|r| o.of(d, r))
                .filter(|v| v.is_finite())
        };
        let filled = (0..xs.len())
            .flat_map(|i| (0..ys.len()).map(move |j| (i, j)))
            .filter(|&(i, j)| cell(i, j).is_some())
            .count();
        if filled == 0 {
            continue;
        }
        if !any {
            b.push(Block::H(3, format!("Heatmaps over `{p}` and `{q}`")));
            b.push(Block::P(format!(
                "One cell per grid point: `{p}` across (left to right in the sweep file's order), `{q}` up (bottom to top); grey cells are runs with no value (invalid). Colours run from dark purple (smallest) to yellow (largest), on a log scale where the values are positive and span more than two decades."
            )));
            any = true;
        }
        let label = if o.unit.is_empty() {
            o.name.to_owned()
        } else {
            format!("{} [{}]", o.name, o.unit)
        };
        b.push(Block::Svg(
            format!("heatmap_{}_{k}", slug(base)),
            heatmap(
                &format!("{} ({base})", o.name),
                p,
                q,
                &label,
                &xs,
                &ys,
                &cell,
                &sig,
            ),
        ));
    }
}
