//! Reports for oosim: limit-cycle analysis of any run ([`limit_cycle`]), the closed-form
//! cycles of the on-off PD baseline ([`analytic`]), SVG plots ([`plot`]), and the documents
//! `oosim paper` and `oosim compare` write ([`paper`], [`compare`]). See docs/reports.md.
#![warn(missing_docs)]

pub mod analytic;
pub mod claims;
pub mod compare;
pub mod doc;
pub mod extrema;
pub mod figures;
pub mod format;
pub mod limit_cycle;
pub mod paper;
pub mod planar;
pub mod plot;
pub mod rounding;
pub mod runs;
pub mod series;
pub mod stats;
pub mod sweep;

/// What can go wrong while building a report.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// A scenario could not be assembled into a closed loop.
    #[error("scenario {name}: {message}")]
    Assemble {
        /// The run's label.
        name: String,
        /// The assembly error.
        message: String,
    },
    /// Writing an output failed.
    #[error("writing {path}: {source}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}
