//! The fate maps in the app, stepped in the background of the frames while
//! shown: the rigid body's on its ellipsoid (on the GPU where the device
//! computes), a typed system's on its level, and a system on ℝⁿ's on a
//! slice of its level, shown in its own window
//! ([`crate::rn::fate_window`]) and exported as the CLI's fates CSV.

use super::CasimirApp;

impl CasimirApp {
    /// Works on the fate map of the system shown for a frame's slice.
    pub(super) fn step_fate_maps(
        &mut self,
        ui: &egui::Ui,
        render_state: Option<&egui_wgpu::RenderState>,
    ) {
        self.step_rn_fates(ui);
        if self.options.fate_map
            && self.rn.is_none()
            && let Some(system) = self.run.sim().custom_system()
            && self.typed_fates.needs_work(system, &self.run.setting().x0)
        {
            let frame_s = f64::from(ui.input(|i| i.unstable_dt));
            let budget = crate::custom::fate_map::FRAME_BUDGET_S
                .max(crate::cloud::CPU_FRAME_SHARE * frame_s.min(1.0));
            self.typed_fates
                .step(system, &self.run.setting().x0, budget);
            ui.ctx().request_repaint();
        }
        if self.options.fate_map
            && self.rn.is_none()
            && self.run.spec().is_none()
            && !self.fate_map.finished()
        {
            // Where the device computes, the GPU path; else the CPU's slice
            // (`fate_map::cpu_budget`).
            let gpu = render_state
                .filter(|rs| crate::render::cloud::supports_compute(&rs.adapter, &rs.device));
            let frame_s = f64::from(ui.input(|i| i.unstable_dt));
            match gpu {
                Some(rs) => {
                    self.fate_map
                        .step_gpu(self.run.setting(), &rs.device, &rs.queue, frame_s);
                }
                None => {
                    let budget = crate::cloud::fate_map::cpu_budget(frame_s);
                    self.fate_map.step(self.run.setting(), budget);
                }
            }
            ui.ctx().request_repaint();
        }
    }

    /// Works on the ℝⁿ fate map for a frame's slice while it is shown.
    pub(super) fn step_rn_fates(&mut self, ui: &egui::Ui) {
        let Some(rn) = &self.rn else { return };
        let axes = self.rn_slice.axes();
        if !self.options.fate_map || !self.rn_fates.needs_work(&rn.system, &rn.setting.x0, axes) {
            return;
        }
        let frame_s = f64::from(ui.input(|i| i.unstable_dt));
        let budget = crate::rn::fate_map::FRAME_BUDGET_S
            .max(crate::cloud::CPU_FRAME_SHARE * frame_s.min(1.0));
        self.rn_fates.step(&rn.system, &rn.setting.x0, axes, budget);
        ui.ctx().request_repaint();
    }

    /// The ℝⁿ fate map's window, while the map is shown.
    pub(super) fn show_rn_fates(&mut self, ui: &egui::Ui) {
        if self.rn.is_none() || !self.options.fate_map {
            return;
        }
        let title = self.shown_name();
        let Some(rn) = &self.rn else {
            return;
        };
        let mut open = true;
        let export = crate::rn::fate_window::show(
            ui.ctx(),
            &mut open,
            &crate::rn::fate_window::Shown {
                title: &title,
                system: &rn.system,
                x0: &rn.setting.x0,
                critical: &rn.critical,
            },
            &self.rn_fates,
            &mut self.rn_slice,
        );
        if !open {
            self.options.fate_map = false;
            self.edit.raw.fate_map = false;
        }
        if export {
            self.export(ui.ctx(), crate::export::Kind::Fates);
        }
    }

    /// The fate map's finished level as the fates CSV, as `casimir fate
    /// --grid` writes it for the kind shown, named after the system shown.
    pub(super) fn fates_csv(&self) -> Result<(String, Vec<u8>), String> {
        use casimir_core::unified::Kind;
        let none =
            |tick: &str| format!("no fate map yet (tick \"{tick}\" and let it finish a level)");
        let mut bytes = Vec::new();
        let written = match self.shown_kind() {
            Kind::Poisson => {
                let (table, _) = self
                    .rn_fates
                    .done
                    .as_ref()
                    .ok_or_else(|| none("fate map on a slice"))?;
                crate::rn::fate_map::write_csv(&mut bytes, table)
            }
            Kind::Typed => {
                let level = self
                    .typed_fates
                    .done
                    .as_ref()
                    .ok_or_else(|| none("fate map on the level"))?;
                crate::custom::fate_map::write_grid_csv(
                    &mut bytes,
                    level.size.1,
                    &level.cells,
                    &level.equilibria,
                )
            }
            Kind::RigidBody => {
                let (_, cols, outcomes) = self
                    .fate_map
                    .outcomes_done()
                    .ok_or_else(|| none("fate map on the ellipsoid"))?;
                crate::export::write_grid_csv(&mut bytes, cols, &outcomes)
            }
        };
        written.map_err(|e| e.to_string())?;
        Ok((
            format!("casimir-{}-fates.csv", self.shown_file_part()),
            bytes,
        ))
    }
}
