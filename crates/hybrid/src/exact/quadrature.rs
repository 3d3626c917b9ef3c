//! Quadratures along the exact trajectory: the components `q..` of the state are integrals of
//! [`crate::HybridModel::flow`]'s integrands. Where the model gives them as sums of products of
//! affine forms ([`crate::AffineModel::quadrature_terms`]) they are integrated in closed form on
//! the chunk's expansion ([`ChunkForms`]); otherwise by adaptive Gauss–Kronrod 7/15 quadrature
//! on the exact `z(t)` of a chunk, between the located kinks (where each integrand is smooth).

use crate::dense::ContinuousExtension;
use crate::model::HybridModel;
use crate::sliding::SlidingState;

use super::phase::{Products, SparseRow};
use super::propagator::Taylor;

/// The antiderivatives of the quadratures' integrands on one chunk, in closed form: with
/// `z(t_a + s) = sum_k v_k s^k` (the chunk's expansion), a term `(a . z)(b . z)` is the
/// polynomial `sum_m (sum_{j+k=m} (a . v_j)(b . v_k)) s^m`, and its antiderivative from the
/// chunk's start is `F(s) = sum_m c_m s^(m+1) / (m+1)`; `int_s0^s1 = F(s1) - F(s0)`. Exact to
/// the expansion's tail (below `2^-60 |z|`), to the products left out (below, each under
/// `2^-60` of the term's size over the chunk, together as much) and rounding.
///
/// The cost is the products `(a . v_j)(b . v_k)`, `O(K^2)` per quadratic term and chunk (the
/// largest part of the engine's work on the paper files, where every chunk has three to five
/// such terms). Three things keep it down: each distinct product is formed once for every
/// component that integrates it (`phase::Products`); a square `(a . z)^2` sums each pair
/// `j < k` once, doubled; and a pair whose bound `A_j B_k` (`A_j = |a . v_j| h^j`, the
/// chunk length `h`) is below `tau = 2^-60 (sum A)(sum B) / (K + 1)^2` is left out: its
/// contribution to `F` over the chunk is at most `h A_j B_k`, so all of them together at
/// most `2^-60 h (sum A)(sum B)`, the size of the expansion's own tail. With the expansion's
/// terms falling like `1 / k!` past the chunk's radius, about half the pairs are left out.
#[derive(Debug, Clone, Default)]
pub(crate) struct ChunkForms {
    t_a: f64,
    /// Coefficients of `F` per component (`stride` each), from `s^0` (always 0) up.
    f: Vec<f64>,
    stride: usize,
    /// Per component: one past its highest coefficient that may be nonzero.
    top: Vec<usize>,
    alpha: Vec<f64>,
    beta: Vec<f64>,
    /// The product's coefficients, and the bounds `A_j`, suffix maxima of `B_k`.
    prod: Vec<f64>,
    size_a: Vec<f64>,
    max_b: Vec<f64>,
}

/// `(row . v_k)` for `k = 0..=K` into `out`, trailing zeros dropped. A row on components
/// that do not move over the chunk (the constant, held inputs: `Taylor::spread` zero, so
/// every `v_k` with `k >= 1` is zero there) is its value at the start alone.
fn projections(row: &SparseRow, t: &Taylor, out: &mut Vec<f64>) {
    let n = t.nz;
    out.clear();
    if row.iter().all(|&(i, _)| t.spread[i] == 0.0) {
        out.push(row.iter().map(|&(i, c)| c * t.v[i]).sum::<f64>());
        if out[0] == 0.0 {
            out.clear();
        }
        return;
    }
    out.extend((0..=t.degree).map(|k| {
        let v = &t.v[k * n..(k + 1) * n];
        row.iter().map(|&(i, c)| c * v[i]).sum::<f64>()
    }));
    while out.last() == Some(&0.0) {
        out.pop();
    }
}

/// Relative size below which a pair of a product is left out ([`ChunkForms`]), before the
/// division by the number of pairs.
const PAIR_CUTOFF: f64 = f64::EPSILON / 256.0;

impl ChunkForms {
    /// The antiderivatives of `terms` (components `0..nq` from `q`) on the chunk `t`.
    pub fn build(&mut self, t: &Taylor, terms: &Products, nq: usize) {
        self.t_a = t.t_a;
        self.stride = 2 * t.degree + 2;
        self.f.clear();
        self.f.resize(nq * self.stride, 0.0);
        self.top.clear();
        self.top.resize(nq, 1);
        let (mut alpha, mut beta) = (
            std::mem::take(&mut self.alpha),
            std::mem::take(&mut self.beta),
        );
        for p in &terms.list {
            projections(&p.a, t, &mut alpha);
            let square = p.a == p.b;
            if !square {
                projections(&p.b, t, &mut beta);
            }
            let b = if square { &alpha } else { &beta };
            let len = self.product(&alpha, b, square, t.len);
            for &c in &p.components {
                let f = &mut self.f[c * self.stride..(c + 1) * self.stride];
                for (o, v) in f[1..=len].iter_mut().zip(&self.prod) {
                    *o += v;
                }
                self.top[c] = self.top[c].max(len + 1);
            }
        }
        self.alpha = alpha;
        self.beta = beta;
        for (f, &top) in self.f.chunks_mut(self.stride).zip(&self.top) {
            for (m, c) in f[..top].iter_mut().enumerate().skip(1) {
                *c /= m as f64;
            }
        }
    }

    /// The coefficients of `(sum_j a_j s^j)(sum_k b_k s^k)` into `prod` (`b` is `a` if
    /// `square`), the pairs below the cutoff left out ([`ChunkForms`]) over a chunk of `h`
    /// seconds; returns how many coefficients `prod` holds.
    fn product(&mut self, a: &[f64], b: &[f64], square: bool, h: f64) -> usize {
        self.prod.clear();
        if a.is_empty() || b.is_empty() {
            return 0;
        }
        self.prod.resize(a.len() + b.len() - 1, 0.0);
        if a.len() == 1 || b.len() == 1 {
            // A linear term (or a constant): every pair kept, O(K).
            let (c, p) = if a.len() == 1 { (a[0], b) } else { (b[0], a) };
            for (o, v) in self.prod.iter_mut().zip(p) {
                *o = c * v;
            }
            return self.prod.len();
        }
        let sizes = |c: &[f64], out: &mut Vec<f64>| {
            out.clear();
            let mut hk = 1.0;
            out.extend(c.iter().map(|v| {
                let s = v.abs() * hk;
                hk *= h;
                s
            }));
        };
        sizes(a, &mut self.size_a);
        sizes(b, &mut self.max_b);
        let total: f64 = self.size_a.iter().sum::<f64>() * self.max_b.iter().sum::<f64>();
        let tau = PAIR_CUTOFF * total / (a.len() * b.len()) as f64;
        // Suffix maxima: every pair (j, k') with k' past the first k whose maximum is below
        // tau / A_j is below the cutoff.
        for k in (0..b.len().saturating_sub(1)).rev() {
            self.max_b[k] = self.max_b[k].max(self.max_b[k + 1]);
        }
        let prod = &mut self.prod;
        let mut used = 0;
        for (j, (&aj, &sa)) in a.iter().zip(&self.size_a).enumerate() {
            let keep = self.max_b.partition_point(|&m| sa * m >= tau);
            if square {
                // Pairs k > j once, doubled; the diagonal once.
                if keep > j {
                    prod[2 * j] += aj * aj;
                    for (k, &bk) in b.iter().enumerate().take(keep).skip(j + 1) {
                        prod[j + k] += 2.0 * (aj * bk);
                    }
                }
            } else {
                for (o, &bk) in prod[j..j + keep].iter_mut().zip(b) {
                    *o += aj * bk;
                }
            }
            if keep > 0 {
                used = used.max(j + keep);
            }
        }
        used
    }

    /// `F_j(s)` of component `j` at `s = t - t_a` (Horner).
    fn antiderivative(&self, j: usize, t: f64) -> f64 {
        let s = t - self.t_a;
        self.f[j * self.stride..j * self.stride + self.top[j]]
            .iter()
            .rev()
            .fold(0.0, |acc, c| acc * s + c)
    }

    /// Adds `int_a^b` of every component's integrand to `out`.
    pub fn integrate(&self, a: f64, b: f64, out: &mut [f64]) {
        for (j, o) in out.iter_mut().enumerate() {
            *o += self.antiderivative(j, b) - self.antiderivative(j, a);
        }
    }
}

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
    use super::super::phase::{Products, SparseTerm};
    use super::super::propagator::{norm_inf, Sparse, Taylor};
    use super::{ChunkForms, WG, WGK, XGK};

    /// The closed-form quadratures on a rotation, `z = [cos s, -sin s, 1]` from `t_a = 2 s`
    /// over a chunk of 1.5 s, against the integrals by hand: a square, a product that two
    /// components integrate (and that one of them has twice, once as `(b, a)`), a linear
    /// term; the distinct products are three.
    #[test]
    fn chunk_forms_integrate_products_of_the_rotation_exactly() {
        let m = [0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let mut t = Taylor::default();
        t.build(
            &Sparse::from_dense(&m, 3),
            norm_inf(&m, 3),
            2.0,
            1.5,
            &[1.0, 0.0, 1.0],
        );
        let (x, y, one) = (vec![(0, 1.0)], vec![(1, 1.0)], vec![(2, 1.0)]);
        let term = |component: usize, a: &Vec<(usize, f64)>, b: &Vec<(usize, f64)>| SparseTerm {
            component,
            a: a.clone(),
            b: b.clone(),
        };
        let terms = [
            term(0, &x, &x),
            term(1, &x, &y),
            term(2, &x, &y),
            term(2, &y, &x),
            term(3, &x, &one),
        ];
        let products = Products::new(&terms);
        assert_eq!(products.list.len(), 3);
        let mut f = ChunkForms::default();
        f.build(&t, &products, 4);
        let (a, b) = (0.4, 1.3);
        let mut out = [0.0; 4];
        f.integrate(2.0 + a, 2.0 + b, &mut out);
        let cos2 = |s: f64| s / 2.0 + (2.0 * s).sin() / 4.0;
        let cross = |s: f64| -s.sin().powi(2) / 2.0;
        let want = [
            cos2(b) - cos2(a),
            cross(b) - cross(a),
            2.0 * (cross(b) - cross(a)),
            b.sin() - a.sin(),
        ];
        for (k, (g, w)) in out.iter().zip(want).enumerate() {
            assert!((g - w).abs() < 4e-16, "component {k}: {g} vs {w}");
        }
    }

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
