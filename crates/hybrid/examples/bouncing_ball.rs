//! A ball dropped from 10 m (g = 9.81 m/s^2, restitution 0.8) bounces until its impacts
//! accumulate; the run stops with a Zeno diagnostic just before the accumulation time.
//!
//! `cargo run -p oosim-hybrid --example bouncing_ball`
use oosim_hybrid::known::{BouncingBall, EventPrinter};
use oosim_hybrid::{SimError, Simulator, SolverConfig};
use std::io::Write;

fn main() {
    let mut ball = BouncingBall::default();
    let mut x = ball.initial_state();
    let mut cfg = SolverConfig::with_tolerances(1e-12, 1e-12);
    // Zeno guard: more than 10 impacts within 10 microseconds.
    cfg.zeno_max_jumps = 10;
    cfg.zeno_window = 1e-5;
    let mut printer = EventPrinter::default();
    let result = Simulator::new(cfg).run(&mut ball, 0.0, &mut x, &mut (), 20.0, &mut printer);
    match result {
        Err(SimError::Zeno { time, count, .. }) => {
            let _ = writeln!(
                std::io::stdout(),
                "zeno t={time:?} after {} impacts ({count} in the window); accumulation time {:?}, x = {:e} m",
                printer.count,
                ball.accumulation_time(),
                x[0]
            );
        }
        // Standard output was closed (piped into `head`): nothing more to say.
        Ok(out) if out.reason == oosim_hybrid::EndReason::Interrupted => {}
        other => {
            eprintln!("unexpected end: {other:?}");
            std::process::exit(1);
        }
    }
}
