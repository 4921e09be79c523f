//! The fate maps in the app beyond a frame's work on them (which the run
//! shown does, [`super::kinds::ShownRun::step_fates`]: the rigid body's on
//! its ellipsoid, on the GPU where the device computes, a typed system's on
//! its level, a system on ℝⁿ's on a slice of its level): the ℝⁿ map's own
//! window ([`crate::rn::fate_window`]) and the fates CSV of the map shown,
//! named after the system shown.

use super::CasimirApp;

impl CasimirApp {
    /// The ℝⁿ fate map's window, while the map is shown.
    pub(super) fn show_rn_fates(&mut self, ui: &egui::Ui) {
        let Some(rn) = self.run.rn().filter(|_| self.options.fate_map) else {
            return;
        };
        let title = self.shown_name();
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
        let bytes = self.shown_run().fates_csv(self)?;
        Ok((self.shown_file_name(crate::export::Kind::Fates), bytes))
    }
}
