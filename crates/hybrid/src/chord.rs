//! The chord bound that the sign certificates share (the sampled fast path's guard
//! certificate, the observers' certificates on DP5's interpolant and on the exact engine's
//! chunks): a function `g` on an interval of width `w` with `|g''| <= P2` there stays within
//! `P2 w^2 / 8` of the chord through its ends, so ends of one strict sign whose smaller size
//! exceeds that (and a rounding allowance) exclude a zero of `g` on the interval.

/// Rounding allowance of the certificates, relative to the size of what they bound (2^-40:
/// far above the evaluations' own rounding, far below any margin that matters).
pub(crate) const ROUNDING_ALLOWANCE: f64 = 9.094_947_017_729_282e-13;

/// Whether `g0` and `g1` are both finite, non-zero and of one sign.
#[inline]
pub(crate) fn same_strict_sign(g0: f64, g1: f64) -> bool {
    g0 != 0.0 && g1 != 0.0 && (g0 < 0.0) == (g1 < 0.0) && g0.is_finite() && g1.is_finite()
}

/// The lower bound `min(|g0|, |g1|) - p2 w^2 / 8 - allowance` on `|g|` over an interval of
/// width `w`, for ends `g0`, `g1` of one strict sign (the caller's test, [`same_strict_sign`]
/// or its own): the units of `g`; `p2` bounds `|g''|` there, in units of `g` per unit of `w`
/// squared. A positive bound excludes a zero of `g` on the interval.
#[inline]
pub(crate) fn chord_margin(g0: f64, g1: f64, p2: f64, w: f64, allowance: f64) -> f64 {
    g0.abs().min(g1.abs()) - p2 * w * w / 8.0 - allowance
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `g(s) = s^2 - d` on `[-1, 1]` (`g'' = 2`, ends `1 - d`): the chord bound is
    /// `1 - d - 1 = -d`, so it excludes no zero for `d >= 0` (where there is one) and
    /// does for `d < 0` beyond the allowance; ends of different or zero sign, or not finite,
    /// are not of one strict sign.
    #[test]
    fn the_chord_bound_excludes_a_zero_only_where_there_is_none() {
        for d in [0.25, 1e-9, 0.0] {
            let lo = chord_margin(1.0 - d, 1.0 - d, 2.0, 2.0, 0.0);
            assert!(lo <= 0.0, "d = {d}: {lo}");
        }
        assert!(chord_margin(1.25, 1.25, 2.0, 2.0, ROUNDING_ALLOWANCE) > 0.0);
        assert!(same_strict_sign(-1.0, -2.0));
        assert!(!same_strict_sign(1.0, -1.0));
        assert!(!same_strict_sign(0.0, 1.0));
        assert!(!same_strict_sign(f64::INFINITY, 1.0));
        assert!(!same_strict_sign(1.0, f64::NAN));
    }
}
