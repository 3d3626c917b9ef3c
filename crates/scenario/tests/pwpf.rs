//! `[thrusters] modulator = "pwpf"`: the pulse-width pulse-frequency modulator's pulse train
//! for a constant command against its closed form (first turn-on, on-time, off-time, duty
//! cycle) under both engines; the keys' validation; a closed loop run under both engines.

use oosim_hybrid::{EventRecord, Observer, Simulator};
use oosim_scenario::assemble::ClosedLoop;
use oosim_scenario::config::{Method, Modulator};
use oosim_scenario::run::{simulate, EventRowKind, MemorySink, RunOptions};
use oosim_scenario::{ErrorClass, Scenario};

/// A rigid 1000 kg body under PD at a hold, thrusters of 50 N through a PWPF modulator with
/// km = 2, tau = 0.3 s, u_on = 30 N, u_off = 10 N (`extra` appended to `[thrusters]`).
fn scenario(extra: &str, method: &str) -> Scenario {
    let src = format!(
        "name = \"pwpf\"\nduration = 12.0\n\n[plant]\nkind = \"rigid_body\"\nbody_mass = 1000.0\n\n\
         [controller]\nkind = \"pd_on_off\"\nkp = 20.0\nkd = 40.0\n\n[reference]\nkind = \"hold\"\n\
         position = 0.0\n\n[solver]\nmethod = \"{method}\"\nrtol = 1e-11\natol = 1e-13\n\n\
         [thrusters]\nforce = 50.0\nmodulator = \"pwpf\"\nkm = 2.0\ntau = 0.3\nu_on = 30.0\nu_off = 10.0\n{extra}"
    );
    Scenario::from_toml_str(&src, "pwpf.toml")
        .unwrap_or_else(|e| panic!("{e}"))
        .scenario
}

/// Records every change of a thruster's delivered state: `(t, thruster, on)`.
#[derive(Default)]
struct Switchings(Vec<(f64, usize, bool)>);

impl Observer<ClosedLoop> for Switchings {
    fn on_event(&mut self, e: &EventRecord<'_, ClosedLoop>) {
        for k in 0..2 {
            let (before, after) = (
                e.mode_before.thrusters[k].is_firing(),
                e.mode_after.thrusters[k].is_firing(),
            );
            if before != after {
                self.0.push((e.t, k, after));
            }
        }
    }
}

/// The pulse train of the model with the thrust commands held at `c` (N).
fn pulse_train(s: &Scenario, c: [f64; 2]) -> Vec<(f64, usize, bool)> {
    let (model, mut x, mut mode) = ClosedLoop::from_scenario(s, 0).expect("assembles");
    let mut model = model.with_constant_thrust_commands(c);
    let mut sim = Simulator::new(s.to_solver_config());
    let mut obs = Switchings::default();
    match s.solver.method {
        Method::Exact => sim.run_affine(&mut model, 0.0, &mut x, &mut mode, s.duration, &mut obs),
        _ => sim.run(&mut model, 0.0, &mut x, &mut mode, s.duration, &mut obs),
    }
    .expect("runs");
    obs.0
}

/// The closed form: from a filter at rest, on at `tau ln(km c / (km c - u_on))`, then
/// alternately on for `tau ln((u_on - km (c - fm)) / (u_off - km (c - fm)))` and off for
/// `tau ln((km c - u_off) / (km c - u_on))` (independent of `oosim_controllers::Pwpf`).
fn closed_form(c: f64, duration: f64) -> Vec<(f64, bool)> {
    let (km, tau, on, off, fm) = (2.0f64, 0.3, 30.0, 10.0, 50.0);
    let r = km * c;
    let mut t = tau * (r / (r - on)).ln();
    let t_on = tau * ((on - km * (c - fm)) / (off - km * (c - fm))).ln();
    let t_off = tau * ((r - off) / (r - on)).ln();
    let mut out = Vec::new();
    while t < duration {
        out.push((t, true));
        t += t_on;
        if t >= duration {
            break;
        }
        out.push((t, false));
        t += t_off;
    }
    out
}

/// A constant command of 25 N: thruster 1 (c1 = 25 N) and, mirrored, thruster 2
/// (c2 = -25 N) pulse at the closed-form times to 1e-9 s under DP5 and the exact engine, and
/// the simulated duty cycle of every pulse is the closed form's (on 0.3 ln(4/3) = 0.0863 s,
/// off 0.3 ln 2 = 0.2079 s, duty 0.2933).
#[test]
fn a_constant_command_gives_the_closed_form_pulse_train_under_both_engines() {
    let want = closed_form(25.0, 12.0);
    assert!(want.len() >= 30, "{want:?}");
    let p = oosim_controllers::Pwpf::new(2.0, 0.3, 30.0, 10.0).unwrap();
    let duty = p.duty_cycle(25.0, 50.0);
    let (on, off) = ((4.0f64 / 3.0).ln(), 2.0f64.ln());
    assert!((duty - on / (on + off)).abs() < 1e-15, "{duty}");
    for method in ["dp5", "exact"] {
        for (k, c) in [(0usize, [25.0, 0.0]), (1, [0.0, -25.0])] {
            let got = pulse_train(&scenario("", method), c);
            assert_eq!(got.len(), want.len(), "{method} thruster {k}: {got:?}");
            let mut worst: f64 = 0.0;
            for (g, w) in got.iter().zip(&want) {
                assert_eq!((g.1, g.2), (k, w.1), "{method}: {got:?}");
                worst = worst.max((g.0 - w.0).abs());
            }
            eprintln!(
                "pwpf {method} thruster {k}: {} switchings, worst {worst:.2e} s",
                got.len()
            );
            assert!(worst < 1e-9, "{method} thruster {k}: {worst}");
            // Duty cycle of each full period (on, off, next on).
            for w in got.windows(3).step_by(2) {
                let d = (w[1].0 - w[0].0) / (w[2].0 - w[0].0);
                assert!((d - duty).abs() < 1e-8, "{method}: duty {d} vs {duty}");
            }
        }
    }
}

/// Below `u_on / km` the filter never reaches the on-threshold: no pulse at all.
#[test]
fn a_command_below_the_threshold_never_fires() {
    assert!(pulse_train(&scenario("", "dp5"), [14.9, -14.9]).is_empty());
}

/// The keys: `modulator` is "relay" or "pwpf"; the PWPF parameters in range, u_on > u_off,
/// continuous-time control; under "relay" the PWPF keys keep their defaults.
#[test]
fn pwpf_keys_are_validated_at_their_keys() {
    let relay = Scenario::from_toml_str(
        "name = \"r\"\nduration = 1.0\n[reference]\nkind = \"hold\"\nposition = 0.0\n",
        "r.toml",
    )
    .unwrap()
    .scenario;
    assert_eq!(relay.thrusters.modulator, Modulator::Relay);
    let base =
        "name = \"p\"\nduration = 1.0\n[reference]\nkind = \"hold\"\nposition = 0.0\n[thrusters]\n";
    let cases = [
        (
            "modulator = \"pwm\"\n",
            ErrorClass::UnknownVariant,
            "thrusters.modulator",
        ),
        (
            "modulator = \"pwpf\"\nkm = 0.0\n",
            ErrorClass::OutOfRange,
            "thrusters.km",
        ),
        (
            "modulator = \"pwpf\"\ntau = -1.0\n",
            ErrorClass::OutOfRange,
            "thrusters.tau",
        ),
        (
            "modulator = \"pwpf\"\nu_off = 0.0\n",
            ErrorClass::OutOfRange,
            "thrusters.u_off",
        ),
        (
            "modulator = \"pwpf\"\nu_on = 5.0\n",
            ErrorClass::Conflict,
            "thrusters.u_on",
        ),
        (
            "modulator = \"pwpf\"\ntau = nan\n",
            ErrorClass::NotFinite,
            "thrusters.tau",
        ),
        ("km = 3.0\n", ErrorClass::Conflict, "thrusters.km"),
        (
            "modulator = \"pwpf\"\n[controller]\nkind = \"backstepping\"\nsample_period = 0.05\n",
            ErrorClass::Conflict,
            "thrusters.modulator",
        ),
    ];
    for (text, class, path) in cases {
        let e = Scenario::from_toml_str(&format!("{base}{text}"), "p.toml").expect_err(text);
        assert_eq!((e.class(), e.path()), (class, Some(path)), "{text}: {e}");
    }
}

/// The paper's backstepping trapezoid with its valves behind a PWPF modulator runs under both
/// engines to the same switchings (within 1e-9 s, DP5 at rtol 1e-12).
#[test]
fn a_pwpf_closed_loop_runs_the_same_under_both_engines() {
    let src = |method: &str| {
        format!(
            "name = \"pwpf_trap\"\nduration = 30.0\n[reference]\nkind = \"trapezoid\"\naccel = 0.05\n\
             ramp_time = 10.0\ncruise_time = 40.0\n[thrusters]\nmodulator = \"pwpf\"\nkm = 1.0\ntau = 0.5\n\
             u_on = 40.0\nu_off = 10.0\n[solver]\nmethod = \"{method}\"\nrtol = 1e-12\n[output]\nstep = 0.0\n"
        )
    };
    let run = |method: &str| {
        let s = Scenario::from_toml_str(&src(method), "t.toml")
            .unwrap()
            .scenario;
        let mut sink = MemorySink::default();
        let r = simulate(&s, RunOptions::default(), &mut sink).unwrap();
        assert!(r.failure.is_none(), "{method}: {:?}", r.failure);
        sink.events
            .iter()
            .filter(|e| matches!(e.kind, EventRowKind::ThrusterOn | EventRowKind::ThrusterOff))
            .map(|e| (e.t, e.actuator, e.kind == EventRowKind::ThrusterOn))
            .collect::<Vec<_>>()
    };
    let (dp5, exact) = (run("dp5"), run("exact"));
    assert!(dp5.len() >= 4, "{dp5:?}");
    assert_eq!(dp5.len(), exact.len(), "{dp5:?}\n{exact:?}");
    for (a, b) in dp5.iter().zip(&exact) {
        assert_eq!((a.1, a.2), (b.1, b.2));
        assert!((a.0 - b.0).abs() < 1e-9, "{a:?} {b:?}");
    }
}
