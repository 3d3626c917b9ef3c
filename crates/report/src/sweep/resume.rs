//! What `--resume` accepts from an existing runs.csv: every row must be one the plan would
//! write. A row whose run index is outside the plan or the shard, a run index that appears
//! twice, a row whose sample, base or parameter values differ from what the plan gives that
//! index, or an unknown status, makes resume refuse, naming the lines: such a file was edited
//! or mixed with another one, and no repair can tell which row is right.

use std::collections::HashMap;

use super::meta::Shard;
use super::plan::RunSpec;
use super::rows::{row, RunsTable, Status};
use super::spec::Sweep;

/// At most this many problems are listed in the message (then "and N more").
const LISTED: usize = 5;

/// The run indices of `table`'s rows, checked against the plan of `sweep` (sliced by
/// `shard`); an error message naming the bad lines (1-based, the header is line 1) otherwise.
pub fn checked_runs(
    sweep: &Sweep,
    shard: Option<Shard>,
    table: &RunsTable,
) -> Result<Vec<u64>, String> {
    let run_col = table.column("run").ok_or("runs.csv has no `run` column")?;
    let status_col = table
        .column("status")
        .ok_or("runs.csv has no `status` column")?;
    let identity = 3 + sweep.params.len();
    let total = sweep.runs();
    let mut problems: Vec<String> = Vec::new();
    let mut first_line: HashMap<u64, usize> = HashMap::new();
    let mut runs = Vec::with_capacity(table.rows.len());
    for (i, r) in table.rows.iter().enumerate() {
        let line = i + 2;
        let Ok(k) = r[run_col].parse::<u64>() else {
            problems.push(format!(
                "line {line}: run index `{}` is not a non-negative integer",
                r[run_col]
            ));
            continue;
        };
        if k >= total {
            problems.push(format!(
                "line {line}: run {k} is beyond the plan's {total} runs (0 to {})",
                total.saturating_sub(1)
            ));
            continue;
        }
        if let Some(s) = shard.filter(|s| !s.contains(k)) {
            problems.push(format!(
                "line {line}: run {k} is not in shard {}/{} (its runs k have k % {} == {})",
                s.index,
                s.count,
                s.count,
                s.index - 1
            ));
            continue;
        }
        if let Some(&l0) = first_line.get(&k) {
            problems.push(format!(
                "line {line}: run {k} appears twice (lines {l0} and {line})"
            ));
            continue;
        }
        first_line.insert(k, line);
        if let Some(p) = identity_mismatch(sweep, &sweep.spec(k), &table.header, r, identity) {
            problems.push(format!("line {line}: run {k} {p}"));
            continue;
        }
        let status = &r[status_col];
        if !Status::ALL.iter().any(|s| s.as_str() == status) {
            problems.push(format!(
                "line {line}: run {k} has status `{status}`, not one of {}",
                Status::ALL
                    .iter()
                    .map(|s| format!("`{}`", s.as_str()))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
            continue;
        }
        runs.push(k);
    }
    if problems.is_empty() {
        return Ok(runs);
    }
    let n = problems.len();
    problems.truncate(LISTED);
    if n > LISTED {
        problems.push(format!("and {} more", n - LISTED));
    }
    Err(format!(
        "runs.csv has {n} row{} the plan does not give: {}; nothing was run: remove {} or resume into a fresh --out",
        if n == 1 { "" } else { "s" },
        problems.join("; "),
        if n == 1 { "that line" } else { "those lines" },
    ))
}

/// How the identity fields (`run`, `sample`, `base`, parameters) of row `r` differ from what
/// the plan writes for `spec`, if they do.
fn identity_mismatch(
    sweep: &Sweep,
    spec: &RunSpec,
    header: &[String],
    r: &[String],
    n: usize,
) -> Option<String> {
    let want = row(sweep, spec, Status::Ok, None, None);
    (0..n).find(|&c| want[c] != r[c]).map(|c| {
        format!(
            "has `{}` = `{}`, the plan gives `{}`",
            header[c], r[c], want[c]
        )
    })
}
