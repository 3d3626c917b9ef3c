//! `scenarios/planar/plume_half_disabled.toml`: a 6 m translation of a plate by three robots
//! where the plume rule leaves robot 1 only its `+x` and `+y` thrusters (no pure torque, no
//! `-x` or `-y` force) and robots 2 and 3 without `+y`. The body still rides its reference (it
//! feels only the manipulators, whose wrench the law sets exactly, and no limit is crossed),
//! each robot stays near its nominal pose, and the impulse is within 1.5 of the momentum
//! bound: the assembly of 570 kg must reach 0.2 m/s and stop, `2 M v = 228 N s`
//! (docs/planar.md, "The plume-half case").

use oosim_scenario::planar::{PlanarLoop, PlanarScenario};

#[path = "support/planar_watch.rs"]
mod planar_watch;

#[test]
fn plume_half_case_tracks_its_reference_within_the_momentum_bound() {
    let path = "../../scenarios/planar/plume_half_disabled.toml";
    let text = std::fs::read_to_string(path).unwrap();
    let s = PlanarScenario::from_toml_str(&text, path).unwrap_or_else(|e| panic!("{e}"));
    let (model, _) = PlanarLoop::new(s.to_setup()).unwrap();
    assert_eq!(
        model.enabled()[0],
        vec![2, 3, 6, 7],
        "robot 1 keeps +x and +y"
    );
    let b = planar_watch::run(&s).unwrap();
    assert_eq!(b.t_end, s.duration);
    assert_eq!((b.limit_events, b.reach_events), (0, 0), "{b:?}");
    assert!(b.max_pose_error.iter().all(|e| *e < 1e-9), "{b:?}");
    assert!(
        b.max_robot_offset < 0.15 && b.max_robot_attitude < 0.06,
        "{b:?}"
    );
    let bound = 2.0 * 570.0 * 0.2;
    assert!(
        b.impulse >= bound && b.impulse < 1.5 * bound,
        "impulse {} N s against {bound}",
        b.impulse
    );
}
