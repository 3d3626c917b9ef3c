//! The event-driven loop: step, accept or reject, locate guard crossings on the accepted
//! step's interpolant, cut the step at the earliest event, apply the reset map, detect
//! sliding, count jumps for Zeno, land on time events exactly.

use std::collections::VecDeque;

use serde::Serialize;

use crate::config::SolverConfig;
use crate::dense::DenseOutput;
use crate::dopri::Stepper;
use crate::error::SimError;
use crate::events::{sample_time, sign_changes, Active, Crossing, Slot};
use crate::model::{GuardKind, HybridModel, Jump, JumpAction, SlidingPolicy};
use crate::observer::{EventKind, EventRecord, Observer, StepView};
use crate::quadrature::Pieces;
use crate::root::illinois;
use crate::sliding::SlidingState;
use crate::stats::Stats;
use crate::step_control::{initial_step, StepControl};

/// Why a run ended without failing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case", tag = "reason")]
pub enum EndReason {
    /// The end time was reached.
    ReachedEnd,
    /// A terminal guard fired.
    Terminal {
        /// Guard index.
        guard: usize,
        /// Guard name.
        name: &'static str,
    },
    /// The model's reset map asked to stop ([`JumpAction::Stop`]).
    Stopped,
    /// The observer asked to stop ([`Observer::should_stop`]).
    Interrupted,
}

/// The result of a successful run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Outcome {
    /// Time reached (s).
    pub t: f64,
    /// Why the run ended.
    pub reason: EndReason,
    /// What it cost.
    pub stats: Stats,
}

/// Owns the solver configuration and runs models. See the crate docs for the algorithm.
#[derive(Debug, Clone, Default)]
pub struct Simulator {
    config: SolverConfig,
    stats: Stats,
}

impl Simulator {
    /// A simulator with this configuration.
    pub fn new(config: SolverConfig) -> Self {
        Self {
            config,
            stats: Stats::default(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &SolverConfig {
        &self.config
    }

    /// The statistics of the last run, also when it failed.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Integrates `model` from `(t0, x, mode)` to `t_end` (s), reporting to `observer`.
    ///
    /// On return `x` and `mode` hold the final state; on failure, the last accepted state
    /// (the partial run up to the failure has been reported to the observer).
    pub fn run<M: HybridModel, O: Observer<M>>(
        &mut self,
        model: &mut M,
        t0: f64,
        x: &mut [f64],
        mode: &mut M::Mode,
        t_end: f64,
        observer: &mut O,
    ) -> Result<Outcome, SimError> {
        let n = model.dim();
        self.config.validate(n)?;
        if x.len() != n {
            return Err(SimError::InvalidStart {
                what: format!("state has {} components, the model {}", x.len(), n),
            });
        }
        if !(t0.is_finite() && t_end.is_finite() && t_end >= t0) {
            return Err(SimError::InvalidStart {
                what: format!("time span [{t0}, {t_end}] s"),
            });
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(SimError::InvalidStart {
                what: format!("initial state component {i} is {}", x[i]),
            });
        }
        let mut run = Run::new(&self.config, model, observer, mode, n);
        let result = run.integrate(t0, x, t_end);
        self.stats = run.stats;
        result
    }
}

/// Everything one run needs, allocated once.
struct Run<'a, M: HybridModel, O> {
    cfg: &'a SolverConfig,
    model: &'a mut M,
    obs: &'a mut O,
    mode: &'a mut M::Mode,
    n: usize,
    stats: Stats,
    stepper: Stepper,
    dense: DenseOutput,
    ctl: StepControl,
    sliding: Option<SlidingState<M::Mode>>,
    active: Vec<Active>,
    /// Active guard values at the current time.
    g_now: Vec<f64>,
    /// Guard values at the sample points of the current step.
    samples: Vec<f64>,
    changes: Vec<(usize, usize)>,
    crossings: Vec<Crossing>,
    xs: Vec<f64>,
    fp: Vec<f64>,
    fm: Vec<f64>,
    before: Vec<f64>,
    jump_times: VecDeque<f64>,
    /// Guards that jumped in the current group, with their value at the event just before
    /// the jump (the right end of the root bracket: zero or just past the surface).
    fired: Vec<(usize, f64, f64)>,
    /// The instant `fired` refers to (s).
    fired_at: f64,
    /// Indices of the model's active guards (the first slots of `active`, in order).
    model_guards: Vec<usize>,
    /// Scratch of the sign-change scan.
    done: Vec<bool>,
    /// Whether the refresh in progress follows a time event.
    in_time_event: bool,
    next_time_event: f64,
    wants_steps: bool,
    /// Interior guard samples of the current step ([`interior_samples`]).
    samples_now: usize,
    /// The current step's pieces after quadrature kinks.
    pieces: Pieces<M::Mode>,
    /// The state at a quadrature kink inside a step.
    xq: Vec<f64>,
}

/// Interior guard samples of a step of size `h` when the controller chose `h_chosen`: the
/// configured `m` scaled by `h / h_chosen` and rounded up, at most `m`. The samples are then
/// never farther apart than `h_chosen / (m + 1)`, as in an unshortened step.
fn interior_samples(m: usize, h: f64, h_chosen: f64) -> usize {
    if h >= h_chosen || h_chosen <= 0.0 {
        return m;
    }
    ((m as f64 * h / h_chosen).ceil() as usize).min(m)
}

/// The right-hand side of the current phase: the mode's flow, or the Filippov combination.
#[inline]
#[allow(clippy::too_many_arguments)]
fn phase_rhs<M: HybridModel>(
    model: &M,
    mode: &M::Mode,
    sliding: Option<&SlidingState<M::Mode>>,
    fp: &mut [f64],
    fm: &mut [f64],
    t: f64,
    x: &[f64],
    dx: &mut [f64],
) {
    match sliding {
        None => model.flow(t, x, mode, dx),
        Some(s) => {
            s.field(model, t, x, fp, fm, dx);
        }
    }
}

impl<'a, M: HybridModel, O: Observer<M>> Run<'a, M, O> {
    fn new(
        cfg: &'a SolverConfig,
        model: &'a mut M,
        obs: &'a mut O,
        mode: &'a mut M::Mode,
        n: usize,
    ) -> Self {
        let wants_steps = obs.wants_steps();
        Self {
            cfg,
            model,
            obs,
            mode,
            n,
            stats: Stats::default(),
            stepper: {
                let mut s = Stepper::new(n);
                s.set_norm(cfg.error_norm);
                s
            },
            dense: DenseOutput::new(n),
            ctl: StepControl::new(cfg),
            sliding: None,
            active: Vec::new(),
            g_now: Vec::new(),
            samples: Vec::new(),
            changes: Vec::new(),
            crossings: Vec::new(),
            xs: vec![0.0; n],
            fp: vec![0.0; n],
            fm: vec![0.0; n],
            before: vec![0.0; n],
            jump_times: VecDeque::new(),
            fired: Vec::new(),
            fired_at: f64::NAN,
            model_guards: Vec::new(),
            done: Vec::new(),
            in_time_event: false,
            next_time_event: f64::INFINITY,
            wants_steps,
            samples_now: cfg.guard_samples,
            pieces: Pieces::new(n),
            xq: vec![0.0; n],
        }
    }

    fn rhs_cost(&self) -> u64 {
        if self.sliding.is_some() {
            2
        } else {
            1
        }
    }

    /// Error scale of component `i` at magnitude `y` (units of component `i`).
    fn scale(cfg: &SolverConfig) -> impl Fn(usize, f64) -> f64 + '_ {
        move |i, y| cfg.atol.get(i) + cfg.rtol.get(i) * y
    }

    fn integrate(&mut self, t0: f64, x: &mut [f64], t_end: f64) -> Result<Outcome, SimError> {
        let mut t = t0;
        // The initial jump: the model makes its mode consistent with the initial state.
        let mode_before = self.mode.clone();
        self.before.copy_from_slice(x);
        let action = self.model.jump(Jump::Initial, t, x, self.mode);
        self.report(t, EventKind::Initial, x, &mode_before);
        if action == JumpAction::Stop {
            return self.finish(t, x, crate::EndReason::Stopped);
        }
        self.refresh(t, x);
        let mut h = self.restart_step(t, x, t_end)?;
        let mut nonfinite_tries = 0u32;

        loop {
            if t >= t_end {
                return self.finish(t, x, crate::EndReason::ReachedEnd);
            }
            let t_stop = t_end.min(self.next_time_event);
            let tiny = 4.0 * f64::EPSILON * t.abs().max(1.0);
            if t_stop - t <= tiny {
                // Nothing left to integrate before the stop: land on it without a step.
                t = t_stop;
                if t >= t_end {
                    return self.finish(t, x, crate::EndReason::ReachedEnd);
                }
                if let Some(o) = self.time_event(t, x)? {
                    return Ok(o);
                }
                h = self.restart_step(t, x, t_end)?;
                continue;
            }
            if self.stats.steps + self.stats.rejected_steps >= self.cfg.max_steps {
                return Err(SimError::TooManySteps {
                    time: t,
                    max_steps: self.cfg.max_steps,
                });
            }
            h = h.min(self.cfg.h_max);
            let landing = t + h >= t_stop - 0.01 * h;
            // Guard samples keep the spacing of the step the controller chose: a step cut
            // short to land on a time event (every step of a sampled controller) gets
            // proportionally fewer interior points, not the same number crammed closer.
            let h_chosen = h;
            if landing {
                h = t_stop - t;
            }
            self.samples_now = interior_samples(self.cfg.guard_samples, h, h_chosen);
            let h_min = 16.0 * f64::EPSILON * t.abs().max(1.0);
            if h < h_min && !landing {
                return Err(SimError::StepSizeUnderflow { time: t, h });
            }
            let (err, evals) = {
                let model = &*self.model;
                let mode = &*self.mode;
                let sliding = self.sliding.as_ref();
                let (fp, fm) = (&mut self.fp, &mut self.fm);
                let mut f = |tt: f64, y: &[f64], dy: &mut [f64]| {
                    phase_rhs(model, mode, sliding, fp, fm, tt, y, dy)
                };
                self.stepper.attempt(&mut f, t, x, h, Self::scale(self.cfg))
            };
            self.stats.rhs_evals += evals * self.rhs_cost();
            let (accepted, h_next) = self.ctl.next(err, h);
            let finite = self.stepper.y_new().iter().all(|v| v.is_finite());
            if !finite {
                nonfinite_tries += 1;
                self.stats.rejected_steps += 1;
                if nonfinite_tries >= 8 {
                    let (i, v) = self
                        .stepper
                        .y_new()
                        .iter()
                        .enumerate()
                        .find(|(_, v)| !v.is_finite())
                        .map(|(i, v)| (i, *v))
                        .unwrap();
                    return Err(SimError::NonFiniteState {
                        time: t + h,
                        component: i,
                        value: v,
                    });
                }
                h *= self.cfg.fac_min;
                continue;
            }
            nonfinite_tries = 0;
            if !accepted {
                self.stats.rejected_steps += 1;
                h = h_next;
                continue;
            }
            let t1 = if landing { t_stop } else { t + h };
            self.stats.steps += 1;
            let need_dense = !self.active.is_empty() || self.wants_steps;
            if need_dense {
                self.stepper.fill_dense(&mut self.dense, t, x, t1 - t);
            }
            // Guard crossings on the interpolant; quadrature kinks are handled inside the
            // step, which goes on from each of them.
            let mut t_lo = t;
            let cut = loop {
                if self.active.is_empty() || t_lo >= t1 {
                    break None;
                }
                match self.locate(t_lo, t1)? {
                    Some(tc) if self.quadrature_only(tc) => {
                        if let Some(o) = self.quadrature_kink(t_lo, tc, x)? {
                            return Ok(o);
                        }
                        t_lo = tc;
                    }
                    other => break other,
                }
            };
            match cut {
                Some(t_star) => {
                    self.dense.eval(t_star, &mut self.xs);
                    x.copy_from_slice(&self.xs);
                    self.end_pieces(t_star, x);
                    self.step_report(t_lo, t_star);
                    self.report_observes(t_star);
                    t = t_star;
                    match self.handle_group(t, x)? {
                        Some(outcome) => return Ok(outcome),
                        None => {
                            h = self.restart_step(t, x, t_end)?;
                        }
                    }
                }
                None => {
                    self.stepper.accept(x);
                    if self.pieces.active() {
                        self.end_pieces(t1, x);
                        // The last stage was computed on the step mode's branch.
                        self.stepper.invalidate();
                    }
                    self.step_report(t_lo, t1);
                    self.report_observes(f64::INFINITY);
                    let m = self.samples_now;
                    let na = self.active.len();
                    if na > 0 {
                        self.g_now
                            .copy_from_slice(&self.samples[(m + 1) * na..(m + 2) * na]);
                    }
                    t = t1;
                    h = h_next;
                    if self.obs.should_stop() {
                        return self.finish(t, x, crate::EndReason::Interrupted);
                    }
                    if landing && t_stop == self.next_time_event && t < t_end {
                        if let Some(o) = self.time_event(t, x)? {
                            return Ok(o);
                        }
                        // A time event keeps the step size the controller proposed: the flow
                        // may change there (a held command), but it is still the same problem;
                        // a step too large for the new field is rejected as usual.
                    }
                }
            }
        }
    }

    /// Rebuilds the active guard list for the current mode (and sliding phase) and evaluates
    /// the guards at `(t, x)`; queries the next time event.
    fn refresh(&mut self, t: f64, x: &[f64]) {
        self.active.clear();
        let sliding_guard = self.sliding.as_ref().map(|s| s.guard);
        for i in 0..self.model.guard_count() {
            if Some(i) == sliding_guard {
                continue;
            }
            if let Some(spec) = self.model.guard_spec(i, self.mode) {
                self.active.push(Active {
                    slot: Slot::Model(i),
                    direction: spec.direction,
                    kind: spec.kind,
                    name: spec.name,
                });
            }
        }
        if let Some(s) = &self.sliding {
            use crate::model::Direction;
            self.active.push(Active {
                slot: Slot::ExitPlus,
                direction: Direction::Rising,
                kind: GuardKind::Jump,
                name: s.name,
            });
            self.active.push(Active {
                slot: Slot::ExitMinus,
                direction: Direction::Falling,
                kind: GuardKind::Jump,
                name: s.name,
            });
        }
        let na = self.active.len();
        self.g_now.resize(na, 0.0);
        self.samples.resize((self.cfg.guard_samples + 2) * na, 0.0);
        self.model_guards.clear();
        self.model_guards
            .extend(self.active.iter().filter_map(|a| match a.slot {
                Slot::Model(i) => Some(i),
                _ => None,
            }));
        let mut g = std::mem::take(&mut self.g_now);
        self.eval_all(t, x, &mut g);
        self.g_now = g;
        self.arm_zero_guards(t, x);
        // A time event scheduled at `t` itself is due now: a guard event was located on the
        // very instant the step would have landed on it, and the time event still has to run
        // (the loop lands on it at once). Right after a time event was handled, one at `t` is
        // the model not consuming it (against the contract of `next_time_event`): dropped, so
        // the run cannot loop on the same instant.
        let te = self
            .model
            .next_time_event(t, self.mode)
            .unwrap_or(f64::INFINITY);
        self.next_time_event = if te > t || (!self.in_time_event && te == t) {
            te
        } else {
            f64::INFINITY
        };
    }

    /// Decides whether a guard that sits on its surface at the start of a step is armed.
    ///
    /// "On the surface" means exactly zero, or, for a guard that just fired, no farther from
    /// zero than where the root finder placed its event (the bracket's right end is zero or
    /// just past the crossing). Such a guard is disarmed (left value zero: it fires only after
    /// really leaving and crossing again), except a directional guard that is moving in its
    /// firing direction and did not just fire in that same direction: it is reaching its
    /// threshold now (a valve with a minimum on-time whose command falls right back below the
    /// off level after turning on), so it is armed with the smallest pre-crossing value.
    /// Without the disarming, a reset that reverses the motion (a reflection) sends an `Either`
    /// guard from "just past" straight back across, and it fires again within an ulp.
    fn arm_zero_guards(&mut self, t: f64, x: &[f64]) {
        use crate::model::Direction;
        let mut flow_done = false;
        for j in 0..self.active.len() {
            let a = self.active[j];
            let Slot::Model(i) = a.slot else { continue };
            let fired = self
                .fired
                .iter()
                .find(|f| f.0 == i && self.fired_at == t)
                .copied();
            let on_surface = match fired {
                Some((_, g_event, _)) => self.g_now[j].abs() <= g_event.abs(),
                None => self.g_now[j] == 0.0,
            };
            if !on_surface {
                continue;
            }
            self.g_now[j] = 0.0;
            let sense = match a.direction {
                Direction::Rising => 1.0,
                Direction::Falling => -1.0,
                Direction::Either => continue,
            };
            if fired.is_some_and(|(_, _, fired_sense)| fired_sense == sense) {
                continue;
            }
            if !flow_done {
                let (model, mode, sliding) = (&*self.model, &*self.mode, self.sliding.as_ref());
                phase_rhs(
                    model,
                    mode,
                    sliding,
                    &mut self.fp,
                    &mut self.fm,
                    t,
                    x,
                    &mut self.xs,
                );
                self.stats.rhs_evals += self.rhs_cost();
                flow_done = true;
            }
            let rate = self.model.guard_rate(i, t, x, self.mode, &self.xs);
            self.stats.guard_evals += 1;
            if a.direction.admits_rate(rate) {
                self.g_now[j] = -sense * f64::MIN_POSITIVE;
            }
        }
    }

    /// The values of every active slot at `(t, x)`, into `out` (one per slot): the model's
    /// guards in one batch call (they usually share work), then the sliding exits.
    fn eval_all(&mut self, t: f64, x: &[f64], out: &mut [f64]) {
        let nm = self.model_guards.len();
        self.model
            .guards(&self.model_guards, t, x, self.mode, &mut out[..nm]);
        self.stats.guard_evals += nm as u64;
        for (j, o) in out.iter_mut().enumerate().skip(nm) {
            *o = self.eval_slot(j, t, x);
        }
    }

    /// The value of active slot `j` at `(t, x)`.
    fn eval_slot(&mut self, j: usize, t: f64, x: &[f64]) -> f64 {
        self.stats.guard_evals += 1;
        match self.active[j].slot {
            Slot::Model(i) => self.model.guard(i, t, x, self.mode),
            slot @ (Slot::ExitPlus | Slot::ExitMinus) => {
                let s = self
                    .sliding
                    .as_ref()
                    .expect("exit slots exist only while sliding");
                let (side, f) = if slot == Slot::ExitPlus {
                    (&s.plus, &mut self.fp)
                } else {
                    (&s.minus, &mut self.fm)
                };
                self.model.flow(t, x, side, f);
                self.stats.rhs_evals += 1;
                self.model.guard_rate(s.guard, t, x, side, f)
            }
        }
    }

    /// Samples the guards over the accepted step `[t0, t1]`, brackets every crossing and
    /// returns the time at which the step must be cut (the latest located time among the
    /// cutting events within tolerance of the earliest one), or `None`.
    fn locate(&mut self, t0: f64, t1: f64) -> Result<Option<f64>, SimError> {
        let m = self.samples_now;
        let na = self.active.len();
        self.samples[..na].copy_from_slice(&self.g_now);
        let mut xk = std::mem::take(&mut self.xs);
        for k in 1..=m + 1 {
            let tk = sample_time(t0, t1, m, k);
            if k == m + 1 {
                xk.copy_from_slice(self.stepper.y_new());
            } else {
                self.dense.eval(tk, &mut xk);
            }
            let mut row = std::mem::take(&mut self.samples);
            self.eval_all(tk, &xk, &mut row[k * na..(k + 1) * na]);
            self.samples = row;
        }
        self.xs = xk;
        let mut changes = std::mem::take(&mut self.changes);
        sign_changes(&self.active, &self.samples, m, &mut self.done, &mut changes);
        self.crossings.clear();
        for &(j, k) in &changes {
            let (ta, tb) = (sample_time(t0, t1, m, k - 1), sample_time(t0, t1, m, k));
            let (ga, gb) = (self.samples[(k - 1) * na + j], self.samples[k * na + j]);
            let tol = self.cfg.event_tolerance(tb);
            let mut xk = std::mem::take(&mut self.xs);
            let result = {
                let max_iter = self.cfg.max_root_iterations;
                illinois(
                    |tau| {
                        self.dense.eval(tau, &mut xk);
                        self.eval_slot(j, tau, &xk)
                    },
                    ta,
                    ga,
                    tb,
                    gb,
                    tol,
                    max_iter,
                )
            };
            self.xs = xk;
            match result {
                Ok(b) => {
                    self.stats.root_iterations += u64::from(b.iterations);
                    self.crossings.push(Crossing {
                        active: j,
                        t: b.hi,
                        g_before: ga,
                    });
                }
                Err(b) => {
                    self.changes = changes;
                    return Err(SimError::RootNotConverged {
                        surface: self.active[j].name.to_string(),
                        time: b.lo,
                        iterations: b.iterations,
                        width: b.hi - b.lo,
                    });
                }
            }
        }
        self.changes = changes;
        let earliest = self
            .crossings
            .iter()
            .filter(|c| self.active[c.active].kind != GuardKind::Observe)
            .map(|c| c.t)
            .fold(f64::INFINITY, f64::min);
        if earliest.is_finite() {
            let tol = self.cfg.event_tolerance(earliest);
            let cut = self
                .crossings
                .iter()
                .filter(|c| {
                    self.active[c.active].kind != GuardKind::Observe && c.t <= earliest + tol
                })
                .map(|c| c.t)
                .fold(earliest, f64::max);
            Ok(Some(cut))
        } else {
            Ok(None)
        }
    }

    /// Reports the observe-kind crossings located before `until` (the cut), in time order.
    /// A crossing located within the event tolerance after the cut belongs to the same
    /// instant, as in the cut group itself: it is reported at the cut (the next step starts
    /// past it and would not see it again).
    fn report_observes(&mut self, until: f64) {
        let tol = if until.is_finite() {
            self.cfg.event_tolerance(until)
        } else {
            0.0
        };
        let mut found: Vec<Crossing> = self
            .crossings
            .iter()
            .copied()
            .filter(|c| self.active[c.active].kind == GuardKind::Observe && c.t <= until + tol)
            .map(|c| Crossing {
                t: c.t.min(until),
                ..c
            })
            .collect();
        if found.is_empty() {
            return;
        }
        found.sort_by(|a, b| a.t.total_cmp(&b.t));
        let mut xe = vec![0.0; self.n];
        let mode = self.mode.clone();
        for c in found {
            let a = self.active[c.active];
            if let Slot::Model(i) = a.slot {
                self.dense.eval(c.t, &mut xe);
                self.before.copy_from_slice(&xe);
                self.stats.events += 1;
                self.report(
                    c.t,
                    EventKind::Guard {
                        guard: i,
                        name: a.name,
                    },
                    &xe,
                    &mode,
                );
            }
        }
    }

    /// Whether the cutting events at `t` (those `handle_group` would take) are all quadrature
    /// kinks, so that the step goes on past them (never while sliding).
    fn quadrature_only(&self, t: f64) -> bool {
        if self.sliding.is_some() {
            return false;
        }
        self.crossings
            .iter()
            .filter(|c| self.in_group(c, t))
            .all(|c| self.active[c.active].kind == GuardKind::QuadratureKink)
    }

    /// Whether crossing `c` belongs to the group of cutting events at `t`: not an observe
    /// guard, and located within the event tolerance of `t`.
    fn in_group(&self, c: &Crossing, t: f64) -> bool {
        self.active[c.active].kind != GuardKind::Observe && c.t <= t + self.cfg.event_tolerance(t)
    }

    /// Handles a group of quadrature kinks at `t` inside the step that began at `t_lo`: the
    /// piece before is reported and closed, the reset map runs on the interpolated state at
    /// `t` (quadratures corrected), and the guards are refreshed there. `x` still holds the
    /// step's start; it gets the state at `t` only if the run ends here.
    fn quadrature_kink(
        &mut self,
        t_lo: f64,
        t: f64,
        x: &mut [f64],
    ) -> Result<Option<Outcome>, SimError> {
        self.stats.rhs_evals += self.pieces.close(&*self.model, &self.dense, &*self.mode, t);
        let mut xq = std::mem::take(&mut self.xq);
        self.dense.eval(t, &mut xq);
        self.pieces.apply(&mut xq);
        self.step_report(t_lo, t);
        self.report_observes(t);
        let result = self.handle_group(t, &mut xq);
        if !matches!(result, Ok(None)) {
            self.pieces.finish();
            x.copy_from_slice(&xq);
        }
        self.xq = xq;
        result
    }

    /// Ends the step's pieces at `t` (its end or its cut): closes the open piece and adds the
    /// quadratures' correction to `x` (the uncorrected state there), or does nothing if the
    /// step had no quadrature kink.
    fn end_pieces(&mut self, t: f64, x: &mut [f64]) {
        if !self.pieces.active() {
            return;
        }
        self.stats.rhs_evals += self.pieces.close(&*self.model, &self.dense, &*self.mode, t);
        self.pieces.apply(x);
        self.pieces.finish();
    }

    /// Handles the cutting events at `t` (state `x` already set), in a fixed order: model
    /// guards by index, then sliding exits. Returns an outcome if the run ends here.
    fn handle_group(&mut self, t: f64, x: &mut [f64]) -> Result<Option<Outcome>, SimError> {
        let mut group: Vec<(Slot, GuardKind, &'static str, f64)> = self
            .crossings
            .iter()
            .filter(|c| self.in_group(c, t))
            .map(|c| {
                let a = self.active[c.active];
                (a.slot, a.kind, a.name, c.g_before)
            })
            .collect();
        group.sort_by_key(|g| g.0);
        // Guards that fired at this instant stay known until time moves on (a time event at
        // the same instant must not re-arm them).
        if self.fired_at != t {
            self.fired.clear();
            self.fired_at = t;
        }
        let mut restart = false;
        for (slot, kind, name, g_before) in group {
            match slot {
                Slot::Model(i) => {
                    // A guard of the group may have become inactive through an earlier jump.
                    let Some(spec) = self.model.guard_spec(i, self.mode) else {
                        continue;
                    };
                    self.stats.events += 1;
                    match kind {
                        GuardKind::Terminal => {
                            let mode = self.mode.clone();
                            self.before.copy_from_slice(x);
                            self.report(t, EventKind::Terminal { guard: i, name }, x, &mode);
                            return self
                                .finish(t, x, crate::EndReason::Terminal { guard: i, name })
                                .map(Some);
                        }
                        GuardKind::Kink | GuardKind::QuadratureKink | GuardKind::Jump => {
                            let mode_before = self.mode.clone();
                            self.before.copy_from_slice(x);
                            let g_event = self.model.guard(i, t, x, self.mode);
                            self.stats.guard_evals += 1;
                            let sense = if g_before < 0.0 { 1.0 } else { -1.0 };
                            self.fired.push((i, g_event, sense));
                            let action = self.apply_jump(Jump::Guard(i), t, x);
                            self.report(t, EventKind::Guard { guard: i, name }, x, &mode_before);
                            if kind == GuardKind::Jump {
                                self.stats.jumps += 1;
                                self.note_jump(t, name)?;
                                restart = true;
                            }
                            if action == JumpAction::Stop {
                                return self.finish(t, x, crate::EndReason::Stopped).map(Some);
                            }
                            self.stepper.invalidate();
                            if kind == GuardKind::Jump && self.sliding.is_none() {
                                let sigma = if g_before < 0.0 { 1.0 } else { -1.0 };
                                self.try_start_sliding(i, spec.sliding, sigma, mode_before, t, x)?;
                            } else if self.sliding.is_some() {
                                self.revalidate_sliding(t, x)?;
                            }
                        }
                        GuardKind::Observe => unreachable!("observe guards are not in the group"),
                    }
                }
                Slot::ExitPlus | Slot::ExitMinus => {
                    if self.sliding.is_some() {
                        self.end_sliding(t, x, slot == Slot::ExitPlus)?;
                        restart = true;
                    }
                }
            }
        }
        self.stepper.invalidate();
        if restart {
            self.ctl.restart();
        }
        self.refresh(t, x);
        Ok(None)
    }

    /// Runs the reset map; during sliding, on both side modes (the state change of the
    /// positive side's application is kept).
    fn apply_jump(&mut self, cause: Jump, t: f64, x: &mut [f64]) -> JumpAction {
        let action = self.model.jump(cause, t, x, self.mode);
        if let Some(s) = self.sliding.as_mut() {
            s.plus = self.mode.clone();
            let mut xm = self.before.clone();
            self.model.jump(cause, t, &mut xm, &mut s.minus);
        }
        action
    }

    /// A scheduled time event at `t`.
    fn time_event(&mut self, t: f64, x: &mut [f64]) -> Result<Option<Outcome>, SimError> {
        let mode_before = self.mode.clone();
        self.before.copy_from_slice(x);
        let action = self.apply_jump(Jump::Time, t, x);
        self.stats.events += 1;
        self.stats.jumps += 1;
        self.report(t, EventKind::Time, x, &mode_before);
        self.note_jump(t, "time event")?;
        if action == JumpAction::Stop {
            return self.finish(t, x, crate::EndReason::Stopped).map(Some);
        }
        if self.sliding.is_some() {
            self.revalidate_sliding(t, x)?;
        }
        self.stepper.invalidate();
        self.in_time_event = true;
        self.refresh(t, x);
        self.in_time_event = false;
        Ok(None)
    }

    /// After a jump on guard `i` crossing in direction `sigma` (+1 rising, -1 falling): if the
    /// new mode drives the state straight back across the surface and the old mode drove it
    /// in, the surface is sliding.
    fn try_start_sliding(
        &mut self,
        i: usize,
        policy: SlidingPolicy,
        sigma: f64,
        mode_before: M::Mode,
        t: f64,
        x: &[f64],
    ) -> Result<(), SimError> {
        if policy == SlidingPolicy::Never {
            return Ok(());
        }
        let Some(spec_after) = self.model.guard_spec(i, self.mode) else {
            return Ok(());
        };
        if spec_after.kind != GuardKind::Jump {
            return Ok(());
        }
        let g_after = self.model.guard(i, t, x, self.mode);
        self.model.flow(t, x, self.mode, &mut self.fp);
        let rate_after = self.model.guard_rate(i, t, x, self.mode, &self.fp);
        self.stats.rhs_evals += 1;
        self.stats.guard_evals += 2;
        if !(spec_after.direction.admits_rate(rate_after) && rate_after * sigma < 0.0) {
            return Ok(());
        }
        // Only where the re-crossing is imminent: the state sits on the surface.
        let horizon = 10.0 * self.cfg.event_tolerance(t);
        if g_after * sigma > 0.0 && g_after.abs() > rate_after.abs() * horizon {
            return Ok(());
        }
        self.model.flow(t, x, &mode_before, &mut self.fm);
        let rate_before = self.model.guard_rate(i, t, x, &mode_before, &self.fm);
        self.stats.rhs_evals += 1;
        self.stats.guard_evals += 1;
        if rate_before * sigma <= 0.0 {
            return Ok(());
        }
        if policy == SlidingPolicy::Error {
            return Err(SimError::SlidingNotAllowed {
                surface: spec_after.name.to_string(),
                time: t,
                rate_before,
                rate_after,
            });
        }
        let after = self.mode.clone();
        let (plus, minus) = if sigma > 0.0 {
            (after, mode_before)
        } else {
            (mode_before, after)
        };
        let state = SlidingState {
            guard: i,
            name: spec_after.name,
            plus,
            minus,
        };
        let (a, _, _) = state.rates(&*self.model, t, x, &mut self.fp, &mut self.fm);
        self.stats.rhs_evals += 2;
        let mode_prev = self.mode.clone();
        *self.mode = state.plus.clone();
        self.sliding = Some(state);
        self.stats.sliding_modes += 1;
        self.stats.events += 1;
        self.before.copy_from_slice(x);
        self.report(
            t,
            EventKind::SlidingStart {
                guard: i,
                name: spec_after.name,
                fraction: a,
            },
            x,
            &mode_prev,
        );
        Ok(())
    }

    /// After a jump during sliding: keep sliding if both fields still point into the surface
    /// and the state is still on it; otherwise leave to the side the flow goes to.
    fn revalidate_sliding(&mut self, t: f64, x: &[f64]) -> Result<(), SimError> {
        let Some(s) = self.sliding.as_ref() else {
            return Ok(());
        };
        let (_, rp, rm) = s.rates(&*self.model, t, x, &mut self.fp, &mut self.fm);
        let g = self.model.guard(s.guard, t, x, &s.plus);
        self.stats.rhs_evals += 2;
        self.stats.guard_evals += 3;
        // "On the surface": less than a microsecond of travel away at the sides' rates.
        let near = g.abs() <= (rp.abs() + rm.abs()) * 1e-6;
        if near && rp < 0.0 && rm > 0.0 {
            return Ok(());
        }
        let positive = if !near {
            g > 0.0
        } else {
            rp >= 0.0 || rm > 0.0
        };
        self.end_sliding(t, x, positive)
    }

    /// Leaves the sliding mode to the positive (or negative) side.
    fn end_sliding(&mut self, t: f64, x: &[f64], positive: bool) -> Result<(), SimError> {
        let s = self.sliding.take().expect("end_sliding while sliding");
        let (a, _, _) = s.rates(&*self.model, t, x, &mut self.fp, &mut self.fm);
        self.stats.rhs_evals += 2;
        let mode_prev = self.mode.clone();
        *self.mode = if positive { s.plus } else { s.minus };
        self.stats.events += 1;
        self.stats.jumps += 1;
        self.before.copy_from_slice(x);
        self.report(
            t,
            EventKind::SlidingEnd {
                guard: s.guard,
                name: s.name,
                fraction: a,
                positive,
            },
            x,
            &mode_prev,
        );
        self.stepper.invalidate();
        self.note_jump(t, s.name)
    }

    /// Counts a jump for the Zeno guard.
    fn note_jump(&mut self, t: f64, name: &str) -> Result<(), SimError> {
        let window = self.cfg.zeno_window;
        self.jump_times.push_back(t);
        while self.jump_times.front().is_some_and(|&t0| t0 < t - window) {
            self.jump_times.pop_front();
        }
        let count = self.jump_times.len();
        if count > self.cfg.zeno_max_jumps {
            return Err(SimError::Zeno {
                surface: name.to_string(),
                time: t,
                count,
                window,
            });
        }
        Ok(())
    }

    /// A fresh step size (Hairer–Wanner heuristic) at `(t, x)`; also computes the first stage.
    fn restart_step(&mut self, t: f64, x: &[f64], t_end: f64) -> Result<f64, SimError> {
        let mut f0 = std::mem::take(&mut self.before);
        {
            let model = &*self.model;
            let mode = &*self.mode;
            let sliding = self.sliding.as_ref();
            phase_rhs(
                model,
                mode,
                sliding,
                &mut self.fp,
                &mut self.fm,
                t,
                x,
                &mut f0,
            );
        }
        self.stats.rhs_evals += self.rhs_cost();
        if let Some(i) = f0.iter().position(|v| !v.is_finite()) {
            let value = f0[i];
            self.before = f0;
            return Err(SimError::NonFiniteState {
                time: t,
                component: i,
                value,
            });
        }
        self.stepper.set_first_stage(&f0);
        let remaining = (t_end - t).max(f64::MIN_POSITIVE);
        let h = match self.cfg.h_init {
            Some(h) => h.min(self.cfg.h_max).min(remaining),
            None => {
                let mut work = std::mem::take(&mut self.xs);
                let mut y1 = vec![0.0; self.n];
                let h = {
                    let model = &*self.model;
                    let mode = &*self.mode;
                    let sliding = self.sliding.as_ref();
                    let (fp, fm) = (&mut self.fp, &mut self.fm);
                    initial_step(
                        x,
                        &f0,
                        Self::scale(self.cfg),
                        self.cfg.h_max,
                        remaining,
                        |h, out| {
                            for i in 0..x.len() {
                                y1[i] = x[i] + h * f0[i];
                            }
                            phase_rhs(model, mode, sliding, fp, fm, t + h, &y1, out);
                        },
                        &mut work,
                    )
                };
                self.xs = work;
                self.stats.rhs_evals += self.rhs_cost();
                h
            }
        };
        self.before = f0;
        Ok(h.max(16.0 * f64::EPSILON * t.abs().max(1.0)))
    }

    fn step_report(&mut self, t0: f64, t1: f64) {
        if !self.wants_steps {
            return;
        }
        let view = StepView {
            model: &*self.model,
            dense: &self.dense,
            t0,
            t1,
            mode: &*self.mode,
            sliding: self.sliding.as_ref(),
        };
        self.obs.on_step(&view);
    }

    /// Reports an event: the state before is `self.before` (callers set it), the mode before
    /// is `mode_before`, the sides after are `x_after` and the current mode.
    fn report(&mut self, t: f64, kind: EventKind, x_after: &[f64], mode_before: &M::Mode) {
        let record = EventRecord {
            t,
            kind,
            x_before: &self.before,
            x_after,
            mode_before,
            mode_after: &*self.mode,
            model: &*self.model,
        };
        self.obs.on_event(&record);
    }

    fn finish(&mut self, t: f64, x: &[f64], reason: crate::EndReason) -> Result<Outcome, SimError> {
        let outcome = Outcome {
            t,
            reason,
            stats: self.stats,
        };
        self.obs.on_end(&outcome, x, self.mode);
        Ok(outcome)
    }
}

#[cfg(test)]
mod tests {
    use super::interior_samples;

    #[test]
    fn shortened_steps_keep_the_chosen_sample_spacing() {
        // Unshortened (or stretched by the 1 % landing slack): all of them.
        assert_eq!(interior_samples(4, 0.1, 0.1), 4);
        assert_eq!(interior_samples(4, 0.101, 0.1), 4);
        // A tenth of the chosen step: one interior point, 0.005 apart against 0.02.
        assert_eq!(interior_samples(4, 0.01, 0.1), 1);
        // Half: two, 0.0167 apart against 0.02.
        assert_eq!(interior_samples(4, 0.05, 0.1), 2);
        assert_eq!(interior_samples(0, 0.01, 0.1), 0);
        for (m, h, chosen) in [(4, 0.013, 0.1), (7, 0.3, 1.0), (64, 1e-3, 2.0)] {
            let k = interior_samples(m, h, chosen);
            assert!(
                h / (k + 1) as f64 <= chosen / (m + 1) as f64 + 1e-15,
                "{m} {h} {chosen}"
            );
        }
    }
}
