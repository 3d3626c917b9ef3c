//! With `thrust_law = "consistent"`, exact masses and ideal proportional
//! thrusters (`ClosedLoop::with_proportional_thrusters`, verification only), each error
//! `e0, e1, e2` follows `e'' = -K e' - K^2 e` exactly; with the printed law (`"paper"`) the
//! robot errors carry the residuals `+ad` (e1) and `-ad` (e2).
//!
//! The references are closed forms of those scalar ODEs from the initial errors, and the
//! desired trajectory is evaluated here from its definition, not through the crate.

use oosim_hybrid::{Observer, Simulator, StepView};
use oosim_scenario::assemble::ClosedLoop;
use oosim_scenario::Scenario;

/// A start well away from the reference, so every error has a visible transient.
const INITIAL: &str = "[initial]\nx0 = 0.3\nv0 = 0.1\nx1 = -1.2\nv1 = -0.05\nx2 = 1.9\nv2 = 0.2\n";
const GAINS: [f64; 3] = [1.5, 0.8, 0.8];
const REACH: f64 = 3.0;
/// Agreement with the closed forms (m); measured 1.9e-10 m at rtol 1e-10.
const TOL: f64 = 1e-8;

fn scenario(law: &str, reference: &str, duration: f64) -> Scenario {
    let src = format!(
        "name = \"consistent_{law}\"\nduration = {duration}\n[controller]\nkind = \"backstepping\"\n\
         gains = [1.5, 0.8, 0.8]\nthrust_law = \"{law}\"\n[reference]\n{reference}\n{INITIAL}\
         [solver]\nrtol = 1e-10\natol = 1e-12\n"
    );
    Scenario::from_toml_str(&src, "consistent.toml")
        .unwrap_or_else(|e| panic!("{e}"))
        .scenario
}

/// Samples the plant state on a grid from each accepted step's interpolant.
struct Grid {
    step: f64,
    next: usize,
    rows: Vec<(f64, [f64; 6])>,
}

impl Observer<ClosedLoop> for Grid {
    fn wants_steps(&self) -> bool {
        true
    }
    fn on_step(&mut self, s: &StepView<'_, ClosedLoop>) {
        let mut x = vec![0.0; s.dense().dim()];
        loop {
            let t = self.next as f64 * self.step;
            if t > s.t1() {
                break;
            }
            if t >= s.t0() {
                s.state_at(t, &mut x);
                // The integrator carries the state relative to the reference: back to x.
                let x = s.model().plant_state(t, &x, s.mode());
                self.rows.push((t, [x[0], x[1], x[2], x[3], x[4], x[5]]));
            }
            self.next += 1;
        }
    }
}

fn run_proportional(s: &Scenario) -> Vec<(f64, [f64; 6])> {
    run(s, true)
}

/// The plant state every 0.25 s, with proportional thrusters or with the on-off valves.
fn run(s: &Scenario, proportional: bool) -> Vec<(f64, [f64; 6])> {
    let (model, mut x, mut mode) = ClosedLoop::from_scenario(s, 0).expect("assembles");
    let mut model = if proportional {
        model.with_proportional_thrusters()
    } else {
        model
    };
    let mut sim = Simulator::new(s.to_solver_config());
    let mut grid = Grid {
        step: 0.25,
        next: 0,
        rows: Vec::new(),
    };
    sim.run(&mut model, 0.0, &mut x, &mut mode, s.duration, &mut grid)
        .expect("runs");
    assert!(grid.rows.len() as f64 >= s.duration / 0.25);
    grid.rows
}

/// `[xd, vd, ad]` of the references used here, from their definitions.
type Desired = fn(f64) -> [f64; 3];

fn trapezoid(t: f64) -> [f64; 3] {
    // 0.05 m/s^2 for 10 s, cruise 40 s, brake 10 s, hold (the paper's profile).
    let a = 0.05;
    let (t1, t2, t3) = (10.0, 50.0, 60.0);
    if t < t1 {
        [0.5 * a * t * t, a * t, a]
    } else if t < t2 {
        [2.5 + 0.5 * (t - t1), 0.5, 0.0]
    } else if t < t3 {
        let u = t - t2;
        [22.5 + 0.5 * u - 0.5 * a * u * u, 0.5 - a * u, -a]
    } else {
        [25.0, 0.0, 0.0]
    }
}

const AMPLITUDE: f64 = 5.0;
const OMEGA: f64 = 0.07;

fn sine(t: f64) -> [f64; 3] {
    let (s, c) = (OMEGA * t).sin_cos();
    [
        AMPLITUDE * s,
        AMPLITUDE * OMEGA * c,
        -AMPLITUDE * OMEGA * OMEGA * s,
    ]
}

/// `(e, e')` of the plant state (eq. 6).
fn errors(x: &[f64; 6], d: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let h = 0.5 * REACH;
    (
        [x[0] - d[0], x[0] - x[2] - h, x[4] - x[0] - h],
        [x[1] - d[1], x[1] - x[3], x[5] - x[1]],
    )
}

/// `e(t)` of `e'' + K e' + K^2 e = 0` from `e(0) = e0`, `e'(0) = de0`.
fn free(k: f64, e0: f64, de0: f64, t: f64) -> f64 {
    let w = k * 3f64.sqrt() / 2.0;
    let b = (de0 + 0.5 * k * e0) / w;
    (-0.5 * k * t).exp() * (e0 * (w * t).cos() + b * (w * t).sin())
}

/// `e(t)` of `e'' + K e' + K^2 e = sign * ad(t)` with the sine's `ad = -A w^2 sin(w t)`.
fn forced_by_sine(k: f64, sign: f64, e0: f64, de0: f64, t: f64) -> f64 {
    // Particular solution P sin + Q cos: (K^2 - w^2) P - K w Q = F, K w P + (K^2 - w^2) Q = 0.
    let f = -sign * AMPLITUDE * OMEGA * OMEGA;
    let (a, b) = (k * k - OMEGA * OMEGA, k * OMEGA);
    let det = a * a + b * b;
    let (p, q) = (a * f / det, -b * f / det);
    let particular = |t: f64| p * (OMEGA * t).sin() + q * (OMEGA * t).cos();
    let particular_rate = OMEGA * p;
    particular(t) + free(k, e0 - particular(0.0), de0 - particular_rate, t)
}

/// Largest deviation of each simulated error from `want(i, e0_i, de0_i, t)`.
fn deviation(
    rows: &[(f64, [f64; 6])],
    desired: Desired,
    want: impl Fn(usize, f64, f64, f64) -> f64,
) -> [f64; 3] {
    let (e_init, de_init) = errors(&rows[0].1, desired(0.0));
    let mut worst = [0.0f64; 3];
    for (t, x) in rows {
        let (e, _) = errors(x, desired(*t));
        for i in 0..3 {
            worst[i] = worst[i].max((e[i] - want(i, e_init[i], de_init[i], *t)).abs());
        }
    }
    worst
}

fn check_consistent(reference: &str, desired: Desired, duration: f64) {
    let rows = run_proportional(&scenario("consistent", reference, duration));
    let worst = deviation(&rows, desired, |i, e0, de0, t| free(GAINS[i], e0, de0, t));
    println!("consistent, {reference:?}: max |e - closed form| = {worst:?} m");
    assert!(worst.iter().all(|&w| w < TOL), "{worst:?}");
}

#[test]
fn consistent_law_errors_follow_the_second_order_closed_form_on_the_trapezoid() {
    check_consistent(
        "kind = \"trapezoid\"\naccel = 0.05\nramp_time = 10.0\ncruise_time = 40.0",
        trapezoid,
        80.0,
    );
}

#[test]
fn consistent_law_errors_follow_the_second_order_closed_form_on_the_sine() {
    check_consistent(
        "kind = \"sine\"\namplitude = 5.0\nomega = 0.07",
        sine,
        120.0,
    );
}

/// The printed law: e0 still follows the closed form, e1 and e2 follow it only with the
/// forcing `+ad` and `-ad`, and miss the unforced one by far more than the tolerance.
#[test]
fn paper_law_leaves_plus_and_minus_ad_in_the_robot_errors() {
    let rows = run_proportional(&scenario(
        "paper",
        "kind = \"sine\"\namplitude = 5.0\nomega = 0.07",
        120.0,
    ));
    let signs = [0.0, 1.0, -1.0];
    let forced = deviation(&rows, sine, |i, e0, de0, t| {
        forced_by_sine(GAINS[i], signs[i], e0, de0, t)
    });
    let unforced = deviation(&rows, sine, |i, e0, de0, t| free(GAINS[i], e0, de0, t));
    println!("paper law: forced {forced:?} m, unforced {unforced:?} m");
    assert!(forced.iter().all(|&w| w < TOL), "{forced:?}");
    assert!(unforced[0] < TOL, "e0 is unaffected: {unforced:?}");
    // |ad| <= A w^2 = 0.0245 m/s^2 gives a steady error of about ad / K^2 = 0.04 m.
    assert!(unforced[1] > 1e-2 && unforced[2] > 1e-2, "{unforced:?}");
}

/// The hook itself: without it, the same start with on-off thrusters does not follow the
/// closed form (so the test above is not passing by construction).
#[test]
fn on_off_thrusters_do_not_follow_the_closed_form() {
    let s = scenario(
        "consistent",
        "kind = \"sine\"\namplitude = 5.0\nomega = 0.07",
        60.0,
    );
    let rows = run(&s, false);
    let worst = deviation(&rows, sine, |i, e0, de0, t| free(GAINS[i], e0, de0, t));
    assert!(worst[0] < TOL, "e0 never sees the thrusters: {worst:?}");
    assert!(worst[1] > 1e-3 || worst[2] > 1e-3, "{worst:?}");
}
