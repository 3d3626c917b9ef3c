//! `controller.preload` (docs/contacts.md, "Preload"): the squeeze is net zero on the body, each
//! robot carries its reaction (`-P` on the left robot, `+P` on the right), and the consistent
//! law's feed-forward `c1 += P`, `c2 -= P` gives it back to the thrusters, so with proportional
//! thrusters the flow is the same as without preload; the paper's law leaves it to the robots.

use oosim_hybrid::HybridModel;
use oosim_scenario::assemble::ClosedLoop;
use oosim_scenario::Scenario;

const P: f64 = 17.5;

fn flow(law: &str, preload: f64) -> Vec<f64> {
    let src = format!(
        r#"
name = "preload"
duration = 10.0
[controller]
kind = "backstepping"
thrust_law = "{law}"
preload = {preload}
[reference]
kind = "sine"
amplitude = 2.0
omega = 0.1
[initial]
x0 = 0.1
v0 = 0.05
x1 = -1.3
v1 = 0.2
x2 = 1.7
v2 = -0.1
"#
    );
    let s = Scenario::from_toml_str(&src, "preload.toml")
        .unwrap()
        .scenario;
    let (m, x, mut mode) = ClosedLoop::from_scenario(&s, 0).unwrap();
    let mut m = m.with_proportional_thrusters();
    let mut x = x;
    m.jump(oosim_hybrid::Jump::Initial, 0.0, &mut x, &mut mode);
    let mut dx = vec![0.0; m.dim()];
    m.flow(0.0, &x, &mode, &mut dx);
    dx[..6].to_vec()
}

#[test]
fn preload_is_net_zero_on_the_body_and_the_consistent_law_feeds_it_forward() {
    let (m1, m2) = (90.0, 90.0);
    // Velocity slots 1, 3, 5 carry the accelerations a0, a1, a2 (m/s^2).
    let (p0, p1) = (flow("paper", 0.0), flow("paper", P));
    assert!(
        (p1[1] - p0[1]).abs() < 1e-15,
        "body: {} vs {}",
        p1[1],
        p0[1]
    );
    assert!((p1[3] - (p0[3] - P / m1)).abs() < 1e-13, "left robot");
    assert!((p1[5] - (p0[5] + P / m2)).abs() < 1e-13, "right robot");
    let (c0, c1) = (flow("consistent", 0.0), flow("consistent", P));
    for i in [1, 3, 5] {
        assert!(
            (c1[i] - c0[i]).abs() < 1e-13,
            "slot {i}: {} vs {}",
            c1[i],
            c0[i]
        );
    }
}
