//! Extrema of the body error between trajectory rows.
//!
//! The rows sit on the output grid plus both sides of every event, so a peak inside a
//! thruster pulse falls between two rows. Between consecutive rows the body position is
//! interpolated by the cubic Hermite polynomial through `(x0, v0)` at both ends, which is exact
//! wherever the body's acceleration is constant (a rigid body between switchings); the
//! reference is interpolated linearly (exact while it holds still).

use oosim_scenario::run::TrajectoryRow;

/// `[min, max]` of `e0 = x0 - xd` over the rows with `t0 <= t <= t1`, refined between rows
/// where the body velocity changes sign. `[NaN, NaN]` if no row is in the span.
pub fn e0_range(rows: &[TrajectoryRow], t0: f64, t1: f64) -> [f64; 2] {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let mut prev: Option<&TrajectoryRow> = None;
    for r in rows.iter().filter(|r| r.t >= t0 && r.t <= t1) {
        lo = lo.min(r.signals.e0);
        hi = hi.max(r.signals.e0);
        if let Some(p) = prev {
            if let Some(e) = interior_extremum(p, r) {
                lo = lo.min(e);
                hi = hi.max(e);
            }
        }
        prev = Some(r);
    }
    if lo > hi {
        [f64::NAN, f64::NAN]
    } else {
        [lo, hi]
    }
}

/// The body error at an interior zero of the body velocity between rows `a` and `b`.
fn interior_extremum(a: &TrajectoryRow, b: &TrajectoryRow) -> Option<f64> {
    let h = b.t - a.t;
    if h <= 0.0 || a.state.len() < 2 || b.state.len() < 2 {
        return None;
    }
    let (x0, v0, x1, v1) = (a.state[0], a.state[1], b.state[0], b.state[1]);
    if v0 * v1 >= 0.0 {
        return None;
    }
    // Hermite cubic x(s) on s in [0, 1]; its derivative is a quadratic q(s) = A s^2 + B s + C.
    let c = v0 * h;
    let bq = 2.0 * (3.0 * (x1 - x0) - 2.0 * v0 * h - v1 * h);
    let aq = 3.0 * (2.0 * (x0 - x1) + v0 * h + v1 * h);
    let s = if aq.abs() < 1e-14 * (bq.abs() + c.abs()) {
        -c / bq
    } else {
        let disc = (bq * bq - 4.0 * aq * c).max(0.0);
        let r1 = (-bq + disc.sqrt()) / (2.0 * aq);
        let r2 = (-bq - disc.sqrt()) / (2.0 * aq);
        if (0.0..=1.0).contains(&r1) {
            r1
        } else {
            r2
        }
    };
    if !(0.0..=1.0).contains(&s) {
        return None;
    }
    let (h00, h10, h01, h11) = (
        2.0 * s.powi(3) - 3.0 * s * s + 1.0,
        s.powi(3) - 2.0 * s * s + s,
        -2.0 * s.powi(3) + 3.0 * s * s,
        s.powi(3) - s * s,
    );
    let x = h00 * x0 + h10 * h * v0 + h01 * x1 + h11 * h * v1;
    let xd = a.signals.x_des + s * (b.signals.x_des - a.signals.x_des);
    Some(x - xd)
}

#[cfg(test)]
mod tests {
    use super::*;
    use oosim_scenario::assemble::Signals;

    fn row(t: f64, x: f64, v: f64) -> TrajectoryRow {
        TrajectoryRow {
            t,
            state: vec![x, v],
            signals: Signals {
                x_des: 1.0,
                e0: x - 1.0,
                distances: [f64::NAN; 2],
                thrust: [0.0; 2],
                manipulators: [0.0; 2],
                commands: [0.0; 2],
                ..Signals::default()
            },
        }
    }

    #[test]
    fn finds_the_vertex_of_a_parabola_between_rows() {
        // x = 1 + 0.5 a (t - 0.03)^2 - 0.01 with a = 2: vertex at t = 0.03, e0 = -0.01.
        let x = |t: f64| 1.0 + (t - 0.03) * (t - 0.03) - 0.01;
        let v = |t: f64| 2.0 * (t - 0.03);
        let rows = [row(0.0, x(0.0), v(0.0)), row(0.1, x(0.1), v(0.1))];
        let [lo, hi] = e0_range(&rows, 0.0, 0.1);
        assert!((lo + 0.01).abs() < 1e-15, "{lo}");
        assert!((hi - (x(0.1) - 1.0)).abs() < 1e-15);
    }

    #[test]
    fn empty_span_is_nan() {
        let rows = [row(0.0, 1.0, 0.0)];
        assert!(e0_range(&rows, 1.0, 2.0)[0].is_nan());
    }
}
