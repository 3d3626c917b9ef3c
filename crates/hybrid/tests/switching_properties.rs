//! Property tests on switching: random piecewise-linear relay systems whose exact solution
//! and exact switching times are computed independently of the integrator (closed form for
//! the 1-D family, nalgebra's matrix exponential plus bisection for the 2-D family).
//!
//! Properties, for every case: the number of located switchings equals the exact count (none
//! missed or doubled), each event time is close to the exact one, the guard value at each
//! located event is zero within the guard's rate times the event time tolerance, event times
//! increase strictly, and the state is continuous across steps and events except for the
//! reset's own jump.

mod common;

use common::Recorder;
use nalgebra::{Matrix2, Vector2};
use oosim_hybrid::{
    Direction, EventKind, GuardKind, GuardSpec, HybridModel, Jump, JumpAction, Simulator,
    SolverConfig,
};
use proptest::prelude::*;

const TOL: f64 = 1e-10;
/// Switchings per case: the run ends halfway between the exact 12th and 13th.
const SWITCHINGS: usize = 12;

fn config() -> SolverConfig {
    SolverConfig::with_tolerances(TOL, TOL)
}

// ---------------------------------------------------------------------------------------
// 1-D: x' = lambda (target_mode - x), on until x rises to `high` (then the reset drops x by
// `drop`), off until x falls to `low`.

#[derive(Debug, Clone, Copy)]
struct Relay1 {
    lambda: f64,
    low: f64,
    high: f64,
    /// Equilibrium with the relay on (above `high`) and off (below `low`).
    target_on: f64,
    target_off: f64,
    /// The reset at the turn-off: x -> x - drop (0 <= drop < high - low).
    drop: f64,
    x0: f64,
}

fn relay1() -> impl Strategy<Value = Relay1> {
    (
        0.2f64..3.0,
        -1.0f64..1.0,
        0.1f64..2.0,
        0.05f64..3.0,
        0.05f64..3.0,
        0.0f64..0.9,
        0.05f64..0.95,
    )
        .prop_map(|(lambda, low, width, above, below, drop, at)| Relay1 {
            lambda,
            low,
            high: low + width,
            target_on: low + width + above,
            target_off: low - below,
            drop: drop * width,
            x0: low + at * width,
        })
}

impl HybridModel for Relay1 {
    type Mode = bool;
    fn dim(&self) -> usize {
        1
    }
    fn flow(&self, _t: f64, x: &[f64], on: &bool, dx: &mut [f64]) {
        let target = if *on { self.target_on } else { self.target_off };
        dx[0] = self.lambda * (target - x[0]);
    }
    fn guard_count(&self) -> usize {
        2
    }
    fn guard_spec(&self, i: usize, on: &bool) -> Option<GuardSpec> {
        match (i, *on) {
            (0, true) => Some(GuardSpec::new("off", Direction::Rising, GuardKind::Jump)),
            (1, false) => Some(GuardSpec::new("on", Direction::Falling, GuardKind::Jump)),
            _ => None,
        }
    }
    fn guard(&self, i: usize, _t: f64, x: &[f64], _on: &bool) -> f64 {
        if i == 0 {
            x[0] - self.high
        } else {
            x[0] - self.low
        }
    }
    fn jump(&mut self, cause: Jump, _t: f64, x: &mut [f64], on: &mut bool) -> JumpAction {
        if let Jump::Guard(i) = cause {
            *on = i == 1;
            if i == 0 {
                x[0] -= self.drop;
            }
        }
        JumpAction::Continue
    }
}

impl Relay1 {
    /// Exact switching times, in closed form: from `xs` towards `target`, the level `level`
    /// is reached after `ln((target - xs) / (target - level)) / lambda`.
    fn exact_switchings(&self, n: usize) -> Vec<f64> {
        let (mut t, mut x, mut on) = (0.0, self.x0, true);
        let mut out = Vec::with_capacity(n);
        while out.len() < n {
            let (target, level) = if on {
                (self.target_on, self.high)
            } else {
                (self.target_off, self.low)
            };
            t += ((target - x) / (target - level)).ln() / self.lambda;
            out.push(t);
            x = if on { self.high - self.drop } else { self.low };
            on = !on;
        }
        out
    }
}

// ---------------------------------------------------------------------------------------
// 2-D: a damped oscillator under relay feedback with hysteresis,
// x' = A x + b u, A = [[0, 1], [-w^2, -2 z w]], b = [0, k]; u = +1 until x0 rises to +h,
// u = -1 until x0 falls to -h. The equilibrium under u is (k u / w^2, 0), beyond the
// threshold, so every segment ends in a switching.

#[derive(Debug, Clone, Copy)]
struct Relay2 {
    omega: f64,
    zeta: f64,
    h: f64,
    k: f64,
    x0: [f64; 2],
}

fn relay2() -> impl Strategy<Value = Relay2> {
    (
        0.5f64..3.0,
        0.05f64..1.5,
        0.1f64..1.0,
        1.2f64..4.0,
        -0.95f64..0.95,
        -1.0f64..1.0,
    )
        .prop_map(|(omega, zeta, h, ratio, at, v)| Relay2 {
            omega,
            zeta,
            h,
            k: ratio * h * omega * omega,
            x0: [at * h, v],
        })
}

impl Relay2 {
    fn a(&self) -> Matrix2<f64> {
        Matrix2::new(
            0.0,
            1.0,
            -self.omega * self.omega,
            -2.0 * self.zeta * self.omega,
        )
    }

    fn equilibrium(&self, u: f64) -> Vector2<f64> {
        Vector2::new(self.k * u / (self.omega * self.omega), 0.0)
    }

    /// Exact switching times and states, from the matrix exponential: each segment's guard
    /// `x0 - h u` is sampled on the exact solution, the first sign change bisected to 1e-15
    /// s. `None` when a crossing is nearly tangent (the count would be ill-posed) or a
    /// segment does not end within 200 s.
    fn exact_switchings(&self, n: usize) -> Option<Vec<(f64, Vector2<f64>)>> {
        let a = self.a();
        let dt = 0.02 / (self.omega * (1.0 + self.zeta));
        let phi = (a * dt).exp();
        let (mut t, mut x, mut u) = (0.0, Vector2::from(self.x0), 1.0);
        let mut out = Vec::with_capacity(n);
        while out.len() < n {
            let eq = self.equilibrium(u);
            let g = |y: &Vector2<f64>| u * (y[0] - self.h * u);
            // Sample on the exact solution (propagated by exp(A dt)) until g >= 0.
            let (mut tau, mut y, mut g_prev) = (0.0, x, g(&x));
            loop {
                let yn = eq + phi * (y - eq);
                let gn = g(&yn);
                if g_prev < 0.0 && gn >= 0.0 {
                    break;
                }
                // A local maximum of g just below zero: a near-tangency.
                if gn < 0.0 && gn > -1e-6 * self.h && tau > 0.0 {
                    return None;
                }
                tau += dt;
                y = yn;
                g_prev = gn;
                if tau > 200.0 {
                    return None;
                }
            }
            let exact_at = |s: f64| eq + (a * s).exp() * (x - eq);
            let (mut lo, mut hi) = (tau, tau + dt);
            while hi - lo > 1e-15 * (1.0 + t + hi) {
                let mid = 0.5 * (lo + hi);
                if g(&exact_at(mid)) >= 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let xe = exact_at(hi);
            // A slow crossing is ill-conditioned: |g'| = |x0'| must not be tiny.
            if xe[1].abs() < 1e-3 * self.h * self.omega {
                return None;
            }
            t += hi;
            out.push((t, xe));
            x = xe;
            u = -u;
        }
        Some(out)
    }
}

impl HybridModel for Relay2 {
    type Mode = f64;
    fn dim(&self) -> usize {
        2
    }
    fn flow(&self, _t: f64, x: &[f64], u: &f64, dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -self.omega * self.omega * x[0] - 2.0 * self.zeta * self.omega * x[1] + self.k * u;
    }
    fn guard_count(&self) -> usize {
        2
    }
    fn guard_spec(&self, i: usize, u: &f64) -> Option<GuardSpec> {
        match (i, *u > 0.0) {
            (0, true) => Some(GuardSpec::new("down", Direction::Rising, GuardKind::Jump)),
            (1, false) => Some(GuardSpec::new("up", Direction::Falling, GuardKind::Jump)),
            _ => None,
        }
    }
    fn guard(&self, i: usize, _t: f64, x: &[f64], _u: &f64) -> f64 {
        if i == 0 {
            x[0] - self.h
        } else {
            x[0] + self.h
        }
    }
    fn jump(&mut self, cause: Jump, _t: f64, _x: &mut [f64], u: &mut f64) -> JumpAction {
        if let Jump::Guard(i) = cause {
            *u = if i == 0 { -1.0 } else { 1.0 };
        }
        JumpAction::Continue
    }
}

// ---------------------------------------------------------------------------------------
// The shared checks.

/// Guard value and rate at a located event, given the state just before it.
type GuardAt = dyn Fn(&EventKind, &[f64]) -> (f64, f64);

/// Checks the reset's own jump, given the states just before and after an event.
type ResetCheck = dyn Fn(&EventKind, &[f64], &[f64]) -> Result<(), TestCaseError>;

/// Checks event times, guard values, monotonicity and continuity of a recorded run;
/// `reset(kind, x_before, x_after)` checks the reset's own jump.
fn check_run(
    rec: &Recorder,
    exact: &[f64],
    time_tol: f64,
    guard_at: &GuardAt,
    reset: &ResetCheck,
) -> Result<(), TestCaseError> {
    let cfg = config();
    let guards: Vec<_> = rec
        .events
        .iter()
        .filter(|e| matches!(e.1, EventKind::Guard { .. }))
        .collect();
    prop_assert_eq!(
        guards.len(),
        rec.events.len(),
        "only guard events expected: {:?}",
        rec.events
    );
    prop_assert_eq!(guards.len(), exact.len(), "switchings: {:?}", guards);
    for (k, (e, &te)) in guards.iter().zip(exact).enumerate() {
        let (t, kind, xb, xa) = (e.0, &e.1, &e.2, &e.3);
        prop_assert!(
            (t - te).abs() <= time_tol * (1.0 + te),
            "switching {} at {} vs exact {} ({:e})",
            k,
            t,
            te,
            t - te
        );
        let (g, rate) = guard_at(kind, xb);
        let bound = 2.0 * rate.abs() * cfg.event_tolerance(t) + 1e-14 * (1.0 + xb[0].abs());
        prop_assert!(
            g.abs() <= bound,
            "switching {} at {}: guard {:e}, bound {:e}",
            k,
            t,
            g,
            bound
        );
        reset(kind, xb, xa)?;
    }
    for w in guards.windows(2) {
        prop_assert!(w[1].0 > w[0].0, "times {} then {}", w[0].0, w[1].0);
    }
    // Continuity: each step starts where the previous one ended, in time and state, except
    // across an event, where the previous step ends in the event's x_before and the next
    // starts from its x_after.
    let close = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .all(|(p, q)| (p - q).abs() <= 4.0 * f64::EPSILON * (1.0 + p.abs()))
    };
    let mut events = guards.iter().peekable();
    for w in rec.steps.windows(2) {
        let ((_, _, t1, x1), (t0, x0, _, _)) = (&w[0], &w[1]);
        prop_assert_eq!(t1, t0, "a gap between steps");
        match events.peek() {
            Some(e) if e.0 == *t1 => {
                prop_assert!(close(x1, &e.2), "step end {:?} vs x- {:?}", x1, e.2);
                prop_assert!(close(x0, &e.3), "step start {:?} vs x+ {:?}", x0, e.3);
                events.next();
            }
            _ => prop_assert!(close(x1, x0), "at {}: {:?} then {:?}", t1, x1, x0),
        }
    }
    prop_assert!(
        events.next().is_none(),
        "an event between steps is unaccounted"
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn relay_1d_switches_exactly_when_the_closed_form_does(p in relay1()) {
        let exact = p.exact_switchings(SWITCHINGS + 1);
        let t_end = 0.5 * (exact[SWITCHINGS - 1] + exact[SWITCHINGS]);
        let mut rec = Recorder::default();
        let (mut model, mut x, mut on) = (p, [p.x0], true);
        let out = Simulator::new(config())
            .run(&mut model, 0.0, &mut x, &mut on, t_end, &mut rec)
            .map_err(|e| TestCaseError::fail(format!("{e}")))?;
        prop_assert_eq!(out.t, t_end);
        let guard_at = move |kind: &EventKind, xb: &[f64]| match kind {
            EventKind::Guard { guard: 0, .. } => (xb[0] - p.high, p.lambda * (p.target_on - xb[0])),
            _ => (xb[0] - p.low, p.lambda * (p.target_off - xb[0])),
        };
        let reset = move |kind: &EventKind, xb: &[f64], xa: &[f64]| {
            let expected = match kind {
                EventKind::Guard { guard: 0, .. } => xb[0] - p.drop,
                _ => xb[0],
            };
            prop_assert_eq!(xa[0], expected);
            Ok(())
        };
        check_run(&rec, &exact[..SWITCHINGS], 1e-8, &guard_at, &reset)?;
    }

    #[test]
    fn relay_2d_switches_exactly_when_the_matrix_exponential_does(p in relay2()) {
        let exact = p.exact_switchings(SWITCHINGS + 1);
        prop_assume!(exact.is_some(), "a near-tangent or very slow crossing");
        let exact = exact.unwrap();
        let t_end = 0.5 * (exact[SWITCHINGS - 1].0 + exact[SWITCHINGS].0);
        let mut rec = Recorder::default();
        let (mut model, mut x, mut u) = (p, p.x0, 1.0);
        let out = Simulator::new(config())
            .run(&mut model, 0.0, &mut x, &mut u, t_end, &mut rec)
            .map_err(|e| TestCaseError::fail(format!("{e}")))?;
        prop_assert_eq!(out.t, t_end);
        // The states at the switchings match the exact solution too.
        for (e, (_, xe)) in rec.events.iter().zip(&exact) {
            prop_assert!(
                (e.2[0] - xe[0]).abs() <= 1e-7 && (e.2[1] - xe[1]).abs() <= 1e-7,
                "state at {}: {:?} vs {}", e.0, e.2, xe
            );
        }
        let times: Vec<f64> = exact[..SWITCHINGS].iter().map(|s| s.0).collect();
        let guard_at = move |kind: &EventKind, xb: &[f64]| match kind {
            EventKind::Guard { guard: 0, .. } => (xb[0] - p.h, xb[1]),
            _ => (xb[0] + p.h, xb[1]),
        };
        // A mode switch only: the state does not jump.
        let reset = |_: &EventKind, xb: &[f64], xa: &[f64]| {
            prop_assert_eq!(xb, xa);
            Ok(())
        };
        check_run(&rec, &times, 1e-7, &guard_at, &reset)?;
    }
}
