//! Times repeated runs of one scenario with no outputs (the cost a sweep pays per run).
//!
//! `cargo run --release -p oosim-scenario --example time_runs -- scenarios/paper/fig09_10_robust.toml 20`
use std::time::Instant;

use oosim_scenario::run::{simulate, NullSink, RunOptions};
use oosim_scenario::Scenario;

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("usage: time_runs SCENARIO [RUNS]");
    let runs: u64 = args
        .next()
        .map_or(10, |s| s.parse().expect("RUNS is a count"));
    let mut scenario = Scenario::from_path(path.as_ref())
        .unwrap_or_else(|e| panic!("{e}"))
        .scenario;
    scenario.output.step = 0.0;
    let start = Instant::now();
    let mut last = None;
    for k in 0..runs {
        let r = simulate(
            &scenario,
            RunOptions {
                stream: k,
                reproducible: true,
            },
            &mut NullSink,
        )
        .expect("assembles");
        last = Some(r.summary);
    }
    let per_run = start.elapsed().as_secs_f64() / runs as f64;
    let s = last.expect("at least one run");
    println!(
        "{}: {:.3} ms per run ({} runs); last: {} steps, {} rhs, {} events, max|e0| {:.3e} m",
        s.name,
        per_run * 1e3,
        runs,
        s.steps,
        s.rhs_evals,
        s.events,
        s.max_abs_body_error
    );
}
