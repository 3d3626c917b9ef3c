//! The statistics of the Monte Carlo report: the Wilson score interval of a fraction, the
//! bootstrap percentile interval of a mean (from a fixed seed, so a report is the same bytes
//! every time it is written), and Spearman's rank correlation with ties at their average rank.
//! See docs/sweeps.md, "The report".

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The standard normal quantile of 0.975: a two-sided 95 % interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// The seed of every bootstrap: fixed, so the same runs give the same interval.
pub const BOOTSTRAP_SEED: u64 = 0x6f6f_7369_6d5f_6273; // "oosim_bs"

/// Resamples per bootstrap interval: the percentile endpoints then move by about 0.5 % of the
/// interval's width between seeds.
pub const BOOTSTRAP_RESAMPLES: usize = 4000;

/// The Wilson score interval of a binomial proportion: `k` successes in `n` trials, normal
/// quantile `z` (1.96 for 95 %):
///
/// `(p + z^2/2n -+ z sqrt(p (1 - p)/n + z^2/4n^2)) / (1 + z^2/n)`, `p = k/n`.
///
/// Unlike `p -+ z sqrt(p(1-p)/n)` it stays inside [0, 1] and does not collapse to a point at
/// `k = 0` or `k = n` (`0 of 20` gives [0, 0.161]). `None` for `n = 0` or `k > n`.
pub fn wilson(k: u64, n: u64, z: f64) -> Option<(f64, f64)> {
    if n == 0 || k > n {
        return None;
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z / denom * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    // The endpoints are exactly 0 and 1 at k = 0 and k = n; rounding must not push past.
    let lo = if k == 0.0 { 0.0 } else { centre - half };
    let hi = if k == n { 1.0 } else { centre + half };
    Some((lo.max(0.0), hi.min(1.0)))
}

/// Quantile `q` of sorted `v`, linear between order statistics (`(n - 1) q` from the first).
pub fn quantile_sorted(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let pos = q.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let (i, f) = (pos.floor() as usize, pos.fract());
    if i + 1 < v.len() {
        v[i] + (v[i + 1] - v[i]) * f
    } else {
        v[i]
    }
}

/// Arithmetic mean (`NaN` for no values).
pub fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// The bootstrap percentile interval of the mean of `v` at confidence `level` (0.95):
/// `resamples` resamples of `v` with replacement drawn by ChaCha8 from `seed`, and the
/// `(1 - level)/2` and `(1 + level)/2` quantiles of their means. `None` for no values.
pub fn bootstrap_mean(v: &[f64], level: f64, resamples: usize, seed: u64) -> Option<(f64, f64)> {
    if v.is_empty() || resamples == 0 {
        return None;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = v.len();
    let mut means: Vec<f64> = (0..resamples)
        .map(|_| (0..n).map(|_| v[rng.random_range(0..n)]).sum::<f64>() / n as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    let a = (1.0 - level) / 2.0;
    Some((quantile_sorted(&means, a), quantile_sorted(&means, 1.0 - a)))
}

/// Ranks 1..n of `v`, tied values sharing the average of the ranks they span
/// (`[10, 20, 20, 30]` -> `[1, 2.5, 2.5, 4]`).
pub fn average_ranks(v: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..v.len()).collect();
    order.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut ranks = vec![0.0; v.len()];
    let mut i = 0;
    while i < order.len() {
        let mut j = i;
        while j + 1 < order.len() && v[order[j + 1]] == v[order[i]] {
            j += 1;
        }
        // Positions i..=j (0-based) hold ranks i+1..=j+1; their mean is (i + j)/2 + 1.
        let r = (i + j) as f64 / 2.0 + 1.0;
        for &k in &order[i..=j] {
            ranks[k] = r;
        }
        i = j + 1;
    }
    ranks
}

/// Pearson's correlation of `x` and `y`; `None` if fewer than two pairs or either is constant.
pub fn pearson(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() != y.len() || x.len() < 2 {
        return None;
    }
    let (mx, my) = (mean(x), mean(y));
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    if sxx == 0.0 || syy == 0.0 {
        return None;
    }
    Some((sxy / (sxx * syy).sqrt()).clamp(-1.0, 1.0))
}

/// Spearman's rank correlation: Pearson's correlation of the average ranks (the tie-corrected
/// form; without ties it equals `1 - 6 sum d^2 / (n (n^2 - 1))`). `None` as for [`pearson`].
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() != y.len() {
        return None;
    }
    pearson(&average_ranks(x), &average_ranks(y))
}

#[cfg(test)]
#[path = "stats_tests.rs"]
mod tests;
