//! TOML scenarios for oosim: the schema ([`config`]), loading with precise diagnostics
//! ([`Scenario::from_path`], [`Scenario::from_toml_str`]) and validation.
//!
//! Nothing here prints or exits: a bad file is a [`ScenarioError`] value that the CLI renders
//! with `miette::Report`; questionable settings are [`Warning`]s in [`Loaded`].
//!
//! ```
//! let src = "name = \"hold\"\nduration = 10.0\n[reference]\nkind = \"hold\"\nposition = 1.0\n";
//! let loaded = oosim_scenario::Scenario::from_toml_str(src, "hold.toml").unwrap();
//! assert_eq!(loaded.scenario.thrusters.force, 50.0);
//!
//! let err = oosim_scenario::Scenario::from_toml_str(&src.replace("10.0", "-1.0"), "bad.toml").unwrap_err();
//! assert_eq!(err.path(), Some("duration"));
//! assert_eq!((err.line(), err.column()), (Some(2), Some(12)));
//! ```
#![warn(missing_docs)]

pub mod assemble;
pub mod config;
mod diagnostic;
mod load;
mod out_name;
pub mod planar;
mod read;
pub mod run;
mod validate;

pub use config::Scenario;
pub use diagnostic::{
    closest, edit_distance, help_text, line_column, ErrorClass, InvalidScenario, Location,
    ScenarioError, Warning, WarningClass,
};
pub use load::Loaded;
pub use out_name::{name_fault, out_dir_under, MAX_NAME_BYTES, PLAIN_NAME};
pub use read::{read_input_file, utf8_text, Utf8Fault, MAX_INPUT_BYTES};
pub use validate::{G0, MAX_THRUST_ACCELERATION, MAX_TRAJECTORY_ROWS, RTOL_RANGE};
