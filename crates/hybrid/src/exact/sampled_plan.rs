//! What the sampled fast path (`sampled.rs`) evaluates per chunk, laid out for one pass
//! each: a phase's quadrature rows at the nodes of one chunk length stacked into one sparse
//! matrix ([`QuadPlan`], its product with `z(t_a)` gives every projection
//! `(a expm(M s_i)) . z(t_a)`), and the certificate rows of a phase's active guards stacked
//! into one list ([`GuardStack`]: per factor `c`, `c M^2` and the two norms the bound needs).
//! Both are built once per (phase, length) or (phase, active guards) from the per-matrix
//! caches and give the same sums, in the same order, as the rows they are built from.

use super::phase::SparseRow;
use super::sampled_rows::{NodeRows, NODES};

/// How one distinct quadrature row of a [`QuadPlan`] is projected.
#[derive(Debug, Clone, Copy)]
enum PlanRow {
    /// `a = 0`: every node's value is `0`.
    Zero,
    /// `a M = 0`: every node's value is `a . z0`, the entries `start..end` of the plan.
    Constant { start: usize, end: usize },
    /// Node `i`'s row is the entries `start + i w..start + (i + 1) w` of the plan.
    Moving { start: usize, w: usize },
}

/// The rows `a expm(M s_i)` of a phase's distinct quadrature rows at the [`NODES`] nodes of
/// one chunk length, stacked: `project` gives all `NODES` values of every row in one pass over
/// contiguous entries (`(column, value)`), with the arithmetic of [`NodeRows::project`].
#[derive(Debug, Clone, Default)]
pub(super) struct QuadPlan {
    rows: Vec<PlanRow>,
    entries: Vec<(usize, f64)>,
}

impl QuadPlan {
    /// The plan of the rows `a` with their rows at the nodes, in order; `None` if any row's
    /// series did not reach its target (then the fast path does not serve the length).
    pub fn new<'a>(
        rows: impl Iterator<Item = (&'a SparseRow, &'a Option<NodeRows>)>,
    ) -> Option<Self> {
        let mut plan = Self::default();
        for (a, at_nodes) in rows {
            let row = match at_nodes.as_ref()? {
                NodeRows::Zero => PlanRow::Zero,
                NodeRows::Constant => {
                    let start = plan.entries.len();
                    plan.entries.extend_from_slice(a);
                    PlanRow::Constant {
                        start,
                        end: plan.entries.len(),
                    }
                }
                NodeRows::Moving { idx, val } => {
                    let start = plan.entries.len();
                    for node in val.chunks(idx.len()) {
                        plan.entries
                            .extend(idx.iter().copied().zip(node.iter().copied()));
                    }
                    PlanRow::Moving {
                        start,
                        w: idx.len(),
                    }
                }
            };
            plan.rows.push(row);
        }
        Some(plan)
    }

    /// `(a expm(M s_i)) . z0` of every row `a` and node `i` into `out` (`NODES` per row, row
    /// by row): each a sum in column order from `-0.0`, as [`NodeRows::project`] forms it
    /// (and [`super::sampled_rows::dot`] for a constant row).
    pub fn project(&self, z0: &[f64], out: &mut [f64]) {
        let sum = |entries: &[(usize, f64)]| {
            let mut s = -0.0;
            for &(j, c) in entries {
                s += c * z0[j];
            }
            s
        };
        for (row, out) in self.rows.iter().zip(out.chunks_exact_mut(NODES)) {
            match *row {
                PlanRow::Zero => out.fill(0.0),
                PlanRow::Constant { start, end } => out.fill(sum(&self.entries[start..end])),
                PlanRow::Moving { start, w } => {
                    let block = &self.entries[start..start + NODES * w];
                    for (o, node) in out.iter_mut().zip(block.chunks_exact(w)) {
                        *o = sum(node);
                    }
                }
            }
        }
    }
}

/// One guard factor of a [`GuardStack`]: the entries of `c` and `c M^2` in the stack's list,
/// `|c|_1` and `|c M^3|_1` (units of the factor, and per second cubed).
#[derive(Debug, Clone, Copy)]
pub(super) struct StackFactor {
    c: (usize, usize),
    cm2: (usize, usize),
    pub c_norm: f64,
    pub cm3_norm: f64,
}

/// The certificate rows of a phase's active guards, in the order of the active slots: per
/// slot its factors (one or two), per factor `c` and `c M^2` as contiguous entries, so the
/// certificate of a chunk is one pass over one list.
#[derive(Debug, Clone, Default)]
pub(super) struct GuardStack {
    /// The model guard index of each active slot (what the stack was built for).
    pub guards: Vec<usize>,
    /// The end of each slot's factors in `factors`.
    pub slot_ends: Vec<usize>,
    pub factors: Vec<StackFactor>,
    entries: Vec<(usize, f64)>,
}

/// A sum in row order from `-0.0` (the arithmetic of [`super::sampled_rows::dot`]).
#[inline]
fn dot(entries: &[(usize, f64)], z: &[f64]) -> f64 {
    let mut s = -0.0;
    for &(j, c) in entries {
        s += c * z[j];
    }
    s
}

impl GuardStack {
    /// Adds a factor (`c`, `c M^2`, `|c|_1`, `|c M^3|_1`) to the current slot.
    pub fn push_factor(&mut self, c: &SparseRow, cm2: &SparseRow, c_norm: f64, cm3_norm: f64) {
        let mut range = |r: &SparseRow| {
            let start = self.entries.len();
            self.entries.extend_from_slice(r);
            (start, self.entries.len())
        };
        let c = range(c);
        let cm2 = range(cm2);
        self.factors.push(StackFactor {
            c,
            cm2,
            c_norm,
            cm3_norm,
        });
    }

    /// Ends the current slot, that of model guard `guard`.
    pub fn end_slot(&mut self, guard: usize) {
        self.guards.push(guard);
        self.slot_ends.push(self.factors.len());
    }

    /// Keeps the first `slots` slots (and their factors).
    pub fn truncate(&mut self, slots: usize) {
        if slots >= self.slot_ends.len() {
            return;
        }
        self.guards.truncate(slots);
        self.slot_ends.truncate(slots);
        let factors = self.slot_ends.last().copied().unwrap_or(0);
        self.factors.truncate(factors);
        let entries = self.factors.last().map_or(0, |f| f.cm2.1);
        self.entries.truncate(entries);
    }

    /// The factors of slot `j`.
    #[inline]
    pub fn slot(&self, j: usize) -> &[StackFactor] {
        let start = if j == 0 { 0 } else { self.slot_ends[j - 1] };
        &self.factors[start..self.slot_ends[j]]
    }

    /// `(c . z0, c . z1)` of factor `f`.
    #[inline]
    pub fn ends(&self, f: &StackFactor, z0: &[f64], z1: &[f64]) -> (f64, f64) {
        let c = &self.entries[f.c.0..f.c.1];
        (dot(c, z0), dot(c, z1))
    }

    /// `c M^2 . z0` of factor `f`.
    #[inline]
    pub fn curvature(&self, f: &StackFactor, z0: &[f64]) -> f64 {
        dot(&self.entries[f.cm2.0..f.cm2.1], z0)
    }
}

#[cfg(test)]
mod tests {
    use super::super::phase::sparse;
    use super::super::propagator::Sparse;
    use super::super::sampled_rows::{dot, node_rows, GL_X};
    use super::*;

    /// A deterministic sequence in `[-1, 1)` with some exact zeros.
    fn draws(seed: u64, n: usize) -> Vec<f64> {
        let mut x = seed;
        (0..n)
            .map(|_| {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (x >> 11) as f64 / (1u64 << 53) as f64;
                if u < 0.25 {
                    0.0
                } else {
                    2.0 * u - 1.0
                }
            })
            .collect()
    }

    #[test]
    fn the_stacked_rows_give_the_row_by_row_sums_bit_for_bit() {
        let n = 6;
        // M^T with a zero last row and column (the constant), rows of every kind.
        let mut mt = draws(1, n * n);
        for k in 0..n {
            mt[(n - 1) * n + k] = 0.0;
            mt[k * n + n - 1] = 0.0;
        }
        let (mt, rho1) = (Sparse::from_dense(&mt, n), 6.0);
        let h = 0.01;
        let s: Vec<f64> = GL_X.iter().map(|x| 0.5 * h * (1.0 + x)).collect();
        let mut rows: Vec<SparseRow> = (0..5).map(|k| sparse(&draws(10 + k, n))).collect();
        rows.push(Vec::new());
        rows.push(vec![(n - 1, 2.5)]);
        let at: Vec<(SparseRow, Option<NodeRows>)> = rows
            .iter()
            .map(|r| {
                let mut a = vec![0.0; n];
                for &(i, c) in r {
                    a[i] = c;
                }
                (r.clone(), node_rows(&mt, rho1, h, &mut a, &s))
            })
            .collect();
        assert!(matches!(at[5].1, Some(NodeRows::Zero)));
        assert!(matches!(at[6].1, Some(NodeRows::Constant)));
        let plan = QuadPlan::new(at.iter().map(|(r, a)| (r, a))).expect("every row served");
        for seed in 0..20 {
            let z0 = draws(100 + seed, n);
            let mut got = vec![f64::NAN; rows.len() * NODES];
            plan.project(&z0, &mut got);
            for (k, (r, a)) in at.iter().enumerate() {
                let mut want = [f64::NAN; NODES];
                a.as_ref().unwrap().project(r, &z0, &mut want);
                for i in 0..NODES {
                    assert_eq!(got[k * NODES + i].to_bits(), want[i].to_bits(), "row {k}");
                }
            }
        }

        // The certificate's stack: two slots (one factor, then two), against the sparse dots.
        let mut st = GuardStack::default();
        let c: Vec<SparseRow> = (0..6).map(|k| sparse(&draws(200 + k, n))).collect();
        st.push_factor(&c[0], &c[1], 1.0, 2.0);
        st.end_slot(4);
        st.push_factor(&c[2], &c[3], 3.0, 4.0);
        st.push_factor(&c[4], &c[5], 5.0, 6.0);
        st.end_slot(1);
        assert_eq!((st.slot(0).len(), st.slot(1).len()), (1, 2));
        assert_eq!((st.slot(1)[1].c_norm, st.slot(1)[1].cm3_norm), (5.0, 6.0));
        for seed in 0..20 {
            let (z0, z1) = (draws(300 + seed, n), draws(400 + seed, n));
            let factors = st.slot(0).iter().chain(st.slot(1));
            for (k, f) in factors.enumerate() {
                let (a, b) = (&c[2 * k], &c[2 * k + 1]);
                let want = [dot(a, &z0), dot(a, &z1), dot(b, &z0)];
                let (g0, g1) = st.ends(f, &z0, &z1);
                let got = [g0, g1, st.curvature(f, &z0)];
                for (g, w) in got.iter().zip(&want) {
                    assert_eq!(g.to_bits(), w.to_bits(), "{g} {w}");
                }
            }
        }
        // Truncated to its first slot, it is that slot's stack.
        st.truncate(1);
        assert_eq!(
            (st.guards.as_slice(), st.slot(0).len()),
            ([4].as_slice(), 1)
        );
        let z = draws(7, n);
        assert_eq!(st.ends(&st.slot(0)[0], &z, &z).0, dot(&c[0], &z));
        st.push_factor(&c[2], &c[3], 3.0, 4.0);
        st.end_slot(2);
        assert_eq!(
            st.curvature(&st.slot(1)[0], &z).to_bits(),
            dot(&c[3], &z).to_bits()
        );
    }
}
