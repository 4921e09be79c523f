//! What differs between the two runs the app can show, the ℝ³ run (the
//! rigid body or a typed system, [`Run`]) and the run on ℝⁿ ([`RnRun`]),
//! behind one trait the frame asks ([`ShownRun`]): the cloud made for it,
//! its trajectory export and its plots, on top of what every run answers
//! ([`LiveRun`]: the clock, the step, its description). The app picks the
//! run in one place ([`CasimirApp::shown_run`]); the frame, the exports and
//! the plots ask that choice instead of branching on the kind.

use crate::cloud::{Cloud, CloudRequest};
use crate::custom::levels::LevelJob;
use crate::export::Kind;
use crate::live::LiveRun;
use crate::live::rn_run::RnRun;
use crate::live::run::Run;
use crate::setting::sampling::Sampling;

use super::CasimirApp;

/// A run the app shows, with what the app's frame needs of it beyond
/// [`LiveRun`] (module docs).
pub trait ShownRun: LiveRun {
    /// A cloud for `request` (on the GPU where `gpu`, the adapter computing,
    /// and the request allow; capped to this machine where `interactive`),
    /// or `None` while it must wait: a typed system's cloud heads for its
    /// level's stable equilibria, which `levels` is still finding.
    fn cloud(
        &self,
        levels: &LevelJob,
        request: CloudRequest,
        gpu: bool,
        interactive: bool,
    ) -> Option<Result<Cloud, String>>;
    /// The trajectory as `kind` (CSV or JSON) sampled as asked: the file's
    /// name and bytes.
    ///
    /// # Errors
    /// A kind that is no trajectory, a run that cannot be sampled, in
    /// words for the panel.
    fn trajectory(&self, kind: Kind, sampling: Sampling) -> Result<(String, Vec<u8>), String>;
    /// The plots under the views.
    fn plots(&self, ui: &mut egui::Ui);
}

impl ShownRun for Run {
    fn cloud(
        &self,
        levels: &LevelJob,
        request: CloudRequest,
        gpu: bool,
        interactive: bool,
    ) -> Option<Result<Cloud, String>> {
        let Some(system) = self.sim().custom_system() else {
            return Some(Cloud::new(self.setting(), request, gpu, interactive));
        };
        let targets: Vec<[f64; 3]> = levels
            .equilibria
            .as_ref()?
            .iter()
            .filter(|e| e.stability == casimir_core::custom::Stability::Asymptotic)
            .map(|e| e.x)
            .collect();
        Some(Cloud::custom(
            self.setting(),
            system,
            &targets,
            request,
            gpu,
            interactive,
        ))
    }
    fn trajectory(&self, kind: Kind, sampling: Sampling) -> Result<(String, Vec<u8>), String> {
        let bytes = crate::export::trajectory(self, kind, sampling)?;
        Ok((
            crate::export::sampled_file_name(self, kind, sampling),
            bytes,
        ))
    }
    fn plots(&self, ui: &mut egui::Ui) {
        crate::ui::plots::show(ui, self);
    }
}

impl ShownRun for RnRun {
    /// Drawn in the first view's coordinates, which the GPU's kernel writes
    /// into its particles.
    fn cloud(
        &self,
        _: &LevelJob,
        request: CloudRequest,
        gpu: bool,
        interactive: bool,
    ) -> Option<Result<Cloud, String>> {
        let shown = crate::scene::poisson::triples(
            &self.setting.structure,
            self.system.names(),
            self.setting.coords,
        )
        .first()
        .map_or([Some(0), Some(1), Some(2)], |t| t.coords);
        Some(Cloud::rn(
            &self.system,
            &self.setting.x0,
            &self.critical,
            request,
            (gpu, shown),
            interactive,
        ))
    }
    fn trajectory(&self, kind: Kind, sampling: Sampling) -> Result<(String, Vec<u8>), String> {
        crate::export::rn_trajectory(self, kind, sampling)
    }
    fn plots(&self, ui: &mut egui::Ui) {
        crate::ui::plots::show_rn(ui, self);
    }
}

impl CasimirApp {
    /// The run shown: the one on ℝⁿ where a system on ℝⁿ is loaded, else
    /// the ℝ³ run. The one place the app picks between its two runs.
    #[must_use]
    pub fn shown_run(&self) -> &dyn ShownRun {
        match &self.rn {
            Some(rn) => rn,
            None => &self.run,
        }
    }
}
