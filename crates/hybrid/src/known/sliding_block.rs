use crate::{
    AffineModel, Direction, GuardKind, GuardRows, GuardSpec, HybridModel, Jump, JumpAction,
};

/// `x' = c - sgn(x)` with `0 < c < 1`: from `x > 0` the state falls at `1 - c`, reaches the
/// surface `x = 0` and, since from below it would rise at `1 + c`, slides there forever with
/// Filippov fraction `a = (1 + c) / 2` of the positive side. Mode: the sign the state is on
/// (`true` for `x >= 0`).
#[derive(Debug, Clone, Copy)]
pub struct SlidingBlock {
    /// The constant drift `c` (1/s).
    pub c: f64,
}

impl Default for SlidingBlock {
    /// The reference case: c = 0.5, so from x(0) = 1 the surface is reached at t = 2 and the
    /// fraction is 0.75.
    fn default() -> Self {
        Self { c: 0.5 }
    }
}

impl SlidingBlock {
    /// Time to reach `x = 0` from `x0 > 0`: `x0 / (1 - c)` (s).
    pub fn arrival(&self, x0: f64) -> f64 {
        x0 / (1.0 - self.c)
    }

    /// The Filippov fraction of the positive side on the surface: `(1 + c) / 2`.
    pub fn fraction(&self) -> f64 {
        (1.0 + self.c) / 2.0
    }
}

impl HybridModel for SlidingBlock {
    type Mode = bool;
    fn dim(&self) -> usize {
        1
    }
    fn flow(&self, _t: f64, _x: &[f64], positive: &bool, dx: &mut [f64]) {
        dx[0] = self.c - if *positive { 1.0 } else { -1.0 };
    }
    fn guard_count(&self) -> usize {
        1
    }
    fn guard_spec(&self, _i: usize, positive: &bool) -> Option<GuardSpec> {
        let dir = if *positive {
            Direction::Falling
        } else {
            Direction::Rising
        };
        Some(GuardSpec::new("sign", dir, GuardKind::Jump))
    }
    fn guard(&self, _i: usize, _t: f64, x: &[f64], _p: &bool) -> f64 {
        x[0]
    }
    fn guard_rate(&self, _i: usize, _t: f64, _x: &[f64], _p: &bool, dx: &[f64]) -> f64 {
        dx[0]
    }
    fn jump(&mut self, cause: Jump, _t: f64, x: &mut [f64], positive: &mut bool) -> JumpAction {
        match cause {
            Jump::Initial => *positive = x[0] >= 0.0,
            Jump::Guard(_) => *positive = !*positive,
            Jump::Time => {}
        }
        JumpAction::Continue
    }
}

/// Affine on `z = [x, 1]`: `M = [[0, c -+ 1], [0, 0]]` (the sides differ only in the
/// constant column, so the Filippov sliding field is affine too); the guard is `x`.
impl AffineModel for SlidingBlock {
    fn augmented_dim(&self) -> usize {
        2
    }
    fn lift(&self, _t: f64, x: &[f64], _p: &bool, z: &mut [f64]) {
        z[0] = x[0];
        z[1] = 1.0;
    }
    fn flow_matrix(&self, _t: f64, positive: &bool, m: &mut [f64]) {
        let u = if *positive { 1.0 } else { -1.0 };
        m.copy_from_slice(&[0.0, self.c - u, 0.0, 0.0]);
    }
    fn guard_rows(&self, _i: usize, _t: f64, _p: &bool, out: &mut GuardRows) {
        out.factors = 1;
        out.rows[0].copy_from_slice(&[1.0, 0.0]);
    }
}
