//! Reading a scenario: the file (regular, bounded: [`crate::read`]), UTF-8, the TOML parse,
//! serde deserialization, the shape check, validation, and the translation of every failure
//! into an [`InvalidScenario`](crate::InvalidScenario) that points at the offending key.
//!
//! The document is parsed once into a spanned tree ([`toml::de::DeTable`]); serde errors and
//! semantic findings name a key path, and the tree gives that path's span.

mod document;
mod serde_error;
mod shape;
mod syntax;
mod waypoints_file;

use std::path::Path;
use std::sync::Arc;

use serde::Deserialize;
use toml::de::DeTable;

use crate::config::Scenario;
use crate::diagnostic::{ScenarioError, Warning};
use crate::validate;
use document::Document;

/// A scenario that passed validation, with the warnings it raised.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The validated scenario.
    pub scenario: Scenario,
    /// Questionable settings that do not stop the run, in the order they were found.
    pub warnings: Vec<Warning>,
    /// The bytes of the files the scenario references (the waypoint CSV of
    /// `reference.file`), in the order read: the provenance hash covers them
    /// (`run::Provenance::of_inputs`).
    pub referenced: Vec<Vec<u8>>,
}

impl Scenario {
    /// Reads, parses and validates the scenario file at `path`: a regular file of at most
    /// [`crate::MAX_INPUT_BYTES`] bytes of UTF-8 text.
    pub fn from_path(path: &Path) -> Result<Loaded, ScenarioError> {
        let bytes = crate::read::read_input_file(path).map_err(|source| ScenarioError::Read {
            path: path.to_owned(),
            source,
        })?;
        Self::from_toml_bytes(&bytes, &path.display().to_string())
    }

    /// Parses and validates the scenario bytes `bytes`, which must be UTF-8 (an error at the
    /// first byte that is not); `file_name` names them in diagnostics.
    pub fn from_toml_bytes(bytes: &[u8], file_name: &str) -> Result<Loaded, ScenarioError> {
        match crate::read::utf8_text(bytes) {
            Ok(src) => Self::from_toml_str(src, file_name),
            Err(fault) => Err(syntax::utf8_error(&fault, file_name).into()),
        }
    }

    /// Parses and validates the scenario text `src`; `file_name` names it in diagnostics.
    pub fn from_toml_str(src: &str, file_name: &str) -> Result<Loaded, ScenarioError> {
        let arc: Arc<str> = Arc::from(src);
        let root = match DeTable::parse(src) {
            Ok(root) => root,
            Err(e) => return Err(syntax::syntax_error(src, &arc, file_name, &e).into()),
        };
        let doc = Document {
            src,
            arc: Arc::clone(&arc),
            file: file_name,
            root,
        };
        if let Some(e) = doc.sections_are_tables() {
            return Err(e.into());
        }
        let mut scenario = match Scenario::deserialize(doc.deserializer()) {
            Ok(s) => s,
            Err(e) => return Err(doc.serde_error(&e).into()),
        };
        if let Some(e) = doc.shape_matches(&scenario) {
            return Err(e.into());
        }
        let referenced: Vec<Vec<u8>> = waypoints_file::read_into(&doc, &mut scenario)
            .map_err(ScenarioError::Invalid)?
            .into_iter()
            .collect();
        let report = validate::check(&scenario);
        let mut errors = report.errors.into_iter().map(|f| doc.finding_error(f));
        if let Some(first) = errors.next() {
            return Err(first.with_related(errors.collect()).into());
        }
        let warnings = report
            .warnings
            .into_iter()
            .map(|f| doc.finding_warning(f))
            .collect();
        Ok(Loaded {
            scenario,
            warnings,
            referenced,
        })
    }
}

/// Parses `src` and deserializes it as `T`, with the located errors of a scenario file: for
/// another plant family's schema (`crate::planar`), which shares the loader's diagnostics.
pub(crate) fn deserialize_located<T: serde::de::DeserializeOwned>(
    src: &str,
    file_name: &str,
) -> Result<T, ScenarioError> {
    let arc: Arc<str> = Arc::from(src);
    let root = match DeTable::parse(src) {
        Ok(root) => root,
        Err(e) => return Err(syntax::syntax_error(src, &arc, file_name, &e).into()),
    };
    let doc = Document {
        src,
        arc: Arc::clone(&arc),
        file: file_name,
        root,
    };
    T::deserialize(doc.deserializer()).map_err(|e| doc.serde_error(&e).into())
}

/// The located error of `findings` (the first, with the others attached) in `src`, or
/// `None` if there are none: for another plant family's checks.
pub(crate) fn located_findings(
    src: &str,
    file_name: &str,
    findings: Vec<crate::validate::Finding>,
) -> Option<ScenarioError> {
    let arc: Arc<str> = Arc::from(src);
    let root = DeTable::parse(src).ok()?;
    let doc = Document {
        src,
        arc,
        file: file_name,
        root,
    };
    let mut errors = findings.into_iter().map(|f| doc.finding_error(f));
    let first = errors.next()?;
    Some(first.with_related(errors.collect()).into())
}

/// One step of a key path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Seg {
    Key(String),
    Index(usize),
}

/// Parses `a.b[1].c` into segments (keys of the schema never contain `.` or `[`).
pub(crate) fn parse_path(path: &str) -> Vec<Seg> {
    let mut segs = Vec::new();
    for part in path.split('.').filter(|p| !p.is_empty()) {
        let mut pieces = part.split('[');
        if let Some(key) = pieces.next().filter(|k| !k.is_empty()) {
            segs.push(Seg::Key(key.to_owned()));
        }
        for idx in pieces {
            if let Ok(i) = idx.trim_end_matches(']').parse() {
                segs.push(Seg::Index(i));
            }
        }
    }
    segs
}

/// Formats segments as a dotted path with `[i]` indices.
pub(crate) fn format_path(segs: &[Seg]) -> String {
    let mut out = String::new();
    for seg in segs {
        match seg {
            Seg::Key(k) => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(k);
            }
            Seg::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_round_trip() {
        for p in [
            "name",
            "thrusters.trigger",
            "controller.gains[1]",
            "a.b[2][0].c",
        ] {
            assert_eq!(format_path(&parse_path(p)), p);
        }
        assert_eq!(
            parse_path("controller.gains[1]"),
            vec![
                Seg::Key("controller".into()),
                Seg::Key("gains".into()),
                Seg::Index(1)
            ]
        );
    }
}
