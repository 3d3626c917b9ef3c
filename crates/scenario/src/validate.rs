//! Semantic checks of a deserialized scenario: physical ranges, finiteness, and combinations
//! that cannot mean what they say. Findings name a key path; the loader turns them into
//! located errors and warnings.

mod contacts;
mod modulator;
mod sections;
mod waypoints;
mod work;

pub use work::MAX_THRUST_ACCELERATION;

use crate::config::Scenario;
use crate::diagnostic::{ErrorClass, WarningClass};

/// An error found by [`check`], not yet located in the file.
#[derive(Debug, Clone)]
pub(crate) struct Finding {
    pub class: ErrorClass,
    pub path: String,
    pub message: String,
    pub found: String,
    pub allowed: String,
}

/// A warning found by [`check`], not yet located in the file.
#[derive(Debug, Clone)]
pub(crate) struct WarningFinding {
    pub class: WarningClass,
    pub path: String,
    pub message: String,
}

/// Everything [`check`] found.
#[derive(Debug, Default)]
pub(crate) struct Report {
    pub errors: Vec<Finding>,
    pub warnings: Vec<WarningFinding>,
}

/// The accepted range of `solver.rtol`: tighter than 1e-14 is below double rounding of the
/// states, looser than 1e-2 makes event times meaningless.
pub const RTOL_RANGE: (f64, f64) = (1e-14, 1e-2);

/// The most trajectory rows a run may ask for (`duration / output.step`): 1e9 rows of about
/// `TRAJECTORY_ROW_BYTES` (200 bytes, 15 numbers) are some 200 GB, beyond any intended run.
pub const MAX_TRAJECTORY_ROWS: f64 = 1e9;

/// Rough size of one trajectory row of the free-flyers plant, in bytes (15 numbers).
const TRAJECTORY_ROW_BYTES: usize = 200;

/// Standard gravity, in m/s^2, for propellant mass = impulse / (isp g0).
pub const G0: f64 = 9.80665;

/// Formats a number compactly with at most 6 significant digits: plain decimals for ordinary
/// magnitudes, exponents otherwise.
pub(crate) fn num(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            s
        }
    };
    if (1e-4..1e7).contains(&v.abs()) {
        let decimals = (5 - v.abs().log10().floor() as i32).max(0) as usize;
        trim(format!("{v:.decimals$}"))
    } else {
        let s = format!("{v:.5e}");
        let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
        format!("{}e{exponent}", trim(mantissa.to_owned()))
    }
}

#[derive(Default)]
struct Checker {
    pub(super) report: Report,
}

impl Checker {
    pub(super) fn error(
        &mut self,
        class: ErrorClass,
        path: &str,
        message: String,
        found: String,
        allowed: &str,
    ) {
        self.report.errors.push(Finding {
            class,
            path: path.to_owned(),
            message,
            found,
            allowed: allowed.to_owned(),
        });
    }

    /// `value` must be finite and satisfy `ok`; `allowed` says the range, `what` the quantity.
    pub(super) fn range(&mut self, path: &str, value: f64, ok: bool, allowed: &str, what: &str) {
        if !value.is_finite() {
            let message = format!(
                "`{path}` ({what}) is {}: numbers must be finite",
                num(value)
            );
            self.error(
                ErrorClass::NotFinite,
                path,
                message,
                num(value),
                &format!("a finite number, {allowed}"),
            );
        } else if !ok {
            let message = format!(
                "`{path}` ({what}) = {} is out of range: must be {allowed}",
                num(value)
            );
            self.error(ErrorClass::OutOfRange, path, message, num(value), allowed);
        }
    }

    pub(super) fn positive(&mut self, path: &str, value: f64, what: &str) {
        self.range(path, value, value > 0.0, "> 0", what);
    }

    pub(super) fn non_negative(&mut self, path: &str, value: f64, what: &str) {
        self.range(path, value, value >= 0.0, ">= 0", what);
    }

    pub(super) fn finite(&mut self, path: &str, value: f64, what: &str) {
        self.range(path, value, true, "any finite number", what);
    }

    pub(super) fn conflict(&mut self, path: &str, message: String, found: String, allowed: &str) {
        self.error(ErrorClass::Conflict, path, message, found, allowed);
    }

    pub(super) fn warn(&mut self, class: WarningClass, path: &str, message: String) {
        self.report.warnings.push(WarningFinding {
            class,
            path: path.to_owned(),
            message,
        });
    }
}

/// Checks every value and combination of `s`.
pub(crate) fn check(s: &Scenario) -> Report {
    let mut c = Checker::default();
    if let Some(why) = crate::out_name::name_fault(&s.name) {
        let message = format!(
            "`name` = {:?} cannot name the output directory out/NAME: {why}",
            s.name
        );
        c.error(
            ErrorClass::OutOfRange,
            "name",
            message,
            format!("{:?}", s.name),
            crate::out_name::PLAIN_NAME,
        );
    }
    c.positive("duration", s.duration, "run length, s");
    sections::check_plant(&mut c, &s.plant);
    sections::check_thrusters(&mut c, s);
    modulator::check_modulator(&mut c, s);
    sections::check_controller(&mut c, s);
    sections::check_sensor(&mut c, s);
    sections::check_reference(&mut c, s);
    sections::check_initial(&mut c, s);
    sections::check_solver(&mut c, s);
    contacts::check_contacts(&mut c, s);
    if c.report.errors.is_empty() {
        work::check_work(&mut c, s);
        work::check_contradictions(&mut c, s);
    }
    c.non_negative("output.step", s.output.step, "output grid spacing, s");
    if let Some(band) = s.output.settling_band {
        c.positive(
            "output.settling_band",
            band,
            "settling band of the body error, m",
        );
    }
    let rows = s.duration / s.output.step;
    if s.output.step > 0.0 && s.duration > 0.0 && rows > MAX_TRAJECTORY_ROWS {
        let message = format!(
            "`output.step` = {} s over `duration` = {} s would write {} trajectory rows (about {} bytes each): no disk holds that, and it is never meant",
            num(s.output.step),
            num(s.duration),
            num(rows.floor()),
            TRAJECTORY_ROW_BYTES
        );
        c.conflict(
            "output.step",
            message,
            num(s.output.step),
            &format!(
                "step >= duration / {} = {} s, or 0 for events only",
                num(MAX_TRAJECTORY_ROWS),
                num(s.duration / MAX_TRAJECTORY_ROWS)
            ),
        );
    }
    if s.output.step.is_finite() && s.duration.is_finite() && s.output.step > s.duration {
        let message = format!(
            "`output.step` = {} s is longer than `duration` = {} s: the trajectory has only its end points",
            num(s.output.step),
            num(s.duration)
        );
        c.warn(WarningClass::OutputStepTooLong, "output.step", message);
    }
    c.report
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn numbers_are_short() {
        assert_eq!(num(0.44999999999999996), "0.45");
        assert_eq!(num(40.0), "40");
        assert_eq!(num(-0.3), "-0.3");
        assert_eq!(num(1e-16), "1e-16");
        assert_eq!(num(13.05), "13.05");
        assert_eq!(num(1305.0), "1305");
        assert_eq!(num(2.5e9), "2.5e9");
        assert_eq!(num(f64::NAN), "NaN");
    }
}
