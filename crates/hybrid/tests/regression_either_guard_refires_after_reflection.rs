//! Regression: an `Either` guard whose reset reverses the motion without moving the state
//! back onto the surface fired a second time one ulp after the first.
//!
//! The located event time is the right end of the root bracket, so the state there is just
//! past the surface (g a few 1e-13 above zero). The reset reversed the velocity; the next
//! step carried g from "just past" back through zero, which `Either` counted as a new
//! crossing: a second jump at t + 2e-16 s reversed the velocity again and the particle went
//! through the wall. Fixed in `Simulator` (`disarm_fired`): a guard that just jumped and is
//! no farther from its surface than where the event was placed counts as on the surface.

use oosim_hybrid::{
    Direction, GuardKind, GuardSpec, HybridModel, Jump, JumpAction, Simulator, SolverConfig,
};

const WALL: f64 = std::f64::consts::PI / 3.0;

/// A particle decelerating at 0.1 m/s^2 towards a wall at x = pi/3 m that reflects it
/// (v -> -v) where it hit, without repositioning it.
#[derive(Default)]
struct Wall {
    hits: Vec<f64>,
}

impl HybridModel for Wall {
    type Mode = ();
    fn dim(&self) -> usize {
        2
    }
    fn flow(&self, _t: f64, x: &[f64], _m: &(), dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -0.1;
    }
    fn guard_count(&self) -> usize {
        1
    }
    fn guard_spec(&self, _i: usize, _m: &()) -> Option<GuardSpec> {
        Some(GuardSpec::new("wall", Direction::Either, GuardKind::Jump))
    }
    fn guard(&self, _i: usize, _t: f64, x: &[f64], _m: &()) -> f64 {
        x[0] - WALL
    }
    fn jump(&mut self, cause: Jump, t: f64, x: &mut [f64], _m: &mut ()) -> JumpAction {
        if let Jump::Guard(_) = cause {
            self.hits.push(t);
            x[1] = -x[1];
        }
        JumpAction::Continue
    }
}

#[test]
fn a_reflected_particle_hits_the_wall_once_and_stays_on_its_side() {
    let mut wall = Wall::default();
    let mut x = [0.0, 1.0];
    let out = Simulator::new(SolverConfig::with_tolerances(1e-12, 1e-12))
        .run(&mut wall, 0.0, &mut x, &mut (), 5.0, &mut ())
        .unwrap();
    // x = t - 0.05 t^2 reaches the wall at t1; afterwards x = wall - v1 tau - 0.05 tau^2.
    let t1 = (1.0 - (1.0 - 0.2 * WALL).sqrt()) / 0.1;
    assert_eq!(wall.hits.len(), 1, "hits at {:?}", wall.hits);
    assert!((wall.hits[0] - t1).abs() <= 1e-12);
    assert_eq!(out.stats.jumps, 1);
    let (v1, tau) = (1.0 - 0.1 * t1, 5.0 - t1);
    assert!(x[0] < WALL, "through the wall: x = {}", x[0]);
    assert!((x[0] - (WALL - v1 * tau - 0.05 * tau * tau)).abs() < 1e-10);
    assert!((x[1] + v1 + 0.1 * tau).abs() < 1e-12);
}
