//! Property tests of the exact engine's root isolation on random affine relay systems
//! (random stable and unstable matrices, random guards, grazing guards built on purpose):
//! every crossing that dense brute-force sampling with exact evaluation (nalgebra's matrix
//! exponential at each sample point) finds is reported, every reported crossing is a real
//! one (the guard changes sign across it within a hair of the reported time), and DP5 at a
//! tight tolerance reports the same events. Roots placed on purpose on the engine's own
//! chunk ends are reported exactly once.

mod common;

use nalgebra::{Matrix4, Vector4};
use oosim_hybrid::{
    AffineModel, Direction, EventKind, EventRecord, GuardKind, GuardRows, GuardSpec, HybridModel,
    Jump, JumpAction, Observer, Simulator, SolverConfig,
};
use proptest::prelude::*;

/// `x' = A x + b u` on three states with a relay `u = +-1` switched by guard 0 (when
/// `relay`), and observe guards `c . [x; 1]`.
#[derive(Debug, Clone)]
struct System {
    a: [[f64; 3]; 3],
    b: [f64; 3],
    relay: bool,
    /// Row of guard 0 (the relay) and of the observe guards 1.. .
    rows: Vec<[f64; 4]>,
}

impl System {
    fn matrix(&self, u: bool) -> Matrix4<f64> {
        let mut m = Matrix4::zeros();
        let s = if u { 1.0 } else { -1.0 };
        for i in 0..3 {
            for j in 0..3 {
                m[(i, j)] = self.a[i][j];
            }
            m[(i, 3)] = if self.relay { s * self.b[i] } else { 0.0 };
        }
        m
    }

    fn value(&self, i: usize, z: &Vector4<f64>) -> f64 {
        (0..4).map(|k| self.rows[i][k] * z[k]).sum()
    }

    /// Guard `i` at `t0 + s` from the augmented state `z0` in mode `u`, by one matrix
    /// exponential.
    fn exact_guard(&self, i: usize, u: bool, z0: &Vector4<f64>, s: f64) -> f64 {
        self.value(i, &((self.matrix(u) * s).exp() * z0))
    }
}

impl HybridModel for System {
    type Mode = bool;
    fn dim(&self) -> usize {
        3
    }
    fn flow(&self, _t: f64, x: &[f64], u: &bool, dx: &mut [f64]) {
        let s = if *u { 1.0 } else { -1.0 };
        for (d, row) in dx
            .iter_mut()
            .zip(&self.a)
            .zip(&self.b)
            .map(|((d, r), b)| (d, (r, b)))
        {
            *d = row.0.iter().zip(x).map(|(a, v)| a * v).sum::<f64>()
                + if self.relay { s * row.1 } else { 0.0 };
        }
    }
    fn guard_count(&self) -> usize {
        self.rows.len()
    }
    fn guard_spec(&self, i: usize, _u: &bool) -> Option<GuardSpec> {
        match i {
            0 if self.relay => Some(GuardSpec::new("relay", Direction::Either, GuardKind::Jump)),
            0 => None,
            _ => Some(GuardSpec::new(
                "observe",
                Direction::Either,
                GuardKind::Observe,
            )),
        }
    }
    fn guard(&self, i: usize, _t: f64, x: &[f64], _u: &bool) -> f64 {
        self.rows[i][..3]
            .iter()
            .zip(x)
            .map(|(c, v)| c * v)
            .sum::<f64>()
            + self.rows[i][3]
    }
    fn jump(&mut self, cause: Jump, _t: f64, x: &mut [f64], u: &mut bool) -> JumpAction {
        match cause {
            Jump::Initial => *u = self.guard(0, 0.0, x, u) >= 0.0,
            Jump::Guard(0) => *u = !*u,
            _ => {}
        }
        JumpAction::Continue
    }
}

impl AffineModel for System {
    fn augmented_dim(&self) -> usize {
        4
    }
    fn lift(&self, _t: f64, x: &[f64], _u: &bool, z: &mut [f64]) {
        z[..3].copy_from_slice(x);
        z[3] = 1.0;
    }
    fn flow_matrix(&self, _t: f64, u: &bool, m: &mut [f64]) {
        let mm = self.matrix(*u);
        for i in 0..4 {
            for j in 0..4 {
                m[i * 4 + j] = mm[(i, j)];
            }
        }
    }
    fn guard_rows(&self, i: usize, _t: f64, _u: &bool, out: &mut GuardRows) {
        out.factors = 1;
        out.rows[0].copy_from_slice(&self.rows[i]);
    }
}

/// Every event with the state and mode after it.
#[derive(Debug, Default)]
struct Log {
    events: Vec<(f64, EventKind, Vec<f64>, bool)>,
}

impl Observer<System> for Log {
    fn wants_steps(&self) -> bool {
        false
    }
    fn on_event(&mut self, e: &EventRecord<'_, System>) {
        self.events
            .push((e.t, e.kind, e.x_after.to_vec(), *e.mode_after));
    }
}

fn lifted(x: &[f64]) -> Vector4<f64> {
    Vector4::new(x[0], x[1], x[2], 1.0)
}

/// Checks the run segment by segment against brute-force sampling (`samples` points per
/// segment, each by its own matrix exponential) and verifies each reported crossing.
fn check_against_brute_force(sys: &System, log: &Log, t_end: f64, samples: usize) {
    let guards: Vec<(usize, f64)> = log
        .events
        .iter()
        .filter_map(|e| match e.1 {
            EventKind::Guard { guard, .. } => Some((guard, e.0)),
            _ => None,
        })
        .collect();
    let starts: Vec<usize> = (0..log.events.len())
        .filter(|&k| !matches!(log.events[k].1, EventKind::Guard { guard, .. } if guard != 0))
        .collect();
    let mut sliding = false;
    for (n, &k) in starts.iter().enumerate() {
        let (t0, kind, ref x0, u) = log.events[k];
        match kind {
            EventKind::SlidingStart { .. } => sliding = true,
            EventKind::SlidingEnd { .. } => sliding = false,
            _ => {}
        }
        let t1 = starts.get(n + 1).map_or(t_end, |&j| log.events[j].0);
        if sliding || t1 <= t0 {
            continue;
        }
        let z0 = lifted(x0);
        let tol = 1e-9 * t1.max(1.0);
        for i in 0..sys.rows.len() {
            if i == 0 && !sys.relay {
                continue;
            }
            let g = |t: f64| sys.exact_guard(i, u, &z0, t - t0);
            // Values within `noise` of zero have no sign: a guard that has just fired, or that
            // leaves its surface tangentially at the end of a sliding phase, sits on its
            // surface at the segment's start, on either side by a rounding.
            let noise = 1e-10;
            let mut prev = (t0, g(t0));
            for s in 1..=samples {
                let t = t0 + (t1 - t0) * s as f64 / samples as f64;
                let v = g(t);
                if v.abs() <= noise {
                    continue;
                }
                let changed = (prev.1 < -noise && v > 0.0) || (prev.1 > noise && v < 0.0);
                // A sign change of the relay guard within the segment (not at its end) is a
                // missed switching; one of an observe guard must have its event there.
                if changed && i == 0 {
                    assert!(t >= t1 - tol, "relay crossing missed in [{}, {t}]", prev.0);
                }
                if changed && i > 0 {
                    assert!(
                        guards
                            .iter()
                            .any(|&(j, te)| j == i && te >= prev.0 - tol && te <= t + tol),
                        "guard {i}: crossing in [{}, {t}] not reported",
                        prev.0
                    );
                }
                prev = (t, v);
            }
            // Every reported crossing of this guard in the segment is a real one.
            for &(j, te) in guards.iter().filter(|g| g.1 > t0 && g.1 <= t1) {
                if j != i {
                    continue;
                }
                let d = 1e-10 * te.max(1.0);
                let (l, r) = (g(te - d), g(te + d));
                assert!(
                    l * r <= 0.0,
                    "guard {i} at {te}: no sign change ({l:e}, {r:e})"
                );
            }
        }
    }
}

/// The random flows of these properties: [`common::shifted_matrix`] with shifts below 0.6.
fn matrix() -> impl Strategy<Value = [[f64; 3]; 3]> {
    common::shifted_matrix(0.6)
}

fn row() -> impl Strategy<Value = [f64; 4]> {
    prop::array::uniform4(-1.0f64..1.0)
}

/// A row `c` with `c . z(t*) = depth` and `c . z'(t*) = 0`: the guard touches `depth` at
/// `t*` (two crossings `2 sqrt(depth / g'')` apart for a negative depth, a near miss for a
/// positive one), built from a random row by removing its components along `z(t*)` and
/// `M z(t*)`.
fn grazing(sys: &System, z0: &Vector4<f64>, t_star: f64, depth: f64, c: [f64; 4]) -> [f64; 4] {
    let m = sys.matrix(true);
    let w1 = (m * t_star).exp() * z0;
    let w2 = m * w1;
    // Solve for alpha, beta in c' = c + alpha w1 + beta w2 with c' . w1 = depth, c' . w2 = 0.
    let c = Vector4::from(c);
    let (a11, a12, a22) = (w1.dot(&w1), w1.dot(&w2), w2.dot(&w2));
    let (r1, r2) = (depth - c.dot(&w1), -c.dot(&w2));
    let det = a11 * a22 - a12 * a12;
    let alpha = (r1 * a22 - r2 * a12) / det;
    let beta = (a11 * r2 - a12 * r1) / det;
    let g = c + w1 * alpha + w2 * beta;
    [g[0], g[1], g[2], g[3]]
}

/// The exact engine's chunk ends (s) up to `t_end` for the constant matrix `m`: chained
/// chunks of the engine's longest chunk for `m` from 0, summed as the engine sums them.
fn chunk_ends(m: &Matrix4<f64>, t_end: f64) -> Vec<f64> {
    let rows: Vec<f64> = (0..4)
        .flat_map(|i| (0..4).map(move |j| m[(i, j)]))
        .collect();
    let h = oosim_hybrid::exact::chunk_length(&rows, 4);
    let mut ends = Vec::new();
    let mut t = 0.0;
    while t_end - t > h {
        t += h;
        ends.push(t);
    }
    ends
}

/// The row `r` with its constant component set so that `r . z = 0`: a guard whose root is
/// at the instant of `z` (to the rounding of this dot product).
fn through(r: [f64; 4], z: &Vector4<f64>) -> [f64; 4] {
    let mut c = r;
    c[3] = -(0..3).map(|k| r[k] * z[k]).sum::<f64>();
    c
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Observe guards whose roots are placed on the engine's chunk ends (the first, second
    /// and third: `k min(1 s, 2 / |M|_inf)`), crossed transversally: each is reported exactly
    /// once within 1e-9 s of its chunk end, and brute force finds nothing else missed. A root
    /// on a chunk end was once missed: the chunk's scan read the guard a rounding before the
    /// surface there, the next chunk started exactly on it.
    #[test]
    fn exact_engine_reports_a_root_on_a_chunk_end_once(
        a in matrix(),
        x0 in prop::array::uniform3(-1.0f64..1.0),
        rows in prop::array::uniform3(row()),
        scale in prop::sample::select(vec![1.0, 0.1, 3.0, 1e-3]),
    ) {
        let mut sys = System { a, b: [0.0; 3], relay: false, rows: vec![[0.0; 4]] };
        let m = sys.matrix(true);
        let t_end = 4.0;
        let ends = chunk_ends(&m, t_end);
        let z0 = Vector4::new(x0[0] * scale, x0[1] * scale, x0[2] * scale, 1.0);
        let mut placed = Vec::new();
        for (k, r) in rows.iter().enumerate() {
            let t_star = ends[k.min(ends.len() - 1)];
            let z = (m * t_star).exp() * z0;
            let c = through(*r, &z);
            // Transversal: the guard's rate at the root well above the rounding of its value.
            let rate = Vector4::from(c).dot(&(m * z));
            prop_assume!(rate.abs() > 1e-6 * z.norm().max(1e-3));
            sys.rows.push(c);
            placed.push((k + 1, t_star));
        }
        let mut log = Log::default();
        let mut x = [z0[0], z0[1], z0[2]];
        Simulator::new(SolverConfig::default())
            .run_affine(&mut sys.clone(), 0.0, &mut x, &mut true, t_end, &mut log)
            .unwrap();
        check_against_brute_force(&sys, &log, t_end, 1500);
        for &(i, t_star) in &placed {
            let near: Vec<f64> = log.events.iter().filter_map(|e| match e.1 {
                EventKind::Guard { guard, .. } if guard == i && (e.0 - t_star).abs() <= 1e-6 => Some(e.0),
                _ => None,
            }).collect();
            prop_assert_eq!(near.len(), 1, "guard {} root at {}: {:?}", i, t_star, near);
            prop_assert!((near[0] - t_star).abs() <= 1e-9, "guard {} at {:?}, root {}", i, near, t_star);
        }
    }

    /// One linear segment of 3 s, two random observe guards and a grazing one (a pulse two
    /// crossings apart by about 1e-4 s, or a near miss by 1e-8): brute force with 1500
    /// samples, and 1000 more across the graze.
    #[test]
    fn exact_engine_finds_every_crossing_of_random_and_grazing_guards(
        a in matrix(),
        x0 in prop::array::uniform3(-1.0f64..1.0),
        r1 in row(),
        r2 in row(),
        r3 in row(),
        t_star in 0.3f64..2.7,
        pulse in any::<bool>(),
    ) {
        let mut sys = System { a, b: [0.0; 3], relay: false, rows: vec![[0.0; 4], r1, r2] };
        let z0 = lifted(&x0);
        let scale = ((sys.matrix(true) * t_star).exp() * z0).norm();
        prop_assume!(scale > 1e-3);
        // The curvature `c . M^2 z(t*)` at the graze decides: a pulse where the depth is of
        // the opposite sign (a dip below zero or a hump above it), a near miss otherwise.
        let m = sys.matrix(true);
        let curvature = |c: [f64; 4]| Vector4::from(c).dot(&(m * m * ((m * t_star).exp() * z0)));
        let curv0 = curvature(grazing(&sys, &z0, t_star, 0.0, r3));
        prop_assume!(curv0.abs() > 1e-2 * scale);
        let depth = if pulse { -1e-8 } else { 1e-8 } * scale * curv0.signum();
        let c = grazing(&sys, &z0, t_star, depth, r3);
        let curv = curvature(c);
        prop_assume!((curv * depth < 0.0) == pulse);
        sys.rows.push(c);
        let t_end = 3.0;
        let mut log = Log::default();
        let mut x = x0;
        Simulator::new(SolverConfig::default())
            .run_affine(&mut sys.clone(), 0.0, &mut x, &mut true, t_end, &mut log)
            .unwrap();
        check_against_brute_force(&sys, &log, t_end, 1500);
        // Across the graze: the pulse's two crossings are reported, a near miss has none.
        let half = 4.0 * (depth.abs() / curv.abs() * 2.0).sqrt();
        let near: Vec<f64> = log.events.iter().filter_map(|e| match e.1 {
            EventKind::Guard { guard: 3, .. } if (e.0 - t_star).abs() <= half => Some(e.0),
            _ => None,
        }).collect();
        prop_assert_eq!(near.len(), if pulse { 2 } else { 0 }, "{:?}", near);
        let fine = System { rows: vec![[0.0; 4], r1, r2, c], ..sys.clone() };
        let seg = Log { events: vec![(t_star - half, EventKind::Initial, {
            let z = (m * (t_star - half)).exp() * z0; vec![z[0], z[1], z[2]]
        }, true)] };
        let mut seg = seg;
        seg.events.extend(log.events.iter().filter(|e| (e.0 - t_star).abs() <= half).cloned());
        check_against_brute_force(&fine, &seg, t_star + half, 1000);
    }

    /// A relay switched by a random guard, with an observe guard: brute force segment by
    /// segment, and DP5 at rtol 1e-12 reports the same events within 1e-7 s.
    #[test]
    fn exact_engine_finds_every_switching_of_random_relays_and_agrees_with_dp5(
        a in matrix(),
        b in prop::array::uniform3(-2.0f64..2.0),
        x0 in prop::array::uniform3(-1.0f64..1.0),
        r0 in row(),
        r1 in row(),
    ) {
        let sys = System { a, b, relay: true, rows: vec![r0, r1] };
        let t_end = 4.0;
        let mut cfg = SolverConfig::with_tolerances(1e-12, 1e-12);
        cfg.zeno_max_jumps = 50;
        let mut exact = Log::default();
        let mut x = x0;
        let r = Simulator::new(cfg.clone())
            .run_affine(&mut sys.clone(), 0.0, &mut x, &mut true, t_end, &mut exact);
        prop_assume!(r.is_ok());
        check_against_brute_force(&sys, &exact, t_end, 1000);
        let mut dp5 = Log::default();
        let mut x = x0;
        let r = Simulator::new(cfg).run(&mut sys.clone(), 0.0, &mut x, &mut true, t_end, &mut dp5);
        prop_assume!(r.is_ok());
        // The same events up to the first sliding start or end: whether a jump starts a
        // sliding phase, and whether the state re-crosses where one ends (the field tangent
        // to the surface there), are decisions on rates near zero that rounding-level
        // differences of the state tip either way (the loop deciding them is shared; the
        // guard rates here are finite differences).
        let first_sliding = |l: &Log| l.events.iter()
            .find(|e| matches!(e.1, EventKind::SlidingStart { .. } | EventKind::SlidingEnd { .. }))
            .map_or(f64::INFINITY, |e| e.0);
        let cut = first_sliding(&exact).min(first_sliding(&dp5)) + 1e-7;
        let events = |l: &Log| {
            l.events.iter()
                .filter(|e| e.0 <= cut && !matches!(e.1, EventKind::SlidingStart { .. } | EventKind::SlidingEnd { .. }))
                .map(|e| (e.0, std::mem::discriminant(&e.1), match e.1 {
                EventKind::Guard { guard, .. } => guard, _ => usize::MAX })).collect::<Vec<_>>()
        };
        let (ea, eb) = (events(&exact), events(&dp5));
        prop_assert_eq!(ea.len(), eb.len(), "{:?}\nvs\n{:?}", ea, eb);
        for (p, q) in ea.iter().zip(&eb) {
            prop_assert_eq!(p.1, q.1);
            prop_assert_eq!(p.2, q.2);
            prop_assert!((p.0 - q.0).abs() <= 1e-7, "{:?} vs {:?}", p, q);
        }
    }
}
