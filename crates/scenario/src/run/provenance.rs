//! Provenance of a run: the scenario as resolved (`scenario.toml`, every default written
//! out), the input file's SHA-256, the oosim version and the loader's warnings, all in
//! `summary.json` (docs/outputs.md, "Provenance"). Nothing here depends on the clock, so the
//! same input and seed give the same bytes.

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::config::Scenario;
use crate::diagnostic::Warning;

/// The version of oosim that wrote an output (`CARGO_PKG_VERSION`).
pub const OOSIM_VERSION: &str = env!("CARGO_PKG_VERSION");

/// One loader warning as recorded in `summary.json`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct WarningRecord {
    /// The warning class, e.g. `trigger_above_force` (docs/faults.md, "Warnings").
    pub code: String,
    /// The key it is about, e.g. `thrusters.trigger`.
    pub key: String,
    /// The loader's one-line message.
    pub message: String,
}

impl From<&Warning> for WarningRecord {
    fn from(w: &Warning) -> Self {
        Self {
            code: w.class.name().to_owned(),
            key: w.location.path.clone(),
            message: w.message.clone(),
        }
    }
}

/// What a run's outputs record about where its scenario came from.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Provenance {
    /// SHA-256 of the input file's bytes followed by those of every file it references
    /// (the waypoint CSV), lower-case hex; `None` for a scenario built in memory.
    pub scenario_sha256: Option<String>,
    /// The loader's warnings, in the order found.
    pub warnings: Vec<WarningRecord>,
    /// Comment lines (each starting with `# `) put before the resolved scenario in
    /// `scenario.toml`, e.g. which sweep run it is.
    pub header: String,
}

impl Provenance {
    /// The provenance of a file whose bytes are `bytes` and whose loader raised `warnings`.
    pub fn of_file(bytes: &[u8], warnings: &[Warning]) -> Self {
        Self::of_inputs(bytes, &[], warnings)
    }

    /// The provenance of a file whose bytes are `bytes`, referencing files whose bytes are
    /// `referenced` (`Loaded::referenced`), and whose loader raised `warnings`: the hash is
    /// of all of them in that order, so a changed waypoint file changes it.
    pub fn of_inputs(bytes: &[u8], referenced: &[Vec<u8>], warnings: &[Warning]) -> Self {
        let mut h = Sha256::new();
        h.update(bytes);
        for r in referenced {
            h.update(r);
        }
        Self {
            scenario_sha256: Some(hex(&h.finalize())),
            warnings: warnings.iter().map(WarningRecord::from).collect(),
            header: String::new(),
        }
    }
}

/// SHA-256 of `bytes` as 64 lower-case hex digits.
pub fn sha256_hex(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

fn hex(digest: &[u8]) -> String {
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// The scenario as resolved, every key written out with its value (defaults included), as
/// TOML that the loader reads back to an equal [`Scenario`]: the one serialiser of
/// `scenario.toml` (`oosim run`, `oosim sweep --only`).
pub fn resolved_toml(scenario: &Scenario) -> String {
    toml::to_string(scenario).expect("a validated scenario always serialises")
}
