//! What runs while the app shows it: a live run with its bounded trail and
//! plot history ([`run`]), the work–precision diagram computed a run per
//! frame ([`precision_job`]), and a sweep across a parameter filled in a few
//! starts per frame ([`sweep_job`]). Imports [`crate::setting`] and the core.
//! The ℝ³ run and the run on ℝⁿ answer the app through one trait,
//! [`LiveRun`], and the app holds one of them, a [`Live`].

pub mod precision_job;
pub mod r3;
pub mod rn_run;
pub mod run;
pub mod sweep_job;

use std::sync::Arc;

use casimir_core::unified::{Kind, System};

use crate::setting::params::{RawSetting, SettingError};

/// What the app asks of the run it shows, whichever kind it is (the ℝ³
/// run of the rigid body or a typed system, [`run::Run`], or the run on ℝⁿ,
/// [`rn_run::RnRun`]): its clock, a frame's advance, one step, the error
/// that stopped it, and how it is described: the core's one system type
/// (from which its kind, title and file name follow) and the top level of
/// the page's `state()`.
pub trait LiveRun {
    /// The system and its start, as the core's one type.
    ///
    /// # Errors
    /// The setting does not make a body (unreachable once a run exists:
    /// its setting was validated), in the setting's words.
    fn system(&self) -> Result<(System, Vec<f64>), String>;
    /// Its kind.
    fn kind(&self) -> Kind {
        self.system().map_or(Kind::RigidBody, |(s, _)| s.kind())
    }
    /// The system in a few words, for titles ([`System::title`]).
    fn name(&self) -> String {
        self.system().map_or_else(|e| e, |(s, _)| s.title())
    }
    /// The system as a part of a file's name ([`System::file_part`]).
    fn file_part(&self) -> String {
        self.system()
            .map_or_else(|_| "casimir".to_owned(), |(s, _)| s.file_part())
    }
    /// The top level of the page's `state()` for this run: `{ kind, name,
    /// variables, t, x, H, H0, C, C0, K, L, equilibrium, case, inertia,
    /// integrator, error }` (`crate::app::CasimirApp::shown_state`).
    fn state(&self) -> serde_json::Value;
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
    /// Whether the panel's fields `raw` would make this very run (so an
    /// edit that leaves them so restarts nothing).
    fn made_by(&self, raw: &RawSetting) -> bool;
    /// The fields that make this run again, for a link: the run's own
    /// system and start, the panel's display choices from `panel`.
    fn link_raw(&self, panel: &RawSetting) -> RawSetting;
}

/// The app's one live run, of one kind: the rigid body's or a typed
/// system's on ℝ³ (with their fixed-size fast paths), or one on ℝⁿ. Loading another system replaces
/// it; nothing runs behind the one shown.
#[allow(
    clippy::large_enum_variant,
    reason = "the app holds one, in place; boxing it would cost every access an indirection for nothing"
)]
pub enum Live {
    /// The rigid body.
    Rigid(r3::RigidRun),
    /// A typed system on ℝ³.
    Typed(r3::TypedRun),
    /// A system on ℝⁿ.
    Rn(rn_run::RnRun),
}

impl From<run::Run> for Live {
    /// A run on ℝ³ as the kind it is: typed where it has formulas (the one
    /// place the two are told apart).
    fn from(run: run::Run) -> Self {
        if run.spec().is_some() {
            Self::Typed(r3::TypedRun(run))
        } else {
            Self::Rigid(r3::RigidRun(run))
        }
    }
}

impl Live {
    /// The run on ℝ³, if it is one.
    #[must_use]
    pub fn r3(&self) -> Option<&run::Run> {
        match self {
            Self::Rigid(r3::RigidRun(run)) | Self::Typed(r3::TypedRun(run)) => Some(run),
            Self::Rn(_) => None,
        }
    }

    /// The run on ℝⁿ, if it is one.
    #[must_use]
    pub fn rn(&self) -> Option<&rn_run::RnRun> {
        match self {
            Self::Rn(run) => Some(run),
            Self::Rigid(_) | Self::Typed(_) => None,
        }
    }

    /// The run, whichever kind.
    #[must_use]
    pub fn get(&self) -> &dyn LiveRun {
        match self {
            Self::Rigid(run) => run,
            Self::Typed(run) => run,
            Self::Rn(run) => run,
        }
    }

    /// The run, to advance.
    pub fn get_mut(&mut self) -> &mut dyn LiveRun {
        match self {
            Self::Rigid(run) => run,
            Self::Typed(run) => run,
            Self::Rn(run) => run,
        }
    }

    /// The run the panel's fields `raw` make: on ℝⁿ where they hold a
    /// system on ℝⁿ, else on ℝ³ (the one place a run is made from them).
    ///
    /// # Errors
    /// The field that is wrong, with a message a person can act on.
    pub fn from_raw(raw: &RawSetting, trail_capacity: usize) -> Result<Self, SettingError> {
        if raw.rn.is_some() {
            return rn_run::RnRun::new(raw).map(Self::Rn);
        }
        let setting = raw.build()?;
        run::Run::with_system(setting, raw.system.as_ref(), trail_capacity)
            .map(Self::from)
            .map_err(|message| SettingError {
                // Unreachable in practice (`build` validated the setting);
                // named by the case, the whole choice.
                key: crate::setting::params::Field::Case,
                message,
            })
    }

    /// The same run from `t = 0`.
    #[must_use]
    pub fn restarted(&self) -> Self {
        match self {
            Self::Rigid(run) => Self::Rigid(r3::RigidRun(run.restarted())),
            Self::Typed(run) => Self::Typed(r3::TypedRun(run.restarted())),
            Self::Rn(run) => Self::Rn(run.restarted()),
        }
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
    /// The same system and start, gain and integrator.
    fn made_by(&self, raw: &RawSetting) -> bool {
        raw.rn.as_ref() == Some(&self.setting)
            && self.system.gain == raw.gain
            && self.method == raw.integrator.with(raw.dt, raw.rtol, raw.atol)
    }
    fn link_raw(&self, panel: &RawSetting) -> RawSetting {
        RawSetting {
            rn: Some(self.setting.clone()),
            ..panel.clone()
        }
    }
    fn kind(&self) -> Kind {
        Kind::Poisson
    }
    fn system(&self) -> Result<(System, Vec<f64>), String> {
        Ok((
            System::Poisson(Arc::clone(&self.system), self.setting.spec.clone()),
            self.setting.x0.clone(),
        ))
    }
    /// The preset's or the structure's name and the dimension
    /// (`heavy-top on R^6`).
    fn name(&self) -> String {
        format!("{} on R^{}", self.file_part(), self.system.dim())
    }
    /// The preset's or the structure's name (`heavy-top`).
    fn file_part(&self) -> String {
        self.setting
            .preset
            .unwrap_or(self.setting.structure.as_str())
            .to_owned()
    }
    fn state(&self) -> serde_json::Value {
        let (first, now) = (&self.samples[0], self.current());
        let equilibrium = self.nearest_stable().map(|(_, e)| e.x.clone());
        serde_json::json!({
            "kind": Kind::Poisson.name(),
            "name": self.name(),
            "variables": self.system.names(),
            "t": now.t,
            "x": now.x,
            "H": now.h,
            "H0": first.h,
            "C": now.c,
            // On ℝⁿ the kept Casimirs are `K`.
            "C0": null,
            "K": now.k,
            "L": self.lyapunov(now),
            "equilibrium": equilibrium,
            "case": null,
            "inertia": null,
            "integrator": self.method.name(),
            "error": self.error,
        })
    }
}
