//! oosim against a peer, side by side in one run: the paper trapezoid (Figs. 5-6) and the
//! paper sine (Figs. 7-8) through `simulate` (no outputs) with the DP5 engine at rtol 1e-9 and
//! with the exact engine (`[solver] method = "exact"`), and through `ode_solvers`' Dopri5 with
//! root finding on its continuous output at rtol 1e-9 (`support/peer.rs`); thruster switching
//! times of each against the double-double replay of the tests (`support/replayed.rs`, to
//! below 1e-14 s) are printed before the timings.
//!
//! `cargo bench -p oosim-scenario --bench peers`

#[path = "support/generic_peer.rs"]
mod generic_peer;
#[path = "support/peer.rs"]
mod peer;
#[path = "support/replayed.rs"]
mod replayed;
#[path = "../tests/support/switchings.rs"]
mod switchings;

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use oosim_scenario::config::Method;
use oosim_scenario::run::{simulate, NullSink, RunOptions};
use oosim_scenario::Scenario;
use switchings::{max_gap_or_nan, thruster_switchings};

fn paper(file: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/paper")
        .join(file);
    let mut s = Scenario::from_path(&path).expect("loads").scenario;
    s.output.step = 0.0;
    s.solver.rtol = 1e-9;
    s.solver.method = Method::Dp5;
    s
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("peers");
    g.sample_size(30);
    for (label, file) in [
        ("trapezoid", "fig05_06_trapezoid.toml"),
        ("sine", "fig07_08_sine.toml"),
    ] {
        let s = paper(file);
        let mut se = s.clone();
        se.solver.method = Method::Exact;
        let reference = replayed::solve(&s);
        let ours = thruster_switchings(&s).0;
        let exact_engine = thruster_switchings(&se).0;
        let theirs = peer::run(&s);
        let m = simulate(&s, RunOptions::default(), &mut NullSink)
            .expect("runs")
            .summary;
        eprintln!(
            "{label}: oosim {} RHS, {} switchings, max |dt| vs the replay {:.2e} s; ode_solvers {} RHS, {} switchings, max |dt| vs the replay {:.2e} s (replay: {} switchings)",
            m.rhs_evals,
            ours.len(),
            max_gap_or_nan(&ours, &reference.events),
            theirs.rhs_evals,
            theirs.events.len(),
            max_gap_or_nan(&theirs.events, &reference.events),
            reference.events.len()
        );
        eprintln!(
            "{label}: oosim exact engine {} switchings, max |dt| vs the replay {:.2e} s",
            exact_engine.len(),
            max_gap_or_nan(&exact_engine, &reference.events)
        );
        g.bench_function(format!("{label}/oosim_dp5"), |b| {
            b.iter(|| simulate(black_box(&s), RunOptions::default(), &mut NullSink).expect("runs"))
        });
        g.bench_function(format!("{label}/oosim_exact"), |b| {
            b.iter(|| simulate(black_box(&se), RunOptions::default(), &mut NullSink).expect("runs"))
        });
        g.bench_function(format!("{label}/ode_solvers_dopri5"), |b| {
            b.iter(|| peer::run(black_box(&s)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
