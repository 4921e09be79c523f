//! The system shown, as one description every door reads: the core's
//! [`System`] and start that the Integrators window measures and the fate
//! map classifies, the name that titles windows and exports, and the
//! top level of the page's `state()` (time, state, `H`, `C`, `L` with the
//! point it is measured against, the integrator).
//!
//! With a system on ℝⁿ loaded, the ℝ³ run the app keeps for when it is
//! unloaded is hidden; nothing here reads it then. The rigid body and a
//! typed system are read from the ℝ³ run, a system on ℝⁿ from its own run
//! ([`crate::live::rn_run::RnRun`]).

use std::sync::Arc;

use casimir_core::unified::{Kind, System};

use crate::live::LiveRun;

use super::CasimirApp;

impl CasimirApp {
    /// The system shown and its start, as the core's one type.
    ///
    /// # Errors
    /// The ℝ³ run's setting does not make a body (unreachable once a run
    /// exists: its setting was validated), in the setting's words.
    pub fn shown_system(&self) -> Result<(System, Vec<f64>), String> {
        if let Some(rn) = &self.rn {
            return Ok((
                System::Poisson(Arc::clone(&rn.system), rn.setting.spec.clone()),
                rn.setting.x0.clone(),
            ));
        }
        let setting = self.run.setting();
        let x0 = setting.x0.to_vec();
        if let (Some(system), Some(spec)) = (self.run.sim().custom_system(), self.run.spec()) {
            return Ok((System::Typed(Arc::clone(system), spec.clone()), x0));
        }
        let body = setting.body().map_err(|e| e.to_string())?;
        Ok((System::RigidBody(body), x0))
    }

    /// The run shown: the one on ℝⁿ where a system on ℝⁿ is loaded, else
    /// the ℝ³ run (the one place the app picks between its two runs for
    /// the clock, the Step button and a frame's advance).
    #[must_use]
    pub fn live(&self) -> &dyn LiveRun {
        match &self.rn {
            Some(rn) => rn,
            None => &self.run,
        }
    }

    /// [`CasimirApp::live`], to advance.
    pub fn live_mut(&mut self) -> &mut dyn LiveRun {
        match &mut self.rn {
            Some(rn) => rn,
            None => &mut self.run,
        }
    }

    /// The time shown of the system shown (the clock the cloud follows).
    #[must_use]
    pub fn shown_time(&self) -> f64 {
        self.live().time()
    }

    /// The kind of system shown.
    #[must_use]
    pub fn shown_kind(&self) -> Kind {
        if self.rn.is_some() {
            Kind::Poisson
        } else if self.run.spec().is_some() {
            Kind::Typed
        } else {
            Kind::RigidBody
        }
    }

    /// The system shown in a few words, for titles (`rigid body, case I`,
    /// `typed: H = …`, `heavy-top on R^6`).
    #[must_use]
    pub fn shown_name(&self) -> String {
        if let Some(rn) = &self.rn {
            let what = rn.setting.preset.unwrap_or(rn.setting.structure.as_str());
            return format!("{what} on R^{}", rn.system.dim());
        }
        match self.run.spec() {
            Some(spec) => format!("typed: H = {}, K = {}", spec.hamiltonian, spec.casimir),
            None => format!("rigid body, case {}", self.run.setting().case.name()),
        }
    }

    /// The system shown as a file name's part (`case-I`, `custom`,
    /// `heavy-top`).
    #[must_use]
    pub fn shown_file_part(&self) -> String {
        if let Some(rn) = &self.rn {
            return rn
                .setting
                .preset
                .unwrap_or(rn.setting.structure.as_str())
                .to_owned();
        }
        match self.run.spec() {
            Some(_) => "custom".to_owned(),
            None => format!("case-{}", self.run.setting().case.name()),
        }
    }

    /// The top level of the page's `state()` for the system shown: `{ kind,
    /// name, variables, t, x, H, H0, C, C0, K, L, equilibrium, case,
    /// inertia, integrator, error }`. `L` is measured against `equilibrium`
    /// (the rigid body's predicted limit; for the other kinds the
    /// asymptotically stable point of the level nearest the state), null
    /// where there is none. `case` and `inertia` are the rigid body's (null
    /// for the other kinds); `C0` is the rigid body's `|x|²/2` and a typed
    /// system's `K` (null on ℝⁿ, whose kept Casimirs are `K`).
    #[must_use]
    pub fn shown_state(&self) -> serde_json::Value {
        let kind = self.shown_kind();
        if let Some(rn) = &self.rn {
            let (first, now) = (&rn.samples[0], rn.current());
            let equilibrium = rn.nearest_stable().map(|(_, e)| e.x.clone());
            return serde_json::json!({
                "kind": kind.name(),
                "name": self.shown_name(),
                "variables": rn.system.names(),
                "t": now.t,
                "x": now.x,
                "H": now.h,
                "H0": first.h,
                "C": now.c,
                "C0": serde_json::Value::Null,
                "K": now.k,
                "L": rn.lyapunov(now),
                "equilibrium": equilibrium,
                "case": serde_json::Value::Null,
                "inertia": serde_json::Value::Null,
                "integrator": rn.method.name(),
                "error": rn.error,
            });
        }
        let sim = self.run.sim();
        let s = sim.sample();
        let setting = sim.setting();
        let rigid = kind == Kind::RigidBody;
        let variables = self
            .shown_system()
            .map_or_else(|_| Vec::new(), |(system, _)| system.names());
        serde_json::json!({
            "kind": kind.name(),
            "name": self.shown_name(),
            "variables": variables,
            "t": s.t,
            "x": s.x,
            "H": s.h,
            "H0": sim.initial_energy(),
            "C": s.c,
            "C0": s.c0,
            "K": if rigid { serde_json::Value::Null } else { serde_json::json!([s.c0]) },
            "L": self.run.lyapunov(),
            "equilibrium": self.run.limit(),
            "case": if rigid { serde_json::json!(setting.case.name()) } else { serde_json::Value::Null },
            "inertia": if rigid { serde_json::json!(setting.inertia) } else { serde_json::Value::Null },
            "integrator": setting.method.name(),
            "error": self.run.error,
        })
    }

    /// The page's `state()`: the system shown's `{ kind, name, variables,
    /// t, x, H, H0, C, C0, K, L, equilibrium, case, inertia, integrator,
    /// error }` ([`CasimirApp::shown_state`]), then `backend, frames,
    /// notices, cloud, system, rn, theme, layout, camera, fate_map`: `rn` as
    /// [`CasimirApp::rn_state`] writes it (null without a system on ℝⁿ),
    /// `cloud` and `system` as [`CasimirApp::cloud_state`] and
    /// [`CasimirApp::system_state`] write them.
    #[must_use]
    pub fn page_state(&self) -> serde_json::Value {
        let mut state = self.shown_state();
        for (key, value) in [
            ("backend", serde_json::json!(self.backend)),
            ("frames", serde_json::json!(self.frames)),
            ("notices", serde_json::json!(self.notices)),
            ("cloud", self.cloud_state()),
            ("system", self.system_state()),
            ("rn", self.rn_state()),
            ("theme", serde_json::json!(self.theme_name())),
            ("layout", self.layout_state()),
            ("camera", self.camera_state()),
            ("fate_map", self.fate_map_state()),
        ] {
            state[key] = value;
        }
        state
    }
}
