//! Propagating `z' = M z` exactly: `expm(M h)` from nalgebra, cached per `(M, h)`, and the
//! Taylor (Krylov) expansion `z(t_a + s) = sum_k v_k s^k`, `v_k = M^k z(t_a) / k!`, of one
//! chunk, with a bound on what its truncation leaves out.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

pub(crate) use super::sparse::Sparse;

/// Low mantissa bits of a chunk length dropped in the cache key: lengths that differ only in
/// them (sample periods `t_{k+1} - t_k` computed in floating point) share one `expm(M h_key)`,
/// and the rest `d = h - h_key < 2^-28 h` is applied as `I + d M + d^2 M^2 / 2` (its
/// truncation `(|M| d)^3 / 6 < 1e-25` for `|M| h <= 2`).
const KEY_DROPPED_BITS: u32 = 24;

/// Largest Taylor degree of a chunk.
pub(crate) const MAX_DEGREE: usize = 40;

/// `out = c M` (a row times the row-major matrix).
pub(crate) fn row_mat(c: &[f64], m: &[f64], out: &mut [f64]) {
    let n = c.len();
    out.fill(0.0);
    for (i, &ci) in c.iter().enumerate() {
        if ci != 0.0 {
            for (o, a) in out.iter_mut().zip(&m[i * n..(i + 1) * n]) {
                *o += ci * a;
            }
        }
    }
}

/// The induced infinity norm of a row-major `n` x `n` matrix: the largest absolute row sum.
pub(crate) fn norm_inf(m: &[f64], n: usize) -> f64 {
    (0..n)
        .map(|i| m[i * n..(i + 1) * n].iter().map(|a| a.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// A hash of a matrix's bits (the cache key of its exponentials): a multiply-rotate mix of
/// every entry's bits (no cryptographic strength needed: a collision is detected by
/// comparing the stored matrix, [`ExpmCache::propagate`]).
pub(crate) fn matrix_hash(m: &[f64]) -> u64 {
    const K: u64 = 0x517c_c1b7_2722_0a95;
    m.iter().fold(0xcbf2_9ce4_8422_2325, |h: u64, v| {
        (h.rotate_left(5) ^ v.to_bits()).wrapping_mul(K)
    })
}

/// A hasher that passes a `u64` key through: the keys of [`ExpmCache`] are hashes already.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct KeyHasher(u64);

impl Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(8) ^ u64::from(b)).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        }
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = v;
    }
}

/// The exponentials of one matrix, by chunk-length key.
#[derive(Debug, Clone, Default)]
pub(crate) struct Lengths {
    exps: Vec<(u64, Sparse)>,
    /// Length keys asked for once and declined (the most recent [`MAX_LENGTHS`]).
    once: Vec<u64>,
}

/// A matrix and its exponentials.
#[derive(Debug, Clone)]
struct MatrixEntry {
    key: u64,
    m: Vec<f64>,
    lengths: Lengths,
}

/// How [`Lengths::propagate`] served a chunk.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Served {
    /// From a cached exponential.
    Hit,
    /// By an exponential computed now (and cached).
    Computed,
    /// Not at all: the length was met for the first time; `z1` is left to the caller.
    Declined,
}

/// `expm(M h)` per `(M, h)`: a few matrices of a run (its modes) times a few chunk lengths
/// (the full chunk, the sample period, the stretch to a time event).
///
/// A matrix is found by its hash and then compared entry by entry with the stored copy
/// (a collision replaces the stored matrix). A kept phase of the engine's phase cache (whose
/// matrix never changes while it is kept) is found by its index instead once its matrix has
/// been compared: a sampled loop propagates a chunk of one of a few phases at every sample,
/// and the full compare of `M` was a third of the propagation's work.
#[derive(Debug, Clone, Default)]
pub(crate) struct ExpmCache {
    entries: Vec<MatrixEntry>,
    index: HashMap<u64, usize, BuildHasherDefault<KeyHasher>>,
    /// Per kept phase index: its entry in `entries`, valid for the phase list of `epoch`.
    by_phase: Vec<Option<usize>>,
    epoch: u64,
}

/// Largest number of matrices kept (the cache is cleared past it).
const MAX_MATRICES: usize = 512;
/// Largest number of chunk lengths kept per matrix (the oldest is dropped past it).
const MAX_LENGTHS: usize = 16;

/// A kept phase as [`ExpmCache::propagate`] knows it: its index in the phase cache, and the
/// epoch of that cache's list (a number that changes whenever the list is cleared, so that an
/// index may stand for another phase, [`super::sampled::Fast::epoch`]).
pub(crate) type PhaseId = (usize, u64);

impl ExpmCache {
    /// `z1 = expm(M h) z0` for the matrix `m` (`n` x `n`, hash `key`) of the kept phase
    /// `phase` (or of a phase that is not kept, `None`): the matrix's entry (by the phase's
    /// index once its matrix was compared with the stored copy, else by hash and compare),
    /// then [`Lengths::propagate`].
    #[allow(clippy::too_many_arguments)]
    pub fn propagate(
        &mut self,
        phase: Option<PhaseId>,
        (m, sp): (&[f64], &Sparse),
        key: u64,
        h: (f64, bool),
        z0: &[f64],
        z1: &mut [f64],
        scratch: &mut [f64],
    ) -> Served {
        let e = self.entry(phase, m, key);
        self.entries[e]
            .lengths
            .propagate((m, sp), h, z0, z1, scratch)
    }

    /// The index in `entries` of the matrix `m` (hash `key`) of `phase`, added if new.
    fn entry(&mut self, phase: Option<PhaseId>, m: &[f64], key: u64) -> usize {
        if let Some((_, epoch)) = phase {
            if epoch != self.epoch {
                self.by_phase.clear();
                self.epoch = epoch;
            }
        }
        let known = phase.and_then(|(i, _)| self.by_phase.get(i).copied().flatten());
        if let Some(e) = known {
            debug_assert!(self.entries[e].m == m, "a kept phase's matrix changed");
            return e;
        }
        let e = match self.index.get(&key) {
            Some(&e) => {
                if self.entries[e].m != m {
                    // A hash collision: this matrix replaces the other, and the phases that
                    // had the other are looked up again.
                    self.entries[e].m = m.to_vec();
                    self.entries[e].lengths = Lengths::default();
                    self.by_phase.clear();
                }
                e
            }
            None => {
                if self.entries.len() >= MAX_MATRICES {
                    self.entries.clear();
                    self.index.clear();
                    self.by_phase.clear();
                }
                self.entries.push(MatrixEntry {
                    key,
                    m: m.to_vec(),
                    lengths: Lengths::default(),
                });
                self.index.insert(key, self.entries.len() - 1);
                self.entries.len() - 1
            }
        };
        debug_assert_eq!(self.entries[e].key, key);
        if let Some((i, _)) = phase {
            if self.by_phase.len() <= i {
                self.by_phase.resize(i + 1, None);
            }
            self.by_phase[i] = Some(e);
        }
        e
    }
}

impl Lengths {
    /// `z1 = expm(M h) z0` for the matrix `m` (`n` x `n`) these exponentials belong to, using
    /// `scratch` (`2 n`). With `decline_new`, a chunk length not met before is declined (and
    /// remembered: the second time it is computed and cached), since one chunk of a length
    /// that never recurs (the stretch from an event to the next sample) is cheaper on the
    /// chunk's Taylor expansion than with a new exponential.
    pub fn propagate(
        &mut self,
        (m, sp): (&[f64], &Sparse),
        (h, decline_new): (f64, bool),
        z0: &[f64],
        z1: &mut [f64],
        scratch: &mut [f64],
    ) -> Served {
        let n = z0.len();
        let h_bits = h.to_bits() & !((1u64 << KEY_DROPPED_BITS) - 1);
        let h_key = f64::from_bits(h_bits);
        let entry = self;
        let cached = entry.exps.iter().position(|(b, _)| *b == h_bits);
        if cached.is_none() && decline_new {
            match entry.once.iter().position(|b| *b == h_bits) {
                Some(p) => {
                    entry.once.remove(p);
                }
                None => {
                    if entry.once.len() >= MAX_LENGTHS {
                        entry.once.remove(0);
                    }
                    entry.once.push(h_bits);
                    return Served::Declined;
                }
            }
        }
        let (hit, e) = match cached {
            Some(p) => (Served::Hit, &entry.exps[p].1),
            None => {
                let scaled = nalgebra::DMatrix::from_row_slice(n, n, m) * h_key;
                let ex = scaled.exp();
                // Row-major copy of the column-major nalgebra matrix.
                let mut e = vec![0.0; n * n];
                for i in 0..n {
                    for j in 0..n {
                        e[i * n + j] = ex[(i, j)];
                    }
                }
                if entry.exps.len() >= MAX_LENGTHS {
                    entry.exps.remove(0);
                }
                entry.exps.push((h_bits, Sparse::from_dense(&e, n)));
                (Served::Computed, &entry.exps.last().expect("just pushed").1)
            }
        };
        e.mat_vec(z0, z1);
        let d = h - h_key;
        if d != 0.0 {
            // expm(M h) = expm(M d) expm(M h_key), expm(M d) = I + d M + d^2 M^2 / 2 to rounding.
            let (a, b) = scratch.split_at_mut(n);
            sp.mat_vec(z1, a);
            sp.mat_vec(a, b);
            for i in 0..n {
                z1[i] += d * a[i] + 0.5 * d * d * b[i];
            }
        }
        hit
    }
}

/// The Taylor expansion of one chunk: `z(t_a + s) = sum_{k <= K} v_k s^k` on `[0, len]`.
#[derive(Debug, Clone, Default)]
pub(crate) struct Taylor {
    /// Expansion point (s).
    pub t_a: f64,
    /// Chunk length (s).
    pub len: f64,
    /// Augmented dimension `N`.
    pub nz: usize,
    /// Degree `K`.
    pub degree: usize,
    /// `v_0..v_K`, each `N` long, back to back.
    pub v: Vec<f64>,
    /// `|M|_inf` of the chunk's matrix.
    pub rho: f64,
    /// `|z(t_a)|_inf`.
    pub z_norm: f64,
    /// Bound on `|sum_{k > K} v_k s^k|_inf` over the chunk (units of z).
    pub tail_val: f64,
    /// Bound on its derivative (units of z per second).
    pub tail_der: f64,
    /// `sum_k |v_k|_inf len^k`: the size of the terms summed (units of z), which scales the
    /// rounding allowance.
    pub magnitude: f64,
    /// Per component `i`: `sum_{1 <= k <= K} |v_k[i]| len^k`, a bound on how far the
    /// polynomial's component moves from `z(t_a)[i]` over the chunk (units of z).
    pub spread: Vec<f64>,
}

impl Taylor {
    /// Builds the expansion of `z' = M z` from `z0` at `t_a` over `len > 0` seconds, to the
    /// smallest degree `K` whose tail is below `2^-60 |z0|_inf`: since
    /// `v_{K+j} = M^j v_K K! / (K+j)!`, `|v_{K+j}| len^(K+j) <= n_K r^j` with
    /// `n_K = |v_K|_inf len^K` and `r = |M|_inf len / (K + 1)`, so the tail is at most
    /// `n_K r / (1 - r)`; a `v_K` that is exactly zero (a nilpotent `M`) makes the expansion
    /// exact.
    pub fn build(&mut self, m: &Sparse, rho: f64, t_a: f64, len: f64, z0: &[f64]) {
        let n = z0.len();
        self.t_a = t_a;
        self.len = len;
        self.nz = n;
        self.rho = rho;
        self.z_norm = z0.iter().fold(0.0, |a, b| a.max(b.abs()));
        self.v.resize((MAX_DEGREE + 1) * n, 0.0);
        self.v[..n].copy_from_slice(z0);
        self.spread.clear();
        self.spread.resize(n, 0.0);
        let target = self.z_norm * f64::EPSILON / 256.0;
        self.magnitude = self.z_norm;
        self.degree = MAX_DEGREE;
        self.tail_val = f64::INFINITY;
        self.tail_der = f64::INFINITY;
        let mut len_k = 1.0;
        for k in 1..=MAX_DEGREE {
            let (done, rest) = self.v.split_at_mut(k * n);
            let prev = &done[(k - 1) * n..];
            let cur = &mut rest[..n];
            m.mat_vec(prev, cur);
            let inv = 1.0 / k as f64;
            let mut norm = 0.0f64;
            len_k *= len;
            for (c, sp) in cur.iter_mut().zip(self.spread.iter_mut()) {
                *c *= inv;
                norm = norm.max(c.abs());
                *sp += c.abs() * len_k;
            }
            let nk = norm * len_k;
            if nk == 0.0 {
                // M^k z0 = 0: every later term vanishes, the polynomial is the solution.
                self.degree = k - 1;
                self.tail_val = 0.0;
                self.tail_der = 0.0;
                break;
            }
            self.magnitude += nk;
            let r = rho * len / (k as f64 + 1.0);
            if r < 1.0 {
                let tail = nk * r / (1.0 - r);
                if (k >= 2 && tail <= target) || k == MAX_DEGREE {
                    self.degree = k;
                    self.tail_val = tail;
                    self.tail_der =
                        nk / len * (k as f64 * r / (1.0 - r) + r / ((1.0 - r) * (1.0 - r)));
                    break;
                }
            }
        }
        self.v.truncate((self.degree + 1) * n);
    }

    /// `z(t)` into `out` (Horner in `s = t - t_a`).
    pub fn z_at(&self, t: f64, out: &mut [f64]) {
        let n = self.nz;
        let s = t - self.t_a;
        out.copy_from_slice(&self.v[self.degree * n..(self.degree + 1) * n]);
        for k in (0..self.degree).rev() {
            let vk = &self.v[k * n..(k + 1) * n];
            for (o, a) in out.iter_mut().zip(vk) {
                *o = *o * s + a;
            }
        }
    }

    /// The leading `out.len()` components of `z(t)` into `out` (Horner in `s = t - t_a`, the
    /// same arithmetic per component as [`Taylor::z_at`]).
    pub fn z_head_at(&self, t: f64, out: &mut [f64]) {
        let n = self.nz;
        let m = out.len();
        let s = t - self.t_a;
        out.copy_from_slice(&self.v[self.degree * n..self.degree * n + m]);
        for k in (0..self.degree).rev() {
            let vk = &self.v[k * n..k * n + m];
            for (o, a) in out.iter_mut().zip(vk) {
                *o = *o * s + a;
            }
        }
    }

    /// The coefficients `a_k = c . v_k` of the guard factor `c . z(t_a + s)` into `out`
    /// (`K + 1` long).
    pub fn coefficients(&self, c: &[(usize, f64)], out: &mut Vec<f64>) {
        let n = self.nz;
        out.clear();
        out.extend((0..=self.degree).map(|k| {
            let v = &self.v[k * n..(k + 1) * n];
            c.iter().map(|&(i, a)| a * v[i]).sum::<f64>()
        }));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tail_bound_covers_the_truncation() {
        // z' = [[0, 1], [-1, 0]] z over 2 s: the degree-K sum against the rotation.
        let m = [0.0, 1.0, -1.0, 0.0];
        let mut t = Taylor::default();
        t.build(
            &Sparse::from_dense(&m, 2),
            norm_inf(&m, 2),
            0.0,
            2.0,
            &[1.0, 0.0],
        );
        assert!(t.degree > 10 && t.degree < MAX_DEGREE, "{}", t.degree);
        assert!(t.tail_val > 0.0 && t.tail_val < 1e-18, "{}", t.tail_val);
        // The first omitted term alone, |v_{K+1}| 2^(K+1) = 2^(K+1) / (K+1)!, is within it.
        let first = (1..=t.degree + 1).fold(1.0, |p, j| p * 2.0 / j as f64);
        assert!(first <= t.tail_val, "{first:e} vs {:e}", t.tail_val);
        // A nilpotent matrix (x'' = -g): the expansion stops at degree 2, exactly.
        let m = [0.0, 1.0, 0.0, 0.0, 0.0, -9.81, 0.0, 0.0, 0.0];
        let mut t = Taylor::default();
        t.build(
            &Sparse::from_dense(&m, 3),
            norm_inf(&m, 3),
            0.0,
            0.2,
            &[10.0, 0.0, 1.0],
        );
        assert_eq!((t.degree, t.tail_val), (2, 0.0));
        let mut z = [0.0; 3];
        t.z_at(0.2, &mut z);
        assert_eq!(z, [10.0 - 0.5 * 9.81 * 0.04, -9.81 * 0.2, 1.0]);
    }

    #[test]
    fn cached_and_corrected_propagation_matches_the_rotation() {
        // z' = [[0, 1], [-1, 0]] z: a rotation by h.
        let m = [0.0, 1.0, -1.0, 0.0];
        let mut cache = ExpmCache::default();
        let key = matrix_hash(&m);
        let sp = Sparse::from_dense(&m, 2);
        let mut z1 = [0.0; 2];
        let mut scratch = [0.0; 4];
        for (i, &h) in [0.01, 0.01 + 1e-17, 0.3, 0.01].iter().enumerate() {
            let hit = cache.propagate(
                None,
                (&m, &sp),
                key,
                (h, false),
                &[1.0, 0.0],
                &mut z1,
                &mut scratch,
            );
            let want = if i == 1 || i == 3 {
                Served::Hit
            } else {
                Served::Computed
            };
            assert_eq!(hit, want, "{i}");
            assert!((z1[0] - h.cos()).abs() < 4e-16 && (z1[1] + h.sin()).abs() < 4e-16);
        }
        // Declining new lengths: the first request of 0.2 s is declined, the second computes.
        let served: Vec<Served> = (0..3)
            .map(|_| {
                cache.propagate(
                    None,
                    (&m, &sp),
                    key,
                    (0.2, true),
                    &[1.0, 0.0],
                    &mut z1,
                    &mut scratch,
                )
            })
            .collect();
        assert_eq!(served, [Served::Declined, Served::Computed, Served::Hit]);
        assert!((z1[0] - 0.2f64.cos()).abs() < 4e-16);
        // A cached length is served at once.
        let s = cache.propagate(
            None,
            (&m, &sp),
            key,
            (0.3, true),
            &[1.0, 0.0],
            &mut z1,
            &mut scratch,
        );
        assert_eq!(s, Served::Hit);
        let mut t = Taylor::default();
        t.build(
            &Sparse::from_dense(&m, 2),
            norm_inf(&m, 2),
            1.0,
            2.0,
            &[1.0, 0.0],
        );
        let mut z = [0.0; 2];
        t.z_at(3.0, &mut z);
        assert!((z[0] - 2f64.cos()).abs() < 1e-15 && (z[1] + 2f64.sin()).abs() < 1e-15);
    }

    #[test]
    fn a_phase_index_finds_its_matrix_until_the_phase_list_is_cleared_and_collisions_are_told_apart(
    ) {
        // A rotation and a decay: expm(h R) [1, 0] = [cos h, -sin h], expm(h D) [1, 0] = [e^-h, 0].
        let rot = [0.0, 1.0, -1.0, 0.0];
        let decay = [-1.0, 0.0, 0.0, -1.0];
        let (sr, sd) = (Sparse::from_dense(&rot, 2), Sparse::from_dense(&decay, 2));
        let mut cache = ExpmCache::default();
        let mut scratch = [0.0; 4];
        let h = 0.25;
        let mut run = |cache: &mut ExpmCache, phase, m: &[f64], sp: &Sparse, key| {
            let mut z1 = [0.0; 2];
            let s = cache.propagate(
                phase,
                (m, sp),
                key,
                (h, false),
                &[1.0, 0.0],
                &mut z1,
                &mut scratch,
            );
            assert_ne!(s, Served::Declined);
            z1
        };
        let is_rot = |z: [f64; 2]| (z[0] - h.cos()).abs() < 4e-16 && (z[1] + h.sin()).abs() < 4e-16;
        let is_decay = |z: [f64; 2]| (z[0] - (-h).exp()).abs() < 4e-16 && z[1] == 0.0;
        let (kr, kd) = (matrix_hash(&rot), matrix_hash(&decay));
        for _ in 0..2 {
            // Phase 1 of epoch 0 is the rotation, looked up by its index the second time.
            assert!(is_rot(run(&mut cache, Some((1, 0)), &rot, &sr, kr)));
        }
        for _ in 0..2 {
            // The phase list was cleared (epoch 1): index 1 is now the decay.
            assert!(is_decay(run(&mut cache, Some((1, 1)), &decay, &sd, kd)));
        }
        // Two matrices under one hash (a collision made on purpose): each gets its own
        // exponential, and the phase that had the replaced one looks its matrix up again.
        assert!(is_rot(run(&mut cache, Some((2, 1)), &rot, &sr, 7)));
        assert!(is_decay(run(&mut cache, Some((3, 1)), &decay, &sd, 7)));
        assert!(is_rot(run(&mut cache, Some((2, 1)), &rot, &sr, 7)));
        assert!(is_decay(run(&mut cache, None, &decay, &sd, 7)));
        assert!(is_rot(run(&mut cache, None, &rot, &sr, 7)));
    }
}
