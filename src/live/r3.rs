//! The two runs on ℝ³, one a kind: the rigid body's ([`RigidRun`]) and a
//! typed system's ([`TypedRun`]). Both are a [`Run`] (the integrator, trail
//! and plot history they share, reached through `Deref`); what differs
//! between them is written once in each one's impls, here for
//! [`LiveRun`] and in the app for what it draws, so that no impl asks which
//! of the two it is. [`super::Live::from`] decides it once, by whether the
//! run has formulas.

use std::ops::{Deref, DerefMut};
use std::sync::Arc;

use casimir_core::unified::{Kind, System};

use super::LiveRun;
use super::run::Run;
use crate::setting::params::RawSetting;

/// The rigid body's run (a [`Run`] without formulas).
pub struct RigidRun(pub Run);

/// A typed system's run (a [`Run`] of formulas).
pub struct TypedRun(pub Run);

impl Deref for RigidRun {
    type Target = Run;
    fn deref(&self) -> &Run {
        &self.0
    }
}

impl DerefMut for RigidRun {
    fn deref_mut(&mut self) -> &mut Run {
        &mut self.0
    }
}

impl Deref for TypedRun {
    type Target = Run;
    fn deref(&self) -> &Run {
        &self.0
    }
}

impl DerefMut for TypedRun {
    fn deref_mut(&mut self) -> &mut Run {
        &mut self.0
    }
}

/// What the two share of [`LiveRun`]: the clock, a frame's advance and the
/// Step button, the error, and the panel's fields that make the run.
macro_rules! shared_on_r3 {
    () => {
        fn time(&self) -> f64 {
            self.0.sim().time()
        }
        fn advance(&mut self, dt: f64) {
            self.0.advance(dt);
        }
        fn step(&mut self) {
            let h = self.0.setting().method.fixed_step().unwrap_or(0.1);
            self.0.step_once(h);
        }
        fn error(&self) -> Option<&str> {
            self.0.error.as_deref()
        }
        fn made_by(&self, raw: &RawSetting) -> bool {
            raw.rn.is_none()
                && raw.build().is_ok_and(|s| s == *self.0.setting())
                && raw.system.as_ref() == self.0.spec()
        }
        fn link_raw(&self, panel: &RawSetting) -> RawSetting {
            RawSetting {
                cloud: panel.cloud,
                system: self.0.spec().cloned(),
                sampling: panel.sampling,
                fate_map: panel.fate_map,
                ..RawSetting::from_setting(self.0.setting())
            }
        }
    };
}

/// The page's `state()` top level of an ℝ³ run of `system` (built once by
/// the caller: for the rigid body each build validates the setting), its
/// kind's own `K`, `case` and `inertia` null (each kind fills in its own).
fn state_of(live: &dyn LiveRun, run: &Run, system: Option<&System>) -> serde_json::Value {
    let sim = run.sim();
    let s = sim.sample();
    serde_json::json!({
        "kind": live.kind().name(),
        "name": system.map_or_else(|| live.name(), System::title),
        "variables": system.map_or_else(Vec::new, System::names),
        "t": s.t,
        "x": s.x,
        "H": s.h,
        "H0": sim.initial_energy(),
        "C": s.c,
        "C0": s.c0,
        "K": null,
        "L": run.lyapunov(),
        "equilibrium": run.limit(),
        "case": null,
        "inertia": null,
        "integrator": sim.setting().method.name(),
        "error": run.error,
    })
}

impl LiveRun for RigidRun {
    shared_on_r3!();
    fn kind(&self) -> Kind {
        Kind::RigidBody
    }
    fn system(&self) -> Result<(System, Vec<f64>), String> {
        let setting = self.setting();
        let body = setting.body().map_err(|e| e.to_string())?;
        Ok((System::RigidBody(body), setting.x0.to_vec()))
    }
    /// With the body's case and inertias (its `C₀` is its own column).
    fn state(&self) -> serde_json::Value {
        let body = self.setting().body().ok();
        let system = body.map(System::RigidBody);
        let mut state = state_of(self, self, system.as_ref());
        if let Some(body) = body {
            state["case"] = serde_json::json!(body.case().name());
            state["inertia"] = serde_json::json!(body.inertia());
        }
        state
    }
}

impl LiveRun for TypedRun {
    shared_on_r3!();
    fn kind(&self) -> Kind {
        Kind::Typed
    }
    fn system(&self) -> Result<(System, Vec<f64>), String> {
        let (Some(system), Some(spec)) = (self.sim().custom_system(), self.spec()) else {
            return Err("a typed run without its formulas".to_owned());
        };
        Ok((
            System::Typed(Arc::clone(system), spec.clone()),
            self.setting().x0.to_vec(),
        ))
    }
    /// With `K`, its one kept Casimir.
    fn state(&self) -> serde_json::Value {
        let system = self.system().ok().map(|(system, _)| system);
        let mut state = state_of(self, self, system.as_ref());
        state["K"] = serde_json::json!([self.sim().sample().c0]);
        state
    }
}
