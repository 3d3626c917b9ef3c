//! Regression: the exact engine's step view (what an output grid and observe events read)
//! must evaluate the chunk just accepted, not the next one: inside every reported step the
//! state is the exact solution, quadratures included.

mod common;

use common::Recorder;
use oosim_hybrid::known::Oscillator;
use oosim_hybrid::{Simulator, SolverConfig};

#[test]
fn exact_step_view_matches_the_rotation_inside_every_step() {
    // x'' = -x from (1, 0): x = cos t, v = -sin t, over chunks of at most 1 s.
    let mut x = [1.0, 0.0];
    let mut rec = Recorder::with_samples(7);
    Simulator::new(SolverConfig::default())
        .run_affine(&mut Oscillator, 0.0, &mut x, &mut (), 30.0, &mut rec)
        .unwrap();
    assert!(rec.steps.len() >= 30, "{} steps", rec.steps.len());
    for (t, xs) in &rec.points {
        assert!(
            (xs[0] - t.cos()).abs() <= 1e-13 && (xs[1] + t.sin()).abs() <= 1e-13,
            "t = {t}: {xs:?} vs ({}, {})",
            t.cos(),
            -t.sin()
        );
    }
}
