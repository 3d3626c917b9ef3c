//! A run's thruster switchings (test helper shared by the scenario crate's tests and the
//! workspace's `tests/matrix_exponential.rs`).
#![allow(dead_code)]

use oosim_scenario::run::{simulate, EventRowKind, MemorySink, RunOptions, Summary};
use oosim_scenario::Scenario;

/// Runs `s` (which must not fail) and returns its thruster switchings as `(t, thruster, on)`
/// (s, 0 or 1, turns on), in order, and the summary.
pub fn thruster_switchings(s: &Scenario) -> (Vec<(f64, usize, bool)>, Summary) {
    let mut sink = MemorySink::default();
    let r = simulate(s, RunOptions::default(), &mut sink).expect("assembles");
    assert!(r.failure.is_none(), "{}: {:?}", s.name, r.failure);
    let events = sink
        .events
        .iter()
        .filter_map(|e| {
            let on = match e.kind {
                EventRowKind::ThrusterOn => true,
                EventRowKind::ThrusterOff => false,
                _ => return None,
            };
            Some((e.t, usize::from(e.actuator == "thruster2"), on))
        })
        .collect();
    (events, r.summary)
}

/// `|a - b| / |b|` (zero where they are equal, also both zero).
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}
