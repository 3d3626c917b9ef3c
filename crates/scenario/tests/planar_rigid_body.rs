//! Rigid-body checks of the planar plant through the DP5 engine: a spinning assembly held
//! by conservative arms keeps its angular momentum and energy over 1000 s, and one thruster's
//! firing gives the closed-form translation and rotation.

#[path = "support/planar_springs.rs"]
mod planar_springs;

use oosim_hybrid::{HybridModel, Jump, JumpAction, Simulator, SolverConfig, Tolerance};
use oosim_plants::planar::{
    block, PlanarPlant, RobotInput, ThrusterMount, OMEGA, THETA, VX, VY, X, Y,
};
use planar_springs::{disc, plate, robot, tight, SpringArms};

#[test]
fn spinning_assembly_conserves_angular_momentum_and_energy_over_1000_s() {
    let body = plate();
    let plant = PlanarPlant::new(
        body,
        vec![
            robot([-1.0, 0.1], [-1.2, 0.0], 0.0, None),
            robot([1.0, -0.3], [1.1, 0.4], 0.7, None),
            robot([0.2, 0.6], [0.0, 1.3], -1.1, None),
        ],
    )
    .unwrap();
    let mut x = plant.nominal_state([0.3, -0.2, 0.4]);
    // Spin the body, disturb every robot off its spring's rest point and give it a velocity.
    x[OMEGA] = 0.25;
    x[VX] = 0.05;
    for i in 0..3 {
        let b = block(i + 1);
        x[b + X] += 0.05 * (i as f64 + 1.0);
        x[b + Y] -= 0.03 * i as f64;
        x[b + VX] = 0.02 * i as f64;
        x[b + VY] = -0.04;
        x[b + OMEGA] = 0.1 * (1.0 - i as f64);
    }
    let mut model = SpringArms { plant, k: 10.0 };
    let (l0, e0) = (model.plant.angular_momentum(&x), model.energy(&x));
    let mut sim = Simulator::new(tight());
    let out = sim
        .run(&mut model, 0.0, &mut x, &mut (), 1000.0, &mut ())
        .unwrap();
    assert_eq!(out.t, 1000.0);
    let (l1, e1) = (model.plant.angular_momentum(&x), model.energy(&x));
    eprintln!(
        "relative drift: angular momentum {:e}, energy {:e}, steps {}",
        (l1 - l0) / l0,
        (e1 - e0) / e0,
        out.stats.steps
    );
    assert!(
        ((l1 - l0) / l0).abs() < 1e-10,
        "angular momentum {l0} -> {l1}"
    );
    assert!(((e1 - e0) / e0).abs() < 1e-10, "energy {e0} -> {e1}");
    // Not a trivial run: the body turned through many radians and the arms worked.
    assert!((x[THETA] - 0.4).abs() > 10.0, "{}", x[THETA]);
}

/// One robot alone (no manipulator force), one thruster firing from 0 to `t_off`.
struct OneThruster {
    plant: PlanarPlant,
    mount: ThrusterMount,
    t_off: f64,
}

impl HybridModel for OneThruster {
    type Mode = bool;
    fn dim(&self) -> usize {
        self.plant.dim()
    }
    fn flow(&self, _t: f64, x: &[f64], firing: &bool, dx: &mut [f64]) {
        let w = if *firing {
            self.mount.wrench()
        } else {
            [0.0; 3]
        };
        let input = RobotInput {
            thrust: [w[0], w[1]],
            torque: w[2],
            ..Default::default()
        };
        self.plant.flow(x, &[input], dx);
    }
    fn jump(&mut self, cause: Jump, _t: f64, _x: &mut [f64], firing: &mut bool) -> JumpAction {
        if cause == Jump::Time {
            *firing = false;
        }
        JumpAction::Continue
    }
    fn next_time_event(&self, _t: f64, firing: &bool) -> Option<f64> {
        firing.then_some(self.t_off)
    }
}

/// `int_0^t (t - s)^j cos(b s^2) ds` for `j = 0` (velocity) and `j = 1` (position), and the
/// same with `sin`, by their power series (`b t^2` of order 1, so 30 terms are exact to
/// rounding): `cos(b s^2) = sum (-1)^n b^(2n) s^(4n) / (2n)!`, `int_0^t s^p ds = t^(p+1)/(p+1)`,
/// `int_0^t (t - s) s^p ds = t^(p+2) / ((p+1)(p+2))`.
fn fresnel(b: f64, t: f64) -> ([f64; 2], [f64; 2]) {
    let (mut vel, mut pos) = ([0.0; 2], [0.0; 2]);
    let mut factorial = 1.0;
    for m in 0..30u32 {
        if m > 0 {
            factorial *= m as f64;
        }
        let p = 2.0 * m as f64; // s^(2m) from (b s^2)^m
        let term = b.powi(m as i32) / factorial;
        let sign = if (m / 2) % 2 == 0 { 1.0 } else { -1.0 };
        let k = if m % 2 == 0 { 0 } else { 1 }; // even powers: cos, odd: sin
        vel[k] += sign * term * t.powf(p + 1.0) / (p + 1.0);
        pos[k] += sign * term * t.powf(p + 2.0) / ((p + 1.0) * (p + 2.0));
    }
    (vel, pos)
}

#[test]
fn single_thruster_firing_gives_the_closed_form_translation_and_rotation() {
    let body = disc();
    let mut r = robot([-1.0, 0.0], [-1.5, 0.0], 0.0, None);
    r.mass = 80.0;
    r.inertia = 10.0;
    let plant = PlanarPlant::new(body, vec![r]).unwrap();
    // Thrust +x at 0.5 m above the centre of mass: torque -0.5 F.
    let force = 20.0;
    let mount = ThrusterMount::new([0.0, 0.5], [1.0, 0.0], force).unwrap();
    let t_off = 3.0;
    let t_end = 5.0;
    let mut model = OneThruster {
        plant,
        mount,
        t_off,
    };
    let mut x = model.plant.nominal_state([0.0; 3]);
    let r0 = [x[6 + X], x[6 + Y]];
    let mut sim = Simulator::new(SolverConfig {
        rtol: Tolerance::Scalar(1e-12),
        atol: Tolerance::Scalar(1e-14),
        ..SolverConfig::default()
    });
    sim.run(&mut model, 0.0, &mut x, &mut true, t_end, &mut ())
        .unwrap();

    // theta'' = alpha = -0.5 F / I while firing: theta = alpha t^2 / 2, then coasting.
    let alpha = -0.5 * force / 10.0;
    let theta_off = 0.5 * alpha * t_off * t_off;
    let omega_off = alpha * t_off;
    let coast = t_end - t_off;
    // r'' = (F/m) (cos theta, sin theta) with theta = alpha s^2 / 2.
    let (vel, pos) = fresnel(0.5 * alpha, t_off);
    let a = force / 80.0;
    let v_off = [a * vel[0], a * vel[1]];
    let p_off = [r0[0] + a * pos[0], r0[1] + a * pos[1]];
    let expect = [
        p_off[0] + v_off[0] * coast,
        p_off[1] + v_off[1] * coast,
        theta_off + omega_off * coast,
        v_off[0],
        v_off[1],
        omega_off,
    ];
    for (j, e) in expect.iter().enumerate() {
        let got = x[6 + j];
        assert!(
            (got - e).abs() <= 1e-10 * e.abs().max(1.0),
            "component {j}: {got} vs {e}"
        );
    }
    // The thruster turned the robot by more than a radian (not a straight-line case), and the
    // body, untouched, stayed at rest.
    assert!(theta_off.abs() > 1.0);
    assert_eq!(x[..6], [0.0; 6]);
    assert_eq!((x[VX], x[VY]), (0.0, 0.0));
}
