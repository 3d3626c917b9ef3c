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

/// The line the examples print for an event, `event t=<time> <name>` with the time in full
/// precision (`{:?}` of `f64` round-trips), or `None` for the initial instant (not printed).
pub fn event_line<M: crate::HybridModel + ?Sized>(e: &crate::EventRecord<'_, M>) -> Option<String> {
    let name = match e.kind {
        crate::EventKind::Initial => return None,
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
    Some(format!("event t={:?} {}", e.t, name))
}

/// Writes one event per line ([`event_line`]) to any [`std::io::Write`]; the examples use it
/// through [`EventPrinter`] (standard output), the tests with a `Vec<u8>`.
#[derive(Debug, Default)]
pub struct EventWriter<W: std::io::Write> {
    /// Where the lines go.
    pub out: W,
    /// Events written so far.
    pub count: usize,
    /// The first write error, if any (the observer cannot fail the run).
    pub error: Option<std::io::ErrorKind>,
}

impl<W: std::io::Write> EventWriter<W> {
    /// A writer to `out`.
    pub fn new(out: W) -> Self {
        Self {
            out,
            count: 0,
            error: None,
        }
    }
}

impl<M: crate::HybridModel + ?Sized, W: std::io::Write> crate::Observer<M> for EventWriter<W> {
    fn wants_steps(&self) -> bool {
        false
    }
    fn on_event(&mut self, e: &crate::EventRecord<'_, M>) {
        if let Some(line) = event_line(e) {
            self.count += 1;
            if let Err(err) = writeln!(self.out, "{line}") {
                self.error.get_or_insert(err.kind());
            }
        }
    }
}

/// Prints one event per line as `event t=<time> <name>` in full precision ([`event_line`]) to
/// standard output, the format the examples share. Once standard output is closed (the
/// examples piped into `head`), it stops printing and asks the run to stop.
#[derive(Debug, Default)]
pub struct EventPrinter {
    /// Events printed so far.
    pub count: usize,
    closed: bool,
}

impl<M: crate::HybridModel + ?Sized> crate::Observer<M> for EventPrinter {
    fn wants_steps(&self) -> bool {
        false
    }
    fn on_event(&mut self, e: &crate::EventRecord<'_, M>) {
        if let Some(line) = event_line(e) {
            self.count += 1;
            if !self.closed {
                use std::io::Write;
                self.closed = writeln!(std::io::stdout(), "{line}").is_err();
            }
        }
    }
    fn should_stop(&self) -> bool {
        self.closed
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
