//! The exact engine on the PD minimum-on-time limit cycle (Fig. 3's hold) against its closed
//! form ([`PdValve::min_impulse_cycle_through`]): every period between two turn-ons of the
//! same thruster, once the run is on the cycle, agrees with the closed-form period of the
//! member through the state at the first of them to [`PERIOD_TOL`].

use std::path::Path;

use oosim_report::analytic::PdValve;
use oosim_scenario::config::Method;
use oosim_scenario::run::{simulate, EventRowKind, MemorySink, RunOptions};
use oosim_scenario::Scenario;

/// Bound on |simulated period - closed form| (s). The period is ill-conditioned in the
/// pulse length: a pulse `dt` too long changes the velocity step `dv` by `fm / m dt`, and the
/// drift that follows takes `D / v^2` (about 3500 s per m/s at the drift velocities 1.9e-3
/// and 6.7e-3 m/s) times that longer. A pulse that ended at the float `t_on + tau` after a
/// turn-on applied at the float after its root lasted `tau` only to an ulp of `t` (1.4e-14 s
/// near 100 s): the periods were off by up to 3.7e-11 s. The exact engine now applies each
/// jump at its root and ends a minimum on-time `tau` after it (`exact/lag.rs` in
/// `oosim-hybrid`); measured over 14 periods to 300 s: 5.0e-14 s at worst, which is about
/// an ulp of the event times the period is the difference of. A modelling slip is far
/// outside this (the pulse time `2 tau` alone is 0.5 % of the period).
const PERIOD_TOL: f64 = 1e-12;

fn fig03() -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/paper/fig03_pd_limit_cycle.toml");
    let mut s = Scenario::from_path(&path).expect("loads").scenario;
    // Seven or eight periods of about 37.6 s.
    s.duration = 300.0;
    s.output.step = 0.0;
    s
}

/// Turn-ons `(t, thruster, v)` of a run with `method`.
fn turn_ons(s: &Scenario) -> Vec<(f64, usize, f64)> {
    let mut sink = MemorySink::default();
    simulate(s, RunOptions::default(), &mut sink).expect("runs");
    sink.events
        .iter()
        .filter(|e| e.kind == EventRowKind::ThrusterOn)
        .map(|e| (e.t, usize::from(e.actuator == "thruster2"), e.state[1]))
        .collect()
}

/// Largest |period - closed form| over the cycles after the transient, and how many. The
/// transient (the pulses from rest that outlast the minimum on-time) ends at the first
/// turn-on whose state is on a member of the family; every later one must be too.
fn worst_period_error(s: &Scenario) -> (f64, usize) {
    let valve = PdValve::from_scenario(s).expect("a PD hold with a closed form");
    let ons = turn_ons(s);
    let start = ons
        .iter()
        .position(|&(_, k, v)| valve.min_impulse_cycle_through(k, v).is_ok())
        .expect("the run reaches the cycle");
    assert!(
        ons[start].0 < 100.0,
        "on the cycle only at {} s",
        ons[start].0
    );
    let mut worst = 0.0f64;
    let mut checked = 0;
    for (j, &(t, k, v)) in ons.iter().enumerate().skip(start) {
        let Some(&(t_next, _, _)) = ons[j + 1..].iter().find(|o| o.1 == k) else {
            continue;
        };
        let cycle = valve
            .min_impulse_cycle_through(k, v)
            .unwrap_or_else(|e| panic!("turn-on at {t} s: {e}"));
        worst = worst.max(((t_next - t) - cycle.period).abs());
        checked += 1;
    }
    (worst, checked)
}

#[test]
fn exact_engine_limit_cycle_period_matches_the_closed_form() {
    let mut s = fig03();
    s.solver.method = Method::Exact;
    let (worst, checked) = worst_period_error(&s);
    assert!(checked >= 10, "only {checked} periods");
    assert!(
        worst <= PERIOD_TOL,
        "worst period error {worst:e} s over {checked} periods"
    );
    eprintln!("exact: worst period error {worst:.2e} s over {checked} periods");
}
