//! Loading a scenario at the CLI edge: errors and warnings rendered with miette.

use std::path::Path;

use oosim_scenario::Scenario;

/// Loads `path`, printing warnings; on error prints the diagnostic and returns `None`.
pub fn load(path: &Path) -> Option<Scenario> {
    match Scenario::from_path(path) {
        Ok(loaded) => {
            for w in loaded.warnings {
                eprintln!("{:?}", miette::Report::new(w));
            }
            Some(loaded.scenario)
        }
        Err(e) => {
            eprintln!("{:?}", miette::Report::new(e));
            None
        }
    }
}
