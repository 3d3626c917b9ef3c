//! Quadrature kinks inside a step ([`crate::GuardKind::QuadratureKink`]).
//!
//! The step is not cut at such a kink: its stages were computed with the branch in effect at
//! the step's start (the *step mode*), which is exact for every component but the
//! quadratures, and smooth, because each branch of an integrand such as `max(P, 0)` continues
//! analytically past its kink (`P`, or `0`). What the quadratures miss is, on each piece of
//! the step after a kink, the integral of the difference between the branch in effect and
//! the step mode's branch. [`Pieces`] accumulates it by 3-point Gauss–Legendre quadrature on
//! the step's interpolant: exact for polynomials of degree 5; on a piece of length `h` of an
//! integrand with time scale `T` its error is `h^7 f^(6) / 2016000`, of relative order
//! `5e-7 (h / T)^6` (5e-13 for a piece a tenth of the time scale), far under the
//! interpolant's own error.

use crate::dense::DenseOutput;
use crate::model::HybridModel;

/// Gauss–Legendre abscissa `sqrt(3/5)` on `[-1, 1]`, 3 points (weights 5/9, 8/9, 5/9).
const XI: f64 = 0.774_596_669_241_483_4;

/// The three nodes on `[0, 1]` with their weights (summing to 1).
const NODES: [(f64, f64); 3] = [
    (0.5 * (1.0 - XI), 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.5 * (1.0 + XI), 5.0 / 18.0),
];

/// The pieces of the current step after its first quadrature kink.
#[derive(Debug, Clone)]
pub(crate) struct Pieces<Mode> {
    /// The mode the step's stages were computed in; `None` until the step's first kink.
    step_mode: Option<Mode>,
    /// Start of the open piece (s).
    start: f64,
    /// Correction of each component over the closed pieces (units of the component; only the
    /// quadratures' entries are ever nonzero).
    acc: Vec<f64>,
    x: Vec<f64>,
    f_now: Vec<f64>,
    f_step: Vec<f64>,
}

impl<Mode: Clone> Pieces<Mode> {
    /// Scratch for states of `n` components.
    pub fn new(n: usize) -> Self {
        Self {
            step_mode: None,
            start: 0.0,
            acc: vec![0.0; n],
            x: vec![0.0; n],
            f_now: vec![0.0; n],
            f_step: vec![0.0; n],
        }
    }

    /// Whether the current step has had a quadrature kink.
    pub fn active(&self) -> bool {
        self.step_mode.is_some()
    }

    /// Closes the open piece at `t` (s): integrates the difference between the flow in `now`
    /// (the mode in effect since the piece began) and the step mode's over it, for the
    /// model's quadrature components, and opens the next piece at `t`. At the step's first kink
    /// `now` is the step mode and nothing is integrated. Returns the number of flow
    /// evaluations made.
    pub fn close<M: HybridModel<Mode = Mode>>(
        &mut self,
        model: &M,
        dense: &DenseOutput,
        now: &Mode,
        t: f64,
    ) -> u64 {
        let Some(step_mode) = &self.step_mode else {
            self.step_mode = Some(now.clone());
            self.acc.fill(0.0);
            self.start = t;
            return 0;
        };
        let (a, h) = (self.start, t - self.start);
        self.start = t;
        if h <= 0.0 {
            return 0;
        }
        let q0 = model.quadrature_start();
        for &(c, w) in &NODES {
            let s = a + c * h;
            dense.eval(s, &mut self.x);
            model.flow(s, &self.x, now, &mut self.f_now);
            model.flow(s, &self.x, step_mode, &mut self.f_step);
            for i in q0..self.acc.len() {
                self.acc[i] += h * w * (self.f_now[i] - self.f_step[i]);
            }
        }
        2 * NODES.len() as u64
    }

    /// Adds the correction accumulated so far to `x`.
    pub fn apply(&self, x: &mut [f64]) {
        for (xi, c) in x.iter_mut().zip(&self.acc) {
            *xi += c;
        }
    }

    /// Ends the step's pieces: the next step starts without a kink.
    pub fn finish(&mut self) {
        self.step_mode = None;
    }
}

#[cfg(test)]
mod tests {
    use super::NODES;

    #[test]
    fn three_point_rule_integrates_degree_five_exactly() {
        for p in 0..=5 {
            let q: f64 = NODES.iter().map(|&(c, w)| w * c.powi(p)).sum();
            let exact = 1.0 / (p as f64 + 1.0);
            assert!((q - exact).abs() < 1e-15, "x^{p}: {q} vs {exact}");
        }
        let q6: f64 = NODES.iter().map(|&(c, w)| w * c.powi(6)).sum();
        assert!((q6 - 1.0 / 7.0).abs() > 1e-6, "degree 6 is not exact");
    }
}
