//! Reading a planar scenario file: the same reader, TOML parser and located diagnostics as
//! the one-dimensional scenarios, then the planar checks.

use std::path::Path;

use toml::de::{DeTable, DeValue};

use super::config::PlanarScenario;
use super::validate;
use crate::diagnostic::ScenarioError;

/// Whether the TOML text `src` declares `[plant] kind = "planar"` (false for text that does
/// not parse: the one-dimensional loader then reports the syntax error).
pub fn is_planar(src: &str) -> bool {
    let Ok(root) = DeTable::parse(src) else {
        return false;
    };
    let plant = root.get_ref().iter().find(|(k, _)| k.get_ref() == "plant");
    let Some((_, plant)) = plant else {
        return false;
    };
    let DeValue::Table(t) = plant.get_ref() else {
        return false;
    };
    t.iter().any(|(k, v)| {
        k.get_ref() == "kind" && matches!(v.get_ref(), DeValue::String(s) if s == "planar")
    })
}

impl PlanarScenario {
    /// Parses and checks the planar scenario text `src`; `file_name` names it in diagnostics.
    /// Every error names the file, line, column and key and says what is allowed.
    pub fn from_toml_str(src: &str, file_name: &str) -> Result<Self, ScenarioError> {
        let scenario: PlanarScenario = crate::load::deserialize_located(src, file_name)?;
        let findings = validate::check(&scenario);
        match crate::load::located_findings(src, file_name, findings) {
            Some(e) => Err(e),
            None => Ok(scenario),
        }
    }

    /// Reads (a regular file of at most [`crate::MAX_INPUT_BYTES`] bytes of UTF-8) and checks
    /// the planar scenario at `path`. Returns the scenario and the bytes read.
    pub fn from_path(path: &Path) -> Result<(Self, Vec<u8>), ScenarioError> {
        let bytes = crate::read::read_input_file(path).map_err(|source| ScenarioError::Read {
            path: path.to_owned(),
            source,
        })?;
        let name = path.display().to_string();
        let src = match crate::read::utf8_text(&bytes) {
            Ok(src) => src,
            // The shared loader's located UTF-8 error (it fails on the same byte).
            Err(_) => {
                return Err(crate::Scenario::from_toml_bytes(&bytes, &name)
                    .expect_err("the bytes are not UTF-8"))
            }
        };
        let s = Self::from_toml_str(src, &name)?;
        Ok((s, bytes))
    }
}
