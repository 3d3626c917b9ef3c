//! Work-precision table: event-time error against the analytic value versus right-hand-side
//! evaluations, for this integrator at several tolerances and for a fixed-step RK4 with
//! event detection by sign change on the grid and linear interpolation (what a fixed-step
//! simulation does), on the thermostat and the bouncing ball. Prints a Markdown table.
//!
//! `cargo bench -p oosim-hybrid --bench work_precision`

use oosim_hybrid::known::{BouncingBall, EventLog, Thermostat};
use oosim_hybrid::{EventKind, HybridModel, Jump, SimError, Simulator, SolverConfig};

/// Periods of the thermostat run (2 events each).
const PERIODS: usize = 100;
/// Impacts of the bouncing ball compared.
const IMPACTS: usize = 10;

/// A fixed-step classical RK4 run of a hybrid model: after each step, every active guard is
/// compared between the step's ends; the earliest sign change in the guard's direction is an
/// event at the linear interpolation of the guard between the grid points, and its reset is
/// applied to the state at the grid point where it is detected (the switch takes effect on
/// the grid). Returns the event times and the number of right-hand-side evaluations.
fn rk4_events<M: HybridModel>(
    model: &mut M,
    x: &mut [f64],
    mode: &mut M::Mode,
    h: f64,
    t_end: f64,
    max_events: usize,
) -> (Vec<f64>, u64) {
    let n = x.len();
    let mut k = vec![vec![0.0; n]; 4];
    let (mut ys, mut xn) = (vec![0.0; n], vec![0.0; n]);
    let mut evals = 0u64;
    let mut events = Vec::new();
    model.jump(Jump::Initial, 0.0, x, mode);
    let steps = (t_end / h).ceil() as u64;
    for s in 0..steps {
        let t = s as f64 * h;
        model.flow(t, x, mode, &mut k[0]);
        for i in 0..n {
            ys[i] = x[i] + 0.5 * h * k[0][i];
        }
        model.flow(t + 0.5 * h, &ys, mode, &mut k[1]);
        for i in 0..n {
            ys[i] = x[i] + 0.5 * h * k[1][i];
        }
        model.flow(t + 0.5 * h, &ys, mode, &mut k[2]);
        for i in 0..n {
            ys[i] = x[i] + h * k[2][i];
        }
        model.flow(t + h, &ys, mode, &mut k[3]);
        evals += 4;
        for i in 0..n {
            xn[i] = x[i] + h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
        }
        let t1 = (s + 1) as f64 * h;
        let mut first: Option<(f64, usize)> = None;
        for i in 0..model.guard_count() {
            let Some(spec) = model.guard_spec(i, mode) else {
                continue;
            };
            let (ga, gb) = (model.guard(i, t, x, mode), model.guard(i, t1, &xn, mode));
            if spec.direction.crossed(ga, gb) {
                let te = t + h * ga / (ga - gb);
                if first.is_none_or(|f| te < f.0) {
                    first = Some((te, i));
                }
            }
        }
        x.copy_from_slice(&xn);
        if let Some((te, i)) = first {
            events.push(te);
            model.jump(Jump::Guard(i), t1, x, mode);
            if events.len() >= max_events {
                break;
            }
        }
    }
    (events, evals)
}

/// Event-time errors against the analytic times: (first event, largest over all). Every
/// analytic event must have been found.
fn errors(found: &[f64], exact: &[f64]) -> (f64, f64) {
    assert!(
        found.len() >= exact.len(),
        "{} of {} events",
        found.len(),
        exact.len()
    );
    let max = found
        .iter()
        .zip(exact)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    ((found[0] - exact[0]).abs(), max)
}

/// A result row: (first-event error, max error, RHS evaluations).
type Row = (f64, f64, u64);

/// A problem's name, this integrator's run at a tolerance, RK4's run at a step size.
type Problem = (&'static str, fn(f64) -> Row, fn(f64) -> Row);

fn thermostat_exact() -> Vec<f64> {
    let th = Thermostat::default();
    (0..2 * PERIODS)
        .map(|k| {
            th.first_off(0.75)
                + (k / 2) as f64 * th.period()
                + if k % 2 == 1 { th.off_time() } else { 0.0 }
        })
        .collect()
}

fn thermostat_end() -> f64 {
    let th = Thermostat::default();
    th.first_off(0.75) + PERIODS as f64 * th.period() - 0.5 * th.off_time()
}

fn ball_exact() -> Vec<f64> {
    let b = BouncingBall::default();
    (1..=IMPACTS).map(|k| b.impact_time(k)).collect()
}

fn ball_end() -> f64 {
    let b = BouncingBall::default();
    0.5 * (b.impact_time(IMPACTS) + b.impact_time(IMPACTS + 1))
}

/// (max event-time error, RHS evaluations) of this integrator at rtol = atol = `tol`.
fn oosim_thermostat(tol: f64) -> Row {
    let mut log = EventLog::default();
    let out = Simulator::new(SolverConfig::with_tolerances(tol, tol))
        .run(
            &mut Thermostat::default(),
            0.0,
            &mut [0.75],
            &mut true,
            thermostat_end(),
            &mut log,
        )
        .unwrap();
    let t: Vec<f64> = log.events.iter().map(|e| e.0).collect();
    let (first, max) = errors(&t, &thermostat_exact());
    (first, max, out.stats.rhs_evals)
}

fn oosim_ball(tol: f64) -> Row {
    let mut ball = BouncingBall::default();
    let mut log = EventLog::default();
    let mut x = ball.initial_state();
    let mut sim = Simulator::new(SolverConfig::with_tolerances(tol, tol));
    let result = sim.run(&mut ball, 0.0, &mut x, &mut (), ball_end(), &mut log);
    assert!(matches!(result, Ok(_) | Err(SimError::Zeno { .. })));
    let t: Vec<f64> = log
        .events
        .iter()
        .filter(|e| matches!(e.1, EventKind::Guard { .. }))
        .map(|e| e.0)
        .collect();
    let (first, max) = errors(&t, &ball_exact());
    (first, max, sim.stats().rhs_evals)
}

fn rk4_thermostat(h: f64) -> Row {
    let (t, evals) = rk4_events(
        &mut Thermostat::default(),
        &mut [0.75],
        &mut true,
        h,
        // The grid's delays lengthen the cycle: run on until all events are found.
        1.5 * thermostat_end(),
        2 * PERIODS,
    );
    let (first, max) = errors(&t, &thermostat_exact());
    (first, max, evals)
}

fn rk4_ball(h: f64) -> Row {
    let mut ball = BouncingBall::default();
    let mut x = ball.initial_state();
    let (t, evals) = rk4_events(&mut ball, &mut x, &mut (), h, 1.5 * ball_end(), IMPACTS);
    let (first, max) = errors(&t, &ball_exact());
    (first, max, evals)
}

fn main() {
    // `cargo bench` passes `--bench`; any other argument is ignored too.
    let tols = [1e-3, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12];
    let steps = [1e-1, 1e-2, 1e-3, 1e-4];
    println!(
        "| problem | method | setting | RHS evaluations | first event-time error (s) | max event-time error (s) |\n\
         |---|---|---|---:|---:|---:|"
    );
    let problems: [Problem; 2] = [
        (
            "thermostat, 100 periods (200 switchings)",
            oosim_thermostat,
            rk4_thermostat,
        ),
        ("bouncing ball, first 10 impacts", oosim_ball, rk4_ball),
    ];
    for (name, ours, rk4) in problems {
        for tol in tols {
            let (first, max, evals) = ours(tol);
            println!("| {name} | oosim-hybrid DP5(4) | rtol = atol = {tol:.0e} | {evals} | {first:.1e} | {max:.1e} |");
        }
        for h in steps {
            let (first, max, evals) = rk4(h);
            println!("| {name} | fixed-step RK4 + sign change, linear interpolation | h = {h:.0e} s | {evals} | {first:.1e} | {max:.1e} |");
        }
    }
}
