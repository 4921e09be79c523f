//! The eframe app: owns the run and the UI state, and draws one frame.
//!
//! [`CasimirApp::show`] is the whole frame — side panel, plots and the 3D area —
//! given an `egui::Ui` and egui-wgpu's render state. The desktop viewer (through
//! `eframe::App::ui`), the web page and the headless `--ui` screenshot all call
//! it, so they show the same thing. Edits go through [`crate::params`]: a valid
//! change restarts the run, an invalid one is shown beside its field and the last
//! valid run keeps going.

use casimir_core::Setting;
use casimir_core::vector::norm;

use crate::params::{RawSetting, SettingError};
use crate::render::{OrbitCamera, View3d, ViewRect};
use crate::run::Run;
use crate::scene::{self, SceneOptions};
use crate::scene_texture::SceneTexture;

/// Simulated time per second of wall time at start: the paper's Figure 1 run
/// converges visibly in about half a minute.
pub const DEFAULT_TIME_SCALE: f64 = 10.0;
/// Trail capacity in the viewer.
pub const TRAIL_CAPACITY: usize = 20_000;

/// Where the frame time comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Clock {
    /// egui's measured frame time (clamped to 0.1 s so a stall never jumps far).
    Wall,
    /// A fixed step per frame, for reproducible tests and screenshots.
    Fixed(f64),
}

/// The panel's editable copy of the setting and the error of its last edit.
#[derive(Clone, Debug)]
pub struct Edit {
    /// What the fields hold.
    pub raw: RawSetting,
    /// The part that is wrong, if the fields do not make a valid setting.
    pub error: Option<SettingError>,
}

/// A callback told of every accepted setting.
pub type SettingCallback = Box<dyn FnMut(&RawSetting)>;

/// The casimir app.
pub struct CasimirApp {
    /// The current (last valid) run.
    pub run: Run,
    /// The panel's fields.
    pub edit: Edit,
    /// Whether time advances.
    pub playing: bool,
    /// Simulated time per wall-clock second.
    pub time_scale: f64,
    /// Camera of the momentum view.
    pub momentum_camera: OrbitCamera,
    /// Camera of the body view.
    pub body_camera: OrbitCamera,
    /// Display options.
    pub options: SceneOptions,
    /// Frame clock.
    pub clock: Clock,
    /// Frames drawn so far.
    pub frames: u64,
    /// Messages to show at the top of the panel (e.g. from the URL).
    pub notices: Vec<String>,
    /// The graphics backend's name, for display.
    pub backend: String,
    /// The page's address without the hash (web only; empty natively).
    pub base_url: String,
    /// Called with the new setting after every accepted edit (the web page
    /// rewrites its URL hash from it).
    pub on_setting_change: Option<SettingCallback>,
    /// egui's context, kept from the last frame so that a change from outside
    /// the frame (the page's `setHash`) can ask for a repaint.
    pub ctx: Option<egui::Context>,
    /// The work–precision view ("Integrators").
    pub precision: crate::precision_job::PrecisionJob,
    /// The particle cloud, when `edit.raw.cloud.n > 0` (made on the first
    /// frame that knows the adapter, remade when the setting or the request
    /// changes).
    pub cloud: Option<crate::cloud::Cloud>,
    /// Why the requested cloud could not be made.
    pub cloud_error: Option<String>,
    /// The fate map on the ellipsoid, computed a slice per frame while shown.
    pub fate_map: crate::fate_map::FateMapJob,
    /// A custom system's equilibria and level surfaces, computed a slice per frame.
    pub levels: crate::levels::LevelJob,
    momentum: View3d,
    body: View3d,
    viewport: Option<SceneTexture>,
    rng: u64,
}

/// The default momentum-view camera.
#[must_use]
pub fn default_momentum_camera() -> OrbitCamera {
    OrbitCamera::new(1.1, 0.42, 4.2)
}

/// The default body-view camera.
#[must_use]
pub fn default_body_camera() -> OrbitCamera {
    OrbitCamera::new(0.8, 0.35, 7.5)
}

impl CasimirApp {
    /// An app running `setting` (which must be valid).
    ///
    /// # Errors
    /// An invalid setting.
    pub fn new(setting: Setting) -> Result<Self, String> {
        Ok(Self::with_run(Run::new(setting, TRAIL_CAPACITY)?))
    }

    /// The paper's Figure 1 setting.
    #[must_use]
    pub fn paper() -> Self {
        Self::with_run(Run::paper(TRAIL_CAPACITY))
    }

    fn with_run(run: Run) -> Self {
        let setting = *run.setting();
        Self {
            run,
            edit: Edit {
                raw: RawSetting::from_setting(&setting),
                error: None,
            },
            playing: true,
            time_scale: DEFAULT_TIME_SCALE,
            momentum_camera: default_momentum_camera(),
            body_camera: default_body_camera(),
            options: SceneOptions::default(),
            clock: Clock::Wall,
            frames: 0,
            notices: Vec::new(),
            backend: String::new(),
            base_url: String::new(),
            on_setting_change: None,
            ctx: None,
            precision: crate::precision_job::PrecisionJob::default(),
            cloud: None,
            cloud_error: None,
            fate_map: crate::fate_map::FateMapJob::default(),
            levels: crate::levels::LevelJob::default(),
            momentum: View3d::default(),
            body: View3d::default(),
            viewport: None,
            rng: 0x9E37_79B9_7F4A_7C15,
        }
    }

    /// Applies the panel's fields: restart on a valid setting, else keep the run
    /// and remember which field is wrong.
    pub fn apply_edit(&mut self) {
        let cloud_changed = self.cloud.as_ref().map_or(self.edit.raw.cloud.n > 0, |c| {
            c.request != self.edit.raw.cloud
        });
        if cloud_changed {
            self.cloud = None;
            self.cloud_error = None;
        }
        match self.edit.raw.build() {
            Ok(setting) => {
                self.edit.error = None;
                let spec = self.edit.raw.system.as_ref();
                if setting != *self.run.setting() || spec != self.run.spec() {
                    match Run::with_system(setting, spec, TRAIL_CAPACITY) {
                        Ok(run) => {
                            self.run = run;
                            self.cloud = None;
                            if !cloud_changed && let Some(callback) = &mut self.on_setting_change {
                                callback(&self.edit.raw);
                            }
                        }
                        Err(message) => {
                            // Unreachable in practice (`build` validated the
                            // setting); named by the case, the whole choice.
                            self.edit.error = Some(SettingError {
                                key: crate::params::Field::Case,
                                message,
                            });
                        }
                    }
                }
            }
            Err(e) => self.edit.error = Some(e),
        }
        if cloud_changed && let Some(callback) = &mut self.on_setting_change {
            callback(&self.edit.raw);
        }
    }

    /// The cloud as the page's `state().cloud` reports it:
    /// `{ n, path: "gpu" | "cpu", settled, fractions: { "+3": …, "cycle": … },
    /// t, median_t_settle, capped_from }`, or null without a cloud (with
    /// `{ error }` when the requested one could not be made).
    #[must_use]
    pub fn cloud_state(&self) -> serde_json::Value {
        match (&self.cloud, &self.cloud_error) {
            (Some(c), _) => {
                let fractions: serde_json::Map<String, serde_json::Value> = c
                    .fractions()
                    .into_iter()
                    .map(|(label, f)| (label, serde_json::json!(f)))
                    .collect();
                serde_json::json!({
                    "n": c.len(),
                    "path": c.path.name(),
                    "settled": c.stats.settled(),
                    "fractions": fractions,
                    "t": c.stats_t,
                    "median_t_settle": c.stats.median_t_settle,
                    "capped_from": c.capped_from,
                })
            }
            (None, Some(e)) => serde_json::json!({ "error": e }),
            (None, None) => serde_json::Value::Null,
        }
    }

    /// A custom system as the page's `state().system` reports it:
    /// `{ H, K, phi, parameters: { name: value }, equilibria: [{ x,
    /// eigenvalues, stability }] | null }`, or null for the rigid body.
    #[must_use]
    pub fn system_state(&self) -> serde_json::Value {
        let Some(spec) = self.run.spec() else {
            return serde_json::Value::Null;
        };
        let parameters: serde_json::Map<String, serde_json::Value> = spec
            .parameters
            .iter()
            .map(|(n, v)| (n.clone(), serde_json::json!(v)))
            .collect();
        let equilibria = self.levels.equilibria.as_ref().map(|list| {
            list.iter()
                .map(|e| {
                    serde_json::json!({
                        "x": e.x,
                        "eigenvalues": e.eigenvalues,
                        "stability": e.stability.label(),
                    })
                })
                .collect::<Vec<_>>()
        });
        serde_json::json!({
            "H": spec.hamiltonian,
            "K": spec.casimir,
            "phi": spec.phi,
            "parameters": parameters,
            "equilibria": equilibria,
        })
    }

    /// Makes the requested cloud if there is none: on the GPU where the
    /// adapter of `render_state` computes, capped to this machine on an interactive CPU
    /// path.
    pub fn ensure_cloud(&mut self, render_state: Option<&egui_wgpu::RenderState>) {
        let request = self.edit.raw.cloud;
        if request.n == 0 || self.cloud.is_some() || self.cloud_error.is_some() {
            return;
        }
        let interactive = self.clock == Clock::Wall;
        if let Some(system) = self.run.sim().custom_system() {
            // Its targets are the level's stable equilibria: wait for them.
            let Some(equilibria) = &self.levels.equilibria else {
                return;
            };
            let targets: Vec<[f64; 3]> = equilibria
                .iter()
                .filter(|e| e.stability == casimir_core::custom::Stability::Asymptotic)
                .map(|e| e.x)
                .collect();
            match crate::cloud::Cloud::custom(
                self.run.setting(),
                system,
                &targets,
                request,
                interactive,
            ) {
                Ok(cloud) => self.cloud = Some(cloud),
                Err(e) => self.cloud_error = Some(e),
            }
            return;
        }
        let gpu = render_state
            .is_some_and(|rs| crate::render::cloud::supports_compute(&rs.adapter, &rs.device));
        match crate::cloud::Cloud::new(self.run.setting(), request, gpu, interactive) {
            Ok(cloud) => self.cloud = Some(cloud),
            Err(e) => self.cloud_error = Some(e),
        }
    }

    /// A link that reproduces this run: the page's address (on the web) plus the
    /// setting as a URL hash.
    #[must_use]
    pub fn link(&self) -> String {
        let raw = crate::params::RawSetting {
            cloud: self.edit.raw.cloud,
            system: self.run.spec().cloned(),
            ..crate::params::RawSetting::from_setting(self.run.setting())
        };
        format!("{}{}", self.base_url, crate::hash::format(&raw))
    }

    /// Restarts the current setting from `t = 0`.
    pub fn reset(&mut self) {
        self.run = self.run.restarted();
        self.cloud = None;
    }

    /// Applies one of the panel's actions.
    pub fn apply(&mut self, ctx: &egui::Context, action: crate::ui::panel::Action) {
        use crate::ui::panel::Action;
        match action {
            Action::Edit(raw) => {
                self.edit.raw = *raw;
                self.apply_edit();
            }
            Action::TogglePlay => self.playing = !self.playing,
            Action::Step => {
                self.playing = false;
                let h = self.run.setting().method.fixed_step().unwrap_or(0.1);
                self.run.step_once(h);
            }
            Action::Reset => self.reset(),
            Action::CopyLink => ctx.copy_text(self.link()),
            Action::RandomOnSphere => {
                let r = norm(&self.run.sim().momentum()).max(1e-3);
                let z = 2.0 * self.random() - 1.0;
                let phi = std::f64::consts::TAU * self.random();
                let s = (1.0 - z * z).sqrt();
                self.edit.raw.x0 = [r * s * phi.cos(), r * s * phi.sin(), r * z];
                self.apply_edit();
            }
            Action::TimeScale(scale) => self.time_scale = scale,
            Action::Options(options) => self.options = options,
            Action::Precision(open) => self.precision.open = open,
        }
    }

    /// A pseudo-random number in `[0, 1)` (xorshift), for the "random" preset.
    pub fn random(&mut self) -> f64 {
        self.rng ^= self.rng << 13;
        self.rng ^= self.rng >> 7;
        self.rng ^= self.rng << 17;
        (self.rng >> 11) as f64 / (1u64 << 53) as f64
    }

    fn frame_dt(&self, ui: &egui::Ui) -> f64 {
        match self.clock {
            Clock::Wall => f64::from(ui.input(|i| i.stable_dt)).clamp(0.0, 0.1),
            Clock::Fixed(dt) => dt,
        }
    }

    fn handle_keys(&mut self, ui: &egui::Ui) {
        if ui.ctx().egui_wants_keyboard_input() {
            return;
        }
        let (space, r) =
            ui.input(|i| (i.key_pressed(egui::Key::Space), i.key_pressed(egui::Key::R)));
        if space {
            self.playing = !self.playing;
        }
        if r {
            self.reset();
        }
    }

    /// Draws one frame into `ui`; `render_state` is egui-wgpu's (None draws no 3D).
    pub fn show(&mut self, ui: &mut egui::Ui, render_state: Option<&egui_wgpu::RenderState>) {
        if self.ctx.is_none() {
            self.ctx = Some(ui.ctx().clone());
        }
        self.handle_keys(ui);
        self.ensure_cloud(render_state);
        if self.playing {
            let dt = self.frame_dt(ui) * self.time_scale;
            self.run.advance(dt);
            if self.run.error.is_some() {
                self.playing = false;
            }
        }
        if let Some(cloud) = &mut self.cloud {
            cloud.advance_to(self.run.sim().time());
        }
        self.levels.step(&self.run, crate::levels::FRAME_BUDGET_S);
        if !self.levels.idle() {
            ui.ctx().request_repaint();
        }
        if self.options.fate_map && self.run.spec().is_none() && !self.fate_map.finished() {
            self.fate_map
                .step(self.run.setting(), crate::fate_map::FRAME_BUDGET_S);
            ui.ctx().request_repaint();
        }
        egui::Panel::left("controls")
            .resizable(false)
            .exact_size(340.0)
            .show(ui, |ui| {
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
                            run: &self.run,
                            backend: &self.backend,
                            cloud: self.cloud.as_ref(),
                            cloud_error: self.cloud_error.as_deref(),
                            fate_map: &self.fate_map,
                            equilibria: self.levels.equilibria.as_deref(),
                        };
                        crate::ui::panel::show(ui, &state)
                    })
                    .inner;
                for action in actions {
                    self.apply(ui.ctx(), action);
                }
            });
        let plot_height = (ui.available_height() * 0.34).clamp(120.0, 320.0);
        egui::Panel::bottom("plots")
            .resizable(false)
            .exact_size(plot_height)
            .show(ui, |ui| crate::ui::plots::show(ui, &self.run));
        egui::CentralPanel::no_frame().show(ui, |ui| self.show_3d(ui, render_state));
        self.show_precision(ui);
        self.frames += 1;
        if self.playing {
            ui.ctx().request_repaint();
        }
    }

    /// The "Integrators" window: the work–precision diagram of the current
    /// setting, one run computed per frame.
    fn show_precision(&mut self, ui: &egui::Ui) {
        if !self.precision.open {
            return;
        }
        self.precision.step(self.run.setting());
        let (done, total) = self.precision.progress();
        let title = format!(
            "error at t = {} against {} ({done}/{total} runs)",
            crate::precision_job::APP_T_END,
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

    /// Drag orbits and the wheel zooms the camera of the view under the
    /// pointer; a double click resets both.
    fn orbit_cameras(&mut self, ui: &egui::Ui, response: &egui::Response, split: f32) {
        let ppp = ui.ctx().pixels_per_point();
        if response.dragged() {
            let delta = response.drag_delta() * ppp;
            let in_momentum = response.interact_pointer_pos().is_some_and(|p| p.x < split);
            let camera = if in_momentum {
                &mut self.momentum_camera
            } else {
                &mut self.body_camera
            };
            camera.drag(delta.x, delta.y);
        }
        if response.double_clicked() {
            self.momentum_camera.reset();
            self.body_camera.reset();
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                let in_momentum = response.hover_pos().is_some_and(|p| p.x < split);
                let camera = if in_momentum {
                    &mut self.momentum_camera
                } else {
                    &mut self.body_camera
                };
                camera.zoom(scroll);
            }
        }
    }

    /// Puts the fate map (when shown and ready) and the cloud into the
    /// momentum view just built.
    fn add_fate_map_and_cloud(&mut self, ppp: f32) {
        if self.options.fate_map
            && self.run.spec().is_none()
            && let Some(map) = &self.fate_map.done
        {
            scene::attach_fate_map(
                &mut self.momentum,
                &self.run,
                map.level,
                &map.colors,
                map.id,
            );
        }
        if let Some(cloud) = &mut self.cloud {
            let size_px = crate::cloud::sprite_size(cloud.len()) * ppp;
            self.momentum.cloud =
                Some(cloud.draw(scene::momentum_scale(&self.run) as f32, size_px));
        }
    }

    fn show_3d(&mut self, ui: &mut egui::Ui, render_state: Option<&egui_wgpu::RenderState>) {
        let rect = ui.available_rect_before_wrap();
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        let ppp = ui.ctx().pixels_per_point();
        // A custom system has no body to turn: its view takes the whole area.
        let custom = self.run.spec().is_some();
        let split = if custom {
            rect.right() + 1.0
        } else {
            rect.left() + rect.width() * scene::MOMENTUM_SHARE
        };
        self.orbit_cameras(ui, &response, split);
        let Some(render_state) = render_state else {
            ui.painter()
                .rect_filled(rect, 0.0, egui::Color32::from_gray(240));
            return;
        };
        let size = (
            (rect.width() * ppp).round() as u32,
            (rect.height() * ppp).round() as u32,
        );
        if size.0 < 2 || size.1 < 2 {
            return;
        }
        self.options.pixels_per_point = ppp;
        let (left, right) = if custom {
            (ViewRect::full(size), ViewRect::full((0, 0)))
        } else {
            scene::layout(ViewRect::full(size))
        };
        if custom {
            crate::scene_custom::custom_view(
                &mut self.momentum,
                &self.run,
                &self.levels,
                &self.momentum_camera,
                left,
                &self.options,
            );
            self.body.clear();
        } else {
            scene::momentum_view(
                &mut self.momentum,
                &self.run,
                &self.momentum_camera,
                left,
                &self.options,
            );
            scene::body_view(
                &mut self.body,
                &self.run,
                &self.body_camera,
                right,
                &self.options,
            );
        }
        self.add_fate_map_and_cloud(ppp);
        let viewport = self
            .viewport
            .get_or_insert_with(|| SceneTexture::new(render_state));
        let views: &[(ViewRect, &View3d)] = if custom {
            &[(left, &self.momentum)]
        } else {
            &[(left, &self.momentum), (right, &self.body)]
        };
        let id = viewport.render(render_state, size, views);
        if let (Some(cloud), Some((id, t, stats))) = (&mut self.cloud, viewport.take_cloud_stats())
        {
            cloud.receive(id, t, &stats);
        }
        let painter = ui.painter_at(rect);
        painter.image(
            id,
            rect,
            egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
            egui::Color32::WHITE,
        );
        self.view_labels(&painter, rect, split, custom);
    }

    /// The titles over the 3D views.
    fn view_labels(&self, painter: &egui::Painter, rect: egui::Rect, split: f32, custom: bool) {
        // Labels over the views.
        let font = egui::FontId::proportional(13.0);
        let ink = egui::Color32::from_rgb(60, 62, 70);
        if custom {
            painter.text(
                rect.left_top() + egui::vec2(10.0, 8.0),
                egui::Align2::LEFT_TOP,
                "phase space: level H = h (orange), level K = K(x(t)) (blue), in a box of half side 2|x₀|",
                font.clone(),
                ink,
            );
            painter.text(
                rect.left_top() + egui::vec2(10.0, 26.0),
                egui::Align2::LEFT_TOP,
                "equilibria on the level: teal asymptotically stable, red unstable (Theorem 3.4); no attitude: it belongs to the rigid body",
                egui::FontId::proportional(11.0),
                ink,
            );
            return;
        }
        painter.text(
            rect.left_top() + egui::vec2(10.0, 8.0),
            egui::Align2::LEFT_TOP,
            "momentum space: energy ellipsoid H = h, sphere |x|² = 2C₀(t)",
            font.clone(),
            ink,
        );
        let body_label =
            if casimir_core::rigid_body::inertias_are_physical(self.run.setting().inertia) {
                "the body (uniform box), space frame"
            } else {
                "Poinsot inertia ellipsoid (no real body has these inertias)"
            };
        painter.text(
            egui::pos2(split + 10.0, rect.top() + 8.0),
            egui::Align2::LEFT_TOP,
            body_label,
            font.clone(),
            ink,
        );
        painter.text(
            egui::pos2(split + 10.0, rect.top() + 26.0),
            egui::Align2::LEFT_TOP,
            "orange: angular momentum Rx   violet: angular velocity Rω",
            egui::FontId::proportional(11.0),
            ink,
        );
        painter.vline(
            split,
            rect.y_range(),
            egui::Stroke::new(1.0, egui::Color32::from_gray(210)),
        );
    }
}

impl eframe::App for CasimirApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let render_state = frame.wgpu_render_state().cloned();
        if self.backend.is_empty()
            && let Some(rs) = &render_state
        {
            self.backend = rs.adapter.get_info().backend.to_string();
        }
        self.show(ui, render_state.as_ref());
    }

    #[cfg(target_arch = "wasm32")]
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(&mut *self)
    }
}
