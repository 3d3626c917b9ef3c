//! A run's thruster switchings and their comparison (test helper shared by the scenario
//! crate's tests and benches and the workspace's `tests/matrix_exponential.rs`).
#![allow(dead_code)]

use oosim_scenario::run::{simulate, EventRowKind, MemorySink, RunOptions, Summary};
use oosim_scenario::Scenario;

/// A thruster switching: time (s), thruster (0 for thruster1, 1 for thruster2), turns on.
pub type Switching = (f64, usize, bool);

/// The thruster switchings among the event rows of `sink`, in order.
pub fn switchings_of(sink: &MemorySink) -> Vec<Switching> {
    sink.events
        .iter()
        .filter_map(|e| {
            let on = match e.kind {
                EventRowKind::ThrusterOn => true,
                EventRowKind::ThrusterOff => false,
                _ => return None,
            };
            Some((e.t, usize::from(e.actuator == "thruster2"), on))
        })
        .collect()
}

/// Runs `s` (which must not fail) and returns its thruster switchings as `(t, thruster, on)`
/// (s, 0 or 1, turns on), in order, and the summary.
pub fn thruster_switchings(s: &Scenario) -> (Vec<Switching>, Summary) {
    let mut sink = MemorySink::default();
    let r = simulate(s, RunOptions::default(), &mut sink).expect("assembles");
    assert!(r.failure.is_none(), "{}: {:?}", s.name, r.failure);
    (switchings_of(&sink), r.summary)
}

/// The switchings after `t = 0`: a thruster firing at the start is the initial mode, not a
/// crossing.
pub fn after_start(v: &[Switching]) -> Vec<Switching> {
    v.iter().copied().filter(|e| e.0 > 0.0).collect()
}

/// The largest difference of switching times (s), after checking that `a` and `b` switch the
/// same thrusters the same way in the same order.
pub fn max_gap(a: &[Switching], b: &[Switching]) -> f64 {
    assert_eq!(a.len(), b.len(), "{a:?}\n{b:?}");
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            assert_eq!((x.1, x.2), (y.1, y.2), "{a:?}\n{b:?}");
            (x.0 - y.0).abs()
        })
        .fold(0.0, f64::max)
}

/// The largest difference of switching times (s) where `a` and `b` switch the same thrusters
/// the same way in the same order, NaN where they do not (a bench prints it rather than
/// stopping: a peer or a fixed-step run may switch differently).
pub fn max_gap_or_nan(a: &[Switching], b: &[Switching]) -> f64 {
    if a.len() != b.len() || a.iter().zip(b).any(|(x, y)| (x.1, x.2) != (y.1, y.2)) {
        return f64::NAN;
    }
    a.iter()
        .zip(b)
        .map(|(x, y)| (x.0 - y.0).abs())
        .fold(0.0, f64::max)
}

/// `|a - b| / |b|` (zero where they are equal, also both zero).
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}
