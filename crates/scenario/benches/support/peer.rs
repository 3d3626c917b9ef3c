//! A peer to compare with: the closed loop integrated by `ode_solvers`' Dopri5 (the same
//! Dormand–Prince 5(4) pair, from another crate), with the thruster switchings found the way
//! a user of that crate would find them: its `solout` hook stops the integration at the first
//! accepted step whose end shows a sign change of a thruster guard in its direction, and the
//! crossing is located by the Illinois method on the crate's own continuous output (its
//! order-4 dense output) to 1e-13 s. Then the reset map runs and a new Dopri5 starts there.
//! Time events (reference corners, valve timers) are segment ends.
//!
//! Only what moves the state is an event here: thruster guards (and manipulator saturation
//! kinks, which change the flow). The kinks of the energy and work integrands and the observe
//! guards do not change the trajectory, so the peer ignores them, which favours it.
#![allow(dead_code)]

use std::cell::Cell;

use ode_solvers::continuous_output_model::ContinuousOutputModel;
use ode_solvers::{DVector, Dopri5, System};
use oosim_hybrid::{Direction, GuardKind, HybridModel, Jump};
use oosim_scenario::assemble::{ClosedLoop, LoopMode};
use oosim_scenario::Scenario;

type State = DVector<f64>;

/// One segment's system: the loop's flow in a fixed mode, and the stop on a guard crossing.
struct Segment<'a> {
    model: &'a ClosedLoop,
    mode: &'a LoopMode,
    /// The watched guards (index, direction) and their values at the last accepted step end.
    watched: &'a [(usize, Direction)],
    last: Vec<f64>,
    /// Scratch for the guard values.
    now: Vec<f64>,
    /// The step start and end (s) of the first step whose end shows a crossing.
    stop: &'a Cell<Option<(f64, f64)>>,
    last_t: f64,
}

impl System<f64, State> for Segment<'_> {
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

/// What the peer run gives: thruster switchings `(t, thruster, on)`, RHS evaluations and
/// accepted steps.
#[derive(Debug, Clone, Default)]
pub struct PeerRun {
    /// Thruster switchings `(t (s), thruster index, on)`.
    pub events: Vec<(f64, usize, bool)>,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Accepted steps.
    pub steps: u64,
}

/// Runs the scenario's closed loop with `ode_solvers::Dopri5` at the scenario's tolerances.
pub fn run(s: &Scenario) -> PeerRun {
    let (mut model, x0, mut mode) = ClosedLoop::from_scenario(s, 0).expect("assembles");
    let mut out = PeerRun::default();
    let mut t = 0.0;
    let mut x = x0;
    model.jump(Jump::Initial, t, &mut x, &mut mode);
    let mut thrust = mode.thrust();
    for (k, &u) in thrust.iter().enumerate() {
        if u != 0.0 {
            out.events.push((0.0, k, true));
        }
    }
    let t_end = s.duration;
    let mut watched: Vec<(usize, Direction)> = Vec::new();
    while t < t_end {
        watched.clear();
        for i in 0..model.guard_count() {
            if let Some(spec) = model.guard_spec(i, &mode) {
                if matches!(spec.kind, GuardKind::Jump | GuardKind::Kink) {
                    watched.push((i, spec.direction));
                }
            }
        }
        let t_stop = model
            .next_time_event(t, &mode)
            .unwrap_or(f64::INFINITY)
            .min(t_end);
        if t_stop <= t {
            model.jump(Jump::Time, t, &mut x, &mut mode);
            continue;
        }
        let idx: Vec<usize> = watched.iter().map(|w| w.0).collect();
        let mut last = vec![0.0; watched.len()];
        model.guards(&idx, t, &x, &mode, &mut last);
        let stop = Cell::new(None);
        let seg = Segment {
            model: &model,
            mode: &mode,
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
            DVector::from_column_slice(&x),
            s.solver.rtol,
            s.solver.atol,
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
                    model.jump(Jump::Time, t, &mut x, &mut mode);
                }
            }
            Some((a, b)) => {
                // The earliest watched crossing on the continuous output within (a, b].
                let mut best: Option<(f64, usize)> = None;
                for &(i, dir) in &watched {
                    let g = |tt: f64| {
                        let y = com.evaluate(tt).expect("in range");
                        model.guard(i, tt, y.as_slice(), &mode)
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
                model.jump(Jump::Guard(i), t, &mut x, &mut mode);
            }
        }
        let now = mode.thrust();
        for k in 0..2 {
            if (thrust[k] != 0.0) != (now[k] != 0.0) {
                out.events.push((t, k, now[k] != 0.0));
            }
        }
        thrust = now;
    }
    out
}

/// The Illinois method on `[a, b]` with `g(a)`, `g(b)` of opposite signs (or `g(b) = 0`), to
/// a bracket of 1e-13 s; returns the bracket's right end (the first instant at or past the
/// crossing).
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
