//! `controller.mass_estimates`: the controller's masses stated directly (kg), in place of
//! `controller.mass_errors`. Stated equal to the masses the errors imply, the run is the same to
//! the byte (the summary's measured `solver_seconds` aside); both at once, or an estimate that is not a positive finite number, is refused at
//! its key.

mod common;

use oosim_scenario::run::{run_to_dir, RunOptions};
use oosim_scenario::{ErrorClass, Scenario};

const ROBUST: &str = "scenarios/paper/fig09_10_robust.toml";

fn robust_text() -> String {
    std::fs::read_to_string(common::workspace_root().join(ROBUST)).unwrap()
}

/// The robust case's `mass_errors` line replaced by `replacement`.
fn with_controller_line(replacement: &str) -> String {
    let text = robust_text();
    let line = "mass_errors = [0.15, 0.10, 0.05]\n";
    assert!(text.contains(line), "{ROBUST} no longer holds `{line}`");
    text.replace(line, &format!("{replacement}\n"))
}

fn run_bytes(text: &str, dir: &str) -> Vec<(String, Vec<u8>)> {
    let s = Scenario::from_toml_str(text, "m.toml")
        .unwrap_or_else(|e| panic!("{e}"))
        .scenario;
    let out =
        std::env::temp_dir().join(format!("oosim-mass-estimates-{}-{dir}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    run_to_dir(&s, &out, RunOptions::default()).unwrap();
    let files = ["events.csv", "trajectory.csv", "summary.json"]
        .into_iter()
        .map(|f| (f.to_owned(), std::fs::read(out.join(f)).unwrap()))
        .collect();
    std::fs::remove_dir_all(&out).unwrap();
    files
}

#[test]
fn estimates_equal_to_the_masses_the_errors_imply_give_byte_identical_outputs() {
    // True masses 400, 90, 90 kg with errors 15, 10, 5 %: the estimates computed as the
    // controller computes them, m (1 + e), written with every digit.
    let estimates = [
        400.0 * (1.0 + 0.15),
        90.0 * (1.0 + 0.10),
        90.0 * (1.0 + 0.05),
    ];
    let line = format!(
        "mass_estimates = [{:?}, {:?}, {:?}]",
        estimates[0], estimates[1], estimates[2]
    );
    let by_errors = run_bytes(&robust_text(), "errors");
    let by_estimates = run_bytes(&with_controller_line(&line), "estimates");
    for ((name, a), (_, b)) in by_errors.iter().zip(&by_estimates) {
        if name == "summary.json" {
            // Every field but the measured wall-clock time.
            let strip = |bytes: &[u8]| {
                let mut v: serde_json::Value = serde_json::from_slice(bytes).unwrap();
                v.as_object_mut()
                    .unwrap()
                    .remove("solver_seconds")
                    .expect("field");
                v.to_string()
            };
            assert_eq!(strip(a), strip(b), "summary.json");
        } else {
            assert!(
                a == b,
                "{name} differs between mass_errors and mass_estimates"
            );
        }
    }
    // And the estimates matter: other estimates give other firings.
    let off = run_bytes(
        &with_controller_line("mass_estimates = [400.0, 90.0, 90.0]"),
        "exact",
    );
    assert!(
        by_errors[0].1 != off[0].1,
        "events.csv does not depend on the estimates"
    );
}

#[test]
fn estimates_stay_fixed_when_the_true_masses_change() {
    let text = with_controller_line("mass_estimates = [460.0, 99.0, 94.5]");
    let heavier = text.replace("body_mass = 400.0", "body_mass = 500.0");
    for (t, m0) in [(&text, 400.0), (&heavier, 500.0)] {
        let s = Scenario::from_toml_str(t, "m.toml").unwrap().scenario;
        let oosim_scenario::config::ControllerConfig::Backstepping(b) = &s.controller else {
            panic!("backstepping")
        };
        assert_eq!(b.estimates([m0, 90.0, 90.0]).unwrap(), [460.0, 99.0, 94.5]);
    }
}

#[test]
fn estimates_and_nonzero_errors_together_are_a_located_conflict() {
    let text = robust_text().replace(
        "mass_errors = [0.15, 0.10, 0.05]\n",
        "mass_errors = [0.15, 0.10, 0.05]\nmass_estimates = [460.0, 99.0, 94.5]\n",
    );
    let e = Scenario::from_toml_str(&text, "m.toml").expect_err("both given");
    assert_eq!(e.class(), ErrorClass::Conflict, "{e}");
    assert_eq!(e.path(), Some("controller.mass_estimates"), "{e}");
    let line = text
        .lines()
        .position(|l| l.starts_with("mass_estimates"))
        .unwrap()
        + 1;
    assert_eq!(e.line(), Some(line), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("give one or the other"), "{msg}");
    // The default errors (all zero) state nothing, so they sit beside estimates.
    let zero = robust_text().replace(
        "mass_errors = [0.15, 0.10, 0.05]\n",
        "mass_errors = [0.0, 0.0, 0.0]\nmass_estimates = [460.0, 99.0, 94.5]\n",
    );
    assert!(Scenario::from_toml_str(&zero, "m.toml").is_ok());
}

#[test]
fn an_estimate_that_is_not_positive_and_finite_is_refused_at_its_element() {
    for (value, class) in [
        ("0.0", ErrorClass::OutOfRange),
        ("-90.0", ErrorClass::OutOfRange),
        ("nan", ErrorClass::NotFinite),
        ("inf", ErrorClass::NotFinite),
    ] {
        let text = with_controller_line(&format!("mass_estimates = [460.0, {value}, 94.5]"));
        let e = Scenario::from_toml_str(&text, "m.toml").expect_err(value);
        assert_eq!(e.class(), class, "{value}: {e}");
        assert_eq!(e.path(), Some("controller.mass_estimates[1]"), "{e}");
        assert!(e.to_string().contains("left robot m1"), "{e}");
    }
}
