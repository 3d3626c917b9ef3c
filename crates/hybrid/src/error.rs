//! Typed failures of a run. Stopping is an outcome ([`crate::Outcome`]); these are failures.

/// Why a run failed. Every variant carries the numbers needed to diagnose it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A state component became NaN or infinite.
    #[error("state component {component} is not finite ({value}) at t = {time} s; the flow diverged: tighten the tolerances, shorten h_max or check the model")]
    NonFiniteState {
        /// Time of the step that produced it (s).
        time: f64,
        /// Index of the offending component.
        component: usize,
        /// The value found.
        value: f64,
    },
    /// The step size fell below what the floating-point time can resolve.
    #[error("step size underflow at t = {time} s: h = {h:e} s; the problem is too stiff or discontinuous for the tolerances; relax rtol/atol or declare the discontinuity as a guard")]
    StepSizeUnderflow {
        /// Time at which the step could not be taken (s).
        time: f64,
        /// The step size that was too small (s).
        h: f64,
    },
    /// Too many jumps within a short window: a Zeno accumulation (or chattering).
    #[error("Zeno behaviour: {count} jumps within {window:e} s up to t = {time} s, the last on guard `{surface}`; the run stops here (raise zeno_max_jumps or use a real valve model to go on)")]
    Zeno {
        /// Name of the guard that fired last.
        surface: String,
        /// Time of the last jump (s).
        time: f64,
        /// Number of jumps counted within the window.
        count: usize,
        /// The window (s).
        window: f64,
    },
    /// A guard whose policy is [`crate::SlidingPolicy::Error`] turned out to slide.
    #[error("sliding mode on guard `{surface}` at t = {time} s (the vector fields on both sides point into it, rates {rate_before:e} and {rate_after:e}); the model asked not to slide")]
    SlidingNotAllowed {
        /// Name of the guard.
        surface: String,
        /// Time (s).
        time: f64,
        /// Guard rate before the jump (units of g per second).
        rate_before: f64,
        /// Guard rate after the jump.
        rate_after: f64,
    },
    /// The root finder did not converge within the iteration limit.
    #[error("event location on guard `{surface}` did not converge in {iterations} iterations near t = {time} s (bracket width {width:e} s)")]
    RootNotConverged {
        /// Name of the guard.
        surface: String,
        /// Left end of the last bracket (s).
        time: f64,
        /// Iterations spent.
        iterations: u32,
        /// Width of the last bracket (s).
        width: f64,
    },
    /// The exact engine cannot propagate a Filippov sliding phase as an affine flow.
    #[error("sliding on guard `{surface}` at t = {time} s is not affine ({reason}); the exact engine cannot propagate it: use the dp5 method")]
    SlidingNotAffine {
        /// Name of the guard.
        surface: String,
        /// Time the sliding phase starts (s).
        time: f64,
        /// Why: the two sides' matrices differ beyond the constant column, the guard is a
        /// product of two factors, or the constant-column difference is tangent to it.
        reason: &'static str,
    },
    /// The run took more steps than [`crate::SolverConfig::max_steps`].
    #[error("more than {max_steps} steps by t = {time} s")]
    TooManySteps {
        /// Time reached (s).
        time: f64,
        /// The limit.
        max_steps: u64,
    },
    /// A configuration value is out of range.
    #[error("invalid solver configuration: {what} = {value}")]
    InvalidConfig {
        /// Which setting.
        what: &'static str,
        /// The value found.
        value: f64,
    },
    /// The initial state or time span is unusable.
    #[error("invalid initial condition: {what}")]
    InvalidStart {
        /// What is wrong.
        what: String,
    },
}

impl SimError {
    /// The simulated time at which the failure happened, where there is one.
    pub fn time(&self) -> Option<f64> {
        match self {
            SimError::NonFiniteState { time, .. }
            | SimError::StepSizeUnderflow { time, .. }
            | SimError::Zeno { time, .. }
            | SimError::SlidingNotAllowed { time, .. }
            | SimError::RootNotConverged { time, .. }
            | SimError::SlidingNotAffine { time, .. }
            | SimError::TooManySteps { time, .. } => Some(*time),
            SimError::InvalidConfig { .. } | SimError::InvalidStart { .. } => None,
        }
    }
}
