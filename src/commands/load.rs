//! Loading a scenario at the CLI edge: errors and warnings rendered with miette.

use std::fmt;
use std::path::Path;

use miette::{Diagnostic, MietteHandler, MietteHandlerOpts, ReportHandler};
use oosim_scenario::Scenario;

/// A diagnostic rendered by miette's handler, with colour and Unicode only where the terminal
/// supports them (`NO_COLOR` is honoured) and without wrapping: the headline
/// `file:line:column: message` stays on one line, so logs of overnight runs can be grepped.
pub struct Rendered<'a>(pub &'a dyn Diagnostic);

fn handler() -> MietteHandler {
    MietteHandlerOpts::new().wrap_lines(false).build()
}

impl fmt::Display for Rendered<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        handler().debug(self.0, f)
    }
}

/// Loads `path`, printing warnings; on error prints the diagnostic and returns `None`.
pub fn load(path: &Path) -> Option<Scenario> {
    match Scenario::from_path(path) {
        Ok(loaded) => {
            for w in &loaded.warnings {
                eprintln!("{}", Rendered(w));
            }
            Some(loaded.scenario)
        }
        Err(e) => {
            eprintln!("{}", Rendered(&e));
            None
        }
    }
}
