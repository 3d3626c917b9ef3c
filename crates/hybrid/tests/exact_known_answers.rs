//! The exact engine ([`Simulator::run_affine`]) on the known-answer models, against their
//! closed forms, and side by side with the DP5 engine on the same models.

mod common;

use common::bouncing_ball::BallRun;
use common::thermostat::{ThermostatRun, PERIODS};
use common::{ulps, Engine, Recorder};
use oosim_hybrid::known::{BouncingBall, EventLog, Oscillator, SlidingBlock, Thermostat};
use oosim_hybrid::{EndReason, EventKind, Simulator, SolverConfig};

#[test]
fn exact_thermostat_switchings_match_the_closed_form_over_1000_periods() {
    // Brackets refined to adjacent floats: each switching is then at most an ulp of t past
    // its root (the default 1e-15 t is ten ulps at t = 1000 s, and that delay accumulates
    // over the 2000 switchings as a phase lag).
    let cfg = SolverConfig {
        event_rtol: 1e-17,
        ..SolverConfig::default()
    };
    let run = ThermostatRun::new(Engine::Exact, cfg);
    let (offs, ons) = (&run.offs, &run.ons);
    let p = run.th.period();
    // Each switching lands on the first float at or past its root, so it is late by at most
    // an ulp of t, and the lag of the limit cycle's phase is the sum of those ulps (2e-10 s
    // by t = 1100 s): the bound allowed is twice that sum.
    let mut lag = 0.0;
    for k in 0..PERIODS {
        let (off, on_t) = run.closed_form(k);
        lag += ulps(off, 2.0);
        assert!(
            (offs[k] - off).abs() <= lag + ulps(off, 4.0),
            "off {k}: {} vs {off}",
            offs[k]
        );
        lag += ulps(on_t, 2.0);
        assert!(
            (ons[k] - on_t).abs() <= lag + ulps(on_t, 4.0),
            "on {k}: {} vs {on_t}",
            ons[k]
        );
    }
    // Every period on its own: within a few ulps of t of the closed form.
    for w in offs.windows(2).chain(ons.windows(2)) {
        let err = ((w[1] - w[0]) - p).abs();
        assert!(
            err <= ulps(w[1], 6.0),
            "period {} vs {p}: {err:e}",
            w[1] - w[0]
        );
    }
    // On the threshold to within the guard's rate times the ulp of t the event is late by.
    for (t, xb, _, level, rate) in run.on_thresholds() {
        let bound = rate * ulps(t, 2.0) + 1e-15;
        assert!((xb[0] - level).abs() <= bound, "x = {} at {t}", xb[0]);
    }
    let stats = run.out.stats;
    assert!(
        stats.expm_computations > 0 && stats.segments >= 2000,
        "{stats:?}"
    );
    assert_eq!(stats.unresolved_touches, 0, "every interval certified");
}

#[test]
fn exact_bouncing_ball_impacts_match_the_closed_form_and_it_stops_as_zeno() {
    let run = BallRun::new(Engine::Exact, SolverConfig::default());
    // Each impact is at most one event tolerance (1e-15 t) late, and the reset carries the lag
    // into the next flight amplified by 1 + 2e: a few 1e-14 s per impact.
    run.assert_impacts_within(2e-13);
    run.assert_zeno_at_the_accumulation();
    assert!(run.lowest() >= -1e-12, "x = {:e} m", run.lowest());
}

#[test]
fn exact_oscillator_has_2000_crossings_at_half_odd_multiples_of_pi() {
    let mut x = [1.0, 0.0];
    let mut log = EventLog::default();
    let t_end = 2000.0 * std::f64::consts::PI;
    Simulator::new(SolverConfig::default())
        .run_affine(&mut Oscillator, 0.0, &mut x, &mut (), t_end, &mut log)
        .unwrap();
    let t = log.times_of("zero");
    assert_eq!(t.len(), 2000, "none missed or doubled");
    for (k, &tk) in t.iter().enumerate() {
        let exact = Oscillator::crossing(k);
        // Chained chunks accumulate a few ulps of rotation per radian.
        assert!(
            (tk - exact).abs() <= ulps(exact, 64.0),
            "crossing {k}: {tk} vs {exact}"
        );
    }
    assert!((x[0] - 1.0).abs() < 1e-12 && x[1].abs() < 1e-12, "{x:?}");
}

#[test]
fn exact_sliding_block_reaches_the_surface_at_2_and_slides_with_fraction_075() {
    let mut block = SlidingBlock::default();
    let (mut x, mut positive) = ([1.0], true);
    let mut rec = Recorder::with_samples(4);
    let out = Simulator::new(SolverConfig::default())
        .run_affine(&mut block, 0.0, &mut x, &mut positive, 5.0, &mut rec)
        .unwrap();
    assert_eq!(out.reason, EndReason::ReachedEnd);
    let hit = rec.guard_times("sign");
    assert_eq!(hit.len(), 1, "{:?}", rec.events);
    assert!(
        (hit[0] - block.arrival(1.0)).abs() <= ulps(2.0, 2.0),
        "{}",
        hit[0]
    );
    let start = rec.sliding_start();
    assert!((start.0 - 2.0).abs() <= ulps(2.0, 2.0));
    assert!(
        (start.1 - block.fraction()).abs() <= 1e-15,
        "fraction {}",
        start.1
    );
    for (t, xs) in rec.points.iter().filter(|p| p.0 > 2.0 + 1e-12) {
        assert!(xs[0].abs() <= 1e-15, "x = {:e} at t = {t}", xs[0]);
    }
    assert!(x[0].abs() <= 1e-15);
}

/// The guard events of a run as `(name, t)`.
fn guard_events(log: &EventLog) -> Vec<(String, f64)> {
    log.events
        .iter()
        .filter_map(|(t, k)| match k {
            EventKind::Guard { name, .. } => Some((name.to_string(), *t)),
            EventKind::SlidingStart { name, .. } => Some((format!("start {name}"), *t)),
            EventKind::SlidingEnd { name, .. } => Some((format!("end {name}"), *t)),
            _ => None,
        })
        .collect()
}

/// DP5 at rtol 1e-12 and the exact engine give the same event sequence, times within DP5's
/// error.
fn agree<M: oosim_hybrid::AffineModel + Clone>(
    model: &M,
    x0: &[f64],
    mode0: M::Mode,
    t_end: f64,
    tol: f64,
) {
    let cfg = SolverConfig::with_tolerances(1e-12, 1e-12);
    let (mut a, mut b) = (EventLog::default(), EventLog::default());
    let (mut xa, mut xb) = (x0.to_vec(), x0.to_vec());
    let (mut ma, mut mb) = (mode0.clone(), mode0);
    let ra =
        Simulator::new(cfg.clone()).run(&mut model.clone(), 0.0, &mut xa, &mut ma, t_end, &mut a);
    let rb =
        Simulator::new(cfg).run_affine(&mut model.clone(), 0.0, &mut xb, &mut mb, t_end, &mut b);
    assert_eq!(ra.is_ok(), rb.is_ok(), "{ra:?} vs {rb:?}");
    let (ea, eb) = (guard_events(&a), guard_events(&b));
    assert_eq!(ea.len(), eb.len(), "{ea:?}\nvs\n{eb:?}");
    for (p, q) in ea.iter().zip(&eb) {
        assert_eq!(p.0, q.0);
        assert!((p.1 - q.1).abs() <= tol * p.1.max(1.0), "{p:?} vs {q:?}");
    }
}

#[test]
fn dp5_and_exact_agree_on_the_known_models() {
    agree(&Thermostat::default(), &[0.75], true, 50.0, 1e-9);
    agree(&Oscillator, &[1.0, 0.0], (), 50.0, 1e-9);
    agree(&SlidingBlock::default(), &[1.0], true, 5.0, 1e-9);
    // The ball up to t = 12 s (before the accumulation at 13.3 s).
    agree(&BouncingBall::default(), &[10.0, 0.0], (), 12.0, 1e-8);
}

/// `x'' = -x` from `x = 1` with two quadratures: `int x^2 dt` (smooth) and `int |x| dt`,
/// whose branch is switched at the zeros of `x` by a quadrature-kink guard.
#[derive(Debug, Clone, Copy)]
struct KinkedOscillator;

impl oosim_hybrid::HybridModel for KinkedOscillator {
    type Mode = bool;
    fn dim(&self) -> usize {
        4
    }
    fn quadrature_start(&self) -> usize {
        2
    }
    fn flow(&self, _t: f64, x: &[f64], positive: &bool, dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -x[0];
        dx[2] = x[0] * x[0];
        dx[3] = if *positive { x[0] } else { -x[0] };
    }
    fn guard_count(&self) -> usize {
        1
    }
    fn guard_spec(&self, _i: usize, _p: &bool) -> Option<oosim_hybrid::GuardSpec> {
        Some(oosim_hybrid::GuardSpec::new(
            "sign",
            oosim_hybrid::Direction::Either,
            oosim_hybrid::GuardKind::QuadratureKink,
        ))
    }
    fn guard(&self, _i: usize, _t: f64, x: &[f64], _p: &bool) -> f64 {
        x[0]
    }
    fn jump(
        &mut self,
        cause: oosim_hybrid::Jump,
        _t: f64,
        x: &mut [f64],
        positive: &mut bool,
    ) -> oosim_hybrid::JumpAction {
        match cause {
            oosim_hybrid::Jump::Initial => *positive = x[0] >= 0.0,
            oosim_hybrid::Jump::Guard(_) => *positive = !*positive,
            oosim_hybrid::Jump::Time => {}
        }
        oosim_hybrid::JumpAction::Continue
    }
}

impl oosim_hybrid::AffineModel for KinkedOscillator {
    fn augmented_dim(&self) -> usize {
        3
    }
    fn lift(&self, _t: f64, x: &[f64], _p: &bool, z: &mut [f64]) {
        z[..2].copy_from_slice(&x[..2]);
        z[2] = 1.0;
    }
    fn flow_matrix(&self, _t: f64, _p: &bool, m: &mut [f64]) {
        m.fill(0.0);
        m[1] = 1.0;
        m[3] = -1.0;
    }
    fn guard_rows(&self, _i: usize, _t: f64, _p: &bool, out: &mut oosim_hybrid::GuardRows) {
        out.factors = 1;
        out.rows[0].copy_from_slice(&[1.0, 0.0, 0.0]);
    }
}

#[test]
fn exact_quadratures_match_the_closed_forms_across_kinks() {
    // 0 .. 20 pi + 1: int cos^2 = T/2 + sin(2T)/4, int |cos| = 40 + sin(1) (20 pi + 1 is
    // inside a positive half-wave).
    let t_end = 20.0 * std::f64::consts::PI + 1.0;
    let mut x = [1.0, 0.0, 0.0, 0.0];
    let mut log = EventLog::default();
    Simulator::new(SolverConfig::default())
        .run_affine(
            &mut KinkedOscillator,
            0.0,
            &mut x,
            &mut true,
            t_end,
            &mut log,
        )
        .unwrap();
    assert_eq!(log.times_of("sign").len(), 20, "every kink located");
    let sq = t_end / 2.0 + (2.0 * t_end).sin() / 4.0;
    let abs = 40.0 + 1f64.sin();
    assert!(
        ((x[2] - sq) / sq).abs() <= 1e-14,
        "int x^2: {} vs {sq}",
        x[2]
    );
    assert!(
        ((x[3] - abs) / abs).abs() <= 1e-14,
        "int |x|: {} vs {abs}",
        x[3]
    );
}
