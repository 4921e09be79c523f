//! The window's chrome: the theme, the top bar, the side panel (or the
//! phone's drawer), the help overlay, and the Hessian and work–precision
//! windows.

use super::*;

impl CasimirApp {
    /// Follows the theme asked for in the setting (or the system's
    /// preference, light where the system states none), and draws the 3D
    /// views to match.
    pub(super) fn apply_theme(&mut self, ctx: &egui::Context) {
        let preference = match self.edit.raw.theme {
            Some(crate::setting::params::Theme::Light) => egui::ThemePreference::Light,
            Some(crate::setting::params::Theme::Dark) => egui::ThemePreference::Dark,
            None => egui::ThemePreference::System,
        };
        if ctx.options(|o| o.theme_preference) != preference {
            ctx.set_theme(preference);
        }
        // Where the system says nothing (a bare X server, a headless
        // window), the views' own light paper rather than egui's dark.
        if ctx.options(|o| o.fallback_theme) != egui::Theme::Light {
            ctx.options_mut(|o| o.fallback_theme = egui::Theme::Light);
        }
        self.options.dark = ctx.theme() == egui::Theme::Dark;
    }

    /// The help overlay: keys, mouse and touch gestures.
    pub(super) fn show_help(&mut self, ui: &egui::Ui) {
        if !self.help_open {
            return;
        }
        let mut open = true;
        egui::Window::new("Keys and gestures")
            .open(&mut open)
            .collapsible(false)
            .resizable(false)
            .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
            .show(ui.ctx(), |ui| {
                egui::Grid::new("help")
                    .num_columns(2)
                    .spacing([16.0, 4.0])
                    .show(ui, |ui| {
                        for (what, how) in HELP {
                            ui.label(egui::RichText::new(*what).strong());
                            ui.label(*how);
                            ui.end_row();
                        }
                    });
            });
        self.help_open = open;
    }

    /// The side panel's contents, and the actions taken in it.
    pub(super) fn show_panel(&mut self, ui: &mut egui::Ui) {
        let actions = egui::ScrollArea::vertical()
            .show(ui, |ui| {
                let state = crate::ui::panel::PanelState {
                    raw: &self.edit.raw,
                    error: self.edit.error.as_ref(),
                    notices: &self.notices,
                    playing: self.playing,
                    time_scale: self.time_scale,
                    options: &self.options,
                    precision_open: self.precision.open,
                    sweep_open: self.sweep.open,
                    hessian_open: self.hessian_open,
                    run: &self.run,
                    backend: &self.backend,
                    cloud: self.cloud.as_ref(),
                    cloud_error: self.cloud_error.as_deref(),
                    fate_map: &self.fate_map,
                    typed_fates: &self.typed_fates,
                    rn_fates: &self.rn_fates,
                    equilibria: self.levels.equilibria.as_deref(),
                    certified: self
                        .levels
                        .certified
                        .as_ref()
                        .map_or(&[], |c| c.lines.as_slice()),
                    export_message: self.export_message.as_deref(),
                    png_scale: self.png_scale,
                    can_record: self.on_record.is_some(),
                };
                crate::ui::panel::show(ui, &state)
            })
            .inner;
        for action in actions {
            self.apply(ui.ctx(), action);
        }
    }

    /// Where the pointer is a finger, buttons and value fields at least
    /// [`TOUCH_TARGET`] high, with room between them.
    pub(super) fn touch_sized(&self, ui: &mut egui::Ui) {
        if !self.coarse_pointer {
            return;
        }
        let spacing = &mut ui.style_mut().spacing;
        spacing.interact_size.y = spacing.interact_size.y.max(TOUCH_TARGET);
        spacing.button_padding.x = spacing.button_padding.x.max(12.0);
        spacing.item_spacing.y = spacing.item_spacing.y.max(6.0);
    }

    /// The phone's and tablet's bar: the drawer, the plots, run/pause and help.
    pub(super) fn top_bar(&mut self, ui: &mut egui::Ui) {
        egui::Panel::top("bar").show(ui, |ui| {
            self.touch_sized(ui);
            ui.horizontal(|ui| {
                ui.toggle_value(&mut self.drawer_open, "Settings")
                    .on_hover_text("the setting, the run's controls and readouts");
                ui.toggle_value(&mut self.plots_open, "Plots")
                    .on_hover_text("C, L, |x − x_h|, |H − H₀|/H₀ and x against t");
                let label = if self.playing { "Pause" } else { "Run" };
                if ui
                    .button(label)
                    .on_hover_text("run or pause the simulation (Space)")
                    .clicked()
                {
                    self.playing = !self.playing;
                }
                ui.toggle_value(&mut self.help_open, "?")
                    .on_hover_text("keys and gestures");
                ui.label(egui::RichText::new("casimir").strong());
            });
        });
    }

    /// The body the Case III Hessian window tabulates, and the system shown
    /// where it is not that body: the rigid body shown has its own; any
    /// other system (typed, or on ℝⁿ with the ℝ³ run hidden) gets the
    /// paper's, and the window names the system shown.
    #[must_use]
    pub fn hessian_body(&self) -> (Setting, Option<String>) {
        match &self.run {
            Live::Rigid(run) => (*run.setting(), None),
            _ => (Setting::paper(), Some(self.shown_name())),
        }
    }

    /// The Case III Hessian window ([`crate::ui::hessian`]). Closing it drops
    /// `window=hessian` from the link.
    pub(super) fn show_hessian(&mut self, ui: &egui::Ui) {
        if !self.hessian_open {
            return;
        }
        let mut open = true;
        let (setting, other) = self.hessian_body();
        egui::Window::new("Case III Hessian: as printed, as measured")
            .open(&mut open)
            .default_width(560.0)
            .show(ui.ctx(), |ui| {
                crate::ui::hessian::show(ui, &setting, other.as_deref())
            });
        if !open {
            self.hessian_open = false;
            if self.edit.raw.window == Some(crate::setting::params::WindowKind::Hessian) {
                self.edit.raw.window = None;
                if let Some(callback) = &mut self.on_setting_change {
                    callback(&self.edit.raw);
                }
            }
        }
    }

    /// The "Integrators" window: the work–precision diagram of the current
    /// setting, one run computed per frame.
    pub(super) fn show_precision(&mut self, ui: &egui::Ui) {
        if !self.precision.open {
            return;
        }
        match self.shown_system() {
            Ok((system, x0)) => self.precision.step(&system, &x0),
            Err(e) => self.precision.error = Some(e),
        }
        let (done, total) = self.precision.progress();
        let title = format!(
            "{}: error at t = {} against {} ({done}/{total} runs)",
            self.shown_name(),
            crate::live::precision_job::APP_T_END,
            self.precision.reference_name()
        );
        let mut open = true;
        egui::Window::new("Integrators: work–precision")
            .open(&mut open)
            .default_size([560.0, 380.0])
            .show(ui.ctx(), |ui| {
                crate::ui::precision::show(
                    ui,
                    &self.precision.points,
                    egui::vec2(540.0, 340.0),
                    &title,
                );
                if let Some(e) = &self.precision.error {
                    ui.label(egui::RichText::new(e).color(egui::Color32::from_rgb(190, 30, 30)));
                }
            });
        self.precision.open = open;
        if done < total {
            ui.ctx().request_repaint();
        }
    }

    /// The "Across a parameter" window: the sweep's range, its curves filling
    /// in a few starts per frame ([`crate::live::sweep_job`]), and a click on
    /// a value loading that setting with its fate map.
    pub(super) fn show_sweep(&mut self, ui: &egui::Ui) {
        if !self.sweep.open {
            return;
        }
        self.sweep.step(None);
        let (done, total) = self.sweep.progress();
        let shown = self.shown_system();
        let formula_names = shown
            .as_ref()
            .map(|(s, _)| crate::live::sweep_job::SweepJob::formula_parameters(s))
            .unwrap_or_default();
        let run_hint = if formula_names.is_empty() {
            "classify every start of a 16×32 grid of this level for each value (DP5(4) to t = 3000)"
        } else {
            "classify 200 starts within 0.3·|x0| of x0 on this level for each value (to t = 3000), as casimir sweep --preset does"
        };
        let mut open = true;
        let mut run = false;
        let mut load = None;
        let job = &mut self.sweep;
        egui::Window::new("Across a parameter: basin fractions")
            .open(&mut open)
            .default_size([600.0, 440.0])
            .show(ui.ctx(), |ui| {
                ui.horizontal(|ui| {
                    parameter_picker(ui, job, &formula_names);
                    ui.label("from");
                    ui.add(egui::DragValue::new(&mut job.start).speed(0.01))
                        .on_hover_text("the first value");
                    ui.label("to");
                    ui.add(egui::DragValue::new(&mut job.end).speed(0.01))
                        .on_hover_text("the last value");
                    ui.label("values");
                    ui.add(egui::DragValue::new(&mut job.count).range(2..=65))
                        .on_hover_text("how many values, evenly spaced from the first to the last");
                    run = ui.button("Run").on_hover_text(run_hint).clicked();
                });
                if let Some(e) = &job.error {
                    ui.label(egui::RichText::new(e).color(egui::Color32::from_rgb(190, 30, 30)));
                }
                let title = format!("{done}/{total} values; click one to load it");
                // The swept parameter's name (the picker may have moved on).
                let name = job.formula_swept().unwrap_or_else(|| job.parameter.name());
                if let Some(x) =
                    crate::ui::sweep::show(ui, &job.rows, name, egui::vec2(580.0, 360.0), &title)
                {
                    // The nearest value computed.
                    load = job
                        .rows
                        .iter()
                        .min_by(|a, b| (a.value - x).abs().total_cmp(&(b.value - x).abs()))
                        .map(|r| r.index);
                }
            });
        self.sweep.open = open;
        if run {
            match &shown {
                Ok((system, x0)) => {
                    self.sweep
                        .begin_formula(system, x0, &self.edit.raw, &self.run_setting());
                }
                Err(e) => self.sweep.error = Some(e.clone()),
            }
        }
        if let Some(index) = load {
            self.load_sweep_value(index);
        }
        if done < total && self.sweep.error.is_none() {
            ui.ctx().request_repaint();
        }
    }

    /// Loads the sweep's value `index` (a click on the curves): its setting,
    /// with the fate map on the ellipsoid. Returns whether there was one.
    pub fn load_sweep_value(&mut self, index: usize) -> bool {
        if self.sweep.formula_swept().is_some() {
            let Some(raw) = self.sweep.formula_setting_at(index) else {
                return false;
            };
            self.edit.raw = raw;
            self.apply_edit();
            return true;
        }
        let Some(setting) = self.sweep.setting_at(index) else {
            return false;
        };
        let mut raw = crate::setting::params::RawSetting::from_setting(&setting);
        raw.fate_map = true;
        self.edit.raw = raw;
        self.apply_edit();
        true
    }
}

/// The sweep window's parameter: the rigid body's own, or for a typed or
/// ℝⁿ system one of `formula_names` (its formula parameters and `gain`).
fn parameter_picker(
    ui: &mut egui::Ui,
    job: &mut crate::live::sweep_job::SweepJob,
    formula_names: &[String],
) {
    use casimir_core::sweep::Parameter;
    if formula_names.is_empty() {
        egui::ComboBox::from_id_salt("sweep-parameter")
            .selected_text(job.parameter.name())
            .show_ui(ui, |ui| {
                for p in [
                    Parameter::M0,
                    Parameter::Inertia(0),
                    Parameter::Inertia(1),
                    Parameter::Inertia(2),
                    Parameter::Gain,
                ] {
                    ui.selectable_value(&mut job.parameter, p, p.name());
                }
            })
            .response
            .on_hover_text("the parameter that moves (m0 puts Case I or II into Case III)");
    } else {
        if !formula_names.contains(&job.formula_parameter) {
            job.formula_parameter = formula_names[0].clone();
        }
        egui::ComboBox::from_id_salt("sweep-formula-parameter")
            .selected_text(job.formula_parameter.as_str())
            .show_ui(ui, |ui| {
                for name in formula_names {
                    ui.selectable_value(&mut job.formula_parameter, name.clone(), name.as_str());
                }
            })
            .response
            .on_hover_text("a parameter of the formulas, or the gain k of the torque");
    }
}
