//! The continuous extension of an accepted Dormand–Prince step.
//!
//! Hairer–Nørsett–Wanner, *Solving ODEs I*, II.6: the 5th-degree polynomial
//! `y(t0 + θh) = r1 + θ (r2 + (1-θ) (r3 + θ (r4 + (1-θ) r5)))`, an order-4 interpolant that
//! matches the step's endpoints and their derivatives. It costs no extra right-hand-side
//! evaluation: `r1..r5` are combinations of the seven stages the step computed anyway.

use crate::chord::{chord_margin, same_strict_sign, ROUNDING_ALLOWANCE};

/// A segment's continuous extension, whatever propagated it: the DP5 interpolant
/// ([`DenseOutput`]) or the exact solution of an affine segment.
pub trait ContinuousExtension {
    /// Number of state components.
    fn dim(&self) -> usize;
    /// The state at time `t` (s) into `out` (`dim()` long); `t` should lie within the segment.
    fn eval(&self, t: f64, out: &mut [f64]);
    /// The first `out.len()` components at `t` (s): the state without the quadratures that
    /// follow it, for observers that read no integral (the exact engine integrates those on
    /// demand). By default [`ContinuousExtension::eval`] into scratch, truncated.
    fn eval_head(&self, t: f64, out: &mut [f64]) {
        let mut full = vec![0.0; self.dim()];
        self.eval(t, &mut full);
        out.copy_from_slice(&full[..out.len()]);
    }
    /// The first `n = out.len() / (points + 2)` components at the `points + 2` times
    /// `t0 + (t1 - t0) k / (points + 1)` (s), `k = 0..=points + 1` (the last one `t1` itself),
    /// into `out`, time by time, where the extension has a faster way than
    /// [`ContinuousExtension::eval_head`] point by point (the exact engine's sampled fast path:
    /// cached rows); `false`, `out` untouched, otherwise (the default).
    fn eval_head_uniform(&self, _t0: f64, _t1: f64, _points: usize, _out: &mut [f64]) -> bool {
        false
    }
    /// Where the extension certifies cheaply that the leading component `rate` has no zero
    /// anywhere on `[t0, t1]` (s; within the segment), so that a component whose derivative it
    /// is moves strictly monotonically there: writes the first `n = ends.len() / 2` components
    /// at `t0` and then at `t1` into `ends` (the values [`ContinuousExtension::eval_head`]
    /// gives there, except where [`ContinuousExtension::eval_head_uniform`] serves the
    /// interval: then its ends, the propagated state, equal to rounding) and returns `true`. `false` (`ends` untouched) where a zero
    /// is not excluded, or the extension has no such bound (the default). A `true` is a
    /// guarantee: an observer may skip every search for a sign change of `rate` on the
    /// interval.
    fn head_ends_if_root_free(&self, _t0: f64, _t1: f64, _rate: usize, _ends: &mut [f64]) -> bool {
        false
    }
}

impl ContinuousExtension for DenseOutput {
    fn dim(&self) -> usize {
        self.dim
    }
    fn eval(&self, t: f64, out: &mut [f64]) {
        DenseOutput::eval(self, t, out)
    }
    fn eval_head(&self, t: f64, out: &mut [f64]) {
        DenseOutput::eval_head(self, t, out)
    }
    fn head_ends_if_root_free(&self, t0: f64, t1: f64, rate: usize, ends: &mut [f64]) -> bool {
        let n = ends.len() / 2;
        if rate >= self.dim || n > self.dim || 2 * n != ends.len() {
            return false;
        }
        let (mut a, mut b) = ([0.0; 8], [0.0; 8]);
        let m = n.max(rate + 1);
        if m > a.len() {
            return false;
        }
        DenseOutput::eval_head(self, t0, &mut a[..m]);
        DenseOutput::eval_head(self, t1, &mut b[..m]);
        if !self.root_free_with(t0, t1, rate, a[rate], b[rate]) {
            return false;
        }
        ends[..n].copy_from_slice(&a[..n]);
        ends[n..].copy_from_slice(&b[..n]);
        true
    }
}

/// The interpolant of one accepted step on `[t0, t0 + h]`.
#[derive(Debug, Clone, Default)]
pub struct DenseOutput {
    t0: f64,
    h: f64,
    dim: usize,
    /// `r1..r5`, each `dim` long, stored back to back.
    coef: Vec<f64>,
}

impl DenseOutput {
    /// An empty interpolant for `dim` components (filled by the stepper).
    pub fn new(dim: usize) -> Self {
        Self {
            t0: 0.0,
            h: 0.0,
            dim,
            coef: vec![0.0; 5 * dim],
        }
    }

    /// Start of the step (s).
    pub fn t0(&self) -> f64 {
        self.t0
    }

    /// End of the step (s).
    pub fn t1(&self) -> f64 {
        self.t0 + self.h
    }

    /// Length of the step (s).
    pub fn h(&self) -> f64 {
        self.h
    }

    /// Number of state components.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Sets the step span and hands out the coefficient storage to fill.
    pub(crate) fn reset(&mut self, t0: f64, h: f64) -> &mut [f64] {
        self.t0 = t0;
        self.h = h;
        &mut self.coef
    }

    /// The step fraction `θ = (t - t0) / h` of time `t` (s); 0 for an empty step.
    #[inline]
    fn theta(&self, t: f64) -> f64 {
        if self.h == 0.0 {
            0.0
        } else {
            (t - self.t0) / self.h
        }
    }

    /// The interpolated state at time `t` (s), written into `out`. `t` should lie within the
    /// step; outside it the polynomial extrapolates.
    #[inline]
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        let theta = self.theta(t);
        let theta1 = 1.0 - theta;
        let n = self.dim;
        let (r1, rest) = self.coef.split_at(n);
        let (r2, rest) = rest.split_at(n);
        let (r3, rest) = rest.split_at(n);
        let (r4, r5) = rest.split_at(n);
        for i in 0..n {
            out[i] = r1[i] + theta * (r2[i] + theta1 * (r3[i] + theta * (r4[i] + theta1 * r5[i])));
        }
    }

    /// The first `out.len()` interpolated components at time `t` (s): the same numbers as
    /// [`DenseOutput::eval_component`] for each, with the step fraction computed once.
    #[inline]
    pub fn eval_head(&self, t: f64, out: &mut [f64]) {
        let theta = self.theta(t);
        let theta1 = 1.0 - theta;
        let n = self.dim;
        let c = &self.coef;
        for (i, o) in out.iter_mut().enumerate() {
            *o = c[i]
                + theta
                    * (c[n + i]
                        + theta1 * (c[2 * n + i] + theta * (c[3 * n + i] + theta1 * c[4 * n + i])));
        }
    }

    /// Whether component `i` of the interpolant is certified to have no zero on `[t0, t1]` (s,
    /// inside the step). In the step fraction `θ` the component is the quartic
    /// `p(θ) = r1 + r2 θ + r3 θ (1 - θ) + r4 θ^2 (1 - θ) + r5 θ^2 (1 - θ)^2`
    /// `= a0 + a1 θ + a2 θ^2 + a3 θ^3 + a4 θ^4` with `a0 = r1`, `a1 = r2 + r3`,
    /// `a2 = r4 + r5 - r3`, `a3 = -r4 - 2 r5`, `a4 = r5`. On `[θ0, θ1]` of width `w` it is
    /// within `P2 w^2 / 8` of the chord through its ends, `P2 = 2 |a2| + 6 |a3| + 12 |a4|`
    /// bounding `|p''|` on `[0, 1]`; so ends of one sign with `min(|p(θ0)|, |p(θ1)|)` above
    /// that plus a rounding allowance (`2^-40 sum |r_j|`, far above the evaluation's error)
    /// exclude a zero. Outside `[0, 1]`, or for an empty step, nothing is certified.
    pub fn root_free(&self, t0: f64, t1: f64, i: usize) -> bool {
        i < self.dim
            && self.root_free_with(
                t0,
                t1,
                i,
                self.eval_component(t0, i),
                self.eval_component(t1, i),
            )
    }

    /// [`DenseOutput::root_free`] with the component's values `p0`, `p1` at `t0`, `t1`
    /// already evaluated.
    fn root_free_with(&self, t0: f64, t1: f64, i: usize, p0: f64, p1: f64) -> bool {
        let (th0, th1) = (self.theta(t0), self.theta(t1));
        let inside = self.h > 0.0 && th0 >= 0.0 && th1 > th0 && th1 <= 1.0;
        if !(inside && same_strict_sign(p0, p1)) {
            return false;
        }
        let n = self.dim;
        let r: [f64; 5] = std::array::from_fn(|j| self.coef[j * n + i]);
        let (a2, a3, a4) = (r[3] + r[4] - r[2], -r[3] - 2.0 * r[4], r[4]);
        let p2 = 2.0 * a2.abs() + 6.0 * a3.abs() + 12.0 * a4.abs();
        let w = th1 - th0;
        let size: f64 = r.iter().map(|c| c.abs()).sum();
        chord_margin(p0, p1, p2, w, ROUNDING_ALLOWANCE * size) > 0.0
    }

    /// One interpolated component at time `t` (s).
    #[inline]
    pub fn eval_component(&self, t: f64, i: usize) -> f64 {
        let theta = self.theta(t);
        let theta1 = 1.0 - theta;
        let n = self.dim;
        let c = &self.coef;
        c[i] + theta
            * (c[n + i] + theta1 * (c[2 * n + i] + theta * (c[3 * n + i] + theta1 * c[4 * n + i])))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `eval_head` gives, bit for bit, the components of `eval` and of `eval_component`, at
    /// the ends and inside a step.
    #[test]
    fn head_evaluation_matches_the_full_one() {
        let n = 7;
        let mut d = DenseOutput::new(n);
        for (k, c) in d.reset(1.25, 0.01).iter_mut().enumerate() {
            *c = ((k * 37 % 11) as f64 - 5.0) * 0.3 + (k as f64).sqrt();
        }
        let mut full = vec![0.0; n];
        for t in [1.25, 1.2537, 1.258, 1.26] {
            d.eval(t, &mut full);
            for len in [0, 2, n] {
                let mut head = vec![f64::NAN; len];
                d.eval_head(t, &mut head);
                let mut dyn_head = vec![f64::NAN; len];
                ContinuousExtension::eval_head(&d, t, &mut dyn_head);
                for i in 0..len {
                    assert_eq!(head[i].to_bits(), full[i].to_bits(), "t {t} i {i}");
                    assert_eq!(head[i].to_bits(), d.eval_component(t, i).to_bits());
                    assert_eq!(dyn_head[i].to_bits(), head[i].to_bits());
                }
            }
        }
    }

    /// The monotonicity certificate against a dense scan, on random quartics that often come
    /// near zero (and some built to dip through it and back between the ends): a certified
    /// component has no zero and no sign change at 2000 points of the interval, the ends are
    /// `eval_head`'s bit for bit, and a fair share of the cases is certified.
    #[test]
    fn a_certified_component_has_no_zero_on_a_dense_scan() {
        let n = 3;
        let mut bits: u64 = 0x2545_F491_4F6C_DD1D;
        let mut uniform = || {
            bits = bits
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (bits >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let (mut certified, mut cases) = (0, 0);
        for case in 0..3000 {
            let mut d = DenseOutput::new(n);
            let (t0, h) = (0.5, 0.02);
            let offset = 0.3 * uniform();
            for (k, c) in d.reset(t0, h).iter_mut().enumerate() {
                *c = uniform() * if k < n { 1.0 } else { 0.5 };
                if k % n == 1 && k < n {
                    *c = offset;
                }
            }
            if case % 4 == 0 {
                // p(θ) = offset + r5 θ^2 (1 - θ)^2 with a negative r5 beyond it: down
                // through zero and back.
                let c = d.reset(t0, h);
                c[1] = offset.abs() + 1e-9;
                c[n + 1] = 0.0;
                c[2 * n + 1] = 0.0;
                c[3 * n + 1] = 0.0;
                c[4 * n + 1] = -16.0 * (offset.abs() + 2e-9);
            }
            let (a, b) = (uniform().abs() * 0.5, 0.5 + uniform().abs() * 0.5);
            let (ta, tb) = (t0 + a * h, t0 + b * h);
            cases += 1;
            let mut ends = [f64::NAN; 4];
            if !ContinuousExtension::head_ends_if_root_free(&d, ta, tb, 1, &mut ends) {
                assert!(ends[0].is_nan(), "ends untouched when refused");
                continue;
            }
            certified += 1;
            let (mut xa, mut xb) = ([0.0; 2], [0.0; 2]);
            d.eval_head(ta, &mut xa);
            d.eval_head(tb, &mut xb);
            assert_eq!(
                [xa[0], xa[1], xb[0], xb[1]].map(f64::to_bits),
                ends.map(f64::to_bits)
            );
            let sign = ends[1].signum();
            for k in 0..=2000 {
                let t = ta + (tb - ta) * k as f64 / 2000.0;
                let v = d.eval_component(t, 1);
                assert!(
                    v != 0.0 && v.signum() == sign,
                    "case {case}: component 1 is {v} at {t} in [{ta}, {tb}]"
                );
            }
        }
        assert!(
            certified > cases / 10 && certified < cases,
            "{certified} of {cases} certified"
        );
    }
}
