//! The sub-ulp lag of a guard event, and the first-order correction that puts the jump at
//! the root instead of at the float reported for it.
//!
//! An event is reported at the first float `t_e` at or after the root `t*` of its guard
//! (`isolate.rs`), so every jump is applied late by `delta = t_e - t* in [0, ulp(t_e))`
//! (plus what settling on the model's guard adds), and by `delta / 2` on average: always in
//! the same direction. A closed loop integrates such lags: on the paper sine every thruster
//! pulse fired a fraction of an ulp late, and by t = 132 s the switchings were 1.2e-11 s
//! behind a replay in double-double arithmetic (of which about 1e-11 s vanished when the
//! replay, too, applied its jumps at the floats above its roots).
//!
//! The lag itself is known far better than to an ulp: `delta = g(t_e) / g'(t_e)` on the
//! chunk's polynomial. Where a jump leaves the plant state unchanged (a valve switching, the
//! start or end of a sliding phase), the state at `t_e` of a jump at `t*` is, to first order
//! in `delta` (the second order is below `(|M| delta)^2`, about 1e-28 relative here),
//!
//! ```text
//! z(t_e) = z_old(t_e) + delta (M_new - M_old) z(t_e)
//! ```
//!
//! (`z_old` the state propagated on the old mode's `z' = M_old z`). That is what the engine
//! starts the new segment from. Jumps that change the plant state (a reflection) are applied
//! at `t_e` as they are; so are events whose guard has a noise band.
//!
//! A time event scheduled from an event (`AffineModel::time_event_origin`: the end of a
//! minimum on-time, `t_on + tau`) is due `offset` after that event's root, not after the
//! float `t_on`: its lag is `t - (t_on - delta_on + tau)`, computed exactly from the
//! rounding of `t_on + tau` (two-sum) and the lag `delta_on` applied at `t_on`, and of either
//! sign. The pulse then lasts `tau` to first order in the lags, not `tau` plus an ulp of
//! `t_on`.

use crate::affine::AffineModel;
use crate::simulator::Core;

use super::propagator::Sparse;
use super::Exact;

/// How many applied lags are remembered for the time events scheduled from them.
const HISTORY: usize = 32;

/// The lags of the latest scan's crossings and the state of the latest cut.
#[derive(Debug, Clone, Default)]
pub(crate) struct Lags {
    /// `(t_e, delta)` (s, s) of each crossing the latest `locate` found.
    found: Vec<(f64, f64)>,
    /// Time (s) and plant state of the latest cut (the state the loop's jump is given).
    cut_t: f64,
    cut_x: Vec<f64>,
    /// `M_old z` at the segment start being corrected (units of z per s).
    f_old: Vec<f64>,
    f_new: Vec<f64>,
    /// `(t, delta)` of the latest applied lags, newest last.
    history: Vec<(f64, f64)>,
}

impl Lags {
    /// Forgets the crossings of the previous scan.
    pub fn clear(&mut self) {
        self.found.clear();
    }

    /// Records a crossing reported at `t` (s) whose polynomial root was reported at
    /// `t_root <= t` and lies `lag` seconds before `t_root` (`g / g'` there, trusted to
    /// `noise` s). The lag kept is `t - t_root` plus that estimate where it lies within the
    /// float spacing below `t_root` and is trusted to a quarter of it, and plus half the
    /// spacing otherwise: the root is then anywhere in it, and half is the lag's mean (the
    /// estimate's rounding would add more than it removes).
    pub fn push(&mut self, t: f64, t_root: f64, (lag, noise): (f64, f64)) {
        let spacing = t_root.abs() - t_root.abs().next_down();
        let lag = if (0.0..=spacing).contains(&lag) && noise <= 0.25 * spacing {
            lag
        } else {
            0.5 * spacing
        };
        self.found.push((t, t - t_root + lag));
    }

    /// Records the landing on a time event at `t` (plant state `x`) scheduled as
    /// `origin + offset`.
    pub fn time_event(&mut self, t: f64, (origin, offset): (f64, f64), x: &[f64]) {
        // origin + offset = sum + err exactly (Knuth's two-sum).
        let sum = origin + offset;
        let bb = sum - origin;
        let err = (origin - (sum - bb)) + (offset - bb);
        let origin_lag = self
            .history
            .iter()
            .rev()
            .find(|h| h.0 == origin)
            .map_or(0.0, |h| h.1);
        self.found.push((t, (t - sum) - err + origin_lag));
        self.cut(t, x);
    }

    /// Records the cut at `t` with plant state `x`.
    pub fn cut(&mut self, t: f64, x: &[f64]) {
        self.cut_t = t;
        self.cut_x.clear();
        self.cut_x.extend_from_slice(x);
    }

    /// The lag (s) to correct a segment start at `t` with plant state `x` by: that of the one
    /// crossing found at `t`, if the state is the cut's there (the jump left it unchanged);
    /// zero otherwise (several crossings at `t`, a time event, a jump that changed the state).
    pub fn at(&self, t: f64, x: &[f64]) -> f64 {
        let mut at_t = self.found.iter().filter(|f| f.0 == t);
        match (at_t.next(), at_t.next()) {
            (Some(&(_, lag)), None) if self.cut_t == t && self.cut_x == x => lag,
            _ => 0.0,
        }
    }

    /// Before the new phase is selected: `M_old z` of the lifted start `z`.
    pub fn before(&mut self, old: &Sparse, z: &[f64]) {
        self.f_old.resize(z.len(), 0.0);
        old.mat_vec(z, &mut self.f_old);
    }

    /// `z[..q] += lag (M_new z - M_old z)[..q]`: the jump moved back to its root (at `t`).
    pub fn correct(&mut self, (t, lag): (f64, f64), new: &Sparse, z: &mut [f64], q: usize) {
        if self.history.len() >= HISTORY {
            self.history.remove(0);
        }
        self.history.push((t, lag));
        self.f_new.resize(z.len(), 0.0);
        new.mat_vec(z, &mut self.f_new);
        for ((zi, a), b) in z[..q].iter_mut().zip(&self.f_new).zip(&self.f_old) {
            *zi += lag * (a - b);
        }
    }
}

impl Exact {
    /// At a segment start `(t, x)`, after the lift: the lag to correct it by (`Lags::at`),
    /// with `M_old z` kept for [`Lags::correct`].
    pub(super) fn lag_at_start(&mut self, t: f64, x: &[f64]) -> f64 {
        let lag = self.lags.at(t, &x[..self.q]);
        if lag != 0.0 {
            self.lags
                .before(&self.phases.list[self.cur].sparse, &self.z_a);
        }
        lag
    }

    /// A chunk accepted at `t1` with state `x`: a time event due there that the model
    /// scheduled from an earlier event is recorded ([`Lags::time_event`]).
    pub(super) fn lag_landing<M: AffineModel, O>(
        &mut self,
        core: &Core<'_, M, O>,
        t1: f64,
        x: &[f64],
    ) {
        if let Some(o) = core.model.time_event_origin(t1, core.mode) {
            self.lags.time_event(t1, o, &x[..self.q]);
        }
    }
}
