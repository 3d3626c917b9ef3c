//! The work-precision table of docs/integrator.md: the paper scenarios with located switchings
//! under DP5 at `rtol` 1e-6 to 1e-12 (`atol = 1e-3 rtol`) and under the exact engine; for each,
//! the time per run (median of repeated runs through `simulate`, no outputs) and the worst
//! thruster switching-time error against the double-double replay of the same segments
//! (`tests/support/replay.rs`, about 32 significant digits). A row whose switching sequence
//! differs from the replay's says so instead of an error.
//!
//! `cargo bench -p oosim-scenario --bench work_precision` (prints a Markdown table).

#[path = "../tests/support/dd.rs"]
#[allow(unused_imports)]
mod dd;
#[path = "../tests/support/replay.rs"]
mod replay;
#[path = "../tests/support/switchings.rs"]
mod switchings;

use std::path::Path;
use std::time::Instant;

use oosim_scenario::config::Method;
use oosim_scenario::run::{simulate, NullSink, RunOptions};
use oosim_scenario::Scenario;

const FILES: [&str; 3] = [
    "fig05_06_trapezoid.toml",
    "fig07_08_sine.toml",
    "fig11ac_pd_trapezoid.toml",
];

/// Shortest total time measured per row (s), and fewest runs.
const MEASURE: f64 = 0.5;
const MIN_RUNS: usize = 5;

fn load(file: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/paper")
        .join(file);
    let mut s = Scenario::from_path(&path).expect("loads").scenario;
    s.output.step = 0.0;
    s
}

/// Thruster switchings `(t, thruster, on)`.
fn switchings(s: &Scenario) -> Vec<switchings::Switching> {
    switchings::thruster_switchings(s).0
}

/// Median seconds per run.
fn time_per_run(s: &Scenario) -> f64 {
    let mut times = Vec::new();
    let start = Instant::now();
    while times.len() < MIN_RUNS || start.elapsed().as_secs_f64() < MEASURE {
        let t0 = Instant::now();
        std::hint::black_box(simulate(s, RunOptions::default(), &mut NullSink).expect("runs"));
        times.push(t0.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

fn main() {
    // `cargo bench` passes `--bench`; nothing else is accepted.
    println!("| file | engine | rtol | time per run | worst switching error |");
    println!("|---|---|---:|---:|---:|");
    for file in FILES {
        let base = load(file);
        let reference = replay::replay(&base);
        let mut rows: Vec<(Method, f64)> = vec![(Method::Exact, f64::NAN)];
        rows.extend([1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12].map(|r| (Method::Dp5, r)));
        for (method, rtol) in rows {
            let mut s = base.clone();
            s.solver.method = method;
            if method == Method::Dp5 {
                s.solver.rtol = rtol;
                s.solver.atol = 1e-3 * rtol;
            }
            let got = switchings(&s);
            let same = got.len() == reference.switchings.len()
                && got
                    .iter()
                    .zip(&reference.switchings)
                    .all(|(g, w)| (g.1, g.2) == (w.thruster, w.on));
            let error = if same {
                let worst = got
                    .iter()
                    .zip(&reference.switchings)
                    .map(|(g, w)| (dd::Dd::from(g.0) - w.t).to_f64().abs())
                    .fold(0.0, f64::max);
                format!("{worst:.1e} s")
            } else {
                format!(
                    "sequence differs ({} vs {} switchings)",
                    got.len(),
                    reference.switchings.len()
                )
            };
            let (engine, rtol) = match method {
                Method::Exact => ("exact", "-".to_owned()),
                _ => ("dp5", format!("{rtol:.0e}")),
            };
            println!(
                "| {} | {engine} | {rtol} | {:.3} ms | {error} |",
                file.trim_end_matches(".toml"),
                1e3 * time_per_run(&s)
            );
        }
    }
}
