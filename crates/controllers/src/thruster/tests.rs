use super::*;
use proptest::prelude::*;

fn cfg(trigger: f64, hysteresis: f64, min_on_time: f64, lag: f64) -> ThrusterConfig {
    ThrusterConfig {
        force: 50.0,
        trigger,
        hysteresis,
        min_on_time,
        lag,
        isp: None,
    }
}

/// A small event-driven driver, as the closed-loop model will be: march on a grid, land on
/// time events, locate guard crossings by bisection. Returns the delivered firing intervals.
fn drive(mut thr: Thruster, c: impl Fn(f64) -> f64, t_end: f64) -> (Vec<(f64, f64)>, Thruster) {
    let dt = 1e-2;
    let mut t = 0.0;
    let mut intervals = Vec::new();
    let mut started: Option<f64> = None;
    let mut record =
        |thr: &Thruster, t: f64, started: &mut Option<f64>| match (thr.is_firing(), *started) {
            (true, None) => *started = Some(t),
            (false, Some(s)) => {
                intervals.push((s, t));
                *started = None;
            }
            _ => {}
        };
    thr.reevaluate(0.0, c(0.0));
    record(&thr, 0.0, &mut started);
    while t < t_end {
        let te = thr.next_time_event(t);
        let mut t_next = (t + dt).min(t_end);
        let lands_on_event = matches!(te, Some(te) if te <= t_next);
        if let Some(te) = te.filter(|_| lands_on_event) {
            t_next = te;
        }
        let (g0, g1) = (thr.guard(c(t)), thr.guard(c(t_next)));
        let crossed = match thr.guard_direction() {
            GuardDirection::Rising => g0 < 0.0 && g1 >= 0.0,
            GuardDirection::Falling => g0 > 0.0 && g1 <= 0.0,
        };
        if crossed {
            let (mut lo, mut hi) = (t, t_next);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                let gm = thr.guard(c(mid));
                let past = match thr.guard_direction() {
                    GuardDirection::Rising => gm >= 0.0,
                    GuardDirection::Falling => gm <= 0.0,
                };
                if past {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            t = hi;
            thr.on_crossing(t);
        } else {
            t = t_next;
            if lands_on_event {
                thr.on_time(t, c(t));
            }
        }
        record(&thr, t, &mut started);
    }
    if let Some(s) = started {
        intervals.push((s, f64::INFINITY));
    }
    (intervals, thr)
}

fn assert_intervals(got: &[(f64, f64)], want: &[(f64, f64)]) {
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    for (g, w) in got.iter().zip(want) {
        assert!(
            (g.0 - w.0).abs() < 1e-9 && (g.1 - w.1).abs() < 1e-9,
            "{got:?} vs {want:?}"
        );
    }
}

#[test]
fn hysteresis_thresholds_and_directions() {
    let mut left = Thruster::new(cfg(40.0, 2.0, 0.0, 0.0), Side::Left).unwrap();
    assert_eq!(left.guard_direction(), GuardDirection::Rising);
    assert_eq!(left.guard(42.0), 0.0);
    assert!(left.guard(41.9) < 0.0);
    assert_eq!(left.guard_rate(3.0), 3.0);
    left.on_crossing(1.0);
    assert!(left.is_commanded_on() && left.is_firing());
    assert_eq!(left.delivered_force(), 50.0);
    assert_eq!(left.guard_direction(), GuardDirection::Falling);
    assert_eq!(left.guard(42.0), 4.0);
    assert_eq!(left.guard(38.0), 0.0);

    let mut right = Thruster::new(cfg(40.0, 2.0, 0.0, 0.0), Side::Right).unwrap();
    assert_eq!(right.guard(-42.0), 0.0);
    assert!(right.guard(42.0) < 0.0);
    assert_eq!(right.guard_rate(3.0), -3.0);
    right.on_crossing(1.0);
    assert_eq!(right.delivered_force(), -50.0);
    assert_eq!(right.guard(-38.0), 0.0);
}

#[test]
fn reevaluate_honours_hysteresis() {
    let mut t = Thruster::new(cfg(40.0, 2.0, 0.0, 0.0), Side::Left).unwrap();
    t.reevaluate(0.0, 41.0);
    assert!(!t.is_commanded_on(), "41 N is below the on level 42 N");
    t.reevaluate(0.1, 42.0);
    assert!(t.is_commanded_on(), "c >= ft + h turns on");
    t.reevaluate(0.2, 39.0);
    assert!(t.is_commanded_on(), "39 N is above the off level 38 N");
    t.reevaluate(0.3, 37.9);
    assert!(!t.is_commanded_on());
    assert_eq!(t.firings(), 1);
}

#[test]
fn turn_off_before_min_on_time_is_deferred_and_decided_then() {
    let mut t = Thruster::new(cfg(40.0, 0.0, 1.0, 0.0), Side::Left).unwrap();
    t.reevaluate(0.5, 50.0);
    t.on_crossing(0.9);
    assert!(t.is_commanded_on() && t.is_firing());
    assert_eq!(t.off_deferred_to(), Some(1.5));
    assert_eq!(t.next_time_event(0.9), Some(1.5));
    assert_eq!(t.next_time_event(1.5), None);
    let mut stays = t.clone();
    // Decided against c at the expiry: still above ft, stays on.
    stays.on_time(1.5, 45.0);
    assert!(stays.is_firing() && stays.off_deferred_to().is_none());
    // Below ft: turns off then.
    t.on_time(1.5, 30.0);
    assert!(!t.is_commanded_on() && !t.is_firing());
    // After the minimum on-time a turn-off is immediate.
    let mut late = Thruster::new(cfg(40.0, 0.0, 1.0, 0.0), Side::Left).unwrap();
    late.reevaluate(0.0, 50.0);
    late.on_crossing(1.0);
    assert!(!late.is_firing() && late.off_deferred_to().is_none());
}

#[test]
fn reevaluate_on_during_deferral_cancels_it() {
    let mut t = Thruster::new(cfg(40.0, 0.0, 1.0, 0.0), Side::Left).unwrap();
    t.reevaluate(0.0, 50.0);
    t.reevaluate(0.2, 10.0);
    assert_eq!(t.off_deferred_to(), Some(1.0));
    t.reevaluate(0.4, 10.0);
    assert_eq!(
        t.off_deferred_to(),
        Some(1.0),
        "a second off request keeps the expiry"
    );
    t.reevaluate(0.6, 50.0);
    assert_eq!(t.off_deferred_to(), None);
    assert_eq!(t.next_time_event(0.6), None);
}

#[test]
fn lag_shifts_both_edges() {
    let mut t = Thruster::new(cfg(40.0, 0.0, 0.0, 0.3), Side::Right).unwrap();
    t.reevaluate(1.0, -50.0);
    assert!(t.is_commanded_on() && !t.is_firing());
    assert_eq!(t.next_time_event(1.0), Some(1.3));
    t.on_time(1.3, -50.0);
    assert!(t.is_firing() && t.firings() == 1);
    assert_eq!(t.delivered_force(), -50.0);
    t.on_crossing(2.0);
    assert!(!t.is_commanded_on() && t.is_firing());
    assert_eq!(t.next_time_event(2.0), Some(2.3));
    t.on_time(2.3, 0.0);
    assert!(!t.is_firing() && t.pending_changes() == 0);
}

#[test]
fn quick_toggles_within_one_lag_are_all_delivered() {
    let mut t = Thruster::new(cfg(40.0, 0.0, 0.0, 1.0), Side::Left).unwrap();
    t.reevaluate(0.0, 50.0);
    t.on_crossing(0.25);
    t.on_crossing(0.5);
    assert_eq!(t.pending_changes(), 3);
    t.on_time(1.0, 50.0);
    assert!(t.is_firing());
    assert_eq!(t.next_time_event(1.0), Some(1.25));
    t.on_time(1.25, 50.0);
    assert!(!t.is_firing());
    t.on_time(1.5, 50.0);
    assert!(t.is_firing() && t.firings() == 2);
    // Two toggles at one instant cancel: nothing is delivered, nothing counted.
    t.on_crossing(2.0);
    t.on_crossing(2.0);
    assert_eq!(t.pending_changes(), 0);
    assert!(t.is_commanded_on());
}

#[test]
fn many_toggles_within_one_lag_are_all_delivered_in_order() {
    // A noisy 100 Hz controller can toggle at every sample: 30 toggles within a 0.3 s lag.
    let mut t = Thruster::new(cfg(0.0, 0.0, 0.0, 0.3), Side::Left).unwrap();
    for k in 0..40 {
        t.on_crossing(k as f64 * 0.01);
    }
    assert_eq!(
        t.pending_changes(),
        40,
        "nothing is delivered before on_time runs"
    );
    let mut firing = Vec::new();
    let mut now = 0.0;
    while let Some(te) = t.next_time_event(now) {
        t.on_time(te, 0.0);
        firing.push((te, t.is_firing()));
        now = te;
    }
    assert_eq!(firing.len(), 40);
    for (k, (te, on)) in firing.iter().enumerate() {
        assert!((te - (k as f64 * 0.01 + 0.3)).abs() < 1e-12, "{k}: {te}");
        assert_eq!(*on, k % 2 == 0, "{k}");
    }
    assert_eq!(t.firings(), 20);
}

#[test]
fn driven_schmitt_trigger_matches_closed_form() {
    let c = |t: f64| 50.0 * t.sin();
    let on = 0.84f64.asin();
    let off = std::f64::consts::PI - 0.76f64.asin();
    for (side, sign) in [(Side::Left, 1.0), (Side::Right, -1.0)] {
        let thr = Thruster::new(cfg(40.0, 2.0, 0.0, 0.0), side).unwrap();
        let (iv, thr) = drive(thr, |t| sign * c(t), 4.0);
        assert_intervals(&iv, &[(on, off)]);
        assert_eq!(thr.firings(), 1);
        let thr = Thruster::new(cfg(40.0, 2.0, 0.0, 0.3), side).unwrap();
        let (iv, _) = drive(thr, |t| sign * c(t), 4.0);
        assert_intervals(&iv, &[(on + 0.3, off + 0.3)]);
    }
}

#[test]
fn driven_min_on_time_turns_off_at_expiry() {
    // Natural pulse asin(0.8)..pi - asin(0.8) is 1.29 s long; the valve holds it for 2 s.
    let on = 0.8f64.asin();
    let thr = Thruster::new(cfg(40.0, 0.0, 2.0, 0.3), Side::Left).unwrap();
    let (iv, _) = drive(thr, |t| 50.0 * t.sin(), 6.0);
    assert_intervals(&iv, &[(on + 0.3, on + 2.3)]);
}

#[test]
fn driven_min_on_time_keeps_on_when_command_recovered() {
    // c = 41 + 3 sin 5t: on at 0, dips below 40 at 0.696 s (deferred to 1.2 s), is back above
    // 40 at 1.2 s (stays on), dips again at (3 pi + asin(1/3))/5 and turns off at once.
    let c = |t: f64| 41.0 + 3.0 * (5.0 * t).sin();
    let off = (3.0 * std::f64::consts::PI + (1.0f64 / 3.0).asin()) / 5.0;
    let thr = Thruster::new(cfg(40.0, 0.0, 1.2, 0.0), Side::Left).unwrap();
    let (iv, thr) = drive(thr, c, off + 0.2);
    assert_intervals(&iv, &[(0.0, off)]);
    assert_eq!(thr.firings(), 1);
}

#[test]
fn ideal_relay_switches_at_the_trigger() {
    let thr = Thruster::new(ThrusterConfig::paper(), Side::Left).unwrap();
    assert!(thr.config().is_ideal_relay());
    let (iv, _) = drive(thr, |t| 50.0 * t.sin(), 4.0);
    let on = 0.8f64.asin();
    assert_intervals(&iv, &[(on, std::f64::consts::PI - on)]);
}

#[test]
fn config_validation_and_propellant() {
    let bad = ThrusterConfig {
        lag: -0.1,
        ..ThrusterConfig::paper()
    };
    assert_eq!(
        bad.validate(),
        Err(ControllerError::InvalidParameter {
            name: "lag",
            value: -0.1,
            expected: "finite and >= 0 s"
        })
    );
    assert!(ThrusterConfig {
        force: 0.0,
        ..ThrusterConfig::paper()
    }
    .validate()
    .is_err());
    assert!(ThrusterConfig {
        isp: Some(-1.0),
        ..ThrusterConfig::paper()
    }
    .validate()
    .is_err());
    let c = ThrusterConfig {
        isp: Some(200.0),
        ..ThrusterConfig::paper()
    };
    assert!((c.propellant_mass(200.0 * 9.80665).unwrap() - 1.0).abs() < 1e-15);
    assert_eq!(ThrusterConfig::paper().propellant_mass(10.0), None);
    let parsed: ThrusterConfig = serde_json::from_str(r#"{"force":50,"trigger":40}"#).unwrap();
    assert_eq!(parsed, ThrusterConfig::paper());
    assert!(
        serde_json::from_str::<ThrusterConfig>(r#"{"force":50,"trigger":40,"lags":1}"#).is_err()
    );
}

#[test]
fn valve_is_small() {
    assert!(
        std::mem::size_of::<Thruster>() <= 400,
        "{}",
        std::mem::size_of::<Thruster>()
    );
}

proptest! {
    /// Without a minimum on-time the delivered state is the command delayed by the lag.
    #[test]
    fn delivered_is_the_delayed_command(
        gaps in prop::collection::vec(0.01..1.0f64, 1..12),
        lag in 0.0..1.5f64,
        samples in prop::collection::vec(0.0..15.0f64, 1..20),
    ) {
        let mut toggles = Vec::new();
        let mut t = 0.0;
        for g in &gaps {
            t += g;
            toggles.push(t);
        }
        let mut thr = Thruster::new(cfg(40.0, 5.0, 0.0, lag), Side::Left).unwrap();
        let mut now = 0.0;
        let mut samples = samples;
        samples.sort_by(f64::total_cmp);
        let advance = |thr: &mut Thruster, now: &mut f64, until: f64| {
            while let Some(te) = thr.next_time_event(*now).filter(|&te| te <= until) {
                thr.on_time(te, 0.0);
                *now = te;
            }
            *now = now.max(until);
        };
        let mut events: Vec<(f64, bool)> = toggles.iter().map(|&t| (t, true)).collect();
        events.extend(samples.iter().map(|&s| (s, false)));
        events.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (time, is_toggle) in events {
            advance(&mut thr, &mut now, time);
            if is_toggle {
                let c = if thr.is_commanded_on() { 0.0 } else { 100.0 };
                thr.reevaluate(time, c);
            } else {
                let delivered_toggles = toggles.iter().filter(|&&t| t + lag <= time).count();
                prop_assert_eq!(thr.is_firing(), delivered_toggles % 2 == 1, "t = {}", time);
            }
        }
    }
}

/// A copy made by `clone_from` into a valve in another state (here: a long lag queue that
/// has spilled to the heap) behaves like the source from then on: the same delivered
/// switchings, and equal state at every step.
#[test]
fn clone_from_copies_the_whole_valve_state() {
    let mut src = Thruster::new(cfg(40.0, 2.0, 0.05, 0.3), Side::Left).unwrap();
    let mut busy = Thruster::new(cfg(10.0, 0.0, 0.0, 1.0), Side::Right).unwrap();
    // Toggle `busy` every 10 ms for 0.5 s: 50 changes within its 1 s lag.
    for k in 0..50 {
        busy.reevaluate(0.01 * f64::from(k), if k % 2 == 0 { -20.0 } else { 0.0 });
    }
    assert!(busy.pending_changes() > 40);
    let c = |t: f64| 60.0 * (7.0 * t).sin();
    for k in 0..40 {
        src.reevaluate(0.013 * f64::from(k), c(0.013 * f64::from(k)));
    }
    assert!(src.pending_changes() > 0);
    busy.clone_from(&src);
    assert_eq!(busy, src);
    let copy = src.clone();
    assert_eq!(copy, src);
    for k in 40..400 {
        let t = 0.013 * f64::from(k);
        for v in [&mut src, &mut busy] {
            v.on_time(t, c(t));
            v.reevaluate(t, c(t));
        }
        assert_eq!(busy, src, "t = {t}");
        assert_eq!(busy.next_time_event(t), src.next_time_event(t));
    }
    assert!(src.firings() > 3);
}
