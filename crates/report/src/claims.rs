//! The paper's claims, checked against the numbers of the runs.
//!
//! Each claim is one line: the numbers measured, their ratio where one applies, the rule that
//! turns the ratio into a verdict, and the verdict. No verdict is given without its numbers; a
//! claim whose runs are missing is "not run".

use std::collections::HashMap;

use crate::format::{num, ratio};
use crate::limit_cycle::{analyze, hold_start, LimitCycleConfig};
use crate::paper::jobs::{self, FIG05, FIG07, FIG09, FIG11AC, FIG11BD};
use crate::rounding::{body_error_is_zero, body_error_why};
use crate::runs::Run;
use crate::series::cumulative;

/// The outcome of a check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The numbers support the claim.
    Holds,
    /// They support part of it, or a weaker form.
    Partly,
    /// They contradict it.
    DoesNotHold,
    /// The runs it needs are missing.
    NotRun,
}

impl Verdict {
    /// As printed.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Partly => "partly",
            Verdict::DoesNotHold => "does not hold",
            Verdict::NotRun => "not run",
        }
    }
}

/// One checked claim.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    /// The claim in the paper's words (short).
    pub claim: String,
    /// The runs compared.
    pub runs: String,
    /// What was measured, with units.
    pub measured: String,
    /// The ratio the verdict rests on, if one.
    pub ratio: Option<f64>,
    /// How the ratio (or numbers) becomes the verdict.
    pub rule: String,
    /// The verdict.
    pub verdict: Verdict,
}

/// Runs by label.
pub struct RunSet<'a> {
    map: HashMap<&'a str, &'a Run>,
}

impl<'a> RunSet<'a> {
    /// Indexes `runs` by label.
    pub fn new(runs: &'a [Run]) -> Self {
        Self {
            map: runs.iter().map(|r| (r.label.as_str(), r)).collect(),
        }
    }

    /// The run labelled `label`.
    pub fn get(&self, label: &str) -> Option<&'a Run> {
        self.map.get(label).copied()
    }
}

/// Orders of magnitude of the error ratio that count as "about two".
pub const ERROR_HOLDS_ORDERS: f64 = 1.5;
/// Below this many orders the error claim does not hold.
pub const ERROR_PARTLY_ORDERS: f64 = 0.5;
/// "Far less" propellant or energy: at most half.
pub const FAR_LESS: f64 = 2.0;

/// RMS of `e0`: the summary's quadrature, or, where it is below the quadrature's resolution
/// (it prints 0), the trapezoidal rule on the rows.
pub fn rms_body_error(run: &Run) -> (f64, bool) {
    let s = run.summary();
    if s.rms_body_error > 0.0 || s.t_end <= 0.0 {
        return (s.rms_body_error, false);
    }
    let sq = cumulative(&run.rows.trajectory, |r| r.signals.e0 * r.signals.e0);
    let v = sq.last().map_or(0.0, |p| p.1);
    ((v / s.t_end).max(0.0).sqrt(), true)
}

fn error_verdict(r: f64) -> Verdict {
    let orders = r.log10();
    if orders >= ERROR_HOLDS_ORDERS {
        Verdict::Holds
    } else if orders >= ERROR_PARTLY_ORDERS {
        Verdict::Partly
    } else {
        Verdict::DoesNotHold
    }
}

fn less_verdict(r: f64) -> Verdict {
    if r >= FAR_LESS {
        Verdict::Holds
    } else if r > 1.0 {
        Verdict::Partly
    } else {
        Verdict::DoesNotHold
    }
}

fn not_run(claim: &str, runs: &str) -> Claim {
    Claim {
        claim: claim.into(),
        runs: runs.into(),
        measured: "the runs are missing".into(),
        ratio: None,
        rule: String::new(),
        verdict: Verdict::NotRun,
    }
}

/// Total energy: thruster work plus manipulator energy (J).
pub fn total_energy(run: &Run, recuperate: bool) -> f64 {
    let s = run.summary();
    s.thruster_work
        + if recuperate {
            s.manipulator_energy_recuperated
        } else {
            s.manipulator_energy
        }
}

fn error_claim(claim: &str, pd: &Run, m: &Run) -> Claim {
    let (a, b) = (
        pd.summary().max_abs_body_error,
        m.summary().max_abs_body_error,
    );
    if body_error_is_zero(m) && !body_error_is_zero(pd) {
        // A ratio to rounding noise is no measurement: the error is zero, the ratio unbounded.
        return Claim {
            claim: claim.into(),
            runs: format!("{} vs {}", pd.label, m.label),
            measured: format!(
                "max |e0| {} m vs zero to rounding ({}); RMS {} m vs zero to rounding: the ratio is unbounded",
                num(a),
                body_error_why(m),
                num(rms_body_error(pd).0)
            ),
            ratio: Some(f64::INFINITY),
            rule: format!(
                "max-error ratio: holds at >= 10^{ERROR_HOLDS_ORDERS} (about two orders or more), partly at >= 10^{ERROR_PARTLY_ORDERS}; an error that is zero to rounding makes it unbounded"
            ),
            verdict: Verdict::Holds,
        };
    }
    let r = ratio(a, b);
    let (ra, _) = rms_body_error(pd);
    let (rb, from_rows) = rms_body_error(m);
    Claim {
        claim: claim.into(),
        runs: format!("{} vs {}", pd.label, m.label),
        measured: format!(
            "max |e0| {} m vs {} m, ratio {} ({} orders); RMS {} m vs {} m{}, ratio {}",
            num(a),
            num(b),
            num(r),
            num(r.log10()),
            num(ra),
            num(rb),
            if from_rows { " (from the 0.1 s rows: the quadrature is below its resolution)" } else { "" },
            num(ratio(ra, rb))
        ),
        ratio: Some(r),
        rule: format!(
            "max-error ratio: holds at >= 10^{ERROR_HOLDS_ORDERS} (about two orders or more), partly at >= 10^{ERROR_PARTLY_ORDERS}"
        ),
        verdict: error_verdict(r),
    }
}

fn reach_claim(run: &Run) -> Claim {
    let s = run.summary();
    let (lo, hi, reach) = (
        s.distance_min.unwrap_or([f64::NAN; 2]),
        s.distance_max.unwrap_or([f64::NAN; 2]),
        s.reach.unwrap_or(f64::NAN),
    );
    let margin = lo[0].min(lo[1]).min(reach - hi[0]).min(reach - hi[1]);
    Claim {
        claim: "robot-body distances stay within reach".into(),
        runs: run.label.clone(),
        measured: format!(
            "d1 in [{}, {}] m, d2 in [{}, {}] m, reach {} m: margin {} m, {} violation(s)",
            num(lo[0]),
            num(hi[0]),
            num(lo[1]),
            num(hi[1]),
            num(reach),
            num(margin),
            s.reach_violations
        ),
        ratio: None,
        rule: "holds if both distances stay in (0, xm) throughout".into(),
        verdict: if s.within_reach {
            Verdict::Holds
        } else {
            Verdict::DoesNotHold
        },
    }
}

fn robust_claim(run: &Run, pd: Option<&Run>) -> Claim {
    let s = run.summary();
    let pd_err = pd.map_or(f64::NAN, |p| p.summary().max_abs_body_error);
    let better = s.max_abs_body_error < pd_err;
    let lo = s.distance_min.unwrap_or([f64::NAN; 2]);
    let hi = s.distance_max.unwrap_or([f64::NAN; 2]);
    let var = run.scenario.sensor.velocity_noise_variance;
    Claim {
        claim: format!("robust under the four inaccuracies (noise variance {var} m^2/s^2)"),
        runs: format!("{} vs {FIG11AC}", run.label),
        measured: format!(
            "max |e0| {} m (on-off PD: {} m, ratio PD/robust {}); d in [{}, {}] m, reach {} m; {} firings, impulse {} N s",
            num(s.max_abs_body_error),
            num(pd_err),
            num(ratio(pd_err, s.max_abs_body_error)),
            num(lo[0].min(lo[1])),
            num(hi[0].max(hi[1])),
            num(s.reach.unwrap_or(f64::NAN)),
            s.firings,
            num(s.thruster_impulse)
        ),
        ratio: Some(ratio(pd_err, s.max_abs_body_error)),
        rule: "holds if within reach and the error stays below on-off PD's; partly if one of the two".into(),
        verdict: match (s.within_reach, better) {
            (true, true) => Verdict::Holds,
            (false, false) => Verdict::DoesNotHold,
            _ => Verdict::Partly,
        },
    }
}

/// Every claim, in the report's order.
pub fn check(runs: &RunSet<'_>) -> Vec<Claim> {
    let mut out = Vec::new();
    let (pd, m) = (runs.get(FIG11AC), runs.get(FIG11BD));
    const ERR: &str = "body error about two orders of magnitude smaller with manipulators";
    match (pd, m) {
        (Some(pd), Some(m)) => {
            out.push(error_claim(ERR, pd, m));
            let (a, b) = (pd.summary().thruster_impulse, m.summary().thruster_impulse);
            let r = ratio(a, b);
            let ideal = 2.0 * m.scenario.plant.total_mass() * m.scenario.reference.peak_speed();
            out.push(Claim {
                claim: "far less propellant with manipulators".into(),
                runs: format!("{FIG11AC} vs {FIG11BD}"),
                measured: format!(
                    "thruster impulse {} N s vs {} N s, ratio {}; the move alone needs 2 m v = {} N s",
                    num(a),
                    num(b),
                    num(r),
                    num(ideal)
                ),
                ratio: Some(r),
                rule: format!("impulse ratio PD/manipulators: holds at >= {FAR_LESS} (far less), partly above 1"),
                verdict: less_verdict(r),
            });
            for rec in [false, true] {
                let (a, b) = (total_energy(pd, rec), total_energy(m, rec));
                let r = ratio(a, b);
                out.push(Claim {
                    claim: format!(
                        "less energy with manipulators ({} recuperation)",
                        if rec { "with" } else { "without" }
                    ),
                    runs: format!("{FIG11AC} vs {FIG11BD}"),
                    measured: format!(
                        "thruster work + manipulator energy {} J vs {} J (thrusters {} J, manipulators {} J), ratio {}",
                        num(a),
                        num(b),
                        num(m.summary().thruster_work),
                        num(total_energy(m, rec) - m.summary().thruster_work),
                        num(r)
                    ),
                    ratio: Some(r),
                    rule: format!("energy ratio PD/manipulators: holds at >= {FAR_LESS}, partly above 1"),
                    verdict: less_verdict(r),
                });
            }
        }
        _ => out.push(not_run(ERR, &format!("{FIG11AC} vs {FIG11BD}"))),
    }
    if let (Some(pd), Some(r)) = (pd, runs.get(FIG09)) {
        out.push(error_claim(
            "body error smaller with manipulators, under the four inaccuracies",
            pd,
            r,
        ));
    }
    for name in [FIG05, FIG07, FIG09, FIG11BD] {
        match runs.get(name) {
            Some(r) => out.push(reach_claim(r)),
            None => out.push(not_run("robot-body distances stay within reach", name)),
        }
    }
    match runs.get(FIG09) {
        Some(r) => out.push(robust_claim(r, pd)),
        None => out.push(not_run("robust under the four inaccuracies", FIG09)),
    }
    for var in jobs::NOISE_VARIANCES {
        if let Some(r) = runs.get(&jobs::noise_label(var)) {
            let mut c = robust_claim(r, pd);
            c.claim = format!("sensitivity: {}", c.claim);
            out.push(c);
        }
    }
    if let Some(m) = runs.get(&jobs::hold_label(FIG11BD)).or(m) {
        let ev = &m.rows.events;
        let start = hold_start(ev);
        let n = ev
            .iter()
            .filter(|e| e.t >= start && e.kind == oosim_scenario::run::EventRowKind::ThrusterOn)
            .count();
        let lc = analyze(
            ev,
            &m.rows.trajectory,
            m.summary().t_end,
            &LimitCycleConfig::default(),
        );
        out.push(Claim {
            claim: "a very small limit cycle remains in the hold with manipulators".into(),
            runs: m.label.clone(),
            measured: format!(
                "{n} firing(s) in the hold from {} s to {} s; {}",
                num(start),
                num(m.summary().t_end),
                match &lc {
                    Ok(c) => format!("cycle of period {} s, impulse {} N s per cycle", num(c.period), num(c.impulse_per_cycle)),
                    Err(e) => format!("no cycle: {e}"),
                }
            ),
            ratio: None,
            rule: "holds if a cycle converges in the hold, partly if the thrusters still fire there, does not hold if they never do".into(),
            verdict: match (&lc, n) {
                (Ok(_), _) => Verdict::Holds,
                (Err(_), 0) => Verdict::DoesNotHold,
                _ => Verdict::Partly,
            },
        });
    }
    if let (Some(t), Some(s)) = (runs.get(FIG05), runs.get(FIG07)) {
        let rate = |r: &Run| r.summary().thruster_impulse / r.summary().t_end;
        let r = ratio(rate(s), rate(t));
        out.push(Claim {
            claim: "the sine needs more fuel than the trapezoid".into(),
            runs: format!("{FIG07} vs {FIG05}"),
            measured: format!(
                "impulse {} N s over {} s vs {} N s over {} s: per second, ratio {}",
                num(s.summary().thruster_impulse),
                num(s.summary().t_end),
                num(t.summary().thruster_impulse),
                num(t.summary().t_end),
                num(r)
            ),
            ratio: Some(r),
            rule: "impulse-per-second ratio sine/trapezoid: holds above 1".into(),
            verdict: if r > 1.0 {
                Verdict::Holds
            } else {
                Verdict::DoesNotHold
            },
        });
    }
    out
}
