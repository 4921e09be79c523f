//! What runs while the app shows it: a live run with its bounded trail and
//! plot history ([`run`]), the work–precision diagram computed a run per
//! frame ([`precision_job`]), and a sweep across a parameter filled in a few
//! starts per frame ([`sweep_job`]). Imports [`crate::setting`] and the core.
//! The ℝ³ run and the run on ℝⁿ answer the app through one trait,
//! [`LiveRun`].

pub mod precision_job;
pub mod rn_run;
pub mod run;
pub mod sweep_job;

/// What the app asks of the run it shows, whichever kind it is (the ℝ³
/// run of the rigid body or a typed system, [`run::Run`], or the run on ℝⁿ,
/// [`rn_run::RnRun`]): its clock, a frame's advance, one step, and the
/// error that stopped it.
pub trait LiveRun {
    /// The time reached.
    fn time(&self) -> f64;
    /// Advances by `dt` of simulated time (a failed step stops it and sets
    /// [`LiveRun::error`]).
    fn advance(&mut self, dt: f64);
    /// One step of the run's own size (its integrator's fixed step, or a
    /// sample on ℝⁿ), for the panel's Step button.
    fn step(&mut self);
    /// Why the run stopped, if it did.
    fn error(&self) -> Option<&str>;
}

impl LiveRun for run::Run {
    fn time(&self) -> f64 {
        self.sim().time()
    }
    fn advance(&mut self, dt: f64) {
        run::Run::advance(self, dt);
    }
    fn step(&mut self) {
        let h = self.setting().method.fixed_step().unwrap_or(0.1);
        self.step_once(h);
    }
    fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }
}

impl LiveRun for rn_run::RnRun {
    fn time(&self) -> f64 {
        self.time
    }
    fn advance(&mut self, dt: f64) {
        rn_run::RnRun::advance(self, dt);
    }
    fn step(&mut self) {
        rn_run::RnRun::advance(self, rn_run::SAMPLE_DT);
    }
    fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }
}
