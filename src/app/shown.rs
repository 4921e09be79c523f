//! The system shown, as one description every door reads: the core's
//! [`System`] and start that the Integrators window measures and the fate
//! map classifies, the name that titles windows and exports, and the
//! top level of the page's `state()` (time, state, `H`, `C`, `L` with the
//! point it is measured against, the integrator).
//!
//! Each answer is the run shown's ([`CasimirApp::live`], through
//! [`LiveRun`]): with a system on ℝⁿ loaded, the ℝ³ run the app keeps for
//! when it is unloaded is hidden, and nothing here reads it.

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
        self.live().system()
    }

    /// The run shown as every run answers ([`CasimirApp::shown_run`]: the
    /// clock, the Step button, a frame's advance and every description
    /// below ask it).
    #[must_use]
    pub fn live(&self) -> &dyn LiveRun {
        self.shown_run()
    }

    /// [`CasimirApp::live`], to advance.
    pub fn live_mut(&mut self) -> &mut dyn LiveRun {
        self.run.get_mut()
    }

    /// The time shown of the system shown (the clock the cloud follows).
    #[must_use]
    pub fn shown_time(&self) -> f64 {
        self.live().time()
    }

    /// The kind of system shown.
    #[must_use]
    pub fn shown_kind(&self) -> Kind {
        self.live().kind()
    }

    /// The system shown in a few words, for titles (`rigid body, case I`,
    /// `typed: H = …`, `heavy-top on R^6`).
    #[must_use]
    pub fn shown_name(&self) -> String {
        self.live().name()
    }

    /// The system shown as a file name's part (`case-I`, `custom`,
    /// `heavy-top`).
    #[must_use]
    pub fn shown_file_part(&self) -> String {
        self.live().file_part()
    }

    /// The name of an export of the system shown, at the time shown
    /// (`casimir-heavy-top-t40.png`): the PNG and the fates CSV.
    #[must_use]
    pub fn shown_file_name(&self, kind: crate::export::Kind) -> String {
        crate::export::file_name(self.live(), kind)
    }

    /// The name of a recording of the system shown
    /// (`casimir-heavy-top-t40.webm`).
    #[must_use]
    pub fn recording_name(&self) -> String {
        self.shown_file_name(crate::export::Kind::Png)
            .replace(".png", ".webm")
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
        self.live().state()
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
