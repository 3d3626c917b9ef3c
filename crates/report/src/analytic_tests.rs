use super::*;

fn fig03() -> PdValve {
    PdValve {
        mass: 580.0,
        kp: 1305.0,
        kd: 870.0,
        force: 50.0,
        trigger: 40.0,
        hysteresis: 0.0,
        min_on_time: 0.1,
    }
}

#[test]
fn symmetric_minimum_impulse_cycle_by_hand() {
    // dv = 5/580, D = (80 - 870 dv)/1305 = 72.5/1305, T = 0.2 + 4 D / dv.
    let c = fig03().symmetric_cycle().unwrap();
    let dv = 5.0 / 580.0;
    let d = 72.5 / 1305.0;
    assert!((c.delta_v - dv).abs() < 1e-15);
    assert!((c.switch_distance - d).abs() < 1e-15);
    assert!(
        (c.period - (0.2 + 4.0 * d / dv)).abs() < 1e-12,
        "{}",
        c.period
    );
    assert!((c.impulse_per_cycle - 10.0).abs() < 1e-12);
    assert_eq!(c.multiplier, 1.0);
    // Symmetric about the hold.
    assert!((c.e0_range[0] + c.e0_range[1]).abs() < 1e-15);
}

#[test]
fn the_symmetric_member_is_the_shortest() {
    let v = fig03();
    let sym = v.symmetric_cycle().unwrap();
    let dv = sym.delta_v;
    for f in [0.1, 0.3, 0.45, 0.55, 0.7, 0.9] {
        let c = v.min_impulse_cycle(-f * dv).unwrap();
        assert!(c.period > sym.period, "{f}: {} <= {}", c.period, sym.period);
    }
    assert!(v.min_impulse_cycle(0.1 * dv).is_err());
    assert!(v.min_impulse_cycle(-1.1 * dv).is_err());
}

#[test]
fn hysteresis_cycle_closed_form_and_attracting() {
    let v = PdValve {
        hysteresis: 10.0,
        min_on_time: 0.0,
        ..fig03()
    };
    let c = v.symmetric_cycle().unwrap();
    let a = 50.0 / 580.0;
    let expected = 4.0 * 10.0 / (870.0 * a) + 4.0 * 40.0 * 870.0 / (1305.0 * 10.0);
    assert!(
        (c.period - expected).abs() < 1e-12,
        "{} vs {expected}",
        c.period
    );
    assert!(c.multiplier > 0.0 && c.multiplier < 1.0);
    assert!(v.min_impulse_cycle(-0.001).is_err());
}

#[test]
fn ideal_relay_has_no_cycle() {
    let v = PdValve {
        min_on_time: 0.0,
        ..fig03()
    };
    assert_eq!(v.symmetric_cycle(), Err(NoAnalytic::IdealRelay));
}
