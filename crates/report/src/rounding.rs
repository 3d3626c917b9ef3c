//! Quantities that are zero analytically and only rounding noise numerically.
//!
//! With exact mass estimates the backstepping law gives the body `e0'' = -K0 S0` (docs/model.md,
//! "Backstepping controller"), so a run that starts on the reference keeps `e0 = 0` for all
//! time; what the integrator leaves is rounding (max |e0| about 4.6e-18 m over the 25 m trapezoid).
//! Printing that as a number, a ratio of 6.6e15 or a plot whose axis has a single tick label
//! suggests a measurement where there is none: the reports say "zero to rounding" instead.
//!
//! The rule: a body error is zero to rounding when `|e0| <= ZERO_TO_ROUNDING * scale`, with
//! `scale` the reference's excursion `max_t |xd(t) - xd(0)|` (m). A run whose reference does
//! not move has no such scale, and its errors print as numbers.

use crate::format::num;
use crate::runs::Run;

/// Relative threshold of "zero to rounding": 1e-12 of the quantity's natural scale, a
/// thousand times below the integrator's default relative tolerance (1e-9), so that no error
/// the integrator resolves falls under it, and ten thousand times above double rounding
/// (2.2e-16) accumulated over a run.
pub const ZERO_TO_ROUNDING: f64 = 1e-12;

/// The natural scale of a run's body error (m): `max |xd(t) - xd(0)|` over its trajectory
/// rows, 0 for a reference that does not move.
pub fn body_error_scale(run: &Run) -> f64 {
    let rows = &run.rows.trajectory;
    let Some(x0) = rows.first().map(|r| r.signals.x_des) else {
        return 0.0;
    };
    rows.iter()
        .map(|r| (r.signals.x_des - x0).abs())
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
}

/// Whether `value` is zero to rounding at `scale`: `|value| <= ZERO_TO_ROUNDING * scale`,
/// never for a scale that is zero or not finite.
pub fn zero_to_rounding(value: f64, scale: f64) -> bool {
    scale.is_finite() && scale > 0.0 && value.abs() <= ZERO_TO_ROUNDING * scale
}

/// Whether the body error of `run` is zero to rounding (its max |e0| by [`zero_to_rounding`]).
pub fn body_error_is_zero(run: &Run) -> bool {
    zero_to_rounding(run.summary().max_abs_body_error, body_error_scale(run))
}

/// A body error of `run` (m) as the tables print it: "zero to rounding" when the run's body
/// error is, the number otherwise.
pub fn body_error_text(run: &Run, value: f64) -> String {
    if body_error_is_zero(run) {
        "zero to rounding".into()
    } else {
        num(value)
    }
}

/// The sentence that says why: `max |e0| = 4.6e-18 m, below 1e-12 of the 1.5 m excursion of
/// the reference`.
pub fn body_error_why(run: &Run) -> String {
    format!(
        "max |e0| = {} m, below {ZERO_TO_ROUNDING:e} of the {} m excursion of the reference",
        num(run.summary().max_abs_body_error),
        num(body_error_scale(run))
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_threshold_is_relative_to_the_scale() {
        // The backstepping run with exact masses: 4.6e-18 m over a 25 m move.
        assert!(zero_to_rounding(4.6e-18, 25.0));
        assert!(zero_to_rounding(-1.5e-12, 1.5));
        // A real error, however small against the metre: a micrometre of tracking error.
        assert!(!zero_to_rounding(1e-6, 1.5));
        assert!(!zero_to_rounding(1.6e-12, 1.5));
        // No natural scale: never zero to rounding.
        assert!(!zero_to_rounding(0.0, 0.0));
        assert!(!zero_to_rounding(0.0, f64::NAN));
    }
}
