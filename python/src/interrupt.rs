//! Ctrl-C during work done with the GIL released: a poll that takes the GIL at most once
//! every [`SIGNAL_POLL`] of wall time for Python's `check_signals`, and keeps the exception a
//! signal handler raised (`KeyboardInterrupt` for Ctrl-C) for the caller to raise once the
//! work has stopped.

use std::cell::{Cell, RefCell};
use std::time::{Duration, Instant};

use pyo3::prelude::*;

/// How often (wall time) a run looks for a pending Ctrl-C.
pub const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// The state of the poll: when to look next, and what a signal handler raised.
#[derive(Default)]
pub struct Interrupt {
    next: Cell<Option<Instant>>,
    error: RefCell<Option<PyErr>>,
}

impl Interrupt {
    /// Whether the work should stop: a signal handler raised (now or earlier). Called with
    /// the GIL released; takes it only when [`SIGNAL_POLL`] has passed since the last look.
    pub fn poll(&self) -> bool {
        if self.error.borrow().is_some() {
            return true;
        }
        let now = Instant::now();
        if self.next.get().is_some_and(|next| now < next) {
            return false;
        }
        self.next.set(Some(now + SIGNAL_POLL));
        match Python::attach(|py| py.check_signals()) {
            Ok(()) => false,
            Err(e) => {
                *self.error.borrow_mut() = Some(e);
                true
            }
        }
    }

    /// Whether a signal handler raised.
    pub fn fired(&self) -> bool {
        self.error.borrow().is_some()
    }

    /// The exception a signal handler raised, if any (taken: the caller raises it).
    pub fn take(&self) -> Option<PyErr> {
        self.error.take()
    }
}
