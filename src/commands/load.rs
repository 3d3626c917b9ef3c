//! Loading a scenario at the CLI edge: errors and warnings rendered with miette.

use std::error::Error;
use std::fmt;
use std::path::Path;

use miette::{
    Diagnostic, LabeledSpan, MietteHandler, MietteHandlerOpts, ReportHandler, Severity, SourceCode,
};
use oosim_scenario::run::Provenance;
use oosim_scenario::{Scenario, ScenarioError};

/// A diagnostic rendered by miette's handler, with colour and Unicode only where the terminal
/// supports them (`NO_COLOR` is honoured) and without wrapping: the headline
/// `file:line:column: message` stays on one line, so logs of overnight runs can be grepped.
/// A cause whose text the headline already quotes (`cannot read ... : No such file or
/// directory`) is not printed a second time as a `╰─▶` line.
pub struct Rendered<'a>(pub &'a dyn Diagnostic);

fn handler() -> MietteHandler {
    MietteHandlerOpts::new().wrap_lines(false).build()
}

impl fmt::Display for Rendered<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        handler().debug(&Deduplicated(self.0), f)
    }
}

/// `inner` with its cause chain cut where the message already contains the cause's text.
struct Deduplicated<'a>(&'a dyn Diagnostic);

impl fmt::Debug for Deduplicated<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.0, f)
    }
}

impl fmt::Display for Deduplicated<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self.0, f)
    }
}

impl Error for Deduplicated<'_> {
    fn source(&self) -> Option<&(dyn Error + 'static)> {
        let cause = self.0.source()?;
        if self.0.to_string().contains(&cause.to_string()) {
            None
        } else {
            Some(cause)
        }
    }
}

impl Diagnostic for Deduplicated<'_> {
    fn code<'b>(&'b self) -> Option<Box<dyn fmt::Display + 'b>> {
        self.0.code()
    }
    fn severity(&self) -> Option<Severity> {
        self.0.severity()
    }
    fn help<'b>(&'b self) -> Option<Box<dyn fmt::Display + 'b>> {
        self.0.help()
    }
    fn url<'b>(&'b self) -> Option<Box<dyn fmt::Display + 'b>> {
        self.0.url()
    }
    fn source_code(&self) -> Option<&dyn SourceCode> {
        self.0.source_code()
    }
    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        self.0.labels()
    }
    fn related<'b>(&'b self) -> Option<Box<dyn Iterator<Item = &'b dyn Diagnostic> + 'b>> {
        self.0.related()
    }
    fn diagnostic_source(&self) -> Option<&dyn Diagnostic> {
        let cause = self.0.diagnostic_source()?;
        if self.0.to_string().contains(&cause.to_string()) {
            None
        } else {
            Some(cause)
        }
    }
}

/// Loads `path`, printing warnings; on error prints the diagnostic and returns `None`.
pub fn load(path: &Path) -> Option<Scenario> {
    load_with_provenance(path).map(|(s, _)| s)
}

/// [`load`], with the provenance of the file (its SHA-256 and the warnings) for the outputs.
/// The file is read once: the bytes hashed are the bytes validated.
pub fn load_with_provenance(path: &Path) -> Option<(Scenario, Provenance)> {
    let loaded = oosim_scenario::read_input_file(path)
        .map_err(|source| ScenarioError::Read {
            path: path.to_owned(),
            source,
        })
        .and_then(|bytes| {
            Scenario::from_toml_bytes(&bytes, &path.display().to_string()).map(|l| {
                let p = Provenance::of_inputs(&bytes, &l.referenced, &[]);
                (l, p)
            })
        });
    match loaded {
        Ok((loaded, mut provenance)) => {
            for w in &loaded.warnings {
                eprintln!("{}", Rendered(w));
            }
            provenance.warnings = loaded.warnings.iter().map(Into::into).collect();
            Some((loaded.scenario, provenance))
        }
        Err(e) => {
            eprintln!("{}", Rendered(&e));
            None
        }
    }
}
