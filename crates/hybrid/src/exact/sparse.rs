//! A sparse square matrix (its nonzero entries row by row) and its products with a vector,
//! with the arithmetic of the dense sums: the matrices of the loops here are mostly zeros
//! (held inputs and the constant have zero rows, positions one unit entry), and so are the
//! exponentials of their plant blocks' couplings.

/// A matrix as its nonzero entries, row by row (`M` of the loops here is mostly zeros: held
/// inputs and the constant have zero rows, positions one unit entry), and its products.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Sparse {
    /// End of each row's entries in `entries` (`n` long; a row starts where the last ended).
    ends: Vec<usize>,
    /// `(column, value)` of the nonzero entries, row by row, columns ascending.
    entries: Vec<(usize, f64)>,
}

impl Sparse {
    /// The nonzero entries of the row-major `n` x `n` matrix `m`.
    pub fn from_dense(m: &[f64], n: usize) -> Self {
        let mut s = Sparse {
            ends: Vec::with_capacity(n),
            ..Sparse::default()
        };
        for row in m.chunks(n) {
            s.entries.extend(
                row.iter()
                    .enumerate()
                    .filter(|(_, v)| **v != 0.0)
                    .map(|(j, &v)| (j, v)),
            );
            s.ends.push(s.entries.len());
        }
        s
    }

    /// `out = M v`, or with `abs`, `|M| v` (entrywise absolute values of `M`): each row's sum
    /// of its nonzero products in column order from `-0.0`, the arithmetic of
    /// `iter().map(..).sum()` (the same sums as the dense product, zero terms left out).
    #[inline]
    fn product<const ABS: bool>(&self, v: &[f64], out: &mut [f64]) {
        let mut start = 0;
        for (o, &end) in out.iter_mut().zip(&self.ends) {
            let mut sum = -0.0;
            for &(j, c) in &self.entries[start..end] {
                sum += if ABS { c.abs() } else { c } * v[j];
            }
            *o = sum;
            start = end;
        }
    }

    /// `out = M v`.
    #[inline]
    pub fn mat_vec(&self, v: &[f64], out: &mut [f64]) {
        self.product::<false>(v, out);
    }

    /// `out = |M| v` (entrywise absolute values of `M`).
    pub fn abs_mat_vec(&self, v: &[f64], out: &mut [f64]) {
        self.product::<true>(v, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sparse_products_are_the_dense_sums_bit_for_bit() {
        // A row of zeros (its sum is -0.0, as the iterator sum of nothing), a row whose
        // products are +0 and -0, and rows with cancellations, against the sum in column
        // order of the dense row's nonzero products.
        let n = 5;
        let m = [
            0.0, 0.0, 0.0, 0.0, 0.0, //
            1.0, 0.0, -1.0, 0.0, 0.0, //
            0.1, 0.2, 0.3, -0.6, 1e-17, //
            -3.0, 0.0, 0.0, 7.5, 0.0, //
            1e300, -1e300, 0.0, 1.0, 2.0, //
        ];
        let v = [0.0, -0.5, -0.0, 1.0 / 3.0, 0.7];
        let sp = Sparse::from_dense(&m, n);
        let (mut out, mut abs) = ([1.0; 5], [1.0; 5]);
        sp.mat_vec(&v, &mut out);
        sp.abs_mat_vec(&v, &mut abs);
        for i in 0..n {
            let row = &m[i * n..(i + 1) * n];
            let want: f64 = row
                .iter()
                .zip(&v)
                .filter(|(c, _)| **c != 0.0)
                .map(|(c, x)| c * x)
                .sum();
            let want_abs: f64 = row
                .iter()
                .zip(&v)
                .filter(|(c, _)| **c != 0.0)
                .map(|(c, x)| c.abs() * x)
                .sum();
            assert_eq!(
                out[i].to_bits(),
                want.to_bits(),
                "row {i}: {} vs {want}",
                out[i]
            );
            assert_eq!(abs[i].to_bits(), want_abs.to_bits(), "row {i}");
        }
        assert_eq!(out[0].to_bits(), (-0.0f64).to_bits());
    }
}
