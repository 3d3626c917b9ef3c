//! Whether one component of a chunk's Taylor expansion keeps its sign over an interval: the
//! exact engine's general-path answer to
//! [`crate::ContinuousExtension::head_ends_if_root_free`] (observers skip their search for
//! a sign change of that component where it does).

use super::propagator::Taylor;
use crate::chord::{same_strict_sign, ROUNDING_ALLOWANCE};

/// Whether component `i` of the expansion `tr`, `p(s) = sum_k c_k s^k` (`c_k = v_k[i]`, what
/// the view's `eval_head` evaluates; `s` in seconds from the chunk's start), has no zero on
/// `[s0, s1]` inside the chunk, of width `w`. With ends `p0`, `p1` of one sign:
/// `|p'| <= D = sum_k k |c_k| s1^(k-1)`, so `|p| >= (|p0| + |p1| - D w) / 2`; and
/// `|p''| <= P2 = sum_k k (k-1) |c_k| s1^(k-2)`, so `|p|` stays within `P2 w^2 / 8` of the
/// chord through the ends. Where either lower bound stays positive after a rounding allowance
/// (`2^-40` of the expansion's magnitude, with the tail's bounds on top), `p` has no zero
/// there. `false` where that is not shown, or the interval is not inside the chunk.
pub(super) fn keeps_sign(tr: &Taylor, i: usize, s0: f64, s1: f64) -> bool {
    // (The chunk's end `t_a + len` less `t_a` may exceed `len` by rounding.)
    let inside = s0 >= 0.0 && s1 > s0 && s1 <= tr.len * (1.0 + 1e-12);
    let nz = tr.nz;
    if !inside || i >= nz {
        return false;
    }
    // `pow` is s1^(k-1), `below` s1^(k-2).
    let (mut d, mut p2, mut pow, mut below) = (0.0, 0.0, 1.0, 0.0);
    for k in 1..=tr.degree {
        let c = tr.v[k * nz + i].abs();
        d += k as f64 * c * pow;
        p2 += (k * (k - 1)) as f64 * c * below;
        below = pow;
        pow *= s1;
    }
    d += tr.tail_der;
    // The component at both ends (Horner, as `z_head_at` sums it).
    let at = |s: f64| {
        (0..tr.degree)
            .rev()
            .fold(tr.v[tr.degree * nz + i], |o, k| o * s + tr.v[k * nz + i])
    };
    let (g0, g1) = (at(s0), at(s1));
    if !same_strict_sign(g0, g1) {
        return false;
    }
    let allowance = tr.tail_val + ROUNDING_ALLOWANCE * tr.magnitude;
    let w = s1 - s0;
    let first = g0.abs() + g1.abs() - 2.0 * allowance > d * w;
    let second = g0.abs().min(g1.abs()) - allowance > p2 * w * w / 8.0;
    first || second
}
