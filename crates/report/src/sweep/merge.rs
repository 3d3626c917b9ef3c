//! `oosim merge`: shards of one sweep joined into one runs.csv.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use oosim_scenario::run::{claim, lock_input, OutputDirError};

use super::exec::{SWEEP_DIRS, SWEEP_FILES, SWEEP_LAYOUT};
use super::meta::SweepMeta;
use super::rows::RunsTable;

/// Why shards cannot be merged.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MergeError {
    /// A directory is not a sweep directory, or a file is unreadable.
    #[error("{0}")]
    Read(String),
    /// The directories hold different sweeps.
    #[error("{} and {} hold different sweeps (`{}` fingerprint {}, `{}` fingerprint {}): merge only shards of one sweep file with the same base scenarios", a.display(), b.display(), meta_a.name, meta_a.fingerprint, meta_b.name, meta_b.fingerprint)]
    Different {
        /// First directory.
        a: PathBuf,
        /// Its metadata.
        meta_a: Box<SweepMeta>,
        /// Second directory.
        b: PathBuf,
        /// Its metadata.
        meta_b: Box<SweepMeta>,
    },
    /// A run index appears in more than one row.
    #[error("run indices appear twice: {}", list(.0))]
    Duplicate(Vec<(u64, Vec<PathBuf>)>),
    /// Run indices are in no shard.
    #[error("{} of {total} runs are missing: {}{hint}", missing.len(), ranges(missing))]
    Missing {
        /// The missing indices.
        missing: Vec<u64>,
        /// Runs of the sweep.
        total: u64,
        /// What to do about it.
        hint: String,
    },
    /// `--out` is one of the directories being merged: never written over, even with
    /// `--force`.
    #[error("--out {} is one of the directories being merged ({}): merging never writes over an input; choose another --out", out.display(), input.display())]
    OntoInput {
        /// The output directory.
        out: PathBuf,
        /// The input it is.
        input: PathBuf,
    },
    /// `--out` already holds a sweep (its runs.csv or sweep.json) and `--force` was not given.
    #[error("{} already holds a sweep ({}): pass --force to replace it (its runs.csv, sweep.json, timing.json, report and plots), or choose another --out", dir.display(), what)]
    Exists {
        /// The output directory.
        dir: PathBuf,
        /// What is there.
        what: String,
    },
    /// The output directory, or an input, cannot be used (in use by another oosim process,
    /// an output name taken by a directory, ...); nothing was written.
    #[error("{0}; nothing was merged")]
    OutputDir(#[from] OutputDirError),
    /// Writing the merged files failed.
    #[error("{0}")]
    Write(String),
}

fn list(d: &[(u64, Vec<PathBuf>)]) -> String {
    let mut s: Vec<String> = d
        .iter()
        .take(10)
        .map(|(k, dirs)| {
            format!(
                "{k} (in {})",
                dirs.iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
        .collect();
    if d.len() > 10 {
        s.push(format!("and {} more", d.len() - 10));
    }
    s.join("; ")
}

/// `0-4, 7, 9-12` (at most 20 ranges).
pub(crate) fn ranges(v: &[u64]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < v.len() {
        let mut j = i;
        while j + 1 < v.len() && v[j + 1] == v[j] + 1 {
            j += 1;
        }
        out.push(if i == j {
            v[i].to_string()
        } else {
            format!("{}-{}", v[i], v[j])
        });
        i = j + 1;
    }
    if out.len() > 20 {
        let n = out.len() - 20;
        out.truncate(20);
        out.push(format!("and {n} more ranges"));
    }
    out.join(", ")
}

/// Joins the runs.csv of `dirs` (shards of one sweep) into `out/runs.csv` sorted by run
/// index, with `out/sweep.json` saying it is the complete sweep. Refuses different sweeps,
/// duplicate runs and missing runs, naming them; refuses an `out` that already holds a sweep
/// (see [`merge_with`]).
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<SweepMeta, MergeError> {
    merge_with(dirs, out, false)
}

/// [`merge`]; with `force`, an `out` that holds a sweep is replaced: its runs.csv and
/// sweep.json are rewritten and the files of its old report (timing.json, report.md,
/// report.html, plots/*.svg) removed, so nothing of the old sweep stays beside the new data.
/// `out` is never one of `dirs` (the same directory by any path), `force` or not. Every input
/// and `out` are locked for the duration, so a shard still being written is refused.
pub fn merge_with(dirs: &[PathBuf], out: &Path, force: bool) -> Result<SweepMeta, MergeError> {
    if let Ok(o) = out.canonicalize() {
        if let Some(input) = dirs.iter().find(|d| d.canonicalize().is_ok_and(|d| d == o)) {
            return Err(MergeError::OntoInput {
                out: out.to_path_buf(),
                input: input.clone(),
            });
        }
    }
    let existing: Vec<&str> = ["runs.csv", "sweep.json"]
        .into_iter()
        .filter(|f| out.join(f).is_file())
        .collect();
    if !existing.is_empty() && !force {
        return Err(MergeError::Exists {
            dir: out.to_path_buf(),
            what: existing.join(" and "),
        });
    }
    // Each input once (a directory given twice is reported as duplicate runs below).
    let mut locks = Vec::new();
    let mut locked: Vec<PathBuf> = Vec::new();
    for dir in dirs {
        let id = dir.canonicalize().unwrap_or_else(|_| dir.clone());
        if !locked.contains(&id) {
            locks.extend(lock_input(dir)?);
            locked.push(id);
        }
    }
    let out_lock = claim(out, SWEEP_LAYOUT)?;
    let meta = merge_locked(dirs, out, force)?;
    drop(out_lock);
    drop(locks);
    Ok(meta)
}

fn merge_locked(dirs: &[PathBuf], out: &Path, force: bool) -> Result<SweepMeta, MergeError> {
    let mut first: Option<(PathBuf, SweepMeta, Vec<String>)> = None;
    let mut rows: BTreeMap<u64, (PathBuf, Vec<String>)> = BTreeMap::new();
    let mut dup: BTreeMap<u64, Vec<PathBuf>> = BTreeMap::new();
    let mut incomplete = Vec::new();
    for dir in dirs {
        let meta = SweepMeta::read(dir).map_err(MergeError::Read)?;
        let table = RunsTable::read(&dir.join("runs.csv")).map_err(MergeError::Read)?;
        match &first {
            None => first = Some((dir.clone(), meta.clone(), table.header.clone())),
            Some((d0, m0, h0)) => {
                if m0.fingerprint != meta.fingerprint || *h0 != table.header {
                    return Err(MergeError::Different {
                        a: d0.clone(),
                        meta_a: Box::new(m0.clone()),
                        b: dir.clone(),
                        meta_b: Box::new(meta),
                    });
                }
            }
        }
        if !meta.complete {
            incomplete.push(dir.display().to_string());
        }
        let idx = table.run_indices().map_err(MergeError::Read)?;
        for (k, r) in idx.into_iter().zip(table.rows) {
            if let Some((d, _)) = rows.get(&k) {
                dup.entry(k)
                    .or_insert_with(|| vec![d.clone()])
                    .push(dir.clone());
            } else {
                rows.insert(k, (dir.clone(), r));
            }
        }
    }
    let Some((_, mut meta, header)) = first else {
        return Err(MergeError::Read("no directories to merge".to_owned()));
    };
    if !dup.is_empty() {
        return Err(MergeError::Duplicate(dup.into_iter().collect()));
    }
    if let Some(&k) = rows.keys().find(|&&k| k >= meta.runs_total) {
        return Err(MergeError::Read(format!(
            "run index {k} is beyond the sweep's {} runs",
            meta.runs_total
        )));
    }
    let missing: Vec<u64> = (0..meta.runs_total)
        .filter(|k| !rows.contains_key(k))
        .collect();
    if !missing.is_empty() {
        let hint = if incomplete.is_empty() {
            " (run the missing shards; a shard K/N holds the runs k with k % N == K - 1)".to_owned()
        } else {
            format!(
                " ({} did not finish: continue with `oosim sweep {} --shard K/N --out DIR --resume`)",
                incomplete.join(", "),
                meta.sweep_file
            )
        };
        return Err(MergeError::Missing {
            missing,
            total: meta.runs_total,
            hint,
        });
    }
    if force {
        remove_old_report(out)?;
    }
    let table = RunsTable {
        header,
        rows: rows.into_values().map(|(_, r)| r).collect(),
    };
    let csv = out.join("runs.csv");
    table
        .write_atomic(&csv)
        .map_err(|e| MergeError::Write(format!("{}: {e}", csv.display())))?;
    meta.shard = None;
    meta.complete = true;
    meta.write(out)
        .map_err(|e| MergeError::Write(format!("{}: {e}", out.display())))?;
    Ok(meta)
}

/// Removes what a sweep's report wrote into `out` (the merge writes runs.csv and sweep.json
/// over the old ones; the report is written afresh after it).
fn remove_old_report(out: &Path) -> Result<(), MergeError> {
    let werr = |p: &Path, e: std::io::Error| MergeError::Write(format!("{}: {e}", p.display()));
    for name in SWEEP_FILES
        .iter()
        .filter(|n| !matches!(**n, "runs.csv" | "sweep.json"))
    {
        let p = out.join(name);
        match std::fs::remove_file(&p) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(werr(&p, e)),
            _ => {}
        }
    }
    for sub in SWEEP_DIRS {
        let plots = out.join(sub);
        let Ok(entries) = std::fs::read_dir(&plots) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.extension().is_some_and(|x| x == "svg") {
                std::fs::remove_file(&p).map_err(|e| werr(&p, e))?;
            }
        }
    }
    Ok(())
}
