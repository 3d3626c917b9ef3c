//! What the integration tests share: observers, either engine behind one call, the
//! known-answer set-ups of the thermostat and the bouncing ball, ulps of a time, the random
//! matrices of the property tests.
#![allow(dead_code)]

pub mod bouncing_ball;
pub mod thermostat;

use oosim_hybrid::{
    AffineModel, EventKind, EventRecord, HybridModel, Observer, Outcome, SimError, Simulator,
    StepView,
};

/// Which engine integrates a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Engine {
    /// The adaptive DP5 engine ([`Simulator::run`]).
    Dp5,
    /// The exact engine for affine models ([`Simulator::run_affine`]).
    Exact,
}

impl Engine {
    /// Runs `model` from `(0, x, mode)` to `t_end` (s) with this engine.
    pub fn run<M: AffineModel, O: Observer<M>>(
        self,
        sim: &mut Simulator,
        model: &mut M,
        x: &mut [f64],
        mode: &mut M::Mode,
        t_end: f64,
        observer: &mut O,
    ) -> Result<Outcome, SimError> {
        match self {
            Engine::Dp5 => sim.run(model, 0.0, x, mode, t_end, observer),
            Engine::Exact => sim.run_affine(model, 0.0, x, mode, t_end, observer),
        }
    }
}

/// `k` ulps of `max(|t|, 1)` (s): the resolution of an event time at `t`.
pub fn ulps(t: f64, k: f64) -> f64 {
    k * f64::EPSILON * t.abs().max(1.0)
}

/// Records every step's ends and interpolant samples, and every event with both sides.
#[derive(Debug, Default)]
pub struct Recorder {
    /// `(t0, x(t0), t1, x(t1))` of every accepted step, from its interpolant.
    pub steps: Vec<(f64, Vec<f64>, f64, Vec<f64>)>,
    /// `(t, x)` at `samples` interior points of every step, plus both ends.
    pub points: Vec<(f64, Vec<f64>)>,
    /// Events except the initial one: `(t, kind, x_before, x_after)`.
    pub events: Vec<(f64, EventKind, Vec<f64>, Vec<f64>)>,
    /// Interior sample points per step.
    pub samples: usize,
}

impl Recorder {
    pub fn with_samples(samples: usize) -> Self {
        Self {
            samples,
            ..Self::default()
        }
    }

    /// Times of guard events (of kind jump, kink or observe) named `name`.
    pub fn guard_times(&self, name: &str) -> Vec<f64> {
        self.events
            .iter()
            .filter(|e| matches!(e.1, EventKind::Guard { name: n, .. } if n == name))
            .map(|e| e.0)
            .collect()
    }

    /// The time (s) and fraction (1) of the first sliding start; panics if there is none.
    pub fn sliding_start(&self) -> (f64, f64) {
        self.events
            .iter()
            .find_map(|e| match e.1 {
                EventKind::SlidingStart { fraction, .. } => Some((e.0, fraction)),
                _ => None,
            })
            .expect("a sliding start")
    }
}

impl<M: HybridModel + ?Sized> Observer<M> for Recorder {
    fn on_step(&mut self, step: &StepView<'_, M>) {
        let n = step.dense().dim();
        let (t0, t1) = (step.t0(), step.t1());
        let mut a = vec![0.0; n];
        let mut b = vec![0.0; n];
        step.state_at(t0, &mut a);
        step.state_at(t1, &mut b);
        for k in 0..=self.samples + 1 {
            let t = t0 + (t1 - t0) * k as f64 / (self.samples + 1) as f64;
            let mut x = vec![0.0; n];
            step.state_at(t, &mut x);
            self.points.push((t, x));
        }
        self.steps.push((t0, a, t1, b));
    }
    fn on_event(&mut self, e: &EventRecord<'_, M>) {
        if e.kind != EventKind::Initial {
            self.events
                .push((e.t, e.kind, e.x_before.to_vec(), e.x_after.to_vec()));
        }
    }
}

/// A random 3 x 3 matrix with entries in [-1.5, 1.5) plus a diagonal shift drawn from
/// [-1.5, `max_shift`) (stable for negative shifts, often unstable for positive ones): the
/// property tests' random affine flows (1/s).
pub fn shifted_matrix(max_shift: f64) -> impl proptest::strategy::Strategy<Value = [[f64; 3]; 3]> {
    use proptest::prelude::*;
    (prop::array::uniform9(-1.5f64..1.5), -1.5f64..max_shift).prop_map(|(e, shift)| {
        let mut a = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                a[i][j] = e[3 * i + j] + if i == j { shift } else { 0.0 };
            }
        }
        a
    })
}
