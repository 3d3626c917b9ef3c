//! Solver configuration.

use serde::{Deserialize, Serialize};

/// A tolerance: one value for every component, or one per component.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Tolerance {
    /// The same tolerance for every state component.
    Scalar(f64),
    /// One tolerance per state component (length must equal the model's `dim()`).
    PerComponent(Vec<f64>),
}

impl Tolerance {
    /// The tolerance of component `i`.
    #[inline]
    pub fn get(&self, i: usize) -> f64 {
        match self {
            Tolerance::Scalar(v) => *v,
            Tolerance::PerComponent(v) => v[i],
        }
    }

    /// Number of components the tolerance is for, or `None` for a scalar.
    pub fn components(&self) -> Option<usize> {
        match self {
            Tolerance::Scalar(_) => None,
            Tolerance::PerComponent(v) => Some(v.len()),
        }
    }

    /// The values: one for a scalar tolerance, one per component otherwise.
    pub fn values(&self) -> &[f64] {
        match self {
            Tolerance::Scalar(v) => std::slice::from_ref(v),
            Tolerance::PerComponent(v) => v,
        }
    }
}

/// How the per-component local error estimates of a step are combined into the one number
/// the step-size controller compares with 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorNorm {
    /// The root mean square of `err_i / (atol_i + rtol_i |y_i|)` over all components
    /// (Hairer–Nørsett–Wanner, II.4; the norm of `dopri5` and of `ode_solvers`). One
    /// component may then carry up to `sqrt(dim)` times its tolerance.
    #[default]
    Rms,
    /// The largest `err_i / (atol_i + rtol_i |y_i|)`: every component meets its own tolerance
    /// in every step (the norm of MATLAB's `ode45`). Stricter by up to `sqrt(dim)`; use it
    /// where a few components decide the events.
    Max,
}

/// Configuration of the stepper, the event locator and the Zeno guard.
///
/// Public fields with the defaults of [`SolverConfig::default`], written in each field's doc.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolverConfig {
    /// Relative tolerance of the local error (default: `1e-9`).
    pub rtol: Tolerance,
    /// Absolute tolerance of the local error, in the units of each component (default: `1e-12`).
    pub atol: Tolerance,
    /// How the components' error estimates combine (default: [`ErrorNorm::Rms`]).
    pub error_norm: ErrorNorm,
    /// Initial step size in seconds, or `None` for the Hairer–Wanner heuristic (default: `None`).
    pub h_init: Option<f64>,
    /// Largest step size in seconds (default: infinity; the run's length bounds it).
    pub h_max: f64,
    /// Safety factor of the step-size controller (default: `0.9`).
    pub safety: f64,
    /// `beta` of the PI step-size controller (Hairer–Wanner; default: `0.04`; `0` gives the
    /// classical I controller).
    pub beta: f64,
    /// Smallest factor between successive step sizes (default: `0.2`).
    pub fac_min: f64,
    /// Largest factor between successive step sizes (default: `10.0`).
    pub fac_max: f64,
    /// Largest number of accepted plus rejected steps before [`crate::SimError::TooManySteps`]
    /// (default: `100_000_000`).
    pub max_steps: u64,
    /// Relative time tolerance of event location: the located event lies within
    /// `event_rtol * max(|t|, 1 s)` seconds of the crossing of the interpolant (default: `1e-15`,
    /// a few ulps; the bracket also stops when no float lies strictly inside it).
    pub event_rtol: f64,
    /// Interior sample points of each step's interpolant at which guards are evaluated, on top
    /// of both ends, so that two crossings within one step are caught (default: `4`). A step
    /// cut short to land on a time event keeps the spacing of the step the controller chose
    /// (`ceil(guard_samples * h / h_chosen)` points).
    pub guard_samples: usize,
    /// Largest number of root-finder iterations per event (default: `200`).
    pub max_root_iterations: u32,
    /// Zeno guard: more than this many jumps ... (default: `200`).
    pub zeno_max_jumps: usize,
    /// ... within this many seconds stop the run with [`crate::SimError::Zeno`] (default: `1e-6`).
    pub zeno_window: f64,
}

impl Default for SolverConfig {
    fn default() -> Self {
        Self {
            rtol: Tolerance::Scalar(1e-9),
            atol: Tolerance::Scalar(1e-12),
            error_norm: ErrorNorm::Rms,
            h_init: None,
            h_max: f64::INFINITY,
            safety: 0.9,
            beta: 0.04,
            fac_min: 0.2,
            fac_max: 10.0,
            max_steps: 100_000_000,
            event_rtol: 1e-15,
            guard_samples: 4,
            max_root_iterations: 200,
            zeno_max_jumps: 200,
            zeno_window: 1e-6,
        }
    }
}

impl SolverConfig {
    /// The default configuration with scalar tolerances `rtol` and `atol`.
    pub fn with_tolerances(rtol: f64, atol: f64) -> Self {
        Self {
            rtol: Tolerance::Scalar(rtol),
            atol: Tolerance::Scalar(atol),
            ..Self::default()
        }
    }

    /// The event time tolerance at time `t`, in seconds.
    #[inline]
    pub fn event_tolerance(&self, t: f64) -> f64 {
        self.event_rtol * t.abs().max(1.0)
    }

    /// Checks the configuration against a model of `dim` components.
    pub fn validate(&self, dim: usize) -> Result<(), crate::SimError> {
        let bad =
            |what: &'static str, value: f64| Err(crate::SimError::InvalidConfig { what, value });
        for (name, tol) in [("rtol", &self.rtol), ("atol", &self.atol)] {
            if let Some(n) = tol.components() {
                if n != dim {
                    return bad(
                        if name == "rtol" {
                            "rtol length"
                        } else {
                            "atol length"
                        },
                        n as f64,
                    );
                }
            }
            for &v in tol.values() {
                if !(v.is_finite() && v >= 0.0) {
                    return bad(if name == "rtol" { "rtol" } else { "atol" }, v);
                }
            }
        }
        for i in 0..dim {
            if self.rtol.get(i) == 0.0 && self.atol.get(i) == 0.0 {
                return bad("rtol and atol both zero for component", i as f64);
            }
        }
        if let Some(h) = self.h_init {
            if !(h.is_finite() && h > 0.0) {
                return bad("h_init", h);
            }
        }
        if self.h_max.is_nan() || self.h_max <= 0.0 {
            return bad("h_max", self.h_max);
        }
        if !(self.safety > 0.0 && self.safety <= 1.0) {
            return bad("safety", self.safety);
        }
        if !(self.fac_min > 0.0 && self.fac_min < 1.0) {
            return bad("fac_min", self.fac_min);
        }
        if !(self.fac_max > 1.0 && self.fac_max.is_finite()) {
            return bad("fac_max", self.fac_max);
        }
        if !(self.beta >= 0.0 && self.beta < 0.2) {
            return bad("beta", self.beta);
        }
        if !(self.event_rtol > 0.0 && self.event_rtol < 1e-3) {
            return bad("event_rtol", self.event_rtol);
        }
        if !(self.zeno_window >= 0.0 && self.zeno_window.is_finite()) {
            return bad("zeno_window", self.zeno_window);
        }
        if self.zeno_max_jumps == 0 {
            return bad("zeno_max_jumps", 0.0);
        }
        Ok(())
    }
}
