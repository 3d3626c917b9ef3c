//! Regression: a mutated `duration = 7.3935e70` with the default `output.step = 0.1` was
//! accepted, and its run tried to write 7e71 trajectory rows (the mutation proptest hung in
//! the recorder's grid loop). `duration / output.step` is now bounded by
//! `MAX_TRAJECTORY_ROWS`.

use oosim_scenario::{ErrorClass, Scenario, MAX_TRAJECTORY_ROWS};

fn scenario(duration: &str, step: &str) -> String {
    format!(
        "name = \"rows\"\nduration = {duration}\n\n[reference]\nkind = \"hold\"\nposition = 1.0\n\n[output]\nstep = {step}\n"
    )
}

#[test]
fn regression_huge_duration_over_output_step_is_rejected_at_the_step() {
    let err = Scenario::from_toml_str(&scenario("7.3935e70", "0.1"), "rows.toml").unwrap_err();
    assert_eq!(err.class(), ErrorClass::Conflict);
    assert_eq!(err.path(), Some("output.step"));
    assert_eq!((err.line(), err.column()), (Some(9), Some(8)));
    let text = err.to_string();
    assert!(
        text.contains("would write 7.3935e71 trajectory rows"),
        "{text}"
    );
    let allowed = &err.invalid().unwrap().allowed;
    assert!(allowed.contains("or 0 for events only"), "{allowed}");
}

#[test]
fn the_row_limit_is_inclusive_and_events_only_has_none() {
    assert_eq!(MAX_TRAJECTORY_ROWS, 1e9);
    // Exactly 1e9 rows: allowed.
    assert!(Scenario::from_toml_str(&scenario("1e8", "0.1"), "rows.toml").is_ok());
    // Just over: rejected.
    assert!(Scenario::from_toml_str(&scenario("1.0001e8", "0.1"), "rows.toml").is_err());
    // Events only: no trajectory rows, any duration.
    assert!(Scenario::from_toml_str(&scenario("7.3935e70", "0.0"), "rows.toml").is_ok());
}
