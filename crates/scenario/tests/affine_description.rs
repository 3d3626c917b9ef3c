//! The closed loop's affine description against its DP5 flow and guards: for every scenario
//! file (and variants with the features no file uses: force limits, lag, noise, the
//! consistent law, proportional thrusters), at states, times and modes reached during a DP5
//! run, `flow(t, x, mode)[..q]` equals `(M z)[..q]` and every active guard equals the product
//! of its rows on `z = lift(t, x, mode)`, the quadratures' integrands `flow(..)[q..]` equal
//! the sums of their terms' products; the matrix, the guard rows and the integrand terms are
//! the same wherever the phase key is (so the engine may reuse them), the matrix and the guard
//! rows the same wherever the coarser matrix key is (so the engine may share them between
//! phases whose integrands differ), and within a mode the matrix of a sampled loop is the
//! same at every sample interval.

mod common;

use std::collections::{HashMap, HashSet};

use oosim_hybrid::{
    AffineModel, GuardRows, HybridModel, Observer, QuadratureTerm, Simulator, StepView,
};
use oosim_scenario::assemble::{ClosedLoop, ContactState, LoopMode};
use oosim_scenario::config::{ControllerConfig, ThrustLaw};
use oosim_scenario::Scenario;

/// Relative bound on each comparison, to the sum of the magnitudes of the terms of `M z` (or
/// of the guard's rows on `z`) plus [`FLOOR`].
const RTOL: f64 = 1e-12;
/// Floor of the scale (units of the compared quantity: m/s, m/s^2, N): a coefficient of `M`
/// that is analytically zero can be a rounding residual (the body's acceleration sums the two
/// manipulator rows, whose `xm/2` terms cancel to 1e-17 m/s^2), where the flow computes an
/// exact zero; 1e-12 of 1e-3 units is 1e-15 absolute.
const FLOOR: f64 = 1e-3;

#[derive(Default)]
struct Checker {
    checked: usize,
    worst: f64,
    failures: Vec<String>,
    /// Sampled loops: the matrix of each discrete state seen.
    matrices: HashMap<(bool, bool, [i8; 2], u64), Vec<f64>>,
    distinct_intervals: usize,
    /// What each phase key gave first: the matrix, the integrand terms, the guard rows.
    phases: HashMap<u128, Phase>,
    phase_repeats: usize,
    /// What each matrix key gave first (the matrix, the guard rows), and how often a matrix
    /// key was seen again under another phase key.
    matrix_keys: HashMap<u128, (u128, Phase)>,
    matrix_repeats: usize,
    /// Points where the integrand terms were checked.
    terms_checked: usize,
    /// The terms of every point written into the storage of the previous point's (the
    /// engine reuses it), and how often that storage had a different number of terms.
    reused: Vec<QuadratureTerm>,
    reuse_resized: usize,
    /// The matrix keys met in each discrete state the physics reads ([`Physics`]), and the
    /// phase keys met with each state and integrand branches: one key each, or the keys
    /// split phases that have the same matrix, rows and terms.
    matrix_keys_of: HashMap<Physics, HashSet<u128>>,
    phase_keys_of: HashMap<(Physics, [bool; 4]), HashSet<u128>>,
    /// Points where flipping both signs of a manipulator's power was checked.
    flips_checked: usize,
}

/// What the closed loop's matrix and guard rows read from a mode, written from its fields:
/// the valves' firing states, their commanded states where the valves have guards
/// (continuous control: the threshold), whether commands are held, the saturation branches,
/// the contact states and push branches, and the reference piece (its end corner).
type Physics = (
    [bool; 2],
    Option<[bool; 2]>,
    bool,
    [i8; 2],
    [ContactState; 2],
    [bool; 2],
    u64,
);

type Phase = (
    Vec<f64>,
    Option<Vec<QuadratureTerm>>,
    Vec<(usize, GuardRows)>,
);

impl Checker {
    fn check(&mut self, m: &ClosedLoop, t: f64, x: &[f64], mode: &LoopMode) {
        let n = m.augmented_dim();
        let q = m.quadrature_start();
        let mut z = vec![0.0; n];
        m.lift(t, x, mode, &mut z);
        assert_eq!(z[n - 1], 1.0, "the constant comes last");
        assert_eq!(
            &z[..q],
            &x[..q],
            "the plant state leads the augmented state"
        );
        let mut mat = vec![0.0; n * n];
        m.flow_matrix(t, mode, &mut mat);
        assert!(
            mat[(n - 1) * n..].iter().all(|&v| v == 0.0),
            "the constant's row is zero"
        );
        let mut dx = vec![0.0; m.dim()];
        m.flow(t, x, mode, &mut dx);
        for i in 0..q {
            let terms = (0..n).map(|j| mat[i * n + j] * z[j]);
            let (mz, scale) = terms.fold((0.0, 0.0), |(s, a), v| (s + v, a + v.abs()));
            self.compare(
                format!("{} t={t} flow[{i}]", m.plant_dim()),
                dx[i],
                mz,
                scale,
            );
        }
        let dot = |r: &[f64]| {
            r.iter()
                .zip(&z)
                .fold((0.0, 0.0), |(s, a), (c, v)| (s + c * v, a + (c * v).abs()))
        };
        let mut terms = Vec::new();
        let has_terms = m.quadrature_terms(t, mode, &mut terms);
        let before = self.reused.len();
        assert_eq!(m.quadrature_terms(t, mode, &mut self.reused), has_terms);
        if has_terms {
            self.reuse_resized += usize::from(before != terms.len());
            assert_eq!(self.reused, terms, "t={t}: terms written into used storage");
        }
        if has_terms {
            let mut sums = vec![(0.0, 0.0); m.dim() - q];
            for term in &terms {
                let ((a, sa), (b, sb)) = (dot(&term.factors[0]), dot(&term.factors[1]));
                sums[term.component].0 += a * b;
                sums[term.component].1 += sa * sb;
            }
            for (j, (v, scale)) in sums.into_iter().enumerate() {
                self.compare(format!("t={t} integrand {j}"), dx[q + j], v, scale);
            }
            self.terms_checked += 1;
        }
        let mut all_rows = Vec::new();
        let mut rows = GuardRows::new(n);
        for i in 0..m.guard_count() {
            if m.guard_spec(i, mode).is_none() {
                continue;
            }
            m.guard_rows(i, t, mode, &mut rows);
            all_rows.push((i, rows.clone()));
            let (v1, s1) = dot(&rows.rows[0]);
            let (value, scale) = if rows.factors == 2 {
                let (v2, s2) = dot(&rows.rows[1]);
                (v1 * v2, s1 * s2.max(v2.abs()) + s2 * v1.abs())
            } else {
                (v1, s1)
            };
            let g = m.guard(i, t, x, mode);
            let band = m.guard_band(i);
            if g == 0.0 && value.abs() <= band {
                continue;
            }
            self.compare(
                format!("t={t} guard {}", m.guard_id(i).name()),
                g,
                value,
                scale,
            );
        }
        let phase: Phase = (mat.clone(), has_terms.then_some(terms), all_rows);
        let key = m
            .phase_key(t, mode)
            .expect("the closed loop keys its phases");
        let mkey = m
            .matrix_key(t, mode)
            .expect("the closed loop keys its matrices");
        match self.matrix_keys.get(&mkey) {
            Some((first_key, prev)) => {
                assert!(
                    prev.0 == phase.0,
                    "t={t}: the matrix differs under one matrix key"
                );
                for (i, r) in &phase.2 {
                    if let Some((_, p)) = prev.2.iter().find(|(j, _)| j == i) {
                        assert!(
                            p == r,
                            "t={t}: guard {i}'s rows differ under one matrix key"
                        );
                    }
                }
                if *first_key != key {
                    self.matrix_repeats += 1;
                }
            }
            None => {
                self.matrix_keys.insert(mkey, (key, phase.clone()));
            }
        }
        match self.phases.get(&key) {
            Some(prev) => {
                assert!(
                    prev.0 == phase.0,
                    "t={t}: the matrix differs under one phase key"
                );
                assert!(
                    prev.1 == phase.1,
                    "t={t}: the integrand terms differ under one phase key"
                );
                // Guards active in both (the active set follows the mode).
                for (i, r) in &phase.2 {
                    if let Some((_, p)) = prev.2.iter().find(|(j, _)| j == i) {
                        assert!(p == r, "t={t}: guard {i}'s rows differ under one phase key");
                    }
                }
                self.phase_repeats += 1;
            }
            None => {
                self.phases.insert(key, phase);
            }
        }
        let physics: Physics = (
            mode.thrusters.each_ref().map(|v| v.is_firing()),
            (m.sample_period() == 0.0)
                .then(|| mode.thrusters.each_ref().map(|v| v.is_commanded_on())),
            mode.held.is_some(),
            mode.saturation,
            mode.contact,
            mode.pressing,
            mode.segment_end.to_bits(),
        );
        let branches = [
            mode.velocity_positive[0],
            mode.velocity_positive[1],
            mode.power_positive(0),
            mode.power_positive(1),
        ];
        assert_eq!(
            m.phase_keys(t, mode),
            Some((key, Some(mkey))),
            "t={t}: the two keys in one call differ from each alone"
        );
        self.matrix_keys_of.entry(physics).or_default().insert(mkey);
        let keys = self.phase_keys_of.entry((physics, branches)).or_default();
        keys.insert(key);
        // Both signs of a manipulator's power flipped: the same power branch, so the same
        // phase key, and the numeric flow integrates the same (the terms read the signs only
        // through the branch).
        for k in 0..2 {
            let mut flipped = mode.clone();
            flipped.force_positive[k] = !mode.force_positive[k];
            flipped.relative_velocity_positive[k] = !mode.relative_velocity_positive[k];
            assert_eq!(
                m.phase_key(t, &flipped),
                Some(key),
                "t={t}: flipping both signs of power {k} changes the phase key"
            );
            let mut df = vec![0.0; m.dim()];
            m.flow(t, x, &flipped, &mut df);
            assert_eq!(
                df, dx,
                "t={t}: flipping both signs of power {k} changes the flow"
            );
            self.flips_checked += 1;
        }
        if m.sample_period() > 0.0 {
            let key = (
                mode.thrusters[0].is_firing(),
                mode.thrusters[1].is_firing(),
                mode.saturation,
                mode.segment_end.to_bits(),
            );
            match self.matrices.get(&key) {
                Some(prev) => {
                    assert_eq!(
                        prev, &mat,
                        "t={t}: the matrix of a mode changes with the sample"
                    );
                    self.distinct_intervals += 1;
                }
                None => {
                    self.matrices.insert(key, mat);
                }
            }
        }
        self.checked += 1;
    }

    fn compare(&mut self, what: String, a: f64, b: f64, scale: f64) {
        let scale = scale + FLOOR;
        let err = (a - b).abs() / scale;
        self.worst = self.worst.max(err);
        if err > RTOL && self.failures.len() < 10 {
            self.failures
                .push(format!("{what}: {a:e} vs {b:e} (scale {scale:e})"));
        }
    }
}

/// Checks at each step's end and at two interior points of its dense output (not while
/// sliding: the flow there is the integrator's Filippov combination, no mode's).
struct Probe(Checker);

impl Observer<ClosedLoop> for Probe {
    fn wants_steps(&self) -> bool {
        true
    }
    fn on_step(&mut self, step: &StepView<'_, ClosedLoop>) {
        if step.sliding().is_some() {
            return;
        }
        let m = step.model();
        let mut x = vec![0.0; m.dim()];
        for f in [0.3, 0.77, 1.0] {
            let t = step.t0() + f * (step.t1() - step.t0());
            step.state_at(t, &mut x);
            self.0.check(m, t, &x, step.mode());
        }
    }
}

fn run(s: &Scenario, label: &str, proportional: bool) -> Checker {
    let (model, mut x, mut mode) = ClosedLoop::from_scenario(s, 0).expect("assembles");
    let mut model = if proportional {
        model.with_proportional_thrusters()
    } else {
        model
    };
    assert!(
        model.affine().is_ok(),
        "{label}: every loop assembled today is affine"
    );
    let mut sim = Simulator::new(s.to_solver_config());
    let mut probe = Probe(Checker::default());
    let end = s.duration.min(40.0);
    sim.run(&mut model, 0.0, &mut x, &mut mode, end, &mut probe)
        .unwrap_or_else(|e| panic!("{label}: {e}"));
    let c = probe.0;
    assert!(c.checked > 20, "{label}: only {} points", c.checked);
    assert!(c.failures.is_empty(), "{label}: {:#?}", c.failures);
    assert!(c.phase_repeats > 0, "{label}: no phase key seen twice");
    assert!(c.flips_checked > 0, "{label}: no power flip checked");
    for (physics, keys) in &c.matrix_keys_of {
        assert_eq!(
            keys.len(),
            1,
            "{label}: {physics:?} has matrix keys {keys:x?}"
        );
    }
    for (state, keys) in &c.phase_keys_of {
        assert_eq!(keys.len(), 1, "{label}: {state:?} has phase keys {keys:x?}");
    }
    assert_eq!(
        c.terms_checked > 0,
        !proportional,
        "{label}: integrand terms exactly where the thrusters are on-off"
    );
    eprintln!(
        "{label}: {} points, worst relative {:.1e}",
        c.checked, c.worst
    );
    c
}

fn load(path: &std::path::Path) -> Scenario {
    Scenario::from_path(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .scenario
}

#[test]
fn every_scenario_file_flow_and_guards_match_the_affine_rows() {
    let files = common::scenario_files();
    assert!(files.len() >= 10);
    let (mut matrix_repeats, mut reuse_resized) = (0, 0);
    for path in files {
        let s = load(&path);
        let c = run(&s, &path.display().to_string(), false);
        matrix_repeats += c.matrix_repeats;
        reuse_resized += c.reuse_resized;
        if s.controller.sample_period() > 0.0 {
            assert!(
                c.distinct_intervals > 10,
                "{}: the cache key never repeats",
                path.display()
            );
        }
    }
    assert!(
        matrix_repeats > 0,
        "no matrix key seen under two phase keys: the sharing is never checked"
    );
    assert!(
        reuse_resized > 0,
        "the terms' storage never changed length: its reuse is checked only in place"
    );
}

/// The features no scenario file uses, on the paper trapezoid and the sampled example.
#[test]
fn variants_force_limits_lag_noise_laws_and_proportional_thrusters_match_the_affine_rows() {
    let root = common::workspace_root();
    let base = load(&root.join("scenarios/paper/fig05_06_trapezoid.toml"));
    let sampled = load(&root.join("scenarios/examples/sampled_backstepping.toml"));
    let mut variants: Vec<(String, Scenario, bool)> = Vec::new();
    for (name, s) in [("continuous", base.clone()), ("sampled", sampled.clone())] {
        let mut v = s.clone();
        if let ControllerConfig::Backstepping(c) = &mut v.controller {
            c.manipulator_force_limit = Some(60.0);
            c.manipulator_efficiency = [0.9, 1.0];
            c.mass_errors = [0.1, -0.05, 0.08];
            c.thrust_law = ThrustLaw::Consistent;
        }
        v.thrusters.lag = [0.02, 0.05];
        v.thrusters.hysteresis = 2.0;
        v.thrusters.min_on_time = 0.05;
        variants.push((format!("{name}, limits, lag, consistent"), v, false));
        variants.push((format!("{name}, proportional thrusters"), s.clone(), true));
    }
    let mut noisy = sampled;
    noisy.sensor.velocity_noise_variance = 1e-6;
    variants.push(("sampled, velocity noise".into(), noisy, false));
    for (label, s, proportional) in variants {
        run(&s, &label, proportional);
    }
}
