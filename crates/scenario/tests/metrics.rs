//! The metrics of summary.json (docs/outputs.md, "Metrics") against independent references,
//! under both engines: settling time and overshoot of a second-order step response in closed
//! form; opposing firing and the impulse of each phase against the event log; time at the
//! force limit against the closed-form motion under constant forces; the peak manipulator
//! force against a fine sampling of the trajectory.

use oosim_controllers::Backstepping;
use oosim_hybrid::Simulator;
use oosim_plants::{Desired, Forces, FreeFlyers};
use oosim_scenario::assemble::ClosedLoop;
use oosim_scenario::run::{
    rest_from, simulate, EventRow, EventRowKind, MemorySink, MetricFigures, Metrics, RunOptions,
    Summary,
};
use oosim_scenario::Scenario;

const ENGINES: [&str; 2] = ["dp5", "exact"];

fn load(src: &str) -> Scenario {
    Scenario::from_toml_str(src, "metrics.toml")
        .unwrap_or_else(|e| panic!("{e}\n{src}"))
        .scenario
}

fn run(s: &Scenario) -> (Summary, MemorySink) {
    let mut sink = MemorySink::default();
    let r = simulate(s, RunOptions::default(), &mut sink).expect("assembles");
    assert!(r.failure.is_none(), "{:?}", r.failure);
    (r.summary, sink)
}

/// The intervals (s) during which thruster `name` delivers force, from the event rows alone.
fn on_intervals(events: &[EventRow], name: &str, t_end: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut since = None;
    for r in events.iter().filter(|r| r.actuator == name) {
        match r.kind {
            EventRowKind::ThrusterOn => since = Some(r.t),
            EventRowKind::ThrusterOff => {
                if let Some(t0) = since.take() {
                    out.push((t0, r.t));
                }
            }
            _ => {}
        }
    }
    if let Some(t0) = since {
        out.push((t0, t_end));
    }
    out
}

/// Length (s) of the intersection of two sets of disjoint intervals.
fn overlap(a: &[(f64, f64)], b: &[(f64, f64)]) -> f64 {
    let mut sum = 0.0;
    for &(a0, a1) in a {
        for &(b0, b1) in b {
            sum += (a1.min(b1) - a0.max(b0)).max(0.0);
        }
    }
    sum
}

/// The paper trapezoid with thruster triggers of 10 N: both thrusters fire most of the run.
fn trapezoid_trigger_10(engine: &str) -> Scenario {
    load(&format!(
        "name = \"t10\"\nduration = 100.0\n[thrusters]\nforce = 50.0\ntrigger = 10.0\n\
         [controller]\nkind = \"backstepping\"\n[reference]\nkind = \"trapezoid\"\naccel = 0.05\n\
         ramp_time = 10.0\ncruise_time = 40.0\nstart = 0.0\n[solver]\nmethod = \"{engine}\"\n"
    ))
}

#[test]
fn opposing_firing_and_the_phase_impulses_match_the_event_log() {
    for engine in ENGINES {
        let (s, sink) = run(&trapezoid_trigger_10(engine));
        assert_eq!(s.engine, engine);
        let m = &s.metrics;
        let on1 = on_intervals(&sink.events, "thruster1", s.t_end);
        let on2 = on_intervals(&sink.events, "thruster2", s.t_end);
        let both = overlap(&on1, &on2);
        // Each thruster fires about 94 s of the 100 s; together at least 88 s of them.
        let each = [
            overlap(&on1, &[(0.0, 100.0)]),
            overlap(&on2, &[(0.0, 100.0)]),
        ];
        assert!(each.iter().all(|&t| t > 93.0 && t < 95.0), "{each:?}");
        assert!(both > 87.0, "{both}");
        assert!(
            (m.opposing_firing_time - both).abs() < 1e-9,
            "{engine}: {} vs the event log's {both}",
            m.opposing_firing_time
        );
        // Both deliver 50 N while opposing.
        assert!((m.opposing_impulse - 100.0 * both).abs() < 1e-7, "{engine}");
        // The manoeuvre ends at the trapezoid's last corner, 60 s.
        assert_eq!(m.manoeuvre_end, Some(60.0));
        let manoeuvre = 50.0 * (overlap(&on1, &[(0.0, 60.0)]) + overlap(&on2, &[(0.0, 60.0)]));
        let hold = 50.0 * (overlap(&on1, &[(60.0, 100.0)]) + overlap(&on2, &[(60.0, 100.0)]));
        // The impulse quadrature is integrated to the solver's tolerance (rtol 1e-9).
        let tol = 1e-9 * s.thruster_impulse;
        assert!((m.impulse_manoeuvre - manoeuvre).abs() < tol, "{engine}");
        assert!((m.impulse_hold - hold).abs() < tol, "{engine}");
        assert!((m.impulse_manoeuvre + m.impulse_hold - s.thruster_impulse).abs() < 1e-9);
        // The step is the trapezoid's travel, 0.05 * 10 * (10 + 40) = 25 m; the band 2 % of it.
        assert_eq!(m.reference_step, Some(25.0));
        assert!((m.settling_band - 0.5).abs() < 1e-15);
    }
}

/// A rigid body of mass `m` under `s = -(kp e + kd e')` delivered exactly (proportional
/// thrusters), stepping to a hold at 1 m from rest at 0: `m e'' + kd e' + kp e = 0`.
const MASS: f64 = 580.0;
const KP: f64 = 580.0;
const KD: f64 = 348.0;
const BAND: f64 = 0.02;

/// `e(t)` of the step response in closed form: `e(0) = -1 m`, `e'(0) = 0`.
fn step_error(t: f64) -> f64 {
    let wn = (KP / MASS).sqrt();
    let zeta = KD / (2.0 * (KP * MASS).sqrt());
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    -(-zeta * wn * t).exp() * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin())
}

/// The last time (s) `|e| = BAND`, by brute force on the closed form: a 1 ms scan back from
/// the end, then bisection of the crossing.
fn step_settling_time(t_end: f64) -> f64 {
    let outside = |t: f64| step_error(t).abs() > BAND;
    assert!(!outside(t_end));
    let mut t = t_end;
    while !outside(t) {
        t -= 1e-3;
    }
    let (mut lo, mut hi) = (t, t + 1e-3);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if outside(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

fn pd_step_metrics(engine: &str) -> MetricFigures {
    let s = load(&format!(
        "name = \"pd_step\"\nduration = 40.0\n[plant]\nkind = \"rigid_body\"\nbody_mass = {MASS}\n\
         [controller]\nkind = \"pd_on_off\"\nkp = {KP}\nkd = {KD}\n[reference]\nkind = \"hold\"\n\
         position = 1.0\n[solver]\nrtol = 1e-11\natol = 1e-13\n[output]\nsettling_band = {BAND}\n"
    ));
    let (model, mut x, mut mode) = ClosedLoop::from_scenario(&s, 0).expect("assembles");
    let mut model = model.with_proportional_thrusters();
    let cfg = s.to_solver_config();
    let mut metrics = Metrics::new(
        &model,
        s.output.settling_band,
        cfg.event_rtol,
        cfg.max_root_iterations,
    );
    let mut sim = Simulator::new(cfg);
    let out = if engine == "exact" {
        sim.run_affine(&mut model, 0.0, &mut x, &mut mode, s.duration, &mut metrics)
    } else {
        sim.run(&mut model, 0.0, &mut x, &mut mode, s.duration, &mut metrics)
    }
    .expect("runs");
    metrics.figures(&model, out.t, &x)
}

#[test]
fn settling_time_and_overshoot_of_a_second_order_step_match_the_closed_form() {
    let zeta = KD / (2.0 * (KP * MASS).sqrt());
    // Classical overshoot of an underdamped step, exp(-zeta pi / sqrt(1 - zeta^2)) of it.
    let overshoot = (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
    let settling = step_settling_time(40.0);
    assert!(settling > 5.0 && settling < 20.0, "{settling}");
    for engine in ENGINES {
        let m = pd_step_metrics(engine);
        assert_eq!(m.reference_step, Some(1.0));
        assert_eq!(m.settling_band, BAND);
        let o = m.overshoot.expect("a step has an overshoot");
        assert!((o - overshoot).abs() < 1e-8, "{engine}: {o} vs {overshoot}");
        assert!((m.overshoot_relative.unwrap() - overshoot).abs() < 1e-8);
        let ts = m.settling_time.expect("settles");
        assert!(
            (ts - settling).abs() < 1e-7,
            "{engine}: settling {ts} vs {settling}"
        );
        // A hold rests from the start: everything is hold.
        assert_eq!(m.manoeuvre_end, Some(0.0));
        assert!(m.peak_manipulator_force.is_none() && m.time_at_force_limit.is_none());
    }
}

/// A step whose band is never reached by the end has no settling time; one inside the band
/// throughout settles at 0.
#[test]
fn settling_time_is_null_when_outside_at_the_end_and_zero_when_never_outside() {
    let s = load(
        "name = \"late\"\nduration = 3.0\n[controller]\nkind = \"backstepping\"\n\
         [reference]\nkind = \"hold\"\nposition = 0.5\n",
    );
    let (summary, _) = run(&s);
    assert!(summary.final_body_error.abs() > summary.metrics.settling_band);
    assert_eq!(summary.metrics.settling_time, None);
    let wide = load(
        "name = \"wide\"\nduration = 3.0\n[reference]\nkind = \"hold\"\nposition = 0.5\n\
         [output]\nsettling_band = 0.6\n",
    );
    assert_eq!(run(&wide).0.metrics.settling_time, Some(0.0));
}

/// Backstepping from rest towards a hold at 0.5 m, both manipulators limited to 150 N: both
/// start saturated, with the thrusters' states of t = 0 until well after both leave the limit.
fn saturating(engine: &str) -> Scenario {
    load(&format!(
        "name = \"sat\"\nduration = 30.0\n[controller]\nkind = \"backstepping\"\n\
         manipulator_force_limit = 150.0\n[reference]\nkind = \"hold\"\nposition = 0.5\n\
         [solver]\nmethod = \"{engine}\"\n"
    ))
}

#[test]
fn time_at_the_force_limit_matches_the_motion_under_constant_forces() {
    const LIMIT: f64 = 150.0;
    // The defaults: 400 kg body, 90 kg robots, 3 m reach, gains [1.5, 0.8, 0.8], paper law.
    let plant = FreeFlyers::new(400.0, [90.0, 90.0], 3.0).unwrap();
    let law = Backstepping::new([1.5, 0.8, 0.8], oosim_controllers::ThrustLaw::Paper).unwrap();
    for engine in ENGINES {
        let (s, sink) = run(&saturating(engine));
        let first = &sink.trajectory[0];
        let sig = first.signals;
        assert_eq!(sig.manipulators.map(f64::abs), [LIMIT, LIMIT], "{engine}");
        // No thruster switches before both arms leave the limit.
        let exits: Vec<&EventRow> = sink
            .events
            .iter()
            .filter(|r| r.kind == EventRowKind::ManipulatorUnsaturated)
            .collect();
        assert_eq!(exits.len(), 2, "{engine}");
        let last_exit = exits.iter().map(|r| r.t).fold(0.0, f64::max);
        assert!(sink
            .events
            .iter()
            .all(
                |r| r.kind != EventRowKind::ThrusterOn && r.kind != EventRowKind::ThrusterOff
                    || r.t == 0.0
                    || r.t > last_exit
            ));
        // Against the event log: each arm is at its limit from 0 to its exit.
        let t_lim = s.metrics.time_at_force_limit.expect("free flyers");
        for r in &exits {
            let k = usize::from(r.actuator == "manipulator2");
            assert!((t_lim[k] - r.t).abs() < 1e-12, "{engine}: arm {k}");
        }
        // Against the closed form: under the constant forces of t = 0 every body moves with
        // constant acceleration, and the first arm to leave does so when its command of
        // eq. 7 comes back to the limit.
        let forces = Forces {
            u1: sig.thrust[0],
            u2: sig.thrust[1],
            u10: sig.manipulators[0],
            u02: sig.manipulators[1],
        };
        let a = plant.accelerations(&forces);
        let x0 = &first.state;
        let command = |t: f64| {
            let mut x = [0.0; 6];
            for i in 0..3 {
                x[2 * i] = x0[2 * i] + x0[2 * i + 1] * t + 0.5 * a[i] * t * t;
                x[2 * i + 1] = x0[2 * i + 1] + a[i] * t;
            }
            let d = Desired {
                position: 0.5,
                velocity: 0.0,
                acceleration: 0.0,
            };
            let o = law.output(&plant.masses(), &plant.errors(&x, &d), 0.0);
            [o.u10.abs(), o.u02.abs()]
        };
        let k = if t_lim[0] < t_lim[1] { 0 } else { 1 };
        // The first 1 ms sample below the limit brackets the exit (the command rises again
        // later under these forces, which no longer act then).
        assert!(command(0.0)[k] > LIMIT);
        let mut hi = 1e-3;
        while command(hi)[k] > LIMIT {
            hi += 1e-3;
        }
        let mut lo = hi - 1e-3;
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if command(mid)[k] > LIMIT {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        assert!(
            (t_lim[k] - hi).abs() < 1e-9,
            "{engine}: arm {k} at the limit {} s, closed form {hi} s",
            t_lim[k]
        );
        assert_eq!(s.metrics.peak_manipulator_force, Some([LIMIT, LIMIT]));
    }
}

#[test]
fn the_peak_manipulator_force_bounds_a_fine_sampling_of_the_trajectory() {
    // The paper trapezoid: no limit, the peak is an interior extremum of the forces.
    for engine in ENGINES {
        let s = load(&format!(
            "name = \"peak\"\nduration = 100.0\n[controller]\nkind = \"backstepping\"\n\
             [reference]\nkind = \"trapezoid\"\naccel = 0.05\nramp_time = 10.0\n\
             cruise_time = 40.0\nstart = 0.0\n[solver]\nmethod = \"{engine}\"\n\
             [output]\nstep = 0.001\n"
        ));
        let (summary, sink) = run(&s);
        let peak = summary.metrics.peak_manipulator_force.unwrap();
        for (k, &p) in peak.iter().enumerate() {
            let sampled = sink
                .trajectory
                .iter()
                .map(|r| r.signals.manipulators[k].abs())
                .fold(0.0, f64::max);
            assert!(p >= sampled - 1e-9, "{engine} {k}: {p} < {sampled}");
            assert!(
                p - sampled < 1e-6 * sampled,
                "{engine} {k}: {p} vs sampled {sampled}"
            );
        }
        assert!(peak[0] > 40.0 && peak[0] < 40.5, "{peak:?}");
        // Without a limit no time is spent at one; no opposing firing at the paper's trigger.
        assert_eq!(summary.metrics.time_at_force_limit, Some([0.0, 0.0]));
        assert_eq!(summary.metrics.opposing_firing_time, 0.0);
    }
}

#[test]
fn a_sine_has_no_step_its_band_is_one_centimetre_and_all_its_impulse_is_manoeuvre() {
    let s = load(
        "name = \"sine\"\nduration = 20.0\n[reference]\nkind = \"sine\"\namplitude = 5.0\n\
         omega = 0.07\nphase = 0.0\noffset = 0.0\n",
    );
    assert_eq!(
        rest_from(&oosim_controllers::Reference::sine(5.0, 0.07, 0.0, 0.0).unwrap()),
        None
    );
    let (summary, _) = run(&s);
    let m = &summary.metrics;
    assert_eq!(m.reference_step, None);
    assert_eq!(m.overshoot, None);
    assert_eq!(m.settling_band, 0.01);
    assert_eq!(m.manoeuvre_end, None);
    assert_eq!(m.impulse_manoeuvre, summary.thruster_impulse);
    assert_eq!(m.impulse_hold, 0.0);
}
