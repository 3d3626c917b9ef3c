//! The PI step-size controller of Hairer–Wanner (*Solving ODEs I*, II.4, with Lund's
//! stabilisation as in `dopri5`), and the initial step heuristic.

use crate::config::SolverConfig;

/// State of the PI controller between steps.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StepControl {
    expo1: f64,
    beta: f64,
    safety: f64,
    /// 1 / fac_min: the largest shrink divisor.
    facc1: f64,
    /// 1 / fac_max.
    facc2: f64,
    facold: f64,
    last_rejected: bool,
}

impl StepControl {
    pub(crate) fn new(cfg: &SolverConfig) -> Self {
        Self {
            expo1: 0.2 - cfg.beta * 0.75,
            beta: cfg.beta,
            safety: cfg.safety,
            facc1: 1.0 / cfg.fac_min,
            facc2: 1.0 / cfg.fac_max,
            facold: 1e-4,
            last_rejected: false,
        }
    }

    /// Forget the error history (after a jump the next step is a fresh start).
    pub(crate) fn restart(&mut self) {
        self.facold = 1e-4;
        self.last_rejected = false;
    }

    /// Given the error norm `err` of a step of size `h`, whether it is accepted and the next
    /// step size to try.
    pub(crate) fn next(&mut self, err: f64, h: f64) -> (bool, f64) {
        let fac11 = err.powf(self.expo1);
        if err <= 1.0 {
            let fac = fac11 / self.facold.powf(self.beta);
            let fac = (fac / self.safety).clamp(self.facc2, self.facc1);
            let mut hnew = h / fac;
            self.facold = err.max(1e-4);
            if self.last_rejected {
                hnew = hnew.min(h);
            }
            self.last_rejected = false;
            (true, hnew)
        } else {
            self.last_rejected = true;
            (false, h / self.facc1.min(fac11 / self.safety))
        }
    }
}

/// Hairer–Wanner's initial step guess (`hinit` of `dopri5`, order 5): from `f0 = f(t, y)` and
/// one more evaluation `f1 = f(t + h0, y + h0 f0)` written by `eval_f1`.
pub(crate) fn initial_step(
    y: &[f64],
    f0: &[f64],
    scale: impl Fn(usize, f64) -> f64,
    h_max: f64,
    remaining: f64,
    mut eval_f1: impl FnMut(f64, &mut [f64]),
    work: &mut [f64],
) -> f64 {
    let n = y.len().max(1) as f64;
    let (mut dnf, mut dny) = (0.0, 0.0);
    for i in 0..y.len() {
        let sk = scale(i, y[i].abs());
        dnf += (f0[i] / sk).powi(2);
        dny += (y[i] / sk).powi(2);
    }
    dnf /= n;
    dny /= n;
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
        1e-6
    } else {
        (dny / dnf).sqrt() * 0.01
    };
    h = h.min(h_max).min(remaining);
    eval_f1(h, work);
    let mut der2 = 0.0;
    for i in 0..y.len() {
        let sk = scale(i, y[i].abs());
        der2 += ((work[i] - f0[i]) / sk).powi(2);
    }
    let der2 = (der2 / n).sqrt() / h;
    let der12 = der2.abs().max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(0.2)
    };
    (100.0 * h).min(h1).min(h_max).min(remaining)
}
