//! Performance of the integrator (criterion): a smooth problem side by side with ode_solvers'
//! Dopri5, and the cost of located events.
//!
//! `cargo bench -p oosim-hybrid --bench integrator`

use std::cell::Cell;
use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use ode_solvers::{Dopri5, OutputType, SVector, System};
use oosim_hybrid::known::{Oscillator, Thermostat};
use oosim_hybrid::{GuardSpec, HybridModel, Jump, JumpAction, Simulator, SolverConfig, Stats};

/// Van der Pol, mu = 1, with a counter of right-hand-side evaluations.
#[derive(Default)]
struct VanDerPol {
    calls: Cell<u64>,
}

impl VanDerPol {
    #[inline]
    fn rhs(&self, y: &[f64], dy: &mut [f64]) {
        self.calls.set(self.calls.get() + 1);
        dy[0] = y[1];
        dy[1] = (1.0 - y[0] * y[0]) * y[1] - y[0];
    }
}

impl HybridModel for VanDerPol {
    type Mode = ();
    fn dim(&self) -> usize {
        2
    }
    fn flow(&self, _t: f64, x: &[f64], _m: &(), dx: &mut [f64]) {
        self.rhs(x, dx)
    }
    fn jump(&mut self, _c: Jump, _t: f64, _x: &mut [f64], _m: &mut ()) -> JumpAction {
        JumpAction::Continue
    }
}

impl System<f64, SVector<f64, 2>> for &VanDerPol {
    fn system(&self, _t: f64, y: &SVector<f64, 2>, dy: &mut SVector<f64, 2>) {
        self.rhs(y.as_slice(), dy.as_mut_slice())
    }
}

const VDP_END: f64 = 20.0;
const VDP_TOL: f64 = 1e-9;

fn vdp_oosim(model: &mut VanDerPol) -> [f64; 2] {
    let mut x = [2.0, 0.0];
    Simulator::new(SolverConfig::with_tolerances(VDP_TOL, VDP_TOL))
        .run(model, 0.0, &mut x, &mut (), VDP_END, &mut ())
        .unwrap();
    x
}

fn vdp_ode_solvers(model: &VanDerPol) -> [f64; 2] {
    let y0 = SVector::<f64, 2>::new(2.0, 0.0);
    let mut s = Dopri5::new(model, 0.0, VDP_END, VDP_END, y0, VDP_TOL, VDP_TOL);
    // One output per step (its cheapest correct mode: see tests/cross_check_ode_solvers.rs).
    s.set_output(OutputType::Sparse);
    s.integrate().unwrap();
    (*s.y_out().last().unwrap()).into()
}

fn smooth(c: &mut Criterion) {
    // The evaluation counts, once, before timing.
    let mut ours = VanDerPol::default();
    let xo = vdp_oosim(&mut ours);
    let theirs = VanDerPol::default();
    let xt = vdp_ode_solvers(&theirs);
    let (no, nt) = (ours.calls.get(), theirs.calls.get());
    println!(
        "van der pol mu=1, 0..{VDP_END} s, rtol=atol={VDP_TOL:e}: rhs evaluations oosim {no} \
         ({:.1}/s), ode_solvers {nt} ({:.1}/s), ratio {:.4}; final states differ by {:.1e}",
        no as f64 / VDP_END,
        nt as f64 / VDP_END,
        no as f64 / nt as f64,
        (xo[0] - xt[0]).abs().max((xo[1] - xt[1]).abs())
    );

    let mut g = c.benchmark_group("smooth_van_der_pol_rtol1e-9");
    g.bench_function("oosim_hybrid", |b| {
        b.iter(|| {
            let mut m = VanDerPol::default();
            black_box(vdp_oosim(&mut m))
        })
    });
    g.bench_function("ode_solvers_dopri5", |b| {
        b.iter(|| {
            let m = VanDerPol::default();
            black_box(vdp_ode_solvers(&m))
        })
    });
    g.finish();
}

/// A model with its guards switched off (the same flow, no events).
struct NoGuards<M>(M);

impl<M: HybridModel> HybridModel for NoGuards<M> {
    type Mode = M::Mode;
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn flow(&self, t: f64, x: &[f64], m: &M::Mode, dx: &mut [f64]) {
        self.0.flow(t, x, m, dx)
    }
    fn guard_spec(&self, i: usize, m: &M::Mode) -> Option<GuardSpec> {
        self.0.guard_spec(i, m)
    }
    fn jump(&mut self, c: Jump, t: f64, x: &mut [f64], m: &mut M::Mode) -> JumpAction {
        self.0.jump(c, t, x, m)
    }
}

fn thermostat_run() -> Stats {
    let th = Thermostat::default();
    let t_end = th.first_off(0.75) + 1000.0 * th.period() - 0.5 * th.off_time();
    Simulator::new(SolverConfig::with_tolerances(1e-12, 1e-12))
        .run(&mut { th }, 0.0, &mut [0.75], &mut true, t_end, &mut ())
        .unwrap()
        .stats
}

fn oscillator_run<M: HybridModel<Mode = ()>>(mut m: M) -> Stats {
    Simulator::new(SolverConfig::with_tolerances(1e-12, 1e-12))
        .run(
            &mut m,
            0.0,
            &mut [1.0, 0.0],
            &mut (),
            1000.0 * 2.0 * std::f64::consts::PI,
            &mut (),
        )
        .unwrap()
        .stats
}

fn events(c: &mut Criterion) {
    let s = thermostat_run();
    let stage_evals = 6 * (s.steps + s.rejected_steps);
    let restart_evals = 2 * (1 + s.jumps);
    println!(
        "thermostat 1000 periods, rtol=atol=1e-12: {} events, {} steps ({} rejected), {} rhs \
         evaluations = {stage_evals} stages + {restart_evals} restarts (2 per jump: f at the new \
         mode, the initial-step probe) + {} for locating; {} root iterations ({:.1} per event)",
        s.events,
        s.steps,
        s.rejected_steps,
        s.rhs_evals,
        s.rhs_evals as i64 - (stage_evals + restart_evals) as i64,
        s.root_iterations,
        s.root_iterations as f64 / s.events as f64
    );
    let (with, without) = (
        oscillator_run(Oscillator),
        oscillator_run(NoGuards(Oscillator)),
    );
    println!(
        "oscillator 1000 periods, rtol=atol=1e-12: observe guard on: {} events, {} steps, {} rhs \
         evaluations; guard off: {} steps, {} rhs evaluations (difference {})",
        with.events,
        with.steps,
        with.rhs_evals,
        without.steps,
        without.rhs_evals,
        with.rhs_evals as i64 - without.rhs_evals as i64
    );

    let mut g = c.benchmark_group("events");
    g.bench_function("thermostat_1000_periods_2000_jumps", |b| {
        b.iter(|| black_box(thermostat_run()))
    });
    g.bench_function("oscillator_2000_observed_crossings", |b| {
        b.iter(|| black_box(oscillator_run(Oscillator)))
    });
    g.bench_function("oscillator_guard_off", |b| {
        b.iter(|| black_box(oscillator_run(NoGuards(Oscillator))))
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    targets = smooth, events
}
criterion_main!(benches);
