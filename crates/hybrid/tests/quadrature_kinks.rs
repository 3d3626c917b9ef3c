//! `GuardKind::QuadratureKink`: kinks of a quadrature's integrand handled inside the step,
//! against closed forms, and against the same model with the step cut at every kink
//! (`GuardKind::Kink`).

use std::f64::consts::PI;

use proptest::prelude::*;

use oosim_hybrid::{
    Direction, EventKind, EventRecord, GuardKind, GuardSpec, HybridModel, Jump, JumpAction,
    Observer, Simulator, SolverConfig, Stats, Tolerance,
};

/// `x' = 1` (so `x = t`) and the quadrature `q' = s p(t)` with `p` a quartic with four roots
/// in (0, 1) and `s` the branch sign held in the mode: `q(t) = integral |p|`. The guard is
/// `p(t)`. DP5 integrates a quartic in `t` exactly and 3-point Gauss–Legendre is exact for
/// degree 5, so with quadrature kinks the result is exact to rounding even when all four
/// kinks fall in one step.
struct Quartic {
    roots: [f64; 4],
    kind: GuardKind,
    /// Stop the run at the `stop_at`-th kink (1-based), if set.
    stop_at: Option<usize>,
    kinks: usize,
}

const ROOTS: [f64; 4] = [0.13, 0.29, 0.41, 0.67];

fn p(roots: &[f64; 4], t: f64) -> f64 {
    roots.iter().map(|r| t - r).product()
}

/// The coefficients of `p`, lowest degree first.
fn coefficients(roots: &[f64; 4]) -> [f64; 5] {
    let mut c = [1.0, 0.0, 0.0, 0.0, 0.0];
    for (deg, &r) in roots.iter().enumerate() {
        // Multiply the polynomial of degree `deg` by (t - r).
        for k in (0..=deg + 1).rev() {
            let lower = if k > 0 { c[k - 1] } else { 0.0 };
            let here = if k <= deg { c[k] } else { 0.0 };
            c[k] = lower - r * here;
        }
    }
    c
}

/// `integral_0^T |p(t)| dt` in closed form: the antiderivative between the roots.
fn integral_abs_p(roots: &[f64; 4], t_end: f64) -> f64 {
    let c = coefficients(roots);
    let anti = |t: f64| {
        c.iter()
            .enumerate()
            .map(|(k, ck)| ck * t.powi(k as i32 + 1) / (k as f64 + 1.0))
            .sum::<f64>()
    };
    let mut cuts = vec![0.0];
    cuts.extend(roots.iter().copied().filter(|&r| r < t_end));
    cuts.push(t_end);
    cuts.windows(2)
        .map(|w| (anti(w[1]) - anti(w[0])).abs())
        .sum()
}

impl HybridModel for Quartic {
    type Mode = f64;
    fn dim(&self) -> usize {
        2
    }
    fn quadrature_start(&self) -> usize {
        1
    }
    fn flow(&self, t: f64, _x: &[f64], sign: &f64, dx: &mut [f64]) {
        dx[0] = 1.0;
        dx[1] = sign * p(&self.roots, t);
    }
    fn guard_count(&self) -> usize {
        1
    }
    fn guard_spec(&self, _i: usize, _m: &f64) -> Option<GuardSpec> {
        Some(GuardSpec::new("p", Direction::Either, self.kind))
    }
    fn guard(&self, _i: usize, t: f64, _x: &[f64], _m: &f64) -> f64 {
        p(&self.roots, t)
    }
    fn jump(&mut self, cause: Jump, t: f64, _x: &mut [f64], sign: &mut f64) -> JumpAction {
        match cause {
            Jump::Initial => *sign = p(&self.roots, t).signum(),
            Jump::Guard(_) => {
                *sign = -*sign;
                self.kinks += 1;
                if Some(self.kinks) == self.stop_at {
                    return JumpAction::Stop;
                }
            }
            Jump::Time => {}
        }
        JumpAction::Continue
    }
}

#[derive(Default)]
struct Times(Vec<f64>);
impl<M: HybridModel> Observer<M> for Times {
    fn on_event(&mut self, e: &EventRecord<'_, M>) {
        if matches!(e.kind, EventKind::Guard { .. }) {
            self.0.push(e.t);
        }
    }
}

/// One step of exactly 1 s with 9 interior guard samples (0.1 s apart: one root between
/// each pair that holds one). The 5th-order solution integrates a quartic in `t` exactly but
/// the embedded 4th-order estimate does not, so `q`'s tolerance is loose enough to accept it.
fn one_step_config() -> SolverConfig {
    let mut cfg = SolverConfig::with_tolerances(1e-10, 1e-12);
    cfg.atol = Tolerance::PerComponent(vec![1e-12, 1.0]);
    cfg.h_init = Some(1.0);
    cfg.h_max = 1.0;
    cfg.guard_samples = 9;
    cfg
}

/// Tolerances tight for both components (the steps then resolve the quintic `q`).
fn tight_config() -> SolverConfig {
    let mut cfg = SolverConfig::with_tolerances(1e-12, 1e-14);
    cfg.guard_samples = 9;
    cfg
}

fn run_quartic(
    kind: GuardKind,
    stop_at: Option<usize>,
    cfg: SolverConfig,
) -> (Vec<f64>, [f64; 2], Stats, f64) {
    run_roots(ROOTS, kind, stop_at, cfg)
}

fn run_roots(
    roots: [f64; 4],
    kind: GuardKind,
    stop_at: Option<usize>,
    cfg: SolverConfig,
) -> (Vec<f64>, [f64; 2], Stats, f64) {
    let mut model = Quartic {
        roots,
        kind,
        stop_at,
        kinks: 0,
    };
    let mut x = [0.0, 0.0];
    let mut times = Times::default();
    let out = Simulator::new(cfg)
        .run(&mut model, 0.0, &mut x, &mut 1.0, 1.0, &mut times)
        .unwrap();
    (times.0, x, out.stats, out.t)
}

#[test]
fn four_kinks_in_one_step_integrate_exactly() {
    let (times, x, stats, _) = run_quartic(GuardKind::QuadratureKink, None, one_step_config());
    assert_eq!(stats.steps, 1, "one step of 1 s holds all four kinks");
    assert_eq!(times.len(), 4, "{times:?}");
    for (t, r) in times.iter().zip(ROOTS) {
        assert!((t - r).abs() < 1e-14, "kink at {t}, root {r}");
    }
    let exact = integral_abs_p(&ROOTS, 1.0);
    assert!(
        (x[1] - exact).abs() < 1e-15,
        "{} vs closed form {exact}",
        x[1]
    );
    assert!((x[0] - 1.0).abs() < 1e-15);
    // Cut at every kink instead, the same step sequence takes the quadrature from the
    // interpolant at each cut, which is not exact for the quintic q: the error shows.
    let (_, cut, cut_stats, _) = run_quartic(GuardKind::Kink, None, one_step_config());
    assert!(cut_stats.steps > 1);
    assert!((cut[1] - exact).abs() > 1e-6, "{} vs {exact}", cut[1]);
}

#[test]
fn cutting_at_the_same_kinks_gives_the_same_integral_in_more_steps() {
    let exact = integral_abs_p(&ROOTS, 1.0);
    let (soft_times, soft, soft_stats, _) =
        run_quartic(GuardKind::QuadratureKink, None, tight_config());
    let (cut_times, cut, cut_stats, _) = run_quartic(GuardKind::Kink, None, tight_config());
    assert_eq!(soft_times.len(), 4);
    assert_eq!(cut_times.len(), 4);
    for ((a, b), r) in soft_times.iter().zip(&cut_times).zip(ROOTS) {
        assert!(
            (a - r).abs() < 1e-14 && (b - r).abs() < 1e-14,
            "{a}, {b} vs {r}"
        );
    }
    for (name, q) in [("soft", soft[1]), ("cut", cut[1])] {
        // rtol 1e-12 over a run of 1 s: a few 1e-13 (measured 1.6e-13 with cuts).
        assert!((q - exact).abs() < 5e-13, "{name}: {q} vs {exact}");
    }
    assert!(
        soft_stats.steps < cut_stats.steps,
        "cut {} steps, soft {}",
        cut_stats.steps,
        soft_stats.steps
    );
}

#[test]
fn a_stop_at_a_quadrature_kink_returns_the_state_there() {
    let (times, x, _, t) = run_quartic(GuardKind::QuadratureKink, Some(2), tight_config());
    assert_eq!(times.len(), 2);
    assert!((t - ROOTS[1]).abs() < 1e-14, "stopped at {t}");
    assert!((x[0] - t).abs() < 1e-14, "x = t at the stop: {}", x[0]);
    // The state at the stop comes from the interpolant (measured error 4.6e-14).
    let exact = integral_abs_p(&ROOTS, t);
    assert!((x[1] - exact).abs() < 2e-13, "{} vs {exact}", x[1]);
}

/// The harmonic oscillator `x'' = -x` from `x = 0, v = 1` (`x = sin t`) with the
/// quadratures `integral |x| dt` and `integral max(v, 0)^2 dt`, kinked where `x` and `v`
/// change sign.
struct Oscillator {
    kind: GuardKind,
}

impl HybridModel for Oscillator {
    /// Signs of `x` and `v`.
    type Mode = [f64; 2];
    fn dim(&self) -> usize {
        4
    }
    fn quadrature_start(&self) -> usize {
        2
    }
    fn flow(&self, _t: f64, x: &[f64], s: &[f64; 2], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -x[0];
        dx[2] = s[0] * x[0];
        dx[3] = if s[1] > 0.0 { x[1] * x[1] } else { 0.0 };
    }
    fn guard_count(&self) -> usize {
        2
    }
    fn guard_spec(&self, i: usize, _m: &[f64; 2]) -> Option<GuardSpec> {
        let name = if i == 0 { "x" } else { "v" };
        Some(GuardSpec::new(name, Direction::Either, self.kind))
    }
    fn guard(&self, i: usize, _t: f64, x: &[f64], _m: &[f64; 2]) -> f64 {
        x[i]
    }
    fn jump(&mut self, cause: Jump, _t: f64, x: &mut [f64], s: &mut [f64; 2]) -> JumpAction {
        match cause {
            // x starts on its surface, moving up.
            Jump::Initial => *s = [1.0, x[1].signum()],
            Jump::Guard(i) => s[i] = -s[i],
            Jump::Time => {}
        }
        JumpAction::Continue
    }
}

fn run_oscillator(kind: GuardKind, t_end: f64) -> ([f64; 4], Stats, Vec<f64>) {
    let mut x = [0.0, 1.0, 0.0, 0.0];
    let mut times = Times::default();
    let out = Simulator::new(SolverConfig::with_tolerances(1e-10, 1e-12))
        .run(
            &mut Oscillator { kind },
            0.0,
            &mut x,
            &mut [1.0, 1.0],
            t_end,
            &mut times,
        )
        .unwrap();
    (x, out.stats, times.0)
}

#[test]
fn oscillator_quadratures_match_the_closed_form_without_cutting_steps() {
    let t_end = 20.0 * PI + 1.0;
    let (soft, soft_stats, times) = run_oscillator(GuardKind::QuadratureKink, t_end);
    let (cut, cut_stats, _) = run_oscillator(GuardKind::Kink, t_end);
    // integral_0^T |sin t| = 2 floor(T / pi) + 1 - cos(T mod pi); integral max(cos, 0)^2 is
    // pi / 2 per period plus the part of the last one.
    let abs_exact = 40.0 + 1.0 - 1f64.cos();
    let cos2_pos = |a: f64, b: f64| 0.5 * (b - a) + 0.25 * ((2.0 * b).sin() - (2.0 * a).sin());
    let cos2_exact = 10.0 * PI / 2.0 + cos2_pos(0.0, 1.0);
    for (name, x, stats) in [("soft", soft, soft_stats), ("cut", cut, cut_stats)] {
        assert!(
            (x[2] - abs_exact).abs() < 1e-9 * abs_exact,
            "{name}: integral |x| {} vs {abs_exact}",
            x[2]
        );
        assert!(
            (x[3] - cos2_exact).abs() < 1e-9 * cos2_exact,
            "{name}: integral max(v,0)^2 {} vs {cos2_exact}",
            x[3]
        );
        assert!((x[0] - t_end.sin()).abs() < 1e-8, "{name}: x {}", x[0]);
        assert_eq!(stats.events, 40, "{name}: events");
    }
    // Kinks at every multiple of pi / 2.
    for (k, t) in times.iter().enumerate() {
        let exact = (k + 1) as f64 * PI / 2.0;
        assert!((t - exact).abs() < 1e-8, "kink {k} at {t}, exact {exact}");
    }
    assert!(
        soft_stats.steps < cut_stats.steps,
        "soft {} steps, cut {}",
        soft_stats.steps,
        cut_stats.steps
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// Random roots, random largest step: with interior guard samples closer than the roots,
    /// every root is found at its place and `integral |p|` matches the closed form whatever
    /// the number of kinks per step (a step of 1 s holds all four).
    #[test]
    fn random_quartics_integrate_exactly(
        gaps in proptest::array::uniform5(0.11f64..0.5),
        h_max in prop_oneof![Just(1.0), Just(0.5), Just(0.25), Just(0.125)],
    ) {
        // The roots are the partial sums of the first four gaps, all five scaled to fit in
        // (0, 1).
        let total: f64 = gaps.iter().sum();
        let scale = if total > 1.0 { 1.0 / total } else { 1.0 };
        let mut roots = [0.0; 4];
        let mut at = 0.0;
        for k in 0..4 {
            at += gaps[k] * scale;
            roots[k] = at;
        }
        let spacing = roots.windows(2).map(|w| w[1] - w[0]).fold(roots[0], f64::min);
        let mut cfg = one_step_config();
        cfg.h_max = h_max;
        cfg.h_init = Some(h_max);
        // Interior samples less than 0.9 times the roots' spacing apart.
        cfg.guard_samples = ((h_max / (0.9 * spacing)).ceil() as usize).max(9);
        let (times, x, _, _) = run_roots(roots, GuardKind::QuadratureKink, None, cfg);
        prop_assert_eq!(times.len(), 4, "{:?} for roots {:?}", times, roots);
        for (t, r) in times.iter().zip(roots) {
            prop_assert!((t - r).abs() < 1e-13, "kink at {}, root {}", t, r);
        }
        let exact = integral_abs_p(&roots, 1.0);
        prop_assert!((x[1] - exact).abs() < 1e-15, "{} vs {} for roots {:?}", x[1], exact, roots);
    }
}
