//! The paper trapezoid (Figs. 5-6, 100 s, rtol 1e-9) through `simulate` with no outputs, and a
//! fixed-step RK4 at 1 ms over the same closed-loop flow with grid sign-change switching (what
//! a fixed-step simulation does), compared in cost and in thruster switching times with the
//! exact matrix-exponential reference (`support/exact.rs`).
//!
//! `cargo bench -p oosim-scenario --bench paper_trapezoid`

#[path = "support/exact.rs"]
mod exact;
#[path = "../tests/support/switchings.rs"]
mod switchings;

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use oosim_hybrid::{Direction, GuardKind, HybridModel, Jump};
use oosim_scenario::assemble::{ClosedLoop, GuardId};
use oosim_scenario::run::{simulate, NullSink, RunOptions};
use oosim_scenario::Scenario;
use switchings::max_gap_or_nan;

fn paper_trapezoid() -> Scenario {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper/fig05_06_trapezoid.toml");
    let mut s = Scenario::from_path(&path).expect("loads").scenario;
    s.output.step = 0.0;
    s.solver.rtol = 1e-9;
    s
}

/// Fixed-step RK4 with step `h`: the thruster guards are sampled on the grid and a crossing in
/// the guard's direction switches the valve at the grid point; reference corners are landed
/// on. Returns the switchings `(t, thruster, on)` and the RHS evaluations.
fn rk4(s: &Scenario, h: f64) -> (Vec<(f64, usize, bool)>, u64) {
    let (mut model, mut x, mut mode) = ClosedLoop::from_scenario(s, 0).expect("assembles");
    let n = model.dim();
    let mut t = 0.0;
    model.jump(Jump::Initial, t, &mut x, &mut mode);
    let thrusters: Vec<usize> = (0..model.guard_count())
        .filter(|&i| matches!(model.guard_id(i), GuardId::Thruster(_)))
        .collect();
    let mut events = Vec::new();
    for (k, &on) in mode.thrust().iter().enumerate() {
        if on != 0.0 {
            events.push((0.0, k, true));
        }
    }
    let (mut k1, mut k2, mut k3, mut k4, mut y) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    let mut g_prev = vec![0.0; thrusters.len()];
    model.guards(&thrusters, t, &x, &mode, &mut g_prev);
    let mut g = g_prev.clone();
    let mut rhs = 0u64;
    while t < s.duration {
        let te = model.next_time_event(t, &mode).unwrap_or(f64::INFINITY);
        let dt = h.min(te - t).min(s.duration - t);
        model.flow(t, &x, &mode, &mut k1);
        for i in 0..n {
            y[i] = x[i] + 0.5 * dt * k1[i];
        }
        model.flow(t + 0.5 * dt, &y, &mode, &mut k2);
        for i in 0..n {
            y[i] = x[i] + 0.5 * dt * k2[i];
        }
        model.flow(t + 0.5 * dt, &y, &mode, &mut k3);
        for i in 0..n {
            y[i] = x[i] + dt * k3[i];
        }
        model.flow(t + dt, &y, &mode, &mut k4);
        for i in 0..n {
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        rhs += 4;
        t = if t + dt >= te { te } else { t + dt };
        let before = mode.thrust();
        if t == te {
            model.jump(Jump::Time, t, &mut x, &mut mode);
        }
        model.guards(&thrusters, t, &x, &mode, &mut g);
        for (j, &i) in thrusters.iter().enumerate() {
            let spec = model.guard_spec(i, &mode).expect("thruster guard");
            debug_assert_eq!(spec.kind, GuardKind::Jump);
            let crossed = match spec.direction {
                Direction::Rising => g_prev[j] < 0.0 && g[j] >= 0.0,
                Direction::Falling => g_prev[j] > 0.0 && g[j] <= 0.0,
                Direction::Either => (g_prev[j] < 0.0) != (g[j] < 0.0),
            };
            if crossed {
                model.jump(Jump::Guard(i), t, &mut x, &mut mode);
            }
        }
        let after = mode.thrust();
        for k in 0..2 {
            if (before[k] != 0.0) != (after[k] != 0.0) {
                events.push((t, k, after[k] != 0.0));
            }
        }
        model.guards(&thrusters, t, &x, &mode, &mut g_prev);
    }
    (events, rhs)
}

fn bench(c: &mut Criterion) {
    let s = paper_trapezoid();
    let reference = exact::solve(&s);
    let r = simulate(&s, RunOptions::default(), &mut NullSink).expect("runs");
    let m = &r.summary;
    let mut sink = oosim_scenario::run::MemorySink::default();
    simulate(&s, RunOptions::default(), &mut sink).expect("runs");
    let adaptive: Vec<(f64, usize, bool)> = sink
        .events
        .iter()
        .filter_map(|e| match e.kind {
            oosim_scenario::run::EventRowKind::ThrusterOn => {
                Some((e.t, usize::from(e.actuator == "thruster2"), true))
            }
            oosim_scenario::run::EventRowKind::ThrusterOff => {
                Some((e.t, usize::from(e.actuator == "thruster2"), false))
            }
            _ => None,
        })
        .collect();
    eprintln!(
        "paper trapezoid, rtol 1e-9: {} steps ({} rejected), {} RHS evaluations, {} events, solver {:.3} ms; max |dt| vs exact {:.2e} s",
        m.steps, m.rejected_steps, m.rhs_evals, m.events, m.solver_seconds * 1e3, max_gap_or_nan(&adaptive, &reference.events)
    );
    for h in [1e-2, 1e-3, 1e-4] {
        let (ev, rhs) = rk4(&s, h);
        eprintln!(
            "fixed-step RK4, h = {h:e} s: {rhs} RHS evaluations ({:.0}x the adaptive run), {} switchings (exact {}), max |dt| vs exact {:.2e} s",
            rhs as f64 / m.rhs_evals as f64,
            ev.len(),
            reference.events.len(),
            max_gap_or_nan(&ev, &reference.events)
        );
    }
    let mut g = c.benchmark_group("paper_trapezoid");
    g.sample_size(30);
    g.bench_function("simulate_rtol_1e-9", |b| {
        b.iter(|| simulate(black_box(&s), RunOptions::default(), &mut NullSink).expect("runs"))
    });
    g.bench_function("rk4_fixed_1ms", |b| b.iter(|| rk4(black_box(&s), 1e-3)));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
