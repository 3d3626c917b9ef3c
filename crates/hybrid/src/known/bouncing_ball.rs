use crate::{
    AffineModel, Direction, GuardKind, GuardRows, GuardSpec, HybridModel, Jump, JumpAction,
};

/// A ball dropped from height `h0` (m) under gravity `g` (m/s^2), bouncing on a floor at
/// `x = 0` with restitution `e`: state `[x (m), v (m/s)]`, guard `x` falling, reset
/// `x = 0, v = -e v`. Its impacts accumulate at a finite time (Zeno).
#[derive(Debug, Clone, Copy)]
pub struct BouncingBall {
    /// Gravity (m/s^2).
    pub g: f64,
    /// Coefficient of restitution (1).
    pub e: f64,
    /// Drop height (m).
    pub h0: f64,
}

impl Default for BouncingBall {
    /// The reference case: dropped from 10 m, g = 9.81 m/s^2, e = 0.8.
    fn default() -> Self {
        Self {
            g: 9.81,
            e: 0.8,
            h0: 10.0,
        }
    }
}

impl BouncingBall {
    /// Time of the `k`-th impact (k = 1, 2, ...), in closed form:
    /// `t1 = sqrt(2 h0 / g)`, then flights of `2 e^j v1 / g` with `v1 = g t1`.
    pub fn impact_time(&self, k: usize) -> f64 {
        let t1 = (2.0 * self.h0 / self.g).sqrt();
        let v1 = self.g * t1;
        let flights: f64 = (1..k)
            .map(|j| 2.0 * self.e.powi(j as i32) * v1 / self.g)
            .sum();
        t1 + flights
    }

    /// The accumulation time of the impacts: `t1 + 2 e v1 / (g (1 - e))` (s).
    pub fn accumulation_time(&self) -> f64 {
        let t1 = (2.0 * self.h0 / self.g).sqrt();
        t1 + 2.0 * self.e * self.g * t1 / (self.g * (1.0 - self.e))
    }

    /// The initial state `[h0, 0]`.
    pub fn initial_state(&self) -> [f64; 2] {
        [self.h0, 0.0]
    }
}

impl HybridModel for BouncingBall {
    type Mode = ();
    fn dim(&self) -> usize {
        2
    }
    fn flow(&self, _t: f64, x: &[f64], _m: &(), dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -self.g;
    }
    fn guard_count(&self) -> usize {
        1
    }
    fn guard_spec(&self, _i: usize, _m: &()) -> Option<GuardSpec> {
        Some(GuardSpec::new(
            "impact",
            Direction::Falling,
            GuardKind::Jump,
        ))
    }
    fn guard(&self, _i: usize, _t: f64, x: &[f64], _m: &()) -> f64 {
        x[0]
    }
    fn guard_rate(&self, _i: usize, _t: f64, _x: &[f64], _m: &(), dx: &[f64]) -> f64 {
        dx[0]
    }
    fn jump(&mut self, cause: Jump, _t: f64, x: &mut [f64], _m: &mut ()) -> JumpAction {
        if let Jump::Guard(_) = cause {
            // The impact happens on the floor: put the ball exactly there.
            x[0] = 0.0;
            x[1] *= -self.e;
        }
        JumpAction::Continue
    }
}

/// Affine on `z = [x, v, 1]`: `x' = v`, `v' = -g`; the guard is `x`.
impl AffineModel for BouncingBall {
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
        m[3 + 2] = -self.g;
    }
    fn guard_rows(&self, _i: usize, _t: f64, _m: &(), out: &mut GuardRows) {
        out.factors = 1;
        out.rows[0].copy_from_slice(&[1.0, 0.0, 0.0]);
    }
}
