//! Prints every integrator event of a scenario between two times (a debugging aid).
//!
//! `cargo run -p oosim-scenario --example debug_events -- FILE T_FROM T_TO`
use oosim_hybrid::{EventRecord, Observer, Simulator};
use oosim_scenario::assemble::ClosedLoop;
use oosim_scenario::Scenario;

struct Print(f64, f64);

impl Observer<ClosedLoop> for Print {
    fn wants_steps(&self) -> bool {
        false
    }
    fn on_event(&mut self, e: &EventRecord<'_, ClosedLoop>) {
        if e.t >= self.0 && e.t <= self.1 {
            println!(
                "{:?} {:?} x={:?} samples {}->{}",
                e.t,
                e.kind,
                &e.x_after[..2],
                e.mode_before.samples,
                e.mode_after.samples
            );
        }
    }
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let s = Scenario::from_path(a[0].as_ref())
        .unwrap_or_else(|e| panic!("{e}"))
        .scenario;
    let (mut model, mut x, mut mode) = ClosedLoop::from_scenario(&s, 0).expect("assembles");
    let mut sim = Simulator::new(s.to_solver_config());
    let out = sim.run(
        &mut model,
        0.0,
        &mut x,
        &mut mode,
        s.duration,
        &mut Print(a[1].parse().unwrap(), a[2].parse().unwrap()),
    );
    println!("{out:?}");
}
