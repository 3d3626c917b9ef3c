//! Limit-cycle analysis of any run, from its firing events.
//!
//! The return map is taken on the thruster turn-ons of a hold phase (after the reference's last
//! corner, or a given start time): firing `k` and firing `k + p` must be by the same thruster,
//! with the same state at turn-on, and the intervals `t[k + p] - t[k]` must agree, over at
//! least [`LimitCycleConfig::min_periods`] consecutive periods at the end of the run. The
//! smallest such `p` (firings per cycle) wins. Otherwise the analysis says why none converged
//! ([`NoCycleReason`]).

use oosim_scenario::run::{EventRow, EventRowKind, TrajectoryRow};

/// How to look for a limit cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitCycleConfig {
    /// Start of the hold phase, in s (default: none: the last `reference_breakpoint` event,
    /// or 0 if the reference has none).
    pub start: Option<f64>,
    /// Relative tolerance on the period and on the state at turn-on, the state scaled by its
    /// spread over the analysed firings (default: `1e-3`).
    pub rel_tol: f64,
    /// Most firings per cycle tried (default: `8`).
    pub max_firings_per_cycle: usize,
    /// Periods that must repeat at the end of the run (default: `2`).
    pub min_periods: usize,
}

impl Default for LimitCycleConfig {
    fn default() -> Self {
        Self {
            start: None,
            rel_tol: 1e-3,
            max_firings_per_cycle: 8,
            min_periods: 2,
        }
    }
}

/// A converged limit cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitCycle {
    /// Start of the analysed phase (s).
    pub start: f64,
    /// Period (s): the mean of the converged `t[k + p] - t[k]`.
    pub period: f64,
    /// Largest relative deviation of one converged interval from the period.
    pub period_spread: f64,
    /// Turn-ons per cycle, in order: thruster index 0 or 1.
    pub pattern: Vec<usize>,
    /// Turn-ons per second, `pattern.len() / period` (1/s).
    pub firing_frequency: f64,
    /// Thruster impulse of the last full cycle (N s).
    pub impulse_per_cycle: f64,
    /// Thruster on-time of the last full cycle (s).
    pub on_time_per_cycle: f64,
    /// Half the peak-to-peak body error `e0` over the last full cycle (m).
    pub amplitude: f64,
    /// `[min, max]` of `e0` over the last full cycle (m).
    pub e0_range: [f64; 2],
    /// Full periods that repeat within tolerance at the end of the run.
    pub periods_observed: usize,
    /// Time of the first turn-on of the converged tail (s).
    pub converged_since: f64,
    /// Plant state at the first turn-on of the last full cycle (m, m/s).
    pub state_at_on: Vec<f64>,
    /// Time of that turn-on (s).
    pub last_cycle_start: f64,
}

/// Why no limit cycle was found.
#[derive(Debug, Clone, PartialEq)]
pub enum NoCycleReason {
    /// Fewer turn-ons in the phase than two periods of a one-firing cycle need.
    TooFewFirings {
        /// Turn-ons after the start.
        firings: usize,
        /// The fewest that could show a cycle.
        needed: usize,
    },
    /// The valve slid on its switching surface (an ideal relay): no discrete cycle.
    Sliding {
        /// Sliding phases in the analysed span.
        phases: usize,
        /// Time spent sliding there (s).
        time: f64,
    },
    /// Firings stopped: the last came long before the end (the body came to rest inside the
    /// deadband, or its cycle is longer than what is left of the run).
    Ceased {
        /// Time of the last turn-on (s).
        last_firing: f64,
        /// End of the run (s).
        t_end: f64,
    },
    /// The firing pattern repeats but the intervals or states still change (slow
    /// convergence, or a run too short to see it).
    Drifting {
        /// Firings per cycle of the repeating pattern.
        firings_per_cycle: usize,
        /// Relative change between the last two intervals.
        period_change: f64,
    },
    /// No pattern of up to `max_firings_per_cycle` turn-ons repeats (noise, chaos).
    Aperiodic {
        /// Turn-ons after the start.
        firings: usize,
    },
}

impl std::fmt::Display for NoCycleReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NoCycleReason::TooFewFirings { firings, needed } => write!(
                f,
                "too few firings ({firings} in the hold phase, at least {needed} needed)"
            ),
            NoCycleReason::Sliding { phases, time } => write!(
                f,
                "sliding: {phases} Filippov phase(s), {time:.3} s (an ideal relay has no discrete cycle)"
            ),
            NoCycleReason::Ceased { last_firing, t_end } => write!(
                f,
                "firings ceased (last at {last_firing:.2} s, run ends at {t_end:.2} s)"
            ),
            NoCycleReason::Drifting {
                firings_per_cycle,
                period_change,
            } => write!(
                f,
                "drifting: a {firings_per_cycle}-firing pattern repeats, but its period or its state at turn-on has not settled within tolerance (last period change {})",
                crate::format::num(*period_change)
            ),
            NoCycleReason::Aperiodic { firings } => {
                write!(f, "aperiodic: no repeating firing pattern in {firings} firings")
            }
        }
    }
}

/// One turn-on and its pulse.
#[derive(Debug, Clone)]
struct Firing {
    t: f64,
    thruster: usize,
    state: Vec<f64>,
    impulse: f64,
    on_time: f64,
}

/// The hold phase's start: the last reference corner, or 0.
pub fn hold_start(events: &[EventRow]) -> f64 {
    events
        .iter()
        .rev()
        .find(|e| e.kind == EventRowKind::ReferenceBreakpoint)
        .map_or(0.0, |e| e.t)
}

/// Looks for a limit cycle in the events after the hold start; `trajectory` gives the
/// amplitude (body error `e0`), `t_end` the end of the run.
pub fn analyze(
    events: &[EventRow],
    trajectory: &[TrajectoryRow],
    t_end: f64,
    config: &LimitCycleConfig,
) -> Result<LimitCycle, NoCycleReason> {
    let start = config.start.unwrap_or_else(|| hold_start(events));
    let sliding: Vec<&EventRow> = events
        .iter()
        .filter(|e| e.t >= start && e.kind == EventRowKind::SlidingStart)
        .collect();
    if !sliding.is_empty() {
        return Err(NoCycleReason::Sliding {
            phases: sliding.len(),
            time: sliding_time(events, start, t_end),
        });
    }
    let firings = firings(events, start, t_end);
    let n = firings.len();
    let needed = 1 + config.min_periods;
    if n < needed {
        return Err(NoCycleReason::TooFewFirings { firings: n, needed });
    }
    let scale = state_scale(&firings);
    let mut drifting: Option<NoCycleReason> = None;
    for p in 1..=config.max_firings_per_cycle.min(n / 2) {
        match tail(&firings, p, &scale, config) {
            Tail::Converged(s) if n - s > config.min_periods * p => {
                let cycle = build(&firings, p, s, start, trajectory);
                if t_end - firings[n - 1].t > 1.5 * cycle.period {
                    return Err(NoCycleReason::Ceased {
                        last_firing: firings[n - 1].t,
                        t_end,
                    });
                }
                return Ok(cycle);
            }
            Tail::Converged(_) | Tail::PatternOnly => {
                if drifting.is_none() && n > 2 * p {
                    let t = |k: usize| firings[k].t;
                    let last = t(n - 1) - t(n - 1 - p);
                    let before = t(n - 1 - p) - t(n - 1 - 2 * p);
                    let period_change = ((last - before) / last).abs();
                    // Beyond 10 % the "pattern" is noise, not a cycle settling.
                    if period_change < 0.1 {
                        drifting = Some(NoCycleReason::Drifting {
                            firings_per_cycle: p,
                            period_change,
                        });
                    }
                }
            }
            Tail::None => {}
        }
    }
    let last = firings[n - 1].t;
    if t_end - last > 0.5 * (t_end - start) {
        return Err(NoCycleReason::Ceased {
            last_firing: last,
            t_end,
        });
    }
    Err(drifting.unwrap_or(NoCycleReason::Aperiodic { firings: n }))
}

/// The turn-ons after `start` with their pulses.
fn firings(events: &[EventRow], start: f64, t_end: f64) -> Vec<Firing> {
    let mut out: Vec<Firing> = Vec::new();
    let mut open: [Option<(usize, f64, f64)>; 2] = [None, None];
    for e in events {
        let k = usize::from(e.actuator == "thruster2");
        match e.kind {
            EventRowKind::ThrusterOn if e.t >= start => {
                out.push(Firing {
                    t: e.t,
                    thruster: k,
                    state: e.state.clone(),
                    impulse: 0.0,
                    on_time: 0.0,
                });
                open[k] = Some((out.len() - 1, e.t, e.value.abs()));
            }
            EventRowKind::ThrusterOff => {
                if let Some((i, t0, force)) = open[k].take() {
                    out[i].on_time = e.t - t0;
                    out[i].impulse = force * (e.t - t0);
                }
            }
            _ => {}
        }
    }
    for (i, t0, force) in open.into_iter().flatten() {
        out[i].on_time = t_end - t0;
        out[i].impulse = force * (t_end - t0);
    }
    out
}

fn sliding_time(events: &[EventRow], start: f64, t_end: f64) -> f64 {
    let mut total = 0.0;
    let mut since = None;
    for e in events.iter().filter(|e| e.t >= start) {
        match e.kind {
            EventRowKind::SlidingStart => since = Some(e.t),
            EventRowKind::SlidingEnd => {
                if let Some(t0) = since.take() {
                    total += e.t - t0;
                }
            }
            _ => {}
        }
    }
    total + since.map_or(0.0, |t0| t_end - t0)
}

/// Spread of each state component over the firings (for the state tolerance).
fn state_scale(firings: &[Firing]) -> Vec<f64> {
    let dim = firings.iter().map(|f| f.state.len()).min().unwrap_or(0);
    (0..dim)
        .map(|j| {
            let (lo, hi) = firings
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |a, f| {
                    (a.0.min(f.state[j]), a.1.max(f.state[j]))
                });
            (hi - lo).max(1e-300)
        })
        .collect()
}

enum Tail {
    /// The converged tail starts at this firing index.
    Converged(usize),
    /// The thruster pattern repeats over the last two periods but the return map has not
    /// converged.
    PatternOnly,
    None,
}

/// The longest tail over which the return map with `p` firings per cycle is the identity.
fn tail(firings: &[Firing], p: usize, scale: &[f64], config: &LimitCycleConfig) -> Tail {
    let n = firings.len();
    let same = |a: &Firing, b: &Firing| {
        a.thruster == b.thruster
            && a.state
                .iter()
                .zip(&b.state)
                .zip(scale)
                .all(|((x, y), s)| (x - y).abs() <= config.rel_tol * s)
    };
    let interval = |k: usize| firings[k + p].t - firings[k].t;
    let reference = interval(n - 1 - p);
    let mut s = n - 1 - p;
    // Walk back while firing k matches firing k + p and its interval matches the last one.
    while s > 0 {
        let k = s - 1;
        if !same(&firings[k], &firings[k + p])
            || (interval(k) - reference).abs() > config.rel_tol * reference
        {
            break;
        }
        s = k;
    }
    if n - s > p && same(&firings[n - 1 - p], &firings[n - 1]) {
        return Tail::Converged(s);
    }
    let pattern_repeats =
        n >= 2 * p && (n - p..n).all(|k| firings[k].thruster == firings[k - p].thruster);
    if pattern_repeats {
        Tail::PatternOnly
    } else {
        Tail::None
    }
}

fn build(
    firings: &[Firing],
    p: usize,
    s: usize,
    start: f64,
    trajectory: &[TrajectoryRow],
) -> LimitCycle {
    let n = firings.len();
    let intervals: Vec<f64> = (s..n - p)
        .map(|k| firings[k + p].t - firings[k].t)
        .collect();
    let period = intervals.iter().sum::<f64>() / intervals.len() as f64;
    let period_spread = intervals
        .iter()
        .map(|t| ((t - period) / period).abs())
        .fold(0.0, f64::max);
    let first = n - 1 - p;
    let cycle = &firings[first..n - 1];
    let (t0, t1) = (firings[first].t, firings[n - 1].t);
    let e0_range = crate::extrema::e0_range(trajectory, t0, t1);
    LimitCycle {
        start,
        period,
        period_spread,
        pattern: cycle.iter().map(|f| f.thruster).collect(),
        firing_frequency: p as f64 / period,
        impulse_per_cycle: cycle.iter().map(|f| f.impulse).sum(),
        on_time_per_cycle: cycle.iter().map(|f| f.on_time).sum(),
        amplitude: 0.5 * (e0_range[1] - e0_range[0]),
        e0_range,
        periods_observed: (n - 1 - s) / p,
        converged_since: firings[s].t,
        state_at_on: firings[first].state.clone(),
        last_cycle_start: t0,
    }
}

#[cfg(test)]
#[path = "limit_cycle_tests.rs"]
mod tests;
