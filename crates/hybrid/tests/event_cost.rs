//! Locating an event costs no right-hand-side evaluation: counted directly in the flow, and
//! compared between runs with and without guards.

use std::cell::Cell;

use oosim_hybrid::known::{EventLog, Oscillator, Thermostat};
use oosim_hybrid::{GuardSpec, HybridModel, Jump, JumpAction, Simulator, SolverConfig, Stats};

/// Wraps a model, counts its flow calls, and optionally hides its guards.
struct Counted<M> {
    inner: M,
    guards: bool,
    calls: Cell<u64>,
}

impl<M: HybridModel> HybridModel for Counted<M> {
    type Mode = M::Mode;
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn flow(&self, t: f64, x: &[f64], m: &M::Mode, dx: &mut [f64]) {
        self.calls.set(self.calls.get() + 1);
        self.inner.flow(t, x, m, dx)
    }
    fn guard_count(&self) -> usize {
        if self.guards {
            self.inner.guard_count()
        } else {
            0
        }
    }
    fn guard_spec(&self, i: usize, m: &M::Mode) -> Option<GuardSpec> {
        self.inner.guard_spec(i, m)
    }
    fn guard(&self, i: usize, t: f64, x: &[f64], m: &M::Mode) -> f64 {
        self.inner.guard(i, t, x, m)
    }
    fn guard_rate(&self, i: usize, t: f64, x: &[f64], m: &M::Mode, dx: &[f64]) -> f64 {
        self.inner.guard_rate(i, t, x, m, dx)
    }
    fn jump(&mut self, c: Jump, t: f64, x: &mut [f64], m: &mut M::Mode) -> JumpAction {
        self.inner.jump(c, t, x, m)
    }
}

fn oscillator(guards: bool) -> (Stats, u64, usize) {
    let mut model = Counted {
        inner: Oscillator,
        guards,
        calls: Cell::new(0),
    };
    let mut log = EventLog::default();
    let out = Simulator::new(SolverConfig::with_tolerances(1e-12, 1e-12))
        .run(
            &mut model,
            0.0,
            &mut [1.0, 0.0],
            &mut (),
            1000.0 * 2.0 * std::f64::consts::PI,
            &mut log,
        )
        .unwrap();
    (out.stats, model.calls.get(), log.events.len())
}

#[test]
fn observed_crossings_cost_no_rhs_evaluation() {
    let (with, calls_with, events) = oscillator(true);
    let (without, calls_without, none) = oscillator(false);
    assert_eq!((events, none), (2000, 0));
    assert_eq!(
        with.rhs_evals, calls_with,
        "Stats::rhs_evals counts every flow call"
    );
    assert_eq!(without.rhs_evals, calls_without);
    // The same steps and the same evaluations: the 2000 located crossings cost guard
    // evaluations and root-finder iterations only.
    assert_eq!(with.steps, without.steps);
    assert_eq!(with.rejected_steps, without.rejected_steps);
    assert_eq!(calls_with, calls_without);
    assert!(with.root_iterations >= 2000 && with.guard_evals > without.guard_evals);
}

#[test]
fn a_jump_costs_its_restart_only() {
    let mut model = Counted {
        inner: Thermostat::default(),
        guards: true,
        calls: Cell::new(0),
    };
    let th = Thermostat::default();
    let t_end = th.first_off(0.75) + 1000.0 * th.period() - 0.5 * th.off_time();
    let out = Simulator::new(SolverConfig::with_tolerances(1e-12, 1e-12))
        .run(&mut model, 0.0, &mut [0.75], &mut true, t_end, &mut ())
        .unwrap();
    let s = out.stats;
    assert_eq!(s.jumps, 2000);
    assert_eq!(s.rhs_evals, model.calls.get());
    // Every evaluation is one of the six stages of an attempted step (first-same-as-last
    // supplies the seventh), or one of the two of a (re)start: f(t, x) for the new vector
    // field and the initial-step heuristic's probe. None is spent locating the 2000 events.
    assert_eq!(
        s.rhs_evals,
        6 * (s.steps + s.rejected_steps) + 2 * (1 + s.jumps),
        "{s:?}"
    );
}
