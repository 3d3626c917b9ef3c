//! Errors and warnings of loading a scenario: each one names the file, the key path, the
//! 1-based line and column, what was found and what is allowed, and carries the source text
//! so that `miette` can render it with a labelled span.

use std::fmt;
use std::ops::Range;
use std::path::PathBuf;
use std::sync::Arc;

use miette::{Diagnostic, LabeledSpan, NamedSource, Severity, SourceCode, SourceSpan};

/// What kind of mistake a scenario file contains.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorClass {
    /// The file could not be read.
    Read,
    /// Not valid TOML (includes duplicate keys).
    Syntax,
    /// A key the schema does not have.
    UnknownKey,
    /// A string value (such as a `kind`) outside its set of allowed values.
    UnknownVariant,
    /// A value of the wrong TOML type.
    WrongType,
    /// A required key is absent.
    MissingKey,
    /// An array with the wrong number of elements.
    WrongLength,
    /// An infinite or NaN number.
    NotFinite,
    /// A number outside its physical or numerical range.
    OutOfRange,
    /// Values that are each valid but cannot mean what they say together.
    Conflict,
}

impl ErrorClass {
    /// Short snake_case name, also the last part of the diagnostic code.
    pub fn name(self) -> &'static str {
        match self {
            ErrorClass::Read => "read",
            ErrorClass::Syntax => "syntax",
            ErrorClass::UnknownKey => "unknown_key",
            ErrorClass::UnknownVariant => "unknown_variant",
            ErrorClass::WrongType => "wrong_type",
            ErrorClass::MissingKey => "missing_key",
            ErrorClass::WrongLength => "wrong_length",
            ErrorClass::NotFinite => "not_finite",
            ErrorClass::OutOfRange => "out_of_range",
            ErrorClass::Conflict => "conflict",
        }
    }
}

impl fmt::Display for ErrorClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Something questionable that does not stop the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum WarningClass {
    /// `thrusters.trigger` exceeds `thrusters.force`.
    TriggerAboveForce,
    /// The reference needs more acceleration than one thruster gives the whole assembly.
    ReferenceTooFast,
    /// `output.step` is longer than the run.
    OutputStepTooLong,
    /// The robots start at rest relative to a body whose reference starts moving, or other
    /// initial mismatches the controller has to absorb with thrusters.
    ReferenceStartsMoving,
    /// `thrusters.min_on_time` is not shorter than the run.
    MinOnTimeTooLong,
    /// A `thrusters.lag` is not shorter than the run: that thruster never acts.
    LagTooLong,
    /// The trapezoid reference starts at or after the end of the run.
    ReferenceStartsAfterEnd,
    /// The trapezoid reference is still moving at the end of the run.
    ReferenceEndsAfterRun,
}

impl WarningClass {
    /// Short snake_case name, also the last part of the diagnostic code.
    pub fn name(self) -> &'static str {
        match self {
            WarningClass::TriggerAboveForce => "trigger_above_force",
            WarningClass::ReferenceTooFast => "reference_too_fast",
            WarningClass::OutputStepTooLong => "output_step_too_long",
            WarningClass::ReferenceStartsMoving => "reference_starts_moving",
            WarningClass::MinOnTimeTooLong => "min_on_time_too_long",
            WarningClass::LagTooLong => "lag_too_long",
            WarningClass::ReferenceStartsAfterEnd => "reference_starts_after_end",
            WarningClass::ReferenceEndsAfterRun => "reference_ends_after_run",
        }
    }
}

impl fmt::Display for WarningClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Where in a file something is: the key path, its span and its 1-based line and column.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// Full dotted key path, e.g. `thrusters.trigger` or `controller.gains[1]`; empty for the
    /// top level of the file.
    pub path: String,
    /// Byte range the label points at.
    pub span: Range<usize>,
    /// 1-based line of the span's start.
    pub line: usize,
    /// 1-based column (in characters) of the span's start.
    pub column: usize,
}

impl Location {
    /// The location of `span` in `src`, for the key `path`.
    pub fn new(src: &str, path: impl Into<String>, span: Range<usize>) -> Self {
        let start = floor_char_boundary(src, span.start.min(src.len()));
        let end = floor_char_boundary(src, span.end.clamp(start, src.len()));
        let (line, column) = line_column(src, start);
        Self {
            path: path.into(),
            span: start..end,
            line,
            column,
        }
    }
}

fn floor_char_boundary(src: &str, mut i: usize) -> usize {
    while i > 0 && !src.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// 1-based line and column (counted in characters) of byte `offset` in `src`.
pub fn line_column(src: &str, offset: usize) -> (usize, usize) {
    let before = &src[..floor_char_boundary(src, offset.min(src.len()))];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

/// A scenario file that cannot be used, with everything needed to say why.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{file}:{line}:{column}: {message}", line = self.location.line, column = self.location.column)]
pub struct InvalidScenario {
    /// What kind of mistake.
    pub class: ErrorClass,
    /// The file name as given to the loader.
    pub file: String,
    /// Where the mistake is.
    pub location: Location,
    /// One-line description, naming the key path.
    pub message: String,
    /// What the file holds there (e.g. `-3.0`, `a string`, `1 element`).
    pub found: String,
    /// What the schema allows there (e.g. `> 0`, `one of: force, trigger`).
    pub allowed: String,
    /// The closest valid key or value, for unknown keys and values.
    pub suggestion: Option<String>,
    /// Further mistakes found in the same file, in the order they were checked.
    pub related: Vec<InvalidScenario>,
    source_code: NamedSource<Arc<str>>,
}

impl InvalidScenario {
    /// An error of `class` at `location` in the file `file` whose text is `src`.
    pub fn new(
        class: ErrorClass,
        file: &str,
        src: &Arc<str>,
        location: Location,
        message: String,
        found: String,
        allowed: String,
    ) -> Self {
        Self {
            class,
            file: file.to_owned(),
            location,
            message,
            found,
            allowed,
            suggestion: None,
            related: Vec::new(),
            source_code: NamedSource::new(file, Arc::clone(src)).with_language("TOML"),
        }
    }

    /// The same error with a suggestion.
    pub fn with_suggestion(mut self, suggestion: Option<String>) -> Self {
        self.suggestion = suggestion;
        self
    }

    /// The same error with further mistakes attached.
    pub fn with_related(mut self, related: Vec<InvalidScenario>) -> Self {
        self.related = related;
        self
    }

    /// The source text with its file name, as `miette` renders it.
    pub fn source_text(&self) -> &NamedSource<Arc<str>> {
        &self.source_code
    }

    fn label(&self) -> String {
        if self.found.is_empty() {
            self.class.name().replace('_', " ")
        } else {
            format!("found {}", self.found)
        }
    }
}

impl Diagnostic for InvalidScenario {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        Some(Box::new(format!("oosim::scenario::{}", self.class.name())))
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        help_text(self.suggestion.as_deref(), &self.allowed)
            .map(|h| Box::new(h) as Box<dyn fmt::Display>)
    }

    fn source_code(&self) -> Option<&dyn SourceCode> {
        Some(&self.source_code)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        let span = SourceSpan::from(self.location.span.clone());
        Some(Box::new(std::iter::once(
            LabeledSpan::new_primary_with_span(Some(self.label()), span),
        )))
    }

    fn related<'a>(&'a self) -> Option<Box<dyn Iterator<Item = &'a dyn Diagnostic> + 'a>> {
        if self.related.is_empty() {
            return None;
        }
        Some(Box::new(self.related.iter().map(|e| e as &dyn Diagnostic)))
    }
}

/// Why a scenario could not be loaded.
#[derive(Debug, thiserror::Error, Diagnostic)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario file `{}`: {source}", path.display())]
    #[diagnostic(code(oosim::scenario::read))]
    Read {
        /// The path given to the loader.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// The file was read but is not a valid scenario.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Invalid(Box<InvalidScenario>),
}

impl From<InvalidScenario> for ScenarioError {
    fn from(e: InvalidScenario) -> Self {
        ScenarioError::Invalid(Box::new(e))
    }
}

impl ScenarioError {
    /// What kind of mistake.
    pub fn class(&self) -> ErrorClass {
        match self {
            ScenarioError::Read { .. } => ErrorClass::Read,
            ScenarioError::Invalid(e) => e.class,
        }
    }

    /// The details of an invalid file, or `None` if it could not be read.
    pub fn invalid(&self) -> Option<&InvalidScenario> {
        match self {
            ScenarioError::Read { .. } => None,
            ScenarioError::Invalid(e) => Some(e),
        }
    }

    /// Where the mistake is, or `None` if the file could not be read.
    pub fn location(&self) -> Option<&Location> {
        self.invalid().map(|e| &e.location)
    }

    /// 1-based line of the mistake.
    pub fn line(&self) -> Option<usize> {
        self.location().map(|l| l.line)
    }

    /// 1-based column of the mistake.
    pub fn column(&self) -> Option<usize> {
        self.location().map(|l| l.column)
    }

    /// Full dotted key path of the mistake.
    pub fn path(&self) -> Option<&str> {
        self.location().map(|l| l.path.as_str())
    }

    /// The closest valid key or value, if there is one.
    pub fn suggestion(&self) -> Option<&str> {
        self.invalid().and_then(|e| e.suggestion.as_deref())
    }
}

/// A questionable but runnable scenario setting.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{file}:{line}:{column}: warning: {message}", line = self.location.line, column = self.location.column)]
pub struct Warning {
    /// What kind of issue.
    pub class: WarningClass,
    /// The file name as given to the loader.
    pub file: String,
    /// The key the warning is about.
    pub location: Location,
    /// One-line description, naming the key path and the numbers.
    pub message: String,
    source_code: NamedSource<Arc<str>>,
}

impl Warning {
    /// A warning of `class` at `location` in the file `file` whose text is `src`.
    pub fn new(
        class: WarningClass,
        file: &str,
        src: &Arc<str>,
        location: Location,
        message: String,
    ) -> Self {
        Self {
            class,
            file: file.to_owned(),
            location,
            message,
            source_code: NamedSource::new(file, Arc::clone(src)).with_language("TOML"),
        }
    }
}

impl Diagnostic for Warning {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        Some(Box::new(format!(
            "oosim::scenario::warning::{}",
            self.class.name()
        )))
    }

    fn severity(&self) -> Option<Severity> {
        Some(Severity::Warning)
    }

    fn source_code(&self) -> Option<&dyn SourceCode> {
        Some(&self.source_code)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        let span = SourceSpan::from(self.location.span.clone());
        Some(Box::new(std::iter::once(
            LabeledSpan::new_primary_with_span(Some("here".to_owned()), span),
        )))
    }
}

/// The help line of a diagnostic: the closest valid alternative, then what is allowed
/// (`did you mean `trigger`? allowed: ...`), or `None` when there is neither.
pub fn help_text(suggestion: Option<&str>, allowed: &str) -> Option<String> {
    let mut help = String::new();
    if let Some(s) = suggestion {
        help.push_str(&format!("did you mean `{s}`? "));
    }
    if !allowed.is_empty() {
        help.push_str(&format!("allowed: {allowed}"));
    }
    let help = help.trim_end();
    (!help.is_empty()).then(|| help.to_owned())
}

/// Optimal-string-alignment (restricted Damerau-Levenshtein) distance: insertions,
/// deletions, substitutions and transpositions of adjacent characters each cost 1.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            d[i][j] = (d[i - 1][j] + 1)
                .min(d[i][j - 1] + 1)
                .min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                d[i][j] = d[i][j].min(d[i - 2][j - 2] + 1);
            }
        }
    }
    d[a.len()][b.len()]
}

/// The candidate closest to `word`, if it is close enough to be a plausible typo: at most a
/// third of the word's length (and at least 1) edits away. Ties go to the first candidate.
pub fn closest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (word.chars().count() / 3).max(1);
    candidates
        .into_iter()
        .map(|c| (edit_distance(word, c), c))
        .filter(|&(d, _)| d <= limit)
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_known_values() {
        assert_eq!(edit_distance("", ""), 0);
        assert_eq!(edit_distance("abc", ""), 3);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("trigerr", "trigger"), 2);
        assert_eq!(edit_distance("ca", "ac"), 1);
        assert_eq!(edit_distance("reahc", "reach"), 1);
    }

    #[test]
    fn closest_picks_typos_and_rejects_strangers() {
        let keys = [
            "force",
            "trigger",
            "hysteresis",
            "min_on_time",
            "lag",
            "isp",
        ];
        assert_eq!(closest("trigerr", keys), Some("trigger"));
        assert_eq!(closest("forec", keys), Some("force"));
        assert_eq!(closest("colour", keys), None);
    }

    #[test]
    fn line_column_counts_from_one_in_characters() {
        let src = "a = 1\nbé = 2\n";
        assert_eq!(line_column(src, 0), (1, 1));
        assert_eq!(line_column(src, 6), (2, 1));
        let offset = src.find('=').unwrap();
        assert_eq!(line_column(src, offset), (1, 3));
        let second = src.rfind('=').unwrap();
        assert_eq!(line_column(src, second), (2, 4));
    }
}
