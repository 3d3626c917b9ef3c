//! Regression: a quadrature whose integrand is rounding noise (analytically zero) must be
//! accepted by the exact engine's adaptive rule at once, through its absolute floor, not
//! bisected to the deepest level on every chunk (the paper trapezoid's `int e0^2` took 52
//! million flow evaluations that way); the other quadratures stay exact.

use oosim_hybrid::known::EventLog;
use oosim_hybrid::{
    AffineModel, GuardRows, HybridModel, Jump, JumpAction, Simulator, SolverConfig,
};

/// `x'' = -x` from `(1, 0)` with two quadratures: `int x^2 dt` and `int (x^2 + v^2 - 1) dt`,
/// whose integrand is zero on the exact solution and rounding noise (about 1e-16) on the
/// computed one.
#[derive(Debug, Clone, Copy)]
struct NoisyOscillator;

impl HybridModel for NoisyOscillator {
    type Mode = ();
    fn dim(&self) -> usize {
        4
    }
    fn quadrature_start(&self) -> usize {
        2
    }
    fn flow(&self, _t: f64, x: &[f64], _m: &(), dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -x[0];
        dx[2] = x[0] * x[0];
        dx[3] = x[0] * x[0] + x[1] * x[1] - 1.0;
    }
    fn jump(&mut self, _c: Jump, _t: f64, _x: &mut [f64], _m: &mut ()) -> JumpAction {
        JumpAction::Continue
    }
}

impl AffineModel for NoisyOscillator {
    fn augmented_dim(&self) -> usize {
        3
    }
    fn lift(&self, _t: f64, x: &[f64], _m: &(), z: &mut [f64]) {
        z[..2].copy_from_slice(&x[..2]);
        z[2] = 1.0;
    }
    fn flow_matrix(&self, _t: f64, _m: &(), m: &mut [f64]) {
        m.fill(0.0);
        m[1] = 1.0;
        m[3] = -1.0;
    }
    fn guard_rows(&self, _i: usize, _t: f64, _m: &(), _out: &mut GuardRows) {}
}

#[test]
fn exact_noise_integrand_is_accepted_without_bisection() {
    let t_end = 50.0;
    let mut x = [1.0, 0.0, 0.0, 0.0];
    let mut sim = Simulator::new(SolverConfig::default());
    sim.run_affine(
        &mut NoisyOscillator,
        0.0,
        &mut x,
        &mut (),
        t_end,
        &mut EventLog::default(),
    )
    .unwrap();
    // int_0^T cos^2 = T / 2 + sin(2 T) / 4.
    let sq = t_end / 2.0 + (2.0 * t_end).sin() / 4.0;
    assert!(((x[2] - sq) / sq).abs() <= 1e-14, "{} vs {sq}", x[2]);
    assert!(x[3].abs() <= 1e-13, "noise integral {:e}", x[3]);
    let stats = sim.stats();
    // One Gauss–Kronrod panel of 15 evaluations per 1 s chunk, a few halvings at most for
    // `x^2` (bisection to the deepest level would be 2^12 panels per chunk).
    assert!(
        stats.rhs_evals <= 15 * 8 * stats.steps,
        "{} flow evaluations over {} chunks",
        stats.rhs_evals,
        stats.steps
    );
}
