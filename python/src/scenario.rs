//! `oosim.Scenario`: a validated scenario and its value tree. `set` edits the tree at a
//! dotted key path, exactly as a sweep parameter does, and reloads it through the loader, so a
//! set value obeys every rule a hand-written file does.

use std::path::PathBuf;

use oosim_report::sweep::{key_mistake, KeyPath};
use oosim_scenario::{help_text, Scenario};
use pyo3::prelude::*;
use toml::Table;

use crate::convert::py_to_toml;
use crate::errors::{scenario_error, Fields};

/// A scenario, validated by the same loader as `oosim run`.
#[pyclass(name = "Scenario", module = "oosim._oosim", frozen)]
#[derive(Clone)]
pub struct PyScenario {
    /// The validated scenario (what runs).
    pub scenario: Scenario,
    /// Its value tree, every default filled in (what `set` edits and `to_toml` writes).
    pub tree: Table,
    /// The name diagnostics give the file.
    pub file: String,
    /// The loader's warnings, one line each.
    pub warnings: Vec<String>,
    /// What the outputs record of its source (the SHA-256 of the bytes loaded, the warnings),
    /// as `oosim run` records it for a file.
    pub provenance: oosim_scenario::run::Provenance,
}

impl PyScenario {
    fn from_text(text: &str, file: &str) -> PyResult<Self> {
        let loaded = Scenario::from_toml_str(text, file).map_err(|e| load_error(&e, text, file))?;
        Self::from_loaded(loaded, file, text.as_bytes())
    }

    /// `bytes` are the source that was validated (hashed for the outputs' provenance).
    fn from_loaded(loaded: oosim_scenario::Loaded, file: &str, bytes: &[u8]) -> PyResult<Self> {
        let tree = Table::try_from(&loaded.scenario).map_err(|e| {
            pyo3::exceptions::PyRuntimeError::new_err(format!(
                "cannot express the scenario as TOML: {e}"
            ))
        })?;
        Ok(Self {
            scenario: loaded.scenario,
            tree,
            file: file.to_owned(),
            warnings: loaded.warnings.iter().map(ToString::to_string).collect(),
            provenance: oosim_scenario::run::Provenance::of_file(bytes, &loaded.warnings),
        })
    }
}

/// Where `[plant] kind = "planar"` stands in `text` (1-based line and column of the
/// value), if it does: a planar scenario.
fn planar_kind_at(text: &str) -> Option<(usize, usize)> {
    use toml::de::{DeTable, DeValue};
    let root = DeTable::parse(text).ok()?;
    let (_, plant) = root
        .get_ref()
        .iter()
        .find(|(k, _)| k.get_ref() == "plant")?;
    let DeValue::Table(t) = plant.get_ref() else {
        return None;
    };
    let (_, kind) = t.iter().find(|(k, _)| k.get_ref() == "kind")?;
    matches!(kind.get_ref(), DeValue::String(s) if s == "planar")
        .then(|| oosim_scenario::line_column(text, kind.span().start))
}

/// The loader's error `e` on the scenario text `text` of `file` as `ScenarioError`; for a
/// planar scenario, which the Python package does not run yet, an error saying so, at its
/// `kind = "planar"`.
fn load_error(e: &oosim_scenario::ScenarioError, text: &str, file: &str) -> PyErr {
    let Some((line, column)) = planar_kind_at(text) else {
        return scenario_error(e);
    };
    let message =
        "a planar scenario (`[plant] kind = \"planar\"`) runs from the command line only \
                   for now: `oosim run` it; the Python package runs the one-dimensional scenarios"
            .to_owned();
    let headline = format!("{file}:{line}:{column}: {message}");
    Fields {
        report: headline.clone(),
        headline,
        file: Some(file.to_owned()),
        line: Some(line),
        column: Some(column),
        key: Some("plant.kind".to_owned()),
        message,
        allowed: "`free_flyers` or `rigid` from Python".to_owned(),
        suggestion: None,
    }
    .into_err()
}

/// A `set` that cannot be applied, with the message `oosim sweep` gives the same key.
fn set_error(path: &str, message: String, allowed: String, suggestion: Option<String>) -> PyErr {
    let help = help_text(suggestion.as_deref(), &allowed);
    Fields {
        headline: message.clone(),
        key: Some(path.to_owned()),
        report: match &help {
            Some(h) => format!("{message}\nhelp: {h}"),
            None => message.clone(),
        },
        message,
        allowed,
        suggestion,
        ..Fields::default()
    }
    .into_err()
}

#[pymethods]
impl PyScenario {
    /// Loads and validates the scenario file at `path`.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let file = path.display().to_string();
        // Read once, as the CLI does: the bytes hashed are the bytes validated.
        let (loaded, bytes) = py
            .detach(|| {
                let bytes = oosim_scenario::read_input_file(&path).map_err(|source| {
                    (
                        oosim_scenario::ScenarioError::Read {
                            path: path.clone(),
                            source,
                        },
                        Vec::new(),
                    )
                })?;
                match Scenario::from_toml_bytes(&bytes, &file) {
                    Ok(l) => Ok((l, bytes)),
                    Err(e) => Err((e, bytes)),
                }
            })
            .map_err(|(e, bytes)| load_error(&e, &String::from_utf8_lossy(&bytes), &file))?;
        Self::from_loaded(loaded, &file, &bytes)
    }

    /// Parses and validates scenario TOML text; `name` names it in messages.
    #[staticmethod]
    #[pyo3(signature = (text, name = "<string>"))]
    fn from_toml(text: &str, name: &str) -> PyResult<Self> {
        Self::from_text(text, name)
    }

    /// A new scenario with the value at the dotted key path `key` (`controller.gains[0]`,
    /// `thrusters.trigger`) replaced by `value`, validated by the loader. A key that is not a
    /// scenario key, an index past the end of an array, a wrong type or length raise
    /// `ScenarioError` with the message `oosim sweep` gives the same key; a value out of
    /// range raises the loader's error.
    fn set(&self, key: &str, value: &Bound<'_, PyAny>) -> PyResult<Self> {
        let value = py_to_toml(value)?;
        let path =
            KeyPath::parse(key).map_err(|e| set_error(key, e.message, e.allowed, e.suggestion))?;
        let mut tree = self.tree.clone();
        path.set(&mut tree, value.clone())
            .map_err(|e| set_error(key, e.message, e.allowed, e.suggestion))?;
        let text = toml::to_string(&tree)
            .map_err(|e| set_error(key, format!("`{key}`: {e}"), String::new(), None))?;
        // Diagnostics of the edited tree point into `to_toml()`'s text, not the file.
        let edited = format!("{} (with `{key}` set)", self.file);
        match Scenario::from_toml_str(&text, &edited) {
            Ok(loaded) => Self::from_loaded(loaded, &self.file, text.as_bytes()),
            // The same classification as a sweep's key check: a structural mistake at this
            // key is the key's fault; anything else is the loader's own message.
            Err(err) => Err(match key_mistake(&err, &path, &value, "") {
                Some(m) => set_error(key, m.message, m.allowed, m.suggestion),
                None => scenario_error(&err),
            }),
        }
    }

    /// The value at the dotted key path `key`, or None.
    fn get(&self, py: Python<'_>, key: &str) -> PyResult<Py<PyAny>> {
        let path =
            KeyPath::parse(key).map_err(|e| set_error(key, e.message, e.allowed, e.suggestion))?;
        match path.get(&self.tree) {
            None => Ok(py.None()),
            Some(v) => {
                let json = serde_json::to_value(v)
                    .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
                crate::convert::json_to_py(py, &json)
            }
        }
    }

    /// The scenario as TOML text, every default written out; `Scenario.from_toml` of it is
    /// the same scenario.
    fn to_toml(&self) -> PyResult<String> {
        toml::to_string(&self.tree)
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
    }

    /// The scenario's name (`name` key).
    #[getter]
    fn name(&self) -> String {
        self.scenario.name.clone()
    }

    /// Simulated duration (s).
    #[getter]
    fn duration(&self) -> f64 {
        self.scenario.duration
    }

    /// The file name diagnostics give it.
    #[getter]
    fn file(&self) -> String {
        self.file.clone()
    }

    /// The loader's warnings (questionable but runnable settings), one line each.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, duration={} s, file={:?})",
            self.scenario.name, self.scenario.duration, self.file
        )
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.tree == other.tree
    }
}
