//! Filippov sliding on a switching surface.
//!
//! When a jump on guard `g` leaves the state on the surface `g = 0` with the new mode's vector
//! field pointing straight back across it, and the old mode's field pointed into it from the
//! other side, an ideal relay would switch infinitely often (chattering). Filippov's
//! convention replaces that by motion along the surface with the convex combination
//!
//! ```text
//! f = a f+ + (1 - a) f-,   a = g'- / (g'- - g'+)   (so that g' = a g'+ + (1 - a) g'- = 0)
//! ```
//!
//! where `f+` is the field of the mode on the guard's positive side, `f-` that of the negative
//! side, and `g'±` the guard's rates along them. `a` is the fraction of time the positive
//! side's mode is active in the chattering limit (for a thruster on where its guard is
//! positive: its duty cycle), so integrals of mode-dependent integrands (propellant) come out
//! as their duty-weighted averages, exactly. Sliding ends where `a` leaves `[0, 1]`: `g'+`
//! rising through zero (the flow leaves to the positive side) or `g'-` falling through zero
//! (to the negative side).
//!
//! A side's rate must pass zero by more than the engine's own error in it for the flow to
//! leave ([`SlidingState::exit_margin`]): on the DP5 path, `rtol |g'- - g'+|` at the sliding
//! start, that is, the fraction must leave `[0, 1]` by more than `rtol`. A sliding motion
//! that comes to rest on an equilibrium of the sliding dynamics (an ideal relay holding a
//! position: the fraction decays like `e^(-t kp / kd)` towards 0 and reaches it only in the
//! limit) then stays sliding, as its exact solution does; without the margin DP5 left at
//! the first sign change of its integration error. The exact engine's exits are certified
//! crossings of the exact rows (`exact/isolate.rs`) and use no margin.

use crate::model::HybridModel;

/// An active sliding mode: the guard it slides on and the two modes beside it.
#[derive(Debug, Clone)]
pub struct SlidingState<Mode> {
    /// Index of the guard whose surface carries the motion.
    pub guard: usize,
    /// Name of that guard.
    pub name: &'static str,
    /// The mode on the guard's positive side (`g > 0`).
    pub plus: Mode,
    /// The mode on the guard's negative side.
    pub minus: Mode,
    /// How far (units of the guard per s) a side's rate must pass zero for the flow to leave
    /// to that side: the exit on the positive side is where `g'+ > exit_margin`, on the
    /// negative side where `g'- < -exit_margin` (zero: where they cross zero).
    pub exit_margin: f64,
}

/// The exit margin (units of the guard per s) of a sliding phase entered with side rates
/// `rate_plus`, `rate_minus`, for an engine whose relative error in the Filippov fraction is
/// `rel`: `rel |g'- - g'+|`, the fraction then leaving `[0, 1]` by more than `rel`.
pub fn exit_margin(rate_plus: f64, rate_minus: f64, rel: f64) -> f64 {
    rel * (rate_minus - rate_plus).abs()
}

/// The Filippov fraction from the two guard rates: `a = g'- / (g'- - g'+)`, clamped to [0, 1].
#[inline]
pub fn filippov_fraction(rate_plus: f64, rate_minus: f64) -> f64 {
    let den = rate_minus - rate_plus;
    if den > 0.0 {
        (rate_minus / den).clamp(0.0, 1.0)
    } else if rate_plus >= 0.0 {
        1.0
    } else {
        0.0
    }
}

impl<Mode> SlidingState<Mode> {
    /// Evaluates both fields into `fp` and `fm` and returns `(a, g'+, g'-)`.
    pub fn rates<M: HybridModel<Mode = Mode> + ?Sized>(
        &self,
        model: &M,
        t: f64,
        x: &[f64],
        fp: &mut [f64],
        fm: &mut [f64],
    ) -> (f64, f64, f64) {
        model.flow(t, x, &self.plus, fp);
        model.flow(t, x, &self.minus, fm);
        let rp = model.guard_rate(self.guard, t, x, &self.plus, fp);
        let rm = model.guard_rate(self.guard, t, x, &self.minus, fm);
        (filippov_fraction(rp, rm), rp, rm)
    }

    /// The Filippov vector field at `(t, x)` into `out`, using `fp`, `fm` as scratch; returns `a`.
    pub fn field<M: HybridModel<Mode = Mode> + ?Sized>(
        &self,
        model: &M,
        t: f64,
        x: &[f64],
        fp: &mut [f64],
        fm: &mut [f64],
        out: &mut [f64],
    ) -> f64 {
        let (a, _, _) = self.rates(model, t, x, fp, fm);
        for ((o, p), m) in out.iter_mut().zip(fp.iter()).zip(fm.iter()) {
            *o = a * p + (1.0 - a) * m;
        }
        a
    }

    /// `(a, g'+, g'-)` at `(t, x)`, allocating its own scratch (for observers; the
    /// integrator's hot path uses [`SlidingState::rates`]).
    pub fn fraction<M: HybridModel<Mode = Mode> + ?Sized>(
        &self,
        model: &M,
        t: f64,
        x: &[f64],
    ) -> (f64, f64, f64) {
        let n = x.len();
        let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
        self.rates(model, t, x, &mut fp, &mut fm)
    }
}

#[cfg(test)]
mod tests {
    use super::filippov_fraction;

    #[test]
    fn fraction_balances_the_rates() {
        // x' = 0.5 - sgn(x): f+ = -0.5, f- = 1.5 on g = x: a = 0.75.
        let a = filippov_fraction(-0.5, 1.5);
        assert!((a - 0.75).abs() < 1e-15);
        assert!((a * -0.5 + (1.0 - a) * 1.5).abs() < 1e-15);
    }

    #[test]
    fn at_the_exit_margin_the_fraction_has_left_the_unit_interval_by_rel() {
        // Entered with g'+ = -0.5, g'- = 1.5 (g'- - g'+ = 2, as for an affine loop all the
        // way): the negative side's exit is at g'- = -m, where the unclamped fraction
        // g'- / (g'- - g'+) is -rel; the positive side's at g'+ = m, where it is 1 + rel.
        let rel = 1e-10;
        let m = super::exit_margin(-0.5, 1.5, rel);
        assert!((m - 2e-10).abs() < 1e-25);
        let unclamped = |rp: f64, rm: f64| rm / (rm - rp);
        assert!((unclamped(-m - 2.0, -m) + rel).abs() < 1e-20);
        assert!((unclamped(m, m + 2.0) - (1.0 + rel)).abs() < 1e-15);
    }

    #[test]
    fn fraction_leaves_the_unit_interval_only_by_clamping() {
        assert_eq!(filippov_fraction(0.1, 1.0), 1.0);
        assert_eq!(filippov_fraction(-1.0, -0.1), 0.0);
        assert_eq!(filippov_fraction(0.0, 0.0), 1.0);
    }
}
