//! A peer for any hybrid model: `ode_solvers`' Dopri5 between events, the jump and kink
//! guards located by the Illinois method on its continuous output to 1e-13 s, time events as
//! segment ends (`peer.rs` records the one-dimensional loop's thruster switchings on it). Observe guards are ignored (they do not
//! change the trajectory), which favours the peer.
#![allow(dead_code)]

use std::cell::Cell;

use ode_solvers::continuous_output_model::ContinuousOutputModel;
use ode_solvers::{DVector, Dopri5, System};
use oosim_hybrid::{Direction, GuardKind, HybridModel, Jump};

type State = DVector<f64>;

struct Segment<'a, M: HybridModel> {
    model: &'a M,
    mode: &'a M::Mode,
    watched: &'a [(usize, Direction)],
    last: Vec<f64>,
    now: Vec<f64>,
    stop: &'a Cell<Option<(f64, f64)>>,
    last_t: f64,
}

impl<M: HybridModel> System<f64, State> for Segment<'_, M> {
    fn system(&self, t: f64, y: &State, dy: &mut State) {
        self.model
            .flow(t, y.as_slice(), self.mode, dy.as_mut_slice());
    }

    fn solout(&mut self, t: f64, y: &State, _dy: &State) -> bool {
        let idx: Vec<usize> = self.watched.iter().map(|w| w.0).collect();
        self.model
            .guards(&idx, t, y.as_slice(), self.mode, &mut self.now);
        let crossed = self
            .watched
            .iter()
            .zip(self.last.iter().zip(&self.now))
            .any(|(w, (&a, &b))| w.1.crossed(a, b));
        if crossed && t > self.last_t {
            self.stop.set(Some((self.last_t, t)));
            return true;
        }
        self.last.copy_from_slice(&self.now);
        self.last_t = t;
        false
    }
}

/// RHS evaluations, accepted steps and located guard events of a peer run.
#[derive(Debug, Clone, Default)]
pub struct GenericRun {
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Accepted steps.
    pub steps: u64,
    /// Located guard events.
    pub events: u64,
}

/// Runs `model` from `(0, x)` in `mode` to `t_end` with Dopri5 at `rtol`, `atol`.
pub fn run<M: HybridModel>(
    model: &mut M,
    x: &mut [f64],
    mode: &mut M::Mode,
    t_end: f64,
    rtol: f64,
    atol: f64,
) -> GenericRun {
    run_observed(model, x, mode, t_end, (rtol, atol), |_, _| {})
}

/// [`run`], calling `after(t, mode)` after the initial jump and after every segment's end
/// (its time event or guard jump), with the mode the run goes on in.
pub fn run_observed<M: HybridModel>(
    model: &mut M,
    x: &mut [f64],
    mode: &mut M::Mode,
    t_end: f64,
    (rtol, atol): (f64, f64),
    mut after: impl FnMut(f64, &M::Mode),
) -> GenericRun {
    let mut out = GenericRun::default();
    let mut t = 0.0;
    model.jump(Jump::Initial, t, x, mode);
    after(t, mode);
    let mut watched: Vec<(usize, Direction)> = Vec::new();
    while t < t_end {
        watched.clear();
        for i in 0..model.guard_count() {
            if let Some(spec) = model.guard_spec(i, mode) {
                if matches!(spec.kind, GuardKind::Jump | GuardKind::Kink) {
                    watched.push((i, spec.direction));
                }
            }
        }
        let t_stop = model
            .next_time_event(t, mode)
            .unwrap_or(f64::INFINITY)
            .min(t_end);
        if t_stop <= t {
            model.jump(Jump::Time, t, x, mode);
            continue;
        }
        let idx: Vec<usize> = watched.iter().map(|w| w.0).collect();
        let mut last = vec![0.0; watched.len()];
        model.guards(&idx, t, x, mode, &mut last);
        let stop = Cell::new(None);
        let seg = Segment {
            model: &*model,
            mode: &*mode,
            watched: &watched,
            now: last.clone(),
            last,
            stop: &stop,
            last_t: t,
        };
        let mut com = ContinuousOutputModel::default();
        let mut solver = Dopri5::new(
            seg,
            t,
            t_stop,
            t_stop - t,
            DVector::from_column_slice(x),
            rtol,
            atol,
        );
        let stats = solver
            .integrate_with_continuous_output_model(&mut com)
            .expect("ode_solvers integrates");
        drop(solver);
        out.rhs_evals += stats.num_eval as u64;
        out.steps += stats.accepted_steps as u64;
        match stop.get() {
            None => {
                let y = com.evaluate(t_stop).expect("in range");
                x.copy_from_slice(y.as_slice());
                t = t_stop;
                if t < t_end {
                    model.jump(Jump::Time, t, x, mode);
                }
            }
            Some((a, b)) => {
                let mut best: Option<(f64, usize)> = None;
                for &(i, dir) in &watched {
                    let g = |tt: f64| {
                        let y = com.evaluate(tt).expect("in range");
                        model.guard(i, tt, y.as_slice(), mode)
                    };
                    let (ga, gb) = (g(a), g(b));
                    if !dir.crossed(ga, gb) {
                        continue;
                    }
                    let root = illinois(&g, a, b, ga, gb);
                    if best.is_none_or(|(tb, _)| root < tb) {
                        best = Some((root, i));
                    }
                }
                let (root, i) = best.expect("a crossing was seen");
                let y = com.evaluate(root).expect("in range");
                x.copy_from_slice(y.as_slice());
                t = root;
                out.events += 1;
                model.jump(Jump::Guard(i), t, x, mode);
            }
        }
        after(t, mode);
    }
    out
}

/// The Illinois method on `[a, b]` to a bracket of 1e-13 s; the bracket's right end.
fn illinois(g: &impl Fn(f64) -> f64, mut a: f64, mut b: f64, mut ga: f64, mut gb: f64) -> f64 {
    let mut side = 0;
    for _ in 0..200 {
        if b - a <= 1e-13 || gb == 0.0 {
            break;
        }
        let c = (a * gb - b * ga) / (gb - ga);
        let c = if c <= a || c >= b { 0.5 * (a + b) } else { c };
        let gc = g(c);
        if (gc < 0.0) == (ga < 0.0) && gc != 0.0 {
            a = c;
            ga = gc;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        } else {
            b = c;
            gb = gc;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        }
    }
    b
}
