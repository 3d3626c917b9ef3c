//! What a run reports while it goes: accepted steps, events, the end.
//!
//! CSV writers, metrics and progress bars are observers. `()` is the observer that does
//! nothing.

use crate::dense::ContinuousExtension;
use crate::model::HybridModel;
use crate::simulator::Outcome;
use crate::sliding::SlidingState;

/// An accepted step (or segment), with its continuous extension, handed to
/// [`Observer::on_step`].
pub struct StepView<'a, M: HybridModel + ?Sized> {
    pub(crate) model: &'a M,
    pub(crate) dense: &'a dyn ContinuousExtension,
    pub(crate) t0: f64,
    pub(crate) t1: f64,
    pub(crate) mode: &'a M::Mode,
    pub(crate) sliding: Option<&'a SlidingState<M::Mode>>,
}

impl<'a, M: HybridModel + ?Sized> StepView<'a, M> {
    /// Start of the step (s).
    pub fn t0(&self) -> f64 {
        self.t0
    }

    /// End of the step (s); a step cut short at an event ends at the event.
    pub fn t1(&self) -> f64 {
        self.t1
    }

    /// The interpolated state at `t` in `[t0, t1]`.
    pub fn state_at(&self, t: f64, out: &mut [f64]) {
        self.dense.eval(t, out);
    }

    /// The step's continuous extension (the DP5 interpolant, or the exact solution of an
    /// affine segment); [`StepView::state_at`] evaluates it.
    pub fn dense(&self) -> &dyn ContinuousExtension {
        self.dense
    }

    /// Number of state components.
    pub fn dim(&self) -> usize {
        self.dense.dim()
    }

    /// The mode the step was taken in (during sliding: the mode on the guard's positive side).
    pub fn mode(&self) -> &M::Mode {
        self.mode
    }

    /// The model.
    pub fn model(&self) -> &M {
        self.model
    }

    /// During a sliding mode: the guard it slides on and the modes on the guard's positive
    /// and negative sides.
    pub fn sliding(&self) -> Option<(usize, &M::Mode, &M::Mode)> {
        self.sliding.map(|s| (s.guard, &s.plus, &s.minus))
    }

    /// During a sliding mode, the Filippov fraction `a(t, x)` at time `t` with state `x`: the
    /// weight of the positive side's vector field (for a thruster that is on where its guard is
    /// positive: the duty cycle). `None` outside sliding.
    pub fn sliding_fraction(&self, t: f64, x: &[f64]) -> Option<f64> {
        self.sliding.map(|s| s.fraction(self.model, t, x).0)
    }
}

/// What an event record is about.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EventKind {
    /// The reset map ran at the initial time ([`crate::Jump::Initial`]).
    Initial,
    /// Guard `guard` fired (of kind jump, kink or observe; terminal guards end the run).
    Guard {
        /// Guard index.
        guard: usize,
        /// Guard name.
        name: &'static str,
    },
    /// A scheduled time event was reached.
    Time,
    /// A sliding mode started on guard `guard` with Filippov fraction `fraction` (the weight of
    /// the guard's positive side).
    SlidingStart {
        /// Guard index.
        guard: usize,
        /// Guard name.
        name: &'static str,
        /// Filippov fraction at the start, in [0, 1].
        fraction: f64,
    },
    /// A sliding mode ended; the flow continues on the `positive` (or negative) side.
    SlidingEnd {
        /// Guard index.
        guard: usize,
        /// Guard name.
        name: &'static str,
        /// Filippov fraction at the end (near 1 when leaving to the positive side, near 0
        /// when leaving to the negative side).
        fraction: f64,
        /// Whether the flow leaves to the guard's positive side.
        positive: bool,
    },
    /// A terminal guard fired; the run ends here.
    Terminal {
        /// Guard index.
        guard: usize,
        /// Guard name.
        name: &'static str,
    },
}

/// One event, with the state and mode on both sides (for events that do not jump, the two
/// sides are equal).
pub struct EventRecord<'a, M: HybridModel + ?Sized> {
    /// Time of the event (s). For a guard, the right end of the final root bracket: the first
    /// representable instant at or past the crossing within the event tolerance.
    pub t: f64,
    /// What happened.
    pub kind: EventKind,
    /// State just before.
    pub x_before: &'a [f64],
    /// State just after.
    pub x_after: &'a [f64],
    /// Mode just before.
    pub mode_before: &'a M::Mode,
    /// Mode just after.
    pub mode_after: &'a M::Mode,
    /// The model.
    pub model: &'a M,
}

/// Receives what a run produces. Every method has a do-nothing default.
pub trait Observer<M: HybridModel + ?Sized> {
    /// An accepted step (possibly cut short at an event), with its interpolant.
    fn on_step(&mut self, _step: &StepView<'_, M>) {}
    /// An event, with both sides.
    fn on_event(&mut self, _event: &EventRecord<'_, M>) {}
    /// The run ended (successfully) with this outcome, in this state.
    fn on_end(&mut self, _outcome: &Outcome, _x: &[f64], _mode: &M::Mode) {}
    /// Whether the observer looks at steps at all; `false` lets the integrator skip building
    /// the interpolant where no guard needs it (default: `true`).
    fn wants_steps(&self) -> bool {
        true
    }
    /// Whether the observer wants the run to stop now (for instance on Ctrl-C); checked after
    /// every accepted step.
    fn should_stop(&self) -> bool {
        false
    }
}

impl<M: HybridModel + ?Sized> Observer<M> for () {
    fn wants_steps(&self) -> bool {
        false
    }
}

impl<M: HybridModel + ?Sized, A: Observer<M>, B: Observer<M>> Observer<M> for (A, B) {
    fn on_step(&mut self, step: &StepView<'_, M>) {
        self.0.on_step(step);
        self.1.on_step(step);
    }
    fn on_event(&mut self, event: &EventRecord<'_, M>) {
        self.0.on_event(event);
        self.1.on_event(event);
    }
    fn on_end(&mut self, outcome: &Outcome, x: &[f64], mode: &M::Mode) {
        self.0.on_end(outcome, x, mode);
        self.1.on_end(outcome, x, mode);
    }
    fn wants_steps(&self) -> bool {
        self.0.wants_steps() || self.1.wants_steps()
    }
    fn should_stop(&self) -> bool {
        self.0.should_stop() || self.1.should_stop()
    }
}

impl<M: HybridModel + ?Sized, O: Observer<M> + ?Sized> Observer<M> for &mut O {
    fn on_step(&mut self, step: &StepView<'_, M>) {
        (**self).on_step(step);
    }
    fn on_event(&mut self, event: &EventRecord<'_, M>) {
        (**self).on_event(event);
    }
    fn on_end(&mut self, outcome: &Outcome, x: &[f64], mode: &M::Mode) {
        (**self).on_end(outcome, x, mode);
    }
    fn wants_steps(&self) -> bool {
        (**self).wants_steps()
    }
    fn should_stop(&self) -> bool {
        (**self).should_stop()
    }
}
