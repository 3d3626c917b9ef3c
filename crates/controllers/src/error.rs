//! The one error type of this crate.

/// A controller, actuator or sensor parameter out of range, or a valve model pushed past its
/// fixed capacity. Every variant carries the numbers needed to diagnose it.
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
    /// A thruster's queue of lagged force changes is full: the command toggled more than
    /// `capacity` times within one lag. Only an ideal relay with a lag can do this; add
    /// hysteresis or a minimum on-time.
    #[error("thruster valve queue full ({capacity} pending changes) at t = {time} s: the command toggled {capacity} times within one lag; add hysteresis or a minimum on-time")]
    PendingOverflow {
        /// Time of the toggle that did not fit (s).
        time: f64,
        /// The queue's capacity.
        capacity: usize,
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
