//! Valid but extreme thrust: `force / mass` above the documented limit is refused at the
//! force's key before any work (a 1e18 N thruster used to run a minute and then stop with
//! "too many steps"), on either side of the limit and for each thruster of either plant.

use oosim_scenario::{ErrorClass, Scenario, MAX_THRUST_ACCELERATION};

const HOLD: &str = "name = \"t\"\nduration = 10.0\n[reference]\nkind = \"hold\"\nposition = 0.5\n";

fn load(extra: &str) -> Result<Scenario, oosim_scenario::ScenarioError> {
    Scenario::from_toml_str(&format!("{HOLD}{extra}"), "f.toml").map(|l| l.scenario)
}

#[test]
fn regression_thrust_acceleration_above_the_limit_is_refused_at_the_force_key() {
    // Free flyers: each thruster moves its robot (default robot masses 90 kg).
    let limit = MAX_THRUST_ACCELERATION * 90.0;
    assert!(load(&format!("[thrusters]\nforce = {limit:e}\ntrigger = 1.0\n")).is_ok());
    let err = load(&format!(
        "[thrusters]\nforce = {:e}\ntrigger = 1.0\n",
        limit * 1.001
    ))
    .unwrap_err();
    assert_eq!(
        (err.class(), err.path()),
        (ErrorClass::Conflict, Some("thrusters.force"))
    );
    assert!(err.to_string().contains("thrust acceleration"), "{err}");
    let err = load("[thrusters]\nforce = 1e18\ntrigger = 1.0\n").unwrap_err();
    assert_eq!(err.path(), Some("thrusters.force"));
    // Per thruster: the element that is too strong is named.
    let err = load(&format!(
        "[thrusters]\nforce = [50.0, {:e}]\ntrigger = 1.0\n",
        limit * 2.0
    ))
    .unwrap_err();
    assert_eq!(err.path(), Some("thrusters.force[1]"));
    // A heavier robot carries more thrust.
    let heavy = format!(
        "[plant]\nkind = \"free_flyers\"\nrobot_masses = [900.0, 90.0]\n[thrusters]\nforce = [{:e}, 50.0]\ntrigger = 1.0\n",
        limit * 2.0
    );
    assert!(load(&heavy).is_ok());
    // The rigid assembly: the whole mass.
    let rigid = |f: f64| {
        format!(
            "[plant]\nkind = \"rigid_body\"\nbody_mass = 580.0\n[controller]\nkind = \"pd_on_off\"\nkp = 1305.0\nkd = 870.0\n[thrusters]\nforce = {f:e}\ntrigger = 1.0\n"
        )
    };
    assert!(load(&rigid(MAX_THRUST_ACCELERATION * 580.0)).is_ok());
    assert_eq!(
        load(&rigid(MAX_THRUST_ACCELERATION * 581.0))
            .unwrap_err()
            .path(),
        Some("thrusters.force")
    );
}
