//! With `manipulators.stops = false` and `contact = "grasp"` (the flag-only reach) every
//! scenario file of scenarios/examples and scenarios/paper gives the same `trajectory.csv`
//! and `events.csv`, byte for byte, as before contacts and end stops existed: the SHA-256 of
//! each file below was recorded by running the `oosim` binary of the commit before them
//! (`oosim run --reproducible`) on the same files (without their `[manipulators]` table, which
//! that version did not know). The summary is not hashed: other fields join it over time.

use oosim_scenario::config::Contact;
use oosim_scenario::run::{run_to_dir, sha256_hex, RunOptions};
use oosim_scenario::Scenario;

mod common;

/// (file under scenarios/, SHA-256 of trajectory.csv, SHA-256 of events.csv).
const BEFORE_CONTACTS: &[(&str, &str, &str)] = &[
    (
        "paper/fig03_pd_limit_cycle.toml",
        "b424c20d7507fb327344b17520b14eb0ae710a963c47c227901abc0cef5e3912",
        "a35a49e1e41cba8237a779aea1693f37cd5d29e56710d8c342e9a841f8c82b80",
    ),
    (
        "paper/fig05_06_trapezoid.toml",
        "16a74c67ea400d35358d84927781ce3109d9a7257c2ccdd4359cc6fac2a94dbd",
        "00e6c2a92bffa45b3d2a555e126054a7ddbd0e0f12b4f2589147073a9ef5be1f",
    ),
    (
        "paper/fig07_08_sine.toml",
        "d603526fbd8fce10c1b6b655e0df842dd835b1c3b9f7d08440fbf331374fe0c3",
        "bfe713c2f37daa755eabbd156496c613a1294f46f2816fd50e8c5a9c843f442f",
    ),
    (
        "paper/fig09_10_robust.toml",
        "2076703df7a8118fb8e11fe4b7288d56dcf03ba336ccbc6fad997e06a68cd278",
        "12324cf64a906f77b8647023762d3c3f32e8c0c140aa2af3b61bdb6bceeaaeda",
    ),
    (
        "paper/fig11ac_pd_trapezoid.toml",
        "1546edd1ee2537b1dabb786a77c210a85733b2765069d1f68b31a6b212a803df",
        "f865f19becfbd81ddfab39c39b80665c3d33432d0450d4e6833751d6e2fc3d41",
    ),
    (
        "paper/fig11bd_manipulators_trapezoid.toml",
        "16a74c67ea400d35358d84927781ce3109d9a7257c2ccdd4359cc6fac2a94dbd",
        "00e6c2a92bffa45b3d2a555e126054a7ddbd0e0f12b4f2589147073a9ef5be1f",
    ),
    (
        "examples/minimal.toml",
        "9a5e7fec46426a50a610161a502bf3c4d4c7520b8e2885f08f11b34eec606271",
        "9dc2ebd7f2caba489235b23662bd1f56017c825c1e0356a092320c620803cc58",
    ),
    (
        "examples/sampled_backstepping.toml",
        "c68b1f8c5de1cd54e888b45b9769cd042e45e103b218df6ec9dc5ff8423db87a",
        "7252948bf8e2a2094dcb97b4676ff4c55d50369efa3ff65e6cec775ce092f6c4",
    ),
    (
        "examples/schmitt_trigger.toml",
        "27c7e4d51219fc46c4021a4582bc874f56fc8c4d8235b3c1236bea17b656d0bf",
        "916bd4b60231653f2db92734f24c944f531a8b2e46749defc6143330ac69ae4b",
    ),
    (
        "examples/sine_from_rest.toml",
        "5645cc7fae9664a78c91d8d5f575c7a5942bb2803667bc3bce1ea5eba4d47376",
        "fb9a711d29518a1fcad8b980e359a157d3ab529fc70c9f49a35877394d723567",
    ),
];

/// Files written when contacts already existed: there are no earlier outputs to compare.
const NEWER: &[&str] = &["examples/waypoints_sine.toml"];

/// Files whose outputs changed on purpose since: `ideal_relay_pd` slides to rest, and its DP5
/// run used to leave the sliding phase at 44.7 s where its integration error first turned the
/// off side's rate negative; with the sliding exit margin (docs/integrator.md, "Sliding
/// modes") it slides to the end, as its exact solution does (`engine_agreement.rs`).
const CHANGED: &[&str] = &["examples/ideal_relay_pd.toml"];

#[test]
fn flag_only_reach_reproduces_the_outputs_from_before_contacts_byte_for_byte() {
    let root = common::workspace_root().join("scenarios");
    let files: Vec<_> = common::scenario_files()
        .into_iter()
        .filter(|p| p.starts_with(root.join("examples")) || p.starts_with(root.join("paper")))
        .collect();
    for f in &files {
        let rel = f
            .strip_prefix(&root)
            .unwrap()
            .to_string_lossy()
            .into_owned();
        assert!(
            BEFORE_CONTACTS.iter().any(|(b, _, _)| *b == rel)
                || NEWER.contains(&rel.as_str())
                || CHANGED.contains(&rel.as_str()),
            "{rel}: a scenario file without a recorded hash (or not listed as newer or changed)"
        );
    }
    for (file, trajectory, events) in BEFORE_CONTACTS {
        let mut s = Scenario::from_path(&root.join(file))
            .unwrap_or_else(|e| panic!("{e}"))
            .scenario;
        s.manipulators.stops = false;
        s.manipulators.contact = Contact::Grasp;
        let out = std::env::temp_dir().join(format!(
            "oosim-flag-only-{}-{}",
            std::process::id(),
            file.replace('/', "-")
        ));
        let _ = std::fs::remove_dir_all(&out);
        let options = RunOptions {
            reproducible: true,
            ..RunOptions::default()
        };
        run_to_dir(&s, &out, options).unwrap_or_else(|e| panic!("{file}: {e}"));
        let hash = |f: &str| sha256_hex(&std::fs::read(out.join(f)).unwrap());
        assert_eq!(
            hash("trajectory.csv"),
            *trajectory,
            "{file}: trajectory.csv changed"
        );
        assert_eq!(hash("events.csv"), *events, "{file}: events.csv changed");
        std::fs::remove_dir_all(&out).unwrap();
    }
}
