//! Known-answer hybrid systems with closed-form solutions, kept in one place and reused by
//! the examples, the tests and the benchmarks.

mod bouncing_ball;
mod oscillator;
mod sliding_block;
mod thermostat;

pub use bouncing_ball::BouncingBall;
pub use oscillator::Oscillator;
pub use sliding_block::SlidingBlock;
pub use thermostat::Thermostat;

/// Prints one event per line as `event t=<time> <name>` in full precision (`{:?}` of `f64`
/// round-trips), the format the examples share.
#[derive(Debug, Default)]
pub struct EventPrinter {
    /// Events printed so far.
    pub count: usize,
}

impl<M: crate::HybridModel + ?Sized> crate::Observer<M> for EventPrinter {
    fn wants_steps(&self) -> bool {
        false
    }
    fn on_event(&mut self, e: &crate::EventRecord<'_, M>) {
        let name = match e.kind {
            crate::EventKind::Initial => return,
            crate::EventKind::Guard { name, .. } | crate::EventKind::Terminal { name, .. } => {
                name.to_string()
            }
            crate::EventKind::Time => "time".to_string(),
            crate::EventKind::SlidingStart { name, fraction, .. } => {
                format!("sliding_start {name} fraction={fraction:?}")
            }
            crate::EventKind::SlidingEnd { name, fraction, .. } => {
                format!("sliding_end {name} fraction={fraction:?}")
            }
        };
        self.count += 1;
        println!("event t={:?} {}", e.t, name);
    }
}

/// Records event times and kinds (for tests).
#[derive(Debug, Default, Clone)]
pub struct EventLog {
    /// `(t, kind)` of every event except the initial one.
    pub events: Vec<(f64, crate::EventKind)>,
    /// State just before and just after each event.
    pub states: Vec<(Vec<f64>, Vec<f64>)>,
}

impl<M: crate::HybridModel + ?Sized> crate::Observer<M> for EventLog {
    fn wants_steps(&self) -> bool {
        false
    }
    fn on_event(&mut self, e: &crate::EventRecord<'_, M>) {
        if e.kind != crate::EventKind::Initial {
            self.events.push((e.t, e.kind));
            self.states.push((e.x_before.to_vec(), e.x_after.to_vec()));
        }
    }
}

impl EventLog {
    /// Times of the events whose guard name is `name`.
    pub fn times_of(&self, name: &str) -> Vec<f64> {
        self.events
            .iter()
            .filter(|(_, k)| matches!(k, crate::EventKind::Guard { name: n, .. } if *n == name))
            .map(|(t, _)| *t)
            .collect()
    }
}
