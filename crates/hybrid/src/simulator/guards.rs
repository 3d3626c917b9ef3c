//! Guard bookkeeping at an instant: the active set of the current mode and sliding phase,
//! the guard values there, the arming of guards that sit on their surface, the next time
//! event.

use crate::error::SimError;
use crate::events::{Active, Slot};
use crate::model::{Direction, GuardKind, HybridModel};
use crate::observer::Observer;

use super::core::phase_rhs;
use super::engine::Engine;
use super::run_loop::Run;

impl<'a, M: HybridModel, O: Observer<M>, E: Engine<M>> Run<'a, M, O, E> {
    /// Rebuilds the active guard list for the current mode (and sliding phase; kept after a
    /// time event that changed no guard's specification, `Core::keep_active`) and evaluates
    /// the guards at `(t, x)`; queries the next time event; tells the propagator.
    pub(super) fn refresh(&mut self, t: f64, x: &[f64]) -> Result<(), SimError> {
        if !self.core.keep_active {
            self.rebuild_active();
        }
        let c = &mut self.core;
        let mut g = std::mem::take(&mut c.g_now);
        c.eval_all(t, x, &mut g);
        c.g_now = g;
        self.arm_zero_guards(t, x);
        let c = &mut self.core;
        // A time event scheduled at `t` itself is due now: a guard event was located on the
        // very instant the step would have landed on it, and the time event still has to run
        // (the loop lands on it at once). Right after a time event was handled, one at `t` is
        // the model not consuming it (against the contract of `next_time_event`): dropped, so
        // the run cannot loop on the same instant.
        let te = c.model.next_time_event(t, c.mode).unwrap_or(f64::INFINITY);
        c.next_time_event = if te > t || (!c.in_time_event && te == t) {
            te
        } else {
            f64::INFINITY
        };
        self.eng.refreshed(&mut self.core, t, x)
    }

    /// The active guard list of the current mode and sliding phase (model guards by index,
    /// then the sliding exits), with `model_guards` and the length of `g_now`.
    fn rebuild_active(&mut self) {
        let c = &mut self.core;
        c.active.clear();
        let sliding_guard = c.sliding.as_ref().map(|s| s.guard);
        for i in 0..c.model.guard_count() {
            if Some(i) == sliding_guard {
                continue;
            }
            if let Some(spec) = c.model.guard_spec(i, c.mode) {
                c.active.push(Active {
                    slot: Slot::Model(i),
                    direction: spec.direction,
                    kind: spec.kind,
                    name: spec.name,
                });
            }
        }
        if let Some(s) = &c.sliding {
            c.active.push(Active {
                slot: Slot::ExitPlus,
                direction: Direction::Rising,
                kind: GuardKind::Jump,
                name: s.name,
            });
            c.active.push(Active {
                slot: Slot::ExitMinus,
                direction: Direction::Falling,
                kind: GuardKind::Jump,
                name: s.name,
            });
        }
        let na = c.active.len();
        c.g_now.resize(na, 0.0);
        c.model_guards.clear();
        c.model_guards
            .extend(c.active.iter().filter_map(|a| match a.slot {
                Slot::Model(i) => Some(i),
                _ => None,
            }));
    }

    /// Decides whether a guard that sits on its surface at the start of a segment is armed.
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
        let c = &mut self.core;
        let mut flow_done = false;
        for j in 0..c.active.len() {
            let a = c.active[j];
            let Slot::Model(i) = a.slot else { continue };
            let fired = c
                .fired
                .iter()
                .find(|f| f.0 == i && c.fired_at == t)
                .copied();
            let on_surface = match fired {
                Some((_, g_event, _)) => c.g_now[j].abs() <= g_event.abs(),
                None => c.g_now[j] == 0.0,
            };
            if !on_surface {
                continue;
            }
            c.g_now[j] = 0.0;
            let sense = match a.direction {
                Direction::Rising => 1.0,
                Direction::Falling => -1.0,
                Direction::Either => continue,
            };
            if fired.is_some_and(|(_, _, fired_sense)| fired_sense == sense) {
                continue;
            }
            if !flow_done {
                let (model, mode, sliding) = (&*c.model, &*c.mode, c.sliding.as_ref());
                phase_rhs(model, mode, sliding, &mut c.fp, &mut c.fm, t, x, &mut c.xs);
                c.stats.rhs_evals += c.rhs_cost();
                flow_done = true;
            }
            let rate = c.model.guard_rate(i, t, x, c.mode, &c.xs);
            c.stats.guard_evals += 1;
            if a.direction.admits_rate(rate) {
                c.g_now[j] = -sense * f64::MIN_POSITIVE;
            }
        }
    }
}
