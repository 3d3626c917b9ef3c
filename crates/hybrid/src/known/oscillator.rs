use crate::{
    AffineModel, Direction, GuardKind, GuardRows, GuardSpec, HybridModel, Jump, JumpAction,
};

/// The harmonic oscillator `x'' = -x` (state `[x, x']`) with an observe guard on `x` in
/// both directions: from `x(0) = 1, x'(0) = 0` its zero crossings are at `(k + 1/2) pi`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Oscillator;

impl Oscillator {
    /// The `k`-th zero crossing (k = 0, 1, ...): `(k + 1/2) pi` (s).
    pub fn crossing(k: usize) -> f64 {
        (k as f64 + 0.5) * std::f64::consts::PI
    }
}

impl HybridModel for Oscillator {
    type Mode = ();
    fn dim(&self) -> usize {
        2
    }
    fn flow(&self, _t: f64, x: &[f64], _m: &(), dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -x[0];
    }
    fn guard_count(&self) -> usize {
        1
    }
    fn guard_spec(&self, _i: usize, _m: &()) -> Option<GuardSpec> {
        Some(GuardSpec::new(
            "zero",
            Direction::Either,
            GuardKind::Observe,
        ))
    }
    fn guard(&self, _i: usize, _t: f64, x: &[f64], _m: &()) -> f64 {
        x[0]
    }
    fn jump(&mut self, _c: Jump, _t: f64, _x: &mut [f64], _m: &mut ()) -> JumpAction {
        JumpAction::Continue
    }
}

/// Linear on `z = [x, x', 1]`: `M = [[0, 1, 0], [-1, 0, 0], [0, 0, 0]]`; the guard is `x`.
impl AffineModel for Oscillator {
    fn augmented_dim(&self) -> usize {
        3
    }
    fn lift(&self, _t: f64, x: &[f64], _m: &(), z: &mut [f64]) {
        z[..2].copy_from_slice(x);
        z[2] = 1.0;
    }
    fn flow_matrix(&self, _t: f64, _m: &(), m: &mut [f64]) {
        m.fill(0.0);
        m[1] = 1.0;
        m[3] = -1.0;
    }
    fn guard_rows(&self, _i: usize, _t: f64, _m: &(), out: &mut GuardRows) {
        out.factors = 1;
        out.rows[0].copy_from_slice(&[1.0, 0.0, 0.0]);
    }
}
