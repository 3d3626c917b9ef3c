//! Keeping plots small.

/// Min-max decimation to at most about `4 * buckets` points: the x range is cut into
/// `buckets` columns and each keeps its first, lowest, highest and last point, in x order, so
/// peaks and switchings survive.
pub fn decimate(points: &[(f64, f64)], buckets: usize) -> Vec<(f64, f64)> {
    if points.len() <= 4 * buckets.max(1) {
        return points.to_vec();
    }
    let (x0, x1) = (points[0].0, points[points.len() - 1].0);
    let width = (x1 - x0) / buckets as f64;
    if width.is_nan() || width <= 0.0 {
        return points.to_vec();
    }
    let mut out = Vec::with_capacity(4 * buckets + 2);
    let mut i = 0;
    while i < points.len() {
        let b = ((points[i].0 - x0) / width).floor();
        let mut j = i;
        let (mut lo, mut hi) = (i, i);
        while j < points.len() && ((points[j].0 - x0) / width).floor() == b {
            if points[j].1 < points[lo].1 {
                lo = j;
            }
            if points[j].1 > points[hi].1 {
                hi = j;
            }
            j += 1;
        }
        let mut keep = [i, lo, hi, j - 1];
        keep.sort_unstable();
        let mut last = usize::MAX;
        for k in keep {
            if k != last {
                out.push(points[k]);
                last = k;
            }
        }
        i = j;
    }
    out
}

/// Drops the interior points of runs of equal `y` (a step signal keeps its corners).
pub fn drop_repeats(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let n = points.len();
    let mut out = Vec::new();
    for (k, &p) in points.iter().enumerate() {
        let same_before = k > 0 && points[k - 1].1 == p.1;
        let same_after = k + 1 < n && points[k + 1].1 == p.1;
        if !(same_before && same_after) {
            out.push(p);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_peaks() {
        let pts: Vec<(f64, f64)> = (0..10_000)
            .map(|i| (i as f64, if i == 5_123 { 9.0 } else { (i as f64).sin() }))
            .collect();
        let d = decimate(&pts, 100);
        assert!(d.len() <= 402, "{}", d.len());
        assert!(d.contains(&(5_123.0, 9.0)));
        assert_eq!(d[0], pts[0]);
        assert_eq!(d[d.len() - 1], pts[pts.len() - 1]);
        assert!(d.windows(2).all(|w| w[0].0 <= w[1].0));
    }

    #[test]
    fn step_corners_survive() {
        let pts = [
            (0.0, 0.0),
            (1.0, 0.0),
            (2.0, 0.0),
            (2.0, 5.0),
            (3.0, 5.0),
            (4.0, 5.0),
        ];
        assert_eq!(
            drop_repeats(&pts),
            vec![(0.0, 0.0), (2.0, 0.0), (2.0, 5.0), (4.0, 5.0)]
        );
    }
}
