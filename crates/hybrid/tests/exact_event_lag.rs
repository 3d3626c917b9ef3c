//! The exact engine applies each jump at its guard's root, not at the float reported for it
//! (`exact/lag.rs`): an event reported up to an ulp of `t` late no longer delays the
//! trajectory after it, so the phase of a limit cycle does not drift by the sum of those
//! ulps. The thermostat (`known::Thermostat`, mode-only resets) over 1000 periods, 2000
//! switchings, against its closed form.

use oosim_hybrid::known::{EventLog, Thermostat};
use oosim_hybrid::{Simulator, SolverConfig};

/// `k` ulps of `max(|t|, 1)` (s).
fn ulps(t: f64, k: f64) -> f64 {
    k * f64::EPSILON * t.abs().max(1.0)
}

#[test]
fn the_thermostat_s_phase_does_not_lag_by_the_sum_of_its_events_ulps() {
    let mut th = Thermostat::default();
    let (mut x, mut on) = ([0.75], true);
    let t_end = th.first_off(0.75) + 1000.0 * th.period() - 0.5 * th.off_time();
    let mut log = EventLog::default();
    let cfg = SolverConfig {
        event_rtol: 1e-17,
        ..SolverConfig::default()
    };
    Simulator::new(cfg)
        .run_affine(&mut th, 0.0, &mut x, &mut on, t_end, &mut log)
        .unwrap();
    let (offs, ons) = (log.times_of("heater_off"), log.times_of("heater_on"));
    assert_eq!((offs.len(), ons.len()), (1000, 1000));
    let p = th.period();
    let mut worst_ulps = 0.0f64;
    for k in 0..1000 {
        let off = th.first_off(0.75) + k as f64 * p;
        let on_t = off + th.off_time();
        worst_ulps = worst_ulps
            .max((offs[k] - off).abs() / ulps(off, 1.0))
            .max((ons[k] - on_t).abs() / ulps(on_t, 1.0));
    }
    eprintln!("worst switching error: {worst_ulps:.1} ulps of t");
    // Applied at the reported floats, the phase lagged by about half an ulp per switching
    // (measured: 757 ulps of t by the end; 7.2 ulps with the jumps at their roots).
    assert!(worst_ulps <= 16.0, "{worst_ulps} ulps");
}
