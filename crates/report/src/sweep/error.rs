//! Errors of reading a sweep file: each names the file, line and column, the key, what was
//! found and what is allowed, and carries the text so that `miette` can point at it.

use std::fmt;
use std::ops::Range;
use std::path::PathBuf;
use std::sync::Arc;

use miette::{Diagnostic, LabeledSpan, NamedSource, SourceCode, SourceSpan};
use oosim_scenario::ScenarioError;

/// A sweep file that cannot be used, with where and why.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{file}:{line}:{column}: {message}")]
pub struct InvalidSweep {
    /// The sweep file as given.
    pub file: String,
    /// The key the mistake is at (`param[2].uniform.low`, `runs`), empty for the whole file.
    pub key: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// One-line description.
    pub message: String,
    /// What is allowed there.
    pub allowed: String,
    /// The closest valid key, for a typo.
    pub suggestion: Option<String>,
    span: Range<usize>,
    source_code: NamedSource<Arc<str>>,
}

impl InvalidSweep {
    /// An error at byte range `span` of `src`.
    pub(crate) fn new(
        file: &str,
        src: &Arc<str>,
        span: Range<usize>,
        key: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        let loc = oosim_scenario::Location::new(src, "", span);
        Self {
            file: file.to_owned(),
            key: key.into(),
            line: loc.line,
            column: loc.column,
            message: message.into(),
            allowed: String::new(),
            suggestion: None,
            span: loc.span,
            source_code: NamedSource::new(file, Arc::clone(src)).with_language("TOML"),
        }
    }

    pub(crate) fn allowed(mut self, allowed: impl Into<String>) -> Self {
        self.allowed = allowed.into();
        self
    }

    pub(crate) fn suggest(mut self, suggestion: Option<String>) -> Self {
        self.suggestion = suggestion;
        self
    }
}

impl Diagnostic for InvalidSweep {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        Some(Box::new("oosim::sweep"))
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        oosim_scenario::help_text(self.suggestion.as_deref(), &self.allowed)
            .map(|h| Box::new(h) as Box<dyn fmt::Display>)
    }

    fn source_code(&self) -> Option<&dyn SourceCode> {
        Some(&self.source_code)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        let label = if self.key.is_empty() {
            "here".to_owned()
        } else {
            format!("`{}`", self.key)
        };
        Some(Box::new(std::iter::once(
            LabeledSpan::new_primary_with_span(Some(label), SourceSpan::from(self.span.clone())),
        )))
    }
}

/// Why a sweep could not be loaded.
#[derive(Debug, thiserror::Error, Diagnostic)]
#[non_exhaustive]
pub enum SweepError {
    /// A file could not be read.
    #[error("cannot read `{}`: {source}", path.display())]
    #[diagnostic(code(oosim::sweep::read))]
    Read {
        /// The path.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// The sweep file is not a valid sweep.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Invalid(Box<InvalidSweep>),
    /// A base scenario is not a valid scenario.
    #[error("base scenario of the sweep: {0}")]
    #[diagnostic(transparent)]
    Base(#[from] ScenarioError),
}

impl From<InvalidSweep> for SweepError {
    fn from(e: InvalidSweep) -> Self {
        SweepError::Invalid(Box::new(e))
    }
}

impl SweepError {
    /// The details of an invalid sweep file, if that is what this is.
    pub fn invalid(&self) -> Option<&InvalidSweep> {
        match self {
            SweepError::Invalid(e) => Some(e),
            _ => None,
        }
    }
}
