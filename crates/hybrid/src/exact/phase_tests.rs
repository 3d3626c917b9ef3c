//! Tests of the phase cache's reuse (`phase.rs`): siblings of one matrix key, other matrices,
//! keyless phases, clearing.

use std::cell::Cell;

use super::*;
use crate::model::{Direction, GuardKind, HybridModel, Jump, JumpAction};

/// `x' = k` on `z = [x, 1]`, where the mode's matrix number `k` is its matrix key (or
/// keyless); its one guard is `x + k`. Counts the model's reads.
#[derive(Default)]
struct Counted {
    matrices: Cell<usize>,
    rows: Cell<usize>,
}

/// A phase number (its key) and a matrix number (its matrix key, if `keyed`).
#[derive(Debug, Clone, Copy)]
struct Mode {
    phase: u8,
    matrix: u8,
    keyed: bool,
}

impl HybridModel for Counted {
    type Mode = Mode;
    fn dim(&self) -> usize {
        1
    }
    fn flow(&self, _t: f64, _x: &[f64], mode: &Mode, dx: &mut [f64]) {
        dx[0] = f64::from(mode.matrix);
    }
    fn guard_count(&self) -> usize {
        2
    }
    fn jump(&mut self, _c: Jump, _t: f64, _x: &mut [f64], _m: &mut Mode) -> JumpAction {
        JumpAction::Continue
    }
}

impl AffineModel for Counted {
    fn augmented_dim(&self) -> usize {
        2
    }
    fn lift(&self, _t: f64, x: &[f64], _mode: &Mode, z: &mut [f64]) {
        z.copy_from_slice(&[x[0], 1.0]);
    }
    fn flow_matrix(&self, _t: f64, mode: &Mode, m: &mut [f64]) {
        self.matrices.set(self.matrices.get() + 1);
        m.copy_from_slice(&[0.0, f64::from(mode.matrix), 0.0, 0.0]);
    }
    fn guard_rows(&self, i: usize, _t: f64, mode: &Mode, out: &mut GuardRows) {
        self.rows.set(self.rows.get() + 1);
        out.factors = 1;
        out.rows[0].copy_from_slice(&[1.0 + i as f64, f64::from(mode.matrix)]);
    }
    fn phase_key(&self, _t: f64, mode: &Mode) -> Option<u128> {
        Some(u128::from(mode.phase))
    }
    fn matrix_key(&self, _t: f64, mode: &Mode) -> Option<u128> {
        mode.keyed.then_some(u128::from(mode.matrix))
    }
}

fn active(guards: &[usize]) -> Vec<Active> {
    let slot = |i| Active {
        slot: Slot::Model(i),
        direction: Direction::Either,
        kind: GuardKind::Jump,
        name: "g",
    };
    guards.iter().map(|&i| slot(i)).collect()
}

/// Selects the phase of `mode` and reads guard 0's rows in it, as the engine does.
fn start(
    c: &mut PhaseCache,
    m: &Counted,
    mode: Mode,
    scratch: &mut Vec<QuadratureTerm>,
) -> (usize, f64) {
    let i = c.select(m, 0.0, &mode, scratch);
    let rows = c.list[i].guard_rows(m, (0, 0.0, &mode), &mut GuardRows::new(2));
    (i, rows.factors[0].last().map_or(0.0, |e| e.1))
}

/// Phases alternating at every start (two integrand branches of one matrix, as at the
/// samples of a noisy loop) keep their indices, read `M` and the rows once per matrix,
/// and keep the slot rows built for either; another matrix, another slot list or a phase
/// without a matrix key does not.
#[test]
fn alternating_siblings_share_rows_and_keep_the_slot_rows() {
    let m = Counted::default();
    let mut c = PhaseCache::default();
    let mut s = Vec::new();
    let mode = |phase, matrix| Mode {
        phase,
        matrix,
        keyed: true,
    };
    let (a, b) = (mode(1, 7), mode(2, 7));
    let slots = active(&[0, 1]);
    let (ia, ra) = start(&mut c, &m, a, &mut s);
    assert_eq!(ra, 7.0);
    assert!(!c.rows_built_for(ia, &slots), "nothing built yet");
    c.note_rows(Some(ia), &slots);
    assert!(c.rows_built_for(ia, &slots));
    let (ib, rb) = start(&mut c, &m, b, &mut s);
    assert_ne!(ia, ib);
    assert_eq!(rb, 7.0);
    assert!(c.rows_built_for(ib, &slots), "a sibling of one matrix key");
    assert!(!c.rows_built_for(ib, &active(&[1, 0])), "other slots");
    assert!(!c.rows_built_for(ib, &active(&[0])), "fewer slots");
    for _ in 0..5 {
        assert_eq!(start(&mut c, &m, a, &mut s), (ia, 7.0));
        assert!(c.rows_built_for(ia, &slots));
        assert_eq!(start(&mut c, &m, b, &mut s), (ib, 7.0));
        assert!(c.rows_built_for(ib, &slots));
    }
    assert_eq!(
        (m.matrices.get(), m.rows.get()),
        (1, 1),
        "read once per matrix"
    );
    // Another matrix: its own rows, and the slot rows are not those.
    let (ic, rc) = start(&mut c, &m, mode(3, 9), &mut s);
    assert_eq!(rc, 9.0);
    assert!(!c.rows_built_for(ic, &slots));
    c.note_rows(Some(ic), &slots);
    assert_eq!(start(&mut c, &m, a, &mut s), (ia, 7.0));
    assert!(!c.rows_built_for(ia, &slots), "built for matrix 9 last");
    assert_eq!((m.matrices.get(), m.rows.get()), (2, 2));
    // Without a matrix key, a phase owns its rows.
    let lone = |phase| Mode {
        phase,
        matrix: 7,
        keyed: false,
    };
    let (id, _) = start(&mut c, &m, lone(4), &mut s);
    c.note_rows(Some(id), &slots);
    assert!(c.rows_built_for(id, &slots));
    let (ie, _) = start(&mut c, &m, lone(5), &mut s);
    assert!(!c.rows_built_for(ie, &slots), "another keyless phase");
    // A phase that is not kept is never reused.
    c.note_rows(None, &slots);
    assert!(!c.rows_built_for(ie, &slots));
}

/// Past `MAX_PHASES` the list is cleared: the slot rows noted before name no phase.
#[test]
fn clearing_the_phases_forgets_the_slot_rows() {
    let m = Counted::default();
    let mut c = PhaseCache::default();
    let mut s = Vec::new();
    let slots = active(&[0]);
    let first = Mode {
        phase: 0,
        matrix: 1,
        keyed: false,
    };
    let (i0, _) = start(&mut c, &m, first, &mut s);
    c.note_rows(Some(i0), &slots);
    // Fill the cache past its bound (keys the model never gives).
    for k in 0..=MAX_PHASES {
        c.index.insert(1000 + k as u128, c.list.len());
        c.list.push(Phase::default());
    }
    let (again, _) = start(
        &mut c,
        &m,
        Mode {
            phase: 200,
            ..first
        },
        &mut s,
    );
    assert_eq!(again, 1, "cleared, then the first kept phase");
    assert!(!c.rows_built_for(again, &slots));
}
