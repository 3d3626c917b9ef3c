//! x' = 0.5 - sgn(x) from x(0) = 1: reaches x = 0 at t = 2 and slides there with Filippov
//! fraction 0.75, without chattering.
//!
//! `cargo run -p oosim-hybrid --example sliding_block`
use oosim_hybrid::known::{EventPrinter, SlidingBlock};
use oosim_hybrid::{Simulator, SolverConfig};
use std::io::Write;

fn main() {
    let mut block = SlidingBlock::default();
    let mut x = [1.0];
    let mut positive = true;
    let mut printer = EventPrinter::default();
    let out = Simulator::new(SolverConfig::with_tolerances(1e-12, 1e-12))
        .run(&mut block, 0.0, &mut x, &mut positive, 10.0, &mut printer)
        .expect("sliding block run");
    let _ = writeln!(
        std::io::stdout(),
        "x(10) = {:e}; {} events; {:?}",
        x[0],
        printer.count,
        out.stats
    );
}
