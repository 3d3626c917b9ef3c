//! The key documentation against every shipped scenario file, 1-D and planar.

use super::*;

/// The scenario at `path` as the serialiser of its `scenario.toml` writes it: the 1-D
/// loader's, or the planar one's for `[plant] kind = "planar"`.
fn resolved(path: &std::path::Path) -> String {
    let src = std::fs::read_to_string(path).unwrap();
    if oosim_scenario::planar::is_planar(&src) {
        let (s, _) = oosim_scenario::planar::PlanarScenario::from_path(path).unwrap();
        toml::to_string(&s).unwrap()
    } else {
        let loaded = oosim_scenario::Scenario::from_path(path).unwrap();
        oosim_scenario::run::resolved_toml(&loaded.scenario)
    }
}

/// Every key of every scenario shipped (all plant, controller and reference kinds, the
/// planar files included), as the serialiser of scenario.toml writes it, has a line in
/// the table.
#[test]
fn every_key_of_the_shipped_scenarios_is_documented() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let (mut files, mut planar) = (0, 0);
    for dir in ["paper", "examples", "planar"] {
        for entry in std::fs::read_dir(root.join(dir)).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_none_or(|e| e != "toml") {
                continue;
            }
            files += 1;
            planar += usize::from(dir == "planar");
            let text = commented(&resolved(&path));
            let lines: Vec<&str> = text.lines().collect();
            for (i, line) in lines.iter().enumerate() {
                if line.contains(" = ") && !line.starts_with('#') {
                    assert!(
                        i > 0 && lines[i - 1].starts_with("# "),
                        "{}: `{line}` has no comment",
                        path.display()
                    );
                }
            }
        }
    }
    assert!(files >= 10 && planar >= 6, "{files} {planar}");
}

/// The comment right above the first line of `text` that starts with `key = ` after the
/// header `header`.
fn comment_above<'a>(text: &'a str, header: &str, key: &str) -> &'a str {
    let lines: Vec<&str> = text.lines().collect();
    let start = lines.iter().position(|l| *l == header).unwrap();
    let i = (start..lines.len())
        .find(|&i| lines[i].starts_with(&format!("{key} = ")))
        .unwrap();
    lines[i - 1]
}

/// A planar file gets the planar lines where the meaning differs from 1-D, radians on the
/// attitude reference, each array element's own optional keys, and no 1-D-only key.
#[test]
fn planar_files_get_the_planar_lines() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/planar");
    let text = commented(&resolved(&root.join("collinear_fig11ac_pd.toml")));
    let lag = comment_above(&text, "[thrusters]", "lag");
    assert!(
        lag.contains("every thruster, s") && !lag.contains("thruster2"),
        "{lag}"
    );
    let step = comment_above(&text, "[output]", "step");
    assert!(step.contains("> 0; default 0.1"), "{step}");
    let method = comment_above(&text, "[solver]", "method");
    assert!(method.contains("\"exact\" is refused"), "{method}");
    let theta = comment_above(&text, "[reference.theta]", "position");
    assert!(theta.starts_with("# (theta: rad in place of m)"), "{theta}");
    let x = comment_above(&text, "[reference.x]", "accel");
    assert!(x.starts_with("# trapezoid acceleration, m/s^2"), "{x}");
    assert!(x.ends_with("towards -x"), "{x}");
    // Each axis names its own direction.
    let text_y = commented(&resolved(&root.join("four_robots_diagonal.toml")));
    let y = comment_above(&text_y, "[reference.y]", "accel");
    assert!(y.ends_with("towards -y"), "{y}");
    let text_theta = commented(&resolved(&root.join("slew90_three_robots.toml")));
    let theta = comment_above(&text_theta, "[reference.theta]", "accel");
    assert!(theta.ends_with("towards negative theta"), "{theta}");
    // Four thrusters without their own force: each lists it; both robots have a torque
    // limit and their thrusters, so neither is listed as absent.
    assert_eq!(text.matches("# force (optional, absent here)").count(), 4);
    assert!(!text.contains("# torque_limit (optional"), "{text}");
    assert!(!text.contains("# thrusters (optional"), "{text}");
    assert!(!text.contains("settling_band") && !text.contains("# file (optional"));
    // The default layout: the robots list their optional thrusters table.
    let text = commented(&resolved(&root.join("slew90_three_robots.toml")));
    assert_eq!(
        text.matches("# thrusters (optional, absent here)").count(),
        3
    );
}

/// A kind-specific line wins over the general one, and a key of another kind has none.
#[test]
fn the_documentation_follows_the_kinds_of_the_file() {
    let rigid = ["rigid_body".to_owned()];
    let free = ["free_flyers".to_owned()];
    assert!(doc_of("plant.body_mass", &rigid)
        .unwrap()
        .doc
        .contains("whole assembly"));
    assert!(doc_of("plant.body_mass", &free)
        .unwrap()
        .doc
        .contains("passive body"));
    assert!(doc_of("initial.x1", &rigid).is_none());
    assert!(doc_of("thrusters.nonsense", &free).is_none());
    let text = commented("[initial]\n");
    assert!(!text.contains("x1"), "{text}");
    assert!(text.contains("# x0 (optional"), "{text}");
}
