//! Work counters of a run.

use serde::Serialize;

/// What a run cost. Counters only grow; [`crate::Simulator`] returns them in the outcome.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Stats {
    /// Accepted steps (a step cut short at an event counts once).
    pub steps: u64,
    /// Rejected step attempts.
    pub rejected_steps: u64,
    /// Right-hand-side evaluations (calls of [`crate::HybridModel::flow`]; a Filippov sliding
    /// evaluation calls it twice and counts two).
    pub rhs_evals: u64,
    /// Guard evaluations (calls of [`crate::HybridModel::guard`] and guard rates).
    pub guard_evals: u64,
    /// Located guard events of every kind, plus time events, sliding starts and ends.
    pub events: u64,
    /// Jumps (reset-map calls for guards of kind jump and time events).
    pub jumps: u64,
    /// Root-finder iterations spent locating events.
    pub root_iterations: u64,
    /// Sliding modes entered.
    pub sliding_modes: u64,
    /// Exact engine: segments started (a lift of the augmented state after the start, a jump
    /// group, a time event or a quadrature kink); 0 for DP5.
    pub segments: u64,
    /// Exact engine: matrix exponentials computed (cache misses); 0 for DP5.
    pub expm_computations: u64,
    /// Exact engine: propagations served from the `expm(M h)` cache; 0 for DP5.
    pub expm_cache_hits: u64,
    /// Exact engine: chunks whose end was evaluated on the chunk's Taylor expansion instead
    /// (a chunk length met for the first time, not worth an exponential); 0 for DP5.
    pub taylor_propagations: u64,
    /// Exact engine: intervals examined by the certified root isolation (excluded, shown
    /// monotone or split); 0 for DP5.
    pub isolation_intervals: u64,
    /// Exact engine: intervals of event-tolerance width (or indistinguishable from zero to
    /// rounding) on which a guard could be neither excluded nor shown monotone, decided by the
    /// signs at their ends (a tangency to rounding); 0 for DP5.
    pub unresolved_touches: u64,
    /// Exact engine: chunks taken on the sampled fast path (certified root-free by a cheap
    /// bound, quadratures from cached rows; `docs/exact_engine.md`); 0 for DP5.
    pub sampled_chunks: u64,
}
