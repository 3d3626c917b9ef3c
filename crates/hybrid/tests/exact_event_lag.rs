//! The exact engine applies each jump at its guard's root, not at the float reported for it
//! (`exact/lag.rs`): an event reported up to an ulp of `t` late no longer delays the
//! trajectory after it, so the phase of a limit cycle does not drift by the sum of those
//! ulps. The thermostat (`known::Thermostat`, mode-only resets) over 1000 periods, 2000
//! switchings, against its closed form.

mod common;

use common::thermostat::{ThermostatRun, PERIODS};
use common::{ulps, Engine};
use oosim_hybrid::SolverConfig;

#[test]
fn the_thermostat_s_phase_does_not_lag_by_the_sum_of_its_events_ulps() {
    let cfg = SolverConfig {
        event_rtol: 1e-17,
        ..SolverConfig::default()
    };
    let run = ThermostatRun::new(Engine::Exact, cfg);
    let mut worst_ulps = 0.0f64;
    for k in 0..PERIODS {
        let (off, on_t) = run.closed_form(k);
        worst_ulps = worst_ulps
            .max((run.offs[k] - off).abs() / ulps(off, 1.0))
            .max((run.ons[k] - on_t).abs() / ulps(on_t, 1.0));
    }
    eprintln!("worst switching error: {worst_ulps:.1} ulps of t");
    // Applied at the reported floats, the phase lagged by about half an ulp per switching
    // (measured: 757 ulps of t by the end; 7.2 ulps with the jumps at their roots).
    assert!(worst_ulps <= 16.0, "{worst_ulps} ulps");
}
