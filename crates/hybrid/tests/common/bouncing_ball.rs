//! The bouncing ball dropped until the Zeno guard stops it, by either engine, beside its closed
//! form: the set-up the known-answer tests of both engines share.

use oosim_hybrid::known::BouncingBall;
use oosim_hybrid::{SimError, Simulator, SolverConfig};

use super::{Engine, Recorder};

/// Impacts compared with the closed form (the later ones crowd towards the accumulation).
pub const CHECKED_IMPACTS: usize = 20;

/// The default ball from its initial state to at most t = 20 s, with the Zeno guard at more
/// than 10 impacts within 10 us, recorded with 8 interior samples a step.
#[derive(Debug)]
pub struct BallRun {
    /// The model.
    pub ball: BouncingBall,
    /// Steps, samples and events of the run.
    pub rec: Recorder,
    /// How the run ended (it must fail).
    pub err: SimError,
    /// Impact times, in order (s).
    pub impacts: Vec<f64>,
}

impl BallRun {
    /// Runs the ball with `engine` and `cfg` (its Zeno settings replaced); panics unless the
    /// run fails after more than [`CHECKED_IMPACTS`] impacts.
    pub fn new(engine: Engine, cfg: SolverConfig) -> Self {
        let mut ball = BouncingBall::default();
        let mut x = ball.initial_state();
        let cfg = SolverConfig {
            zeno_max_jumps: 10,
            zeno_window: 1e-5,
            ..cfg
        };
        let mut rec = Recorder::with_samples(8);
        let err = engine
            .run(
                &mut Simulator::new(cfg),
                &mut ball,
                &mut x,
                &mut (),
                20.0,
                &mut rec,
            )
            .expect_err("the bounces accumulate before t = 20 s");
        let impacts = rec.guard_times("impact");
        assert!(
            impacts.len() > CHECKED_IMPACTS,
            "only {} impacts",
            impacts.len()
        );
        Self {
            ball,
            rec,
            err,
            impacts,
        }
    }

    /// Each of the first [`CHECKED_IMPACTS`] impacts within `tol` (s) of its closed form
    /// `t_k` ([`BouncingBall::impact_time`]).
    pub fn assert_impacts_within(&self, tol: f64) {
        for (k, &t) in self.impacts.iter().take(CHECKED_IMPACTS).enumerate() {
            let exact = self.ball.impact_time(k + 1);
            assert!(
                (t - exact).abs() <= tol,
                "impact {}: {t} vs {exact} ({:e})",
                k + 1,
                t - exact
            );
        }
    }

    /// The run ended as Zeno behaviour at the last impact: 11 impacts within the 1e-5 s
    /// window, within the window of the closed-form accumulation time `t_inf`
    /// ([`BouncingBall::accumulation_time`]).
    pub fn assert_zeno_at_the_accumulation(&self) {
        let t_inf = self.ball.accumulation_time();
        match self.err {
            SimError::Zeno {
                ref surface,
                time,
                count,
                window,
            } => {
                assert_eq!(surface, "impact");
                assert_eq!(count, 11);
                assert_eq!(window, 1e-5);
                assert!(
                    (time - t_inf).abs() <= 1e-5,
                    "Zeno at {time}, accumulation at {t_inf} ({:e})",
                    time - t_inf
                );
                assert_eq!(self.err.time(), Some(time));
                assert_eq!(*self.impacts.last().unwrap(), time);
            }
            ref other => panic!("expected Zeno, got {other:?}"),
        }
    }

    /// The lowest height of the ball at any step end or sample (m): never below the floor
    /// but for the integration error.
    pub fn lowest(&self) -> f64 {
        self.rec
            .points
            .iter()
            .map(|p| p.1[0])
            .fold(f64::INFINITY, f64::min)
    }
}
