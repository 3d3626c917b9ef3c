//! The planar scenario files and the planar loader's errors: the plume rule's verdicts on
//! the shipped layouts, the slew's end state, and located errors for bad input.

#[path = "support/planar.rs"]
mod planar;

use oosim_hybrid::Simulator;
use oosim_plants::planar::PlumeHit;
use oosim_scenario::planar::{PlanarLoop, PlanarScenario};
use oosim_scenario::ErrorClass;
use planar::{load, robot_pose_offsets};

#[test]
fn plume_rule_disables_half_of_robot_one_in_the_plume_case() {
    let (s, _) = load("plume_half_disabled");
    let (model, _) = PlanarLoop::new(s.to_setup()).unwrap();
    let robot1: Vec<_> = model.disabled().iter().filter(|d| d.robot == 0).collect();
    assert_eq!(robot1.len(), 4, "{robot1:?}");
    assert_eq!(model.enabled()[0], vec![2, 3, 6, 7]);
    let by_body = robot1.iter().filter(|d| d.hits == PlumeHit::Body).count();
    let by_robot2 = robot1
        .iter()
        .filter(|d| d.hits == PlumeHit::Robot(1))
        .count();
    assert_eq!((by_body, by_robot2), (2, 2));
}

#[test]
fn slew_ends_at_ninety_degrees_with_the_robots_on_their_nominal_poses() {
    let (s, _) = load("slew90_three_robots");
    let (mut model, mut mode) = PlanarLoop::new(s.to_setup()).unwrap();
    // Each robot loses exactly the two thrusters of its inner face.
    assert_eq!(model.disabled().len(), 6);
    assert!(model
        .enabled()
        .iter()
        .all(|on| on == &vec![0, 1, 4, 5, 6, 7]));
    let mut z = model.initial_state(0.0);
    let mut sim = Simulator::new(s.solver_config());
    sim.run(&mut model, 0.0, &mut z, &mut mode, s.duration, &mut ())
        .unwrap();
    assert!(
        (z[2] - std::f64::consts::FRAC_PI_2).abs() < 1e-9,
        "theta {}",
        z[2]
    );
    let offsets = robot_pose_offsets(&model, &z);
    assert_eq!(offsets.len(), 3);
    for (j, (dist, attitude)) in offsets.into_iter().enumerate() {
        assert!(dist < 0.1, "robot {j} {dist} m from nominal");
        assert!(
            attitude.abs() < 0.05,
            "robot {j} attitude {attitude} rad off"
        );
    }
}

fn error_of(text: &str) -> oosim_scenario::InvalidScenario {
    let e = PlanarScenario::from_toml_str(text, "bad.toml").expect_err("must be refused");
    e.invalid().expect("a located error").clone()
}

/// Each edit `(from, to, class, key)` of `text` (`from`, which must be there, replaced by
/// `to`) is refused with `class` at `key`, on a line past the first, saying what is allowed.
fn assert_located(text: &str, edits: &[(&str, &str, ErrorClass, &str)]) {
    for &(from, to, class, path) in edits {
        assert!(text.contains(from), "{from:?} is not in the file");
        let e = error_of(&text.replace(from, to));
        assert_eq!((e.class, e.location.path.as_str()), (class, path), "{e}");
        assert!(e.location.line > 1 && !e.allowed.is_empty(), "{e}");
    }
}

#[test]
fn exact_method_is_refused_at_the_key() {
    let (_, text) = load("collinear_fig05_06");
    let bad = text.replace("[solver]\n", "[solver]\nmethod = \"exact\"\n");
    let e = error_of(&bad);
    assert_eq!(e.class, ErrorClass::Conflict);
    assert_eq!(e.location.path, "solver.method");
    let line = bad
        .lines()
        .position(|l| l.starts_with("method = \"exact\""))
        .unwrap()
        + 1;
    assert_eq!((e.location.line, e.location.column), (line, 10));
    // "auto" and "dp5" both run.
    for m in ["auto", "dp5"] {
        let ok = text.replace("[solver]\n", &format!("[solver]\nmethod = \"{m}\"\n"));
        assert!(PlanarScenario::from_toml_str(&ok, "ok.toml").is_ok());
    }
}

#[test]
fn bad_planar_values_are_located_with_what_is_allowed() {
    let (_, text) = load("collinear_fig05_06");
    use ErrorClass::*;
    assert_located(
        &text,
        &[
            (
                "grasp = [-0.5, 0.0]",
                "grasp = [-0.4, 0.0]",
                OutOfRange,
                "plant.robots[0].grasp",
            ),
            (
                "robot_gains = [0.8, 0.8]",
                "robot_gains = [0.8]",
                WrongLength,
                "controller.robot_gains",
            ),
            (
                "radius = 0.5",
                "radius = -0.5",
                OutOfRange,
                "plant.body.radius",
            ),
            (
                "shape = \"circle\"",
                "shape = \"ellipse\"",
                UnknownVariant,
                "plant.body.shape",
            ),
            (
                "trigger = 40.0",
                "trigger = 40.0\nplume_half_angle = 95.0",
                OutOfRange,
                "thrusters.plume_half_angle",
            ),
            (
                "trigger = 40.0",
                "trigger = 20.0",
                Conflict,
                "thrusters.trigger",
            ),
            (
                "base_offset = [-1.0, 0.0]",
                "base_offset = [-3.5, 0.0]",
                OutOfRange,
                "plant.robots[0].base_offset",
            ),
            (
                "inertia = 50.0",
                "inertia = 50.0\ncolour = 1",
                UnknownKey,
                "plant.body.colour",
            ),
        ],
    );
}

#[test]
fn pd_controller_keys_are_checked_against_the_kind() {
    let (_, bs) = load("collinear_fig05_06");
    let (_, pd) = load("collinear_fig11ac_pd");
    use ErrorClass::*;
    assert_located(
        &bs,
        &[(
            "thrust_law = \"paper\"",
            "thrust_law = \"paper\"\nkp = [1.0, 1.0, 1.0]",
            Conflict,
            "controller.kp",
        )],
    );
    let kp = "kp = [1305.0, 1305.0, 1068.75]";
    let kd = "kd = [870.0, 870.0, 712.5]";
    assert_located(
        &pd,
        &[
            (
                kp,
                &format!("{kp}\nbody_gain = 1.5"),
                Conflict,
                "controller.body_gain",
            ),
            (&format!("{kd}\n"), "", MissingKey, "controller.kd"),
            (
                kd,
                "kd = [870.0, -1.0, 712.5]",
                OutOfRange,
                "controller.kd[1]",
            ),
            (
                "kind = \"pd_on_off\"",
                "kind = \"lqr\"",
                UnknownVariant,
                "controller.kind",
            ),
        ],
    );
}

/// The slew under the on-off PD baseline: 18 enabled thrusters, so one allocation per robot
/// on its share; the assembly ends on the reference within the deadband's reach and the
/// robots never leave their locked poses.
#[test]
fn pd_slew_ends_near_ninety_degrees_with_the_robots_locked() {
    let (s, _) = load("pd_slew90_three_robots");
    let (mut model, mut mode) = PlanarLoop::new(s.to_setup()).unwrap();
    assert!(model.is_pd());
    assert_eq!(model.disabled().len(), 6);
    let groups = model.allocation_groups();
    assert_eq!(groups.len(), 3);
    assert!(groups
        .iter()
        .enumerate()
        .all(|(j, g)| g.iter().all(|&(r, _)| r == j) && g.len() == 6));
    let mut z = model.initial_state(0.0);
    let mut sim = Simulator::new(s.solver_config());
    sim.run(&mut model, 0.0, &mut z, &mut mode, s.duration, &mut ())
        .unwrap();
    // The deadband in attitude: a torque T splits into tangential forces of about
    // T / (3 x 2 m) per robot, which fire a thruster from the trigger (15 N) on, so the PD's
    // torque kp_theta e stays unanswered up to |e| = 3 x 2 m x 15 N / kp_theta.
    let deadband = 3.0 * 2.0 * 15.0 / 5240.0;
    let err = z[2] - std::f64::consts::FRAC_PI_2;
    eprintln!("PD slew: final attitude error {err:e} rad (deadband {deadband:e} rad)");
    assert!(err.abs() < deadband, "theta error {err} rad");
    assert!(z[0].hypot(z[1]) < 0.01, "position ({}, {})", z[0], z[1]);
    let offsets = robot_pose_offsets(&model, &z);
    assert_eq!(offsets.len(), 3);
    for (j, (off, attitude)) in offsets.into_iter().enumerate() {
        assert!(off < 1e-6, "robot {j} is {off} m off its locked pose");
        assert!(
            attitude.abs() < 1e-6,
            "robot {j} attitude {attitude} rad off"
        );
    }
}
