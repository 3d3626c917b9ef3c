//! Models whose flow is affine within a mode: the contract the exact engine propagates.
//!
//! Within one mode, and between two time events, the continuous state `x` of an
//! [`AffineModel`] evolves, together with exogenous states `w` (a reference's generator, for
//! instance) and a constant 1, as the linear system
//!
//! ```text
//! z = [x[..q]; w; 1],   z' = M z,   so   z(t0 + s) = expm(M s) z(t0)
//! ```
//!
//! where `q` is [`HybridModel::quadrature_start`]: the quadrature components `x[q..]` are not
//! part of `z` (their integrands, such as `|u v|` or `e^2`, need not be affine; an engine
//! integrates them along the exact `z(t)` by calling [`HybridModel::flow`]). Every guard is a
//! product of one or two affine forms of `z`, `g = (c1 . z)` or `g = (c1 . z) (c2 . z)`.
//!
//! The model keeps its [`HybridModel`] description too; the two must agree: for every `t`,
//! `x` and mode, `flow(t, x, mode)[..q]` equals `(M z)[..q]` and `guard(i, t, x, mode)` equals
//! the product of its rows applied to `z = lift(t, x, mode)`, up to rounding (and up to the
//! model's noise band, [`AffineModel::guard_band`]).

use crate::model::HybridModel;

/// Storage for the affine factors of one guard (filled by [`AffineModel::guard_rows`]).
#[derive(Debug, Clone, PartialEq)]
pub struct GuardRows {
    /// The factors' rows, each [`AffineModel::augmented_dim`] long; only the first
    /// `factors` are meaningful.
    pub rows: [Vec<f64>; 2],
    /// Number of factors: 1 (`g = c1 . z`) or 2 (`g = (c1 . z)(c2 . z)`).
    pub factors: usize,
}

impl GuardRows {
    /// Zeroed storage for an augmented state of `dim` components.
    pub fn new(dim: usize) -> Self {
        Self {
            rows: [vec![0.0; dim], vec![0.0; dim]],
            factors: 1,
        }
    }

    /// The guard's value at the augmented state `z`.
    pub fn value(&self, z: &[f64]) -> f64 {
        let dot = |r: &[f64]| r.iter().zip(z).map(|(a, b)| a * b).sum::<f64>();
        match self.factors {
            1 => dot(&self.rows[0]),
            _ => dot(&self.rows[0]) * dot(&self.rows[1]),
        }
    }
}

/// One term `(a . z)(b . z)` of a quadrature's integrand (filled by
/// [`AffineModel::quadrature_terms`]): quadrature component `component` (counted from
/// [`HybridModel::quadrature_start`]) integrates the sum of its terms. A linear term has the
/// constant's unit row as `b`, a constant one both.
#[derive(Debug, Clone, PartialEq)]
pub struct QuadratureTerm {
    /// The quadrature component, counted from `quadrature_start` (0 is `x[q]`).
    pub component: usize,
    /// The two rows, each [`AffineModel::augmented_dim`] long.
    pub factors: [Vec<f64>; 2],
}

/// A hybrid model that is affine within each mode on an augmented state (see the module
/// documentation for the contract).
pub trait AffineModel: HybridModel {
    /// Number of components `N` of the augmented state `z = [x[..q]; w; 1]`.
    fn augmented_dim(&self) -> usize;

    /// The augmented state at `(t, x)` in `mode` into `z` (`N` long): `z[..q]` is `x[..q]`
    /// exactly, followed by the exogenous states at `t` and, last, the constant 1.
    fn lift(&self, t: f64, x: &[f64], mode: &Self::Mode, z: &mut [f64]);

    /// The matrix `M` (`N` x `N`, row-major into `m`, `N * N` long) of `z' = M z` in `mode`,
    /// valid from `t` until the next time event or jump. Its last row is zero (the constant
    /// stays 1).
    fn flow_matrix(&self, t: f64, mode: &Self::Mode, m: &mut [f64]);

    /// Guard `i` in `mode` as affine factors of `z`, valid on the same span as
    /// [`AffineModel::flow_matrix`], into `out`. Called only for guards active in `mode`.
    fn guard_rows(&self, i: usize, t: f64, mode: &Self::Mode, out: &mut GuardRows);

    /// A band of guard `i` (units of the guard) inside which the model reads its value as
    /// exactly zero (rounding noise of a quantity that is analytically zero); 0 by default.
    fn guard_band(&self, _i: usize) -> f64 {
        0.0
    }

    /// Where the time event due at `t` (s) in `mode` was scheduled as `origin + offset`
    /// (s, s) from the event at `origin` (the end of a minimum on-time: the turn-on instant
    /// plus the on-time), and nothing else is due at `t`: the exact engine then applies it
    /// `offset` after that event's root rather than at the float `t` (see
    /// `docs/exact_engine.md`, "Event times below an ulp"). `None` (the default): applied at
    /// `t`.
    fn time_event_origin(&self, _t: f64, _mode: &Self::Mode) -> Option<(f64, f64)> {
        None
    }

    /// A key of the phase of `mode` at `t` for reuse: where two calls return the same
    /// `Some(key)`, [`AffineModel::flow_matrix`], [`AffineModel::guard_rows`] and
    /// [`AffineModel::quadrature_terms`] give the same values for both (they must not depend
    /// on anything the key leaves out, such as values carried in `z`), and the engine computes
    /// them once per key and run. `None` (the default): computed at every segment start.
    fn phase_key(&self, _t: f64, _mode: &Self::Mode) -> Option<u128> {
        None
    }

    /// A coarser key of the phase of `mode` at `t`, for the matrix side only: where two calls
    /// return the same `Some(key)` (and both phases are keyed, [`AffineModel::phase_key`]),
    /// [`AffineModel::flow_matrix`] and [`AffineModel::guard_rows`] give the same values for
    /// both, while [`AffineModel::quadrature_terms`] may differ (integrand branches that change
    /// what is integrated, not how the state moves). The engine then shares `M`, its
    /// exponentials and the guard rows between such phases. `None` (the default): nothing is
    /// shared beyond the phase key.
    fn matrix_key(&self, _t: f64, _mode: &Self::Mode) -> Option<u128> {
        None
    }

    /// [`AffineModel::phase_key`] with [`AffineModel::matrix_key`], in one call (the engine
    /// asks for both at every segment start): override it where the two share their work.
    /// Must return what the two give.
    fn phase_keys(&self, t: f64, mode: &Self::Mode) -> Option<(u128, Option<u128>)> {
        self.phase_key(t, mode)
            .map(|key| (key, self.matrix_key(t, mode)))
    }

    /// The quadratures' integrands in `mode` (valid on the same span as
    /// [`AffineModel::flow_matrix`]) as sums of products of two affine forms of `z`, into
    /// `out` (cleared first): then the engine integrates them in closed form along the
    /// segment's expansion instead of by adaptive quadrature. Returns `false` (the default)
    /// where they are not of that form in this mode; every quadrature must be covered when it
    /// returns `true` (a component without terms has a zero integrand). Must agree with
    /// `flow(t, x, mode)[q..]` up to rounding.
    fn quadrature_terms(
        &self,
        _t: f64,
        _mode: &Self::Mode,
        _out: &mut Vec<QuadratureTerm>,
    ) -> bool {
        false
    }
}
