//! # oosim-hybrid: an event-driven integrator for hybrid systems
//!
//! A hybrid system flows continuously, `x' = f(t, x, mode)`, until one of its guards
//! `g_i(t, x, mode)` crosses zero in its declared direction or a scheduled time event is
//! reached; then its reset map may change the discrete `mode` and the state `x`.
//!
//! This crate integrates such systems with an adaptive Dormand–Prince 5(4) stepper
//! ([`dopri`]) and locates every guard crossing on each accepted step's continuous extension
//! (order-4 dense output) with a bracketing Illinois root finder ([`root`]), so event times are
//! resolved to a few ulps of the interpolant's zero, not to a time grid, and locating an
//! event costs no extra right-hand-side evaluation.
//!
//! Models that are affine within each mode ([`AffineModel`]) can instead be propagated exactly
//! ([`Simulator::run_affine`], [`exact`]): each segment is `expm(M s) z0` on an augmented
//! state, and every guard crossing is isolated with a certificate, in the same event loop.
//!
//! It handles what an ideal relay does: when both sides of a switching surface point into it,
//! the [`Simulator`] continues along the surface with the Filippov convex combination
//! instead of chattering ([`sliding`]), and a Zeno accumulation of jumps stops with a typed
//! error ([`SimError::Zeno`]) instead of hanging.
//!
//! The crate knows nothing of space or thrusters: models are written against the
//! [`HybridModel`] trait. See `docs/integrator.md` in the repository for the algorithm, the
//! guarantees and the limitations.
//!
//! ```
//! use oosim_hybrid::{Direction, GuardKind, GuardSpec, HybridModel, Jump, JumpAction, SolverConfig, Simulator};
//!
//! /// A ball dropped from 1 m that stops when it first hits the floor (g = 9.81 m/s^2).
//! struct Drop;
//! impl HybridModel for Drop {
//!     type Mode = ();
//!     fn dim(&self) -> usize { 2 }
//!     fn flow(&self, _t: f64, x: &[f64], _m: &(), dx: &mut [f64]) { dx[0] = x[1]; dx[1] = -9.81; }
//!     fn guard_count(&self) -> usize { 1 }
//!     fn guard_spec(&self, _i: usize, _m: &()) -> Option<GuardSpec> {
//!         Some(GuardSpec::new("floor", Direction::Falling, GuardKind::Terminal))
//!     }
//!     fn guard(&self, _i: usize, _t: f64, x: &[f64], _m: &()) -> f64 { x[0] }
//!     fn jump(&mut self, _j: Jump, _t: f64, _x: &mut [f64], _m: &mut ()) -> JumpAction { JumpAction::Continue }
//! }
//! let mut sim = Simulator::new(SolverConfig::default());
//! let out = sim.run(&mut Drop, 0.0, &mut [1.0, 0.0], &mut (), 10.0, &mut ()).unwrap();
//! assert!((out.t - (2.0f64 / 9.81).sqrt()).abs() < 1e-10);
//! ```
#![warn(missing_docs)]

pub mod affine;
mod chord;
pub mod config;
pub mod dense;
pub mod dopri;
pub mod error;
mod events;
pub mod exact;
pub mod known;
pub mod model;
pub mod observer;
mod quadrature;
pub mod root;
pub mod simulator;
pub mod sliding;
pub mod stats;
mod step_control;

pub use affine::{AffineModel, GuardRows, QuadratureTerm};
pub use config::{ErrorNorm, SolverConfig, Tolerance};
pub use dense::{ContinuousExtension, DenseOutput};
pub use error::SimError;
pub use model::{Direction, GuardKind, GuardSpec, HybridModel, Jump, JumpAction, SlidingPolicy};
pub use observer::{EventKind, EventRecord, Observer, StepView};
pub use simulator::{EndReason, Outcome, Simulator};
pub use stats::Stats;
