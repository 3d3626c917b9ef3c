//! `summary.json`: the run's figures, as defined in docs/outputs.md ("summary.json").

use serde::Serialize;

/// What one run measured. Integrals are quadratures carried with the state; extrema are
/// located as events (zeros of the derivative), not sampled.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub name: String,
    /// The oosim version that ran it.
    pub oosim_version: &'static str,
    /// SHA-256 of the scenario file's bytes (hex); absent for a scenario built in memory.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scenario_sha256: Option<String>,
    /// The loader's warnings (`code`, `key`, `message`).
    pub warnings: Vec<super::WarningRecord>,
    /// `"ok"` or `"failed"`.
    pub status: &'static str,
    /// Why the run failed, if it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Simulated time reached (s).
    pub t_end: f64,
    /// `max |e0|` over the run (m), `e0 = x0 - xd`.
    pub max_abs_body_error: f64,
    /// `sqrt((1/T) integral e0^2 dt)` (m).
    pub rms_body_error: f64,
    /// `e0` at the end (m).
    pub final_body_error: f64,
    /// `integral |u1| + |u2| dt` (N s): the propellant proxy.
    pub thruster_impulse: f64,
    /// Impulse per thruster `[thruster1, thruster2]` (N s).
    pub thruster_impulse_each: [f64; 2],
    /// Propellant mass `impulse / (Isp g0)` (kg), where `thrusters.isp` is given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub propellant_mass: Option<f64>,
    /// Delivered turn-ons of both thrusters (a sliding phase counts its entry once).
    pub firings: u64,
    /// Turn-ons per thruster.
    pub firings_each: [u64; 2],
    /// Time each thruster delivered force `[s, s]` (duty-weighted while sliding).
    pub thruster_on_time: [f64; 2],
    /// Number of Filippov sliding phases (an ideal relay's chattering limit).
    pub sliding_phases: u64,
    /// Total time spent sliding (s).
    pub sliding_time: f64,
    /// `integral |u1 v1| + |u2 v2| dt` (J).
    pub thruster_work: f64,
    /// Manipulator energy without recuperation, `integral max(P1,0) + max(P2,0) dt` (J).
    pub manipulator_energy: f64,
    /// Manipulator energy with recuperation, `integral P1 + P2 dt` (J).
    pub manipulator_energy_recuperated: f64,
    /// Smallest robot-body distances `[d1, d2]` (m); absent for the rigid body.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distance_min: Option<[f64; 2]>,
    /// Largest robot-body distances `[d1, d2]` (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distance_max: Option<[f64; 2]>,
    /// Manipulator reach `xm` (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reach: Option<f64>,
    /// Times a distance left `(0, reach)`.
    pub reach_violations: u64,
    /// The first time a distance left `(0, reach)`, absent if none did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_reach_violation: Option<ReachViolation>,
    /// Whether both distances stayed inside `(0, reach)` throughout.
    pub within_reach: bool,
    /// The metrics people report (settling, overshoot, peak forces, opposing firing, the
    /// impulse per phase; docs/outputs.md, "Metrics"), one block of keys.
    #[serde(flatten)]
    pub metrics: super::MetricFigures,
    /// The contacts of a run with stops (`manipulators.stops = true`); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contacts: Option<ContactSummary>,
    /// The engine that propagated the loop: `"exact"` or `"dp5"` (`solver.method`).
    pub engine: &'static str,
    /// Accepted integrator steps.
    pub steps: u64,
    /// Rejected step attempts.
    pub rejected_steps: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Integrator events (guards of every kind, time events, sliding starts and ends).
    pub events: u64,
    /// Wall time of the simulation alone (s), without reading or writing files; 0 when the
    /// run was asked for reproducible bytes.
    pub solver_seconds: f64,
}

/// Where the robots first left the manipulator reach.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReachViolation {
    /// Time of the crossing (s).
    pub t: f64,
    /// `distance1` or `distance2`: the robot whose distance left `(0, reach)`.
    pub distance: &'static str,
    /// The distance at the crossing (m): 0 or the reach, to the event tolerance.
    pub value: f64,
}

/// What the contacts did (docs/outputs.md, "summary.json"), per arm `[arm1, arm2]`.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct ContactSummary {
    /// Impacts at the stops, simulated one by one (an accumulation's closed-form rest not
    /// counted).
    pub impacts: [u64; 2],
    /// The largest impact impulse on a robot (N s); 0 without impacts.
    pub largest_impact_impulse: f64,
    /// Kinetic energy the impacts (and accumulations) dissipated (J).
    pub impact_energy_dissipated: f64,
    /// Chattering series summed in closed form.
    pub accumulations: [u64; 2],
    /// Time locked at a stop (s).
    pub time_locked: [f64; 2],
    /// Time out of contact, a push arm beyond full extension (s).
    pub time_out_of_contact: [f64; 2],
    /// Push contacts lost at full extension.
    pub contact_losses: [u64; 2],
}

impl ContactSummary {
    /// Whether neither arm ever reached a stroke end: no impact, no lock, no contact lost.
    pub fn stayed_in_stroke(&self) -> bool {
        self.impacts == [0, 0]
            && self.time_locked == [0.0, 0.0]
            && self.contact_losses == [0, 0]
            && self.accumulations == [0, 0]
    }
}
