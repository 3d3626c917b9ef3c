//! Switching times and impulses of the paper scenarios against a replay of their affine
//! segments in double-double arithmetic (about 32 significant digits, switching times by
//! bisection to 1e-21 s; `support/replay.rs`): DP5 at rtol 1e-10 and the exact engine
//! (`solver.method = "exact"`) must give the same switchings in the same order, DP5 within
//! [`DP5_TOL`] and the exact engine within [`EXACT_TOL`], its impulses and on-times within
//! [`EXACT_INTEGRAL_RTOL`].

mod common;
#[path = "support/dd.rs"]
mod dd;
#[path = "support/replay.rs"]
mod replay;
#[path = "support/switchings.rs"]
mod switchings;

use oosim_scenario::config::Method;
use oosim_scenario::Scenario;

/// DP5 at rtol 1e-10 (s).
const DP5_TOL: f64 = 1e-8;
/// The exact engine (s).
const EXACT_TOL: f64 = 1e-11;
/// The exact engine's impulses and on-times, relative.
const EXACT_INTEGRAL_RTOL: f64 = 1e-12;

/// The paper scenarios whose switchings are located (continuous-time control; the sampled
/// robustness case switches at sample instants).
const PAPER: [&str; 5] = [
    "scenarios/paper/fig03_pd_limit_cycle.toml",
    "scenarios/paper/fig05_06_trapezoid.toml",
    "scenarios/paper/fig07_08_sine.toml",
    "scenarios/paper/fig11ac_pd_trapezoid.toml",
    "scenarios/paper/fig11bd_manipulators_trapezoid.toml",
];

fn load(path: &str, method: Method) -> Scenario {
    let mut s = Scenario::from_path(&common::workspace_root().join(path))
        .unwrap_or_else(|e| panic!("{path}: {e}"))
        .scenario;
    s.solver.rtol = 1e-10;
    s.solver.method = method;
    s.output.step = 0.0;
    s
}

/// The largest switching-time difference (s) and the largest relative impulse or on-time
/// difference; panics unless the sequences agree.
fn compare(path: &str, method: Method) -> (f64, f64) {
    let s = load(path, method);
    let reference = replay::replay(&s);
    let (events, summary) = switchings::thruster_switchings(&s);
    let want: Vec<(usize, bool)> = reference
        .switchings
        .iter()
        .map(|w| (w.thruster, w.on))
        .collect();
    let got: Vec<(usize, bool)> = events.iter().map(|e| (e.1, e.2)).collect();
    assert_eq!(
        got, want,
        "{path} ({method:?}): the switching sequences differ"
    );
    let diffs: Vec<f64> = events
        .iter()
        .zip(&reference.switchings)
        .map(|(e, w)| (dd::Dd::from(e.0) - w.t).to_f64().abs())
        .collect();
    if std::env::var_os("OOSIM_SHOW_SWITCHINGS").is_some() {
        for ((e, w), d) in events.iter().zip(&reference.switchings).zip(&diffs) {
            eprintln!(
                "  {:.17} {} {} {d:.2e} (switching function's rate {:.3e} per s)",
                w.t.hi, e.1, e.2, w.rate
            );
        }
    }
    let dt = diffs.iter().copied().fold(0.0, f64::max);
    let integrals = (0..2)
        .map(|k| {
            switchings::rel(summary.thruster_impulse_each[k], reference.impulse[k]).max(
                switchings::rel(summary.thruster_on_time[k], reference.on_time[k]),
            )
        })
        .fold(0.0, f64::max);
    eprintln!(
        "{path} ({method:?}, engine {}): {} switchings, max |dt| {dt:.2e} s, impulse and on-time within {integrals:.1e}",
        summary.engine,
        want.len()
    );
    (dt, integrals)
}

#[test]
fn dp5_switchings_agree_with_the_double_double_replay() {
    for path in PAPER {
        let (dt, _) = compare(path, Method::Dp5);
        assert!(dt < DP5_TOL, "{path}: {dt:e} s");
    }
}

/// The exact engine on every paper scenario. Measured (2026-12-22): 1.65e-12 s on the sine
/// (1.2e-11 s before the engine applied each jump at its guard's root instead of at the float
/// after it, `exact/lag.rs` in `oosim-hybrid`), 8.23e-12 s on the trapezoid (it moves with
/// rounding in the state path: between 3e-12 s and 2e-11 s for other chunk lengths),
/// 4.18e-12 s on the PD limit cycle (whose switchings are ill-conditioned: in the replay itself
/// a body mass 2 ulps heavier moves them by up to 9e-12 s, at 64 s), 1.74e-13 s on the PD
/// trapezoid.
#[test]
fn exact_engine_switchings_agree_with_the_double_double_replay_to_1e_11_s() {
    for path in PAPER {
        check_exact(path);
    }
}

fn check_exact(path: &str) {
    let (dt, integrals) = compare(path, Method::Exact);
    assert!(dt < EXACT_TOL, "{path}: {dt:e} s");
    assert!(integrals < EXACT_INTEGRAL_RTOL, "{path}: {integrals:e}");
}
