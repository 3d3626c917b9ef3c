//! Regression: the exact engine missed a guard crossing whose root fell exactly on the end of
//! one of its chunks (at most 1 s long). The chunk's scan read the guard on its Taylor
//! polynomial at the end (a rounding before the surface, so no crossing), while the value
//! carried to the next chunk was read on the propagated state (exactly zero there), and a
//! chunk starting at zero does not fire: the crossing was never reported. Seen as a robot
//! drifting at 0.1 m/s whose distance reached the contact reach at t = 1 s exactly.
//!
//! Drift `p' = v` (m, m/s) with the guard `p - c` (or the product `(p - c)(c2 - p)`) whose
//! root is placed on a chunk end (t = 1 s, 2 s), on a time event (a sample every 0.25 s),
//! on a chunk end after a reset, or on the start of a segment after a reset: each must be
//! reported exactly once, at the root, by both engines.

use oosim_hybrid::{
    AffineModel, Direction, EventKind, EventRecord, GuardKind, GuardRows, GuardSpec, HybridModel,
    Jump, JumpAction, Observer, Simulator, SolverConfig,
};

/// `x = [p, v]`, `p' = v`; guard 0 is `p - c` (m), times `c2 - p` when `c2` is set (m^2).
#[derive(Debug, Clone)]
struct Drift {
    /// Reach (m).
    c: f64,
    /// Second factor's level (m), or none.
    c2: Option<f64>,
    direction: Direction,
    kind: GuardKind,
    /// Time events (s), each optionally setting the state `[p, v]`.
    times: Vec<(f64, Option<[f64; 2]>)>,
    /// Whether the guard's jump reverses `v`.
    reflect: bool,
}

impl HybridModel for Drift {
    /// Index of the next time event.
    type Mode = usize;
    fn dim(&self) -> usize {
        2
    }
    fn flow(&self, _t: f64, x: &[f64], _m: &usize, dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = 0.0;
    }
    fn guard_count(&self) -> usize {
        1
    }
    fn guard_spec(&self, _i: usize, _m: &usize) -> Option<GuardSpec> {
        Some(GuardSpec::new("reach", self.direction, self.kind))
    }
    fn guard(&self, _i: usize, _t: f64, x: &[f64], _m: &usize) -> f64 {
        let d = x[0] - self.c;
        match self.c2 {
            Some(c2) => d * (c2 - x[0]),
            None => d,
        }
    }
    fn jump(&mut self, cause: Jump, _t: f64, x: &mut [f64], next: &mut usize) -> JumpAction {
        match cause {
            Jump::Initial => *next = 0,
            Jump::Guard(_) if self.reflect => x[1] = -x[1],
            Jump::Guard(_) => {}
            Jump::Time => {
                if let Some(s) = self.times[*next].1 {
                    x.copy_from_slice(&s);
                }
                *next += 1;
            }
        }
        JumpAction::Continue
    }
    fn next_time_event(&self, _t: f64, next: &usize) -> Option<f64> {
        self.times.get(*next).map(|e| e.0)
    }
}

impl AffineModel for Drift {
    fn augmented_dim(&self) -> usize {
        3
    }
    fn lift(&self, _t: f64, x: &[f64], _m: &usize, z: &mut [f64]) {
        z[..2].copy_from_slice(x);
        z[2] = 1.0;
    }
    fn flow_matrix(&self, _t: f64, _m: &usize, m: &mut [f64]) {
        m.fill(0.0);
        m[1] = 1.0;
    }
    fn guard_rows(&self, _i: usize, _t: f64, _m: &usize, out: &mut GuardRows) {
        out.rows[0].copy_from_slice(&[1.0, 0.0, -self.c]);
        match self.c2 {
            Some(c2) => {
                out.factors = 2;
                out.rows[1].copy_from_slice(&[-1.0, 0.0, c2]);
            }
            None => out.factors = 1,
        }
    }
}

/// Times of the guard's events (s).
#[derive(Debug, Default)]
struct Events(Vec<f64>);

impl Observer<Drift> for Events {
    fn wants_steps(&self) -> bool {
        false
    }
    fn on_event(&mut self, e: &EventRecord<'_, Drift>) {
        if matches!(e.kind, EventKind::Guard { .. }) {
            self.0.push(e.t);
        }
    }
}

/// The guard's event times by the exact engine and by DP5 at rtol 1e-12, to `t_end` (s).
fn both(model: &Drift, x0: [f64; 2], t_end: f64) -> (Vec<f64>, Vec<f64>) {
    let cfg = SolverConfig::with_tolerances(1e-12, 1e-12);
    let mut exact = Events::default();
    let mut x = x0;
    Simulator::new(cfg.clone())
        .run_affine(&mut model.clone(), 0.0, &mut x, &mut 0, t_end, &mut exact)
        .unwrap();
    let mut dp5 = Events::default();
    let mut x = x0;
    Simulator::new(cfg)
        .run(&mut model.clone(), 0.0, &mut x, &mut 0, t_end, &mut dp5)
        .unwrap();
    (exact.0, dp5.0)
}

/// Starting positions (m) and speeds (m/s) of the sweep: their sums round in every way.
const STARTS: [f64; 7] = [0.0, -0.3, 0.1, 0.7, 1.3, -2.9, 0.05];
const SPEEDS: [f64; 7] = [0.1, 0.13, 0.3, 1.0 / 3.0, 0.7, 1.1, 0.01];

/// Asserts both engines report exactly one event, within 1e-12 s of `t_root`.
fn once_at(model: &Drift, x0: [f64; 2], t_end: f64, t_root: f64) {
    let (exact, dp5) = both(model, x0, t_end);
    for (name, ev) in [("exact", &exact), ("dp5", &dp5)] {
        assert!(
            ev.len() == 1 && (ev[0] - t_root).abs() <= 1e-12,
            "{name}: {ev:?}, expected one event at {t_root} (x0 {x0:?}, {model:?})"
        );
    }
}

fn drift(c: f64, direction: Direction, kind: GuardKind) -> Drift {
    Drift {
        c,
        c2: None,
        direction,
        kind,
        times: Vec::new(),
        reflect: kind == GuardKind::Jump,
    }
}

#[test]
fn a_root_on_the_first_and_second_chunk_end_is_reported_once_in_both_directions() {
    for t_root in [1.0, 2.0] {
        for p0 in STARTS {
            for v in SPEEDS {
                for (dir, s) in [(Direction::Rising, 1.0), (Direction::Falling, -1.0)] {
                    let c = p0 + s * v * t_root;
                    for kind in [GuardKind::Jump, GuardKind::Observe] {
                        once_at(&drift(c, dir, kind), [p0, s * v], 3.0, t_root);
                    }
                    let either = drift(c, Direction::Either, GuardKind::Jump);
                    once_at(&either, [p0, s * v], 3.0, t_root);
                }
            }
        }
    }
}

#[test]
fn a_two_factor_root_on_a_chunk_end_is_reported_once() {
    for p0 in STARTS {
        for v in SPEEDS {
            // (p - c)(c2 - p) rises through zero at p = c (the other factor positive there).
            let c = p0 + v;
            let mut m = drift(c, Direction::Rising, GuardKind::Jump);
            m.c2 = Some(c + 10.0);
            once_at(&m, [p0, v], 3.0, 1.0);
        }
    }
}

/// Also the loop's rule that a time event landed on without a step keeps a guard that just
/// fired disarmed: an `Either` guard located an ulp before the sample and reflected there
/// fired again at the sample.
#[test]
fn a_root_on_a_sample_instant_is_reported_once() {
    let samples: Vec<(f64, Option<[f64; 2]>)> = (1..12).map(|k| (0.25 * k as f64, None)).collect();
    for p0 in STARTS {
        for v in SPEEDS {
            for t_root in [0.75, 1.0, 1.25] {
                for (dir, s) in [
                    (Direction::Rising, 1.0),
                    (Direction::Falling, -1.0),
                    (Direction::Either, 1.0),
                    (Direction::Either, -1.0),
                ] {
                    let mut m = drift(p0 + s * v * t_root, dir, GuardKind::Jump);
                    m.times = samples.clone();
                    once_at(&m, [p0, s * v], 3.0, t_root);
                }
            }
        }
    }
}

#[test]
fn a_root_on_a_chunk_end_after_a_reset_is_reported_once() {
    // A reset at t = 0.5 s puts the robot at `p1` with speed `v`: the root at 1.5 s is the
    // end of the first chunk of the new segment.
    for p1 in STARTS {
        for v in SPEEDS {
            let mut m = drift(p1 + v, Direction::Rising, GuardKind::Jump);
            m.times = vec![(0.5, Some([p1, v]))];
            once_at(&m, [p1 - 5.0, 0.0], 3.0, 1.5);
        }
    }
}

#[test]
fn a_reset_onto_the_surface_fires_only_when_moving_in_the_guard_direction() {
    // A reset at t = 0.5 s puts the robot exactly on the reach: moving up (the rising
    // guard's direction) it fires there at once, moving away it does not fire at all.
    for c in STARTS {
        for v in SPEEDS {
            let mut m = drift(c, Direction::Rising, GuardKind::Observe);
            m.times = vec![(0.5, Some([c, v]))];
            once_at(&m, [c - 1.0, 0.0], 3.0, 0.5);
            m.times = vec![(0.5, Some([c, -v]))];
            let (exact, dp5) = both(&m, [c - 1.0, 0.0], 3.0);
            assert!(exact.is_empty() && dp5.is_empty(), "{exact:?} {dp5:?}");
        }
    }
}
