//! The exact engine's sampled fast path on the paper's robustness case
//! (`scenarios/paper/fig09_10_robust.toml`: 100 Hz sampled backstepping, noise drawn at each
//! sample, a lagging thruster, mass errors, a lossy manipulator): with the fast path and
//! without it, the same events (kinds, actuators and times bit for bit, the plant states
//! too: the fast path changes no propagation), the quadratures (impulse, on-time, work,
//! energy) to 1e-12 relative, and the same metrics (extrema, settling, peaks) to rounding. The
//! fast path must carry most of the run's chunks.

use oosim_hybrid::exact::ExactSettings;
use oosim_hybrid::{EventRecord, Observer, Simulator, Stats, StepView};
use oosim_scenario::assemble::{ClosedLoop, LoopMode};
use oosim_scenario::run::{MetricFigures, Metrics};
use oosim_scenario::Scenario;

/// The metrics observer and every event (time, kind, state after).
struct Log {
    metrics: Metrics,
    events: Vec<(f64, String, Vec<f64>)>,
}

impl Observer<ClosedLoop> for Log {
    fn wants_steps(&self) -> bool {
        true
    }
    fn on_step(&mut self, step: &StepView<'_, ClosedLoop>) {
        self.metrics.on_step(step);
    }
    fn on_event(&mut self, e: &EventRecord<'_, ClosedLoop>) {
        self.metrics.on_event(e);
        self.events
            .push((e.t, format!("{:?}", e.kind), e.x_after.to_vec()));
    }
}

fn run(fast: bool) -> (Log, Vec<f64>, MetricFigures, Stats, usize) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/paper/fig09_10_robust.toml"
    );
    let s = Scenario::from_path(std::path::Path::new(path))
        .expect("loads")
        .scenario;
    let (mut model, mut x, mut mode): (ClosedLoop, Vec<f64>, LoopMode) =
        ClosedLoop::from_scenario(&s, 0).expect("assembles");
    let cfg = s.to_solver_config();
    let metrics = Metrics::new(
        &model,
        s.output.settling_band,
        cfg.event_rtol,
        cfg.max_root_iterations,
    );
    let mut sim = Simulator::new(cfg);
    sim.set_exact_settings(ExactSettings {
        sampled_fast_path: fast,
    });
    let mut log = Log {
        metrics,
        events: Vec::new(),
    };
    let out = sim
        .run_affine(&mut model, 0.0, &mut x, &mut mode, s.duration, &mut log)
        .expect("runs");
    let figures = log.metrics.figures(&model, out.t, &x);
    let q = oosim_hybrid::HybridModel::quadrature_start(&model);
    (log, x, figures, sim.stats(), q)
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-300)
}

#[test]
fn the_fast_path_gives_the_general_paths_run_on_the_robustness_case() {
    let (slow, x_slow, m_slow, s_slow, q) = run(false);
    let (fast, x_fast, m_fast, s_fast, _) = run(true);
    assert_eq!(s_slow.sampled_chunks, 0);
    assert!(
        2 * s_fast.sampled_chunks > s_fast.steps,
        "most chunks on the fast path: {s_fast:?}"
    );
    assert_eq!(slow.events.len(), fast.events.len());
    for (e, f) in slow.events.iter().zip(&fast.events) {
        assert_eq!((e.0, &e.1), (f.0, &f.1));
        assert_eq!(
            e.2[..q],
            f.2[..q],
            "plant state after {:?} at {} s",
            e.1,
            e.0
        );
        for (a, b) in e.2[q..].iter().zip(&f.2[q..]) {
            assert!(
                close(*a, *b, 1e-12),
                "{a} vs {b} after {:?} at {} s",
                e.1,
                e.0
            );
        }
    }
    assert_eq!(x_slow[..q], x_fast[..q]);
    for (a, b) in x_slow[q..].iter().zip(&x_fast[q..]) {
        assert!(close(*a, *b, 1e-12), "final quadrature {a} vs {b}");
    }
    // The metrics: extrema and settling from the scan (the fast path serves its samples from
    // cached rows), the rest from the events and quadratures.
    let opt = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) => close(a, b, 1e-12),
        (a, b) => a == b,
    };
    assert!(
        opt(m_slow.overshoot, m_fast.overshoot),
        "{m_slow:?}\n{m_fast:?}"
    );
    assert!(
        opt(m_slow.settling_time, m_fast.settling_time),
        "{m_slow:?}\n{m_fast:?}"
    );
    let (p, r) = (
        m_slow.peak_manipulator_force.expect("free flyers"),
        m_fast.peak_manipulator_force.expect("free flyers"),
    );
    assert!(close(p[0], r[0], 1e-12) && close(p[1], r[1], 1e-12));
    assert!(close(
        m_slow.opposing_impulse,
        m_fast.opposing_impulse,
        1e-12
    ));
    assert!(close(m_slow.impulse_hold, m_fast.impulse_hold, 1e-12));
}
