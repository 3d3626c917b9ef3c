//! Smooth problems (no events) against independent references: ode_solvers 0.6 (its Dopri5 at
//! the same tolerances, its Dop853 at tight tolerances), a periodic orbit, and a matrix
//! exponential.

use nalgebra::{Matrix3, Vector3};
use ode_solvers::{Dop853, Dopri5, OutputType, SVector, System};
use oosim_hybrid::{HybridModel, Jump, JumpAction, Simulator, SolverConfig};

/// An autonomous ODE `y' = f(y)` of dimension `N`, usable by both integrators.
#[derive(Clone, Copy)]
struct Ode<const N: usize>(fn(&[f64], &mut [f64]));

impl<const N: usize> HybridModel for Ode<N> {
    type Mode = ();
    fn dim(&self) -> usize {
        N
    }
    fn flow(&self, _t: f64, x: &[f64], _m: &(), dx: &mut [f64]) {
        (self.0)(x, dx)
    }
    fn jump(&mut self, _c: Jump, _t: f64, _x: &mut [f64], _m: &mut ()) -> JumpAction {
        JumpAction::Continue
    }
}

impl<const N: usize> System<f64, SVector<f64, N>> for Ode<N> {
    fn system(&self, _t: f64, y: &SVector<f64, N>, dy: &mut SVector<f64, N>) {
        (self.0)(y.as_slice(), dy.as_mut_slice())
    }
}

/// Van der Pol, mu = 1.
fn van_der_pol(y: &[f64], dy: &mut [f64]) {
    dy[0] = y[1];
    dy[1] = (1.0 - y[0] * y[0]) * y[1] - y[0];
}

/// The restricted three-body problem (Hairer–Nørsett–Wanner I, II.0, the Arenstorf orbit).
fn arenstorf(y: &[f64], dy: &mut [f64]) {
    const MU: f64 = 0.012277471;
    let mu1 = 1.0 - MU;
    let d1 = ((y[0] + MU).powi(2) + y[1] * y[1]).powf(1.5);
    let d2 = ((y[0] - mu1).powi(2) + y[1] * y[1]).powf(1.5);
    dy[0] = y[2];
    dy[1] = y[3];
    dy[2] = y[0] + 2.0 * y[3] - mu1 * (y[0] + MU) / d1 - MU * (y[0] - mu1) / d2;
    dy[3] = y[1] - 2.0 * y[2] - mu1 * y[1] / d1 - MU * y[1] / d2;
}

const ARENSTORF_Y0: [f64; 4] = [0.994, 0.0, 0.0, -2.001_585_106_379_082_5];
const ARENSTORF_PERIOD: f64 = 17.065_216_560_157_96;

struct Run<const N: usize> {
    y: [f64; N],
    rhs_evals: u64,
}

fn oosim<const N: usize>(ode: Ode<N>, y0: [f64; N], t_end: f64, tol: f64) -> Run<N> {
    let mut y = y0;
    let out = Simulator::new(SolverConfig::with_tolerances(tol, tol))
        .run(&mut { ode }, 0.0, &mut y, &mut (), t_end, &mut ())
        .unwrap();
    assert_eq!(out.t, t_end);
    Run {
        y,
        rhs_evals: out.stats.rhs_evals,
    }
}

fn dopri5<const N: usize>(ode: Ode<N>, y0: [f64; N], t_end: f64, tol: f64) -> Run<N> {
    let mut s = Dopri5::new(ode, 0.0, t_end, t_end, SVector::from(y0), tol, tol);
    // Sparse: one output per step. (Dense output with a spacing equal to the span appends an
    // extrapolation of the first step at t_end in ode_solvers 0.6.2.)
    s.set_output(OutputType::Sparse);
    let stats = s.integrate().unwrap();
    assert_eq!(*s.x_out().last().unwrap(), t_end);
    Run {
        y: (*s.y_out().last().unwrap()).into(),
        rhs_evals: u64::from(stats.num_eval),
    }
}

fn dop853<const N: usize>(ode: Ode<N>, y0: [f64; N], t_end: f64) -> [f64; N] {
    let mut s = Dop853::new(ode, 0.0, t_end, t_end, SVector::from(y0), 1e-14, 1e-14);
    s.set_output(OutputType::Sparse);
    s.integrate().unwrap();
    (*s.y_out().last().unwrap()).into()
}

fn dist<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max)
}

/// oosim against ode_solvers' Dopri5 at the same tolerance, and both against a tight Dop853
/// reference: the two Dopri5 agree to a few tolerances (the same method, slightly different
/// step sequences), oosim is as accurate as ode_solvers, and it costs no more evaluations.
fn cross_check<const N: usize>(
    name: &str,
    ode: Ode<N>,
    y0: [f64; N],
    t_end: f64,
    tol: f64,
    agree: f64,
) {
    let ours = oosim(ode, y0, t_end, tol);
    let theirs = dopri5(ode, y0, t_end, tol);
    let reference = dop853(ode, y0, t_end);
    let (d, e_ours, e_theirs) = (
        dist(&ours.y, &theirs.y),
        dist(&ours.y, &reference),
        dist(&theirs.y, &reference),
    );
    eprintln!(
        "{name} tol {tol:e}: |oosim - dopri5| {d:.2e}, errors {e_ours:.2e} / {e_theirs:.2e}, rhs {} / {}",
        ours.rhs_evals, theirs.rhs_evals
    );
    assert!(d <= agree * tol, "{name}: {:?} vs {:?}", ours.y, theirs.y);
    assert!(
        e_ours <= 3.0 * e_theirs + 10.0 * tol,
        "{name}: error {e_ours:e} vs ode_solvers' {e_theirs:e}"
    );
    assert!(
        ours.rhs_evals as f64 <= 1.1 * theirs.rhs_evals as f64,
        "{name}: {} vs {} evaluations",
        ours.rhs_evals,
        theirs.rhs_evals
    );
}

#[test]
fn van_der_pol_agrees_with_ode_solvers() {
    let vdp = Ode::<2>(van_der_pol);
    for tol in [1e-6, 1e-9, 1e-11] {
        cross_check("van der pol", vdp, [2.0, 0.0], 20.0, tol, 20.0);
    }
}

#[test]
fn arenstorf_orbit_agrees_with_ode_solvers_and_closes() {
    let ode = Ode::<4>(arenstorf);
    for tol in [1e-9, 1e-11] {
        cross_check("arenstorf", ode, ARENSTORF_Y0, ARENSTORF_PERIOD, tol, 50.0);
    }
    // The orbit is periodic: after one period the state returns to its start.
    let ours = oosim(ode, ARENSTORF_Y0, ARENSTORF_PERIOD, 1e-12);
    let gap = dist(&ours.y, &ARENSTORF_Y0);
    assert!(gap < 1e-6, "orbit does not close: {:?} ({gap:e})", ours.y);
}

/// A damped rotation coupled to a decaying mode: `y' = A y`.
fn linear(y: &[f64], dy: &mut [f64]) {
    let a = linear_matrix();
    let v = a * Vector3::new(y[0], y[1], y[2]);
    dy.copy_from_slice(v.as_slice());
}

fn linear_matrix() -> Matrix3<f64> {
    Matrix3::new(-0.1, 2.0, 0.0, -2.0, -0.1, 0.5, 0.0, 0.0, -0.3)
}

#[test]
fn linear_system_matches_the_matrix_exponential() {
    let y0 = [1.0, -0.5, 2.0];
    let x0 = Vector3::from(y0);
    for t_end in [0.5, 3.0, 10.0] {
        let exact = (linear_matrix() * t_end).exp() * x0;
        let ours = oosim(Ode::<3>(linear), y0, t_end, 1e-12);
        let err = dist(&ours.y, &exact.into());
        assert!(
            err <= 1e-9,
            "t = {t_end}: {:?} vs {exact} ({err:e})",
            ours.y
        );
    }
}
