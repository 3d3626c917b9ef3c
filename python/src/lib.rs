//! `oosim._oosim`: the compiled part of the `oosim` Python package (PyO3, stable ABI from
//! CPython 3.9). It is a thin face over the library crates: scenarios are loaded and validated
//! by `oosim-scenario`, runs go through `oosim_scenario::run::simulate`, sweeps through the
//! plans and rows of `oosim_report::sweep`, the paper report through `oosim_report::paper`.
//! The pure-Python package (`python/oosim/`) builds DataFrames and the Dask route on top.
//! See docs/python.md.
#![warn(missing_docs)]

mod columns;
mod convert;
mod errors;
mod interrupt;
mod paper;
mod run;
mod scenario;
mod sweep;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _oosim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ScenarioError", py.get_type::<errors::ScenarioError>())?;
    m.add("RunError", py.get_type::<errors::RunError>())?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<sweep::SweepPlan>()?;
    m.add_function(wrap_pyfunction!(run::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(run::run_to_dir, m)?)?;
    m.add_function(wrap_pyfunction!(run::rust_run_seconds, m)?)?;
    m.add_function(wrap_pyfunction!(paper::paper, m)?)?;
    m.add_function(wrap_pyfunction!(convert::to_toml, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
