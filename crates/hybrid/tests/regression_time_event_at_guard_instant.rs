//! Regression: a time event scheduled on the very instant at which a guard event was located
//! was lost (the refresh after the guard's jump asked for events strictly after `t`), and a
//! model whose schedule waits for that event never got another one. Seen as a sampled
//! controller whose samples stopped when a kink of a quadrature fell on a sample instant.

use oosim_hybrid::{
    Direction, GuardKind, GuardSpec, HybridModel, Jump, JumpAction, Simulator, SolverConfig,
};

/// `x' = 1`; the guard `t - 1` rises through zero at t = 1, exactly where the first of the
/// unit-spaced time events (a "sample" counter) falls: the step lands on t = 1, the guard is
/// zero there, so the crossing is located at the landing instant itself.
struct Sampler {
    samples: Vec<f64>,
    crossings: Vec<f64>,
}

impl HybridModel for Sampler {
    type Mode = u64;
    fn dim(&self) -> usize {
        1
    }
    fn flow(&self, _t: f64, _x: &[f64], _m: &u64, dx: &mut [f64]) {
        dx[0] = 1.0;
    }
    fn guard_count(&self) -> usize {
        1
    }
    fn guard_spec(&self, _i: usize, _m: &u64) -> Option<GuardSpec> {
        Some(GuardSpec::new("zero", Direction::Rising, GuardKind::Kink))
    }
    fn guard(&self, _i: usize, t: f64, _x: &[f64], _m: &u64) -> f64 {
        t - 1.0
    }
    fn jump(&mut self, cause: Jump, t: f64, _x: &mut [f64], next: &mut u64) -> JumpAction {
        match cause {
            Jump::Initial => *next = 1,
            Jump::Guard(_) => self.crossings.push(t),
            Jump::Time => {
                self.samples.push(t);
                *next += 1;
            }
        }
        JumpAction::Continue
    }
    fn next_time_event(&self, _t: f64, next: &u64) -> Option<f64> {
        // The next sample not yet taken: pending, possibly at the current instant.
        Some(*next as f64)
    }
}

#[test]
fn a_time_event_on_the_instant_of_a_guard_event_still_runs() {
    let mut model = Sampler {
        samples: Vec::new(),
        crossings: Vec::new(),
    };
    let mut x = [-1.0];
    let mut next = 0u64;
    let out = Simulator::new(SolverConfig::default())
        .run(&mut model, 0.0, &mut x, &mut next, 5.5, &mut ())
        .unwrap();
    assert_eq!(out.t, 5.5);
    assert_eq!(model.crossings.len(), 1, "{:?}", model.crossings);
    assert!(
        (model.crossings[0] - 1.0).abs() < 1e-12,
        "{:?}",
        model.crossings
    );
    assert_eq!(
        model.samples,
        vec![1.0, 2.0, 3.0, 4.0, 5.0],
        "every sample runs, the one at the crossing too"
    );
}
