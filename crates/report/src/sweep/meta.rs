//! `sweep.json`: what a sweep directory holds, so that `--resume` and `oosim merge` can check
//! that rows belong together.

use std::path::Path;

use oosim_scenario::run::{sha256_hex, Storage, WarningRecord, OOSIM_VERSION};
use oosim_scenario::Scenario;
use serde::{Deserialize, Serialize};

use super::spec::{Mode, Sweep};

/// The `K/N` slice of a sweep's runs: run indices `k` with `k % N == K - 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 1-based slice number, `1 <= index <= count`.
    pub index: u64,
    /// Number of slices.
    pub count: u64,
}

impl Shard {
    /// Parses `K/N` with `1 <= K <= N`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let bad = || format!("bad shard `{text}`: write K/N with 1 <= K <= N, e.g. 3/16");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let index: u64 = k.trim().parse().map_err(|_| bad())?;
        let count: u64 = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }

    /// Whether run `run` belongs to this slice.
    pub fn contains(&self, run: u64) -> bool {
        run % self.count == self.index - 1
    }
}

/// The contents of `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepMeta {
    /// Format tag.
    pub format: String,
    /// Sweep name.
    pub name: String,
    /// The sweep file as given on the command line (for the re-run commands of the report).
    pub sweep_file: String,
    /// Fingerprint of the sweep file and its base scenarios (see [`Sweep::fingerprint`]).
    pub fingerprint: String,
    /// `"grid"` or `"monte_carlo"`.
    pub mode: String,
    /// The Monte Carlo seed.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub seed: Option<u64>,
    /// Runs of the whole sweep (all shards).
    pub runs_total: u64,
    /// Base labels.
    pub bases: Vec<String>,
    /// Parameter names (runs.csv columns).
    pub params: Vec<String>,
    /// The slice this directory holds, or none for the whole sweep.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub shard: Option<Shard>,
    /// Whether every run of the slice is in runs.csv.
    pub complete: bool,
    /// The oosim version that ran the sweep.
    #[serde(default)]
    pub oosim_version: String,
    /// SHA-256 of the sweep file's bytes (hex).
    #[serde(default)]
    pub sweep_sha256: String,
    /// Per base, in file order: its file, the SHA-256 of its bytes and its loader warnings.
    #[serde(default)]
    pub base_files: Vec<BaseProvenance>,
}

/// The provenance of one base scenario of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BaseProvenance {
    /// The base's label.
    pub label: String,
    /// SHA-256 of the base file's bytes (hex).
    pub sha256: String,
    /// The loader's warnings for the base, `{code, key, message}`.
    pub warnings: Vec<WarningRecord>,
}

/// SHA-256 (hex) of the file at `path`, or the empty string if it cannot be read any more.
fn file_sha256(path: &Path) -> String {
    oosim_scenario::read_input_file(path).map_or_else(|_| String::new(), |b| sha256_hex(&b))
}

/// The loader's warnings for each base of `sweep`, in file order: `(label, warnings)`.
pub fn base_warnings(sweep: &Sweep) -> Vec<(String, Vec<oosim_scenario::Warning>)> {
    sweep
        .bases
        .iter()
        .map(|b| {
            let w = Scenario::from_path(&b.path).map_or_else(|_| Vec::new(), |l| l.warnings);
            (b.label.clone(), w)
        })
        .collect()
}

/// The format tag of sweep.json.
pub const FORMAT: &str = "oosim-sweep-1";

impl SweepMeta {
    /// The metadata of `sweep` run as `shard`.
    pub fn new(sweep: &Sweep, shard: Option<Shard>) -> Self {
        let (mode, seed) = match sweep.mode {
            Mode::Grid => ("grid", None),
            Mode::MonteCarlo { seed, .. } => ("monte_carlo", Some(seed)),
        };
        Self {
            format: FORMAT.to_owned(),
            name: sweep.name.clone(),
            sweep_file: sweep.file.display().to_string(),
            fingerprint: sweep.fingerprint.clone(),
            mode: mode.to_owned(),
            seed,
            runs_total: sweep.runs(),
            bases: sweep.bases.iter().map(|b| b.label.clone()).collect(),
            params: sweep.params.iter().map(|p| p.name.clone()).collect(),
            shard,
            complete: false,
            oosim_version: OOSIM_VERSION.to_owned(),
            sweep_sha256: file_sha256(&sweep.file),
            base_files: base_warnings(sweep)
                .into_iter()
                .zip(&sweep.bases)
                .map(|((label, w), b)| BaseProvenance {
                    label,
                    sha256: file_sha256(&b.path),
                    warnings: w.iter().map(WarningRecord::from).collect(),
                })
                .collect(),
        }
    }

    /// Reads `dir/sweep.json`.
    pub fn read(dir: &Path) -> Result<Self, String> {
        let path = dir.join("sweep.json");
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let meta: Self = serde_json::from_str(&text)
            .map_err(|e| format!("{}: not a sweep.json: {e}", path.display()))?;
        if meta.format != FORMAT {
            return Err(format!(
                "{}: format `{}`, expected `{FORMAT}`",
                path.display(),
                meta.format
            ));
        }
        Ok(meta)
    }

    /// Writes `dir/sweep.json` atomically.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        self.write_on(&Storage::disk(), dir)
    }

    /// [`SweepMeta::write`] through `storage`.
    pub fn write_on(&self, storage: &Storage, dir: &Path) -> std::io::Result<()> {
        let mut text = serde_json::to_string_pretty(self).map_err(std::io::Error::other)?;
        text.push('\n');
        storage.write_atomic(&dir.join("sweep.json"), text.as_bytes())
    }
}
