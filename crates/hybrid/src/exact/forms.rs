//! The quadratures' closed forms on a chunk ([`ChunkForms`]): where the model gives its
//! integrands as sums of products of affine forms ([`crate::AffineModel::quadrature_terms`]),
//! each product is a polynomial on the chunk's Taylor expansion, integrated exactly (to the
//! expansion's tail and rounding). The adaptive rule for the other integrands, and the
//! quadratures' evaluation along a chunk, are in `quadrature.rs`.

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
        // The pairs kept for `j` are the prefix of `max_b` (nonincreasing) with
        // `A_j max_b[k] >= tau`: its length is found by moving the last `j`'s up or down
        // (the sizes fall with `j`, so it moves little), the same count as a binary search.
        let max_b = &self.max_b;
        let mut keep = max_b.len();
        for (j, (&aj, &sa)) in a.iter().zip(&self.size_a).enumerate() {
            while keep > 0 && sa * max_b[keep - 1] < tau {
                keep -= 1;
            }
            while keep < max_b.len() && sa * max_b[keep] >= tau {
                keep += 1;
            }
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

#[cfg(test)]
mod tests {
    use super::super::phase::{Products, SparseTerm};
    use super::super::propagator::{norm_inf, Sparse, Taylor};
    use super::ChunkForms;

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

    /// The kept pairs of a product against their definition (`ChunkForms`: pair `(j, k)`
    /// kept where `A_j max_{k' >= k} B_k' >= tau`), term by term in the same order, on
    /// coefficients that fall like a chunk's, alternate with zeros (a rotation), or grow
    /// and fall again: the same coefficients to the bit and the same length.
    #[test]
    fn product_keeps_exactly_the_pairs_above_the_cutoff() {
        let falling: Vec<f64> = (0..24)
            .map(|k| 3.0f64.powi(k) / (1..=k).map(f64::from).product::<f64>())
            .collect();
        let alternating: Vec<f64> = falling
            .iter()
            .enumerate()
            .map(|(k, v)| if k % 2 == 1 { 0.0 } else { -v })
            .collect();
        let hump: Vec<f64> = (0..20)
            .map(|k| ((k as f64) - 6.0).powi(2).recip().min(4.0) * 1e-3f64.powi(k / 5))
            .collect();
        let cases = [
            (&falling, &falling, true, 0.9),
            (&falling, &alternating, false, 0.9),
            (&alternating, &alternating, true, 1.3),
            (&hump, &falling, false, 0.5),
            (&alternating, &hump, false, 2.0),
        ];
        for (n, (a, b, square, h)) in cases.into_iter().enumerate() {
            let b = if square { a } else { b };
            let mut f = ChunkForms::default();
            let len = f.product(a, b, square, h);
            // The definition, pair by pair.
            let size = |c: &[f64]| -> Vec<f64> {
                c.iter()
                    .enumerate()
                    .map(|(k, v)| v.abs() * h.powi(k as i32))
                    .collect()
            };
            let (sa, sb) = (size(a), size(b));
            let total: f64 = sa.iter().sum::<f64>() * sb.iter().sum::<f64>();
            let tau = super::PAIR_CUTOFF * total / (a.len() * b.len()) as f64;
            let max_b: Vec<f64> = (0..b.len())
                .map(|k| sb[k..].iter().fold(0.0, |m: f64, v| m.max(*v)))
                .collect();
            let mut want = vec![0.0; a.len() + b.len() - 1];
            let mut used = 0;
            let mut left_out = 0;
            for j in 0..a.len() {
                let keep = (0..b.len()).filter(|&k| sa[j] * max_b[k] >= tau).count();
                left_out += b.len() - keep;
                if square {
                    if keep > j {
                        want[2 * j] += a[j] * a[j];
                        for k in j + 1..keep {
                            want[j + k] += 2.0 * (a[j] * b[k]);
                        }
                    }
                } else {
                    for k in 0..keep {
                        want[j + k] += a[j] * b[k];
                    }
                }
                if keep > 0 {
                    used = used.max(j + keep);
                }
            }
            assert!(left_out > 0, "case {n}: the cutoff leaves pairs out");
            assert_eq!(len, used, "case {n}");
            for (k, (g, w)) in f.prod[..len].iter().zip(&want).enumerate() {
                assert_eq!(g.to_bits(), w.to_bits(), "case {n}, coefficient {k}");
            }
        }
    }
}
