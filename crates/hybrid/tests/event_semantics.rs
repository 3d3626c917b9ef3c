//! Event semantics: t0, re-firing after a jump, two crossings in one step, simultaneous
//! events, time events, terminal guards, and the typed errors.

mod common;

use std::f64::consts::PI;

use common::Recorder;
use oosim_hybrid::known::SlidingBlock;
use oosim_hybrid::{
    Direction, EndReason, EventKind, GuardKind, GuardSpec, HybridModel, Jump, JumpAction, SimError,
    Simulator, SlidingPolicy, SolverConfig,
};

/// A small scripted model: the flow, the guards and the reset are plain functions, the mode a
/// counter; every reset-map call is logged.
struct Toy {
    dim: usize,
    flow: fn(f64, &[f64], &u32, &mut [f64]),
    specs: Vec<GuardSpec>,
    guard: fn(usize, f64, &[f64]) -> f64,
    reset: fn(Jump, f64, &mut [f64], &mut u32),
    times: Vec<f64>,
    fired: Vec<(Jump, f64)>,
}

impl Toy {
    fn new(dim: usize, flow: fn(f64, &[f64], &u32, &mut [f64])) -> Self {
        Self {
            dim,
            flow,
            specs: Vec::new(),
            guard: |_, _, _| 1.0,
            reset: |_, _, _, _| {},
            times: Vec::new(),
            fired: Vec::new(),
        }
    }

    fn guard_jumps(&self) -> Vec<(usize, f64)> {
        self.fired
            .iter()
            .filter_map(|&(j, t)| match j {
                Jump::Guard(i) => Some((i, t)),
                _ => None,
            })
            .collect()
    }
}

impl HybridModel for Toy {
    type Mode = u32;
    fn dim(&self) -> usize {
        self.dim
    }
    fn flow(&self, t: f64, x: &[f64], m: &u32, dx: &mut [f64]) {
        (self.flow)(t, x, m, dx)
    }
    fn guard_count(&self) -> usize {
        self.specs.len()
    }
    fn guard_spec(&self, i: usize, _m: &u32) -> Option<GuardSpec> {
        Some(self.specs[i])
    }
    fn guard(&self, i: usize, t: f64, x: &[f64], _m: &u32) -> f64 {
        (self.guard)(i, t, x)
    }
    fn jump(&mut self, cause: Jump, t: f64, x: &mut [f64], m: &mut u32) -> JumpAction {
        self.fired.push((cause, t));
        (self.reset)(cause, t, x, m);
        JumpAction::Continue
    }
    fn next_time_event(&self, t: f64, _m: &u32) -> Option<f64> {
        self.times.iter().copied().find(|&te| te > t)
    }
}

fn unit_drift(_t: f64, _x: &[f64], _m: &u32, dx: &mut [f64]) {
    dx[0] = 1.0;
}

fn tight() -> SolverConfig {
    SolverConfig::with_tolerances(1e-12, 1e-12)
}

#[test]
fn a_guard_zero_at_t0_does_not_fire_but_its_later_crossings_do() {
    // g = sin t, either direction, observe: zero at t0 = 0, crossings at pi, 2 pi, 3 pi.
    let mut toy = Toy::new(1, |_, _, _, dx| dx[0] = 0.0);
    toy.specs = vec![GuardSpec::new("sin", Direction::Either, GuardKind::Observe)];
    toy.guard = |_, t, _| t.sin();
    let mut rec = Recorder::default();
    Simulator::new(tight())
        .run(&mut toy, 0.0, &mut [0.0], &mut 0, 10.0, &mut rec)
        .unwrap();
    let t = rec.guard_times("sin");
    assert_eq!(t.len(), 3, "{t:?}");
    for (k, tk) in t.iter().enumerate() {
        let exact = (k + 1) as f64 * PI;
        assert!((tk - exact).abs() <= 1e-11, "{tk} vs {exact}");
    }

    // A jump guard zero at t0 (x(0) = 0, g = x rising, x' = 1) never fires; the reset map
    // runs once, with Jump::Initial at t0.
    let mut toy = Toy::new(1, unit_drift);
    toy.specs = vec![GuardSpec::new("x", Direction::Either, GuardKind::Jump)];
    toy.guard = |_, _, x| x[0];
    Simulator::new(tight())
        .run(&mut toy, 0.0, &mut [0.0], &mut 0, 5.0, &mut ())
        .unwrap();
    assert_eq!(toy.fired, vec![(Jump::Initial, 0.0)]);
}

const WALL: f64 = PI / 3.0;

#[test]
fn a_guard_zero_right_after_its_jump_does_not_fire_again() {
    // A wall at x = pi / 3: x' = v, v' = -0.1, the reset reverses v. From (0, 1) the state
    // hits the wall at t1 = (1 - sqrt(1 - 0.2 pi / 3)) / 0.1 and then moves away for ever:
    // exactly one event, whether the reset puts the state exactly on the surface or leaves
    // it where the root finder stopped (just past it).
    let t1 = (1.0 - (1.0 - 0.2 * WALL).sqrt()) / 0.1;
    for exact_on_surface in [true, false] {
        let mut toy = Toy::new(2, |_, x, _, dx| {
            dx[0] = x[1];
            dx[1] = -0.1;
        });
        toy.specs = vec![GuardSpec::new("wall", Direction::Either, GuardKind::Jump)];
        toy.guard = |_, _, x| x[0] - WALL;
        toy.reset = if exact_on_surface {
            |c, _, x, _| {
                if let Jump::Guard(_) = c {
                    x[0] = WALL;
                    x[1] = -x[1];
                }
            }
        } else {
            |c, _, x, _| {
                if let Jump::Guard(_) = c {
                    x[1] = -x[1];
                }
            }
        };
        let mut x = [0.0, 1.0];
        let mut rec = Recorder::default();
        let out = Simulator::new(tight())
            .run(&mut toy, 0.0, &mut x, &mut 0, 5.0, &mut rec)
            .unwrap();
        let jumps = toy.guard_jumps();
        assert_eq!(jumps.len(), 1, "exact={exact_on_surface}: {jumps:?}");
        assert!((jumps[0].1 - t1).abs() <= 1e-12, "{} vs {t1}", jumps[0].1);
        assert_eq!(out.stats.jumps, 1);
        let (v1, tau) = (1.0 - 0.1 * t1, 5.0 - t1);
        let x_end = WALL - v1 * tau - 0.05 * tau * tau;
        assert!((x[0] - x_end).abs() < 1e-10, "{x:?} vs {x_end}");
        let g_after = rec.events[0].3[0] - WALL;
        if !exact_on_surface {
            // Just past the surface: an `Either` guard would see + then - if it were armed.
            assert!(g_after > 0.0 && g_after < 1e-11, "{g_after:e}");
        }
        assert!(!rec
            .events
            .iter()
            .any(|e| matches!(e.1, EventKind::SlidingStart { .. })));
    }

    // The bouncing ball's reset leaves it exactly on the floor moving up; the falling guard
    // must wait for the next descent: impacts are a full flight apart.
    let mut ball = oosim_hybrid::known::BouncingBall::default();
    let mut log = oosim_hybrid::known::EventLog::default();
    let mut x = ball.initial_state();
    Simulator::new(tight())
        .run(&mut ball, 0.0, &mut x, &mut (), 5.0, &mut log)
        .unwrap();
    let t = log.times_of("impact");
    assert_eq!(t.len(), 2, "{t:?}");
    assert!((t[1] - t[0] - 2.0 * 0.8 * (2.0 * 10.0 * 9.81f64).sqrt() / 9.81).abs() < 1e-9);
}

/// x = t exactly (x' = 1); guard cos(2 pi x) crosses zero at k + 1/4 and k + 3/4; steps of
/// exactly 1 s (h_init = h_max = 1) from integer to integer.
fn fast_guard_run(guard_samples: usize) -> Vec<f64> {
    let mut toy = Toy::new(1, unit_drift);
    toy.specs = vec![GuardSpec::new(
        "fast",
        Direction::Either,
        GuardKind::Observe,
    )];
    toy.guard = |_, _, x| (2.0 * PI * x[0]).cos();
    let mut cfg = tight();
    cfg.h_init = Some(1.0);
    cfg.h_max = 1.0;
    cfg.guard_samples = guard_samples;
    let mut rec = Recorder::default();
    let out = Simulator::new(cfg)
        .run(&mut toy, 0.0, &mut [0.0], &mut 0, 20.0, &mut rec)
        .unwrap();
    assert_eq!(out.stats.steps, 20, "one step per second");
    rec.guard_times("fast")
}

#[test]
fn two_crossings_within_one_step_are_both_found() {
    let t = fast_guard_run(4);
    assert_eq!(t.len(), 40, "{t:?}");
    let cfg = tight();
    for (k, &tk) in t.iter().enumerate() {
        let exact = (k / 2) as f64 + if k % 2 == 0 { 0.25 } else { 0.75 };
        assert!(
            (tk - exact).abs() <= cfg.event_tolerance(exact),
            "{tk} vs {exact}"
        );
    }
    // Documented limitation: without interior samples the guard is checked at the step's ends
    // only, where cos(2 pi k) = 1 on both sides, so every pair of crossings is invisible.
    assert!(fast_guard_run(0).is_empty());
}

#[test]
fn simultaneous_events_are_handled_in_guard_index_order() {
    // Three jump guards cross zero at t = 1 (x' = 1): guard 2 exactly at 1, guard 1 1e-14 s
    // earlier (within an event tolerance of 1e-12 s: the same instant), guard 0 exactly at 1
    // with another slope. Guard 1 is located first, yet the resets run in index order 0, 1, 2.
    let mut toy = Toy::new(1, unit_drift);
    toy.specs = vec![
        GuardSpec::new("g0", Direction::Rising, GuardKind::Jump),
        GuardSpec::new("g1", Direction::Rising, GuardKind::Jump),
        GuardSpec::new("g2", Direction::Rising, GuardKind::Jump),
    ];
    toy.guard = |i, _, x| match i {
        0 => 3.0 * (x[0] - 1.0),
        1 => x[0] - (1.0 - 1e-14),
        _ => x[0] - 1.0,
    };
    let mut rec = Recorder::default();
    let mut cfg = tight();
    cfg.event_rtol = 1e-12;
    Simulator::new(cfg)
        .run(&mut toy, 0.0, &mut [0.0], &mut 0, 2.0, &mut rec)
        .unwrap();
    let jumps = toy.guard_jumps();
    assert_eq!(
        jumps.iter().map(|j| j.0).collect::<Vec<_>>(),
        vec![0, 1, 2],
        "{jumps:?}"
    );
    // One instant: the same time for all three, at which every guard has crossed.
    assert!(jumps.iter().all(|j| j.1 == jumps[0].1));
    assert!((jumps[0].1 - 1.0).abs() <= 2e-12, "{}", jumps[0].1);
    let names: Vec<_> = rec
        .events
        .iter()
        .map(|e| match e.1 {
            EventKind::Guard { name, .. } => name,
            _ => "other",
        })
        .collect();
    assert_eq!(names, ["g0", "g1", "g2"]);
}

#[test]
fn time_events_are_landed_on_exactly() {
    let schedule = vec![
        0.1,
        1.0 / 3.0,
        0.7,
        std::f64::consts::E,
        2.0 * PI / 3.0 + 1.0,
    ];
    let mut toy = Toy::new(1, unit_drift);
    toy.times = schedule.clone();
    toy.reset = |c, _, x, m| {
        if c == Jump::Time {
            x[0] += 1.0;
            *m += 1;
        }
    };
    let (mut x, mut mode) = ([0.0], 0);
    let mut rec = Recorder::default();
    let out = Simulator::new(tight())
        .run(&mut toy, 0.0, &mut x, &mut mode, 4.0, &mut rec)
        .unwrap();
    let fired: Vec<f64> = toy
        .fired
        .iter()
        .filter(|f| f.0 == Jump::Time)
        .map(|f| f.1)
        .collect();
    let bits = |v: &[f64]| v.iter().map(|t| t.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&fired), bits(&schedule), "{fired:?}");
    let recorded: Vec<f64> = rec
        .events
        .iter()
        .filter(|e| e.1 == EventKind::Time)
        .map(|e| e.0)
        .collect();
    assert_eq!(bits(&recorded), bits(&schedule));
    // Each time event's reset jumps x by exactly 1 at the scheduled instant; between them
    // x' = 1, so x(t) = t + (jumps so far).
    for (t, _, xb, xa) in rec.events.iter().filter(|e| e.1 == EventKind::Time) {
        assert!((xa[0] - xb[0] - 1.0).abs() <= 4.0 * f64::EPSILON * xa[0]);
        let k = schedule.iter().filter(|&&s| s < *t).count() as f64;
        assert!((xb[0] - (t + k)).abs() < 1e-12, "x({t}) = {}", xb[0]);
    }
    // Steps end on the scheduled times: some step ends at each of them exactly.
    for s in &schedule {
        assert!(rec.steps.iter().any(|st| st.2 == *s), "no step ends at {s}");
    }
    assert_eq!(mode, 5);
    assert_eq!(out.stats.jumps, 5);
    assert!((x[0] - 9.0).abs() < 1e-12);
}

#[test]
fn a_terminal_guard_ends_the_run() {
    let mut toy = Toy::new(2, |_, x, _, dx| {
        dx[0] = x[1];
        dx[1] = -9.81;
    });
    toy.specs = vec![GuardSpec::new(
        "floor",
        Direction::Falling,
        GuardKind::Terminal,
    )];
    toy.guard = |_, _, x| x[0];
    let mut x = [1.0, 0.0];
    let mut rec = Recorder::default();
    let out = Simulator::new(tight())
        .run(&mut toy, 0.0, &mut x, &mut 0, 10.0, &mut rec)
        .unwrap();
    assert_eq!(
        out.reason,
        EndReason::Terminal {
            guard: 0,
            name: "floor"
        }
    );
    let exact = (2.0f64 / 9.81).sqrt();
    assert!((out.t - exact).abs() <= 1e-12, "{} vs {exact}", out.t);
    assert_eq!(rec.steps.last().unwrap().2, out.t, "no step past the guard");
    assert!(x[0].abs() < 1e-11 && (x[1] + 9.81 * exact).abs() < 1e-10);
    assert!(
        toy.guard_jumps().is_empty(),
        "a terminal guard does not jump"
    );
    assert!(matches!(
        rec.events.last().unwrap().1,
        EventKind::Terminal { guard: 0, .. }
    ));
}

/// The sliding block with a guard that refuses to slide.
struct NoSlide(SlidingBlock);

impl HybridModel for NoSlide {
    type Mode = bool;
    fn dim(&self) -> usize {
        1
    }
    fn flow(&self, t: f64, x: &[f64], m: &bool, dx: &mut [f64]) {
        self.0.flow(t, x, m, dx)
    }
    fn guard_count(&self) -> usize {
        1
    }
    fn guard_spec(&self, i: usize, m: &bool) -> Option<GuardSpec> {
        self.0
            .guard_spec(i, m)
            .map(|s| s.with_sliding(SlidingPolicy::Error))
    }
    fn guard(&self, i: usize, t: f64, x: &[f64], m: &bool) -> f64 {
        self.0.guard(i, t, x, m)
    }
    fn jump(&mut self, c: Jump, t: f64, x: &mut [f64], m: &mut bool) -> JumpAction {
        self.0.jump(c, t, x, m)
    }
}

#[test]
fn sliding_policy_error_names_the_surface_and_time() {
    let err = Simulator::new(tight())
        .run(
            &mut NoSlide(SlidingBlock::default()),
            0.0,
            &mut [1.0],
            &mut true,
            10.0,
            &mut (),
        )
        .unwrap_err();
    match err {
        SimError::SlidingNotAllowed {
            ref surface,
            time,
            rate_before,
            rate_after,
        } => {
            assert_eq!(surface, "sign");
            assert!((time - 2.0).abs() <= 1e-12, "{time}");
            // x' = 0.5 - 1 before (falling into the surface), 0.5 + 1 after (back up).
            assert!((rate_before + 0.5).abs() < 1e-9, "{rate_before}");
            assert!((rate_after - 1.5).abs() < 1e-9, "{rate_after}");
        }
        other => panic!("expected SlidingNotAllowed, got {other:?}"),
    }
}

#[test]
fn nan_in_the_flow_is_a_typed_error_with_the_component() {
    // From the start: component 1's derivative is NaN.
    let mut toy = Toy::new(2, |_, _, _, dx| {
        dx[0] = 1.0;
        dx[1] = f64::NAN;
    });
    let err = Simulator::new(tight())
        .run(&mut toy, 0.0, &mut [0.0, 0.0], &mut 0, 1.0, &mut ())
        .unwrap_err();
    assert!(
        matches!(err, SimError::NonFiniteState { time, component: 1, value } if time == 0.0 && value.is_nan()),
        "{err:?}"
    );

    // After a jump at t = 1 into a mode whose flow is NaN in component 1.
    let mut toy = Toy::new(2, |_, _, m, dx| {
        dx[0] = 1.0;
        dx[1] = if *m == 0 { 0.0 } else { f64::NAN };
    });
    toy.specs = vec![GuardSpec::new("switch", Direction::Rising, GuardKind::Jump)];
    toy.guard = |_, _, x| x[0] - 1.0;
    toy.reset = |c, _, _, m| {
        if let Jump::Guard(_) = c {
            *m = 1;
        }
    };
    let err = Simulator::new(tight())
        .run(&mut toy, 0.0, &mut [0.0, 0.0], &mut 0, 3.0, &mut ())
        .unwrap_err();
    match err {
        SimError::NonFiniteState {
            time, component, ..
        } => {
            assert_eq!(component, 1);
            assert!((time - 1.0).abs() <= 1e-12, "{time}");
        }
        other => panic!("{other:?}"),
    }

    // Inside a step: the flow turns NaN once x0 > 0.5 (t > 0.5). The stepper retries with
    // smaller steps and either reports the NaN or the step size underflow, at t = 0.5.
    let mut toy = Toy::new(2, |_, x, _, dx| {
        dx[0] = 1.0;
        dx[1] = if x[0] > 0.5 { f64::NAN } else { 0.0 };
    });
    let err = Simulator::new(tight())
        .run(&mut toy, 0.0, &mut [0.0, 0.0], &mut 0, 3.0, &mut ())
        .unwrap_err();
    match err {
        SimError::NonFiniteState { component: 1, .. } | SimError::StepSizeUnderflow { .. } => {}
        ref other => panic!("{other:?}"),
    }
    let t = err.time().expect("the error carries its time");
    assert!((t - 0.5).abs() < 1e-6, "{err:?}");
}

#[test]
fn a_discontinuous_flow_without_a_guard_completes_by_chattering_or_fails_with_its_time() {
    // x' = -sgn(x) from x = 1 with the switch not declared as a guard: from t = 1 on the
    // stepper chatters around x = 0 with steps of the order of the tolerance.
    let chatter = || Toy::new(1, |_, x, _, dx| dx[0] = -x[0].signum());
    let mut x = [1.0];
    let out = Simulator::new(SolverConfig::with_tolerances(1e-6, 1e-6))
        .run(&mut chatter(), 0.0, &mut x, &mut 0, 3.0, &mut ())
        .expect("at 1e-6 it gets through");
    assert_eq!(out.t, 3.0);
    assert!(x[0].abs() < 1e-5, "x(3) = {}", x[0]);
    assert!(out.stats.steps > 10_000, "chattering: {:?}", out.stats);

    // Tighter, with a step budget: the typed error carries the time it got to (just past 1).
    let mut cfg = SolverConfig::with_tolerances(1e-9, 1e-9);
    cfg.max_steps = 10_000;
    let err = Simulator::new(cfg)
        .run(&mut chatter(), 0.0, &mut [1.0], &mut 0, 3.0, &mut ())
        .unwrap_err();
    match err {
        SimError::TooManySteps { time, max_steps } => {
            assert_eq!(max_steps, 10_000);
            assert!((time - 1.0).abs() < 1e-3, "{err:?}");
            assert_eq!(err.time(), Some(time));
        }
        other => panic!("{other:?}"),
    }

    // x' = x^2 from x = 1 blows up at t = 1: step size underflow there, with the time.
    let mut blow = Toy::new(1, |_, x, _, dx| dx[0] = x[0] * x[0]);
    let err = Simulator::new(SolverConfig::with_tolerances(1e-12, 1e-12))
        .run(&mut blow, 0.0, &mut [1.0], &mut 0, 2.0, &mut ())
        .unwrap_err();
    match err {
        SimError::StepSizeUnderflow { time, h } => {
            assert!((time - 1.0).abs() < 1e-9, "{err:?}");
            assert!(h > 0.0 && h < 1e-12, "{err:?}");
            assert_eq!(err.time(), Some(time));
        }
        other => panic!("{other:?}"),
    }
}
