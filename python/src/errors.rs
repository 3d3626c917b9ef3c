//! The package's exceptions, and the translation of the library crates' errors into them
//! with the fields the CLI prints: file, line, column, key, message, what is allowed.

use miette::{Diagnostic, GraphicalReportHandler, GraphicalTheme};
use oosim_report::sweep::{InvalidSweep, SweepError};
use oosim_scenario::ScenarioError as LoadError;
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

create_exception!(
    oosim,
    ScenarioError,
    PyValueError,
    "Bad input: a scenario or sweep file (or a `set`) that the loader rejects. Attributes: \
     file, line, column (1-based; None where unknown), key (dotted path), message (one line), \
     allowed, suggestion, report (the full diagnostic as the CLI prints it)."
);
create_exception!(
    oosim,
    RunError,
    PyRuntimeError,
    "A run that started but failed part-way (non-finite state, step underflow, Zeno, ...). \
     `run` holds the partial run, `message` the reason."
);

/// The diagnostic drawn as the CLI draws it, without colour (Unicode frames, no wrapping).
pub fn render(d: &dyn Diagnostic) -> String {
    let mut out = String::new();
    let handler = GraphicalReportHandler::new_themed(GraphicalTheme::unicode_nocolor())
        .with_width(usize::MAX);
    if handler.render_report(&mut out, d).is_err() {
        out = d.to_string();
    }
    out
}

/// The fields of a `ScenarioError`.
#[derive(Debug, Default, Clone)]
pub struct Fields {
    /// The headline, `file:line:column: message` where the place is known (`str(e)`).
    pub headline: String,
    /// The file as named to the loader.
    pub file: Option<String>,
    /// 1-based line.
    pub line: Option<usize>,
    /// 1-based column.
    pub column: Option<usize>,
    /// Dotted key path.
    pub key: Option<String>,
    /// One-line description.
    pub message: String,
    /// What is allowed there.
    pub allowed: String,
    /// The closest valid key or value.
    pub suggestion: Option<String>,
    /// The whole diagnostic, as the CLI draws it.
    pub report: String,
}

impl Fields {
    /// Raises `ScenarioError` with these fields.
    pub fn into_err(self) -> PyErr {
        Python::attach(|py| {
            let err = ScenarioError::new_err(self.headline.clone());
            let v = err.value(py);
            let set = |k: &str, val: Py<PyAny>| v.setattr(k, val);
            let res = (|| -> PyResult<()> {
                set("file", self.file.into_pyobject(py)?.into_any().unbind())?;
                set("line", self.line.into_pyobject(py)?.into_any().unbind())?;
                set("column", self.column.into_pyobject(py)?.into_any().unbind())?;
                set("key", self.key.into_pyobject(py)?.into_any().unbind())?;
                set(
                    "message",
                    self.message.into_pyobject(py)?.into_any().unbind(),
                )?;
                set(
                    "allowed",
                    self.allowed.into_pyobject(py)?.into_any().unbind(),
                )?;
                set(
                    "suggestion",
                    self.suggestion.into_pyobject(py)?.into_any().unbind(),
                )?;
                set("report", self.report.into_pyobject(py)?.into_any().unbind())?;
                Ok(())
            })();
            match res {
                Ok(()) => err,
                Err(e) => e,
            }
        })
    }
}

/// A scenario loader error as `ScenarioError`.
pub fn scenario_error(e: &LoadError) -> PyErr {
    let mut f = Fields {
        headline: e.to_string(),
        message: e.to_string(),
        report: render(e),
        ..Fields::default()
    };
    if let Some(inv) = e.invalid() {
        f.file = Some(inv.file.clone());
        f.line = Some(inv.location.line);
        f.column = Some(inv.location.column);
        f.key = Some(inv.location.path.clone());
        f.message = inv.message.clone();
        f.allowed = inv.allowed.clone();
        f.suggestion = inv.suggestion.clone();
    } else if let LoadError::Read { path, .. } = e {
        f.file = Some(path.display().to_string());
    }
    f.into_err()
}

/// A sweep file error as `ScenarioError`.
pub fn sweep_error(e: &SweepError) -> PyErr {
    match e {
        SweepError::Base(b) => scenario_error(b),
        SweepError::Invalid(inv) => invalid_sweep(inv),
        other => Fields {
            headline: other.to_string(),
            message: other.to_string(),
            report: render(other),
            file: match other {
                SweepError::Read { path, .. } => Some(path.display().to_string()),
                _ => None,
            },
            ..Fields::default()
        }
        .into_err(),
    }
}

fn invalid_sweep(inv: &InvalidSweep) -> PyErr {
    Fields {
        headline: inv.to_string(),
        file: Some(inv.file.clone()),
        line: Some(inv.line),
        column: Some(inv.column),
        key: Some(inv.key.clone()),
        message: inv.message.clone(),
        allowed: inv.allowed.clone(),
        suggestion: inv.suggestion.clone(),
        report: render(inv),
    }
    .into_err()
}
