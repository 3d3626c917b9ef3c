//! Regression: at a located crossing the exact engine's state must be on the new side by the
//! MODEL's own guard evaluation ([`HybridModel::guard`]), not only by the guard's affine rows.
//! A reset map that decides a branch from the sign of the guard at the crossing otherwise
//! keeps the old branch whenever the two arithmetic paths disagree in sign within rounding
//! next to the root, and the quadrature of that branch is integrated on the wrong side.

use oosim_hybrid::known::EventLog;
use oosim_hybrid::{
    AffineModel, Direction, GuardKind, GuardRows, GuardSpec, HybridModel, Jump, JumpAction,
    Simulator, SolverConfig,
};

/// Threshold of the guard `x - A` (units of x).
const A: f64 = 0.3;

/// `x'' = -x` from `x = 1`, with the quadrature `int max(x - A, 0) dt` whose branch (the
/// mode: above the threshold or not) the reset map of the quadrature-kink guard `x - A` sets
/// from the sign of [`HybridModel::guard`] at the crossing. That guard is evaluated in a
/// frame offset by 100, `((x + 100) - 100) - A`: `x` rounded to a multiple of
/// `ulp(100) = 2^-46 = 1.4e-14`, minus `A` (never exactly zero, `A` being no such
/// multiple), while its row is `[1, 0, -A]`. The rounded guard turns positive where `x`
/// passes the midpoint of the multiples around `A`, `0.3 * 2^-46 = 4.3e-15` past `A`: at
/// each rising root of the row the model's guard is still negative for the next few ulps
/// of `t` (until `t = 32 s`, where an ulp of `t` moves `x` by `3.4e-15` at most).
#[derive(Debug, Clone, Default)]
struct ThresholdOscillator {
    /// `(t, above)` decided by every guard jump.
    decisions: Vec<(f64, bool)>,
}

impl ThresholdOscillator {
    fn guard_value(x: &[f64]) -> f64 {
        ((x[0] + 100.0) - 100.0) - A
    }
}

impl HybridModel for ThresholdOscillator {
    type Mode = bool;
    fn dim(&self) -> usize {
        3
    }
    fn quadrature_start(&self) -> usize {
        2
    }
    fn flow(&self, _t: f64, x: &[f64], above: &bool, dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -x[0];
        dx[2] = if *above { x[0] - A } else { 0.0 };
    }
    fn guard_count(&self) -> usize {
        1
    }
    fn guard_spec(&self, _i: usize, _above: &bool) -> Option<GuardSpec> {
        Some(GuardSpec::new(
            "threshold",
            Direction::Either,
            GuardKind::QuadratureKink,
        ))
    }
    fn guard(&self, _i: usize, _t: f64, x: &[f64], _above: &bool) -> f64 {
        Self::guard_value(x)
    }
    fn jump(&mut self, cause: Jump, t: f64, x: &mut [f64], above: &mut bool) -> JumpAction {
        // The branch from the guard's sign; exactly on the surface, from the sign of its rate
        // `x' = v` (the side the flow goes to).
        let g = Self::guard_value(x);
        *above = if g != 0.0 { g > 0.0 } else { x[1] > 0.0 };
        if matches!(cause, Jump::Guard(_)) {
            self.decisions.push((t, *above));
        }
        JumpAction::Continue
    }
}

impl AffineModel for ThresholdOscillator {
    fn augmented_dim(&self) -> usize {
        3
    }
    fn lift(&self, _t: f64, x: &[f64], _above: &bool, z: &mut [f64]) {
        z[..2].copy_from_slice(&x[..2]);
        z[2] = 1.0;
    }
    fn flow_matrix(&self, _t: f64, _above: &bool, m: &mut [f64]) {
        m.fill(0.0);
        m[1] = 1.0;
        m[3] = -1.0;
    }
    fn guard_rows(&self, _i: usize, _t: f64, _above: &bool, out: &mut GuardRows) {
        out.factors = 1;
        out.rows[0].copy_from_slice(&[1.0, 0.0, -A]);
    }
}

/// `int_0^T max(cos t - A, 0) dt` in closed form: per period `2 (sin th - A th)` with
/// `th = acos A`, and the partial period.
fn closed_form(t_end: f64) -> f64 {
    let tau = 2.0 * std::f64::consts::PI;
    let th = A.acos();
    let periods = (t_end / tau).floor();
    let r = t_end - periods * tau;
    let mut sum = periods * 2.0 * (th.sin() - A * th);
    let u = r.min(th);
    sum += u.sin() - A * u;
    if r > tau - th {
        sum += r.sin() + th.sin() - A * (r - tau + th);
    }
    sum
}

#[test]
fn exact_kink_branch_is_decided_on_the_new_side_at_every_crossing() {
    let t_end = 400.0;
    let mut model = ThresholdOscillator::default();
    let mut x = [1.0, 0.0, 0.0];
    let mut above = true;
    let mut log = EventLog::default();
    Simulator::new(SolverConfig::default())
        .run_affine(&mut model, 0.0, &mut x, &mut above, t_end, &mut log)
        .unwrap();
    let times = log.times_of("threshold");
    // Two crossings per period 2 pi: 127 by t = 400 s (the first at acos 0.3 = 1.27 s).
    let expected = {
        let (tau, th) = (2.0 * std::f64::consts::PI, A.acos());
        (0..200)
            .flat_map(|k| [th + k as f64 * tau, (k + 1) as f64 * tau - th])
            .filter(|&t| t < t_end)
            .collect::<Vec<_>>()
    };
    assert_eq!(times.len(), expected.len());
    assert_eq!(model.decisions.len(), expected.len());
    for (k, ((t, above), te)) in model.decisions.iter().zip(&expected).enumerate() {
        // Crossing k leaves the branch above for odd k (a rising crossing), below for even.
        assert_eq!(
            *above,
            k % 2 == 1,
            "crossing {k} at {t}: branch not switched"
        );
        assert!((t - te).abs() <= 1e-11, "crossing {k}: {t} vs {te}");
    }
    let exact = closed_form(t_end);
    assert!(
        ((x[2] - exact) / exact).abs() <= 1e-12,
        "int max(x - A, 0): {} vs {exact}",
        x[2]
    );
}
