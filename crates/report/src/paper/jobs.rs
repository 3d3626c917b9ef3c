//! The runs behind the paper report: every paper scenario as written, plus variants built in
//! code (thrust law switched, noise variance lowered, the valve study, longer holds).

use oosim_scenario::config::{ControllerConfig, ThrustLaw};
use oosim_scenario::Scenario;

/// Scenario names the report knows (the files of `scenarios/paper/`).
pub const FIG03: &str = "fig03_pd_limit_cycle";
/// Figs. 5-6.
pub const FIG05: &str = "fig05_06_trapezoid";
/// Figs. 7-8.
pub const FIG07: &str = "fig07_08_sine";
/// Figs. 9-10.
pub const FIG09: &str = "fig09_10_robust";
/// Fig. 11 (a, c).
pub const FIG11AC: &str = "fig11ac_pd_trapezoid";
/// Fig. 11 (b, d).
pub const FIG11BD: &str = "fig11bd_manipulators_trapezoid";

/// Velocity-noise variances of the robustness sensitivity (m^2/s^2); the paper's 0.04 is the
/// scenario itself.
pub const NOISE_VARIANCES: [f64; 3] = [0.01, 0.0016, 0.0];
/// Schmitt half-widths of the valve study (N).
pub const HYSTERESIS: [f64; 3] = [5.0, 10.0, 20.0];
/// Minimum on-times of the valve study (s).
pub const MIN_ON_TIMES: [f64; 3] = [0.05, 0.1, 0.2];
/// Controller sample periods of the valve study (s).
pub const SAMPLE_PERIODS: [f64; 3] = [0.01, 0.05, 0.1];
/// Valve lags of the valve study, on both thrusters (s).
pub const LAGS: [f64; 3] = [0.05, 0.1, 0.3];
/// Length of the valve-study runs (s): long enough for the slowest cycle to repeat.
pub const VALVE_DURATION: f64 = 1200.0;
/// Length of the extended holds of Fig. 11's pair (s).
pub const LONG_HOLD: f64 = 600.0;

/// Label of a thrust-law variant.
pub fn consistent_label(name: &str) -> String {
    format!("{name}/consistent")
}

/// Label of a noise variant of Figs. 9-10.
pub fn noise_label(variance: f64) -> String {
    format!("{FIG09}/variance={variance}")
}

/// Label of an extended hold.
pub fn hold_label(name: &str) -> String {
    format!("{name}/hold{LONG_HOLD}")
}

/// One row of the valve study: its label, what it models, and the scenario.
#[derive(Debug, Clone)]
pub struct ValveCase {
    /// Run label.
    pub label: String,
    /// Valve model in words.
    pub valve: String,
    /// Kind: `ideal`, `hysteresis`, `min_on_time`, `sampled`, `lag`.
    pub kind: &'static str,
}

/// The valve study: Fig. 3's hold with one valve effect at a time on an ideal relay.
pub fn valve_cases(fig03: &Scenario) -> Vec<(ValveCase, Scenario)> {
    let mut ideal = fig03.clone();
    ideal.thrusters.min_on_time = 0.0;
    ideal.thrusters.hysteresis = 0.0;
    ideal.thrusters.lag = [0.0, 0.0];
    ideal.duration = VALVE_DURATION;
    let case = |label: String, valve: String, kind| ValveCase { label, valve, kind };
    let mut out = vec![(
        case("valve/ideal".into(), "ideal relay".into(), "ideal"),
        ideal.clone(),
    )];
    for h in HYSTERESIS {
        let mut s = ideal.clone();
        s.thrusters.hysteresis = h;
        out.push((
            case(
                format!("valve/hysteresis={h}"),
                format!("hysteresis h = {h} N"),
                "hysteresis",
            ),
            s,
        ));
    }
    for tau in MIN_ON_TIMES {
        let mut s = ideal.clone();
        s.thrusters.min_on_time = tau;
        out.push((
            case(
                format!("valve/min_on_time={tau}"),
                format!("minimum on-time {tau} s"),
                "min_on_time",
            ),
            s,
        ));
    }
    for ts in SAMPLE_PERIODS {
        let mut s = ideal.clone();
        if let ControllerConfig::PdOnOff(c) = &mut s.controller {
            c.sample_period = ts;
        }
        out.push((
            case(
                format!("valve/sample_period={ts}"),
                format!("sampled at {ts} s"),
                "sampled",
            ),
            s,
        ));
    }
    for lag in LAGS {
        let mut s = ideal.clone();
        s.thrusters.lag = [lag, lag];
        out.push((
            case(
                format!("valve/lag={lag}"),
                format!("lag {lag} s (both)"),
                "lag",
            ),
            s,
        ));
    }
    out
}

/// Every run of the paper report, labelled. Scenarios the report does not know are run as
/// they are (they appear in the "other scenarios" table).
pub fn jobs(scenarios: &[Scenario]) -> Vec<(String, Scenario)> {
    let mut out: Vec<(String, Scenario)> = scenarios
        .iter()
        .map(|s| (s.name.clone(), s.clone()))
        .collect();
    let find = |name: &str| scenarios.iter().find(|s| s.name == name);
    for name in [FIG05, FIG07] {
        if let Some(s) = find(name) {
            let mut v = s.clone();
            if let ControllerConfig::Backstepping(c) = &mut v.controller {
                c.thrust_law = ThrustLaw::Consistent;
            }
            out.push((consistent_label(name), v));
        }
    }
    if let Some(s) = find(FIG09) {
        for var in NOISE_VARIANCES {
            let mut v = s.clone();
            v.sensor.velocity_noise_variance = var;
            out.push((noise_label(var), v));
        }
    }
    if let Some(s) = find(FIG03) {
        out.extend(valve_cases(s).into_iter().map(|(c, s)| (c.label, s)));
    }
    for name in [FIG11AC, FIG11BD] {
        if let Some(s) = find(name) {
            let mut v = s.clone();
            v.duration = LONG_HOLD;
            out.push((hold_label(name), v));
        }
    }
    out.extend(super::contacts::jobs(scenarios));
    out
}
