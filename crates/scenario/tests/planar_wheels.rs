//! Reaction wheels on the planar robots: the plant's wheel momentum keeps the total angular
//! momentum in torque-free motion, a constant wheel torque gives the closed-form rotation, the
//! loop's torque split saturates at the wheel's limit, the wheeled slew against the wheel-less
//! one, the full/free rule at a momentum limit, and located errors for bad wheel tables.

#[path = "support/planar_springs.rs"]
mod planar_springs;

use oosim_hybrid::{HybridModel, Jump, JumpAction, Simulator};
use oosim_plants::planar::{
    block, PlanarPlant, ReactionWheel, RobotInput, OMEGA, THETA, VX, VY, X, Y,
};
use oosim_scenario::planar::{PlanarLoop, PlanarScenario};
use oosim_scenario::ErrorClass;
use planar_springs::{disc, plate, robot, tight, SpringArms};

fn wheel() -> Option<ReactionWheel> {
    Some(ReactionWheel {
        torque_limit: 10.0,
        inertia: None,
        momentum_limit: None,
    })
}

#[test]
fn wheels_keep_the_total_angular_momentum_over_1000_s() {
    let body = plate();
    let plant = PlanarPlant::new(
        body,
        vec![
            robot([-1.0, 0.1], [-1.2, 0.0], 0.3, wheel()),
            robot([1.0, -0.3], [1.1, 0.4], 0.3, None),
            robot([0.2, 0.6], [0.0, 1.3], 0.3, wheel()),
        ],
    )
    .unwrap();
    assert_eq!(plant.dim(), 26);
    let mut x = plant.nominal_state([0.3, -0.2, 0.4]);
    x[OMEGA] = 0.25;
    x[VX] = 0.05;
    for i in 0..3 {
        let b = block(i + 1);
        x[b + X] += 0.05 * (i as f64 + 1.0);
        x[b + VY] = -0.04;
        x[b + OMEGA] = 0.1 * (1.0 - i as f64);
    }
    x[24] = 1.5; // robot 1's wheel
    x[25] = -0.7; // robot 3's wheel
    let mut model = SpringArms { plant, k: 10.0 };
    let l0 = model.plant.angular_momentum(&x);
    let (h0, w0) = (x[24], x[25]);
    let mut sim = Simulator::new(tight());
    let out = sim
        .run(&mut model, 0.0, &mut x, &mut (), 1000.0, &mut ())
        .unwrap();
    assert_eq!(out.t, 1000.0);
    let l1 = model.plant.angular_momentum(&x);
    eprintln!(
        "angular momentum {l0} -> {l1}: relative drift {:e}; wheels {h0} -> {}, {w0} -> {}",
        (l1 - l0) / l0,
        x[24],
        x[25]
    );
    assert!(((l1 - l0) / l0).abs() < 1e-10, "{l0} -> {l1}");
    // The wheels exchanged momentum with the bodies (not a trivial invariant): leaving them
    // out, the bodies' momentum changed by far more than the bar.
    let bodies = |x: &[f64]| model.plant.angular_momentum(x) - x[24] - x[25];
    assert!((x[24] - h0).abs() > 0.1 && (x[25] - w0).abs() > 0.1);
    assert!((bodies(&x) - (l0 - h0 - w0)).abs() > 1e3 * 1e-10 * l0.abs());
}

/// One free robot (no manipulator force) whose wheel is driven at a constant torque.
struct ConstantWheel {
    plant: PlanarPlant,
    torque: f64,
}

impl HybridModel for ConstantWheel {
    type Mode = ();
    fn dim(&self) -> usize {
        self.plant.dim()
    }
    fn flow(&self, _t: f64, x: &[f64], _m: &(), dx: &mut [f64]) {
        let input = RobotInput {
            wheel_torque: self.torque,
            ..Default::default()
        };
        self.plant.flow(x, &[input], dx);
    }
    fn jump(&mut self, _c: Jump, _t: f64, _x: &mut [f64], _m: &mut ()) -> JumpAction {
        JumpAction::Continue
    }
}

#[test]
fn a_constant_wheel_torque_turns_a_free_robot_by_the_closed_form() {
    let body = disc();
    let mut r = robot([-1.0, 0.0], [-1.5, 0.0], 0.3, wheel());
    r.inertia = 8.0;
    let plant = PlanarPlant::new(body, vec![r]).unwrap();
    let (tau, t_end) = (0.6, 7.0);
    let mut model = ConstantWheel { plant, torque: tau };
    let mut x = model.plant.nominal_state([0.0; 3]);
    x[6 + OMEGA] = 0.05;
    let start = x.clone();
    let mut sim = Simulator::new(tight());
    sim.run(&mut model, 0.0, &mut x, &mut (), t_end, &mut ())
        .unwrap();
    // Ij theta'' = -tau_w, h' = tau_w: theta = theta0 + omega0 t - tau t^2 / (2 Ij).
    let alpha = -tau / 8.0;
    let theta = start[6 + THETA] + 0.05 * t_end + 0.5 * alpha * t_end * t_end;
    let checks = [
        (x[6 + THETA], theta),
        (x[6 + OMEGA], 0.05 + alpha * t_end),
        (x[12], tau * t_end),
        (x[6 + X], start[6 + X]),
        (x[6 + Y], start[6 + Y]),
    ];
    for (got, want) in checks {
        assert!(
            (got - want).abs() <= 1e-12 * want.abs().max(1.0),
            "{got} vs {want}"
        );
    }
    // The robot turned by radians; its momentum and the wheel's cancel: I omega + h stays.
    assert!((theta - start[6 + THETA]).abs() > 1.0);
    let total = 8.0 * x[6 + OMEGA] + x[12];
    assert!((total - 8.0 * 0.05).abs() < 1e-12, "{total}");
    assert_eq!(x[..6], [0.0; 6]);
}

fn load(name: &str) -> (PlanarScenario, String) {
    let path = format!("../../scenarios/planar/{name}.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let s = PlanarScenario::from_toml_str(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    (s, text)
}

fn parse(text: &str) -> PlanarScenario {
    PlanarScenario::from_toml_str(text, "test.toml").unwrap_or_else(|e| panic!("{e}"))
}

/// The torque command above the wheel's limit: with no thruster firing, the wheel gives
/// exactly the limit and the allocation is asked for the rest.
#[test]
fn a_command_above_the_limit_gives_the_limit_to_the_wheel_and_the_rest_to_the_allocation() {
    let (_, text) = load("slew90_wheels");
    let s = parse(&text.replace("torque_limit = 5.0", "torque_limit = 0.3"));
    let (mut model, mut mode) = PlanarLoop::new(s.to_setup()).unwrap();
    let mut z = model.initial_state(0.0);
    model.jump(Jump::Initial, 0.0, &mut z, &mut mode);
    for j in 0..3 {
        let split = model.torque_split(0.0, &z, &mode, j).unwrap();
        // Tc at the start of the ramp (0.58 N m).
        assert!(split.command > 0.5, "{split:?}");
        assert_eq!(split.thrusters, 0.0);
        assert_eq!(split.wheel, 0.3);
        assert_eq!(split.allocated, split.command - 0.3);
    }
    // Below the limit the wheel gives the whole command and the allocation nothing.
    let (s, _) = load("slew90_wheels");
    let (mut model, mut mode) = PlanarLoop::new(s.to_setup()).unwrap();
    let mut z = model.initial_state(0.0);
    model.jump(Jump::Initial, 0.0, &mut z, &mut mode);
    let split = model.torque_split(0.0, &z, &mode, 0).unwrap();
    assert_eq!((split.wheel, split.allocated), (split.command, 0.0));
}

struct Run {
    impulse: f64,
    firings: u64,
    theta: f64,
    /// Largest distance (m) and attitude difference (rad) of a robot from its nominal pose,
    /// at the step ends.
    worst: (f64, f64),
    /// Largest `|total angular momentum|` (kg m^2/s) at the step ends (it starts at 0).
    momentum: f64,
    z: Vec<f64>,
}

struct Watch<'a>(&'a mut Run);

impl oosim_hybrid::Observer<PlanarLoop> for Watch<'_> {
    fn on_step(&mut self, s: &oosim_hybrid::StepView<'_, PlanarLoop>) {
        let mut z = vec![0.0; s.dim()];
        s.state_at(s.t1(), &mut z);
        let plant = s.model().plant();
        for j in 0..plant.robot_count() {
            let n = plant.nominal_robot_pose([z[X], z[Y], z[THETA]], j);
            let k = block(j + 1);
            let d = (z[k + X] - n[0]).hypot(z[k + Y] - n[1]);
            self.0.worst.0 = self.0.worst.0.max(d);
            self.0.worst.1 = self.0.worst.1.max((z[k + THETA] - n[2]).abs());
        }
        self.0.momentum = self.0.momentum.max(plant.angular_momentum(&z).abs());
    }
}

fn run(s: &PlanarScenario) -> Run {
    let (mut model, mut mode) = PlanarLoop::new(s.to_setup()).unwrap();
    let mut z = model.initial_state(0.0);
    let mut out = Run {
        impulse: 0.0,
        firings: 0,
        theta: 0.0,
        worst: (0.0, 0.0),
        momentum: 0.0,
        z: Vec::new(),
    };
    let mut sim = Simulator::new(s.solver_config());
    sim.run(
        &mut model,
        0.0,
        &mut z,
        &mut mode,
        s.duration,
        &mut Watch(&mut out),
    )
    .unwrap();
    for (j, on) in model.enabled().iter().enumerate() {
        for k in 0..on.len() {
            out.impulse += z[model.impulse_index(j, k)];
        }
    }
    out.firings = mode
        .valves
        .iter()
        .flatten()
        .filter(|v| v.is_firing())
        .count() as u64;
    out.theta = z[THETA];
    out.z = z;
    out
}

/// The wheeled slew against the wheel-less one: both end at 90 degrees; with wheels no
/// thruster fires, the robots stay closer to their nominal poses, and the total angular
/// momentum (wheels included, 0 at the start) stays 0 (nothing external acts); each wheel
/// then carries its third of the assembly's momentum at the cruise rate.
#[test]
fn the_wheeled_slew_tracks_better_with_no_propellant() {
    let (plain, _) = load("slew90_three_robots");
    let (wheeled, _) = load("slew90_wheels");
    let (a, b) = (run(&plain), run(&wheeled));
    let quarter = std::f64::consts::FRAC_PI_2;
    assert!((a.theta - quarter).abs() < 1e-9 && (b.theta - quarter).abs() < 1e-9);
    eprintln!(
        "impulse {} vs {} N s; robots within {:?} vs {:?}; |L| <= {:e} with wheels",
        a.impulse, b.impulse, a.worst, b.worst, b.momentum
    );
    assert!(a.impulse > 50.0, "{}", a.impulse);
    assert_eq!((b.impulse, b.firings), (0.0, 0));
    assert!(b.worst.0 < 0.5 * a.worst.0 && b.worst.1 < 0.5 * a.worst.1);
    assert!(b.momentum < 1e-9, "{}", b.momentum);
    // At the end everything is at rest again: the wheels have given their momentum back.
    let plant = PlanarLoop::new(wheeled.to_setup()).unwrap().0;
    for (_, _, i) in plant.plant().wheels() {
        assert!(b.z[i].abs() < 1e-6, "{}", b.z[i]);
    }
}

/// A wheel too small for the slew fills: its momentum never passes the limit, it is held
/// there while full, and it unloads (free again) where the robot's need turns.
#[test]
fn a_full_wheel_holds_its_momentum_at_the_limit_until_it_unloads() {
    let (_, text) = load("slew90_wheels");
    let s = parse(
        &text
            .replace("speed_limit = 200.0", "speed_limit = 50.0")
            .replace("duration = 60.0", "duration = 35.0"),
    );
    let (mut model, mut mode) = PlanarLoop::new(s.to_setup()).unwrap();
    let limit = 0.2 * 50.0;
    let mut z = model.initial_state(0.0);
    /// A change of the wheels' state: time, before, after, the momenta after.
    type Change = (f64, Vec<i8>, Vec<i8>, Vec<f64>);
    struct Events(Vec<Change>, f64);
    impl oosim_hybrid::Observer<PlanarLoop> for Events {
        fn on_step(&mut self, s: &oosim_hybrid::StepView<'_, PlanarLoop>) {
            let mut z = vec![0.0; s.dim()];
            for t in [0.5 * (s.t0() + s.t1()), s.t1()] {
                s.state_at(t, &mut z);
                for (_, _, i) in s.model().plant().wheels() {
                    self.1 = self.1.max(z[i].abs());
                }
            }
        }
        fn on_event(&mut self, e: &oosim_hybrid::EventRecord<'_, PlanarLoop>) {
            if e.mode_before.wheels_full != e.mode_after.wheels_full {
                let h = e
                    .model
                    .plant()
                    .wheels()
                    .map(|(_, _, i)| e.x_after[i])
                    .collect();
                let (before, after) = (&e.mode_before.wheels_full, &e.mode_after.wheels_full);
                self.0.push((e.t, before.clone(), after.clone(), h));
            }
        }
    }
    let mut ev = Events(Vec::new(), 0.0);
    let mut sim = Simulator::new(s.solver_config());
    sim.run(&mut model, 0.0, &mut z, &mut mode, s.duration, &mut ev)
        .unwrap();
    assert!(!ev.0.is_empty(), "no wheel filled");
    assert!(ev.1 <= limit * (1.0 + 1e-12), "peak {} over {limit}", ev.1);
    let mut filled = false;
    for (t, before, after, h) in &ev.0 {
        for ((b, a), h) in before.iter().zip(after).zip(h) {
            if *b == 0 && *a != 0 {
                // Full on the side it reached, held exactly at the limit.
                assert_eq!(*h, f64::from(*a) * limit, "t = {t}");
                filled = true;
            }
        }
    }
    assert!(filled);
    // In the first ramp the wheels take negative momentum (the robots' need is positive).
    assert!(ev.0[0].2.iter().all(|f| *f <= 0) && ev.0[0].2.contains(&-1));
    // Free again later: the decelerating ramp unloads them.
    assert!(ev
        .0
        .iter()
        .any(|(t, _, full, _)| *t > 20.0 && full.iter().all(|f| *f == 0)));
}

fn error_of(text: &str) -> oosim_scenario::InvalidScenario {
    let e = PlanarScenario::from_toml_str(text, "bad.toml").expect_err("must be refused");
    e.invalid().expect("a located error").clone()
}

#[test]
fn bad_wheel_tables_are_located_with_what_is_allowed() {
    let (_, text) = load("slew90_wheels");
    let first = |from: &str, to: &str| text.replacen(from, to, 1);
    let cases = [
        (
            first("torque_limit = 5.0", "torque_limit = 0.0"),
            ErrorClass::OutOfRange,
            "plant.robots[0].wheel.torque_limit",
        ),
        (
            first("inertia = 0.2", "inertia = -0.2"),
            ErrorClass::OutOfRange,
            "plant.robots[0].wheel.inertia",
        ),
        (
            first(
                "speed_limit = 200.0",
                "speed_limit = 200.0\nunload_gain = -1.0",
            ),
            ErrorClass::OutOfRange,
            "plant.robots[0].wheel.unload_gain",
        ),
        (
            first("inertia = 0.2\n", ""),
            ErrorClass::Conflict,
            "plant.robots[0].wheel.speed_limit",
        ),
        (
            first(
                "speed_limit = 200.0",
                "speed_limit = 200.0\nmomentum_limit = 30.0",
            ),
            ErrorClass::Conflict,
            "plant.robots[0].wheel.speed_limit",
        ),
        (
            first("speed_limit = 200.0", "speed_limit = 200.0\nrpm = 3"),
            ErrorClass::UnknownKey,
            "plant.robots[0].wheel.rpm",
        ),
        (
            first(
                "[plant.robots.wheel]\ntorque_limit = 5.0",
                "[plant.robots.wheel]",
            ),
            ErrorClass::MissingKey,
            "plant.robots[0].wheel.torque_limit",
        ),
    ];
    for (bad, class, path) in cases {
        let e = error_of(&bad);
        assert_eq!((e.class, e.location.path.as_str()), (class, path), "{e}");
        assert!(e.location.line > 1 && !e.allowed.is_empty(), "{e}");
    }
    // Wheels need backstepping: the PD baseline allocates over thrusters only.
    let (_, pd) = load("pd_slew90_three_robots");
    let bad = pd.replacen(
        "torque_limit = 200.0\n",
        "torque_limit = 200.0\n\n[plant.robots.wheel]\ntorque_limit = 1.0\n",
        1,
    );
    let e = error_of(&bad);
    assert_eq!(
        (e.class, e.location.path.as_str()),
        (ErrorClass::Conflict, "plant.robots[0].wheel"),
        "{e}"
    );
}
