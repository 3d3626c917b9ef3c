//! The exact engine against DP5 on the known-answer models, side by side in one run
//! (criterion), with what each costs in counters.
//!
//! `cargo bench -p oosim-hybrid --bench exact_vs_dp5`
//!
//! To see what limits the exact engine, the oscillator runs three ways: with its observe
//! guard (propagation, certification and refinement), with the guard switched off
//! (propagation only), and DP5 at rtol 1e-12 and 1e-9.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use oosim_hybrid::known::{BouncingBall, Oscillator, SlidingBlock, Thermostat};
use oosim_hybrid::{
    AffineModel, GuardRows, GuardSpec, HybridModel, Jump, JumpAction, Simulator, SolverConfig,
    Stats,
};

/// A model with its guards switched off (the same flow and matrices, no events).
#[derive(Clone)]
struct NoGuards<M>(M);

impl<M: HybridModel> HybridModel for NoGuards<M> {
    type Mode = M::Mode;
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn flow(&self, t: f64, x: &[f64], m: &M::Mode, dx: &mut [f64]) {
        self.0.flow(t, x, m, dx)
    }
    fn guard_spec(&self, _i: usize, _m: &M::Mode) -> Option<GuardSpec> {
        None
    }
    fn jump(&mut self, c: Jump, t: f64, x: &mut [f64], m: &mut M::Mode) -> JumpAction {
        self.0.jump(c, t, x, m)
    }
}

impl<M: AffineModel> AffineModel for NoGuards<M> {
    fn augmented_dim(&self) -> usize {
        self.0.augmented_dim()
    }
    fn lift(&self, t: f64, x: &[f64], m: &M::Mode, z: &mut [f64]) {
        self.0.lift(t, x, m, z)
    }
    fn flow_matrix(&self, t: f64, m: &M::Mode, out: &mut [f64]) {
        self.0.flow_matrix(t, m, out)
    }
    fn guard_rows(&self, i: usize, t: f64, m: &M::Mode, out: &mut GuardRows) {
        self.0.guard_rows(i, t, m, out)
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Engine {
    Exact,
    Dp5(f64),
}

fn run<M: AffineModel + Clone>(
    model: &M,
    x0: &[f64],
    mode: M::Mode,
    t_end: f64,
    engine: Engine,
) -> (Stats, f64) {
    let mut cfg = match engine {
        Engine::Exact => SolverConfig::default(),
        Engine::Dp5(rtol) => SolverConfig::with_tolerances(rtol, rtol),
    };
    cfg.zeno_window = 1e-9;
    let mut m = model.clone();
    let (mut x, mut mode) = (x0.to_vec(), mode);
    let mut sim = Simulator::new(cfg);
    let out = match engine {
        Engine::Exact => sim.run_affine(&mut m, 0.0, &mut x, &mut mode, t_end, &mut ()),
        Engine::Dp5(_) => sim.run(&mut m, 0.0, &mut x, &mut mode, t_end, &mut ()),
    };
    (out.map(|o| o.stats).unwrap_or_else(|_| sim.stats()), x[0])
}

const ENGINES: [(&str, Engine); 3] = [
    ("exact", Engine::Exact),
    ("dp5_rtol1e-9", Engine::Dp5(1e-9)),
    ("dp5_rtol1e-12", Engine::Dp5(1e-12)),
];

fn side_by_side<M: AffineModel + Clone>(
    c: &mut Criterion,
    name: &str,
    model: &M,
    x0: &[f64],
    mode: M::Mode,
    t_end: f64,
) {
    for (label, e) in ENGINES {
        let (s, _) = run(model, x0, mode.clone(), t_end, e);
        println!(
            "{name} {label}: {} steps, {} rhs evaluations, {} events, {} segments, {} expm \
             ({} cache hits), {} isolation intervals, {} root iterations, {} unresolved",
            s.steps,
            s.rhs_evals,
            s.events,
            s.segments,
            s.expm_computations,
            s.expm_cache_hits,
            s.isolation_intervals,
            s.root_iterations,
            s.unresolved_touches
        );
    }
    let mut g = c.benchmark_group(name);
    for (label, e) in ENGINES {
        g.bench_function(label, |b| {
            b.iter(|| black_box(run(model, x0, mode.clone(), t_end, e)))
        });
    }
    g.finish();
}

fn known(c: &mut Criterion) {
    let th = Thermostat::default();
    let t_th = th.first_off(0.75) + 1000.0 * th.period() - 0.5 * th.off_time();
    side_by_side(c, "thermostat_1000_periods", &th, &[0.75], true, t_th);
    let t_osc = 1000.0 * 2.0 * std::f64::consts::PI;
    side_by_side(
        c,
        "oscillator_2000_crossings",
        &Oscillator,
        &[1.0, 0.0],
        (),
        t_osc,
    );
    side_by_side(
        c,
        "oscillator_guard_off",
        &NoGuards(Oscillator),
        &[1.0, 0.0],
        (),
        t_osc,
    );
    let ball = BouncingBall::default();
    side_by_side(c, "bouncing_ball_12s", &ball, &[10.0, 0.0], (), 12.0);
    side_by_side(
        c,
        "sliding_block_5s",
        &SlidingBlock::default(),
        &[1.0],
        true,
        5.0,
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    targets = known
}
criterion_main!(benches);
