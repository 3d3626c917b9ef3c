//! The error type of the planar family: a parameter out of range.

/// A planar plant, robot or thruster parameter out of range, with where and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanarError {
    /// A parameter is outside its allowed range.
    #[error("{name} = {value} is invalid: it must be {expected}")]
    InvalidParameter {
        /// Which parameter, as in the configuration (for example `"robots[1].reach"`).
        name: String,
        /// The value given (in the parameter's own unit).
        value: f64,
        /// The allowed range, in words.
        expected: &'static str,
    },
}

/// Returns [`PlanarError::InvalidParameter`] unless `ok`.
pub(crate) fn check(
    ok: bool,
    name: impl FnOnce() -> String,
    value: f64,
    expected: &'static str,
) -> Result<(), PlanarError> {
    if ok {
        Ok(())
    } else {
        Err(PlanarError::InvalidParameter {
            name: name(),
            value,
            expected,
        })
    }
}
