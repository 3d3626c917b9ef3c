//! The closed loop's flow matrix propagated with nalgebra's `Matrix::exp` against the
//! independent matrix-exponential reference of `benches/support/exact.rs` (built from the
//! paper's equations, not from the assembly): following the reference's switching times, the
//! propagated state ends where the reference's does, and every thruster guard, evaluated on
//! its rows, is zero at the reference's switchings (but those at the reference's corners, where
//! the command jumps).

mod common;
#[path = "../benches/support/exact.rs"]
mod exact;

use nalgebra::{DMatrix, DVector};
use oosim_hybrid::{AffineModel, GuardRows, HybridModel, Jump};
use oosim_scenario::assemble::{ClosedLoop, GuardId};
use oosim_scenario::Scenario;

/// Bound on the final plant state (m, m/s): the two exact solutions differ by the
/// reference's bisection (1e-14 relative in time) and the exponentials' rounding. Measured:
/// 1.4e-11 (trapezoid), 1.7e-11 (sine), 3.0e-13 (minimal).
const STATE_TOL: f64 = 1e-10;
/// Bound on a thruster guard at the reference's switchings (N; its rate is 2 to 30 N/s).
/// Measured: 3.9e-10, 9.6e-10 and 1.7e-11 N.
const GUARD_TOL: f64 = 5e-9;

fn propagate(
    model: &ClosedLoop,
    t: f64,
    x: &mut [f64],
    mode: &oosim_scenario::assemble::LoopMode,
    dt: f64,
) {
    let n = model.augmented_dim();
    let mut z = vec![0.0; n];
    model.lift(t, x, mode, &mut z);
    let mut m = vec![0.0; n * n];
    model.flow_matrix(t, mode, &mut m);
    let m = DMatrix::from_row_slice(n, n, &m) * dt;
    let z = m.exp() * DVector::from_vec(z);
    let q = model.quadrature_start();
    x[..q].copy_from_slice(&z.as_slice()[..q]);
}

fn thruster_guard(model: &ClosedLoop, k: usize) -> usize {
    (0..model.guard_count())
        .find(|&i| model.guard_id(i) == GuardId::Thruster(k))
        .expect("continuous control has thruster guards")
}

fn replay(path: &str) -> (f64, f64) {
    let s = Scenario::from_path(&common::workspace_root().join(path))
        .unwrap_or_else(|e| panic!("{path}: {e}"))
        .scenario;
    let reference = exact::solve(&s);
    let (mut model, mut x, mut mode) = ClosedLoop::from_scenario(&s, 0).expect("assembles");
    let mut t = 0.0;
    model.jump(Jump::Initial, t, &mut x, &mut mode);
    let mut worst_guard: f64 = 0.0;
    let mut events = reference.events.iter().filter(|e| e.0 > 0.0).peekable();
    while t < s.duration {
        let te = model.next_time_event(t, &mode).unwrap_or(f64::INFINITY);
        let tev = events.peek().map_or(f64::INFINITY, |e| e.0);
        let t_next = te.min(tev).min(s.duration);
        propagate(&model, t, &mut x, &mode, t_next - t);
        t = t_next;
        if t == te {
            model.jump(Jump::Time, t, &mut x, &mut mode);
        }
        while let Some(&&(tk, k, on)) = events.peek() {
            if tk != t {
                break;
            }
            events.next();
            let i = thruster_guard(&model, k);
            let n = model.augmented_dim();
            let (mut z, mut rows) = (vec![0.0; n], GuardRows::new(n));
            model.lift(t, &x, &mode, &mut z);
            model.guard_rows(i, t, &mode, &mut rows);
            // A switching at a reference corner is the valves' decision on the jumped command.
            if t != te {
                worst_guard = worst_guard.max(rows.value(&z).abs());
            }
            if mode.thrusters[k].is_firing() != on {
                model.jump(Jump::Guard(i), t, &mut x, &mut mode);
            }
            assert_eq!(
                mode.thrusters[k].is_firing(),
                on,
                "{path}: t={t} thruster {k}"
            );
        }
    }
    let end = model.plant_state(t, &x, &mode);
    let worst_state = end
        .iter()
        .zip(&reference.final_state)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "{path}: {} switchings, final state within {worst_state:.1e}, guards at the switchings within {worst_guard:.1e} N",
        reference.events.len()
    );
    (worst_state, worst_guard)
}

#[test]
fn flow_matrix_exponential_agrees_with_the_independent_reference() {
    for path in [
        "scenarios/paper/fig05_06_trapezoid.toml",
        "scenarios/paper/fig07_08_sine.toml",
        "scenarios/examples/minimal.toml",
    ] {
        let (state, guard) = replay(path);
        assert!(state < STATE_TOL, "{path}: final state {state:e}");
        assert!(guard < GUARD_TOL, "{path}: guard {guard:e}");
    }
}
