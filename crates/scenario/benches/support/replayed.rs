//! The switching times a bench measures its engines against: the double-double replay of the
//! tests (`tests/support/replay.rs`, included here, not copied). It propagates the loop's
//! affine segments to about 32 significant digits and brackets each switching to below
//! 1e-21 s, so the times below, rounded to `f64`, are within half an ulp of `t` (7e-15 s at
//! t = 100 s) of the true ones: fine enough to tell the exact engine's event errors at 1e-11 s
//! and below. (The matrix-exponential reference of `exact.rs`, in `f64`, is up to 8.5e-10 s
//! off on the paper sine and 2.5e-10 s on the paper trapezoid, measured against this replay.)
#![allow(dead_code)]

#[path = "../../tests/support/dd.rs"]
#[allow(unused_imports)]
mod dd;
#[path = "../../tests/support/replay.rs"]
mod replay;

use oosim_scenario::Scenario;

/// The replay's thruster switchings.
#[derive(Debug, Clone, Default)]
pub struct Replayed {
    /// `(t (s), thruster index 0/1, on)`, in time order, the thrusters firing from the start
    /// included as turn-ons at `t = 0` (as a run's event rows have them).
    pub events: Vec<(f64, usize, bool)>,
}

/// Replays `s` over `[0, duration]` (a loop `replay.rs` covers: no saturation kinks).
pub fn solve(s: &Scenario) -> Replayed {
    Replayed {
        events: replay::replay(s)
            .switchings
            .iter()
            .map(|w| (w.t.to_f64(), w.thruster, w.on))
            .collect(),
    }
}
