//! Regression: a guard with a noise band (values of magnitude at most the band read as zero)
//! that approaches the band's edge slowly, within the rounding allowance of the exact
//! engine's remainder bound for a long stretch, must still be located as one crossing into
//! the band, not bisected down to the event tolerance over that whole stretch (which failed
//! with `RootNotConverged`).

use oosim_hybrid::known::EventLog;
use oosim_hybrid::{
    AffineModel, Direction, GuardKind, GuardRows, GuardSpec, HybridModel, Jump, JumpAction,
    Simulator, SolverConfig,
};

/// The noise band of the guard (units of x).
const BAND: f64 = 1e-14;

/// `x' = -x` from `x = 1` (`x = e^-t`), with the observe guard `x` falling into its band
/// `|x| <= BAND` at `t = ln(1e14) = 32.24 s`, where it moves at `1e-14` per second.
#[derive(Debug, Clone, Copy)]
struct Decay;

impl HybridModel for Decay {
    type Mode = ();
    fn dim(&self) -> usize {
        1
    }
    fn flow(&self, _t: f64, x: &[f64], _m: &(), dx: &mut [f64]) {
        dx[0] = -x[0];
    }
    fn guard_count(&self) -> usize {
        1
    }
    fn guard_spec(&self, _i: usize, _m: &()) -> Option<GuardSpec> {
        Some(GuardSpec::new(
            "into_band",
            Direction::Falling,
            GuardKind::Observe,
        ))
    }
    fn guard(&self, _i: usize, _t: f64, x: &[f64], _m: &()) -> f64 {
        if x[0].abs() <= BAND {
            0.0
        } else {
            x[0]
        }
    }
    fn jump(&mut self, _c: Jump, _t: f64, _x: &mut [f64], _m: &mut ()) -> JumpAction {
        JumpAction::Continue
    }
}

impl AffineModel for Decay {
    fn augmented_dim(&self) -> usize {
        2
    }
    fn lift(&self, _t: f64, x: &[f64], _m: &(), z: &mut [f64]) {
        z[0] = x[0];
        z[1] = 1.0;
    }
    fn flow_matrix(&self, _t: f64, _m: &(), m: &mut [f64]) {
        m.copy_from_slice(&[-1.0, 0.0, 0.0, 0.0]);
    }
    fn guard_rows(&self, _i: usize, _t: f64, _m: &(), out: &mut GuardRows) {
        out.factors = 1;
        out.rows[0].copy_from_slice(&[1.0, 0.0]);
    }
    fn guard_band(&self, _i: usize) -> f64 {
        BAND
    }
}

#[test]
fn exact_band_guard_entered_slowly_is_located_once() {
    let mut x = [1.0];
    let mut log = EventLog::default();
    Simulator::new(SolverConfig::default())
        .run_affine(&mut Decay, 0.0, &mut x, &mut (), 40.0, &mut log)
        .expect("the crossing into the band converges");
    let t = log.times_of("into_band");
    assert_eq!(t.len(), 1, "{t:?}");
    // x = e^-t there is at the band's edge to within the rounding allowance of the guard's
    // polynomial (a few 1e-14 for |z| = 1): the crossing is at most a few seconds off the
    // exact entry, ln(1e14) s, at a rate of 1e-14 per second.
    let entry = (1.0 / BAND).ln();
    assert!((t[0] - entry).abs() <= 3.0, "{} vs {entry}", t[0]);
    assert!(
        (-t[0]).exp() <= 1e-13,
        "x = {:e} at the event",
        (-t[0]).exp()
    );
    assert!((x[0] - (-40f64).exp()).abs() <= 1e-16, "{:e}", x[0]);
}
