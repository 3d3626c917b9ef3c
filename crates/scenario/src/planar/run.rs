//! Running a planar scenario into a directory: `trajectory.csv`, `events.csv`,
//! `summary.json` and `scenario.toml`, each written whole under a temporary name and renamed
//! (the one-dimensional run's claim, storage and provenance components). A failed run keeps
//! `trajectory.partial.csv` and `events.partial.csv` and says `"status": "failed"`.

use std::path::{Path, PathBuf};

use oosim_controllers::thruster::G0;
use oosim_hybrid::Simulator;
use oosim_plants::planar::PlumeHit;
use serde::Serialize;

use super::build::PlanarLoop;
use super::config::PlanarScenario;
use super::record::{actuator, PlanarRecorder};
use crate::run::{
    claim, Layout, OutputFiles, Provenance, RunError, Storage, OOSIM_VERSION, RUN_FILES,
};

/// One thruster the plume rule disabled, in `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DisabledRecord {
    /// `robot<j>.thruster<k>` (1-based).
    pub actuator: String,
    /// Why: `plume meets the body` or `plume meets robot<j>`.
    pub reason: String,
}

/// One enabled thruster's figures, in `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThrusterRecord {
    /// `robot<j>.thruster<k>` (1-based).
    pub actuator: String,
    /// `integral |u| dt` (N s).
    pub impulse: f64,
    /// Time it delivered force (s).
    pub on_time: f64,
    /// Delivered turn-ons.
    pub firings: u64,
}

/// One reaction wheel's figures, in `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelRecord {
    /// `robot<j>` (1-based): the robot the wheel is on.
    pub robot: String,
    /// The largest `|h|` (N m s) of its momentum relative to the robot, sampled at every
    /// step's end and midpoint and at events.
    pub peak_momentum: f64,
    /// Its momentum at the end (N m s).
    pub final_momentum: f64,
    /// The peak momentum as a speed relative to the robot (rad/s), where its inertia is given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_speed: Option<f64>,
    /// Times it reached its momentum limit and became full (events of kind `wheel_full`).
    pub full_events: u64,
}

/// `summary.json` of a planar run (docs/outputs.md, "Planar runs").
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanarSummary {
    /// Scenario name.
    pub name: String,
    /// Always `"planar"`.
    pub plant: &'static str,
    /// The oosim version that ran it.
    pub oosim_version: &'static str,
    /// SHA-256 of the scenario file's bytes (hex).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scenario_sha256: Option<String>,
    /// `"ok"` or `"failed"`.
    pub status: &'static str,
    /// Why the run failed, if it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Simulated time reached (s).
    pub t_end: f64,
    /// Number of robots.
    pub robots: usize,
    /// Thrusters the plume rule disabled, and why.
    pub disabled_thrusters: Vec<DisabledRecord>,
    /// Every enabled thruster.
    pub thrusters: Vec<ThrusterRecord>,
    /// Total impulse (N s).
    pub thruster_impulse: f64,
    /// Propellant `impulse / (Isp g0)` (kg), where `thrusters.isp` is given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub propellant_mass: Option<f64>,
    /// Total delivered turn-ons.
    pub firings: u64,
    /// `integral sum |p_k| dt` (J), `p_k` the power of thruster `k`'s force.
    pub thruster_work: f64,
    /// `integral sum max(P_j, 0) dt` (J).
    pub manipulator_energy: f64,
    /// `integral sum P_j dt` (J).
    pub manipulator_energy_recuperated: f64,
    /// `sqrt((1/T) integral ex^2 + ey^2 dt)` (m).
    pub rms_position_error: f64,
    /// `sqrt((1/T) integral etheta^2 dt)` (rad).
    pub rms_attitude_error: f64,
    /// Final body pose error `(x, y, theta) - reference` (m, m, rad).
    pub final_body_error: [f64; 3],
    /// Times a grasp crossed its robot's reach (events of kind `reach`).
    pub reach_events: u64,
    /// Every reaction wheel (absent without wheels).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub wheels: Vec<WheelRecord>,
    /// Always `"dp5"`.
    pub engine: &'static str,
    /// Accepted steps.
    pub steps: u64,
    /// Rejected step attempts.
    pub rejected_steps: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Integrator events.
    pub events: u64,
}

/// Runs `scenario` (checked by the loader) and writes its outputs into `dir`.
pub fn run_planar_to_dir(
    scenario: &PlanarScenario,
    dir: &Path,
    provenance: &Provenance,
) -> Result<(PlanarSummary, OutputFiles), RunError> {
    let lock = claim(
        dir,
        Layout {
            files: RUN_FILES,
            dirs: &[],
        },
    )?;
    let (mut model, mut mode) =
        PlanarLoop::new(scenario.to_setup()).expect("a checked planar scenario assembles");
    let mut z = model.initial_state(0.0);
    let mut recorder = PlanarRecorder::new(&model, scenario.output.step, scenario.duration);
    let mut sim = Simulator::new(scenario.solver_config());
    let result = sim.run(
        &mut model,
        0.0,
        &mut z,
        &mut mode,
        scenario.duration,
        &mut recorder,
    );
    let stats = sim.stats();
    let (t_end, error) = match &result {
        Ok(o) => (o.t, None),
        Err(e) => (e.time().unwrap_or(0.0), Some(e.to_string())),
    };
    let summary = summarize(
        scenario, &model, &z, &recorder, t_end, error, provenance, stats,
    );
    let storage = Storage::disk();
    let failed = summary.error.is_some();
    let (events, trajectory) = if failed {
        ("events.partial.csv", "trajectory.partial.csv")
    } else {
        ("events.csv", "trajectory.csv")
    };
    let write = |name: &str, bytes: &[u8]| -> Result<PathBuf, RunError> {
        let path = lock.dir().join(name);
        storage
            .write_atomic(&path, bytes)
            .map_err(|source| RunError::Write {
                path: path.clone(),
                source,
            })?;
        Ok(path)
    };
    let files = OutputFiles {
        events: write(events, recorder.events.as_bytes())?,
        trajectory: write(trajectory, recorder.trajectory.as_bytes())?,
        summary: {
            let mut json = serde_json::to_string_pretty(&summary).expect("summary serializes");
            json.push('\n');
            write("summary.json", json.as_bytes())?
        },
    };
    let mut resolved = provenance.header.clone();
    resolved.push_str(&resolved_toml(scenario));
    write("scenario.toml", resolved.as_bytes())?;
    Ok((summary, files))
}

#[allow(clippy::too_many_arguments)]
fn summarize(
    scenario: &PlanarScenario,
    model: &PlanarLoop,
    z: &[f64],
    recorder: &PlanarRecorder,
    t_end: f64,
    error: Option<String>,
    provenance: &Provenance,
    stats: oosim_hybrid::Stats,
) -> PlanarSummary {
    let disabled_thrusters = model
        .disabled()
        .iter()
        .map(|d| DisabledRecord {
            actuator: actuator(d.robot, d.thruster),
            reason: match d.hits {
                PlumeHit::Body => "plume meets the body".to_owned(),
                PlumeHit::Robot(j) => format!("plume meets robot{}", j + 1),
            },
        })
        .collect();
    let mut thrusters = Vec::new();
    for (j, on) in model.enabled().iter().enumerate() {
        for (k, &orig) in on.iter().enumerate() {
            let q = model.impulse_index(j, k);
            thrusters.push(ThrusterRecord {
                actuator: actuator(j, orig),
                impulse: z[q],
                on_time: z[q + 1],
                firings: recorder.firings[j][k],
            });
        }
    }
    let impulse: f64 = thrusters.iter().map(|t| t.impulse).sum();
    let firings = thrusters.iter().map(|t| t.firings).sum();
    let w = model.work_index();
    let rms = |v: f64| {
        if t_end > 0.0 {
            (v.max(0.0) / t_end).sqrt()
        } else {
            0.0
        }
    };
    let d = model.desired_at(t_end, z);
    let wheels = model
        .plant()
        .wheels()
        .enumerate()
        .map(|(n, (j, w, i))| {
            let peak = recorder.peak_wheel_momentum[n].max(z[i].abs());
            WheelRecord {
                robot: format!("robot{}", j + 1),
                peak_momentum: peak,
                final_momentum: z[i],
                peak_speed: w.speed(peak),
                full_events: recorder.wheel_full_events[n],
            }
        })
        .collect();
    PlanarSummary {
        name: scenario.name.clone(),
        plant: "planar",
        oosim_version: OOSIM_VERSION,
        scenario_sha256: provenance.scenario_sha256.clone(),
        status: if error.is_some() { "failed" } else { "ok" },
        error,
        t_end,
        robots: model.plant().robot_count(),
        disabled_thrusters,
        thrusters,
        thruster_impulse: impulse,
        propellant_mass: scenario.thrusters.isp.map(|isp| impulse / (isp * G0)),
        firings,
        thruster_work: z[w],
        manipulator_energy: z[w + 1],
        manipulator_energy_recuperated: z[w + 2],
        rms_position_error: rms(z[w + 3]),
        rms_attitude_error: rms(z[w + 4]),
        final_body_error: [z[0] - d[0], z[1] - d[1], z[2] - d[2]],
        reach_events: recorder.reach_events,
        wheels,
        engine: "dp5",
        steps: stats.steps,
        rejected_steps: stats.rejected_steps,
        rhs_evals: stats.rhs_evals,
        events: stats.events,
    }
}

/// The planar scenario as resolved, every key written out with its value (defaults included),
/// as TOML that the planar loader reads back to an equal [`PlanarScenario`]: the one
/// serialiser of a planar `scenario.toml` (`oosim run`, `oosim init --kind planar`).
pub fn resolved_toml(scenario: &PlanarScenario) -> String {
    toml::to_string(scenario).expect("a validated planar scenario always serialises")
}
