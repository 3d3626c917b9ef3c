use super::*;
use oosim_scenario::assemble::Signals;

fn on(t: f64, k: usize, x: f64, v: f64) -> EventRow {
    EventRow {
        t,
        kind: EventRowKind::ThrusterOn,
        actuator: ["thruster1", "thruster2"][k],
        value: [50.0, -50.0][k],
        detail: f64::NAN,
        state: vec![x, v],
    }
}

fn off(t: f64, k: usize, x: f64, v: f64) -> EventRow {
    EventRow {
        kind: EventRowKind::ThrusterOff,
        value: 0.0,
        ..on(t, k, x, v)
    }
}

/// A synthetic alternating cycle: pulses of `tau` every `half` seconds, states repeating,
/// `e0` swinging between -0.02 and 0.03 in the trajectory.
fn alternating(
    n: usize,
    half: f64,
    tau: f64,
    jitter: impl Fn(usize) -> f64,
) -> (Vec<EventRow>, Vec<TrajectoryRow>) {
    let mut ev = Vec::new();
    let mut tr = Vec::new();
    let mut t = 1.0;
    for i in 0..n {
        let k = i % 2;
        let x = [0.98, 1.03][k] + jitter(i);
        let v = [-0.002, 0.006][k];
        ev.push(on(t, k, x, v));
        ev.push(off(t + tau, k, x, v));
        tr.push(TrajectoryRow {
            t,
            state: vec![x, 0.0],
            signals: Signals {
                x_des: 1.0,
                e0: x - 1.0,
                distances: [f64::NAN; 2],
                thrust: [0.0; 2],
                manipulators: [0.0; 2],
                commands: [0.0; 2],
                ..Signals::default()
            },
        });
        t += half + jitter(i);
    }
    (ev, tr)
}

#[test]
fn detects_an_alternating_cycle() {
    let (ev, tr) = alternating(9, 10.0, 0.1, |_| 0.0);
    let c = analyze(&ev, &tr, 95.0, &LimitCycleConfig::default()).unwrap();
    assert!((c.period - 20.0).abs() < 1e-9, "{}", c.period);
    assert_eq!(c.pattern, vec![0, 1]);
    assert!((c.impulse_per_cycle - 10.0).abs() < 1e-9);
    assert!((c.firing_frequency - 0.1).abs() < 1e-12);
    assert!((c.amplitude - 0.025).abs() < 1e-12);
    assert_eq!(c.periods_observed, 4);
}

#[test]
fn a_transient_before_the_cycle_is_skipped() {
    // The first three firings are off the cycle; the tail converges.
    let (ev, tr) = alternating(11, 10.0, 0.1, |i| {
        if i < 3 {
            0.5 / (i + 1) as f64
        } else {
            0.0
        }
    });
    let c = analyze(&ev, &tr, 120.0, &LimitCycleConfig::default()).unwrap();
    assert!((c.period - 20.0).abs() < 1e-9);
    assert!(c.converged_since > 30.0, "{}", c.converged_since);
}

#[test]
fn too_few_firings() {
    let (ev, tr) = alternating(2, 10.0, 0.1, |_| 0.0);
    let r = analyze(&ev, &tr, 25.0, &LimitCycleConfig::default());
    assert_eq!(
        r,
        Err(NoCycleReason::TooFewFirings {
            firings: 2,
            needed: 3
        })
    );
}

#[test]
fn a_growing_interval_is_drifting() {
    let (ev, tr) = alternating(12, 10.0, 0.1, |i| 0.01 * i as f64);
    match analyze(&ev, &tr, 125.0, &LimitCycleConfig::default()) {
        Err(NoCycleReason::Drifting {
            firings_per_cycle,
            period_change,
        }) => {
            assert_eq!(firings_per_cycle, 2);
            assert!(period_change > 1e-3);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn random_thrusters_are_aperiodic() {
    // A fixed pseudo-random pattern of thrusters and times (LCG), no repeats.
    let mut s = 12345u64;
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 33) as f64 / (1u64 << 31) as f64
    };
    let mut ev = Vec::new();
    let mut t = 0.0;
    for _ in 0..40 {
        t += 0.5 + next();
        let k = usize::from(next() > 0.5);
        ev.push(on(t, k, next(), next()));
        ev.push(off(t + 0.1, k, 0.0, 0.0));
    }
    let r = analyze(&ev, &[], t + 1.0, &LimitCycleConfig::default());
    assert!(
        matches!(
            r,
            Err(NoCycleReason::Aperiodic { .. }) | Err(NoCycleReason::Drifting { .. })
        ),
        "{r:?}"
    );
    assert!(r.is_err());
}

#[test]
fn firings_that_stop_have_ceased() {
    let (ev, tr) = alternating(9, 10.0, 0.1, |_| 0.0);
    let r = analyze(&ev, &tr, 500.0, &LimitCycleConfig::default());
    assert!(matches!(r, Err(NoCycleReason::Ceased { .. })), "{r:?}");
}

#[test]
fn sliding_is_reported_as_such() {
    let mut ev = vec![on(0.0, 0, 0.0, 0.0)];
    ev.push(EventRow {
        kind: EventRowKind::SlidingStart,
        ..on(2.0, 0, 0.5, 0.1)
    });
    ev.push(EventRow {
        kind: EventRowKind::SlidingEnd,
        ..on(5.5, 0, 0.9, 0.0)
    });
    match analyze(&ev, &[], 10.0, &LimitCycleConfig::default()) {
        Err(NoCycleReason::Sliding { phases, time }) => {
            assert_eq!(phases, 1);
            assert!((time - 3.5).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_hold_starts_at_the_last_reference_corner() {
    let mut ev = alternating(3, 10.0, 0.1, |_| 0.0).0;
    ev.insert(
        1,
        EventRow {
            kind: EventRowKind::ReferenceBreakpoint,
            actuator: "",
            ..on(5.0, 0, 0.0, 0.0)
        },
    );
    assert_eq!(hold_start(&ev), 5.0);
    assert_eq!(hold_start(&[]), 0.0);
}
