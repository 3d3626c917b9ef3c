//! The Dormand–Prince 5(4) method (Dormand & Prince 1980; Hairer–Nørsett–Wanner, *Solving
//! ODEs I*, II.5): seven stages with first-same-as-last (the last stage of an accepted step is
//! the first of the next), a 4th-order embedded error estimate, and the dense output of
//! [`crate::dense`].

use crate::config::ErrorNorm;
use crate::dense::DenseOutput;

/// Nodes `c_i` of the Butcher tableau.
pub const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];

const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
/// 5th-order weights (also row 7 of the tableau: first-same-as-last).
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
/// Error weights `b_i - b̂_i` of the embedded 4th-order pair.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
/// Dense-output weights of the order-4 continuous extension (Hairer's `dopri5`).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// The stage storage and scratch of a Dormand–Prince stepper for one state dimension.
/// Allocated once per run; a step allocates nothing.
#[derive(Debug, Clone)]
pub struct Stepper {
    dim: usize,
    k: [Vec<f64>; 7],
    y_stage: Vec<f64>,
    /// The 5th-order solution of the last attempted step.
    y_new: Vec<f64>,
    /// Whether `k[0]` holds `f(t, y)` for the current `(t, y)` (first-same-as-last).
    fsal: bool,
    /// How [`Stepper::attempt`] combines the components' error estimates.
    norm: ErrorNorm,
}

impl Stepper {
    /// A stepper for states of `dim` components.
    pub fn new(dim: usize) -> Self {
        let z = || vec![0.0; dim];
        Self {
            dim,
            k: [z(), z(), z(), z(), z(), z(), z()],
            y_stage: z(),
            y_new: z(),
            fsal: false,
            norm: ErrorNorm::Rms,
        }
    }

    /// Forget the first-same-as-last stage (after a jump or a change of vector field).
    pub fn invalidate(&mut self) {
        self.fsal = false;
    }

    /// Sets how [`Stepper::attempt`] combines the components' error estimates.
    pub fn set_norm(&mut self, norm: ErrorNorm) {
        self.norm = norm;
    }

    /// Whether the first stage is already known.
    pub fn has_first_stage(&self) -> bool {
        self.fsal
    }

    /// Sets the first stage `f(t, y)` computed elsewhere (for instance by the initial-step
    /// heuristic), so the next step does not evaluate it again.
    pub fn set_first_stage(&mut self, f0: &[f64]) {
        self.k[0].copy_from_slice(f0);
        self.fsal = true;
    }

    /// The first stage `f(t, y)` (valid when [`Stepper::has_first_stage`]).
    pub fn first_stage(&self) -> &[f64] {
        &self.k[0]
    }

    /// The solution at the end of the last attempted step.
    pub fn y_new(&self) -> &[f64] {
        &self.y_new
    }

    /// Attempts one step of size `h` from `(t, y)` and returns the error norm of
    /// `err_i / sc_i` with `sc_i = scale(i, max(|y_i|, |y_new_i|))` (root mean square or
    /// largest, see [`ErrorNorm`]), so a value `<= 1` means the step meets the tolerances.
    /// `f(t, y, dy)` is the right-hand side;
    /// the number of evaluations made is returned too (6, or 7 without a first stage).
    pub fn attempt(
        &mut self,
        f: &mut impl FnMut(f64, &[f64], &mut [f64]),
        t: f64,
        y: &[f64],
        h: f64,
        scale: impl Fn(usize, f64) -> f64,
    ) -> (f64, u64) {
        let n = self.dim;
        let mut evals = 6;
        if !self.fsal {
            f(t, y, &mut self.k[0]);
            evals += 1;
            self.fsal = true;
        }
        let [k1, k2, k3, k4, k5, k6, k7] = &mut self.k;
        // Every slice cut to length n up front, so the loops below carry no bounds checks.
        let y = &y[..n];
        let ys = &mut self.y_stage[..n];
        let yn = &mut self.y_new[..n];
        for i in 0..n {
            ys[i] = y[i] + h * A21 * k1[i];
        }
        f(t + C[1] * h, ys, k2);
        {
            let (k1, k2) = (&k1[..n], &k2[..n]);
            for i in 0..n {
                ys[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
            }
        }
        f(t + C[2] * h, ys, k3);
        {
            let (k1, k2, k3) = (&k1[..n], &k2[..n], &k3[..n]);
            for i in 0..n {
                ys[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
            }
        }
        f(t + C[3] * h, ys, k4);
        {
            let (k1, k2, k3, k4) = (&k1[..n], &k2[..n], &k3[..n], &k4[..n]);
            for i in 0..n {
                ys[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
            }
        }
        f(t + C[4] * h, ys, k5);
        {
            let (k1, k2, k3, k4, k5) = (&k1[..n], &k2[..n], &k3[..n], &k4[..n], &k5[..n]);
            for i in 0..n {
                ys[i] = y[i]
                    + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
            }
        }
        f(t + h, ys, k6);
        {
            let (k1, k3, k4, k5, k6) = (&k1[..n], &k3[..n], &k4[..n], &k5[..n], &k6[..n]);
            for i in 0..n {
                yn[i] = y[i] + h * (B1 * k1[i] + B3 * k3[i] + B4 * k4[i] + B5 * k5[i] + B6 * k6[i]);
            }
        }
        f(t + h, yn, k7);
        let (k1, k3, k4, k5, k6, k7) = (&k1[..n], &k3[..n], &k4[..n], &k5[..n], &k6[..n], &k7[..n]);
        // Squares of err_i / sc_i, summed (root mean square) or their largest kept (max; the
        // square, so both end in one square root; a NaN stays NaN).
        let max_norm = self.norm == ErrorNorm::Max;
        let mut acc = 0.0;
        for i in 0..n {
            let e =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let sc = scale(i, y[i].abs().max(yn[i].abs()));
            let r = (e / sc) * (e / sc);
            if !max_norm {
                acc += r;
            } else if r > acc || r.is_nan() {
                acc = r;
            }
        }
        if !max_norm {
            acc /= n.max(1) as f64;
        }
        let err = acc.sqrt();
        (if err.is_nan() { f64::INFINITY } else { err }, evals)
    }

    /// Fills `dense` with the continuous extension of the last attempted step from `(t, y)`
    /// with size `h`. Call before [`Stepper::accept`].
    pub fn fill_dense(&self, dense: &mut DenseOutput, t: f64, y: &[f64], h: f64) {
        let n = self.dim;
        let coef = dense.reset(t, h);
        let [k1, _, k3, k4, k5, k6, k7] = &self.k;
        let yn = &self.y_new;
        let (r1, rest) = coef.split_at_mut(n);
        let (r2, rest) = rest.split_at_mut(n);
        let (r3, rest) = rest.split_at_mut(n);
        let (r4, r5) = rest.split_at_mut(n);
        for i in 0..n {
            let ydiff = yn[i] - y[i];
            let bspl = h * k1[i] - ydiff;
            r1[i] = y[i];
            r2[i] = ydiff;
            r3[i] = bspl;
            r4[i] = ydiff - h * k7[i] - bspl;
            r5[i] =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
    }

    /// Accepts the last attempted step: copies the new solution into `y` and moves the last
    /// stage into the first (first-same-as-last).
    pub fn accept(&mut self, y: &mut [f64]) {
        y.copy_from_slice(&self.y_new);
        self.k.swap(0, 6);
        self.fsal = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exp_rhs(_t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[0];
    }

    #[test]
    fn max_norm_is_the_largest_ratio_and_rms_its_root_mean_square() {
        // y' = (y0, 0, 0, 0): only the first of four components has a local error.
        let mut f = |_t: f64, y: &[f64], dy: &mut [f64]| {
            dy.fill(0.0);
            dy[0] = y[0];
        };
        let y = [1.0, 1.0, 1.0, 1.0];
        let mut err = [0.0; 2];
        for (e, norm) in err.iter_mut().zip([ErrorNorm::Rms, ErrorNorm::Max]) {
            let mut s = Stepper::new(4);
            s.set_norm(norm);
            *e = s.attempt(&mut f, 0.0, &y, 0.1, |_, _| 1e-10).0;
        }
        assert!(err[1] > 1.0, "a visible error: {}", err[1]);
        assert!((err[1] / err[0] - 2.0).abs() < 1e-12, "{err:?}");
    }

    #[test]
    fn local_error_is_fifth_order() {
        // One step on y' = y: the error of y(h) scales as h^6.
        let errs: Vec<f64> = [0.1, 0.05]
            .iter()
            .map(|&h| {
                let mut s = Stepper::new(1);
                s.attempt(&mut exp_rhs, 0.0, &[1.0], h, |_, _| 1.0);
                (s.y_new()[0] - f64::exp(h)).abs()
            })
            .collect();
        let order = (errs[0] / errs[1]).log2();
        assert!((order - 6.0).abs() < 0.3, "observed local order {order}");
    }

    #[test]
    fn dense_output_is_fourth_order_and_matches_ends() {
        let errs: Vec<f64> = [0.2, 0.1]
            .iter()
            .map(|&h| {
                let mut s = Stepper::new(1);
                s.attempt(&mut exp_rhs, 0.0, &[1.0], h, |_, _| 1.0);
                let mut d = DenseOutput::new(1);
                s.fill_dense(&mut d, 0.0, &[1.0], h);
                assert_eq!(d.eval_component(0.0, 0), 1.0);
                assert!((d.eval_component(h, 0) - s.y_new()[0]).abs() < 1e-15);
                (d.eval_component(0.37 * h, 0) - f64::exp(0.37 * h)).abs()
            })
            .collect();
        let order = (errs[0] / errs[1]).log2();
        // Local interpolation error O(h^5).
        assert!(order > 4.6, "observed dense local order {order}");
    }

    #[test]
    fn error_estimate_tracks_true_error() {
        let mut s = Stepper::new(1);
        let (err, evals) = s.attempt(&mut exp_rhs, 0.0, &[1.0], 0.1, |_, _| 1e-10);
        assert_eq!(evals, 7);
        // The estimate is the 4th-order error: larger than the 5th-order solution's.
        let true_err = (s.y_new()[0] - 0.1f64.exp()).abs() / 1e-10;
        assert!(
            err > true_err && err < 1e4 * true_err.max(1e-3),
            "{err} vs {true_err}"
        );
        let mut y = [1.0];
        s.accept(&mut y);
        let (_, evals) = s.attempt(&mut exp_rhs, 0.1, &y, 0.1, |_, _| 1.0);
        assert_eq!(evals, 6, "first-same-as-last saves one evaluation");
    }
}
