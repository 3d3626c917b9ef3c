//! The integrator's known answers, each against its closed form, with the examples' settings.

mod common;

use common::bouncing_ball::BallRun;
use common::thermostat::{ThermostatRun, PERIODS};
use common::{Engine, Recorder};
use oosim_hybrid::known::{EventLog, EventWriter, Oscillator, SlidingBlock, Thermostat};
use oosim_hybrid::{EndReason, Simulator, SolverConfig};

fn tight() -> SolverConfig {
    SolverConfig::with_tolerances(1e-12, 1e-12)
}

#[test]
fn bouncing_ball_impacts_match_the_closed_form_and_it_stops_as_zeno() {
    // The example's configuration: rtol = atol = 1e-12, more than 10 impacts within 10 us is
    // Zeno.
    let run = BallRun::new(Engine::Dp5, tight());
    run.assert_impacts_within(1e-9);
    run.assert_zeno_at_the_accumulation();
    // Never through the floor: not at any event, step end or interior point of a step.
    for (t, xb, xa) in run.rec.events.iter().map(|e| (e.0, &e.2, &e.3)) {
        assert!(xb[0] >= -1e-9 && xa[0] >= -1e-9, "x < 0 at event t = {t}");
    }
    assert!(run.lowest() >= -1e-9, "x = {:e} m", run.lowest());
    assert!(run.rec.points.len() > 1000);
}

#[test]
fn thermostat_periods_match_the_closed_form_over_1000_periods() {
    let run = ThermostatRun::new(Engine::Dp5, tight());
    let log = &run.log;
    assert_eq!(log.events.len(), 2000, "switchings");
    let (offs, ons) = (&run.offs, &run.ons);

    let p = run.th.period();
    assert!((p - (1.5f64.ln() + 2f64.ln())).abs() < 1e-15);
    for k in 0..PERIODS {
        let (off, on_t) = run.closed_form(k);
        assert!(
            (offs[k] - off).abs() <= 1e-8 * off,
            "off {k}: {} vs {off}",
            offs[k]
        );
        assert!(
            (ons[k] - on_t).abs() <= 1e-8 * on_t,
            "on {k}: {} vs {on_t}",
            ons[k]
        );
    }
    for w in offs.windows(2).chain(ons.windows(2)) {
        let rel = ((w[1] - w[0]) - p).abs() / p;
        assert!(rel <= 1e-8, "period {} vs {p}: {rel:e}", w[1] - w[0]);
    }
    // Alternating, strictly increasing.
    for w in log.events.windows(2) {
        assert!(w[1].0 > w[0].0, "{} then {}", w[0].0, w[1].0);
        assert_ne!(w[0].1, w[1].1);
    }
    // The state sits on the threshold at each switching, within the guard's rate times the
    // event time tolerance (x' = 1 at the turn-off, -0.5 at the turn-on), and the reset
    // leaves it alone.
    let tol = tight();
    for (t, xb, xa, level, rate) in run.on_thresholds() {
        let bound = rate * tol.event_tolerance(t) + 1e-14;
        assert!((xb[0] - level).abs() <= bound, "x = {} at {t}", xb[0]);
        assert_eq!(xb, xa);
    }
}

#[test]
fn sliding_block_reaches_the_surface_at_2_and_slides_with_fraction_075() {
    let mut block = SlidingBlock::default();
    let (mut x, mut positive) = ([1.0], true);
    let mut rec = Recorder::with_samples(4);
    let out = Simulator::new(tight())
        .run(&mut block, 0.0, &mut x, &mut positive, 10.0, &mut rec)
        .unwrap();
    assert_eq!(out.reason, EndReason::ReachedEnd);
    assert!(
        rec.events.len() < 5,
        "chattering: {} events {:?}",
        rec.events.len(),
        rec.events
    );
    let arrival = block.arrival(1.0);
    assert_eq!(arrival, 2.0);
    let hit = rec.guard_times("sign");
    assert_eq!(hit.len(), 1, "{:?}", rec.events);
    assert!((hit[0] - 2.0).abs() <= 1e-12, "{}", hit[0]);
    let start = rec.sliding_start();
    assert!((start.0 - 2.0).abs() <= 1e-12);
    assert!((start.1 - 0.75).abs() <= 1e-12, "fraction {}", start.1);
    assert!((start.1 - block.fraction()).abs() <= 1e-12);
    // On the surface from t = 2 on: every step end and interior point, and at the end.
    let after: Vec<_> = rec.points.iter().filter(|p| p.0 >= 2.0 + 1e-12).collect();
    assert!(!after.is_empty());
    for (t, xs) in after {
        assert!(xs[0].abs() <= 1e-12, "x = {:e} at t = {t}", xs[0]);
    }
    assert!(x[0].abs() <= 1e-12);
    // Before the surface: x = 1 - t / 2 exactly (a linear flow is integrated exactly).
    for (t, xs) in rec.points.iter().filter(|p| p.0 <= 2.0) {
        assert!(
            (xs[0] - (1.0 - 0.5 * t)).abs() <= 1e-12,
            "x({t}) = {}",
            xs[0]
        );
    }
}

#[test]
fn oscillator_has_2000_crossings_at_half_odd_multiples_of_pi() {
    let mut x = [1.0, 0.0];
    let mut log = EventLog::default();
    let t_end = 1000.0 * 2.0 * std::f64::consts::PI;
    Simulator::new(tight())
        .run(&mut Oscillator, 0.0, &mut x, &mut (), t_end, &mut log)
        .unwrap();
    let t = log.times_of("zero");
    assert_eq!(t.len(), 2000, "none missed or doubled");
    for (k, &tk) in t.iter().enumerate() {
        let exact = Oscillator::crossing(k);
        assert!((tk - exact).abs() <= 1e-8, "crossing {k}: {tk} vs {exact}");
    }
    // After 1000 periods the state is back at (1, 0).
    assert!((x[0] - 1.0).abs() < 1e-8 && x[1].abs() < 1e-8, "{x:?}");
}

/// Parses `event t=<time> <name...>` lines.
fn parse(out: &[u8]) -> Vec<(f64, String)> {
    String::from_utf8(out.to_vec())
        .unwrap()
        .lines()
        .map(|l| {
            let rest = l.strip_prefix("event t=").unwrap_or_else(|| panic!("{l}"));
            let (t, name) = rest.split_once(' ').unwrap_or_else(|| panic!("{l}"));
            (t.parse::<f64>().unwrap(), name.to_string())
        })
        .collect()
}

#[test]
fn event_lines_round_trip_the_times_and_name_the_events() {
    // The thermostat example's code path, over 10 periods.
    let mut th = Thermostat::default();
    let t_end = th.first_off(0.75) + 10.0 * th.period() - 0.5 * th.off_time();
    let mut writer = EventWriter::new(Vec::new());
    let mut log = EventLog::default();
    Simulator::new(tight())
        .run(
            &mut th,
            0.0,
            &mut [0.75],
            &mut true,
            t_end,
            &mut (&mut writer, &mut log),
        )
        .unwrap();
    assert_eq!(writer.error, None);
    let lines = parse(&writer.out);
    assert_eq!(lines.len(), 20);
    assert_eq!(writer.count, 20);
    for (k, ((t, name), (tl, _))) in lines.iter().zip(&log.events).enumerate() {
        // Full precision: the printed time is the event's f64, bit for bit.
        assert_eq!(t.to_bits(), tl.to_bits(), "line {k}");
        let expected = if k % 2 == 0 {
            "heater_off"
        } else {
            "heater_on"
        };
        assert_eq!(name, expected);
        let exact = th.first_off(0.75)
            + (k / 2) as f64 * th.period()
            + if k % 2 == 1 { th.off_time() } else { 0.0 };
        assert!((t - exact).abs() < 1e-9, "line {k}: {t} vs {exact}");
    }

    // The sliding block example: the hit and the sliding start with its fraction.
    let mut writer = EventWriter::new(Vec::new());
    Simulator::new(tight())
        .run(
            &mut SlidingBlock::default(),
            0.0,
            &mut [1.0],
            &mut true,
            10.0,
            &mut writer,
        )
        .unwrap();
    let lines = parse(&writer.out);
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert!((lines[0].0 - 2.0).abs() <= 1e-12 && lines[0].1 == "sign");
    let frac = lines[1]
        .1
        .strip_prefix("sliding_start sign fraction=")
        .unwrap_or_else(|| panic!("{:?}", lines[1]))
        .parse::<f64>()
        .unwrap();
    assert!((frac - 0.75).abs() <= 1e-12);
}
