//! The one error type of this crate.

/// A controller, actuator or sensor parameter out of range. Every variant carries the numbers
/// needed to diagnose it.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControllerError {
    /// A parameter is outside its allowed range.
    #[error("{name} = {value} is invalid: it must be {expected}")]
    InvalidParameter {
        /// The parameter's name, as in the configuration (for example `"hysteresis"`).
        name: &'static str,
        /// The value given (in the parameter's own unit).
        value: f64,
        /// The allowed range, in words (for example `"finite and >= 0 N"`).
        expected: &'static str,
    },
}

/// Checks a parameter, returning [`ControllerError::InvalidParameter`] when `ok` is false.
pub(crate) fn check(
    ok: bool,
    name: &'static str,
    value: f64,
    expected: &'static str,
) -> Result<(), ControllerError> {
    if ok {
        Ok(())
    } else {
        Err(ControllerError::InvalidParameter {
            name,
            value,
            expected,
        })
    }
}
