//! `oosim.Scenario`: a validated scenario and its value tree. `set` edits the tree at a
//! dotted key path, exactly as a sweep parameter does, and reloads it through the loader, so a
//! set value obeys every rule a hand-written file does.

use std::path::PathBuf;

use oosim_report::sweep::KeyPath;
use oosim_scenario::{help_text, ErrorClass, Scenario};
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
        let loaded = Scenario::from_toml_str(text, file).map_err(|e| scenario_error(&e))?;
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
                    oosim_scenario::ScenarioError::Read {
                        path: path.clone(),
                        source,
                    }
                })?;
                Scenario::from_toml_bytes(&bytes, &file).map(|l| (l, bytes))
            })
            .map_err(|e| scenario_error(&e))?;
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
            Err(err) => {
                let Some(inv) = err.invalid() else {
                    return Err(scenario_error(&err));
                };
                // The same classification as a sweep's key check: a structural mistake at
                // this key is the key's fault; anything else is the loader's own message.
                let p = path.to_string();
                let related = inv.location.path == p
                    || inv.location.path.starts_with(&format!("{p}."))
                    || inv.location.path.starts_with(&format!("{p}["))
                    || p.starts_with(&format!("{}.", inv.location.path));
                let structural = matches!(
                    inv.class,
                    ErrorClass::UnknownKey
                        | ErrorClass::WrongType
                        | ErrorClass::WrongLength
                        | ErrorClass::UnknownVariant
                        | ErrorClass::MissingKey
                );
                if !(related && structural) {
                    return Err(scenario_error(&err));
                }
                let (message, suggestion) = if inv.class == ErrorClass::UnknownKey {
                    let parent = p.rsplit_once('.').map_or("", |(a, _)| a);
                    let s = inv.suggestion.as_ref().map(|s| {
                        if parent.is_empty() {
                            s.clone()
                        } else {
                            format!("{parent}.{s}")
                        }
                    });
                    (format!("`{p}` is not a key of the scenario"), s)
                } else {
                    (
                        format!("`{p}` = {value}: {}", inv.message),
                        inv.suggestion.clone(),
                    )
                };
                Err(set_error(key, message, inv.allowed.clone(), suggestion))
            }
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
