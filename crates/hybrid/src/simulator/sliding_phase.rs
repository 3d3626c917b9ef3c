//! The Filippov sliding phase seen from the loop: its start after a jump, its revalidation
//! after later jumps, its end (see [`crate::sliding`] for the combination itself).

use crate::error::SimError;
use crate::model::{GuardKind, HybridModel, SlidingPolicy};
use crate::observer::{EventKind, Observer};
use crate::sliding::SlidingState;

use super::engine::Engine;
use super::run_loop::Run;

impl<'a, M: HybridModel, O: Observer<M>, E: Engine<M>> Run<'a, M, O, E> {
    /// After a jump on guard `i` crossing in direction `sigma` (+1 rising, -1 falling): if the
    /// new mode drives the state straight back across the surface and the old mode drove it
    /// in, the surface is sliding.
    pub(super) fn try_start_sliding(
        &mut self,
        i: usize,
        policy: SlidingPolicy,
        sigma: f64,
        mode_before: &M::Mode,
        t: f64,
        x: &[f64],
    ) -> Result<(), SimError> {
        if policy == SlidingPolicy::Never {
            return Ok(());
        }
        let Some(spec_after) = self.core.model.guard_spec(i, self.core.mode) else {
            return Ok(());
        };
        if spec_after.kind != GuardKind::Jump {
            return Ok(());
        }
        let g_after = self.core.model.guard(i, t, x, self.core.mode);
        self.core
            .model
            .flow(t, x, self.core.mode, &mut self.core.fp);
        let rate_after = self
            .core
            .model
            .guard_rate(i, t, x, self.core.mode, &self.core.fp);
        self.core.stats.rhs_evals += 1;
        self.core.stats.guard_evals += 2;
        if !(spec_after.direction.admits_rate(rate_after) && rate_after * sigma < 0.0) {
            return Ok(());
        }
        // Only where the re-crossing is imminent: the state sits on the surface.
        let horizon = 10.0 * self.core.cfg.event_tolerance(t);
        if g_after * sigma > 0.0 && g_after.abs() > rate_after.abs() * horizon {
            return Ok(());
        }
        self.core.model.flow(t, x, mode_before, &mut self.core.fm);
        let rate_before = self
            .core
            .model
            .guard_rate(i, t, x, mode_before, &self.core.fm);
        self.core.stats.rhs_evals += 1;
        self.core.stats.guard_evals += 1;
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
        let (after, before) = (self.core.mode.clone(), mode_before.clone());
        let (plus, minus) = if sigma > 0.0 {
            (after, before)
        } else {
            (before, after)
        };
        let (rate_plus, rate_minus) = if sigma > 0.0 {
            (rate_after, rate_before)
        } else {
            (rate_before, rate_after)
        };
        let rel = if self.eng.exits_exact() {
            0.0
        } else {
            self.core
                .cfg
                .rtol
                .values()
                .iter()
                .copied()
                .fold(0.0, f64::max)
        };
        let state = SlidingState {
            guard: i,
            name: spec_after.name,
            plus,
            minus,
            exit_margin: crate::sliding::exit_margin(rate_plus, rate_minus, rel),
        };
        let (a, _, _) = state.rates(
            &*self.core.model,
            t,
            x,
            &mut self.core.fp,
            &mut self.core.fm,
        );
        self.core.stats.rhs_evals += 2;
        let mode_prev = self.core.mode.clone();
        *self.core.mode = state.plus.clone();
        self.core.sliding = Some(state);
        self.core.stats.sliding_modes += 1;
        self.core.stats.events += 1;
        self.core.before.copy_from_slice(x);
        self.core.report(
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
    pub(super) fn revalidate_sliding(&mut self, t: f64, x: &[f64]) -> Result<(), SimError> {
        let Some(s) = self.core.sliding.as_ref() else {
            return Ok(());
        };
        let (_, rp, rm) = s.rates(
            &*self.core.model,
            t,
            x,
            &mut self.core.fp,
            &mut self.core.fm,
        );
        let g = self.core.model.guard(s.guard, t, x, &s.plus);
        self.core.stats.rhs_evals += 2;
        self.core.stats.guard_evals += 3;
        // "On the surface": less than a microsecond of travel away at the sides' rates.
        let near = g.abs() <= (rp.abs() + rm.abs()) * 1e-6;
        // Both sides still point into the surface, to within the exit margin.
        let (rp, rm) = (rp - s.exit_margin, rm + s.exit_margin);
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
    pub(super) fn end_sliding(
        &mut self,
        t: f64,
        x: &[f64],
        positive: bool,
    ) -> Result<(), SimError> {
        let s = self.core.sliding.take().expect("end_sliding while sliding");
        let (a, _, _) = s.rates(
            &*self.core.model,
            t,
            x,
            &mut self.core.fp,
            &mut self.core.fm,
        );
        self.core.stats.rhs_evals += 2;
        let mode_prev = self.core.mode.clone();
        *self.core.mode = if positive { s.plus } else { s.minus };
        self.core.stats.events += 1;
        self.core.stats.jumps += 1;
        self.core.before.copy_from_slice(x);
        self.core.report(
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
        self.eng.invalidate();
        self.core.note_jump(t, s.name)
    }
}
