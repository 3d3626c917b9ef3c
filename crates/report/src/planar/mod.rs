//! The planar section of `oosim paper`: every planar scenario run as `oosim run` runs it, its
//! configuration picture, XY paths, attitudes, allocation errors, firing rasters, tables and
//! an animated SVG (docs/reports.md, "The planar section").
//!
//! By responsibility: [`data`] runs a scenario and reads its files back; `drawing` holds the
//! bodies' shapes in their own frames; `configuration`, `plots`, `raster` and `animation`
//! make the figures; `section` the text, the tables and where the scenarios come from.

mod animation;
mod configuration;
pub mod data;
mod drawing;
mod plots;
mod raster;
mod section;

pub use animation::{animation, keyframe_rows, FRAMES, LOOP_SECONDS};
pub use configuration::picture as configuration;
pub use data::{on_intervals, run, run_all, Columns, EventRow, PlanarRun};
pub use plots::{attitude, paths, wrench_error, wrench_errors};
pub use raster::raster;
pub use section::{load_dir, section, sibling_dir, toml_files, worst_body_errors, PlanarInput};
