//! The bounds of a sweep checked at load, before any run: the plan's size, the sweep's name
//! (a plain file name, for `out/sweeps/NAME`), and parameters that would set the same key.

use std::ops::Range;
use std::path::Path;

use super::error::InvalidSweep;
use super::path::KeyPath;
use super::spec::{Ctx, Domain, Target};
use toml::Spanned;

/// The most runs a sweep may plan (samples times bases): ten million. A run costs at least
/// a millisecond and a runs.csv row some 300 bytes, so this is hours of work and gigabytes
/// of rows on any machine; the run indices of a plan this size still fit in memory.
pub const MAX_RUNS: u64 = 10_000_000;

/// The most values of distinct shape (type, integer sign, string, array length and
/// elements) one `values` or `choice` list may hold. Each is applied to every base scenario
/// it concerns and loaded at once (well under a millisecond each), so that a list that does
/// not fit the scenario fails at load, not in its runs; numbers are one shape however many.
pub const MAX_SHAPES: usize = 1000;

/// The sweep's name: `name` if given, else the file's stem; either must be a plain file name,
/// so that `out/sweeps/NAME` is a directory inside `out/sweeps`.
#[allow(clippy::result_large_err)]
pub(super) fn check_name(
    cx: &Ctx<'_>,
    name: Option<&Spanned<String>>,
    file: &Path,
) -> Result<String, InvalidSweep> {
    let (text, span, what) = match name {
        Some(n) => (n.get_ref().clone(), n.span(), "`name`".to_owned()),
        None => (
            file.file_stem()
                .map_or("sweep".to_owned(), |s| s.to_string_lossy().into_owned()),
            0..0,
            format!("the sweep file's stem (no `name` is given in {})", cx.file),
        ),
    };
    match oosim_scenario::name_fault(&text) {
        None => Ok(text),
        Some(why) => Err(cx
            .err(
                span,
                "name",
                format!(
                    "{what} = {text:?} cannot name the output directory out/sweeps/NAME: {why}"
                ),
            )
            .allowed(oosim_scenario::PLAIN_NAME)),
    }
}

/// Refuses a plan of more than [`MAX_RUNS`] runs; `runs` is `None` when the product
/// overflowed.
#[allow(clippy::result_large_err)]
pub(super) fn check_plan_size(
    cx: &Ctx<'_>,
    span: Range<usize>,
    key: &str,
    runs: Option<u64>,
    why: &str,
) -> Result<(), InvalidSweep> {
    if runs.is_some_and(|r| r <= MAX_RUNS) {
        return Ok(());
    }
    let size = runs.map_or("more than 2^64".to_owned(), |r| r.to_string());
    Err(cx
        .err(
            span,
            key,
            format!("the sweep would plan {size} runs ({why}), more than the limit of {MAX_RUNS}"),
        )
        .allowed(format!(
            "at most {MAX_RUNS} runs in all (samples times bases); split the sweep into several files"
        )))
}

/// "1 base", "2 bases".
pub(super) fn bases_word(n: usize) -> String {
    if n == 1 {
        "1 base".to_owned()
    } else {
        format!("{n} bases")
    }
}

/// The number of values of a grid parameter.
pub(super) fn grid_len(d: &Domain) -> u64 {
    match d {
        Domain::Values(v) => v.len() as u64,
        Domain::Range { count, .. } => *count,
        _ => 1,
    }
}

/// Whether two key paths address the same value, or one holds the other
/// (`thrusters.lag` and `thrusters.lag[0]`).
fn overlap(a: &KeyPath, b: &KeyPath) -> bool {
    let (a, b) = (a.segments(), b.segments());
    let n = a.len().min(b.len());
    a[..n] == b[..n]
}

/// A target already claimed, with the parameter that claimed it.
pub(super) struct Claim {
    /// The target.
    pub target: Target,
    /// Where the parameter that set it is (`param[0]`).
    pub at: String,
}

/// Refuses a target that sets a key another target already sets in a base both concern: one
/// value would silently win while runs.csv records both.
#[allow(clippy::result_large_err)]
pub(super) fn check_targets_disjoint(
    cx: &Ctx<'_>,
    at: &str,
    span: Range<usize>,
    claimed: &[Claim],
    target: &Target,
    labels: &[String],
) -> Result<(), InvalidSweep> {
    let same_base = |a: Option<usize>, b: Option<usize>| a.is_none() || b.is_none() || a == b;
    let Some(prior) = claimed
        .iter()
        .find(|c| same_base(c.target.base, target.base) && overlap(&c.target.path, &target.path))
    else {
        return Ok(());
    };
    let base = match (target.base, prior.target.base) {
        (Some(b), _) | (None, Some(b)) => format!(" in base `{}`", labels[b]),
        (None, None) => String::new(),
    };
    let how = if prior.target.path == target.path {
        "sets the same key as".to_owned()
    } else {
        format!("overlaps `{}` of", prior.target.path)
    };
    Err(cx
        .err(
            span,
            format!("{at}.key"),
            format!(
                "`{}` {how} `{}`{base}: one value would overwrite the other while runs.csv records both",
                target.path, prior.at
            ),
        )
        .allowed("each scenario key set by at most one parameter target per base"))
}
