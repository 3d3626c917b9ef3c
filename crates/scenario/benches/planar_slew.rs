//! The planar 90-degree slew by three robots (`scenarios/planar/slew90_three_robots.toml`):
//! oosim's DP5 engine against `ode_solvers`' Dopri5 on the same right-hand side, guards and
//! resets (`support/generic_peer.rs`). RHS evaluations and the final attitude of each are
//! printed before the timings.
//!
//! `cargo bench -p oosim-scenario --bench planar_slew`

#[path = "support/generic_peer.rs"]
mod generic_peer;

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use oosim_hybrid::Simulator;
use oosim_scenario::planar::{PlanarLoop, PlanarScenario};

fn slew() -> PlanarScenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/planar/slew90_three_robots.toml");
    PlanarScenario::from_path(&path).expect("loads").0
}

/// One oosim run: (RHS evaluations, final body attitude).
fn oosim_run(s: &PlanarScenario) -> (u64, f64) {
    let (mut model, mut mode) = PlanarLoop::new(s.to_setup()).expect("assembles");
    let mut z = model.initial_state(0.0);
    let mut sim = Simulator::new(s.solver_config());
    sim.run(&mut model, 0.0, &mut z, &mut mode, s.duration, &mut ())
        .expect("runs");
    (sim.stats().rhs_evals, z[2])
}

/// One peer run: (RHS evaluations, final body attitude).
fn peer_run(s: &PlanarScenario) -> (u64, f64) {
    let (mut model, mut mode) = PlanarLoop::new(s.to_setup()).expect("assembles");
    let mut z = model.initial_state(0.0);
    let r = generic_peer::run(
        &mut model,
        &mut z,
        &mut mode,
        s.duration,
        s.solver.rtol,
        s.solver.atol,
    );
    (r.rhs_evals, z[2])
}

fn bench(c: &mut Criterion) {
    let s = slew();
    let (ours, theta) = oosim_run(&s);
    let (theirs, theta_peer) = peer_run(&s);
    eprintln!(
        "slew90: oosim {ours} RHS, final theta - pi/2 = {:.2e} rad; ode_solvers {theirs} RHS, final theta - pi/2 = {:.2e} rad",
        theta - std::f64::consts::FRAC_PI_2,
        theta_peer - std::f64::consts::FRAC_PI_2
    );
    let mut g = c.benchmark_group("planar_slew");
    g.sample_size(10);
    g.bench_function("oosim_dp5", |b| b.iter(|| oosim_run(black_box(&s))));
    g.bench_function("ode_solvers_dopri5", |b| b.iter(|| peer_run(black_box(&s))));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
