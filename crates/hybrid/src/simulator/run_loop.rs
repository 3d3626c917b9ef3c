//! The one event loop both propagators run in: advance a segment, bracket the guard
//! crossings on it, cut it at the earliest event (or go on past quadrature kinks), apply the
//! reset map, land on time events exactly.

use crate::error::SimError;
use crate::events::Crossing;
use crate::model::{GuardKind, HybridModel, Jump, JumpAction};
use crate::observer::{EventKind, Observer};
use crate::simulator::{EndReason, Outcome};

use super::core::Core;
use super::engine::Engine;

/// One run: the shared state and the propagator.
pub(crate) struct Run<'a, M: HybridModel, O, E> {
    pub core: Core<'a, M, O>,
    pub eng: E,
}

impl<'a, M: HybridModel, O: Observer<M>, E: Engine<M>> Run<'a, M, O, E> {
    pub fn integrate(&mut self, t0: f64, x: &mut [f64], t_end: f64) -> Result<Outcome, SimError> {
        let mut t = t0;
        // The initial jump: the model makes its mode consistent with the initial state.
        let c = &mut self.core;
        let mode_before = c.mode.clone();
        c.before.copy_from_slice(x);
        let action = c.model.jump(Jump::Initial, t, x, c.mode);
        c.report(t, EventKind::Initial, x, &mode_before);
        if action == JumpAction::Stop {
            return self.core.finish(t, x, EndReason::Stopped);
        }
        self.refresh(t, x)?;
        self.eng.restart(&mut self.core, t, x, t_end)?;

        loop {
            if t >= t_end {
                return self.core.finish(t, x, EndReason::ReachedEnd);
            }
            let t_stop = t_end.min(self.core.next_time_event);
            let tiny = 4.0 * f64::EPSILON * t.abs().max(1.0);
            if t_stop - t <= tiny {
                // Nothing left to integrate before the stop: land on it without a step. The
                // state does not move, so guards that fired at `t` are still the ones that
                // just fired there (on their surface, disarmed; without this, a time event an
                // ulp after a reflection re-armed an `Either` guard, which fired again).
                if self.core.fired_at == t {
                    self.core.fired_at = t_stop;
                }
                t = t_stop;
                if t >= t_end {
                    return self.core.finish(t, x, EndReason::ReachedEnd);
                }
                if let Some(o) = self.time_event(t, x)? {
                    return Ok(o);
                }
                self.eng.restart(&mut self.core, t, x, t_end)?;
                continue;
            }
            let seg = self.eng.advance(&mut self.core, t, x, t_stop)?;
            let t1 = seg.t1;
            // Guard crossings on the segment; quadrature kinks are handled inside it, which
            // goes on from each of them.
            let mut t_lo = t;
            let cut = loop {
                if self.core.active.is_empty() || t_lo >= t1 {
                    break None;
                }
                self.eng.locate(&mut self.core, t_lo, t1)?;
                match self.cut_time() {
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
                    self.eng.cut(&mut self.core, t_star, x);
                    self.eng.on_step(&mut self.core, t_lo, t_star);
                    self.report_observes(t_star);
                    t = t_star;
                    match self.handle_group(t, x)? {
                        Some(outcome) => return Ok(outcome),
                        None => self.eng.restart(&mut self.core, t, x, t_end)?,
                    }
                }
                None => {
                    self.eng.accept(&mut self.core, t1, x);
                    self.eng.on_step(&mut self.core, t_lo, t1);
                    self.report_observes(f64::INFINITY);
                    t = t1;
                    if self.core.obs.should_stop() {
                        return self.core.finish(t, x, EndReason::Interrupted);
                    }
                    if seg.landing && t_stop == self.core.next_time_event && t < t_end {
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

    /// The time at which the segment must be cut: the latest located time among the cutting
    /// events within tolerance of the earliest one, or `None`.
    fn cut_time(&self) -> Option<f64> {
        let c = &self.core;
        let earliest = c
            .crossings
            .iter()
            .filter(|x| c.active[x.active].kind != GuardKind::Observe)
            .map(|x| x.t)
            .fold(f64::INFINITY, f64::min);
        if !earliest.is_finite() {
            return None;
        }
        let tol = c.cfg.event_tolerance(earliest);
        Some(
            c.crossings
                .iter()
                .filter(|x| c.active[x.active].kind != GuardKind::Observe && x.t <= earliest + tol)
                .map(|x| x.t)
                .fold(earliest, f64::max),
        )
    }

    /// Reports the observe-kind crossings located before `until` (the cut), in time order.
    /// A crossing located within the event tolerance after the cut belongs to the same
    /// instant, as in the cut group itself: it is reported at the cut (the next segment starts
    /// past it and would not see it again).
    fn report_observes(&mut self, until: f64) {
        let tol = if until.is_finite() {
            self.core.cfg.event_tolerance(until)
        } else {
            0.0
        };
        let c = &mut self.core;
        let mut found = std::mem::take(&mut c.observes);
        found.clear();
        found.extend(
            c.crossings
                .iter()
                .copied()
                .filter(|x| c.active[x.active].kind == GuardKind::Observe && x.t <= until + tol)
                .map(|x| Crossing {
                    t: x.t.min(until),
                    ..x
                }),
        );
        if !found.is_empty() {
            found.sort_by(|a, b| a.t.total_cmp(&b.t));
            let mut xe = std::mem::take(&mut self.core.x_observe);
            for x in &found {
                let a = self.core.active[x.active];
                if let crate::events::Slot::Model(i) = a.slot {
                    self.eng.state_at(&mut self.core, x.t, &mut xe);
                    self.core.before.copy_from_slice(&xe);
                    self.core.stats.events += 1;
                    self.core.report_in_mode(
                        x.t,
                        EventKind::Guard {
                            guard: i,
                            name: a.name,
                        },
                        &xe,
                    );
                }
            }
            self.core.x_observe = xe;
        }
        self.core.observes = found;
    }

    /// Whether the cutting events at `t` (those `handle_group` would take) are all quadrature
    /// kinks, so that the segment goes on past them (never while sliding).
    fn quadrature_only(&self, t: f64) -> bool {
        if self.core.sliding.is_some() {
            return false;
        }
        self.core
            .crossings
            .iter()
            .filter(|c| self.in_group(c, t))
            .all(|c| self.core.active[c.active].kind == GuardKind::QuadratureKink)
    }

    /// Whether crossing `c` belongs to the group of cutting events at `t`: not an observe
    /// guard, and located within the event tolerance of `t`.
    pub(super) fn in_group(&self, c: &Crossing, t: f64) -> bool {
        self.core.active[c.active].kind != GuardKind::Observe
            && c.t <= t + self.core.cfg.event_tolerance(t)
    }

    /// Handles a group of quadrature kinks at `t` inside the segment that began at `t_lo`: the
    /// piece before is reported and closed, the reset map runs on the state at `t`
    /// (quadratures closed), and the guards are refreshed there. `x` still holds the
    /// segment's start; it gets the state at `t` only if the run ends here.
    fn quadrature_kink(
        &mut self,
        t_lo: f64,
        t: f64,
        x: &mut [f64],
    ) -> Result<Option<Outcome>, SimError> {
        let mut xq = std::mem::take(&mut self.core.x_kink);
        self.eng.kink(&mut self.core, t, &mut xq);
        self.eng.on_step(&mut self.core, t_lo, t);
        self.report_observes(t);
        let result = self.handle_group(t, &mut xq);
        if !matches!(result, Ok(None)) {
            self.eng.abandon_kinks();
            x.copy_from_slice(&xq);
        }
        self.core.x_kink = xq;
        result
    }
}
