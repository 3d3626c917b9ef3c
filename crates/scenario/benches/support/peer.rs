//! A peer to compare with: the closed loop integrated by `ode_solvers`' Dopri5 (the same
//! Dormand–Prince 5(4) pair, from another crate), with the thruster switchings found the way
//! a user of that crate would find them: its `solout` hook stops the integration at the first
//! accepted step whose end shows a sign change of a thruster guard in its direction, and the
//! crossing is located by the Illinois method on the crate's own continuous output (its
//! order-4 dense output) to 1e-13 s. Then the reset map runs and a new Dopri5 starts there.
//! Time events (reference corners, valve timers) are segment ends. The loop is
//! `generic_peer.rs`'s; this file records the thruster switchings on it.
//!
//! Only what moves the state is an event here: thruster guards (and manipulator saturation
//! kinks, which change the flow). The kinks of the energy and work integrands and the observe
//! guards do not change the trajectory, so the peer ignores them, which favours it.
#![allow(dead_code)]

use oosim_scenario::assemble::ClosedLoop;
use oosim_scenario::Scenario;

use crate::generic_peer;

/// What the peer run gives: thruster switchings `(t, thruster, on)`, RHS evaluations and
/// accepted steps.
#[derive(Debug, Clone, Default)]
pub struct PeerRun {
    /// Thruster switchings `(t (s), thruster index, on)`.
    pub events: Vec<(f64, usize, bool)>,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Accepted steps.
    pub steps: u64,
}

/// Runs the scenario's closed loop with `ode_solvers::Dopri5` at the scenario's tolerances.
pub fn run(s: &Scenario) -> PeerRun {
    let (mut model, mut x, mut mode) = ClosedLoop::from_scenario(s, 0).expect("assembles");
    let mut events = Vec::new();
    // The thrust before the initial jump counts as off: a thruster on after it switched on at 0.
    let mut thrust = [0.0; 2];
    let run = generic_peer::run_observed(
        &mut model,
        &mut x,
        &mut mode,
        s.duration,
        (s.solver.rtol, s.solver.atol),
        |t, mode| {
            let now = mode.thrust();
            for k in 0..2 {
                if (thrust[k] != 0.0) != (now[k] != 0.0) {
                    events.push((t, k, now[k] != 0.0));
                }
            }
            thrust = now;
        },
    );
    PeerRun {
        events,
        rhs_evals: run.rhs_evals,
        steps: run.steps,
    }
}
