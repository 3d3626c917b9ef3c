//! Quadratures along the exact trajectory: the components `q..` of the state are integrals of
//! [`crate::HybridModel::flow`]'s integrands, integrated by adaptive Gauss–Legendre quadrature
//! on the exact `z(t)` of a chunk, between the located kinks (where each integrand is smooth).

use crate::dense::ContinuousExtension;
use crate::model::HybridModel;
use crate::sliding::SlidingState;

use super::propagator::Taylor;

/// 8-point Gauss–Legendre nodes on `[-1, 1]` (positive half) and weights.
const GL8: [(f64, f64); 4] = [
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_3),
];

/// Relative tolerance of the adaptive rule (on each component).
const RTOL: f64 = 1e-14;
/// Largest bisection depth of the adaptive rule.
const MAX_DEPTH: u32 = 12;

/// What the integrand needs: the model, the phase, the chunk's trajectory, scratch.
pub(crate) struct Integrand<'a, M: HybridModel> {
    pub model: &'a M,
    pub mode: &'a M::Mode,
    pub sliding: Option<&'a SlidingState<M::Mode>>,
    pub traj: &'a Taylor,
    /// First quadrature component.
    pub q: usize,
    pub x: Vec<f64>,
    pub z: Vec<f64>,
    pub dx: Vec<f64>,
    pub fp: Vec<f64>,
    pub fm: Vec<f64>,
    /// Flow evaluations made.
    pub evals: u64,
}

impl<'a, M: HybridModel> Integrand<'a, M> {
    pub fn new(
        model: &'a M,
        mode: &'a M::Mode,
        sliding: Option<&'a SlidingState<M::Mode>>,
        traj: &'a Taylor,
    ) -> Self {
        let n = model.dim();
        Self {
            model,
            mode,
            sliding,
            traj,
            q: model.quadrature_start(),
            x: vec![0.0; n],
            z: vec![0.0; traj.nz],
            dx: vec![0.0; n],
            fp: vec![0.0; n],
            fm: vec![0.0; n],
            evals: 0,
        }
    }

    /// The state at `t` on the chunk, quadratures left as they are in `self.x`.
    fn state(&mut self, t: f64) {
        self.traj.z_at(t, &mut self.z);
        let q = self.q;
        self.x[..q].copy_from_slice(&self.z[..q]);
    }

    /// The integrands at `t` into `self.dx[q..]`.
    fn eval(&mut self, t: f64) {
        self.state(t);
        match self.sliding {
            None => self.model.flow(t, &self.x, self.mode, &mut self.dx),
            Some(s) => {
                s.field(
                    self.model,
                    t,
                    &self.x,
                    &mut self.fp,
                    &mut self.fm,
                    &mut self.dx,
                );
                self.evals += 1;
            }
        }
        self.evals += 1;
    }

    /// One 8-point rule on `[a, b]`, added to `acc` (indexed from `q`).
    fn rule(&mut self, a: f64, b: f64, acc: &mut [f64]) {
        let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
        acc.fill(0.0);
        for &(xi, w) in &GL8 {
            for t in [c - h * xi, c + h * xi] {
                self.eval(t);
                for (o, d) in acc.iter_mut().zip(&self.dx[self.q..]) {
                    *o += h * w * d;
                }
            }
        }
    }

    /// Adds `int_a^b` of the integrands to `out` (indexed from `q`), adaptively.
    pub fn integrate(&mut self, a: f64, b: f64, out: &mut [f64]) {
        if b <= a || out.is_empty() {
            return;
        }
        let nq = out.len();
        let mut whole = vec![0.0; nq];
        self.rule(a, b, &mut whole);
        self.refine(a, b, &whole, 0, out);
    }

    fn refine(&mut self, a: f64, b: f64, whole: &[f64], depth: u32, out: &mut [f64]) {
        let nq = out.len();
        let m = 0.5 * (a + b);
        let mut left = vec![0.0; nq];
        let mut right = vec![0.0; nq];
        self.rule(a, m, &mut left);
        self.rule(m, b, &mut right);
        let ok = (0..nq).all(|i| {
            let halves = left[i] + right[i];
            (halves - whole[i]).abs() <= RTOL * halves.abs().max(whole[i].abs())
        });
        if ok || depth >= MAX_DEPTH || m <= a || m >= b {
            for i in 0..nq {
                out[i] += left[i] + right[i];
            }
            return;
        }
        self.refine(a, m, &left, depth + 1, out);
        self.refine(m, b, &right, depth + 1, out);
    }
}

/// The exact continuous extension of a chunk seen by observers: `z(t)` from its expansion,
/// the quadratures integrated from the open piece's start.
pub(crate) struct ExactView<'a, M: HybridModel> {
    pub model: &'a M,
    pub mode: &'a M::Mode,
    pub sliding: Option<&'a SlidingState<M::Mode>>,
    pub traj: &'a Taylor,
    /// Start of the open piece (s) and the quadratures there.
    pub t_piece: f64,
    pub q_piece: &'a [f64],
}

impl<M: HybridModel> ContinuousExtension for ExactView<'_, M> {
    fn dim(&self) -> usize {
        self.model.dim()
    }
    fn eval(&self, t: f64, out: &mut [f64]) {
        let mut f = Integrand::new(self.model, self.mode, self.sliding, self.traj);
        let q = f.q;
        f.state(t);
        out[..q].copy_from_slice(&f.x[..q]);
        out[q..].copy_from_slice(self.q_piece);
        f.integrate(self.t_piece, t, &mut out[q..]);
    }
}

#[cfg(test)]
mod tests {
    use super::GL8;

    #[test]
    fn eight_point_rule_integrates_degree_fifteen_exactly() {
        for p in 0..=15 {
            let q: f64 = GL8
                .iter()
                .map(|&(x, w)| w * (x.powi(p) + (-x).powi(p)))
                .sum();
            let exact = if p % 2 == 0 {
                2.0 / (p as f64 + 1.0)
            } else {
                0.0
            };
            assert!((q - exact).abs() < 1e-15, "x^{p}: {q} vs {exact}");
        }
    }
}
