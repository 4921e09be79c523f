//! The eframe app: owns the run and the UI state, and draws one frame.
//!
//! [`CasimirApp::show`] is the whole frame — side panel, plots and the 3D area —
//! given an `egui::Ui` and egui-wgpu's render state. The desktop viewer (through
//! `eframe::App::ui`), the web page and the headless `--ui` screenshot all call
//! it, so they show the same thing. Edits go through [`crate::setting::params`]: a valid
//! change restarts the run, an invalid one is shown beside its field and the last
//! valid run keeps going.

pub mod scene_texture;

use casimir_core::Setting;
use casimir_core::vector::norm;

use crate::app::scene_texture::SceneTexture;
use crate::live::run::Run;
use crate::render::{OrbitCamera, View3d, ViewRect};
use crate::scene::{self, SceneOptions};
use crate::setting::params::{RawSetting, SettingError};

/// Simulated time per second of wall time at start: the paper's Figure 1 run
/// converges visibly in about half a minute.
pub const DEFAULT_TIME_SCALE: f64 = 10.0;
/// The help overlay's lines: what, and how.
pub const HELP: &[(&str, &str)] = &[
    ("Space", "run / pause"),
    ("R", "restart the run from t = 0"),
    ("?", "this help"),
    ("drag (one finger)", "orbit the view under the pointer"),
    (
        "right-drag / shift-drag / two fingers",
        "pan the view (two fingers also pinch to zoom)",
    ),
    ("wheel / pinch / ctrl + wheel", "zoom"),
    (
        "double-click / double-tap",
        "reset both views (orbit, zoom and pan)",
    ),
    ("hover a plot", "the time and value under the pointer"),
    ("hover a control", "its formula or meaning"),
    (
        "Copy link",
        "a URL that reproduces the run (the setting is in the hash)",
    ),
];

/// Below this width (in points; CSS px in the page) the layout is narrow.
pub const NARROW_WIDTH: f32 = 700.0;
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

/// Where an export goes: given the file name, MIME type and bytes, it saves
/// or downloads them and says where (or why not).
pub type ExportCallback = Box<dyn FnMut(&str, &str, Vec<u8>) -> Result<String, String>>;

/// Starts a recording of the view: seconds and file name; says what it did.
pub type RecordCallback = Box<dyn FnMut(f64, &str) -> Result<String, String>>;

/// Where the screenshot a PNG export asked for arrives.
/// A PNG export larger than the screen: asked for, or being read back.
enum ScaledPng {
    Requested(u32),
    Reading(crate::render::readback::Readback),
}

pub use crate::export::MAX_PNG_SCALE;

type ScreenshotSlot = std::sync::Arc<std::sync::Mutex<Option<std::sync::Arc<egui::ColorImage>>>>;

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
    pub precision: crate::live::precision_job::PrecisionJob,
    /// The particle cloud, when `edit.raw.cloud.n > 0` (made on the first
    /// frame that knows the adapter, remade when the setting or the request
    /// changes).
    pub cloud: Option<crate::cloud::Cloud>,
    /// Why the requested cloud could not be made.
    pub cloud_error: Option<String>,
    /// The fate map on the ellipsoid, computed a slice per frame while shown.
    pub fate_map: crate::cloud::fate_map::FateMapJob,
    /// A custom system's equilibria and level surfaces, computed a slice per frame.
    pub levels: crate::custom::levels::LevelJob,
    /// Where exports go (a file dialog natively, a download in the page);
    /// without one they are kept in [`CasimirApp::last_export`].
    pub on_export: Option<ExportCallback>,
    /// Records the view for a number of seconds to a named file (the page's
    /// MediaRecorder); `None` where there is no recorder (natively, use
    /// `casimir screenshot --frames`).
    pub on_record: Option<RecordCallback>,
    /// The last export: its file name and bytes.
    pub last_export: Option<(String, Vec<u8>)>,
    /// What the last export did, for the panel.
    pub export_message: Option<String>,
    /// A PNG export waits for the frame's screenshot here.
    png_slot: Option<ScreenshotSlot>,
    /// The PNG export's scale: 1 is the screenshot (with the labels), 2–4
    /// render the 3D views alone at that many times the screen's pixels.
    pub png_scale: u32,
    /// A scaled PNG asked for (its scale), then on its way back from the GPU.
    scaled_png: Option<ScaledPng>,
    /// The 3D view's rectangle in points, as last drawn (a PNG export crops to it).
    view_rect: egui::Rect,
    /// Whether the last frame used the narrow layout.
    pub narrow: bool,
    /// Narrow layout: whether the panel's drawer is open.
    pub drawer_open: bool,
    /// Narrow layout: whether the plots' strip is open.
    pub plots_open: bool,
    /// Whether the help overlay is shown.
    pub help_open: bool,
    /// Whether the Case III Hessian window is open.
    pub hessian_open: bool,
    /// The 3D view's size in points, as last drawn.
    pub view_size: [f32; 2],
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
    /// The 3D area's renderer and texture, once a frame has drawn it.
    #[must_use]
    pub fn scene_texture(&self) -> Option<&SceneTexture> {
        self.viewport.as_ref()
    }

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
            precision: crate::live::precision_job::PrecisionJob::default(),
            cloud: None,
            cloud_error: None,
            fate_map: crate::cloud::fate_map::FateMapJob::default(),
            levels: crate::custom::levels::LevelJob::default(),
            on_export: None,
            on_record: None,
            last_export: None,
            export_message: None,
            png_slot: None,
            png_scale: 1,
            scaled_png: None,
            view_rect: egui::Rect::NOTHING,
            narrow: false,
            drawer_open: false,
            plots_open: false,
            help_open: false,
            hessian_open: false,
            view_size: [0.0, 0.0],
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
                                key: crate::setting::params::Field::Case,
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

    /// Follows the theme asked for in the setting (or the system's
    /// preference, light where the system states none), and draws the 3D
    /// views to match.
    fn apply_theme(&mut self, ctx: &egui::Context) {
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

    /// The theme in use: `"light"` or `"dark"` (the page's `state().theme`).
    #[must_use]
    pub fn theme_name(&self) -> &'static str {
        if self.options.dark { "dark" } else { "light" }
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
        let raw = crate::setting::params::RawSetting {
            cloud: self.edit.raw.cloud,
            system: self.run.spec().cloned(),
            ..crate::setting::params::RawSetting::from_setting(self.run.setting())
        };
        format!("{}{}", self.base_url, crate::setting::hash::format(&raw))
    }

    /// Loads a URL hash as a fresh page load would: the parts that parse,
    /// a notice per part that does not, the run restarted and playing, the
    /// link updated.
    pub fn load_hash(&mut self, text: &str) {
        let (raw, messages) = crate::setting::hash::parse(text);
        self.notices = messages;
        let restart = raw.build().is_ok_and(|s| s == *self.run.setting())
            && raw.system.as_ref() == self.run.spec();
        match raw.window {
            Some(crate::setting::params::WindowKind::Hessian) => self.hessian_open = true,
            Some(crate::setting::params::WindowKind::Precision) => self.precision.open = true,
            None => {}
        }
        self.edit.raw = raw;
        self.playing = true;
        if let Some(ctx) = &self.ctx {
            ctx.request_repaint();
        }
        if restart {
            self.reset();
        }
        self.apply_edit();
        if let Some(callback) = &mut self.on_setting_change {
            callback(&self.edit.raw);
        }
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
                let theme_changed = raw.theme != self.edit.raw.theme;
                self.edit.raw = *raw;
                self.apply_edit();
                // The theme restarts nothing, but the link should keep it.
                if theme_changed && let Some(callback) = &mut self.on_setting_change {
                    callback(&self.edit.raw);
                }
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
            Action::Hash(text) => self.load_hash(&text),
            Action::Help => self.help_open = !self.help_open,
            Action::Export(kind) => self.export(ctx, kind),
            Action::Hessian(open) => self.hessian_open = open,
            Action::PngScale(scale) => self.png_scale = scale.clamp(1, MAX_PNG_SCALE),
            Action::Record(seconds) => {
                let name = crate::export::recording_name(&self.run);
                self.export_message = Some(match &mut self.on_record {
                    Some(record) => record(seconds, &name).unwrap_or_else(|e| e),
                    None => "recording is the page's (natively: casimir screenshot --frames N --every DT --out DIR)".to_owned(),
                });
                self.playing = true;
            }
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
        let (space, r, help) = ui.input(|i| {
            (
                i.key_pressed(egui::Key::Space),
                i.key_pressed(egui::Key::R),
                i.key_pressed(egui::Key::Questionmark),
            )
        });
        if help {
            self.help_open = !self.help_open;
        }
        if space {
            self.playing = !self.playing;
        }
        if r {
            self.reset();
        }
    }

    /// Draws one frame into `ui`; `render_state` is egui-wgpu's (None draws no 3D).
    pub fn show(&mut self, ui: &mut egui::Ui, render_state: Option<&egui_wgpu::RenderState>) {
        crate::fonts::ensure(ui.ctx());
        if self.ctx.is_none() {
            self.ctx = Some(ui.ctx().clone());
        }
        self.handle_keys(ui);
        self.finish_png(ui);
        self.apply_theme(ui.ctx());
        self.ensure_cloud(render_state);
        if self.playing {
            let dt = self.frame_dt(ui) * self.time_scale;
            self.run.advance(dt);
            if self.run.error.is_some() {
                self.playing = false;
            }
        }
        if let Some(cloud) = &mut self.cloud {
            cloud.set_last_frame(f64::from(ui.input(|i| i.unstable_dt)));
            cloud.advance_to(self.run.sim().time());
        }
        self.levels
            .step(&self.run, crate::custom::levels::FRAME_BUDGET_S);
        if !self.levels.idle() {
            ui.ctx().request_repaint();
        }
        if self.options.fate_map && self.run.spec().is_none() && !self.fate_map.finished() {
            self.fate_map
                .step(self.run.setting(), crate::cloud::fate_map::FRAME_BUDGET_S);
            ui.ctx().request_repaint();
        }
        // Below NARROW_WIDTH points (CSS px in the page) the 3D view fills
        // the screen, the panel is a drawer and the plots a strip, each
        // opened from the top bar.
        let width = ui.available_width();
        self.narrow = width < NARROW_WIDTH;
        if self.narrow {
            self.top_bar(ui);
        }
        if !self.narrow || self.drawer_open {
            let panel_width = if self.narrow {
                (width * 0.9).min(340.0)
            } else {
                340.0
            };
            egui::Panel::left("controls")
                .resizable(false)
                .exact_size(panel_width)
                .show(ui, |ui| self.show_panel(ui));
        }
        if !self.narrow || self.plots_open {
            let plot_height = if self.narrow {
                (ui.available_height() * 0.3).clamp(110.0, 200.0)
            } else {
                (ui.available_height() * 0.34).clamp(120.0, 320.0)
            };
            egui::Panel::bottom("plots")
                .resizable(false)
                .exact_size(plot_height)
                .show(ui, |ui| crate::ui::plots::show(ui, &self.run));
        }
        egui::CentralPanel::no_frame().show(ui, |ui| self.show_3d(ui, render_state));
        self.show_precision(ui);
        self.show_hessian(ui);
        self.show_help(ui);
        self.frames += 1;
        if self.playing {
            ui.ctx().request_repaint();
        }
    }

    /// Exports the run as `kind`: the trajectory at once, a PNG of the 3D
    /// view from the next frame's screenshot (eframe's
    /// `ViewportCommand::Screenshot`). The page's `exportFile(kind)` and the
    /// panel's buttons call this.
    pub fn export(&mut self, ctx: &egui::Context, kind: crate::export::Kind) {
        use crate::export::Kind;
        self.export_message = None;
        match kind {
            Kind::Png if self.png_scale > 1 => {
                self.scaled_png = Some(ScaledPng::Requested(self.png_scale.min(MAX_PNG_SCALE)));
                ctx.request_repaint();
            }
            Kind::Png => {
                let slot = ScreenshotSlot::default();
                let (arrived, repaint) = (slot.clone(), ctx.clone());
                ctx.request_screenshot(move |image| {
                    if let Ok(mut s) = arrived.lock() {
                        *s = Some(image);
                    }
                    repaint.request_repaint();
                });
                self.png_slot = Some(slot);
                ctx.request_repaint();
            }
            Kind::Fates => match &self.fate_map.outcomes_done {
                Some(outcomes) if self.run.spec().is_none() => {
                    let mut bytes = Vec::new();
                    match crate::export::write_fates_csv(&mut bytes, outcomes) {
                        Ok(()) => {
                            self.deliver(crate::export::file_name(&self.run, kind), kind, bytes);
                        }
                        Err(e) => self.export_message = Some(format!("export failed: {e}")),
                    }
                }
                _ => {
                    self.export_message = Some(
                        "export failed: no fate map yet (tick \"fate map on the ellipsoid\" and let it finish a level)"
                            .to_owned(),
                    );
                }
            },
            Kind::Csv | Kind::Json => match crate::export::trajectory(&self.run, kind) {
                Ok(bytes) => self.deliver(crate::export::file_name(&self.run, kind), kind, bytes),
                Err(e) => self.export_message = Some(format!("export failed: {e}")),
            },
        }
    }

    fn deliver(&mut self, name: String, kind: crate::export::Kind, bytes: Vec<u8>) {
        let size = bytes.len();
        self.export_message = Some(match &mut self.on_export {
            Some(save) => match save(&name, kind.mime(), bytes.clone()) {
                Ok(message) => message,
                Err(e) => format!("export failed: {e}"),
            },
            None => format!("{name}: {size} bytes"),
        });
        self.last_export = Some((name, bytes));
    }

    /// Takes the screenshot a PNG export asked for, crops it to the 3D view
    /// and delivers it.
    fn finish_png(&mut self, ui: &egui::Ui) {
        let Some(slot) = &self.png_slot else { return };
        let Some(image) = slot.lock().ok().and_then(|mut s| s.take()) else {
            return;
        };
        self.png_slot = None;
        let ppp = ui.ctx().pixels_per_point();
        match crate::export::png_of(&image, self.view_rect, ppp) {
            Ok(bytes) => self.deliver(
                crate::export::file_name(&self.run, crate::export::Kind::Png),
                crate::export::Kind::Png,
                bytes,
            ),
            Err(e) => self.export_message = Some(format!("export failed: {e}")),
        }
    }

    /// The help overlay: keys, mouse and touch gestures.
    fn show_help(&mut self, ui: &egui::Ui) {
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
    fn show_panel(&mut self, ui: &mut egui::Ui) {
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
                    hessian_open: self.hessian_open,
                    run: &self.run,
                    backend: &self.backend,
                    cloud: self.cloud.as_ref(),
                    cloud_error: self.cloud_error.as_deref(),
                    fate_map: &self.fate_map,
                    equilibria: self.levels.equilibria.as_deref(),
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

    /// The narrow layout's bar: the drawer, the plots, run/pause and help.
    fn top_bar(&mut self, ui: &mut egui::Ui) {
        egui::Panel::top("bar").show(ui, |ui| {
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

    /// The page's `state().layout`: `{ panel: "side" | "drawer", view: [w, h] }`
    /// with the 3D view's size in points (CSS px in the page).
    #[must_use]
    pub fn layout_state(&self) -> serde_json::Value {
        serde_json::json!({
            "panel": if self.narrow { "drawer" } else { "side" },
            "view": self.view_size,
        })
    }

    /// The page's `state().camera`: the momentum view's `{ yaw, pitch,
    /// distance, target }` (the target in scene radii, panned from the origin).
    #[must_use]
    pub fn camera_state(&self) -> serde_json::Value {
        let c = &self.momentum_camera;
        serde_json::json!({
            "yaw": c.yaw,
            "pitch": c.pitch,
            "distance": c.distance,
            "target": [c.target.x, c.target.y, c.target.z],
        })
    }

    /// The Case III Hessian window ([`crate::ui::hessian`]). Closing it drops
    /// `window=hessian` from the link.
    fn show_hessian(&mut self, ui: &egui::Ui) {
        if !self.hessian_open {
            return;
        }
        let mut open = true;
        let setting = *self.run.setting();
        let custom = self.run.spec().is_some();
        egui::Window::new("Case III Hessian: as printed, as measured")
            .open(&mut open)
            .default_width(560.0)
            .show(ui.ctx(), |ui| {
                crate::ui::hessian::show(ui, &setting, custom)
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
    fn show_precision(&mut self, ui: &egui::Ui) {
        if !self.precision.open {
            return;
        }
        self.precision.step(self.run.setting());
        let (done, total) = self.precision.progress();
        let title = format!(
            "error at t = {} against {} ({done}/{total} runs)",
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

    /// Drag orbits and the wheel zooms the camera of the view under the
    /// pointer; a double click resets both.
    fn orbit_cameras(&mut self, ui: &egui::Ui, response: &egui::Response, split: f32) {
        let ppp = ui.ctx().pixels_per_point();
        let height_px = response.rect.height() * ppp;
        // Two fingers (or a trackpad pinch, or ctrl + wheel): zoom by the
        // pinch, pan by the fingers' common motion.
        let (pinch, touch) = ui.input(|i| (i.zoom_delta(), i.multi_touch()));
        if response.contains_pointer() || touch.is_some() {
            let camera = if response.hover_pos().is_none_or(|p| p.x < split) {
                &mut self.momentum_camera
            } else {
                &mut self.body_camera
            };
            if pinch != 1.0 {
                camera.zoom_by(pinch);
            }
            if let Some(t) = touch {
                let d = t.translation_delta * ppp;
                camera.pan(d.x, d.y, height_px);
                return;
            }
        }
        if response.dragged() {
            let delta = response.drag_delta() * ppp;
            let in_momentum = response.interact_pointer_pos().is_some_and(|p| p.x < split);
            let camera = if in_momentum {
                &mut self.momentum_camera
            } else {
                &mut self.body_camera
            };
            let pan = response.dragged_by(egui::PointerButton::Secondary)
                || response.dragged_by(egui::PointerButton::Middle)
                || ui.input(|i| i.modifiers.shift);
            if pan {
                camera.pan(delta.x, delta.y, height_px);
            } else {
                camera.drag(delta.x, delta.y);
            }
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

    /// Fills the momentum (and body) views for a target of `size` pixels at
    /// `ppp` pixels per point; returns their rectangles.
    fn build_views(
        &mut self,
        size: (u32, u32),
        ppp: f32,
        full: bool,
        custom: bool,
    ) -> (ViewRect, ViewRect) {
        self.options.pixels_per_point = ppp;
        let (left, right) = if full {
            (ViewRect::full(size), ViewRect::full((0, 0)))
        } else {
            scene::layout(ViewRect::full(size))
        };
        if custom {
            crate::custom::scene::custom_view(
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
            if full {
                self.body.clear();
            } else {
                scene::body_view(
                    &mut self.body,
                    &self.run,
                    &self.body_camera,
                    right,
                    &self.options,
                );
            }
        }
        self.add_fate_map_and_cloud(ppp);
        (left, right)
    }

    /// The scaled PNG export: renders the views at `png_scale` times `size`
    /// once asked, then polls the read-back each frame and delivers the PNG.
    fn scaled_export(
        &mut self,
        render_state: &egui_wgpu::RenderState,
        size: (u32, u32),
        ppp: f32,
        full: bool,
        custom: bool,
    ) {
        use crate::export::Kind;
        match self.scaled_png.take() {
            None => {}
            Some(ScaledPng::Requested(scale)) => {
                let big = (size.0 * scale, size.1 * scale);
                let (left, right) = self.build_views(big, ppp * scale as f32, full, custom);
                let views: &[(ViewRect, &View3d)] = if full {
                    &[(left, &self.momentum)]
                } else {
                    &[(left, &self.momentum), (right, &self.body)]
                };
                let background = scene::background(self.options.dark);
                let viewport = self
                    .viewport
                    .get_or_insert_with(|| SceneTexture::new(render_state));
                match viewport.render_offscreen(render_state, big, background, views) {
                    Ok(readback) => self.scaled_png = Some(ScaledPng::Reading(readback)),
                    Err(e) => {
                        self.export_message =
                            Some(format!("export failed: {e}; try a smaller scale"))
                    }
                }
                // The next frame rebuilds the views at the screen's size.
                if let Some(ctx) = &self.ctx {
                    ctx.request_repaint();
                }
            }
            Some(ScaledPng::Reading(readback)) => match readback.try_take(&render_state.device) {
                None => {
                    self.scaled_png = Some(ScaledPng::Reading(readback));
                    if let Some(ctx) = &self.ctx {
                        ctx.request_repaint();
                    }
                }
                Some(Ok((w, h, pixels))) => match crate::export::encode_png(w, h, &pixels) {
                    Ok(bytes) => {
                        self.deliver(
                            crate::export::file_name(&self.run, Kind::Png),
                            Kind::Png,
                            bytes,
                        );
                    }
                    Err(e) => self.export_message = Some(format!("export failed: {e}")),
                },
                Some(Err(e)) => self.export_message = Some(format!("export failed: {e}")),
            },
        }
    }

    fn show_3d(&mut self, ui: &mut egui::Ui, render_state: Option<&egui_wgpu::RenderState>) {
        let rect = ui.available_rect_before_wrap();
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        let ppp = ui.ctx().pixels_per_point();
        // A custom system has no body to turn, and a narrow screen has no
        // room for it: the momentum view takes the whole area.
        let custom = self.run.spec().is_some();
        let full = custom || self.narrow;
        self.view_size = [rect.width(), rect.height()];
        self.view_rect = rect;
        let split = if full {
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
        let (left, right) = self.build_views(size, ppp, full, custom);
        let viewport = self
            .viewport
            .get_or_insert_with(|| SceneTexture::new(render_state));
        let views: &[(ViewRect, &View3d)] = if full {
            &[(left, &self.momentum)]
        } else {
            &[(left, &self.momentum), (right, &self.body)]
        };
        let id = viewport.render(
            render_state,
            size,
            scene::background(self.options.dark),
            views,
        );
        if let (Some(cloud), Some((id, t, stats))) = (&mut self.cloud, viewport.take_cloud_stats())
        {
            cloud.receive(id, t, &stats);
        }
        self.scaled_export(render_state, size, ppp, full, custom);
        let painter = ui.painter_at(rect);
        painter.image(
            id,
            rect,
            egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
            egui::Color32::WHITE,
        );
        if !self.narrow {
            self.view_labels(&painter, rect, split, custom);
        }
    }

    /// The titles over the 3D views.
    fn view_labels(&self, painter: &egui::Painter, rect: egui::Rect, split: f32, custom: bool) {
        // Labels over the views.
        let font = egui::FontId::proportional(13.0);
        let ink = if self.options.dark {
            egui::Color32::from_rgb(205, 208, 215)
        } else {
            egui::Color32::from_rgb(60, 62, 70)
        };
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
