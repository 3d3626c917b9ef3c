use super::*;
use approx::assert_relative_eq;

#[test]
fn paper_trapezoid_closed_form_values() {
    let r = Reference::paper_trapezoid();
    assert_eq!(r.position(-1.0), 0.0);
    assert_relative_eq!(r.position(10.0), 2.5, epsilon = 1e-12);
    assert_relative_eq!(r.velocity(10.0), 0.5, epsilon = 1e-12);
    assert_relative_eq!(r.position(30.0), 12.5, epsilon = 1e-12);
    assert_relative_eq!(r.position(50.0), 22.5, epsilon = 1e-12);
    assert_relative_eq!(
        r.position(55.0),
        22.5 + 0.5 * 5.0 - 0.5 * 0.05 * 25.0,
        epsilon = 1e-12
    );
    assert_relative_eq!(r.velocity(55.0), 0.25, epsilon = 1e-12);
    assert_relative_eq!(r.position(60.0), 25.0, epsilon = 1e-12);
    assert_relative_eq!(r.position(1e4), 25.0, epsilon = 1e-12);
    assert_eq!(r.velocity(1e4), 0.0);
    assert_eq!(r.acceleration(5.0), 0.05);
    assert_eq!(r.acceleration(20.0), 0.0);
    assert_eq!(r.acceleration(55.0), -0.05);
    assert_eq!(r.jerk(5.0), 0.0);
}

#[test]
fn trapezoid_breakpoints_and_corner_values() {
    let r = Reference::trapezoid(0.05, 10.0, 40.0, 2.0, 1.0).unwrap();
    assert_eq!(r.next_breakpoint(-5.0), Some(2.0));
    assert_eq!(r.next_breakpoint(2.0), Some(12.0));
    assert_eq!(r.next_breakpoint(11.999), Some(12.0));
    assert_eq!(r.next_breakpoint(12.0), Some(52.0));
    assert_eq!(r.next_breakpoint(52.0), Some(62.0));
    assert_eq!(r.next_breakpoint(62.0), None);
    // At a corner the value is the piece that starts there.
    assert_eq!(r.acceleration(2.0), 0.05);
    assert_eq!(r.acceleration(12.0), 0.0);
    assert_eq!(r.acceleration(52.0), -0.05);
    assert_eq!(r.acceleration(62.0), 0.0);
    assert_relative_eq!(r.position(62.0), 26.0, epsilon = 1e-12);
}

#[test]
fn trapezoid_is_continuous_in_position_and_velocity_at_corners() {
    let r = Reference::trapezoid(-0.3, 1.7, 0.9, 0.35, -2.0).unwrap();
    let mut t = f64::NEG_INFINITY;
    let mut n = 0;
    while let Some(c) = r.next_breakpoint(t) {
        let eps = 1e-9;
        let (lo, hi) = (r.derivatives(c - eps), r.derivatives(c));
        assert!(
            (lo[0] - hi[0]).abs() < 1e-8,
            "position jumps at {c}: {lo:?} {hi:?}"
        );
        assert!(
            (lo[1] - hi[1]).abs() < 1e-8,
            "velocity jumps at {c}: {lo:?} {hi:?}"
        );
        t = c;
        n += 1;
    }
    assert_eq!(n, 4);
}

#[test]
fn zero_cruise_has_three_distinct_corners() {
    let r = Reference::trapezoid(0.1, 5.0, 0.0, 0.0, 0.0).unwrap();
    assert_eq!(r.next_breakpoint(0.0), Some(5.0));
    assert_eq!(r.next_breakpoint(5.0), Some(10.0));
    assert_relative_eq!(r.position(10.0), 2.5, epsilon = 1e-12);
}

/// Velocity, acceleration and jerk are derivatives of the piece they belong to (central
/// differences away from corners).
#[test]
fn derivatives_match_finite_differences() {
    let refs = [
        Reference::sine(5.0, 0.07, 0.3, 1.0).unwrap(),
        Reference::trapezoid(0.05, 10.0, 40.0, 0.0, 0.0).unwrap(),
    ];
    let h = 1e-4;
    for r in refs {
        for &t in &[3.3, 17.0, 55.5, 71.0] {
            let d = |k: usize, t: f64| r.derivatives(t)[k];
            for k in 0..3 {
                let fd = (d(k, t + h) - d(k, t - h)) / (2.0 * h);
                assert!(
                    (fd - d(k + 1, t)).abs() < 1e-7 * (1.0 + fd.abs()),
                    "{r:?} k={k} t={t}"
                );
            }
        }
    }
}

#[test]
fn sine_closed_form() {
    let r = Reference::sine(5.0, 0.07, 0.0, 0.0).unwrap();
    let t = std::f64::consts::FRAC_PI_2 / 0.07;
    assert_relative_eq!(r.position(t), 5.0, epsilon = 1e-12);
    assert_relative_eq!(r.velocity(0.0), 0.35, epsilon = 1e-15);
    assert_relative_eq!(r.acceleration(t), -5.0 * 0.0049, epsilon = 1e-15);
    assert_relative_eq!(r.jerk(0.0), -5.0 * 0.07f64.powi(3), epsilon = 1e-15);
    assert_eq!(r.next_breakpoint(0.0), None);
    let d = r.desired(t);
    assert_eq!(
        [d.position, d.velocity, d.acceleration],
        r.derivatives(t)[..3]
    );
}

/// The exosystem's outputs are the reference's derivatives, and its flow is their
/// derivative (`d/dt (outputs [w; 1]) = outputs [w'; 0]` is the next derivative), checked
/// against the closed forms on every kind of piece, corners included.
#[test]
fn exosystem_reproduces_the_derivatives_and_their_rates() {
    let refs = [
        Reference::sine(5.0, 0.07, 0.3, 1.0).unwrap(),
        Reference::trapezoid(0.05, 10.0, 40.0, 0.0, 0.0).unwrap(),
        Reference::trapezoid(-0.3, 1.7, 0.9, 0.35, -2.0).unwrap(),
        Reference::hold(3.0).unwrap(),
        wavy_waypoints(None),
        wavy_waypoints(Some(0.3)),
    ];
    for r in refs {
        for &t in &[-1.0, 0.0, 0.35, 3.3, 10.0, 17.0, 55.5, 71.0] {
            let e = r.exosystem(t);
            assert_eq!(e.dim, r.exo_dim());
            let d = r.derivatives(t);
            let got = e.derivatives();
            for k in 0..4 {
                let tol = 1e-13 * (1.0 + d[k].abs());
                assert!((got[k] - d[k]).abs() <= tol, "{r:?} t={t} k={k}");
            }
            let dw = e.rates();
            for k in 0..3 {
                let row = e.outputs[k];
                let rate: f64 = row[..EXO_DIM_MAX].iter().zip(dw).map(|(c, w)| c * w).sum();
                let tol = 1e-13 * (1.0 + d[k + 1].abs());
                assert!((rate - d[k + 1]).abs() <= tol, "{r:?} t={t} k={k}");
            }
            // The unused components stay zero and at rest.
            for (w, rate) in e.state.iter().zip(dw).skip(e.dim) {
                assert_eq!((*w, rate), (0.0, 0.0));
            }
        }
    }
}

/// Waypoints every 0.5 to 1.5 s over [0, 60] s of a sum of two sines (velocities given when
/// `vel` is `Some(scale)`, perturbed by `scale` times a fixed pattern so they are not the
/// positions' derivative).
fn wavy_waypoints(vel: Option<f64>) -> Reference {
    let mut times = vec![0.0];
    let steps = [0.5, 1.5, 0.9, 1.2, 0.7];
    let mut k = 0;
    while *times.last().unwrap() < 60.0 {
        times.push(times.last().unwrap() + steps[k % steps.len()]);
        k += 1;
    }
    let x = |t: f64| 2.0 * (0.13 * t).sin() + 0.4 * (0.7 * t + 1.0).cos();
    let v = |t: f64| 0.26 * (0.13 * t).cos() - 0.28 * (0.7 * t + 1.0).sin();
    let positions = times.iter().map(|&t| x(t)).collect();
    let velocities = vel.map(|s| {
        times
            .iter()
            .enumerate()
            .map(|(i, &t)| v(t) + s * [0.1, -0.2, 0.05][i % 3])
            .collect()
    });
    Reference::waypoints(times, positions, velocities).unwrap()
}

/// A quintic `p(t) = sum c_j t^j` and its first three derivatives (closed forms).
fn quintic(t: f64) -> [f64; 4] {
    let c = [0.3, -1.2, 0.45, 0.08, -0.011, 0.0004];
    let mut d = [0.0; 4];
    for (k, dk) in d.iter_mut().enumerate() {
        for (j, cj) in c.iter().enumerate().skip(k) {
            let falling: f64 = ((j - k + 1)..=j).map(|m| m as f64).product();
            *dk += cj * falling * t.powi((j - k) as i32);
        }
    }
    d
}

/// Waypoints sampled exactly from a quintic (unevenly spaced; with and without the sampled
/// velocities) reproduce it and its first three derivatives everywhere between the first and
/// the last waypoint, to rounding.
#[test]
fn waypoints_reproduce_a_sampled_quintic() {
    let times = vec![0.0, 0.7, 1.9, 2.4, 3.8, 5.0, 5.6, 7.1, 8.0];
    let positions: Vec<f64> = times.iter().map(|&t| quintic(t)[0]).collect();
    let velocities: Vec<f64> = times.iter().map(|&t| quintic(t)[1]).collect();
    for v in [None, Some(velocities)] {
        let r = Reference::waypoints(times.clone(), positions.clone(), v.clone()).unwrap();
        for j in 0..=800 {
            let t = 8.0 * j as f64 / 800.0;
            let t = if j == 800 { t.next_down() } else { t };
            let (got, want) = (r.derivatives(t), quintic(t));
            for k in 0..4 {
                let tol = 1e-11 * (1.0 + want[k].abs());
                assert!(
                    (got[k] - want[k]).abs() <= tol,
                    "velocities {} t={t} k={k}: {} vs {}",
                    v.is_some(),
                    got[k],
                    want[k]
                );
            }
        }
    }
}

/// At every waypoint the piece ending there and the piece starting there agree in position,
/// velocity and acceleration to rounding (the interpolant is C2), and the position is the
/// data's.
#[test]
fn waypoints_are_c2_at_every_breakpoint() {
    for vel in [None, Some(0.3)] {
        let r = wavy_waypoints(vel);
        let Reference::Waypoints(w) = &r else {
            unreachable!()
        };
        let n = w.times().len();
        for i in 1..n - 1 {
            let t = w.times()[i];
            let (left, right) = (w.all_derivatives(t.next_down()), w.all_derivatives(t));
            assert_eq!(right[0], w.positions()[i]);
            if let Some(v) = w.velocities() {
                assert_eq!(right[1], v[i]);
            }
            for k in 0..3 {
                let tol = 1e-12 * (1.0 + right[k].abs());
                assert!(
                    (left[k] - right[k]).abs() <= tol,
                    "waypoint {i} k={k}: {} vs {}",
                    left[k],
                    right[k]
                );
            }
        }
    }
}

#[test]
fn waypoints_break_at_every_waypoint_and_hold_outside() {
    let r = Reference::waypoints(vec![1.0, 2.0, 4.0], vec![0.0, 1.0, 5.0], None).unwrap();
    assert_eq!(r.next_breakpoint(f64::NEG_INFINITY), Some(1.0));
    assert_eq!(r.next_breakpoint(1.0), Some(2.0));
    assert_eq!(r.next_breakpoint(3.9), Some(4.0));
    assert_eq!(r.next_breakpoint(4.0), None);
    assert_eq!(r.derivatives(0.5), [0.0, 0.0, 0.0, 0.0]);
    assert_eq!(r.derivatives(9.0), [5.0, 0.0, 0.0, 0.0]);
    // Three waypoints: the parabola through them, p = (t - 1) + (t - 1)(t - 2) / 3.
    let p = |t: f64| (t - 1.0) + (t - 1.0) * (t - 2.0) / 3.0;
    let dp = |t: f64| 1.0 + (2.0 * t - 3.0) / 3.0;
    for &t in &[1.0, 1.5, 2.0, 3.1] {
        assert_relative_eq!(r.position(t), p(t), epsilon = 1e-13);
        assert_relative_eq!(r.velocity(t), dp(t), epsilon = 1e-13);
        assert_relative_eq!(r.acceleration(t), 2.0 / 3.0, epsilon = 1e-12);
        assert!(r.jerk(t).abs() < 1e-12);
    }
}

#[test]
fn waypoints_reject_bad_data() {
    let bad = |t: Vec<f64>, x: Vec<f64>, v: Option<Vec<f64>>| match Reference::waypoints(t, x, v)
        .unwrap_err()
    {
        ControllerError::InvalidParameter { name, expected, .. } => (name, expected),
    };
    assert_eq!(
        bad(vec![0.0], vec![1.0], None),
        ("times", "at least 2 waypoints")
    );
    assert_eq!(
        bad(vec![0.0, 1.0], vec![1.0], None),
        ("positions", "as many positions as times")
    );
    assert_eq!(
        bad(vec![0.0, 1.0], vec![1.0, 2.0], Some(vec![0.0])),
        ("velocities", "as many velocities as times")
    );
    assert_eq!(
        bad(vec![0.0, 1.0, 1.0], vec![1.0, 2.0, 3.0], None),
        ("times", "strictly increasing (s)")
    );
    assert_eq!(
        bad(vec![0.0, 1.0], vec![1.0, f64::NAN], None),
        ("positions", "finite (m)")
    );
    assert_eq!(
        bad(vec![0.0, f64::INFINITY], vec![1.0, 2.0], None),
        ("times", "finite (s)")
    );
}

#[test]
fn waypoints_serde_shape() {
    let r: Reference =
        serde_json::from_str(r#"{"kind":"waypoints","times":[0,1,3],"positions":[0,1,2]}"#)
            .unwrap();
    assert_eq!(
        r,
        Reference::waypoints(vec![0.0, 1.0, 3.0], vec![0.0, 1.0, 2.0], None).unwrap()
    );
    let back = serde_json::to_string(&r).unwrap();
    assert_eq!(
        back,
        r#"{"kind":"waypoints","times":[0.0,1.0,3.0],"positions":[0.0,1.0,2.0]}"#
    );
    assert!(serde_json::from_str::<Reference>(
        r#"{"kind":"waypoints","times":[0,0],"positions":[0,1]}"#
    )
    .is_err());
}

#[test]
fn hold_is_constant() {
    let r = Reference::hold(3.0).unwrap();
    assert_eq!(r.derivatives(12.0), [3.0, 0.0, 0.0, 0.0]);
    assert_eq!(r.next_breakpoint(0.0), None);
}

#[test]
fn constructors_reject_bad_values() {
    assert_eq!(
        Reference::trapezoid(0.05, 0.0, 40.0, 0.0, 0.0),
        Err(ControllerError::InvalidParameter {
            name: "ramp_time",
            value: 0.0,
            expected: "finite and > 0 s"
        })
    );
    assert!(Reference::trapezoid(0.05, 10.0, -1.0, 0.0, 0.0).is_err());
    assert!(Reference::sine(f64::NAN, 0.07, 0.0, 0.0).is_err());
    assert!(Reference::hold(f64::INFINITY).is_err());
}

#[test]
fn serde_shape() {
    let r: Reference = serde_json::from_str(
        r#"{"kind":"trapezoid","accel":0.05,"ramp_time":10,"cruise_time":40,"start":0}"#,
    )
    .unwrap();
    assert_eq!(r, Reference::paper_trapezoid());
    let bad = serde_json::from_str::<Reference>(r#"{"kind":"hold","position":1,"extra":2}"#);
    assert!(bad.is_err());
}

/// The paper's sine `5 sin(0.07 t)` sampled once a second over [0, 180] s: the interpolant's
/// error in position, velocity and acceleration against the closed form, measured everywhere
/// (10 points a second) and bounded by a few times the measured errors (1.3e-11 m,
/// 7.8e-11 m/s, 4.0e-10 m/s^2): the quintic's own error terms `A omega^6 h^k` (k = 6, 5, 4)
/// times small constants.
#[test]
fn sine_sampled_once_a_second_is_interpolated_closely() {
    let times: Vec<f64> = (0..=180).map(f64::from).collect();
    let sine = Reference::sine(5.0, 0.07, 0.0, 0.0).unwrap();
    let positions = times.iter().map(|&t| sine.position(t)).collect();
    let r = Reference::waypoints(times, positions, None).unwrap();
    let mut err = [0.0f64; 3];
    let mut interior = [0.0f64; 3];
    for j in 0..1800 {
        let t = j as f64 / 10.0;
        let (got, want) = (r.derivatives(t), sine.derivatives(t));
        for k in 0..3 {
            err[k] = err[k].max((got[k] - want[k]).abs());
            if (5.0..175.0).contains(&t) {
                interior[k] = interior[k].max((got[k] - want[k]).abs());
            }
        }
    }
    eprintln!("sine from waypoints: max error {err:?}, away from the ends {interior:?}");
    assert!(
        err[0] < 5e-11 && err[1] < 3e-10 && err[2] < 1.5e-9,
        "{err:?}"
    );
}
