//! Bracketing root finder for event location: the Illinois variant of regula falsi, with
//! forced bisection whenever the bracket stops shrinking, so convergence is guaranteed.

/// A bracket `[lo, hi]` around a sign change: `g(lo)` has the strict sign of the value before
/// the crossing, `g(hi)` is zero or has the other sign.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bracket {
    /// Left end (s): still before the crossing.
    pub lo: f64,
    /// Right end (s): at or past the crossing.
    pub hi: f64,
    /// Guard value at `lo`.
    pub g_lo: f64,
    /// Guard value at `hi`.
    pub g_hi: f64,
    /// Function evaluations spent.
    pub iterations: u32,
}

/// Narrows the bracket `[a, b]` (with `g(a) = ga` of strict sign, `g(b) = gb` zero or of the
/// other sign) until its width is at most `tol`, no float lies strictly inside, or an
/// evaluation is exactly zero (which becomes the right end).
///
/// Returns `Err` with the last bracket if `max_iter` evaluations were not enough.
pub fn illinois(
    mut g: impl FnMut(f64) -> f64,
    a: f64,
    ga: f64,
    b: f64,
    gb: f64,
    tol: f64,
    max_iter: u32,
) -> Result<Bracket, Bracket> {
    debug_assert!(ga != 0.0 && a <= b);
    let before = |v: f64| v != 0.0 && v.is_sign_negative() == ga.is_sign_negative();
    let (mut lo, mut hi) = (a, b);
    // Working values: the Illinois step scales these, not the true end values.
    let (mut flo, mut fhi) = (ga, gb);
    let (mut true_lo, mut true_hi) = (ga, gb);
    let mut last_side = 0i8;
    let mut iterations = 0u32;
    // Widths one and two iterations ago: if two iterations did not halve the bracket, the
    // next one bisects, so the width at least halves every three evaluations.
    let mut width_prev = [f64::INFINITY; 2];
    loop {
        let width = hi - lo;
        if width <= tol {
            break;
        }
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break; // adjacent floats: nothing left to split
        }
        if iterations >= max_iter {
            return Err(Bracket {
                lo,
                hi,
                g_lo: true_lo,
                g_hi: true_hi,
                iterations,
            });
        }
        let force_bisect = width > 0.5 * width_prev[1];
        width_prev = [width, width_prev[0]];
        let mut c = if force_bisect || fhi == flo {
            mid
        } else {
            (lo * fhi - hi * flo) / (fhi - flo)
        };
        if !(c > lo && c < hi) {
            c = mid;
        }
        let gc = g(c);
        iterations += 1;
        if gc == 0.0 {
            // On the surface: the crossing is at or before c, as for any right end, and a
            // guard that reads exactly zero over a band (noise shown as zero) would otherwise
            // be bisected down to the tolerance inside it.
            hi = c;
            true_hi = gc;
            break;
        }
        if before(gc) {
            lo = c;
            flo = gc;
            true_lo = gc;
            if last_side == 1 {
                fhi *= 0.5;
            }
            last_side = 1;
        } else {
            hi = c;
            fhi = gc;
            true_hi = gc;
            if last_side == -1 {
                flo *= 0.5;
            }
            last_side = -1;
        }
    }
    Ok(Bracket {
        lo,
        hi,
        g_lo: true_lo,
        g_hi: true_hi,
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_exact_zero_ends_the_search() {
        // A guard that reads zero over a band (noise shown as zero): the first evaluation in
        // the band is a valid right end; bisecting inside it would take ~35 more evaluations.
        let g = |t: f64| if (t - 0.5).abs() < 0.01 { 0.0 } else { t - 0.5 };
        let r = illinois(g, 0.0, g(0.0), 1.0, g(1.0), 1e-12, 200).unwrap();
        assert_eq!(r.g_hi, 0.0);
        assert!(r.hi >= 0.49 && r.hi <= 0.51 && r.lo < 0.49, "{r:?}");
        assert!(r.iterations <= 3, "{r:?}");
    }

    #[test]
    fn finds_cosine_root_to_tolerance() {
        let r = illinois(f64::cos, 1.0, 1f64.cos(), 2.0, 2f64.cos(), 1e-14, 100).unwrap();
        let half_pi = std::f64::consts::FRAC_PI_2;
        assert!(r.lo <= half_pi && half_pi <= r.hi + 1e-15, "{r:?}");
        assert!(r.hi - r.lo <= 1e-14);
        assert!(r.iterations < 20, "{r:?}");
    }

    #[test]
    fn right_end_is_past_the_crossing() {
        // Rising crossing of a steep cubic: g(hi) >= 0 and g(lo) < 0 at the end.
        let g = |t: f64| (t - 0.3).powi(3) * 1e6;
        let r = illinois(g, 0.0, g(0.0), 1.0, g(1.0), 1e-13, 200).unwrap();
        assert!(g(r.hi) >= 0.0 && g(r.lo) < 0.0);
        assert!((r.hi - 0.3).abs() < 1e-12, "{r:?}");
    }

    #[test]
    fn converges_on_a_flat_multiple_root() {
        // Regula falsi alone stalls here; forced bisection keeps the guarantee.
        let g = |t: f64| (t - 0.7).powi(9);
        let r = illinois(g, 0.0, g(0.0), 1.0, g(1.0), 1e-12, 400).unwrap();
        assert!(r.hi - r.lo <= 1e-12);
        assert!(g(r.lo) < 0.0 && g(r.hi) >= 0.0);
    }

    #[test]
    fn reports_failure_when_iterations_run_out() {
        let g = |t: f64| t - 0.123456789;
        let r = illinois(|t| g(t).signum(), 0.0, -1.0, 1.0, 1.0, 1e-15, 5);
        assert!(r.is_err());
    }

    #[test]
    fn zero_at_the_right_end_counts_as_crossed() {
        let r = illinois(|t| t - 1.0, 0.0, -1.0, 1.0, 0.0, 1e-12, 100).unwrap();
        assert!((r.hi - 1.0).abs() <= 1e-12);
    }
}
