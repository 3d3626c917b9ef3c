//! The per-robot wrench columns of a planar `trajectory.csv` against an independent
//! evaluation: the command recomputed by the control law from the row's state, the allocated
//! wrench as the sum of the firing thrusters' wrenches and as a brute-force minimiser of the
//! allocation cost over every subset.

#![allow(clippy::needless_range_loop)] // the three wrench axes read best indexed

use oosim_controllers::planar::{AllocatedThruster, Allocation, AllocationConfig, RobotCommand};
use oosim_scenario::planar::{run_planar_to_dir, PlanarControl, PlanarLoop, PlanarScenario};
use oosim_scenario::run::Provenance;

fn load(name: &str) -> PlanarScenario {
    let path = format!("../../scenarios/planar/{name}.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    PlanarScenario::from_toml_str(&text, &path).unwrap_or_else(|e| panic!("{e}"))
}

/// The trajectory's header and rows.
fn trajectory(s: &PlanarScenario, tag: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let dir = std::env::temp_dir().join(format!("oosim-wrench-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let prov = Provenance::default();
    run_planar_to_dir(s, &dir, &prov).unwrap();
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn wrench_columns_match_the_control_law_and_a_brute_force_allocation() {
    let s = load("slew90_three_robots");
    // No lag, no minimum on-time: the firing valves are the chosen subset.
    assert_eq!((s.thrusters.lag, s.thrusters.min_on_time), (0.0, 0.0));
    let setup = s.to_setup();
    let (model, _) = PlanarLoop::new(setup.clone()).unwrap();
    let (header, rows) = trajectory(&s, "slew");
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
    };
    let n = setup.plant.robot_count();
    let dim = setup.plant.dim();
    let config = AllocationConfig {
        torque_length: s.allocation.torque_length,
        propellant_weight: s.allocation.propellant_weight,
    };
    let mut checked = 0;
    let mut firing_rows = 0;
    for row in &rows {
        let t = row[0];
        // Away from the reference's corners (10, 20, 30 s), where it is evaluated from the left.
        if [0.0, 10.0, 20.0, 30.0].iter().any(|c| (t - c).abs() < 0.05) {
            continue;
        }
        if (t * 10.0).round() as i64 % 37 != 0 && !(14.0..16.0).contains(&t) {
            continue;
        }
        let desired = [0, 1, 2].map(|a| setup.references[a].desired(t));
        let mut out = vec![RobotCommand::default(); n];
        let PlanarControl::Backstepping(law) = &setup.controller else {
            panic!("slew90_three_robots runs the backstepping law");
        };
        law.output(&setup.plant, &row[1..=dim], &desired, &mut out);
        for j in 0..n {
            let p = format!("robot{}_", j + 1);
            let cmd = ["cmd_fx", "cmd_fy", "cmd_tz"].map(|c| row[col(&format!("{p}{c}"))]);
            let alloc = ["alloc_fx", "alloc_fy", "alloc_tz"].map(|c| row[col(&format!("{p}{c}"))]);
            for a in 0..3 {
                let tol = 1e-9 * (1.0 + out[j].thrust[a].abs());
                assert!(
                    (cmd[a] - out[j].thrust[a]).abs() < tol,
                    "t {t} robot {j} axis {a}: column {} law {}",
                    cmd[a],
                    out[j].thrust[a]
                );
            }
            // The firing thrusters' summed wrench.
            let mounts = &setup.thrusters[j].mounts;
            let enabled = &model.enabled()[j];
            let mut fired = [0.0; 3];
            let mut any = false;
            for &k in enabled {
                if row[col(&format!("robot{}.thruster{}", j + 1, k + 1))] == 1.0 {
                    any = true;
                    let w = mounts[k].wrench();
                    for a in 0..3 {
                        fired[a] += w[a];
                    }
                }
            }
            firing_rows += usize::from(any);
            for a in 0..3 {
                assert!((alloc[a] - fired[a]).abs() < 1e-12, "t {t} robot {j}");
            }
            // A brute-force minimiser of the cost (hysteresis 0 here) has the same wrench.
            let thrusters: Vec<AllocatedThruster> = enabled
                .iter()
                .map(|&k| AllocatedThruster {
                    wrench: mounts[k].wrench(),
                    force: mounts[k].force,
                    trigger: s.thrusters.trigger,
                    hysteresis: 0.0,
                })
                .collect();
            let allocation = Allocation::new(&thrusters, config).unwrap();
            let best = (0..1u16 << enabled.len())
                .map(|m| (allocation.cost(m, cmd), m))
                .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a });
            let chosen = (0..1u16 << enabled.len())
                .find(|&m| allocation.wrench(m) == alloc)
                .expect("the allocated wrench is a subset's");
            assert!(
                allocation.cost(chosen, cmd) <= best.0 + 1e-9 * (1.0 + best.0.abs()),
                "t {t} robot {j}: chosen cost {} against the best {}",
                allocation.cost(chosen, cmd),
                best.0
            );
        }
        checked += 1;
    }
    assert!(checked >= 10, "{checked} rows checked");
    assert!(firing_rows >= 1, "no row with a thruster firing");
}
