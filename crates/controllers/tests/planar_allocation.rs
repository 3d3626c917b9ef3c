//! The on-off allocation against brute force over random thruster layouts, and against the
//! one-dimensional trigger and Schmitt rule it generalises.

use oosim_controllers::planar::{AllocatedThruster, Allocation, AllocationConfig};
use proptest::prelude::*;

/// The cost of subset `mask` from the definition, thruster by thruster (no precomputation).
fn brute_cost(
    ts: &[AllocatedThruster],
    cfg: &AllocationConfig,
    from: usize,
    mask: usize,
    c: [f64; 3],
) -> f64 {
    let l = cfg.torque_length;
    let sc = |w: [f64; 3]| [w[0], w[1], w[2] / l];
    let cs = sc(c);
    let mut sum = [0.0; 3];
    let mut extra = 0.0;
    for (k, t) in ts.iter().enumerate() {
        let w = sc(t.wrench);
        let len = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        if mask >> k & 1 == 1 {
            for j in 0..3 {
                sum[j] += w[j];
            }
            extra += len * (2.0 * t.trigger - len) + cfg.propellant_weight * t.force;
        }
        if (mask ^ from) >> k & 1 == 1 {
            extra += 2.0 * t.hysteresis * len;
        }
    }
    (0..3).map(|j| (cs[j] - sum[j]).powi(2)).sum::<f64>() + extra
}

fn layout() -> impl Strategy<Value = (Vec<AllocatedThruster>, AllocationConfig)> {
    let thruster = (
        (-1.0..1.0f64, -1.0..1.0f64),
        0.0..std::f64::consts::TAU,
        5.0..60.0f64,
        0.0..1.0f64,
        0.0..0.3f64,
    )
        .prop_map(|((px, py), angle, force, trig, hyst)| {
            let (s, c) = angle.sin_cos();
            let f = [force * c, force * s];
            AllocatedThruster {
                wrench: [f[0], f[1], px * f[1] - py * f[0]],
                force,
                trigger: trig * force,
                hysteresis: hyst * force,
            }
        });
    (
        prop::collection::vec(thruster, 1..=12),
        (0.2..2.0f64, 0.0..20.0f64),
    )
        .prop_map(|(ts, (l, lambda))| {
            (
                ts,
                AllocationConfig {
                    torque_length: l,
                    propellant_weight: lambda,
                },
            )
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn choice_and_margin_match_brute_force_over_random_layouts(
        (ts, cfg) in layout(),
        c in prop::array::uniform3(-150.0..150.0f64),
        from_seed in any::<u16>(),
    ) {
        let alloc = Allocation::new(&ts, cfg).unwrap();
        let size = 1usize << ts.len();
        let from = from_seed as usize % size;
        let costs: Vec<f64> = (0..size).map(|m| brute_cost(&ts, &cfg, from, m, c)).collect();
        let min = costs.iter().cloned().fold(f64::INFINITY, f64::min);
        let chosen = alloc.choose(from as u16, c) as usize;
        let scale = 1e-9 * (1.0 + min.abs());
        // The choice is a minimiser (ties within rounding accepted).
        prop_assert!(costs[chosen] - min <= scale, "chose {chosen} at {} vs min {min}", costs[chosen]);
        // The margin is the smallest gap to any other subset.
        let brute_margin = (0..size).filter(|&m| m != from).map(|m| costs[m] - costs[from]).fold(f64::INFINITY, f64::min);
        let margin = alloc.margin(from as u16, c);
        prop_assert!((margin - brute_margin).abs() <= scale, "{margin} vs {brute_margin}");
        // Positive margin: the current subset stays; negative: the choice leaves it.
        if margin > scale { prop_assert_eq!(chosen, from); }
        if margin < -scale { prop_assert_ne!(chosen, from); }
        // The summed wrench is the sum of the chosen thrusters' wrenches.
        let w = alloc.wrench(chosen as u16);
        for (j, wj) in w.iter().enumerate() {
            let s: f64 = ts.iter().enumerate().filter(|(k, _)| chosen >> k & 1 == 1).map(|(_, t)| t.wrench[j]).sum();
            prop_assert!((wj - s).abs() <= 1e-9 * (1.0 + s.abs()));
        }
    }

    #[test]
    fn margin_rate_is_the_derivative_along_a_command_line(
        (ts, cfg) in layout(),
        c in prop::array::uniform3(-150.0..150.0f64),
        r in prop::array::uniform3(-10.0..10.0f64),
        from_seed in any::<u16>(),
    ) {
        // Each gap is affine in the command: gap(c + r s) = gap(c) + s * gap_rate.
        let alloc = Allocation::new(&ts, cfg).unwrap();
        let from = (from_seed as usize % (1 << ts.len())) as u16;
        let comp = alloc.competitor(from, c).unwrap_or(oosim_controllers::planar::Competitor { mask: from, margin: 0.0 });
        let s = 0.37;
        let moved = [c[0] + r[0] * s, c[1] + r[1] * s, c[2] + r[2] * s];
        let gap = |cmd| alloc.cost(comp.mask, cmd) - alloc.cost(from, cmd);
        let predicted = gap(c) + s * alloc.gap_rate(from, comp.mask, r);
        prop_assert!((gap(moved) - predicted).abs() <= 1e-8 * (1.0 + predicted.abs()));
    }
}

#[test]
fn one_thruster_on_a_line_is_the_trigger_and_schmitt_rule() {
    // fm = 50 N, ft = 40 N, h = 5 N along +x: on at c >= 45 from off, off below 35 from on.
    let t = AllocatedThruster {
        wrench: [50.0, 0.0, 0.0],
        force: 50.0,
        trigger: 40.0,
        hysteresis: 5.0,
    };
    let a = Allocation::new(&[t], AllocationConfig::default()).unwrap();
    // Off: margin 2 fm (ft + h - c), zero exactly at 45 N.
    assert_eq!(a.margin(0, [45.0, 0.0, 0.0]), 0.0);
    assert_eq!(a.margin(0, [44.0, 0.0, 0.0]), 100.0);
    assert_eq!(a.choose(0, [44.9, 0.0, 0.0]), 0);
    assert_eq!(a.choose(0, [45.1, 0.0, 0.0]), 1);
    // On: margin 2 fm (c - (ft - h)), zero exactly at 35 N.
    assert_eq!(a.margin(1, [35.0, 0.0, 0.0]), 0.0);
    assert_eq!(a.choose(1, [35.1, 0.0, 0.0]), 1);
    assert_eq!(a.choose(1, [34.9, 0.0, 0.0]), 0);
    // A command across the line changes nothing; a propellant weight of 20 N moves the
    // trigger by lambda fm / (2 |w|) = 10 N.
    assert_eq!(a.margin(0, [44.0, 1e3, 0.0]), 100.0);
    let t0 = AllocatedThruster {
        hysteresis: 0.0,
        ..t
    };
    let w = Allocation::new(
        &[t0],
        AllocationConfig {
            propellant_weight: 20.0,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(w.margin(0, [50.0, 0.0, 0.0]), 0.0);
}

#[test]
fn opposed_pair_never_fires_together_and_torque_pair_gives_pure_torque() {
    // Two thrusters +-x through the centre with ft = 40: firing both costs 2 * 50 * 30 and
    // delivers nothing, so no command chooses it.
    let px = AllocatedThruster {
        wrench: [50.0, 0.0, 0.0],
        force: 50.0,
        trigger: 40.0,
        hysteresis: 0.0,
    };
    let mx = AllocatedThruster {
        wrench: [-50.0, 0.0, 0.0],
        ..px
    };
    let a = Allocation::new(&[px, mx], AllocationConfig::default()).unwrap();
    for c in [-100.0, -41.0, -39.0, 0.0, 39.0, 41.0, 100.0] {
        let m = a.choose(0, [c, 0.0, 0.0]);
        assert_ne!(m, 3, "c = {c}");
        assert_eq!(
            m,
            if c > 40.0 {
                1
            } else if c < -40.0 {
                2
            } else {
                0
            },
            "c = {c}"
        );
    }
    // Two of the default layout giving +-T with opposite forces: a pure torque command picks
    // the pair, a pure force command never does.
    let t1 = AllocatedThruster {
        wrench: [-10.0, 0.0, 2.5],
        force: 10.0,
        trigger: 0.0,
        hysteresis: 0.0,
    };
    let t2 = AllocatedThruster {
        wrench: [10.0, 0.0, 2.5],
        ..t1
    };
    let b = Allocation::new(
        &[t1, t2],
        AllocationConfig {
            torque_length: 0.25,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(b.choose(0, [0.0, 0.0, 5.0]), 3);
    assert_eq!(b.wrench(3), [0.0, 0.0, 5.0]);
    assert_eq!(b.choose(0, [10.0, 0.0, 0.0]), 2);
    assert!(Allocation::new(&[t1; 13], AllocationConfig::default()).is_err());
}
