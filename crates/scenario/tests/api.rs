//! The loader's public surface: defaults, solver config, serde round trip, rendering,
//! warnings and read errors.

use oosim_scenario::config::{ControllerConfig, ReferenceConfig};
use oosim_scenario::{ErrorClass, Scenario, WarningClass};

const BASE: &str =
    "name = \"t\"\nduration = 10.0\n\n[reference]\nkind = \"hold\"\nposition = 1.0\n";

fn load(src: &str) -> oosim_scenario::Loaded {
    Scenario::from_toml_str(src, "t.toml").unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn solver_config_takes_the_tolerances_and_keeps_other_defaults() {
    let s = load(&format!(
        "{BASE}\n[solver]\nrtol = 1e-6\natol = 1e-8\nh_max = 0.5\n"
    ))
    .scenario;
    let c = s.to_solver_config();
    let expected = oosim_hybrid::SolverConfig {
        h_max: 0.5,
        error_norm: oosim_hybrid::ErrorNorm::Max,
        ..oosim_hybrid::SolverConfig::with_tolerances(1e-6, 1e-8)
    };
    assert_eq!(c, expected);
    // Scenarios differ from the integrator's defaults in the error norm only.
    let d = load(BASE).scenario.to_solver_config();
    assert_eq!(
        d,
        oosim_hybrid::SolverConfig {
            error_norm: oosim_hybrid::ErrorNorm::Max,
            ..oosim_hybrid::SolverConfig::default()
        }
    );
    let rms = load(&format!("{BASE}\n[solver]\nerror_norm = \"rms\"\n")).scenario;
    assert_eq!(
        rms.to_solver_config(),
        oosim_hybrid::SolverConfig::default()
    );
}

#[test]
fn serialized_scenarios_load_back_unchanged() {
    for extra in ["", "\n[controller]\nkind = \"backstepping\"\nmanipulator_force_limit = 80.0\n\n[thrusters]\nisp = 70.0\n"] {
        let s = load(&format!("{BASE}{extra}")).scenario;
        let text = toml::to_string(&s).unwrap();
        let back = load(&text).scenario;
        assert_eq!(s, back, "{text}");
    }
}

#[test]
fn sections_that_are_present_but_empty_take_their_defaults() {
    let s = load(&format!(
        "{BASE}\n[thrusters]\n\n[sensor]\n\n[initial]\n\n[solver]\n\n[output]\n"
    ))
    .scenario;
    assert_eq!(s, load(BASE).scenario);
}

#[test]
fn miette_renders_file_line_column_label_and_suggestion() {
    let src = format!("{BASE}\n[thrusters]\ntrigerr = 40.0\n");
    let err = Scenario::from_toml_str(&src, "typo.toml").unwrap_err();
    let mut out = String::new();
    miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor())
        .render_report(&mut out, &err)
        .unwrap();
    assert!(out.contains("typo.toml:9:1"), "{out}");
    assert!(out.contains("did you mean `trigger`?"), "{out}");
    assert!(out.contains("oosim::scenario::unknown_key"), "{out}");
    assert!(out.contains("found `trigerr`"), "{out}");
}

#[test]
fn all_semantic_errors_are_reported_the_first_as_the_error_the_rest_related() {
    let src = format!("{BASE}\n[thrusters]\nforce = -1.0\ntrigger = -2.0\n");
    let err = Scenario::from_toml_str(&src, "two.toml").unwrap_err();
    assert_eq!(err.path(), Some("thrusters.force"));
    let related = &err.invalid().unwrap().related;
    assert_eq!(related.len(), 1);
    assert_eq!(related[0].location.path, "thrusters.trigger");
    assert_eq!(related[0].location.line, 10);
}

#[test]
fn a_missing_file_is_a_read_error_naming_it() {
    let err = Scenario::from_path(std::path::Path::new("/nonexistent/x.toml")).unwrap_err();
    assert_eq!(err.class(), ErrorClass::Read);
    assert!(err.to_string().contains("/nonexistent/x.toml"));
    assert_eq!(err.line(), None);
}

#[test]
fn integers_are_accepted_where_numbers_are_expected() {
    let s = load(
        "name = \"t\"\nduration = 10\n[reference]\nkind = \"sine\"\namplitude = 1\nomega = 1\n",
    )
    .scenario;
    assert_eq!(s.duration, 10.0);
    assert!(
        matches!(s.reference, ReferenceConfig::Sine(ref r) if r.amplitude == 1.0 && r.phase == 0.0)
    );
}

fn warnings(src: &str) -> Vec<(WarningClass, String, usize)> {
    load(src)
        .warnings
        .into_iter()
        .map(|w| (w.class, w.location.path.clone(), w.location.line))
        .collect()
}

#[test]
fn trigger_above_force_warns_at_the_trigger() {
    let w = warnings(&format!(
        "{BASE}\n[thrusters]\nforce = 30.0\ntrigger = 40.0\n"
    ));
    assert_eq!(
        w,
        vec![(
            WarningClass::TriggerAboveForce,
            "thrusters.trigger".to_owned(),
            10
        )]
    );
}

#[test]
fn a_reference_faster_than_the_thrusters_warns() {
    // 580 kg x 0.1 m/s^2 = 58 N > 50 N.
    let src = "name = \"t\"\nduration = 100.0\n[reference]\nkind = \"trapezoid\"\naccel = 0.1\nramp_time = 5.0\ncruise_time = 1.0\n";
    assert_eq!(
        warnings(src),
        vec![(
            WarningClass::ReferenceTooFast,
            "reference.accel".to_owned(),
            5
        )]
    );
    // 580 kg x 0.08 m/s^2 = 46.4 N < 50 N: no warning.
    assert!(warnings(&src.replace("0.1", "0.08")).is_empty());
    // Sine: 5 m x 0.1^2 = 0.05 m/s^2 -> 29 N: fine; 5 m x 0.3^2 -> 261 N: too fast.
    let sine = "name = \"t\"\nduration = 100.0\n[reference]\nkind = \"sine\"\namplitude = 5.0\nomega = 0.1\nphase = 1.5707963267948966\n";
    assert!(warnings(sine).is_empty());
    let w = warnings(&sine.replace("0.1\n", "0.3\n"));
    assert_eq!(
        w,
        vec![(
            WarningClass::ReferenceTooFast,
            "reference.omega".to_owned(),
            6
        )]
    );
}

#[test]
fn a_reference_starting_too_fast_for_the_reach_warns() {
    // Starts at 5 x 0.3 = 1.5 m/s: 580 x 1.5^2 / 100 = 13 m of drift, far beyond 1.5 m.
    let src = "name = \"t\"\nduration = 100.0\n[reference]\nkind = \"sine\"\namplitude = 5.0\nomega = 0.3\n";
    let w = warnings(src);
    assert!(
        w.contains(&(
            WarningClass::ReferenceStartsMoving,
            "reference".to_owned(),
            3
        )),
        "{w:?}"
    );
}

#[test]
fn an_output_step_longer_than_the_run_warns() {
    let w = warnings(&format!("{BASE}\n[output]\nstep = 20.0\n"));
    assert_eq!(
        w,
        vec![(WarningClass::OutputStepTooLong, "output.step".to_owned(), 9)]
    );
}

#[test]
fn warning_display_names_file_position_and_key() {
    let loaded = load(&format!("{BASE}\n[output]\nstep = 20.0\n"));
    let text = loaded.warnings[0].to_string();
    assert!(
        text.starts_with("t.toml:9:8: warning: `output.step`"),
        "{text}"
    );
}

#[test]
fn pd_gains_are_required_and_the_rest_defaults() {
    let src = format!("{BASE}\n[plant]\nkind = \"rigid_body\"\n\n[controller]\nkind = \"pd_on_off\"\nkp = 2.0\nkd = 1.0\n");
    let s = load(&src).scenario;
    assert!(matches!(s.controller, ControllerConfig::PdOnOff(ref c) if c.sample_period == 0.0));
    let err = Scenario::from_toml_str(&src.replace("kp = 2.0\n", ""), "t.toml").unwrap_err();
    assert_eq!(
        (err.class(), err.path()),
        (ErrorClass::MissingKey, Some("controller.kp"))
    );
}
