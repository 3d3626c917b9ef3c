//! Ideal relays (no minimum on-time, no hysteresis) in the planar loop: where the 1-D loop
//! slides on a thruster's switching surface (Filippov), the planar allocation's guard must let
//! the integrator find the same sliding (docs/planar.md, "Closed loop and quadratures"). The
//! collinear on-off PD (`collinear_fig11ac_pd.toml`, two robots on the body's x axis, one
//! allocation over their two enabled thrusters) with `min_on_time = 0` against the 1-D PD
//! trapezoid (`fig11ac_pd_trapezoid.toml`) with `min_on_time = 0`, both at rtol 1e-13; and the
//! symmetric PD slew, whose three surfaces meet (the limit of one-surface sliding). Before
//! the allocation guard was one signed switching function across a switch, the planar run
//! found no sliding: its thrusters stayed on to the next reference corner (4489 N s).

use oosim_hybrid::Simulator;
use oosim_scenario::planar::{PlanarLoop, PlanarScenario};
use oosim_scenario::run::{simulate, MemorySink, RunOptions};
use oosim_scenario::Scenario;

fn without_min_on_time(text: &str) -> String {
    let out = text.replace("min_on_time = 0.1", "min_on_time = 0.0");
    assert_ne!(out, text, "the file sets a minimum on-time of 0.1 s");
    out
}

#[test]
fn collinear_pd_with_ideal_relays_slides_like_the_one_dimensional_pd() {
    let text = std::fs::read_to_string("../../scenarios/planar/collinear_fig11ac_pd.toml").unwrap();
    let file = PlanarScenario::from_toml_str(&without_min_on_time(&text), "planar")
        .unwrap_or_else(|e| panic!("{e}"));
    let (mut model, mut mode) = PlanarLoop::new(file.to_setup()).unwrap();
    let mut z = model.initial_state(0.0);
    let mut sim = Simulator::new(file.solver_config());
    let out = sim
        .run(&mut model, 0.0, &mut z, &mut mode, file.duration, &mut ())
        .unwrap();
    let impulse: f64 = (0..2).map(|j| z[model.impulse_index(j, 0)]).sum();

    let text = std::fs::read_to_string("../../scenarios/paper/fig11ac_pd_trapezoid.toml").unwrap();
    let mut one = Scenario::from_toml_str(&without_min_on_time(&text), "1-D")
        .unwrap_or_else(|e| panic!("{e}"))
        .scenario;
    one.solver.rtol = file.solver.rtol;
    one.solver.atol = file.solver.atol;
    let r = simulate(&one, RunOptions::default(), &mut MemorySink::default()).unwrap();
    assert!(r.failure.is_none());
    let want = r.summary.thruster_impulse;
    let sliding = r.summary.sliding_phases;
    eprintln!(
        "planar: {} sliding modes, impulse {impulse} N s; 1-D: {sliding} sliding phases, {want} N s",
        out.stats.sliding_modes
    );
    // The 1-D run slides through the cruise at a duty of 4e-7 (the off side's flow is nearly
    // tangent to the surface); the planar one leaves it to the off side 11 us after the
    // corner at t = 10 s and re-enters later, hence one sliding mode more.
    assert!(sliding > 0 && out.stats.sliding_modes >= sliding);
    assert!(
        ((impulse - want) / want).abs() < 1e-6,
        "impulse {impulse} N s against the 1-D {want} N s"
    );
    // The body ends at the edge of the PD's deadband, ft / kp = 0.0307 m, as the 1-D run's
    // does (2.2e-5 m apart: the sliding through the cruise differs as above).
    let error = z[0] - model.desired_at(out.t, &z)[0];
    let want = r.summary.final_body_error;
    assert!(
        (error.abs() - want.abs()).abs() < 1e-4,
        "final error {error} m against the 1-D {want} m"
    );
}

/// `pd_slew90_three_robots.toml` with the valve's text replaced by `valve`, run to its end or
/// its error; the final attitude error (rad) on success.
fn pd_slew(valve: &str) -> Result<f64, oosim_hybrid::SimError> {
    let path = "../../scenarios/planar/pd_slew90_three_robots.toml";
    let text = std::fs::read_to_string(path).unwrap();
    let text = text.replace("min_on_time = 0.1", valve);
    let s = PlanarScenario::from_toml_str(&text, path).unwrap_or_else(|e| panic!("{e}"));
    let (mut model, mut mode) = PlanarLoop::new(s.to_setup()).unwrap();
    assert_eq!(
        model.allocation_groups().len(),
        3,
        "one allocation per robot"
    );
    let mut z = model.initial_state(0.0);
    let mut sim = Simulator::new(s.solver_config());
    sim.run(&mut model, 0.0, &mut z, &mut mode, s.duration, &mut ())?;
    Ok(z[2] - std::f64::consts::FRAC_PI_2)
}

/// The limit written down in docs/planar.md ("On-off PD baseline"): with ideal relays the three
/// robots' surfaces of the symmetric PD slew are reached together, the integrator slides on one
/// at a time, and one robot's relay chatters until the Zeno check stops the run at 1.662 s.
/// A sliding mode on several surfaces at once would make this run go on (and this test fail).
#[test]
fn pd_slew_with_ideal_relays_stops_on_zeno_where_three_surfaces_meet() {
    match pd_slew("min_on_time = 0.0") {
        Err(oosim_hybrid::SimError::Zeno { surface, time, .. }) => {
            assert_eq!(surface, "allocation");
            assert!((time - 1.6622).abs() < 1e-3, "Zeno at {time} s");
        }
        other => panic!("expected the Zeno error, got {other:?}"),
    }
}

/// A Schmitt hysteresis instead of the minimum on-time also avoids the simultaneous sliding:
/// the body ends within the attitude deadband `3 x 2 m x 15 N / kp_theta = 0.017 rad`.
#[test]
fn pd_slew_with_hysteresis_and_no_minimum_on_time_ends_in_the_deadband() {
    let error = pd_slew("min_on_time = 0.0\nhysteresis = 0.5").unwrap();
    assert!(error.abs() < 3.0 * 2.0 * 15.0 / 5240.0, "{error} rad");
}
