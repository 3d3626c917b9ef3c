use crate::{
    AffineModel, Direction, GuardKind, GuardRows, GuardSpec, HybridModel, Jump, JumpAction,
};

/// A thermostat: `x' = -x + b u` with `u` in {0, 1}; `u` switches on when `x` falls to `low`
/// and off when it rises to `high`. Mode: `u` on (`true`) or off.
#[derive(Debug, Clone, Copy)]
pub struct Thermostat {
    /// Heater gain (units of x per second).
    pub b: f64,
    /// Turn-on threshold.
    pub low: f64,
    /// Turn-off threshold.
    pub high: f64,
}

impl Default for Thermostat {
    /// The reference case: b = 2, L = 0.5, H = 1.
    fn default() -> Self {
        Self {
            b: 2.0,
            low: 0.5,
            high: 1.0,
        }
    }
}

impl Thermostat {
    /// Time heating from `low` to `high`: `ln((b - L) / (b - H))` (s).
    pub fn on_time(&self) -> f64 {
        ((self.b - self.low) / (self.b - self.high)).ln()
    }

    /// Time cooling from `high` to `low`: `ln(H / L)` (s).
    pub fn off_time(&self) -> f64 {
        (self.high / self.low).ln()
    }

    /// The period of the limit cycle: `ln((b - L)/(b - H)) + ln(H/L)` (s).
    pub fn period(&self) -> f64 {
        self.on_time() + self.off_time()
    }

    /// Time from `x0` (heating) to the first turn-off at `high`: `ln((b - x0)/(b - H))` (s).
    pub fn first_off(&self, x0: f64) -> f64 {
        ((self.b - x0) / (self.b - self.high)).ln()
    }
}

impl HybridModel for Thermostat {
    type Mode = bool;
    fn dim(&self) -> usize {
        1
    }
    fn flow(&self, _t: f64, x: &[f64], on: &bool, dx: &mut [f64]) {
        dx[0] = -x[0] + if *on { self.b } else { 0.0 };
    }
    fn guard_count(&self) -> usize {
        2
    }
    fn guard_spec(&self, i: usize, on: &bool) -> Option<GuardSpec> {
        match (i, *on) {
            (0, false) => Some(GuardSpec::new(
                "heater_on",
                Direction::Falling,
                GuardKind::Jump,
            )),
            (1, true) => Some(GuardSpec::new(
                "heater_off",
                Direction::Rising,
                GuardKind::Jump,
            )),
            _ => None,
        }
    }
    fn guard(&self, i: usize, _t: f64, x: &[f64], _on: &bool) -> f64 {
        if i == 0 {
            x[0] - self.low
        } else {
            x[0] - self.high
        }
    }
    fn guard_rate(&self, _i: usize, _t: f64, _x: &[f64], _on: &bool, dx: &[f64]) -> f64 {
        dx[0]
    }
    fn jump(&mut self, cause: Jump, _t: f64, _x: &mut [f64], on: &mut bool) -> JumpAction {
        if let Jump::Guard(i) = cause {
            *on = i == 0;
        }
        JumpAction::Continue
    }
}

/// Affine on `z = [x, 1]`: `M = [[-1, b u], [0, 0]]`; the guards are `x - L` and `x - H`.
impl AffineModel for Thermostat {
    fn augmented_dim(&self) -> usize {
        2
    }
    fn lift(&self, _t: f64, x: &[f64], _on: &bool, z: &mut [f64]) {
        z[0] = x[0];
        z[1] = 1.0;
    }
    fn flow_matrix(&self, _t: f64, on: &bool, m: &mut [f64]) {
        m.copy_from_slice(&[-1.0, if *on { self.b } else { 0.0 }, 0.0, 0.0]);
    }
    fn guard_rows(&self, i: usize, _t: f64, _on: &bool, out: &mut GuardRows) {
        out.factors = 1;
        out.rows[0].copy_from_slice(&[1.0, if i == 0 { -self.low } else { -self.high }]);
    }
}
