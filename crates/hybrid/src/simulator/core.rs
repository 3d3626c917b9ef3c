//! The state one run shares between the event loop and its propagator: the model, the
//! observer, the mode, the active guard set, the sliding phase, the Zeno window, the counters,
//! and the evaluations and reports every engine makes the same way.

use std::collections::VecDeque;

use crate::config::SolverConfig;
use crate::error::SimError;
use crate::events::{Active, Crossing, Slot};
use crate::model::HybridModel;
use crate::observer::{EventKind, EventRecord, Observer};
use crate::simulator::{EndReason, Outcome};
use crate::sliding::SlidingState;
use crate::stats::Stats;

/// One cutting event of a group at an instant: its slot, kind and name, and its value just
/// before the crossing.
pub(crate) type GroupEntry = (Slot, crate::model::GuardKind, &'static str, f64);

/// Everything of one run that does not depend on how segments are propagated.
pub(crate) struct Core<'a, M: HybridModel, O> {
    pub cfg: &'a SolverConfig,
    pub model: &'a mut M,
    pub obs: &'a mut O,
    pub mode: &'a mut M::Mode,
    pub stats: Stats,
    pub sliding: Option<SlidingState<M::Mode>>,
    pub active: Vec<Active>,
    /// Active guard values at the current time.
    pub g_now: Vec<f64>,
    /// The crossings located on the current segment.
    pub crossings: Vec<Crossing>,
    pub xs: Vec<f64>,
    pub fp: Vec<f64>,
    pub fm: Vec<f64>,
    pub before: Vec<f64>,
    /// Scratch states (one state long each), reused from event to event so that no event allocates:
    /// the state at a quadrature kink, at an observe crossing, the negative side's state
    /// of a jump while sliding, and a trial state of the initial step-size estimate.
    pub x_kink: Vec<f64>,
    pub x_observe: Vec<f64>,
    pub x_minus: Vec<f64>,
    pub x_trial: Vec<f64>,
    /// Scratch of the event group at an instant, and of the observe crossings of a segment.
    pub group: Vec<GroupEntry>,
    pub observes: Vec<Crossing>,
    /// Storage for the copy of the mode before an event, reused (`clone_from`) from event
    /// to event.
    pub spare_mode: Option<M::Mode>,
    pub jump_times: VecDeque<f64>,
    /// Guards that jumped in the current group, with their value at the event just before
    /// the jump (the right end of the root bracket: zero or just past the surface).
    pub fired: Vec<(usize, f64, f64)>,
    /// The instant `fired` refers to (s).
    pub fired_at: f64,
    /// Indices of the model's active guards (the first slots of `active`, in order).
    pub model_guards: Vec<usize>,
    /// Whether the refresh in progress follows a time event.
    pub in_time_event: bool,
    /// Whether the refresh in progress keeps the active list (a time event that changed no
    /// guard's specification, [`HybridModel::guard_specs_unchanged`]).
    pub keep_active: bool,
    pub next_time_event: f64,
    pub wants_steps: bool,
}

/// The right-hand side of the current phase: the mode's flow, or the Filippov combination.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn phase_rhs<M: HybridModel>(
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

/// Where an event record's mode before the event is ([`Core::emit`]).
enum ModeBefore<'m, Mode> {
    /// A copy the caller made.
    Given(&'m Mode),
    /// The copy in the spare storage ([`Core::snapshot_spare`]).
    Spare,
    /// The current mode (an event that leaves it as it is).
    Current,
}

impl<'a, M: HybridModel, O: Observer<M>> Core<'a, M, O> {
    pub fn new(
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
            stats: Stats::default(),
            sliding: None,
            active: Vec::new(),
            g_now: Vec::new(),
            crossings: Vec::new(),
            xs: vec![0.0; n],
            fp: vec![0.0; n],
            fm: vec![0.0; n],
            before: vec![0.0; n],
            x_kink: vec![0.0; n],
            x_observe: vec![0.0; n],
            x_minus: vec![0.0; n],
            x_trial: vec![0.0; n],
            group: Vec::new(),
            observes: Vec::new(),
            spare_mode: None,
            jump_times: VecDeque::new(),
            fired: Vec::new(),
            fired_at: f64::NAN,
            model_guards: Vec::new(),
            in_time_event: false,
            keep_active: false,
            next_time_event: f64::INFINITY,
            wants_steps,
        }
    }

    /// Flow evaluations one right-hand side of the current phase costs.
    pub fn rhs_cost(&self) -> u64 {
        if self.sliding.is_some() {
            2
        } else {
            1
        }
    }

    /// The values of every active slot at `(t, x)`, into `out` (one per slot): the model's
    /// guards in one batch call (they usually share work), then the sliding exits.
    pub fn eval_all(&mut self, t: f64, x: &[f64], out: &mut [f64]) {
        let nm = self.model_guards.len();
        self.model
            .guards(&self.model_guards, t, x, self.mode, &mut out[..nm]);
        self.stats.guard_evals += nm as u64;
        for (j, o) in out.iter_mut().enumerate().skip(nm) {
            *o = self.eval_slot(j, t, x);
        }
    }

    /// The value of active slot `j` at `(t, x)`.
    pub fn eval_slot(&mut self, j: usize, t: f64, x: &[f64]) -> f64 {
        self.stats.guard_evals += 1;
        match self.active[j].slot {
            Slot::Model(i) => self.model.guard(i, t, x, self.mode),
            slot @ (Slot::ExitPlus | Slot::ExitMinus) => {
                let s = self
                    .sliding
                    .as_ref()
                    .expect("exit slots exist only while sliding");
                let (side, f, shift) = if slot == Slot::ExitPlus {
                    (&s.plus, &mut self.fp, -s.exit_margin)
                } else {
                    (&s.minus, &mut self.fm, s.exit_margin)
                };
                self.model.flow(t, x, side, f);
                self.stats.rhs_evals += 1;
                self.model.guard_rate(s.guard, t, x, side, f) + shift
            }
        }
    }

    /// Counts a jump for the Zeno guard: more than `zeno_max_jumps` jumps within
    /// `zeno_window` seconds fail the run.
    pub fn note_jump(&mut self, t: f64, name: &str) -> Result<(), SimError> {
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

    /// Reports an event: the state before is `self.before` (callers set it), the mode before
    /// is `mode_before`, the sides after are `x_after` and the current mode.
    pub fn report(&mut self, t: f64, kind: EventKind, x_after: &[f64], mode_before: &M::Mode) {
        self.emit(t, kind, x_after, ModeBefore::Given(mode_before));
    }

    /// Hands the observer one event record; the state before is `self.before`, the sides
    /// after are `x_after` and the current mode.
    fn emit(&mut self, t: f64, kind: EventKind, x_after: &[f64], before: ModeBefore<'_, M::Mode>) {
        let mode_before = match before {
            ModeBefore::Given(m) => m,
            ModeBefore::Spare => self
                .spare_mode
                .as_ref()
                .expect("snapshot_spare made the copy"),
            ModeBefore::Current => &*self.mode,
        };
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

    /// A copy of the current mode (the "before" side of an event), made in the storage of
    /// the last one given back with [`Core::recycle_mode`].
    pub fn snapshot_mode(&mut self) -> M::Mode {
        match self.spare_mode.take() {
            Some(mut m) => {
                m.clone_from(self.mode);
                m
            }
            None => self.mode.clone(),
        }
    }

    /// Gives a mode copy back for the next [`Core::snapshot_mode`].
    pub fn recycle_mode(&mut self, m: M::Mode) {
        self.spare_mode = Some(m);
    }

    /// A copy of the current mode made in place in the spare storage, for an event whose
    /// "before" side nothing but [`Core::report_spare`] reads (a time event): no mode is moved
    /// in or out of it, which for a large mode is a memmove each way.
    pub fn snapshot_spare(&mut self) {
        match self.spare_mode.as_mut() {
            Some(m) => m.clone_from(self.mode),
            None => self.spare_mode = Some(self.mode.clone()),
        }
    }

    /// [`Core::report`] with the mode before the event in the spare storage
    /// ([`Core::snapshot_spare`]).
    pub fn report_spare(&mut self, t: f64, kind: EventKind, x_after: &[f64]) {
        self.emit(t, kind, x_after, ModeBefore::Spare);
    }

    /// Reports an event that leaves the mode as it is (the current mode on both sides; no
    /// copy of it is made).
    pub fn report_in_mode(&mut self, t: f64, kind: EventKind, x_after: &[f64]) {
        self.emit(t, kind, x_after, ModeBefore::Current);
    }

    /// Ends the run successfully at `(t, x)`.
    pub fn finish(&mut self, t: f64, x: &[f64], reason: EndReason) -> Result<Outcome, SimError> {
        let outcome = Outcome {
            t,
            reason,
            stats: self.stats,
        };
        self.obs.on_end(&outcome, x, self.mode);
        Ok(outcome)
    }
}
