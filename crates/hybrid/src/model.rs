//! The model side: what a hybrid system tells the integrator.

/// The direction in which a guard must cross zero to fire.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Fires when `g` goes from strictly negative to zero or positive.
    Rising,
    /// Fires when `g` goes from strictly positive to zero or negative.
    Falling,
    /// Fires on either crossing.
    Either,
}

impl Direction {
    /// Whether a change of the guard value from `left` to `right` is a crossing in this
    /// direction. A left value of exactly zero never counts: a guard that starts a step on its
    /// surface (for instance right after the jump it caused) is not armed until it leaves it.
    #[inline]
    pub fn crossed(self, left: f64, right: f64) -> bool {
        match self {
            Direction::Rising => left < 0.0 && right >= 0.0,
            Direction::Falling => left > 0.0 && right <= 0.0,
            Direction::Either => (left < 0.0 && right >= 0.0) || (left > 0.0 && right <= 0.0),
        }
    }

    /// Whether a guard moving at rate `rate` (units of g per second) moves in this direction.
    #[inline]
    pub fn admits_rate(self, rate: f64) -> bool {
        match self {
            Direction::Rising => rate > 0.0,
            Direction::Falling => rate < 0.0,
            Direction::Either => rate != 0.0,
        }
    }
}

/// What happens when a guard fires.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GuardKind {
    /// The reset map ([`HybridModel::jump`]) runs and may change the mode and the state.
    /// The first-same-as-last stage is dropped and the step size restarted. Jumps count
    /// towards Zeno detection and may start a sliding mode.
    Jump,
    /// A kink of the right-hand side (for instance of a quadrature's integrand `max(P, 0)`):
    /// the step ends exactly there and the reset map runs so that the model can switch the
    /// branch of its integrand held in the mode; the state must not change. No sliding check,
    /// no Zeno count.
    Kink,
    /// A kink of the integrands of the quadratures only (the components from
    /// [`HybridModel::quadrature_start`] on): the reset map runs at the crossing so that the
    /// model can switch the branch held in the mode, but the step is **not** cut, because the
    /// flow of every other component is the same on both sides. The quadratures get, over
    /// the rest of the step, the difference between the new and the old branch's integrand,
    /// integrated by 3-point Gauss–Legendre quadrature on the step's interpolant; several
    /// such kinks may fall in one step. The reset map must change neither the state nor
    /// anything the flow of the components before `quadrature_start`, a guard or a time event
    /// reads. Cutting the step there instead ([`GuardKind::Kink`]) restarts the step-size
    /// sequence at every kink and costs accuracy in the state for nothing. While sliding, it
    /// behaves as [`GuardKind::Kink`]. No sliding check, no Zeno count.
    QuadratureKink,
    /// Located and reported to the observer only; the step is not cut.
    Observe,
    /// The run stops at the crossing ([`crate::EndReason::Terminal`]).
    Terminal,
}

/// What the integrator does when a guard's surface turns out to be sliding
/// (both neighbouring vector fields point into it).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum SlidingPolicy {
    /// Continue on the surface with the Filippov convex combination (default).
    #[default]
    Filippov,
    /// Stop with [`crate::SimError::SlidingNotAllowed`] naming the surface and time.
    Error,
    /// Never treat the surface as sliding: an immediate re-crossing is an ordinary event.
    /// For guards whose jump does not switch the flow back at once (a valve with a minimum
    /// on-time holds its force whatever the command does), so there is no chattering to
    /// regularise; the Zeno guard still applies.
    Never,
}

/// How one guard behaves in the current mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuardSpec {
    /// A short name used in diagnostics and event records (for example `"thruster1_on"`).
    pub name: &'static str,
    /// The crossing direction that fires the guard.
    pub direction: Direction,
    /// What firing does.
    pub kind: GuardKind,
    /// What to do if the surface turns out to be sliding (only meaningful for [`GuardKind::Jump`]).
    pub sliding: SlidingPolicy,
}

impl GuardSpec {
    /// A guard with the default sliding policy ([`SlidingPolicy::Filippov`]).
    pub const fn new(name: &'static str, direction: Direction, kind: GuardKind) -> Self {
        Self {
            name,
            direction,
            kind,
            sliding: SlidingPolicy::Filippov,
        }
    }

    /// The same guard with another sliding policy.
    pub const fn with_sliding(mut self, sliding: SlidingPolicy) -> Self {
        self.sliding = sliding;
        self
    }
}

/// Why the reset map is called.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Jump {
    /// Once, at the initial time, before the first step: the model may make its mode
    /// consistent with the initial state (for instance decide which thrusters are on).
    Initial,
    /// Guard `i` crossed zero in its declared direction.
    Guard(usize),
    /// The time event the model scheduled ([`HybridModel::next_time_event`]) is reached.
    Time,
}

/// What the model asks for after a jump.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JumpAction {
    /// Carry on integrating.
    Continue,
    /// Stop the run here ([`crate::EndReason::Stopped`]).
    Stop,
}

/// A hybrid dynamical system: a continuous flow per discrete mode, guards, a reset map and
/// time events.
///
/// The state `x` is a flat slice of `dim()` components; integrals the model wants computed
/// exactly (fuel, energy) ride along as extra components whose flow is their integrand.
pub trait HybridModel {
    /// The discrete state: which branch of the flow is active, plus any data the reset map
    /// needs (held commands, pending delayed switchings, random-number streams).
    type Mode: Clone + std::fmt::Debug;

    /// Number of continuous state components.
    fn dim(&self) -> usize;

    /// Index of the first quadrature component: components `quadrature_start()..dim()` are
    /// integrals the model accumulates (their flow is an integrand that no flow, guard or time
    /// event reads back). Only [`GuardKind::QuadratureKink`] uses it. The default, `dim()`,
    /// declares none.
    fn quadrature_start(&self) -> usize {
        self.dim()
    }

    /// The flow `dx = f(t, x, mode)`. Must be smooth in `t` and `x` within one mode.
    fn flow(&self, t: f64, x: &[f64], mode: &Self::Mode, dx: &mut [f64]);

    /// Number of guards (active or not). Guard indices are stable across modes.
    fn guard_count(&self) -> usize {
        0
    }

    /// The behaviour of guard `i` in `mode`, or `None` where it is inactive in that mode.
    fn guard_spec(&self, _i: usize, _mode: &Self::Mode) -> Option<GuardSpec> {
        None
    }

    /// Whether every guard's specification ([`HybridModel::guard_spec`]: active or not, name,
    /// direction, kind, sliding policy) is the same in `after` as in `before`, the modes just
    /// before and after a time event's reset map. Where it is, the integrator keeps its list
    /// of active guards instead of asking [`HybridModel::guard_spec`] for each guard again (a
    /// sampled controller's samples usually change held values only). Must not return `true`
    /// where any specification differs; the default, `false`, always asks.
    fn guard_specs_unchanged(&self, _before: &Self::Mode, _after: &Self::Mode) -> bool {
        false
    }

    /// The value of guard `i` (the event function `g_i(t, x, mode)`).
    fn guard(&self, _i: usize, _t: f64, _x: &[f64], _mode: &Self::Mode) -> f64 {
        0.0
    }

    /// The values of the guards `which` at one point, into `out` (same length). The integrator
    /// samples every active guard at several points of each step through this one call; the
    /// default calls [`HybridModel::guard`] for each, so override it where the guards share
    /// work (a controller output several guards depend on).
    fn guards(&self, which: &[usize], t: f64, x: &[f64], mode: &Self::Mode, out: &mut [f64]) {
        for (o, &i) in out.iter_mut().zip(which) {
            *o = self.guard(i, t, x, mode);
        }
    }

    /// The rate of change of guard `i` along the velocity `dx` (`dg/dt = dg/dt|_x + grad g . dx`),
    /// used for sliding-mode detection and the Filippov combination.
    ///
    /// The default is a central finite difference along `(1, dx)`, exact for guards affine in
    /// `t` and `x` up to rounding; override it with the exact expression where the guard is
    /// known in closed form (sliding is then exact to rounding).
    fn guard_rate(&self, i: usize, t: f64, x: &[f64], mode: &Self::Mode, dx: &[f64]) -> f64 {
        let delta = 1e-6 * (1.0 + t.abs());
        let mut xp: Vec<f64> = x.iter().zip(dx).map(|(a, b)| a + delta * b).collect();
        let gp = self.guard(i, t + delta, &xp, mode);
        for ((p, a), b) in xp.iter_mut().zip(x).zip(dx) {
            *p = a - delta * b;
        }
        let gm = self.guard(i, t - delta, &xp, mode);
        (gp - gm) / (2.0 * delta)
    }

    /// The reset map. `cause` says which guard fired (or that a time event or the initial
    /// instant is reached); the model may change `mode` and, for [`GuardKind::Jump`] and time
    /// events, `x`.
    fn jump(&mut self, cause: Jump, t: f64, x: &mut [f64], mode: &mut Self::Mode) -> JumpAction;

    /// The earliest pending time event at or after `t`, given `mode`, or `None`. The stepper
    /// lands on it exactly (no root finding) and calls [`HybridModel::jump`] with
    /// [`Jump::Time`]. Queried again after every jump, so a reset may reschedule. An event at
    /// `t` itself is due now (a guard event can land on the very instant of a scheduled one);
    /// after `jump(Time)` at `t` the model must return a later time (one still at `t` is
    /// dropped, so a model that does not consume its event cannot stall the run).
    fn next_time_event(&self, _t: f64, _mode: &Self::Mode) -> Option<f64> {
        None
    }
}
