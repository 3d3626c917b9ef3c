//! Every file under `scenarios/` loads, and the paper files carry Section V's parameters.

mod common;

use oosim_scenario::config::{ControllerConfig, PlantConfig, ReferenceConfig, ThrustLaw};
use oosim_scenario::{Scenario, WarningClass};

fn load(rel: &str) -> oosim_scenario::Loaded {
    let path = common::workspace_root().join(rel);
    Scenario::from_path(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn every_scenario_file_loads_without_errors() {
    let files = common::scenario_files();
    assert!(
        files.len() >= 9,
        "expected the paper and example files, found {files:?}"
    );
    for path in files {
        if let Err(e) = Scenario::from_path(&path) {
            panic!("{:?}", miette::Report::new(e));
        }
    }
}

#[test]
fn every_scenario_name_matches_its_file_and_files_start_with_comments() {
    for path in common::scenario_files() {
        let loaded = Scenario::from_path(&path).unwrap();
        assert_eq!(
            loaded.scenario.name,
            path.file_stem().unwrap().to_string_lossy(),
            "{}",
            path.display()
        );
        let src = std::fs::read_to_string(&path).unwrap();
        assert!(
            src.starts_with("# "),
            "{} must start with a comment",
            path.display()
        );
    }
}

#[test]
fn paper_files_start_with_the_figure_they_reproduce() {
    for path in common::toml_files("scenarios/paper") {
        let first = std::fs::read_to_string(&path)
            .unwrap()
            .lines()
            .next()
            .unwrap()
            .to_owned();
        assert!(
            first.starts_with("# Paper Fig"),
            "{}: {first}",
            path.display()
        );
    }
}

#[test]
fn backstepping_paper_files_use_section_v_parameters() {
    for file in [
        "fig05_06_trapezoid",
        "fig07_08_sine",
        "fig09_10_robust",
        "fig11bd_manipulators_trapezoid",
    ] {
        let s = load(&format!("scenarios/paper/{file}.toml")).scenario;
        let PlantConfig::FreeFlyers(p) = &s.plant else {
            panic!("{file}: plant {:?}", s.plant)
        };
        assert_eq!(
            (p.body_mass, p.robot_masses, p.reach),
            (400.0, [90.0, 90.0], 3.0),
            "{file}"
        );
        assert_eq!(
            (s.thrusters.force.uniform(), s.thrusters.trigger.uniform()),
            (Some(50.0), Some(40.0)),
            "{file}"
        );
        let ControllerConfig::Backstepping(c) = &s.controller else {
            panic!("{file}: {:?}", s.controller)
        };
        assert_eq!(c.gains, [1.5, 0.8, 0.8], "{file}");
        assert_eq!(c.thrust_law, ThrustLaw::Paper, "{file}");
    }
}

#[test]
fn trapezoid_and_sine_match_section_v() {
    let s = load("scenarios/paper/fig05_06_trapezoid.toml").scenario;
    let ReferenceConfig::Trapezoid(r) = &s.reference else {
        panic!()
    };
    assert_eq!(
        (r.accel, r.ramp_time, r.cruise_time, r.start, s.duration),
        (0.05, 10.0, 40.0, 0.0, 100.0)
    );
    assert!((s.reference.peak_speed() - 0.5).abs() < 1e-12);

    let s = load("scenarios/paper/fig07_08_sine.toml").scenario;
    let ReferenceConfig::Sine(r) = &s.reference else {
        panic!()
    };
    assert_eq!(
        (r.amplitude, r.omega, r.phase, r.offset, s.duration),
        (5.0, 0.07, 0.0, 0.0, 180.0)
    );
}

#[test]
fn robustness_case_matches_section_v() {
    let s = load("scenarios/paper/fig09_10_robust.toml").scenario;
    let ControllerConfig::Backstepping(c) = &s.controller else {
        panic!()
    };
    assert_eq!(c.mass_errors, [0.15, 0.10, 0.05]);
    assert_eq!(c.manipulator_efficiency, [0.9, 1.0]);
    assert_eq!(c.sample_period, 0.01);
    assert_eq!(s.sensor.velocity_noise_variance, 0.04);
    assert_eq!(s.sensor.seed, 1);
    assert_eq!(s.thrusters.lag, [0.3, 0.0]);
}

#[test]
fn pd_files_use_the_derived_gains_and_a_real_valve() {
    for file in ["fig03_pd_limit_cycle", "fig11ac_pd_trapezoid"] {
        let s = load(&format!("scenarios/paper/{file}.toml")).scenario;
        assert_eq!(
            s.plant,
            PlantConfig::RigidBody(oosim_scenario::config::RigidBodyConfig { body_mass: 580.0 })
        );
        let ControllerConfig::PdOnOff(c) = &s.controller else {
            panic!()
        };
        let (m, k) = (580.0, 1.5);
        assert_eq!((c.kp, c.kd), (m * k * k, m * k), "{file}");
        assert_eq!(
            (s.thrusters.min_on_time, s.thrusters.hysteresis),
            (0.1, 0.0),
            "{file}"
        );
    }
    let s = load("scenarios/paper/fig03_pd_limit_cycle.toml").scenario;
    assert_eq!(
        s.reference,
        ReferenceConfig::Hold(oosim_scenario::config::HoldConfig { position: 1.0 })
    );
    assert_eq!(
        (s.duration, s.initial_state().x0, s.initial_state().v0),
        (120.0, 0.0, 0.0)
    );
}

#[test]
fn fig11bd_is_fig05_under_another_name() {
    let a = load("scenarios/paper/fig05_06_trapezoid.toml").scenario;
    let mut b = load("scenarios/paper/fig11bd_manipulators_trapezoid.toml").scenario;
    b.name.clone_from(&a.name);
    b.description.clone_from(&a.description);
    assert_eq!(a, b);
}

#[test]
fn paper_files_raise_no_warnings() {
    for path in common::toml_files("scenarios/paper") {
        let loaded = Scenario::from_path(&path).unwrap();
        let classes: Vec<WarningClass> = loaded.warnings.iter().map(|w| w.class).collect();
        assert!(classes.is_empty(), "{}: {classes:?}", path.display());
    }
}

#[test]
fn minimal_example_takes_the_paper_defaults() {
    let s = load("scenarios/examples/minimal.toml").scenario;
    assert_eq!(s.plant, PlantConfig::default());
    assert_eq!(s.controller, ControllerConfig::default());
    assert_eq!(s.plant.total_mass(), 580.0);
    let st = s.initial_state();
    assert_eq!(
        (st.x0, st.x1, st.x2, st.v0, st.v1, st.v2),
        (0.0, -1.5, 1.5, 0.0, 0.0, 0.0)
    );
    assert_eq!(s.output.step, 0.1);
}
