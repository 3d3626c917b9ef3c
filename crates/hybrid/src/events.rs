//! Guard bookkeeping inside a run: the active set, sampling a step's interpolant, and
//! bracketing each crossing.

use crate::model::{Direction, GuardKind};

/// Which function an active slot evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Slot {
    /// Guard `i` of the model.
    Model(usize),
    /// During sliding: the rate `g'+` along the positive side's field, rising through zero.
    ExitPlus,
    /// During sliding: the rate `g'-` along the negative side's field, falling through zero.
    ExitMinus,
}

/// A guard that is active in the current mode.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Active {
    pub slot: Slot,
    pub direction: Direction,
    pub kind: GuardKind,
    pub name: &'static str,
}

/// A located crossing of an active slot.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Crossing {
    /// Index into the active list.
    pub active: usize,
    /// Right end of the final bracket (s): at or past the crossing.
    pub t: f64,
    /// Guard value just before the crossing (its sign gives the crossing direction).
    pub g_before: f64,
}

/// Sample times of a step `[t0, t1]` with `m` interior points: `t0 + h k / (m + 1)` for
/// `k = 1..=m`, then exactly `t1`.
pub(crate) fn sample_time(t0: f64, t1: f64, m: usize, k: usize) -> f64 {
    if k == m + 1 {
        t1
    } else {
        t0 + (t1 - t0) * (k as f64) / ((m + 1) as f64)
    }
}

/// Given guard values at the step's sample points (`values[k * na + j]` for sample `k` in
/// `0..=m+1`, active slot `j`), the first subinterval of each slot with a crossing in its
/// direction (every such subinterval for observe guards): `(slot, k)` meaning `[k-1, k]`.
pub(crate) fn sign_changes(
    active: &[Active],
    values: &[f64],
    m: usize,
    done: &mut Vec<bool>,
    out: &mut Vec<(usize, usize)>,
) {
    let na = active.len();
    out.clear();
    done.clear();
    done.resize(na, false);
    // Row by row (one row per sample point), so the inner loop runs over contiguous values;
    // a slot that is not an observe guard keeps only its first crossing.
    for k in 1..=m + 1 {
        let left = &values[(k - 1) * na..k * na];
        let right = &values[k * na..(k + 1) * na];
        for (j, (((a, &l), &r), d)) in active
            .iter()
            .zip(left)
            .zip(right)
            .zip(done.iter_mut())
            .enumerate()
        {
            // Fast path: no change of sign class (negative, zero, positive), no crossing.
            if *d || ((l > 0.0) == (r > 0.0) && (l < 0.0) == (r < 0.0)) {
                continue;
            }
            if a.direction.crossed(l, r) {
                out.push((j, k));
                *d = a.kind != GuardKind::Observe;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_two_crossings_of_an_observe_guard_and_one_of_a_jump() {
        let active = [
            Active {
                slot: Slot::Model(0),
                direction: Direction::Either,
                kind: GuardKind::Observe,
                name: "o",
            },
            Active {
                slot: Slot::Model(1),
                direction: Direction::Either,
                kind: GuardKind::Jump,
                name: "j",
            },
        ];
        // Samples 0..=3 (m = 2): both guards go + - + .
        let v = [1.0, 1.0, -1.0, -1.0, 1.0, 1.0, 1.0, 1.0];
        let mut out = Vec::new();
        sign_changes(&active, &v, 2, &mut Vec::new(), &mut out);
        out.sort_unstable();
        assert_eq!(out, vec![(0, 1), (0, 2), (1, 1)]);
    }

    #[test]
    fn a_zero_start_is_not_armed() {
        let active = [Active {
            slot: Slot::Model(0),
            direction: Direction::Rising,
            kind: GuardKind::Jump,
            name: "r",
        }];
        let mut out = Vec::new();
        sign_changes(&active, &[0.0, 1.0], 0, &mut Vec::new(), &mut out);
        assert!(out.is_empty());
        sign_changes(&active, &[0.0, -1.0, 1.0], 1, &mut Vec::new(), &mut out);
        assert_eq!(out, vec![(0, 2)]);
    }

    #[test]
    fn last_sample_is_the_step_end() {
        assert_eq!(sample_time(1.0, 2.0, 3, 4), 2.0);
        assert_eq!(sample_time(1.0, 2.0, 3, 2), 1.5);
    }
}
