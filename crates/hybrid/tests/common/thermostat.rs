//! The thermostat's limit cycle over the examples' span, by either engine, beside its closed
//! form: the set-up the known-answer tests of both engines and the exact engine's phase-lag
//! test share.

use oosim_hybrid::known::{EventLog, Thermostat};
use oosim_hybrid::{EndReason, EventKind, Outcome, Simulator, SolverConfig};

use super::Engine;

/// The start: `x(0) = 0.75`, between the thresholds, heating.
pub const X0: f64 = 0.75;

/// Turn-offs in the span, and as many turn-ons.
pub const PERIODS: usize = 1000;

/// The default thermostat (`b = 2, L = 0.5, H = 1`) run from [`X0`], heating, to half an
/// off-time before its 1001st turn-off: [`PERIODS`] turn-offs and as many turn-ons.
#[derive(Debug)]
pub struct ThermostatRun {
    /// The model.
    pub th: Thermostat,
    /// The end of the span (s).
    pub t_end: f64,
    /// What the run returned.
    pub out: Outcome,
    /// Every switching, with the state on both sides.
    pub log: EventLog,
    /// Turn-off times, in order (s).
    pub offs: Vec<f64>,
    /// Turn-on times, in order (s).
    pub ons: Vec<f64>,
}

impl ThermostatRun {
    /// Runs the span with `engine` and `cfg`; panics unless the run reaches `t_end` with
    /// [`PERIODS`] turn-offs and as many turn-ons.
    pub fn new(engine: Engine, cfg: SolverConfig) -> Self {
        let mut th = Thermostat::default();
        let (mut x, mut on) = ([X0], true);
        let t_end = th.first_off(X0) + PERIODS as f64 * th.period() - 0.5 * th.off_time();
        let mut log = EventLog::default();
        let out = engine
            .run(
                &mut Simulator::new(cfg),
                &mut th,
                &mut x,
                &mut on,
                t_end,
                &mut log,
            )
            .unwrap();
        assert_eq!(out.reason, EndReason::ReachedEnd);
        assert_eq!(out.t, t_end);
        let (offs, ons) = (log.times_of("heater_off"), log.times_of("heater_on"));
        assert_eq!((offs.len(), ons.len()), (PERIODS, PERIODS));
        Self {
            th,
            t_end,
            out,
            log,
            offs,
            ons,
        }
    }

    /// The closed form of the `k`-th turn-off and turn-on (from 0; s):
    /// `t_off = ln((b - x0)/(b - H)) + k P` and `t_on = t_off + ln(H/L)`, with `P` the period.
    pub fn closed_form(&self, k: usize) -> (f64, f64) {
        let off = self.th.first_off(X0) + k as f64 * self.th.period();
        (off, off + self.th.off_time())
    }

    /// Every switching as `(t, x just before, x just after, threshold, rate)`: the threshold
    /// `x` should sit on there (`H` at a turn-off, `L` at a turn-on) and `|x'|` on it (per
    /// second), which turns a time error into a distance from the threshold.
    pub fn on_thresholds(&self) -> impl Iterator<Item = (f64, &[f64], &[f64], f64, f64)> + '_ {
        let th = self.th;
        self.log
            .events
            .iter()
            .zip(&self.log.states)
            .map(move |((t, kind), (xb, xa))| {
                let (level, rate) = match kind {
                    EventKind::Guard {
                        name: "heater_off", ..
                    } => (th.high, th.b - th.high),
                    _ => (th.low, th.low),
                };
                (*t, xb.as_slice(), xa.as_slice(), level, rate)
            })
    }
}
