//! What distinguishes one propagator from another inside the one event loop.
//!
//! The loop ([`super::run_loop`]) owns guards, time events, sliding, Zeno detection,
//! quadrature-kink pieces and the observer; a propagator only says how a segment of the flow
//! is advanced (attempt, accept, step size), how its continuous extension is evaluated, and
//! how crossings of the active guards are bracketed on it. Two propagators exist: the adaptive
//! Dormand–Prince 5(4) stepper ([`super::dp5::Dp5`]: guards sampled on the interpolant and
//! refined by Illinois) and the exact propagator of affine segments
//! ([`crate::exact::Exact`]: `expm(M s)` and certified root isolation).

use crate::error::SimError;
use crate::model::HybridModel;
use crate::observer::Observer;

use super::core::Core;

/// An accepted segment `[t, t1]` of the current phase.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Segment {
    /// Its end (s).
    pub t1: f64,
    /// Whether it ends on the stop the loop asked for (a time event or the end).
    pub landing: bool,
}

/// A segment propagator (see the module documentation).
pub(crate) trait Engine<M: HybridModel> {
    /// The mode, the sliding phase or the state changed at `(t, x)` and the guards were just
    /// refreshed there: the next segment starts at `(t, x)`.
    fn refreshed<O: Observer<M>>(
        &mut self,
        core: &mut Core<'_, M, O>,
        t: f64,
        x: &[f64],
    ) -> Result<(), SimError>;

    /// The state jumped (or the field changed): nothing carries over from the last segment.
    fn invalidate(&mut self);

    /// Whether sliding exits are certified crossings of the exact flow (no margin for the
    /// engine's error, [`crate::sliding::SlidingState::exit_margin`]).
    fn exits_exact(&self) -> bool {
        false
    }

    /// After a jump group: the step-size history is forgotten.
    fn forget_history(&mut self);

    /// Prepares a fresh start at `(t, x)` after a jump group or a time event landed without
    /// a segment (a new initial step size).
    fn restart<O: Observer<M>>(
        &mut self,
        core: &mut Core<'_, M, O>,
        t: f64,
        x: &[f64],
        t_end: f64,
    ) -> Result<(), SimError>;

    /// Propagates one accepted segment from `(t, x)`, ending at or before `t_stop`.
    fn advance<O: Observer<M>>(
        &mut self,
        core: &mut Core<'_, M, O>,
        t: f64,
        x: &[f64],
        t_stop: f64,
    ) -> Result<Segment, SimError>;

    /// Brackets the crossings of every active slot on `[t0, t1]` of the current segment
    /// (starting from the values `core.g_now` at `t0`) into `core.crossings`: the first of
    /// each slot, every one of an observe guard.
    fn locate<O: Observer<M>>(
        &mut self,
        core: &mut Core<'_, M, O>,
        t0: f64,
        t1: f64,
    ) -> Result<(), SimError>;

    /// The state at `t` on the current segment into `out` (what observers and observe events
    /// see).
    fn state_at<O: Observer<M>>(&mut self, core: &mut Core<'_, M, O>, t: f64, out: &mut [f64]);

    /// The segment is cut at `t`: `x` becomes the state there (quadratures included).
    fn cut<O: Observer<M>>(&mut self, core: &mut Core<'_, M, O>, t: f64, x: &mut [f64]);

    /// The segment is accepted to its end `t1`: `x` becomes the state there and `core.g_now`
    /// the active slots' values there.
    fn accept<O: Observer<M>>(&mut self, core: &mut Core<'_, M, O>, t1: f64, x: &mut [f64]);

    /// A group of quadrature kinks at `t` inside the segment: `xq` becomes the state there
    /// with the quadratures of the piece before closed; the segment goes on past `t`.
    fn kink<O: Observer<M>>(&mut self, core: &mut Core<'_, M, O>, t: f64, xq: &mut [f64]);

    /// The run ends inside the segment after a quadrature kink: its pieces are dropped.
    fn abandon_kinks(&mut self);

    /// Reports the piece `[t0, t1]` of the segment to the observer.
    fn on_step<O: Observer<M>>(&mut self, core: &mut Core<'_, M, O>, t0: f64, t1: f64);
}
