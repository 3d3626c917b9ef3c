//! A high-precision replay of a closed loop (test helper): its affine segments propagated in
//! double-double arithmetic (about 32 significant digits, `dd.rs`), switching times found by
//! bisection to below 1e-21 s, the discrete logic (valves, reference corners, branches) driven
//! through the loop's own reset map.
//!
//! Within a mode the loop is `z' = M z` (`AffineModel::flow_matrix`, its `f64` coefficients
//! taken as exact). From a point `z_a` the solution is the Taylor series
//! `z(a + s) = sum_k (M s)^k z_a / k!`, summed in double-double to 1e-34 of its size with
//! `s` at most [`STEP`] (`|M| s` about 0.1 for the paper's loops, so some 30 terms); the
//! scan chains such steps, and a bisection evaluates the series from the bracket's left grid
//! point. A minimum on-time ends exactly its length after the root of its turn-on (the loop
//! keeps the turn-on as a float). Only the guards that change the flow are located: the
//! thruster surfaces (jumps);
//! the kink and observe guards of the integrands and extrema do not change `z`. Impulse and
//! on-time follow in closed form from the switching times.
#![allow(dead_code, clippy::needless_range_loop)]

use oosim_hybrid::{AffineModel, GuardKind, GuardRows, HybridModel, Jump};
use oosim_scenario::assemble::{ClosedLoop, GuardId};
use oosim_scenario::Scenario;

use super::dd::Dd;

/// Scan step (s): the largest Taylor step, and the spacing at which the switching functions
/// are sampled for sign changes.
pub const STEP: f64 = 5e-3;
/// Bisection stops below this bracket width (s).
pub const ROOT_WIDTH: f64 = 1e-21;

/// A switching: time (s, double-double), thruster (0, 1) and whether it turns on.
#[derive(Debug, Clone)]
pub struct Switching {
    pub t: Dd,
    pub thruster: usize,
    pub on: bool,
    /// The plant state at the switching (m, m/s, in the reference's frame).
    pub state: Vec<f64>,
    /// The switching function's rate there (its unit per s; zero at the start's turn-ons):
    /// a state error `dg` of the switching function moves the switching by `dg / rate`.
    pub rate: f64,
}

/// What the replay found.
#[derive(Debug, Clone, Default)]
pub struct Replay {
    pub switchings: Vec<Switching>,
    /// `integral |u_k| dt` (N s).
    pub impulse: [f64; 2],
    /// On-time of each thruster (s).
    pub on_time: [f64; 2],
    /// The plant state at the end (m, m/s), in the reference's frame.
    pub final_state: Vec<f64>,
}

struct Segment {
    n: usize,
    m: Vec<Dd>,
}

impl Segment {
    /// `z(s)` from `z` by the Taylor series (`s` at most [`STEP`]).
    fn advance(&self, z: &[Dd], s: Dd) -> Vec<Dd> {
        let n = self.n;
        let mut sum = z.to_vec();
        let mut term = z.to_vec();
        for k in 1..80 {
            let mut next = vec![Dd::ZERO; n];
            for (i, o) in next.iter_mut().enumerate() {
                let mut acc = Dd::ZERO;
                for j in 0..n {
                    let a = self.m[i * n + j];
                    if a.hi != 0.0 {
                        acc = acc + a * term[j];
                    }
                }
                *o = (acc * s).div_f64(k as f64);
            }
            term = next;
            let mut size = 0.0f64;
            for (o, t) in sum.iter_mut().zip(&term) {
                *o = *o + *t;
                size = size.max(t.hi.abs());
            }
            let scale = sum.iter().fold(0.0f64, |a, v| a.max(v.hi.abs()));
            if size <= 1e-34 * scale {
                break;
            }
        }
        sum
    }
}

impl Segment {
    /// `c . M z`: the rate of the guard row `c` at `z` (its unit per s).
    fn rate(&self, z: &[Dd], c: &[f64]) -> f64 {
        let n = self.n;
        let mz: Vec<Dd> = (0..n)
            .map(|i| {
                (0..n)
                    .filter(|&j| self.m[i * n + j].hi != 0.0)
                    .fold(Dd::ZERO, |acc, j| acc + self.m[i * n + j] * z[j])
            })
            .collect();
        dot(c, &mz).to_f64()
    }
}

fn dot(r: &[f64], z: &[Dd]) -> Dd {
    r.iter()
        .zip(z)
        .filter(|(c, _)| **c != 0.0)
        .fold(Dd::ZERO, |acc, (c, v)| acc + Dd::from(*c) * *v)
}

/// Replays `scenario` over `[0, duration]`. Panics on a loop it does not cover (saturation
/// kinks, which change the flow; sliding is not detected: an ideal relay that slides shows as
/// switchings at every scan step).
pub fn replay(scenario: &Scenario) -> Replay {
    let (mut model, mut x, mut mode) = ClosedLoop::from_scenario(scenario, 0).expect("assembles");
    let end = scenario.duration;
    model.jump(Jump::Initial, 0.0, &mut x, &mut mode);
    let n = model.augmented_dim();
    let q = model.quadrature_start();
    let mut zf = vec![0.0; n];
    model.lift(0.0, &x, &mode, &mut zf);
    let mut z: Vec<Dd> = zf.iter().map(|&v| Dd::from(v)).collect();
    let mut t = Dd::ZERO;
    let mut out = Replay::default();
    let mut on_since: [Option<Dd>; 2] = [None, None];
    // The thrusters firing from the start count as turn-ons at t = 0, as the run's rows do.
    for k in 0..2 {
        if mode.thrusters[k].is_firing() {
            on_since[k] = Some(t);
            out.switchings.push(Switching {
                t,
                thruster: k,
                on: true,
                state: x[..q].to_vec(),
                rate: 0.0,
            });
        }
    }
    let fm = scenario.thrusters.force;
    let mut rows = GuardRows::new(n);
    loop {
        let te = model
            .next_time_event(t.to_f64(), &mode)
            .unwrap_or(f64::INFINITY);
        // A minimum on-time ends exactly `tau` after its turn-on's root, not after the float
        // the model keeps of it.
        let exact_end = model.time_event_origin(te, &mode).and_then(|(o, tau)| {
            on_since
                .iter()
                .flatten()
                .find(|s| s.to_f64() == o)
                .map(|s| *s + Dd::from(tau))
        });
        let t_stop = match exact_end {
            Some(e) if te <= end => e,
            _ => Dd::from(te.min(end)),
        };
        let mut mf = vec![0.0; n * n];
        model.flow_matrix(t.to_f64(), &mode, &mut mf);
        let seg = Segment {
            n,
            m: mf.iter().map(|&v| Dd::from(v)).collect(),
        };
        // The thruster guards, with their rows and directions in this mode.
        let mut guards = Vec::new();
        for i in 0..model.guard_count() {
            let Some(spec) = model.guard_spec(i, &mode) else {
                continue;
            };
            match spec.kind {
                GuardKind::Jump => {
                    assert!(matches!(model.guard_id(i), GuardId::Thruster(_)));
                    model.guard_rows(i, t.to_f64(), &mode, &mut rows);
                    assert_eq!(rows.factors, 1);
                    guards.push((i, spec.direction, rows.rows[0].clone()));
                }
                GuardKind::Kink => panic!("saturation kinks are not replayed"),
                _ => {}
            }
        }
        let value = |z: &[Dd], r: &[f64]| dot(r, z).to_f64();
        let mut left: Vec<f64> = guards.iter().map(|g| value(&z, &g.2)).collect();
        let mut hit = None;
        let mut rate = 0.0;
        while t.to_f64() < t_stop.to_f64() {
            let h = (t_stop - t).to_f64().min(STEP);
            let tb = if h < STEP { t_stop } else { t + Dd::from(h) };
            let zb = seg.advance(&z, tb - t);
            let right: Vec<f64> = guards.iter().map(|g| value(&zb, &g.2)).collect();
            let crossed: Vec<usize> = (0..guards.len())
                .filter(|&j| guards[j].1.crossed(left[j], right[j]))
                .collect();
            if !crossed.is_empty() {
                // Bisect each crossing guard from this grid point; the earliest wins.
                let mut best: Option<(Dd, usize)> = None;
                for &j in &crossed {
                    let (mut a, mut b) = (Dd::ZERO, tb - t);
                    while (b - a).to_f64() > ROOT_WIDTH {
                        let mid = (a + b).div_f64(2.0);
                        let g = value(&seg.advance(&z, mid), &guards[j].2);
                        if guards[j].1.crossed(left[j], g) {
                            b = mid;
                        } else {
                            a = mid;
                        }
                    }
                    if best.is_none_or(|(s, _)| b.to_f64() < s.to_f64()) {
                        best = Some((b, j));
                    }
                }
                let (s, j) = best.expect("a crossing");
                z = seg.advance(&z, s);
                rate = seg.rate(&z, &guards[j].2);
                t = t + s;
                hit = Some(guards[j].0);
                break;
            }
            z = zb;
            t = tb;
            left = right;
        }
        for (xi, zi) in x[..q].iter_mut().zip(&z) {
            *xi = zi.to_f64();
        }
        let before: [bool; 2] = [0, 1].map(|k| mode.thrusters[k].is_firing());
        match hit {
            Some(i) => {
                model.jump(Jump::Guard(i), t.to_f64(), &mut x, &mut mode);
            }
            None if t.to_f64() >= end => break,
            None => {
                // The model's own float for a time event it scheduled.
                let tj = if exact_end.is_some() { te } else { t.to_f64() };
                model.jump(Jump::Time, tj, &mut x, &mut mode);
            }
        }
        for k in 0..2 {
            let now = mode.thrusters[k].is_firing();
            if now != before[k] {
                out.switchings.push(Switching {
                    t,
                    thruster: k,
                    on: now,
                    state: x[..q].to_vec(),
                    rate,
                });
                if now {
                    on_since[k] = Some(t);
                } else if let Some(s) = on_since[k].take() {
                    out.on_time[k] += (t - s).to_f64();
                }
            }
        }
    }
    for k in 0..2 {
        if let Some(s) = on_since[k] {
            out.on_time[k] += (t - s).to_f64();
        }
        out.impulse[k] = fm.get(k) * out.on_time[k];
    }
    out.final_state = z[..q].iter().map(|v| v.to_f64()).collect();
    out
}
