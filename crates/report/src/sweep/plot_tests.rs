use super::*;

/// `(cx, cy, r)` of every `<circle>` of an SVG.
fn circles(svg: &str) -> Vec<(f64, f64, f64)> {
    svg.split("<circle")
        .skip(1)
        .map(|c| {
            let attr = |name: &str| -> f64 {
                let at = c.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
                c[at..].split('"').next().unwrap().parse().unwrap()
            };
            (attr("cx"), attr("cy"), attr("r"))
        })
        .collect()
}

#[test]
fn log_axes_where_positive_values_span_more_than_two_decades() {
    assert!(log_axis([1e-3, 1e-2, 1e-1, 1.0]));
    assert!(log_axis([1.0, 100.1]));
    assert!(!log_axis([1.0, 100.0]), "exactly two decades stays linear");
    assert!(!log_axis([0.0, 1e-2, 1.0]), "a zero has no logarithm");
    assert!(!log_axis([-1.0, 1e3]));
    assert!(!log_axis([5.0]));
    assert!(
        log_axis([1e-3, f64::NAN, 1.0]),
        "non-finite values are left out"
    );
}

#[test]
fn a_log_axis_is_labelled_in_decades() {
    let series = vec![(
        "a".to_owned(),
        vec![(1e-3, 1.0), (1e-2, 2.0), (1e-1, 3.0), (1.0, 4.0)],
    )];
    let svg = scatter("t", "gain", "err", &series, None);
    assert!(svg.contains("gain (log scale)"), "x is logarithmic");
    assert!(
        !svg.contains("err (log scale)"),
        "y spans less than a decade"
    );
    for label in ["1e-3", "1e-2", "1e-1", "1e0"] {
        assert!(svg.contains(&format!("\n{label}\n")), "tick {label}");
    }
    // The points are evenly spaced in pixels, as 1e-3 .. 1 are in decades.
    let pts: Vec<f64> = circles(&svg).iter().map(|c| c.0).collect();
    assert_eq!(pts.len(), 4);
    let d: Vec<f64> = pts.windows(2).map(|w| w[1] - w[0]).collect();
    assert!(d.iter().all(|x| (x - d[0]).abs() <= 1.5), "{d:?}");
}

/// Three series covering the whole plotting area, the upper right corner included: every
/// point lies left of the legend frame and every legend marker inside it.
#[test]
fn the_legend_never_covers_a_point() {
    let grid = |k: usize| -> Vec<(f64, f64)> {
        (0..400)
            .map(|i| ((i % 20) as f64 + 0.1 * k as f64, (i / 20) as f64))
            .collect()
    };
    let series: Vec<(String, Vec<(f64, f64)>)> =
        (0..3).map(|k| (format!("base_{k}"), grid(k))).collect();
    let svg = scatter("t", "x", "y", &series, Some(19.0));
    let (bx0, by0, bx1, by1) = legend_box(3);
    let inside = |c: &(f64, f64, f64)| {
        c.0 + c.2 >= bx0 as f64
            && c.0 - c.2 <= bx1 as f64
            && c.1 + c.2 >= by0 as f64
            && c.1 - c.2 <= by1 as f64
    };
    let all = circles(&svg);
    let (markers, points): (Vec<_>, Vec<_>) = all.iter().partition(|c| c.2 == 3.0);
    assert_eq!(points.len(), 1200);
    assert_eq!(markers.len(), 3);
    assert!(
        points.iter().all(|c| !inside(c)),
        "a point under the legend"
    );
    assert!(points.iter().all(|c| c.0 + c.2 < (W - LEGEND_W) as f64));
    for c in &markers {
        assert!(inside(c), "{c:?}");
    }
    for k in 0..3 {
        assert!(svg.contains(&format!("\nbase_{k}\n")));
    }
}

#[test]
fn one_series_has_no_legend_and_uses_the_full_width() {
    let series = vec![("only".to_owned(), vec![(0.0, 0.0), (1.0, 1.0)])];
    let svg = scatter("t", "x", "y", &series, None);
    assert!(!svg.contains("\nonly\n"));
    let xs: Vec<f64> = circles(&svg).iter().map(|c| c.0).collect();
    assert!(xs.iter().any(|x| *x > (W - LEGEND_W) as f64), "{xs:?}");
}
