//! Quadratures along the exact trajectory: the components `q..` of the state are integrals of
//! [`crate::HybridModel::flow`]'s integrands. Where the model gives them as sums of products of
//! affine forms ([`crate::AffineModel::quadrature_terms`]) they are integrated in closed form on
//! the chunk's expansion ([`ChunkForms`]); otherwise by adaptive Gauss–Kronrod 7/15 quadrature
//! on the exact `z(t)` of a chunk, between the located kinks (where each integrand is smooth).

use crate::dense::ContinuousExtension;
use crate::model::HybridModel;
use crate::sliding::SlidingState;

pub(crate) use super::forms::ChunkForms;
use super::propagator::Taylor;

/// Gauss–Kronrod 7/15 nodes on `[-1, 1]` (positive half, the Kronrod points at odd indices,
/// the Gauss points at even ones and 0 last) with the 15-point Kronrod weights.
const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
/// The 7-point Gauss weights at `XGK[1], XGK[3], XGK[5], XGK[7]`.
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// Relative tolerance of the adaptive rule (on each component): the 15-point result is kept
/// where the embedded 7-point one agrees with it to this (the 15-point one is then far more
/// accurate still), or to the absolute floor.
const RTOL: f64 = 1e-14;
/// The absolute floor of the adaptive rule, as a fraction of the component's `atol` per
/// second of panel: a panel `[a, b]` of component `i` is also accepted when
/// `|K15 - G7| <= ATOL_FRACTION atol_i (b - a) / 1 s`. An integrand that is rounding noise
/// (`e0^2` of a body error that is analytically zero, about 1e-34 m^2) never meets the
/// relative test and would be bisected to the deepest level; the floor accepts it at once,
/// and bounds what it lets through over a run of `T` seconds by `1e-3 atol_i T / 1 s`, a
/// thousandth of what the Dormand–Prince path accepts per step.
pub(crate) const ATOL_FRACTION: f64 = 1e-3;
/// Largest bisection depth of the adaptive rule.
const MAX_DEPTH: u32 = 12;

/// Reusable storage of an [`Integrand`] (kept by the propagator between evaluations).
#[derive(Debug, Clone, Default)]
pub(crate) struct Buffers {
    x: Vec<f64>,
    z: Vec<f64>,
    dx: Vec<f64>,
    fp: Vec<f64>,
    fm: Vec<f64>,
    k15: Vec<f64>,
    g7: Vec<f64>,
}

/// What the integrand needs: the model, the phase, the chunk's trajectory, scratch.
pub(crate) struct Integrand<'a, M: HybridModel> {
    pub model: &'a M,
    pub mode: &'a M::Mode,
    pub sliding: Option<&'a SlidingState<M::Mode>>,
    pub traj: &'a Taylor,
    /// The chunk's closed-form quadratures, where the phase has them (then used instead of
    /// the adaptive rule).
    pub forms: Option<&'a ChunkForms>,
    /// Absolute floor of each quadrature component per second of panel
    /// (`ATOL_FRACTION atol_i`, units of the component per second).
    pub floor: &'a [f64],
    /// First quadrature component.
    pub q: usize,
    pub x: Vec<f64>,
    pub z: Vec<f64>,
    pub dx: Vec<f64>,
    pub fp: Vec<f64>,
    pub fm: Vec<f64>,
    k15: Vec<f64>,
    g7: Vec<f64>,
    /// Flow evaluations made.
    pub evals: u64,
}

impl<'a, M: HybridModel> Integrand<'a, M> {
    /// An integrand on the storage `b` (given back by [`Integrand::into_buffers`]).
    pub fn with_buffers(
        model: &'a M,
        mode: &'a M::Mode,
        sliding: Option<&'a SlidingState<M::Mode>>,
        traj: &'a Taylor,
        floor: &'a [f64],
        mut b: Buffers,
    ) -> Self {
        let n = model.dim();
        for v in [&mut b.x, &mut b.dx, &mut b.fp, &mut b.fm] {
            v.resize(n, 0.0);
        }
        b.z.resize(traj.nz, 0.0);
        Self {
            model,
            mode,
            sliding,
            traj,
            forms: None,
            floor,
            q: model.quadrature_start(),
            x: b.x,
            z: b.z,
            dx: b.dx,
            fp: b.fp,
            fm: b.fm,
            k15: b.k15,
            g7: b.g7,
            evals: 0,
        }
    }

    /// The storage, for the next integrand.
    pub fn into_buffers(self) -> Buffers {
        Buffers {
            x: self.x,
            z: self.z,
            dx: self.dx,
            fp: self.fp,
            fm: self.fm,
            k15: self.k15,
            g7: self.g7,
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

    /// The Gauss–Kronrod pair on `[a, b]`: the 15-point result into `k15`, the 7-point one
    /// into `g7` (indexed from `q`).
    fn rule(&mut self, a: f64, b: f64, k15: &mut [f64], g7: &mut [f64]) {
        let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
        k15.fill(0.0);
        g7.fill(0.0);
        for (j, (&xi, &wk)) in XGK.iter().zip(&WGK).enumerate() {
            let gauss = (j % 2 == 1).then(|| WG[j / 2]);
            let points: &[f64] = if xi == 0.0 { &[0.0] } else { &[-1.0, 1.0] };
            for &sign in points {
                self.eval(c + sign * h * xi);
                let q = self.q;
                for ((k, g), d) in k15.iter_mut().zip(g7.iter_mut()).zip(&self.dx[q..]) {
                    *k += h * wk * d;
                    if let Some(wg) = gauss {
                        *g += h * wg * d;
                    }
                }
            }
        }
    }

    /// Adds `int_a^b` of the integrands to `out` (indexed from `q`), adaptively.
    pub fn integrate(&mut self, a: f64, b: f64, out: &mut [f64]) {
        if b <= a || out.is_empty() {
            return;
        }
        if let Some(forms) = self.forms {
            forms.integrate(a, b, out);
            return;
        }
        self.refine(a, b, 0, out);
    }

    fn refine(&mut self, a: f64, b: f64, depth: u32, out: &mut [f64]) {
        let nq = out.len();
        let mut k15 = std::mem::take(&mut self.k15);
        let mut g7 = std::mem::take(&mut self.g7);
        k15.resize(nq, 0.0);
        g7.resize(nq, 0.0);
        self.rule(a, b, &mut k15, &mut g7);
        let ok = k15
            .iter()
            .zip(&g7)
            .zip(self.floor)
            .all(|((k, g), fl)| (k - g).abs() <= (RTOL * k.abs()).max(fl * (b - a)));
        let m = 0.5 * (a + b);
        if ok || depth >= MAX_DEPTH || m <= a || m >= b {
            for (o, k) in out.iter_mut().zip(&k15) {
                *o += k;
            }
            self.k15 = k15;
            self.g7 = g7;
            return;
        }
        self.k15 = k15;
        self.g7 = g7;
        self.refine(a, m, depth + 1, out);
        self.refine(m, b, depth + 1, out);
    }
}

/// The quadratures of the open piece at the latest time they were evaluated: the next
/// evaluation at a later time integrates on from there, not from the piece's start.
#[derive(Debug, Clone, Default)]
pub(crate) struct Running {
    /// Time (s) and the quadratures there.
    pub t: f64,
    pub q: Vec<f64>,
}

impl Running {
    /// Restarts at the piece start `(t, q)`.
    pub fn reset(&mut self, t: f64, q: &[f64]) {
        self.t = t;
        self.q.clear();
        self.q.extend_from_slice(q);
    }

    /// The quadratures at `t >= t_piece` into `out`: integrated on from the running point if
    /// `t` is at or after it, else from the piece start `(t_piece, q_piece)`; the running
    /// point moves to `t`.
    pub fn advance<M: HybridModel>(
        &mut self,
        f: &mut Integrand<'_, M>,
        (t_piece, q_piece): (f64, &[f64]),
        t: f64,
        out: &mut [f64],
    ) {
        if t >= self.t && self.q.len() == out.len() {
            out.copy_from_slice(&self.q);
            f.integrate(self.t, t, out);
        } else {
            out.copy_from_slice(q_piece);
            f.integrate(t_piece, t, out);
        }
        self.reset(t, out);
    }
}

/// The exact continuous extension of a chunk seen by observers: `z(t)` from its expansion,
/// the quadratures integrated from the open piece's start (on from the latest evaluation).
pub(crate) struct ExactView<'a, M: HybridModel> {
    pub model: &'a M,
    pub mode: &'a M::Mode,
    pub sliding: Option<&'a SlidingState<M::Mode>>,
    pub traj: &'a Taylor,
    pub forms: Option<&'a ChunkForms>,
    pub floor: &'a [f64],
    /// Start of the open piece (s) and the quadratures there.
    pub t_piece: f64,
    pub q_piece: &'a [f64],
    pub running: std::cell::RefCell<Running>,
    /// The integrand's storage, reused from evaluation to evaluation.
    pub buffers: std::cell::RefCell<Buffers>,
}

impl<M: HybridModel> ContinuousExtension for ExactView<'_, M> {
    fn dim(&self) -> usize {
        self.model.dim()
    }
    fn eval(&self, t: f64, out: &mut [f64]) {
        let b = self.buffers.take();
        let mut f = Integrand::with_buffers(
            self.model,
            self.mode,
            self.sliding,
            self.traj,
            self.floor,
            b,
        );
        f.forms = self.forms;
        let q = f.q;
        f.state(t);
        out[..q].copy_from_slice(&f.x[..q]);
        self.running
            .borrow_mut()
            .advance(&mut f, (self.t_piece, self.q_piece), t, &mut out[q..]);
        self.buffers.replace(f.into_buffers());
    }
    fn eval_head(&self, t: f64, out: &mut [f64]) {
        if out.len() > self.model.quadrature_start() {
            return self.eval(t, out);
        }
        // The leading components of z(t) are the state's (no quadrature is read).
        self.traj.z_head_at(t, out);
    }
    /// Where [`super::expansion_sign::keeps_sign`] shows that the expansion's component has
    /// no zero on the step; the ends are `eval_head`'s.
    fn head_ends_if_root_free(&self, t0: f64, t1: f64, rate: usize, ends: &mut [f64]) -> bool {
        let tr = self.traj;
        let n = ends.len() / 2;
        let q = self.model.quadrature_start();
        if n > q || rate >= q || 2 * n != ends.len() {
            return false;
        }
        if !super::expansion_sign::keeps_sign(tr, rate, t0 - tr.t_a, t1 - tr.t_a) {
            return false;
        }
        let (a, b) = ends.split_at_mut(n);
        tr.z_head_at(t0, a);
        tr.z_head_at(t1, b);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::{WG, WGK, XGK};

    /// `sum w f(x)` over the symmetric nodes.
    fn apply(nodes: &[(f64, f64)], p: i32) -> f64 {
        nodes
            .iter()
            .map(|&(x, w)| {
                if x == 0.0 {
                    w * 0f64.powi(p)
                } else {
                    w * (x.powi(p) + (-x).powi(p))
                }
            })
            .sum()
    }

    #[test]
    fn kronrod_rule_is_exact_to_degree_22_and_gauss_to_13() {
        let k: Vec<(f64, f64)> = XGK.iter().copied().zip(WGK).collect();
        let g: Vec<(f64, f64)> = (0..4).map(|i| (XGK[2 * i + 1], WG[i])).collect();
        for p in 0..=22 {
            let exact = if p % 2 == 0 {
                2.0 / (p as f64 + 1.0)
            } else {
                0.0
            };
            assert!((apply(&k, p) - exact).abs() < 1e-15, "K15 x^{p}");
            if p <= 13 {
                assert!((apply(&g, p) - exact).abs() < 1e-15, "G7 x^{p}");
            }
        }
        assert!(
            (apply(&g, 14) - 2.0 / 15.0).abs() > 1e-6,
            "G7 is not exact at 14"
        );
    }
}
