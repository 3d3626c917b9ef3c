//! Every scenario file, integrated twice: with the energy and work kinks handled inside the
//! step (`GuardKind::QuadratureKink`, the default) and with the step cut at each of them
//! (`GuardKind::Kink`, `ClosedLoop::with_cut_kinks`). The two treatments differ only in how
//! the quadratures cross a kink, so every integral and the final state must agree to the
//! tolerance, and the thrusters must switch the same number of times; sliding, sampling,
//! noise, lag, hysteresis, saturation and the PD baseline are all in the files.

use std::path::{Path, PathBuf};

use oosim_hybrid::{EventKind, EventRecord, Observer, Simulator};
use oosim_scenario::assemble::{ClosedLoop, Quadrature};
use oosim_scenario::Scenario;

/// Counts the changes of the delivered thrust (at guard jumps, samples and lagged edges).
#[derive(Default)]
struct Count {
    thrust_changes: u64,
}

impl Observer<ClosedLoop> for Count {
    fn wants_steps(&self) -> bool {
        false
    }
    fn on_event(&mut self, e: &EventRecord<'_, ClosedLoop>) {
        if e.kind != EventKind::Initial && e.mode_before.thrust() != e.mode_after.thrust() {
            self.thrust_changes += 1;
        }
    }
}

fn files() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut out = Vec::new();
    for dir in ["paper", "examples"] {
        for entry in std::fs::read_dir(root.join(dir)).expect("scenario directory") {
            let path = entry.expect("entry").path();
            if path.extension().is_some_and(|e| e == "toml") {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

/// Final state, thrust changes and steps of one run.
fn run(s: &Scenario, cut: bool) -> (Vec<f64>, u64, u64) {
    let (model, mut x, mut mode) = ClosedLoop::from_scenario(s, 0).expect("assembles");
    let mut model = if cut { model.with_cut_kinks() } else { model };
    let mut count = Count::default();
    let out = Simulator::new(s.to_solver_config())
        .run(&mut model, 0.0, &mut x, &mut mode, s.duration, &mut count)
        .unwrap_or_else(|e| panic!("{}: {e}", s.name));
    (x, count.thrust_changes, out.stats.steps)
}

#[test]
fn kinks_inside_the_step_give_the_integrals_of_kinks_that_cut_it() {
    let files = files();
    assert!(files.len() >= 10, "{files:?}");
    for path in &files {
        let s = Scenario::from_path(path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
            .scenario;
        let (model, _, _) = ClosedLoop::from_scenario(&s, 0).expect("assembles");
        let (soft, soft_jumps, soft_steps) = run(&s, false);
        let (cut, cut_jumps, cut_steps) = run(&s, true);
        assert_eq!(soft_jumps, cut_jumps, "{}: thrust changes", s.name);
        assert!(soft_jumps > 0, "{}: no thrust change to compare", s.name);
        let plant = model.plant_dim();
        for (i, (a, b)) in soft.iter().zip(&cut).enumerate() {
            let what = if i < plant {
                format!("plant state {i}")
            } else {
                format!("{:?}", Quadrature::FREE_FLYERS.get(i - plant))
            };
            // Measured: at most 2.8e-8 relative (the trapezoid's manipulator energy); the
            // bound is 1e-7 relative with a floor of 1e-9 in the component's units for
            // integrals that are nearly zero (e0^2 of an exact tracker).
            let tol = 1e-7 * a.abs().max(b.abs()) + 1e-9;
            assert!(
                (a - b).abs() <= tol,
                "{}: {what}: inside the step {a}, cut {b}",
                s.name
            );
        }
        let worst = soft
            .iter()
            .zip(&cut)
            .map(|(a, b)| (a - b).abs() / (1e-7 * a.abs().max(b.abs()) + 1e-9))
            .fold(0.0, f64::max);
        println!(
            "{}: {soft_jumps} thrust changes, {soft_steps} steps ({cut_steps} cut), worst difference {worst:.1e} of the tolerance",
            s.name
        );
        // Not cutting never costs steps.
        assert!(
            soft_steps <= cut_steps,
            "{}: {soft_steps} steps inside, {cut_steps} cut",
            s.name
        );
    }
}
