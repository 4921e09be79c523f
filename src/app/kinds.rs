//! What differs between the runs the app can show, one a kind (the rigid
//! body's [`RigidRun`], a typed system's [`TypedRun`], both a [`Run`] on ℝ³,
//! and the run on ℝⁿ, [`RnRun`]), behind one trait the frame asks
//! ([`ShownRun`]), implemented once a kind: the cloud made for it,
//! its trajectory export, its plots and its fate map (a frame's work on it,
//! the page's `state().fate_map`, the fates CSV; each kind's map is one of
//! [`FateMaps`], kept by the app), on top of what every run answers
//! ([`LiveRun`]: the clock, the step, its description). The app picks the
//! run in one place ([`shown`]); the frame, the exports and the plots ask
//! that choice instead of branching on the kind.

use crate::cloud::{Cloud, CloudRequest};
use crate::custom::levels::LevelJob;
use crate::export::Kind;
use crate::live::r3::{RigidRun, TypedRun};
use crate::live::rn_run::RnRun;
use crate::live::run::Run;
use crate::live::{Live, LiveRun};
use crate::setting::sampling::Sampling;

use super::CasimirApp;

/// A run the app shows, with what the app's frame needs of it beyond
/// [`LiveRun`] (module docs).
pub trait ShownRun: LiveRun + super::views::ShownScene {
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
    /// Works on this run's fate map for a frame of `frame_s` seconds (on
    /// the GPU through `gpu` where the map has a GPU path); whether it
    /// worked (a repaint is then due).
    fn step_fates(
        &self,
        maps: FateMaps<'_>,
        frame_s: f64,
        gpu: Option<&egui_wgpu::RenderState>,
    ) -> bool;
    /// The page's `state().fate_map` of this run's map, without `shown`
    /// ([`CasimirApp::fate_map_state`] documents each kind's fields).
    fn fates_state(&self, app: &CasimirApp) -> serde_json::Value;
    /// This run's map's finished level as the fates CSV, as `casimir fate
    /// --grid` writes it for the kind.
    ///
    /// # Errors
    /// No level is finished yet: what to tick, in the panel's words.
    fn fates_csv(&self, app: &CasimirApp) -> Result<Vec<u8>, String>;
}

/// The app's fate maps, one a kind, lent to [`ShownRun::step_fates`] (the
/// run picks its own).
pub struct FateMaps<'a> {
    /// The rigid body's, on its ellipsoid.
    pub rigid: &'a mut crate::cloud::fate_map::FateMapJob,
    /// A typed system's, on its level.
    pub typed: &'a mut crate::custom::fate_map::TypedFateMap,
    /// A system on ℝⁿ's, on a slice of its level.
    pub rn: &'a mut crate::rn::fate_map::RnFateMap,
    /// The slice's axes.
    pub axes: (usize, usize),
}

/// What to tick where no level of a map is finished.
fn none_yet(tick: &str) -> String {
    format!("no fate map yet (tick \"{tick}\" and let it finish a level)")
}

impl ShownRun for RigidRun {
    fn cloud(
        &self,
        _: &LevelJob,
        request: CloudRequest,
        gpu: bool,
        interactive: bool,
    ) -> Option<Result<Cloud, String>> {
        Some(Cloud::new(self.setting(), request, gpu, interactive))
    }
    fn trajectory(&self, kind: Kind, sampling: Sampling) -> Result<(String, Vec<u8>), String> {
        r3_trajectory(self, kind, sampling)
    }
    fn plots(&self, ui: &mut egui::Ui) {
        crate::ui::plots::show(ui, self);
    }
    /// The map on the ellipsoid: where the device computes, the GPU path;
    /// else the CPU's slice (`fate_map::cpu_budget`).
    fn step_fates(
        &self,
        maps: FateMaps<'_>,
        frame_s: f64,
        gpu: Option<&egui_wgpu::RenderState>,
    ) -> bool {
        if maps.rigid.finished() {
            return false;
        }
        let setting = self.setting();
        match gpu.filter(|rs| crate::render::cloud::supports_compute(&rs.adapter, &rs.device)) {
            Some(rs) => maps.rigid.step_gpu(setting, &rs.device, &rs.queue, frame_s),
            None => maps
                .rigid
                .step(setting, crate::cloud::fate_map::cpu_budget(frame_s)),
        }
        true
    }
    fn fates_state(&self, app: &CasimirApp) -> serde_json::Value {
        let job = &app.fate_map;
        let (computing, progress) = match job.progress() {
            Some(((r, c), (done, total))) => {
                (serde_json::json!([r, c]), serde_json::json!([done, total]))
            }
            None => (serde_json::Value::Null, serde_json::Value::Null),
        };
        serde_json::json!({
            "done": job.done.as_ref().map(|d| [d.grid.rows, d.grid.cols]),
            "computing": computing,
            "progress": progress,
            "finished": job.finished(),
            "stopped": job.stopped,
            "path": job.path(),
            "gpu_error": job.gpu_error,
            "certified": job.certified_state(),
        })
    }
    fn fates_csv(&self, app: &CasimirApp) -> Result<Vec<u8>, String> {
        let (_, cols, outcomes) = app
            .fate_map
            .outcomes_done()
            .ok_or_else(|| none_yet("fate map on the ellipsoid"))?;
        let mut bytes = Vec::new();
        crate::export::write_grid_csv(&mut bytes, cols, &outcomes).map_err(|e| e.to_string())?;
        Ok(bytes)
    }
}

/// An ℝ³ run's trajectory export (the rigid body's and a typed system's
/// alike): its file's name and bytes.
fn r3_trajectory<R: LiveRun + std::ops::Deref<Target = Run>>(
    run: &R,
    kind: Kind,
    sampling: Sampling,
) -> Result<(String, Vec<u8>), String> {
    let bytes = crate::export::trajectory(run, kind, sampling)?;
    Ok((crate::export::sampled_file_name(run, kind, sampling), bytes))
}

impl ShownRun for TypedRun {
    /// Heads for the level's stable equilibria, which `levels` may still
    /// be finding.
    fn cloud(
        &self,
        levels: &LevelJob,
        request: CloudRequest,
        gpu: bool,
        interactive: bool,
    ) -> Option<Result<Cloud, String>> {
        let system = self.sim().custom_system()?;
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
        r3_trajectory(self, kind, sampling)
    }
    fn plots(&self, ui: &mut egui::Ui) {
        crate::ui::plots::show(ui, self);
    }
    /// The map on the level surface, on the CPU.
    fn step_fates(
        &self,
        maps: FateMaps<'_>,
        frame_s: f64,
        _: Option<&egui_wgpu::RenderState>,
    ) -> bool {
        let Some(system) = self.sim().custom_system() else {
            return false;
        };
        let x0 = &self.setting().x0;
        if !maps.typed.needs_work(system, x0) {
            return false;
        }
        let budget = crate::cloud::fate_map::cpu_budget_from(
            crate::custom::fate_map::FRAME_BUDGET_S,
            frame_s,
        );
        maps.typed.step(system, x0, budget);
        true
    }
    fn fates_state(&self, app: &CasimirApp) -> serde_json::Value {
        let typed = &app.typed_fates;
        serde_json::json!({
            "typed": true,
            "done": typed.done.as_ref().map(|d| [d.size.0, d.size.1]),
            "counts": typed.done.as_ref().map(|d| d.counts),
            "computing": typed.progress().map(|((r, c), _)| [r, c]),
            "finished": typed.finished(),
        })
    }
    fn fates_csv(&self, app: &CasimirApp) -> Result<Vec<u8>, String> {
        let level = app
            .typed_fates
            .done
            .as_ref()
            .ok_or_else(|| none_yet("fate map on the level"))?;
        let mut bytes = Vec::new();
        crate::custom::fate_map::write_grid_csv(
            &mut bytes,
            level.size.1,
            &level.cells,
            &level.equilibria,
        )
        .map_err(|e| e.to_string())?;
        Ok(bytes)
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
        let shown = super::views::triples(self)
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
    fn step_fates(
        &self,
        maps: FateMaps<'_>,
        frame_s: f64,
        _: Option<&egui_wgpu::RenderState>,
    ) -> bool {
        let x0 = &self.setting.x0;
        if !maps.rn.needs_work(&self.system, x0, maps.axes) {
            return false;
        }
        let budget =
            crate::cloud::fate_map::cpu_budget_from(crate::rn::fate_map::FRAME_BUDGET_S, frame_s);
        maps.rn.step(&self.system, x0, maps.axes, budget);
        true
    }
    fn fates_state(&self, app: &CasimirApp) -> serde_json::Value {
        let mut state = app.rn_fates.state();
        state["finished"] = serde_json::json!(app.rn_fates.finished());
        state["certified"] = app
            .rn_slice
            .certified
            .hoods()
            .iter()
            .map(|h| {
                serde_json::json!({
                    "fate": h.label,
                    "casimir_bound": h.casimir_bound.is_finite().then_some(h.casimir_bound),
                    "through": h.through,
                    "cells": h.count(),
                    "cells_on_level": h.on_level(),
                    "cut": h.cut,
                })
            })
            .collect();
        state
    }
    fn fates_csv(&self, app: &CasimirApp) -> Result<Vec<u8>, String> {
        let (table, _) = app
            .rn_fates
            .done
            .as_ref()
            .ok_or_else(|| none_yet("fate map on a slice"))?;
        let mut bytes = Vec::new();
        crate::rn::fate_map::write_csv(&mut bytes, table).map_err(|e| e.to_string())?;
        Ok(bytes)
    }
}

/// The app's run as a [`ShownRun`]: the one place the app looks at which
/// kind it holds (a function of the field, so that the fate maps beside it
/// can be lent while it is held).
pub fn shown(run: &Live) -> &dyn ShownRun {
    match run {
        Live::Rigid(run) => run,
        Live::Typed(run) => run,
        Live::Rn(rn) => rn,
    }
}

impl CasimirApp {
    /// The run shown, as a [`ShownRun`] ([`shown`]).
    #[must_use]
    pub fn shown_run(&self) -> &dyn ShownRun {
        shown(&self.run)
    }

    /// Works on the fate map of the run shown for a frame's slice, while
    /// the map is shown.
    pub(super) fn step_fate_maps(
        &mut self,
        ui: &egui::Ui,
        render_state: Option<&egui_wgpu::RenderState>,
    ) {
        if !self.options.fate_map {
            return;
        }
        let maps = FateMaps {
            rigid: &mut self.fate_map,
            typed: &mut self.typed_fates,
            rn: &mut self.rn_fates,
            axes: self.rn_slice.axes(),
        };
        let frame_s = f64::from(ui.input(|i| i.unstable_dt));
        if shown(&self.run).step_fates(maps, frame_s, render_state) {
            ui.ctx().request_repaint();
        }
    }
}
