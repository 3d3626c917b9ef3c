use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;

fn close(a: (f64, f64), b: (f64, f64), tol: f64) -> bool {
    (a.0 - b.0).abs() <= tol && (a.1 - b.1).abs() <= tol
}

/// Newcombe (1998), "Two-sided confidence intervals for the single proportion", Table I,
/// method 3 (score interval without continuity correction), printed to four decimals.
#[test]
fn wilson_matches_newcombes_published_intervals() {
    for (k, n, lo, hi) in [
        (81, 263, 0.2553, 0.3662),
        (15, 148, 0.0624, 0.1605),
        (0, 20, 0.0, 0.1611),
        (1, 29, 0.0061, 0.1718),
    ] {
        let got = wilson(k, n, Z95).unwrap();
        assert!(close(got, (lo, hi), 5e-5), "{k}/{n}: {got:?}");
    }
}

#[test]
fn wilson_closed_forms_at_the_ends_and_the_middle() {
    // k = 0: [0, z^2/(n + z^2)]; k = n: [n/(n + z^2), 1]; k = n/2 is symmetric about 1/2.
    for n in [1u64, 10, 1000] {
        let z2 = Z95 * Z95;
        let nf = n as f64;
        assert_eq!(wilson(0, n, Z95).unwrap().0, 0.0);
        assert!((wilson(0, n, Z95).unwrap().1 - z2 / (nf + z2)).abs() < 1e-15);
        assert_eq!(wilson(n, n, Z95).unwrap().1, 1.0);
        assert!((wilson(n, n, Z95).unwrap().0 - nf / (nf + z2)).abs() < 1e-15);
    }
    let (lo, hi) = wilson(5, 10, Z95).unwrap();
    assert!((lo + hi - 1.0).abs() < 1e-15);
    assert!((lo - 0.236_593).abs() < 1e-5, "{lo}");
    assert_eq!(wilson(0, 0, Z95), None);
    assert_eq!(wilson(3, 2, Z95), None);
}

#[test]
fn average_ranks_share_ties() {
    assert_eq!(
        average_ranks(&[10.0, 20.0, 20.0, 30.0, 20.0]),
        vec![1.0, 3.0, 3.0, 5.0, 3.0]
    );
    assert_eq!(average_ranks(&[2.0, 2.0]), vec![1.5, 1.5]);
    assert_eq!(average_ranks(&[3.0, 1.0, 2.0]), vec![3.0, 1.0, 2.0]);
}

#[test]
fn spearman_of_known_cases() {
    let x = [1.0, 2.0, 3.0, 4.0, 5.0];
    // Monotone but not linear: exactly 1; reversed: exactly -1.
    let cubed: Vec<f64> = x.iter().map(|v: &f64| v.powi(3)).collect();
    assert_eq!(spearman(&x, &cubed), Some(1.0));
    let rev: Vec<f64> = x.iter().map(|v| -v.exp()).collect();
    assert_eq!(spearman(&x, &rev), Some(-1.0));
    // Without ties, 1 - 6 sum d^2/(n (n^2 - 1)): d = (-1, 1, -1, 1, 0) gives 1 - 24/120.
    let y = [2.0, 1.0, 4.0, 3.0, 5.0];
    assert!((spearman(&x, &y).unwrap() - 0.8).abs() < 1e-15);
    // Ties at average ranks: x ranks (1, 2.5, 2.5, 4), y ranks (1, 2, 3, 4):
    // covariance 4.5, variances 4.5 and 5, rho = 4.5/sqrt(22.5) = 3/sqrt(10).
    let xt = [1.0, 2.0, 2.0, 3.0];
    let yt = [10.0, 20.0, 30.0, 40.0];
    assert!((spearman(&xt, &yt).unwrap() - 3.0 / 10f64.sqrt()).abs() < 1e-15);
    // A constant column has no correlation.
    assert_eq!(spearman(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]), None);
}

#[test]
fn spearman_equals_the_no_ties_formula_on_random_permutations() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for n in [5usize, 17, 60] {
        let x: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
        let y: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
        let (rx, ry) = (average_ranks(&x), average_ranks(&y));
        let d2: f64 = rx.iter().zip(&ry).map(|(a, b)| (a - b) * (a - b)).sum();
        let nf = n as f64;
        let formula = 1.0 - 6.0 * d2 / (nf * (nf * nf - 1.0));
        assert!((spearman(&x, &y).unwrap() - formula).abs() < 1e-12);
    }
}

#[test]
fn bootstrap_is_deterministic_and_seed_dependent() {
    let v: Vec<f64> = (0..50).map(|i| ((i * 37) % 11) as f64).collect();
    let a = bootstrap_mean(&v, 0.95, 2000, BOOTSTRAP_SEED).unwrap();
    let b = bootstrap_mean(&v, 0.95, 2000, BOOTSTRAP_SEED).unwrap();
    assert_eq!(a.0.to_bits(), b.0.to_bits());
    assert_eq!(a.1.to_bits(), b.1.to_bits());
    assert_ne!(
        a,
        bootstrap_mean(&v, 0.95, 2000, BOOTSTRAP_SEED + 1).unwrap()
    );
    let m = mean(&v);
    assert!(a.0 < m && m < a.1, "{a:?} around {m}");
    // A constant sample has a point interval.
    assert_eq!(bootstrap_mean(&[2.5; 9], 0.95, 100, 1), Some((2.5, 2.5)));
    assert_eq!(bootstrap_mean(&[], 0.95, 100, 1), None);
}

/// Coverage sanity: over 300 samples of 40 uniforms on [0, 1] (mean 1/2), the 95 % interval
/// holds 1/2 in about 93-95 % of them (the percentile bootstrap undercovers slightly at n =
/// 40); a binomial with p = 0.94 stays in [0.88, 0.985] with probability > 0.999. Its width
/// matches the normal theory 2 z sigma/sqrt(n), sigma^2 = 1/12, to within 10 %.
#[test]
fn bootstrap_covers_the_true_mean_at_about_the_nominal_rate() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (trials, n) = (300, 40);
    let mut covered = 0;
    let mut width = 0.0;
    for t in 0..trials {
        let v: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
        let (lo, hi) = bootstrap_mean(&v, 0.95, 500, t).unwrap();
        covered += usize::from(lo <= 0.5 && 0.5 <= hi);
        width += (hi - lo) / trials as f64;
    }
    let rate = covered as f64 / trials as f64;
    assert!((0.88..=0.985).contains(&rate), "coverage {rate}");
    let theory = 2.0 * Z95 * (1.0f64 / 12.0).sqrt() / (n as f64).sqrt();
    assert!((width / theory - 1.0).abs() < 0.1, "{width} vs {theory}");
}

#[test]
fn quantiles_interpolate_between_order_statistics() {
    let v = [1.0, 2.0, 4.0];
    assert_eq!(quantile_sorted(&v, 0.0), 1.0);
    assert_eq!(quantile_sorted(&v, 0.25), 1.5);
    assert_eq!(quantile_sorted(&v, 0.75), 3.0);
    assert_eq!(quantile_sorted(&v, 1.0), 4.0);
    assert!(quantile_sorted(&[], 0.5).is_nan());
}
