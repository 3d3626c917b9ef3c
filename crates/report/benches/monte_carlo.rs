//! The 1000-run robustness Monte Carlo (`scenarios/sweeps/robustness_mc.toml`) through the
//! sweep engine, rows written to runs.csv as in `oosim sweep`: runs per second on 1 and 2
//! threads (criterion, on the first `OOSIM_BENCH_RUNS` runs, default 100), then one timed
//! pass of the whole sweep per thread count (`OOSIM_BENCH_FULL=0` skips it).
//!
//! `cargo bench -p oosim-report --bench monte_carlo`

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, Throughput};
use oosim_report::sweep::{execute, ExecOptions, Mode, Sweep};

fn sweep_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/sweeps/robustness_mc.toml")
}

fn with_runs(sweep: &Sweep, runs: u64) -> Sweep {
    let mut s = sweep.clone();
    if let Mode::MonteCarlo { seed, .. } = s.mode {
        s.mode = Mode::MonteCarlo { runs, seed };
    }
    s
}

/// Runs the sweep into a fresh directory; returns the wall time.
fn run(sweep: &Sweep, jobs: usize, dir: &Path) -> Duration {
    let _ = std::fs::remove_dir_all(dir);
    let opts = ExecOptions {
        jobs: Some(jobs),
        ..ExecOptions::default()
    };
    let start = Instant::now();
    let out = execute(sweep, dir, &opts, &AtomicBool::new(false), &|_| {}).expect("sweep runs");
    let wall = start.elapsed();
    assert_eq!(out.ran, sweep.runs());
    assert_eq!(out.invalid, 0, "every drawn robustness scenario is valid");
    wall
}

fn main() {
    let sweep = Sweep::from_path(&sweep_file()).expect("robustness_mc.toml loads");
    let dir = std::env::temp_dir().join(format!("oosim-bench-mc-{}", std::process::id()));
    let sub: u64 = std::env::var("OOSIM_BENCH_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100);
    let small = with_runs(&sweep, sub);

    let mut c = Criterion::default()
        .configure_from_args()
        .sample_size(10)
        .measurement_time(Duration::from_secs(10))
        .warm_up_time(Duration::from_secs(1));
    {
        let mut g = c.benchmark_group("robustness_mc");
        g.throughput(Throughput::Elements(sub));
        for jobs in [1usize, 2] {
            g.bench_with_input(BenchmarkId::new("threads", jobs), &jobs, |b, &jobs| {
                b.iter_custom(|iters| (0..iters).map(|_| run(&small, jobs, &dir)).sum());
            });
        }
        g.finish();
    }
    c.final_summary();

    if std::env::var("OOSIM_BENCH_FULL").as_deref() != Ok("0") {
        let mut per_thread = Vec::new();
        for jobs in [1usize, 2] {
            let wall = run(&sweep, jobs, &dir).as_secs_f64();
            per_thread.push(wall);
            println!(
                "robustness_mc full: {} runs on {jobs} thread{}: {wall:.2} s, {:.1} runs/s",
                sweep.runs(),
                if jobs == 1 { "" } else { "s" },
                sweep.runs() as f64 / wall
            );
        }
        println!(
            "robustness_mc full: parallel speed-up 2 threads / 1 thread = {:.2}",
            per_thread[0] / per_thread[1]
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
