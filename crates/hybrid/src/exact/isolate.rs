//! Root isolation that never misses a crossing of a guard `g(s) = prod_f (c_f . z(t_a + s))`
//! on a chunk.
//!
//! Each factor is a Taylor polynomial `p(s) = sum_k a_k s^k` plus a remainder bounded by `T`
//! (truncation of the exponential series, from `|M|`, plus a rounding allowance), and its
//! derivative by `p'` plus `T'`. On an interval `[m - w, m + w]` the polynomial is re-expanded
//! at `m` (`p(m + u) = sum_j b_j u^j`, exact shift), so
//!
//! ```text
//! |g| >= |b_0| - sum_{j>=1} |b_j| w^j - T      (no root if this is > 0)
//! |g'| >= |b_1| - sum_{j>=2} j |b_j| w^(j-1) - T'   (monotone: at most one root if > 0)
//! ```
//!
//! The chunk is split in halves, left first, until every piece is certified root-free,
//! certified monotone (its end values then decide a crossing exactly), indistinguishable from
//! zero to rounding, varying by less than the remainder bound (halving cannot certify more),
//! or as narrow as the event tolerance (in the last two cases its end values decide: a
//! tangency to rounding). A crossing found is refined by Illinois on the exact polynomial.

use super::phase::SlotRows;
use super::propagator::Taylor;
use crate::config::SolverConfig;
use crate::model::Direction;
use crate::root::{illinois, Bracket};

/// One affine factor `c . z(t_a + s)` of a guard on the current chunk.
#[derive(Debug, Clone, Default)]
pub(crate) struct Factor {
    /// Taylor coefficients `a_k = c . M^k z(t_a) / k!` (units of the guard factor per s^k).
    pub a: Vec<f64>,
    /// Bound on `|c . z(t_a + s) - p(s)|` over the chunk (units of the factor).
    pub t_val: f64,
    /// Bound on the derivative's difference (units of the factor per second).
    pub t_der: f64,
    /// Bound on how far the factor moves from its value at the chunk's start over the
    /// chunk (units of the factor; [`SlotPoly::fill`]).
    moves: f64,
}

impl Factor {
    #[inline]
    fn eval(&self, s: f64) -> f64 {
        self.a.iter().rev().fold(0.0, |acc, &c| acc * s + c)
    }

    /// The value and the derivative (per second) at `s` (Horner).
    #[inline]
    fn eval_with_derivative(&self, s: f64) -> (f64, f64) {
        self.a
            .iter()
            .rev()
            .fold((0.0, 0.0), |(v, d), &c| (v * s + c, d * s + v))
    }
}

/// What is certified about a guard on an interval.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Class {
    /// No root (beyond the band).
    Excluded,
    /// At most one root: a monotone factor, the others root-free.
    Single,
    /// Nothing more can be certified, so the values at its ends decide: the guard is within
    /// its band, or within the rounding allowance of zero, throughout (flat); or every factor
    /// that may vanish varies by less than its remainder bound over the interval, so halving
    /// cannot certify more (the bound does not shrink with the width: a guard that hovers
    /// within rounding of zero or of its band's edge for a long stretch, a velocity decaying
    /// into the noise band while sliding); or, set by [`scan`], an uncertified interval as
    /// narrow as the event tolerance. All three are tangencies to rounding.
    Unresolved,
    /// Nothing certified: split.
    Unknown,
}

/// A guard on the current chunk: one or two factors and the model's noise band.
#[derive(Debug, Clone, Default)]
pub(crate) struct SlotPoly {
    pub factors: Vec<Factor>,
    /// Values of magnitude at most this are read as zero (units of the guard).
    pub band: f64,
}

/// Counters of one scan.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct ScanCount {
    pub intervals: u64,
    pub touches: u64,
    pub root_iterations: u64,
}

/// Reusable storage of [`scan`].
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    b: Vec<f64>,
    stack: Vec<(f64, f64)>,
}

/// Largest number of intervals one scan of one guard may examine before it fails with
/// [`crate::SimError::RootNotConverged`].
const MAX_INTERVALS: u64 = 1 << 16;

impl SlotPoly {
    /// The guard's polynomials on the chunk expanded in `t`, from its rows `r`: each factor's
    /// coefficients `a_k = c . v_k` and remainder bounds, the rounding allowance
    /// `gamma = 4 (N + K + 4) eps` times the size of the terms summed included.
    ///
    /// Most guards are far from zero on most chunks, and that is decided first without the
    /// coefficients: `|c . z(t_a + s) - c . z(t_a)| <= sum_i |c_i| spread_i` (plus the
    /// remainder), `spread_i` the bound on how far component `i` moves over the chunk
    /// ([`Taylor::spread`]), so where `|c . z(t_a)|` exceeds that for every factor (the
    /// product of the lower bounds beyond the band) the guard is kept as its constant
    /// `a_0` with that movement added to its remainder: [`SlotPoly::classify`] then excludes
    /// every piece of the chunk at once, and its values keep the sign of the guard. The
    /// coefficients, `O(K)` products per row entry, are formed only for the others.
    pub fn fill(&mut self, t: &Taylor, r: &SlotRows) {
        let gamma = 4.0 * (t.nz + t.degree + 4) as f64 * f64::EPSILON;
        let (size, rho) = (t.magnitude, t.rho);
        self.band = r.band;
        self.factors.resize_with(r.factors.len(), Factor::default);
        let mut lower = 1.0;
        let z0 = &t.v[..t.nz];
        for (f, c) in self.factors.iter_mut().zip(&r.factors) {
            let cn: f64 = c.iter().map(|(_, v)| v.abs()).sum();
            f.t_val = cn * (t.tail_val + gamma * size);
            f.t_der = cn * (t.tail_der + gamma * size * rho);
            let a0: f64 = c.iter().map(|&(i, a)| a * z0[i]).sum();
            let moves: f64 = c.iter().map(|&(i, a)| a.abs() * t.spread[i]).sum();
            lower *= (a0.abs() - moves - f.t_val).max(0.0);
            f.a.clear();
            f.a.push(a0);
            f.moves = moves;
        }
        if lower > self.band {
            for f in &mut self.factors {
                f.t_val += f.moves;
                f.t_der = f64::INFINITY;
            }
            return;
        }
        for (f, c) in self.factors.iter_mut().zip(&r.factors) {
            t.coefficients(c, &mut f.a);
        }
    }

    /// The guard's value at `s` seconds into the chunk (zero inside the band).
    pub fn value(&self, s: f64) -> f64 {
        let v = self.factors.iter().map(|f| f.eval(s)).product::<f64>();
        if v.abs() <= self.band {
            0.0
        } else {
            v
        }
    }

    /// How far (s) the root of a guard without band lies before `s`, to first order:
    /// `(g(s) / g'(s), e / |g'(s)|)` with `e` an estimate of the rounding of `g(s)` (four
    /// ulps of the size of the terms summed), so the second says how far the first can be
    /// trusted. NaN where it does not apply (a band, `g' = 0`).
    pub fn lag(&self, s: f64) -> (f64, f64) {
        if self.band != 0.0 {
            return (f64::NAN, f64::NAN);
        }
        let (mut g, mut dg, mut err) = (1.0f64, 0.0f64, 0.0f64);
        for f in &self.factors {
            let (v, d) = f.eval_with_derivative(s);
            let size =
                f.a.iter()
                    .rev()
                    .fold(0.0, |acc, &c| acc * s.abs() + c.abs());
            err = err * v.abs() + g.abs() * size;
            dg = dg * v + g * d;
            g *= v;
        }
        (g / dg, 4.0 * f64::EPSILON * err / dg.abs())
    }

    /// Classifies the interval `[sl, sr]` (seconds into the chunk); `b` is scratch, and
    /// `unshifted_fail` the smallest `sr` of this scan whose unshifted test on `[0, sr]`
    /// certified nothing (it certifies nothing on any longer `[0, sr']` either: every bound
    /// it takes only weakens as the interval grows).
    pub fn classify(&self, sl: f64, sr: f64, b: &mut Vec<f64>, unshifted_fail: &mut f64) -> Class {
        // The expansion itself bounds `[0, sr]` one-sidedly (no shift, O(K)): often enough to
        // exclude a whole chunk. Away from the chunk's start `[0, sr]` contains the piece, so
        // what it certifies holds on the piece too (no root, or at most one with the other
        // factors root-free); a piece that starts inside the chunk (after a quadrature kink,
        // which keeps the chunk's expansion) is then excluded at the cost of the start's test.
        if sl == 0.0 || sr < *unshifted_fail {
            let c = self.bounds(0.0, sr, false, b);
            if c == Class::Excluded || (sl == 0.0 && c != Class::Unknown) {
                return c;
            }
            *unshifted_fail = unshifted_fail.min(sr);
        }
        self.bounds(0.5 * (sl + sr), 0.5 * (sr - sl), true, b)
    }

    /// The class from the expansion at `m` (re-expanded there if `shift`) over `|u| <= w`.
    fn bounds(&self, m: f64, w: f64, shift: bool, b: &mut Vec<f64>) -> Class {
        let mut lower = 1.0;
        let mut upper = 1.0;
        let mut open = 0usize;
        let mut monotone = false;
        let mut blurred = true;
        for f in &self.factors {
            b.clear();
            b.extend_from_slice(&f.a);
            let k = b.len() - 1;
            if shift {
                for i in 0..k {
                    for j in (i..k).rev() {
                        b[j] += m * b[j + 1];
                    }
                }
            }
            let (mut s1, mut d1) = (0.0, 0.0);
            let mut wp = 1.0; // w^(j-1)
            for (j, bj) in b.iter().enumerate().skip(1) {
                s1 += bj.abs() * wp * w;
                if j >= 2 {
                    d1 += j as f64 * bj.abs() * wp;
                }
                wp *= w;
            }
            let b0 = b[0].abs();
            if b0 + s1 <= f.t_val {
                return Class::Unresolved;
            }
            let lo = b0 - s1 - f.t_val;
            let up = b0 + s1 + f.t_val;
            if lo <= 0.0 || self.band > 0.0 {
                blurred &= s1 <= f.t_val;
            }
            if lo <= 0.0 {
                open += 1;
                monotone = b.get(1).map_or(0.0, |v| v.abs()) - d1 - f.t_der > 0.0;
            }
            lower *= lo.max(0.0);
            upper *= up;
        }
        if lower > self.band {
            Class::Excluded
        } else if upper <= self.band {
            Class::Unresolved
        } else if open == 1 && monotone && (self.factors.len() == 1 || self.band == 0.0) {
            Class::Single
        } else if blurred {
            Class::Unresolved
        } else {
            Class::Unknown
        }
    }
}

/// Narrows a bracket `[a, b]` of a single-factor guard without band (values `ga` of strict
/// sign, `gb` zero or of the other sign) before Illinois refines it: up to six Newton steps on
/// the polynomial from the end nearer the root, then the bracket `x -+ 4 tol` around the
/// estimate `x` (first `x` and the float next to it on the side of the root) if the signs
/// there still bracket the crossing; otherwise the bracket as given.
/// Returns the bracket and the evaluations spent. The result has the same meaning as the
/// input bracket, so the event is the same first float at or past the root.
fn narrow_bracket(
    poly: &SlotPoly,
    t_a: f64,
    (a, ga): (f64, f64),
    (b, gb): (f64, f64),
    tol: f64,
) -> (f64, f64, f64, f64, u32) {
    let given = (a, ga, b, gb, 0);
    if poly.factors.len() != 1 || poly.band != 0.0 {
        return given;
    }
    let coef = &poly.factors[0].a;
    let before = |v: f64| v != 0.0 && v.is_sign_negative() == ga.is_sign_negative();
    let mut x = if ga.abs() < gb.abs() { a } else { b };
    let mut evals = 0u32;
    for _ in 0..6 {
        let s = x - t_a;
        let (mut v, mut d) = (0.0, 0.0);
        for &c in coef.iter().rev() {
            d = d * s + v;
            v = v * s + c;
        }
        evals += 1;
        if d == 0.0 || !d.is_finite() {
            break;
        }
        let next = x - v / d;
        if !(next > a && next < b) {
            break;
        }
        let step = (next - x).abs();
        x = next;
        if step <= tol {
            break;
        }
    }
    // Newton converged: the crossing between `x` and a float next to it, so the bracket is
    // two adjacent floats and the event the first float at or past the root.
    let gx = poly.value(x - t_a);
    let side = if before(gx) {
        next_float(x, true)
    } else {
        next_float(x, false)
    };
    let (l, r) = if side > x { (x, side) } else { (side, x) };
    if l > a && r < b {
        let (gl, gr) = if side > x {
            (gx, poly.value(side - t_a))
        } else {
            (poly.value(side - t_a), gx)
        };
        evals += 2;
        if before(gl) && !before(gr) {
            return (l, gl, r, gr, evals);
        }
    }
    // Not yet converged: a bracket of a few tolerances around the estimate.
    let (l, r) = (x - 4.0 * tol, x + 4.0 * tol);
    if l > a && r < b {
        let (gl, gr) = (poly.value(l - t_a), poly.value(r - t_a));
        evals += 2;
        if before(gl) && !before(gr) {
            return (l, gl, r, gr, evals);
        }
    }
    (a, ga, b, gb, evals)
}

/// The float next to `x` (nonzero) towards plus (`up`) or minus infinity.
fn next_float(x: f64, up: bool) -> f64 {
    if x == 0.0 {
        return if up {
            f64::MIN_POSITIVE
        } else {
            -f64::MIN_POSITIVE
        };
    }
    let bits = x.to_bits();
    f64::from_bits(if (x > 0.0) == up { bits + 1 } else { bits - 1 })
}

/// Every crossing of `poly` in `direction` on `[t0, t1]` (absolute seconds; the chunk
/// starts at `t_a`), from the value `g0` at `t0`: the first only unless `all`. Each is
/// `(right end of the final bracket, value just before)`.
///
/// The boundaries are read as the loop reads them, so that a root on one is reported exactly
/// once: `g0` is the value the loop carries into `t0` (the model's guard at the previous
/// chunk's end, or at the segment's start after arming) and decides the first piece; `g1`,
/// if given, is the value at `t1` the loop will carry into the next chunk (the model's guard
/// on the propagated state there), and it decides the last piece instead of the polynomial's
/// value. A piece the polynomial excludes but whose readings cross has its crossing on the
/// boundary whose reading disagrees with the polynomial.
#[allow(clippy::too_many_arguments)]
pub(crate) fn scan(
    poly: &SlotPoly,
    t_a: f64,
    t0: f64,
    t1: f64,
    (g0, g1): (f64, Option<f64>),
    direction: Direction,
    all: bool,
    cfg: &SolverConfig,
    count: &mut ScanCount,
    scratch: &mut Scratch,
    out: &mut Vec<(f64, f64)>,
) -> Result<(), Bracket> {
    let Scratch { b, stack } = scratch;
    stack.clear();
    stack.push((t0, t1));
    let mut unshifted_fail = f64::INFINITY;
    let mut g_pos = g0;
    let mut examined = 0u64;
    while let Some((a, z)) = stack.pop() {
        examined += 1;
        if examined > MAX_INTERVALS {
            return Err(Bracket {
                lo: a,
                hi: z,
                g_lo: g_pos,
                g_hi: poly.value(z - t_a),
                iterations: examined.min(u64::from(u32::MAX)) as u32,
            });
        }
        let mid = 0.5 * (a + z);
        let class = match poly.classify(a - t_a, z - t_a, b, &mut unshifted_fail) {
            Class::Unknown if z - a > cfg.event_tolerance(z) && mid > a && mid < z => {
                stack.push((mid, z));
                stack.push((a, mid));
                continue;
            }
            Class::Unknown => Class::Unresolved,
            c => c,
        };
        if class == Class::Unresolved {
            count.touches += 1;
        }
        let g_z = match g1 {
            Some(g) if z == t1 => g,
            _ => poly.value(z - t_a),
        };
        if class == Class::Excluded && direction.crossed(g_pos, g_z) {
            // The polynomial excludes a root on the piece, but the loop's readings at its
            // ends (`g0` at `t0`, `g1` at `t1`) cross: the crossing is on the boundary whose
            // reading disagrees with the polynomial (by rounding).
            let at_start = a == t0 && direction.crossed(g0, poly.value(t0 - t_a));
            out.push((if at_start { t0 } else { t1 }, g_pos));
            if !all {
                count.intervals += examined;
                return Ok(());
            }
        } else if class != Class::Excluded && direction.crossed(g_pos, g_z) {
            let tol = cfg.event_tolerance(z);
            let (lo, g_lo, hi, g_hi, newton) = narrow_bracket(poly, t_a, (a, g_pos), (z, g_z), tol);
            let found = illinois(
                |t| poly.value(t - t_a),
                lo,
                g_lo,
                hi,
                g_hi,
                tol,
                cfg.max_root_iterations,
            )?;
            count.root_iterations += u64::from(found.iterations + newton);
            out.push((found.hi, g_pos));
            if !all {
                count.intervals += examined;
                return Ok(());
            }
        }
        g_pos = g_z;
    }
    count.intervals += examined;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly(a: &[f64]) -> SlotPoly {
        SlotPoly {
            factors: vec![Factor {
                a: a.to_vec(),
                t_val: 1e-16,
                t_der: 1e-16,
                moves: 0.0,
            }],
            band: 0.0,
        }
    }

    #[test]
    fn finds_both_roots_of_a_narrow_dip() {
        // (s - 0.5)^2 - 1e-10: roots 0.5 -+ 1e-5, inside one chunk of length 1.
        let p = poly(&[0.25 - 1e-10, -1.0, 1.0]);
        let cfg = SolverConfig::default();
        let mut out = Vec::new();
        let mut n = ScanCount::default();
        scan(
            &p,
            0.0,
            0.0,
            1.0,
            (p.value(0.0), None),
            Direction::Either,
            true,
            &cfg,
            &mut n,
            &mut Scratch::default(),
            &mut out,
        )
        .unwrap();
        assert_eq!(out.len(), 2, "{out:?}");
        // The roots' condition: the constant's rounding (3e-17) over the slope 2e-5.
        assert!((out[0].0 - (0.5 - 1e-5)).abs() < 1e-11, "{out:?}");
        assert!((out[1].0 - (0.5 + 1e-5)).abs() < 1e-11, "{out:?}");
        assert!(p.value(out[0].0) <= 0.0 && p.value(out[0].0 - 1e-11) > 0.0);
        assert!(p.value(out[1].0) >= 0.0 && p.value(out[1].0 - 1e-11) < 0.0);
    }

    #[test]
    fn a_near_miss_is_excluded() {
        // (s - 0.5)^2 + 1e-10 never crosses.
        let p = poly(&[0.25 + 1e-10, -1.0, 1.0]);
        let cfg = SolverConfig::default();
        let mut out = Vec::new();
        let mut n = ScanCount::default();
        scan(
            &p,
            0.0,
            0.0,
            1.0,
            (p.value(0.0), None),
            Direction::Either,
            true,
            &cfg,
            &mut n,
            &mut Scratch::default(),
            &mut out,
        )
        .unwrap();
        assert!(out.is_empty());
        assert_eq!(n.touches, 0, "certified, not decided at the tolerance");
    }

    #[test]
    fn direction_picks_the_rising_root() {
        let p = poly(&[0.25 - 1e-6, -1.0, 1.0]);
        let cfg = SolverConfig::default();
        let mut out = Vec::new();
        let mut n = ScanCount::default();
        scan(
            &p,
            0.0,
            0.0,
            1.0,
            (p.value(0.0), None),
            Direction::Rising,
            false,
            &cfg,
            &mut n,
            &mut Scratch::default(),
            &mut out,
        )
        .unwrap();
        assert_eq!(out.len(), 1);
        assert!((out[0].0 - (0.5 + 1e-3)).abs() < 1e-14);
    }
}
