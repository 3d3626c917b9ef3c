//! The two engines on every one-dimensional scenario file (`common::scenario_files`): the
//! exact engine and DP5 at `rtol = 1e-10` (`atol = 1e-13`) must give the same event sequence
//! (every row of `events.csv`: its kind and actuator, in order), and their event times must
//! agree to what DP5 resolves at that tolerance ([`DP5_EVENT_TOL`]). The table of event
//! counts and worst time differences is printed (`--nocapture`). Full durations: each file
//! takes a second or less in a debug build.

mod common;

use oosim_scenario::config::Method;
use oosim_scenario::run::{simulate, EventRow, EventRowKind, MemorySink, RunOptions};
use oosim_scenario::Scenario;

/// DP5's relative tolerance for the comparison.
const RTOL: f64 = 1e-10;
/// Bound on |t_exact - t_dp5| of any event (s): DP5's switching errors at rtol 1e-10 are up
/// to 1.1e-8 s on the paper sine against the double-double replay
/// (`high_precision_events.rs`); the exact engine is within 1e-11 s of it.
const DP5_EVENT_TOL: f64 = 1e-7;

fn run(path: &std::path::Path, method: Method) -> Vec<EventRow> {
    let mut s = Scenario::from_path(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .scenario;
    s.solver.method = method;
    s.solver.rtol = RTOL;
    s.solver.atol = 1e-3 * RTOL;
    s.output.step = 0.0;
    let mut sink = MemorySink::default();
    let r = simulate(&s, RunOptions::default(), &mut sink).expect("assembles");
    assert!(r.failure.is_none(), "{}: {:?}", path.display(), r.failure);
    sink.events
}

#[test]
fn exact_and_dp5_give_the_same_events_on_every_scenario_file() {
    let mut worst_all = 0.0f64;
    for path in common::scenario_files() {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let exact = run(&path, Method::Exact);
        let dp5 = run(&path, Method::Dp5);
        let seq = |ev: &[EventRow]| -> Vec<String> {
            ev.iter()
                .map(|e| format!("{:?} {}", e.kind, e.actuator))
                .collect()
        };
        let (se, sd) = (seq(&exact), seq(&dp5));
        if se != sd {
            let k = se.iter().zip(&sd).take_while(|(a, b)| a == b).count();
            panic!(
                "{name}: the event sequences differ at row {k} (exact {} rows, DP5 {}): exact {:?} at {:?} s, DP5 {:?} at {:?} s",
                se.len(),
                sd.len(),
                se.get(k),
                exact.get(k).map(|e| e.t),
                sd.get(k),
                dp5.get(k).map(|e| e.t)
            );
        }
        let worst = exact
            .iter()
            .zip(&dp5)
            .map(|(a, b)| (a.t - b.t).abs())
            .fold(0.0, f64::max);
        eprintln!("{name:32} {:6} events, worst |dt| {worst:.1e} s", se.len());
        assert!(worst <= DP5_EVENT_TOL, "{name}: {worst:e} s");
        worst_all = worst_all.max(worst);
    }
    eprintln!("worst over all files: {worst_all:.1e} s");
}

/// The ideal relay holding a position (`scenarios/examples/ideal_relay_pd.toml`) slides on
/// `thruster1` towards rest: the Filippov fraction decays like `e^(-1.5 t)` and reaches 0
/// only in the limit, so the exact solution slides to the end. DP5 left the sliding phase
/// where its integration error first turned the off side's rate negative (44.7 s at rtol
/// 1e-9, 46.1 s at 1e-10); with the exit margin (`oosim_hybrid::sliding`) it slides to the
/// end at every tolerance.
#[test]
fn the_ideal_relay_slides_to_rest_on_both_engines_at_every_tolerance() {
    let path = common::workspace_root().join("scenarios/examples/ideal_relay_pd.toml");
    for (method, rtol) in [
        (Method::Exact, 1e-9),
        (Method::Dp5, 1e-6),
        (Method::Dp5, 1e-8),
        (Method::Dp5, 1e-9),
        (Method::Dp5, 1e-10),
        (Method::Dp5, 1e-12),
    ] {
        let mut s = Scenario::from_path(&path).expect("loads").scenario;
        s.solver.method = method;
        s.solver.rtol = rtol;
        s.solver.atol = 1e-3 * rtol;
        s.output.step = 0.0;
        let mut sink = MemorySink::default();
        simulate(&s, RunOptions::default(), &mut sink).expect("runs");
        let kinds: Vec<_> = sink.events.iter().map(|e| e.kind).collect();
        let starts = kinds.iter().filter(|k| **k == EventRowKind::SlidingStart);
        assert_eq!(starts.count(), 1, "{method:?} at {rtol:e}: {kinds:?}");
        let end = sink
            .events
            .iter()
            .find(|e| e.kind == EventRowKind::SlidingEnd);
        assert!(
            end.is_none(),
            "{method:?} at rtol {rtol:e} leaves the sliding phase: {:?}",
            end.unwrap()
        );
    }
}
