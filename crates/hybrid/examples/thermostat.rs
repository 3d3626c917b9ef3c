//! The thermostat x' = -x + 2u, on at x <= 0.5, off at x >= 1, from x(0) = 0.75 heating:
//! 1000 periods of ln(1.5) + ln(2) s each.
//!
//! `cargo run -p oosim-hybrid --example thermostat`
use oosim_hybrid::known::{EventPrinter, Thermostat};
use oosim_hybrid::{Simulator, SolverConfig};
use std::io::Write;

fn main() {
    let mut th = Thermostat::default();
    let mut x = [0.75];
    let mut on = true;
    let t_end = th.first_off(0.75) + 1000.0 * th.period() - 0.5 * th.off_time();
    let mut printer = EventPrinter::default();
    let out = Simulator::new(SolverConfig::with_tolerances(1e-12, 1e-12))
        .run(&mut th, 0.0, &mut x, &mut on, t_end, &mut printer)
        .expect("thermostat run");
    let _ = writeln!(
        std::io::stdout(),
        "period {:?} s (analytic); {} switchings; {:?}",
        th.period(),
        printer.count,
        out.stats
    );
}
