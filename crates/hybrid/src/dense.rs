//! The continuous extension of an accepted Dormand–Prince step.
//!
//! Hairer–Nørsett–Wanner, *Solving ODEs I*, II.6: the 5th-degree polynomial
//! `y(t0 + θh) = r1 + θ (r2 + (1-θ) (r3 + θ (r4 + (1-θ) r5)))`, an order-4 interpolant that
//! matches the step's endpoints and their derivatives. It costs no extra right-hand-side
//! evaluation: `r1..r5` are combinations of the seven stages the step computed anyway.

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
}
