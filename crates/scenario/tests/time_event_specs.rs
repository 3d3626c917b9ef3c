//! The closed loop's claim that a time event left every guard's specification as it was
//! (`HybridModel::guard_specs_unchanged`, which lets the event loop keep its active guard list)
//! against the specifications themselves: at every time event of DP5 runs of every scenario
//! file and of variants with valve lag, hysteresis and minimum on-times (whose time events
//! turn valves around), the claim holds only where `guard_spec` gives the same answer for
//! every guard in the modes before and after. The claim is made at most samples of a sampled
//! loop, and time events that do change a specification exist, so both answers are checked.

mod common;

use oosim_hybrid::{EventKind, EventRecord, HybridModel, Observer, Simulator};
use oosim_scenario::assemble::ClosedLoop;
use oosim_scenario::Scenario;

#[derive(Default)]
struct Specs {
    /// Time events where the model claimed no change, and where the specifications changed.
    claimed: usize,
    changed: usize,
    failures: Vec<String>,
}

impl Observer<ClosedLoop> for Specs {
    fn on_event(&mut self, e: &EventRecord<'_, ClosedLoop>) {
        if e.kind != EventKind::Time {
            return;
        }
        let m = e.model;
        let same = (0..m.guard_count())
            .all(|i| m.guard_spec(i, e.mode_before) == m.guard_spec(i, e.mode_after));
        let claim = m.guard_specs_unchanged(e.mode_before, e.mode_after);
        self.claimed += usize::from(claim);
        self.changed += usize::from(!same);
        if claim && !same {
            self.failures
                .push(format!("t = {}: claimed unchanged", e.t));
        }
    }
}

fn run(s: &Scenario, label: &str) -> Specs {
    let (mut model, mut x, mut mode) = ClosedLoop::from_scenario(s, 0).expect("assembles");
    let mut sim = Simulator::new(s.to_solver_config());
    let mut specs = Specs::default();
    let end = s.duration.min(30.0);
    sim.run(&mut model, 0.0, &mut x, &mut mode, end, &mut specs)
        .unwrap_or_else(|e| panic!("{label}: {e}"));
    assert!(specs.failures.is_empty(), "{label}: {:#?}", specs.failures);
    specs
}

#[test]
fn a_time_event_claims_unchanged_guard_specs_only_where_they_are() {
    let mut scenarios: Vec<(String, Scenario)> = common::scenario_files()
        .into_iter()
        .map(|p| {
            let s = Scenario::from_path(&p)
                .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
                .scenario;
            (p.display().to_string(), s)
        })
        .collect();
    let root = common::workspace_root();
    for file in [
        "scenarios/paper/fig05_06_trapezoid.toml",
        "scenarios/examples/sampled_backstepping.toml",
    ] {
        let mut v = Scenario::from_path(&root.join(file)).unwrap().scenario;
        v.thrusters.lag = [0.02, 0.05];
        v.thrusters.hysteresis = 2.0;
        v.thrusters.min_on_time = 0.05;
        scenarios.push((format!("{file}, lag, hysteresis, minimum on-time"), v));
    }
    let (mut claimed, mut changed) = (0, 0);
    for (label, s) in &scenarios {
        let specs = run(s, label);
        claimed += specs.claimed;
        changed += specs.changed;
    }
    eprintln!("{claimed} time events claimed unchanged, {changed} changed a specification");
    assert!(
        claimed > 100,
        "the claim is made at {claimed} time events only"
    );
    assert!(changed > 0, "no time event changed a specification");
}
