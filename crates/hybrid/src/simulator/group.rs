//! What happens at an event instant: the group of cutting events in a fixed order, the
//! reset maps (on both sides while sliding), and scheduled time events.

use crate::error::SimError;
use crate::events::Slot;
use crate::model::{GuardKind, HybridModel, Jump, JumpAction};
use crate::observer::{EventKind, Observer};
use crate::simulator::{EndReason, Outcome};

use super::engine::Engine;
use super::run_loop::Run;

impl<'a, M: HybridModel, O: Observer<M>, E: Engine<M>> Run<'a, M, O, E> {
    /// Handles the cutting events at `t` (state `x` already set), in a fixed order: model
    /// guards by index, then sliding exits. Returns an outcome if the run ends here.
    pub(super) fn handle_group(
        &mut self,
        t: f64,
        x: &mut [f64],
    ) -> Result<Option<Outcome>, SimError> {
        let mut group = std::mem::take(&mut self.core.group);
        group.clear();
        group.extend(
            self.core
                .crossings
                .iter()
                .filter(|c| self.in_group(c, t))
                .map(|c| {
                    let a = self.core.active[c.active];
                    (a.slot, a.kind, a.name, c.g_before)
                }),
        );
        group.sort_by_key(|g| g.0);
        // Guards that fired at this instant stay known until time moves on (a time event at
        // the same instant must not re-arm them).
        if self.core.fired_at != t {
            self.core.fired.clear();
            self.core.fired_at = t;
        }
        let mut restart = false;
        for &(slot, kind, name, g_before) in &group {
            match slot {
                Slot::Model(i) => {
                    let c = &mut self.core;
                    // A guard of the group may have become inactive through an earlier jump.
                    let Some(spec) = c.model.guard_spec(i, c.mode) else {
                        continue;
                    };
                    c.stats.events += 1;
                    match kind {
                        GuardKind::Terminal => {
                            c.before.copy_from_slice(x);
                            c.report_in_mode(t, EventKind::Terminal { guard: i, name }, x);
                            return c
                                .finish(t, x, EndReason::Terminal { guard: i, name })
                                .map(Some);
                        }
                        GuardKind::Kink | GuardKind::QuadratureKink | GuardKind::Jump => {
                            let mode_before = c.snapshot_mode();
                            c.before.copy_from_slice(x);
                            let g_event = c.model.guard(i, t, x, c.mode);
                            c.stats.guard_evals += 1;
                            let sense = if g_before < 0.0 { 1.0 } else { -1.0 };
                            c.fired.push((i, g_event, sense));
                            let action = self.apply_jump(Jump::Guard(i), t, x);
                            let c = &mut self.core;
                            c.report(t, EventKind::Guard { guard: i, name }, x, &mode_before);
                            if kind == GuardKind::Jump {
                                c.stats.jumps += 1;
                                c.note_jump(t, name)?;
                                restart = true;
                            }
                            if action == JumpAction::Stop {
                                return c.finish(t, x, EndReason::Stopped).map(Some);
                            }
                            self.eng.invalidate();
                            if kind == GuardKind::Jump && self.core.sliding.is_none() {
                                let sigma = if g_before < 0.0 { 1.0 } else { -1.0 };
                                self.try_start_sliding(i, spec.sliding, sigma, &mode_before, t, x)?;
                            } else if self.core.sliding.is_some() {
                                self.revalidate_sliding(t, x)?;
                            }
                            self.core.recycle_mode(mode_before);
                        }
                        GuardKind::Observe => unreachable!("observe guards are not in the group"),
                    }
                }
                Slot::ExitPlus | Slot::ExitMinus => {
                    if self.core.sliding.is_some() {
                        self.end_sliding(t, x, slot == Slot::ExitPlus)?;
                        restart = true;
                    }
                }
            }
        }
        self.core.group = group;
        self.eng.invalidate();
        if restart {
            self.eng.forget_history();
        }
        self.refresh(t, x)?;
        Ok(None)
    }

    /// Runs the reset map; during sliding, on both side modes (the state change of the
    /// positive side's application is kept).
    fn apply_jump(&mut self, cause: Jump, t: f64, x: &mut [f64]) -> JumpAction {
        let c = &mut self.core;
        let action = c.model.jump(cause, t, x, c.mode);
        if let Some(s) = c.sliding.as_mut() {
            s.plus.clone_from(c.mode);
            c.x_minus.copy_from_slice(&c.before);
            c.model.jump(cause, t, &mut c.x_minus, &mut s.minus);
        }
        action
    }

    /// A scheduled time event at `t`.
    pub(super) fn time_event(
        &mut self,
        t: f64,
        x: &mut [f64],
    ) -> Result<Option<Outcome>, SimError> {
        self.core.snapshot_spare();
        self.core.before.copy_from_slice(x);
        let was_sliding = self.core.sliding.is_some();
        let action = self.apply_jump(Jump::Time, t, x);
        let c = &mut self.core;
        c.stats.events += 1;
        c.stats.jumps += 1;
        c.report_spare(t, EventKind::Time, x);
        c.note_jump(t, "time event")?;
        if action == JumpAction::Stop {
            return c.finish(t, x, EndReason::Stopped).map(Some);
        }
        if self.core.sliding.is_some() {
            self.revalidate_sliding(t, x)?;
        }
        self.eng.invalidate();
        // The active list is the one of the mode before (every mode change is followed by a
        // refresh); it stays if the model says no specification changed, outside sliding.
        let c = &mut self.core;
        c.keep_active = !was_sliding
            && c.sliding.is_none()
            && c.spare_mode
                .as_ref()
                .is_some_and(|before| c.model.guard_specs_unchanged(before, c.mode));
        c.in_time_event = true;
        let refreshed = self.refresh(t, x);
        self.core.in_time_event = false;
        self.core.keep_active = false;
        refreshed?;
        Ok(None)
    }
}
