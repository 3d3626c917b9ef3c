//! Boundedness of the planar backstepping loop as property tests, a counter-example outside
//! the feasible set, and three former counter-examples (docs/planar.md, "Boundedness").
//!
//! Every case is `scenarios/planar/slew90_three_robots.toml` with its masses, inertias, gains,
//! thruster force and the attitude trapezoid changed (three robots 120 degrees apart, the
//! default eight-thruster layout with the inner face disabled by the plume rule). To keep a
//! case well under a second in debug the slews are shorter than the file's (ramps 4–8 s,
//! cruise 0–4 s, 5 s of hold after) and the tolerance is rtol 1e-8, atol 1e-11 (the file:
//! 1e-9, 1e-12).
//!
//! Feasible set ([`feasible`]), the planar counterpart of the 1-D thrust margin
//! `force - trigger >= 2 (m0 + m1 + m2) a_peak` (docs/model.md), here with the factor 1.5 (the
//! cases reported below were drawn with 1.5): a pure rotation at `alpha` (rad/s^2)
//! reaching `omega = alpha ramp` (rad/s) asks robot `j`, at arm `r_j = |g_j + b_j|` (m) from
//! the body's centre, for the tangential force `m_j alpha r_j` to move itself plus its share
//! `I0 alpha / (N r_j)` of the body's torque (the minimum-norm split puts the torque into
//! forces at the lever arms), and for the centripetal force `m_j omega^2 r_j` (the body's
//! share has none). A face pair of the layout gives `2 fm` along the tangent (either way) and
//! inward (the outward pair is disabled), and the allocation wakes at the trigger, so the
//! condition is `2 fm - ft >= 1.5 hypot(m_j alpha r_j + I0 alpha / (N r_j), m_j omega^2 r_j)`
//! for every robot. The robot gains stay in 1.5–3 1/s, around the file's 2.0 (its comment
//! reports robots losing their thrust directions at 0.8 1/s).
//!
//! The feasible set is the thrust condition alone. It used to cap the cruise rate
//! `alpha ramp` at 0.12 rad/s, an empirical cap set when the property found grasps leaving
//! the reach at cruise rates of 0.157 rad/s or more; those runs were the allocation's
//! twin-subset defect (see `fast_slew_within_the_thrust_condition_stays_within_reach`), not a
//! limit of the law, and without the cap 280 cases (40 from each of seven seeds) pass.
//!
//! Properties: (a) no grasp crosses its reach (`reach_events` of the run is 0) and the least
//! reach margin `reach - |p_j - r_j|` over the run is positive; (b) the body's pose error stays
//! below 1e-6 (m and rad): the body feels only the manipulators, whose wrench the backstepping
//! law sets exactly, so with the reference started at rest `e0` stays at the solver's error
//! whatever the thrusters do, as long as the manipulators stay within their force and torque
//! limits (400 N, 200 N m). That is checked only in runs that crossed no limit: a crossing
//! makes the delivered wrench differ from the law's, and the body leaves its reference. 12 cases per run
//! (`PLANAR_BOUNDEDNESS_CASES=N` changes it), from the workspace's fixed proptest seed.

use oosim_scenario::config::{ReferenceConfig, TrapezoidConfig};
use oosim_scenario::planar::PlanarScenario;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError};

#[path = "support/planar_watch.rs"]
mod planar_watch;

use planar_watch::{run, Bounds};

/// The base file, loaded and checked.
fn base() -> PlanarScenario {
    let path = "../../scenarios/planar/slew90_three_robots.toml";
    let text = std::fs::read_to_string(path).unwrap();
    PlanarScenario::from_toml_str(&text, path).unwrap_or_else(|e| panic!("{e}"))
}

/// What a property varies: masses (kg), gains (1/s), thruster force (N; trigger 0.75 of it)
/// and the attitude trapezoid (rad/s^2, s, s).
#[derive(Debug, Clone)]
struct Case {
    body_mass: f64,
    robot_masses: [f64; 3],
    body_gain: f64,
    robot_gain: f64,
    force: f64,
    accel: f64,
    ramp: f64,
    cruise: f64,
}

fn case() -> impl Strategy<Value = Case> {
    (
        200.0..800.0f64,
        (60.0..120.0f64, 60.0..120.0f64, 60.0..120.0f64),
        (0.5..1.5f64, 1.5..3.0f64),
        15.0..40.0f64,
        (0.002..0.03f64, 4.0..8.0f64, 0.0..4.0f64),
    )
        .prop_map(|(m0, m, (k0, k), force, (accel, ramp, cruise))| Case {
            body_mass: m0,
            robot_masses: [m.0, m.1, m.2],
            body_gain: k0,
            robot_gain: k,
            force,
            accel,
            ramp,
            cruise,
        })
}

/// The base file with `c`'s values: the body a disc of radius 1 m (`I0 = m0 / 2`), each robot's
/// inertia scaled with its mass from the file's 10 kg m^2 at 90 kg. Written out as TOML and
/// loaded back, so the loader checks it as it would a file.
fn scenario(c: &Case) -> PlanarScenario {
    let mut s = base();
    s.name = "planar_boundedness".to_owned();
    s.plant.body.mass = c.body_mass;
    s.plant.body.inertia = 0.5 * c.body_mass;
    for (r, &m) in s.plant.robots.iter_mut().zip(&c.robot_masses) {
        r.mass = m;
        r.inertia = 10.0 * m / 90.0;
    }
    s.controller.body_gain = Some(c.body_gain);
    s.controller.robot_gains = Some(vec![c.robot_gain; 3]);
    s.thrusters.force = c.force;
    s.thrusters.trigger = 0.75 * c.force;
    s.reference.theta = ReferenceConfig::Trapezoid(TrapezoidConfig {
        accel: c.accel,
        ramp_time: c.ramp,
        cruise_time: c.cruise,
        start: 0.0,
    });
    s.duration = 2.0 * c.ramp + c.cruise + 5.0;
    s.solver.rtol = 1e-8;
    s.solver.atol = 1e-11;
    PlanarScenario::from_toml_str(&as_toml(&s), "case.toml").unwrap_or_else(|e| panic!("{e}"))
}

fn as_toml(s: &PlanarScenario) -> String {
    toml::to_string(s).expect("a scenario serializes")
}

/// The peak attitude acceleration and rate of `s`'s slew (rad/s^2, rad/s).
fn slew_peaks(s: &PlanarScenario) -> (f64, f64) {
    (
        s.reference.theta.peak_acceleration(),
        s.reference.theta.peak_speed(),
    )
}

/// The force robot `j` must deliver along its tangent and inward (N, N) for the slew
/// (module doc).
fn required_thrust(s: &PlanarScenario, j: usize) -> f64 {
    let (alpha, omega) = slew_peaks(s);
    let r = &s.plant.robots[j];
    let arm = (r.grasp[0] + r.base_offset[0]).hypot(r.grasp[1] + r.base_offset[1]);
    let n = s.plant.robots.len() as f64;
    let tangential = r.mass * alpha * arm + s.plant.body.inertia * alpha / (n * arm);
    let centripetal = r.mass * omega * omega * arm;
    tangential.hypot(centripetal)
}

/// The thrust condition of the module doc: `2 fm - ft >= 1.5 required_thrust` for every
/// robot.
fn thrust_suffices(s: &PlanarScenario) -> bool {
    let capacity = 2.0 * s.thrusters.force - s.thrusters.trigger;
    (0..s.plant.robots.len()).all(|j| capacity >= 1.5 * required_thrust(s, j))
}

/// The feasible set of the module doc: the thrust condition.
fn feasible(s: &PlanarScenario) -> bool {
    thrust_suffices(s)
}

/// The bound of property (b) on every component of the body's pose error (m, m, rad).
const POSE_ERROR_BOUND: f64 = 1e-6;

fn config() -> Config {
    Config {
        cases: std::env::var("PLANAR_BOUNDEDNESS_CASES")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(12),
        max_global_rejects: 10_000,
        failure_persistence: None,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn feasible_slews_keep_the_robots_within_reach_and_the_body_on_its_reference(c in case()) {
        let s = scenario(&c);
        prop_assume!(feasible(&s));
        let b = run(&s).map_err(|e| TestCaseError::fail(format!("{e}\n{}", as_toml(&s))))?;
        prop_assert!(
            b.reach_events == 0 && b.min_reach_margin > 0.0,
            "reach left: {b:?}\n--- scenario ---\n{}",
            as_toml(&s)
        );
        // (b) holds while the manipulators stay within their limits: a limit crossing makes
        // the delivered wrench differ from the law's.
        prop_assert!(
            b.limit_events > 0 || b.max_pose_error.iter().all(|e| *e < POSE_ERROR_BOUND),
            "body pose error {:?} >= {POSE_ERROR_BOUND}\n--- scenario ---\n{}",
            b.max_pose_error,
            as_toml(&s)
        );
    }
}

/// The file's slew at the given robot masses (kg), thruster force (N) and trapezoid
/// (rad/s^2, s), with a 2 s cruise; body, gains and geometry as in the file.
fn slew(robot_mass: f64, force: f64, accel: f64, ramp: f64) -> PlanarScenario {
    scenario(&Case {
        body_mass: 400.0,
        robot_masses: [robot_mass; 3],
        body_gain: 1.0,
        robot_gain: 2.0,
        force,
        accel,
        ramp,
        cruise: 2.0,
    })
}

/// Too aggressive a slew for the file's 20 N thrusters: 0.3 rad/s^2 for 10 s (3 rad/s at the
/// cruise) asks each robot for 1620 N of centripetal force against a capacity of 25 N. The
/// grasps leave the reach.
#[test]
fn counter_example_too_aggressive_slew_leaves_the_reach() {
    let s = slew(90.0, 20.0, 0.3, 10.0);
    assert!(!thrust_suffices(&s));
    let b = run(&s).unwrap();
    assert!(b.reach_events > 0 && b.min_reach_margin < 0.0, "{b:?}");
}

/// Former counter-examples: these three cases left the reach (or crossed the manipulator
/// limits) while each robot's allocation had twin subsets (two subsets with the same summed
/// wrench, as `{face +x upper, face +y right}` and `{face +x lower, face +y left}` in the
/// default layout): the gap to the twin is zero for every command, so the margin of the chosen
/// one stayed `<= 0` and its guard never fired again; the thrusters stayed on until the next
/// reference corner. With twins left out of the margin they stay bounded. Each would fail
/// with twins among the competitors.
fn assert_bounded(b: &Bounds) {
    assert!(
        b.reach_events == 0 && b.limit_events == 0 && b.min_reach_margin > 1.5,
        "{b:?}"
    );
    assert!(
        b.max_pose_error.iter().all(|e| *e < POSE_ERROR_BOUND),
        "{b:?}"
    );
}

/// Weaker thrusters on heavier robots than the thrust condition asks for: 15 N (trigger
/// 11.25 N, capacity 18.75 N) on 120 kg robots asked for 41 N at 0.05 rad/s^2 for 8 s. It
/// left the reach by 5.6 m; its least reach margin is now 1.98 m (2 m in the nominal
/// configuration): the condition is sufficient, not necessary.
#[test]
fn weak_thrusters_below_the_thrust_condition_stay_within_reach() {
    let s = slew(120.0, 15.0, 0.05, 8.0);
    assert!(!thrust_suffices(&s));
    assert_bounded(&run(&s).unwrap());
}

/// A slow slew (0.0079 rad/s^2 for 6 s): it crossed the manipulator limits 18 times and the
/// body's attitude left its reference by 0.55 rad; it now crosses none and keeps the body on
/// its reference.
#[test]
fn slow_slew_stays_within_the_manipulator_limits() {
    let s = slew(90.0, 20.0, 0.0079, 6.0);
    assert!(feasible(&s));
    assert_bounded(&run(&s).unwrap());
}

/// A case the property had found (shrunk) with thrust to spare (capacity 40.4 N) and a cruise
/// rate of 0.264 rad/s, above the former rate cap of 0.12 rad/s: a grasp left the reach by
/// 1.16 m; it now stays
/// inside.
#[test]
fn fast_slew_within_the_thrust_condition_stays_within_reach() {
    let s = scenario(&Case {
        body_mass: 629.3459567644452,
        robot_masses: [60.0, 79.85209545651098, 116.50057791573532],
        body_gain: 0.5,
        robot_gain: 2.989821486883326,
        force: 32.353298017644924,
        accel: 0.0414387995400807,
        ramp: 6.383369834475157,
        cruise: 2.8417793461457954,
    });
    assert!(feasible(&s) && slew_peaks(&s).1 > 0.25);
    assert_bounded(&run(&s).unwrap());
}
