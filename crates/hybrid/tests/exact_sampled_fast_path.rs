//! The exact engine's sampled fast path against its general path, on random sampled affine
//! relay systems: a held input updated at every sample (100 Hz), a relay switched by a
//! guard, a quadrature of products of affine forms, random observe guards and guards built on
//! purpose near a touch inside a sample, one of which crosses twice within the sample (found). With the fast path on and off, the
//! events are the same (kinds, times and plant states bit for bit: the fast path changes no
//! propagation, only how root-free chunks are certified and integrated), the quadrature
//! agrees to rounding, and the fast path is really taken.

mod common;

use nalgebra::{Matrix5, Vector5};
use oosim_hybrid::exact::ExactSettings;
use oosim_hybrid::{
    AffineModel, Direction, EventKind, EventRecord, GuardKind, GuardRows, GuardSpec, HybridModel,
    Jump, JumpAction, Observer, QuadratureTerm, Simulator, SolverConfig, Stats,
};
use proptest::prelude::*;

/// Sample period (s).
const H: f64 = 0.01;

/// `x' = A x + b w + r u` on three states, `w` held from the last sample (`w = -k x0`),
/// `u = +-1` switched by guard 0; `x[3] = int (x0^2 + w x1)`; observe guards `c . z` on
/// `z = [x0, x1, x2, w, 1]`.
#[derive(Debug, Clone)]
struct Sampled {
    a: [[f64; 3]; 3],
    b: [f64; 3],
    r: [f64; 3],
    k: f64,
    rows: Vec<[f64; 5]>,
}

/// Relay state, held input, index of the next sample.
type Mode = (bool, f64, u64);

impl Sampled {
    fn matrix(&self, u: bool) -> Matrix5<f64> {
        let mut m = Matrix5::zeros();
        let s = if u { 1.0 } else { -1.0 };
        for i in 0..3 {
            for j in 0..3 {
                m[(i, j)] = self.a[i][j];
            }
            m[(i, 3)] = self.b[i];
            m[(i, 4)] = s * self.r[i];
        }
        m
    }
    fn z(x: &[f64], mode: &Mode) -> Vector5<f64> {
        Vector5::new(x[0], x[1], x[2], mode.1, 1.0)
    }
}

impl HybridModel for Sampled {
    type Mode = Mode;
    fn dim(&self) -> usize {
        4
    }
    fn quadrature_start(&self) -> usize {
        3
    }
    fn flow(&self, _t: f64, x: &[f64], mode: &Mode, dx: &mut [f64]) {
        let dz = self.matrix(mode.0) * Self::z(x, mode);
        dx[..3].copy_from_slice(&dz.as_slice()[..3]);
        dx[3] = x[0] * x[0] + mode.1 * x[1];
    }
    fn guard_count(&self) -> usize {
        self.rows.len()
    }
    fn guard_spec(&self, i: usize, _mode: &Mode) -> Option<GuardSpec> {
        Some(match i {
            0 => GuardSpec::new("relay", Direction::Either, GuardKind::Jump),
            _ => GuardSpec::new("observe", Direction::Either, GuardKind::Observe),
        })
    }
    fn guard(&self, i: usize, _t: f64, x: &[f64], mode: &Mode) -> f64 {
        let z = Self::z(x, mode);
        (0..5).map(|j| self.rows[i][j] * z[j]).sum()
    }
    fn jump(&mut self, cause: Jump, _t: f64, x: &mut [f64], mode: &mut Mode) -> JumpAction {
        match cause {
            Jump::Initial => {
                mode.0 = self.guard(0, 0.0, x, mode) >= 0.0;
                mode.2 = 1;
            }
            Jump::Guard(0) => mode.0 = !mode.0,
            Jump::Time => {
                mode.1 = -self.k * x[0];
                mode.2 += 1;
            }
            _ => {}
        }
        JumpAction::Continue
    }
    fn next_time_event(&self, _t: f64, mode: &Mode) -> Option<f64> {
        Some(mode.2 as f64 * H)
    }
}

impl AffineModel for Sampled {
    fn augmented_dim(&self) -> usize {
        5
    }
    fn lift(&self, _t: f64, x: &[f64], mode: &Mode, z: &mut [f64]) {
        z.copy_from_slice(Self::z(x, mode).as_slice());
    }
    fn flow_matrix(&self, _t: f64, mode: &Mode, m: &mut [f64]) {
        let mm = self.matrix(mode.0);
        for i in 0..5 {
            for j in 0..5 {
                m[i * 5 + j] = mm[(i, j)];
            }
        }
    }
    fn guard_rows(&self, i: usize, _t: f64, _mode: &Mode, out: &mut GuardRows) {
        out.factors = 1;
        out.rows[0].copy_from_slice(&self.rows[i]);
    }
    fn phase_key(&self, _t: f64, mode: &Mode) -> Option<u128> {
        Some(u128::from(mode.0))
    }
    fn quadrature_terms(&self, _t: f64, _mode: &Mode, out: &mut Vec<QuadratureTerm>) -> bool {
        let unit = |i: usize| {
            (0..5)
                .map(|j| f64::from(u8::from(i == j)))
                .collect::<Vec<_>>()
        };
        out.clear();
        out.push(QuadratureTerm {
            component: 0,
            factors: [unit(0), unit(0)],
        });
        out.push(QuadratureTerm {
            component: 0,
            factors: [unit(3), unit(1)],
        });
        true
    }
}

/// Every event (time, kind, state after) and the augmented state at each sample.
#[derive(Debug, Default)]
struct Log {
    events: Vec<(f64, EventKind, Vec<f64>)>,
    samples: Vec<(f64, Vector5<f64>, bool)>,
}

impl Observer<Sampled> for Log {
    fn wants_steps(&self) -> bool {
        false
    }
    fn on_event(&mut self, e: &EventRecord<'_, Sampled>) {
        self.events.push((e.t, e.kind, e.x_after.to_vec()));
        if e.kind == EventKind::Time {
            let m = e.mode_after;
            self.samples.push((e.t, Sampled::z(e.x_after, m), m.0));
        }
    }
}

fn run(sys: &Sampled, x0: [f64; 3], fast: bool, t_end: f64) -> (Log, Stats) {
    let mut log = Log::default();
    let stats = run_with(sys, x0, fast, t_end, &mut log);
    (log, stats)
}

/// A run of `sys` from `x0` to `t_end` with or without the fast path, seen by `obs`.
fn run_with<O: Observer<Sampled>>(
    sys: &Sampled,
    x0: [f64; 3],
    fast: bool,
    t_end: f64,
    obs: &mut O,
) -> Stats {
    let mut sim = Simulator::new(SolverConfig::default());
    sim.set_exact_settings(ExactSettings {
        sampled_fast_path: fast,
    });
    let mut model = sys.clone();
    let mut x = [x0[0], x0[1], x0[2], 0.0];
    let mut mode = (false, 0.0, 1);
    sim.run_affine(&mut model, 0.0, &mut x, &mut mode, t_end, obs)
        .expect("runs");
    sim.stats()
}

/// A row `c` with `c . z(t*) = depth` and `c . z'(t*) = 0` at `t* = t_k + frac H` after the
/// sample `(t_k, z_k, u)`: the guard touches `depth` there (crosses twice within the sample
/// for a small negative depth, just misses for a positive one).
fn grazing(sys: &Sampled, (z_k, u): (&Vector5<f64>, bool), frac: f64, depth: f64) -> [f64; 5] {
    let m = sys.matrix(u);
    let w1 = (m * (frac * H)).exp() * z_k;
    let w2 = m * w1;
    let c = Vector5::new(0.3, -0.7, 0.2, 0.1, 0.0);
    let (a11, a12, a22) = (w1.dot(&w1), w1.dot(&w2), w2.dot(&w2));
    let (r1, r2) = (depth - c.dot(&w1), -c.dot(&w2));
    let det = a11 * a22 - a12 * a12;
    let g = c + w1 * ((r1 * a22 - r2 * a12) / det) + w2 * ((a11 * r2 - a12 * r1) / det);
    [g[0], g[1], g[2], g[3], g[4]]
}

/// The random flows of these properties: [`common::shifted_matrix`] with shifts below 0.3.
fn matrix() -> impl Strategy<Value = [[f64; 3]; 3]> {
    common::shifted_matrix(0.3)
}

/// A guard row on `z` whose constant term is at least 0.2 in magnitude (a guard that is not
/// identically zero near the origin, where no bound can exclude a root).
fn row() -> impl Strategy<Value = [f64; 5]> {
    (
        prop::array::uniform4(-1.0f64..1.0),
        0.2f64..1.0,
        any::<bool>(),
    )
        .prop_map(|(c, k, neg)| [c[0], c[1], c[2], c[3], if neg { -k } else { k }])
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn the_fast_path_gives_the_general_paths_events(
        a in matrix(),
        b in prop::array::uniform3(-1.0f64..1.0),
        r in prop::array::uniform3(-0.5f64..0.5),
        k in 0.0f64..2.0,
        relay in row(),
        observe in row(),
        x0 in prop::array::uniform3(-1.0f64..1.0),
        graze in (5usize..150, 0.1f64..0.9, -1e-6f64..1e-6),
    ) {
        let t_end = 2.0;
        let mut sys = Sampled { a, b, r, k, rows: vec![relay, observe] };
        // Grazing guards placed inside a sample of the run without them (a touch of depth
        // `d`, and one crossing twice 2 sqrt(|d| / g'') apart).
        let (probe, _) = run(&sys, x0, false, t_end);
        let (s, frac, depth) = graze;
        let s = s.min(probe.samples.len() - 1);
        let (t_k, z_k, u) = &probe.samples[s];
        sys.rows.push(grazing(&sys, (z_k, *u), frac, depth));
        // A touch from below (guard 3): `-delta` at t* with a positive curvature crosses
        // twice, `2 sqrt(2 delta / g'')` apart.
        let delta = depth.abs() + 1e-9;
        let m = sys.matrix(*u);
        let w = (m * (frac * H)).exp() * z_k;
        let curv = |r: [f64; 5]| Vector5::from(r).dot(&(m * m * w));
        let below = grazing(&sys, (z_k, *u), frac, -delta);
        let twice_row = if curv(below) > 0.0 {
            below
        } else {
            grazing(&sys, (z_k, *u), frac, delta).map(|c| -c)
        };
        sys.rows.push(twice_row);
        let half_gap = (2.0 * delta / curv(twice_row)).sqrt();
        let inside = half_gap < 0.5 * frac.min(1.0 - frac) * H;
        let relay_quiet = !probe.events.iter().any(|e| {
            matches!(e.1, EventKind::Guard { guard: 0, .. }) && e.0 > *t_k && e.0 <= t_k + H
        });
        let (slow, slow_stats) = run(&sys, x0, false, t_end);
        let (fast, fast_stats) = run(&sys, x0, true, t_end);
        prop_assert_eq!(slow_stats.sampled_chunks, 0);
        prop_assert!(
            fast_stats.sampled_chunks > 0,
            "the fast path was taken: {:?}", fast_stats
        );
        prop_assert_eq!(slow.events.len(), fast.events.len());
        for (e, f) in slow.events.iter().zip(&fast.events) {
            prop_assert_eq!((e.0, e.1), (f.0, f.1));
            prop_assert_eq!(&e.2[..3], &f.2[..3]);
            let q = (e.2[3] - f.2[3]).abs();
            prop_assert!(q <= 1e-12 * e.2[3].abs().max(1e-12), "{} vs {}", e.2[3], f.2[3]);
        }
        // The guard crossing twice inside one sample is found (both paths, being equal).
        if inside && relay_quiet && s + 1 < probe.samples.len() {
            let found = fast
                .events
                .iter()
                .filter(|e| matches!(e.1, EventKind::Guard { guard: 3, .. }))
                .filter(|e| e.0 > *t_k && e.0 < t_k + H)
                .count();
            prop_assert!(found >= 2, "{found} crossings of the double-crossing guard");
        }
    }
}

/// Checks every step's monotonicity certificate
/// ([`oosim_hybrid::ContinuousExtension::head_ends_if_root_free`]) of each plant component
/// against a dense scan of the step's extension: a certified component has no zero and no
/// sign change at any of [`DENSE`] points, and the certificate's ends are `eval_head`'s to
/// rounding.
#[derive(Debug, Default)]
struct Certificates {
    certified: usize,
    refused: usize,
    wrong: Vec<String>,
}

/// Points of the dense scan per step.
const DENSE: usize = 400;

impl Observer<Sampled> for Certificates {
    fn on_step(&mut self, step: &oosim_hybrid::StepView<'_, Sampled>) {
        let (t0, t1) = (step.t0(), step.t1());
        let dense = step.dense();
        for rate in 0..3 {
            let mut ends = [0.0; 6];
            if !dense.head_ends_if_root_free(t0, t1, rate, &mut ends) {
                self.refused += 1;
                continue;
            }
            self.certified += 1;
            let (mut a, mut b) = ([0.0; 3], [0.0; 3]);
            dense.eval_head(t0, &mut a);
            dense.eval_head(t1, &mut b);
            // The fast path's end is the propagated state, the expansion's to rounding.
            let off = |u: f64, v: f64| (u - v).abs() > 1e-13 * u.abs().max(1.0);
            if (0..3).any(|i| off(ends[i], a[i]) || off(ends[3 + i], b[i])) {
                self.wrong
                    .push(format!("ends at [{t0}, {t1}]: {ends:?} vs {a:?} {b:?}"));
            }
            let sign = ends[rate].signum();
            let mut x = [0.0; 3];
            for k in 0..=DENSE {
                let t = t0 + (t1 - t0) * k as f64 / DENSE as f64;
                dense.eval_head(t, &mut x);
                if x[rate] == 0.0 || x[rate].signum() != sign {
                    self.wrong
                        .push(format!("component {rate} is {} at {t}", x[rate]));
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// The certificate never claims a sign that a dense scan contradicts, on the fast path's
    /// chunks and on the general path's, and it certifies steps on both.
    #[test]
    fn the_monotonicity_certificate_holds_against_a_dense_scan(
        a in matrix(),
        b in prop::array::uniform3(-1.0f64..1.0),
        r in prop::array::uniform3(-0.5f64..0.5),
        k in 0.0f64..2.0,
        relay in row(),
        x0 in prop::array::uniform3(-1.0f64..1.0),
    ) {
        let sys = Sampled { a, b, r, k, rows: vec![relay] };
        for fast in [true, false] {
            let mut check = Certificates::default();
            run_with(&sys, x0, fast, 1.0, &mut check);
            prop_assert!(check.wrong.is_empty(), "fast {}: {:?}", fast, &check.wrong[..check.wrong.len().min(5)]);
            prop_assert!(check.certified > 0, "fast {}: nothing certified ({} refused)", fast, check.refused);
        }
    }
}

/// Built on purpose: `x0 = 0.5 - A cos(t - t*)` (an oscillator about 0.5, the relay never
/// switching) dips through zero and back within one sample around `t* = 1.005 s` for
/// `A = 0.5 + 1e-6` (crossings `2 sqrt(2e-6 / A)`, about 5.7 ms, apart, both ends of the
/// sample positive): the step is not certified there, on either path, and many others are.
#[test]
fn a_component_dipping_through_zero_inside_a_sample_is_not_certified() {
    let t_star = 1.005;
    for amp in [0.5 + 1e-6, 0.5 - 1e-6] {
        let sys = Sampled {
            a: [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 0.0]],
            b: [0.0; 3],
            r: [0.0, 0.5, 0.0],
            k: 0.0,
            rows: vec![[0.0, 0.0, 0.0, 0.0, 1.0]],
        };
        let x0 = [0.5 - amp * f64::cos(t_star), -amp * f64::sin(t_star), 0.3];
        for fast in [true, false] {
            let mut check = Certificates::default();
            run_with(&sys, x0, fast, 1.5, &mut check);
            assert!(
                check.wrong.is_empty(),
                "A {amp}, fast {fast}: {:?}",
                check.wrong
            );
            assert!(check.certified > 100, "A {amp}, fast {fast}: {check:?}");
        }
    }
}
