//! x'' = -x from x(0) = 1, x'(0) = 0 over 1000 periods: 2000 zero crossings at (k + 1/2) pi.
//!
//! `cargo run -p oosim-hybrid --example oscillator_crossings`
use oosim_hybrid::known::{EventPrinter, Oscillator};
use oosim_hybrid::{Simulator, SolverConfig};
use std::io::Write;

fn main() {
    let mut x = [1.0, 0.0];
    let mut printer = EventPrinter::default();
    let t_end = 1000.0 * 2.0 * std::f64::consts::PI;
    let out = Simulator::new(SolverConfig::with_tolerances(1e-12, 1e-12))
        .run(&mut Oscillator, 0.0, &mut x, &mut (), t_end, &mut printer)
        .expect("oscillator run");
    let _ = writeln!(
        std::io::stdout(),
        "{} crossings; {:?}",
        printer.count,
        out.stats
    );
}
