//! The report's numbers on the real paper scenarios: the limit-cycle detector and the closed
//! form against the simulated Fig. 3, the valve study, and the claims.

use std::path::{Path, PathBuf};

use oosim_report::analytic::PdValve;
use oosim_report::claims::{check, RunSet, Verdict};
use oosim_report::limit_cycle::{analyze, LimitCycleConfig, NoCycleReason};
use oosim_report::paper::jobs;
use oosim_report::runs::{run, run_all, Run};
use oosim_scenario::Scenario;

fn paper_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper")
}

fn load(name: &str) -> Scenario {
    Scenario::from_path(&paper_dir().join(format!("{name}.toml")))
        .unwrap()
        .scenario
}

fn cycle(r: &Run) -> Result<oosim_report::limit_cycle::LimitCycle, NoCycleReason> {
    analyze(
        &r.rows.events,
        &r.rows.trajectory,
        r.summary().t_end,
        &LimitCycleConfig::default(),
    )
}

/// Event times are located to about 1e-12 relative and the integrator runs at rtol 1e-9, so
/// the simulated period matches the closed form to about 1e-9; 1e-6 leaves room for solver
/// settings while any modelling slip (the pulse time 2 tau alone is 0.5 % of the period, the
/// symmetric member is 31 % off) fails.
const PERIOD_TOL: f64 = 1e-6;

#[test]
fn fig03_cycle_matches_the_closed_form() {
    let s = load(jobs::FIG03);
    let r = run("fig03", &s).unwrap();
    let c = cycle(&r).unwrap();
    assert_eq!(c.pattern.len(), 2);
    assert!((c.period - 37.59).abs() < 0.01, "{}", c.period);
    let v = PdValve::from_scenario(&s).unwrap();
    let a = v
        .min_impulse_cycle_through(c.pattern[0], c.state_at_on[1])
        .unwrap();
    assert!(
        ((c.period - a.period) / a.period).abs() < PERIOD_TOL,
        "{} vs {}",
        c.period,
        a.period
    );
    assert!((c.impulse_per_cycle - a.impulse_per_cycle).abs() < 1e-6 * a.impulse_per_cycle);
    // The amplitude is refined between rows by a Hermite cubic, exact for constant thrust.
    assert!(
        ((c.amplitude - a.amplitude) / a.amplitude).abs() < 1e-6,
        "{} vs {}",
        c.amplitude,
        a.amplitude
    );
    // Not the symmetric member: the transient chose another orbit of the neutral family.
    let sym = v.symmetric_cycle().unwrap();
    assert!(c.period > 1.3 * sym.period);
}

#[test]
fn valve_study_against_closed_forms() {
    let base = load(jobs::FIG03);
    let cases = jobs::valve_cases(&base);
    let runs = run_all(
        &cases
            .iter()
            .map(|(c, s)| (c.label.clone(), s.clone()))
            .collect::<Vec<_>>(),
        &|_| {},
    );
    for ((case, s), r) in cases.iter().zip(runs) {
        let r = r.unwrap();
        let lc = cycle(&r);
        match case.kind {
            "ideal" => assert!(matches!(lc, Err(NoCycleReason::Sliding { .. })), "{lc:?}"),
            "hysteresis" => {
                // Attracting: the simulated cycle converges onto the symmetric closed form.
                let c = lc.unwrap();
                let a = PdValve::from_scenario(s)
                    .unwrap()
                    .symmetric_cycle()
                    .unwrap();
                assert!(a.multiplier < 1.0);
                assert!(
                    ((c.period - a.period) / a.period).abs() < 1e-4,
                    "{}: {} vs {}",
                    case.label,
                    c.period,
                    a.period
                );
                assert!(
                    ((c.amplitude - a.amplitude) / a.amplitude).abs() < 1e-3,
                    "{}: {} vs {}",
                    case.label,
                    c.amplitude,
                    a.amplitude
                );
            }
            "min_on_time" => {
                let c = lc.unwrap();
                let a = PdValve::from_scenario(s)
                    .unwrap()
                    .min_impulse_cycle_through(c.pattern[0], c.state_at_on[1])
                    .unwrap();
                assert!(
                    ((c.period - a.period) / a.period).abs() < PERIOD_TOL,
                    "{}: {} vs {}",
                    case.label,
                    c.period,
                    a.period
                );
            }
            _ => {}
        }
    }
}

fn paper_runs() -> Vec<Run> {
    let scenarios: Vec<Scenario> = [
        jobs::FIG05,
        jobs::FIG07,
        jobs::FIG09,
        jobs::FIG11AC,
        jobs::FIG11BD,
    ]
    .iter()
    .map(|n| load(n))
    .collect();
    let all = jobs::jobs(&scenarios);
    run_all(&all, &|_| {})
        .into_iter()
        .map(Result::unwrap)
        .collect()
}

#[test]
fn claims_on_the_paper_runs() {
    let runs = paper_runs();
    let set = RunSet::new(&runs);
    let claims = check(&set);
    let find = |needle: &str, runs: &str| {
        claims
            .iter()
            .find(|c| c.claim.contains(needle) && c.runs.contains(runs))
            .unwrap_or_else(|| panic!("no claim {needle} / {runs}"))
    };
    for c in &claims {
        assert_ne!(c.verdict, Verdict::NotRun, "{c:?}");
        assert!(!c.measured.is_empty());
    }
    // Noise-free, the manipulators track to solver precision: far more than two orders.
    let e = find("two orders", jobs::FIG11BD);
    assert_eq!(e.verdict, Verdict::Holds);
    assert!(e.ratio.unwrap() > 1e4, "{:?}", e.ratio);
    // Propellant: both runs need about 2 m v = 580 N s for the move itself.
    let p = find("propellant", jobs::FIG11BD);
    assert_eq!(p.verdict, Verdict::Partly);
    assert!(p.ratio.unwrap() > 1.0 && p.ratio.unwrap() < 1.1);
    // Without recuperation the manipulators' energy outweighs the saved thruster work.
    assert_eq!(
        find("without recuperation", jobs::FIG11BD).verdict,
        Verdict::DoesNotHold
    );
    // Reach: every noise-free backstepping run holds, the robust case with 0.04 does not.
    for name in [jobs::FIG05, jobs::FIG07, jobs::FIG11BD] {
        let c = claims
            .iter()
            .find(|c| c.claim.contains("within reach") && c.runs == name)
            .unwrap();
        assert_eq!(c.verdict, Verdict::Holds, "{c:?}");
    }
    let r = claims
        .iter()
        .find(|c| c.claim.contains("within reach") && c.runs == jobs::FIG09)
        .unwrap();
    assert_eq!(r.verdict, Verdict::DoesNotHold, "{r:?}");
    assert_eq!(
        find("variance 0.04", jobs::FIG09).verdict,
        Verdict::DoesNotHold
    );
    assert_eq!(find("variance 0.0016", jobs::FIG09).verdict, Verdict::Holds);
}

#[test]
fn cumulative_energy_plot_matches_the_exact_quadratures() {
    let r = run("fig11bd", &load(jobs::FIG11BD)).unwrap();
    let e = oosim_report::series::Energies::of(&r.rows.trajectory);
    let s = r.summary();
    let close = |a: f64, b: f64| (a - b).abs() <= 0.02 * b.abs().max(1.0);
    let last = oosim_report::series::last;
    assert!(
        close(last(&e.thruster_work), s.thruster_work),
        "{} vs {}",
        last(&e.thruster_work),
        s.thruster_work
    );
    assert!(close(last(&e.manipulator), s.manipulator_energy));
    assert!(close(
        last(&e.manipulator_recuperated),
        s.manipulator_energy_recuperated
    ));
}
