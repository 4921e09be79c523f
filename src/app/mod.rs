//! The eframe app: owns the run and the UI state, and draws one frame.
//!
//! [`CasimirApp::show`] is the whole frame — side panel, plots and the 3D area —
//! given an `egui::Ui` and egui-wgpu's render state. The desktop viewer (through
//! `eframe::App::ui`), the web page and the headless `--ui` screenshot all call
//! it, so they show the same thing. Edits go through [`crate::setting::params`]: a valid
//! change restarts the run, an invalid one is shown beside its field and the last
//! valid run keeps going.

mod area3d;
mod exports;
mod fate_maps;
mod kinds;
mod shown;
mod state;
mod views;
mod windows;

pub mod scene_texture;

pub use kinds::{FateMaps, ShownRun, shown};

use casimir_core::Setting;
use casimir_core::vector::norm;

use crate::app::scene_texture::SceneTexture;
use crate::live::Live;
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

/// Below this width (in points; CSS px in the page) the layout is the phone's.
pub const NARROW_WIDTH: f32 = 700.0;
/// Up to this width, a screen taller than it is wide (a tablet in portrait)
/// gets the stacked layout rather than the desktop's.
pub const TABLET_MAX_WIDTH: f32 = 1100.0;
/// The height of buttons and value fields where the pointer is coarse (a
/// finger): platform guidelines ask for about 44 px.
pub const TOUCH_TARGET: f32 = 44.0;

/// How the frame is laid out, chosen from the window's size each frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// Side panel, plots below, the momentum and body views side by side.
    Desktop,
    /// A tall screen (a tablet in portrait): a top bar, the panel as a
    /// drawer and the plots as a strip (each opened from the bar), the two
    /// views stacked, momentum above the body.
    Tablet,
    /// Under [`NARROW_WIDTH`]: a top bar, drawer and strip as the tablet's,
    /// and the momentum view alone.
    Phone,
}

impl Layout {
    /// The layout of a window `width` × `height` points.
    #[must_use]
    pub fn of(width: f32, height: f32) -> Self {
        if width < NARROW_WIDTH {
            Self::Phone
        } else if width <= TABLET_MAX_WIDTH && height > 1.1 * width {
            Self::Tablet
        } else {
            Self::Desktop
        }
    }

    /// The name `state().layout.mode` reports.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Desktop => "desktop",
            Self::Tablet => "tablet",
            Self::Phone => "phone",
        }
    }

    /// Whether the panel is a drawer opened from a top bar.
    #[must_use]
    pub fn has_drawer(self) -> bool {
        self != Self::Desktop
    }
}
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
    /// The run shown (the last valid setting's): on ℝ³ or on ℝⁿ, the one
    /// run the app has.
    pub run: Live,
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
    /// The "Across a parameter" window's sweep.
    pub sweep: crate::live::sweep_job::SweepJob,
    /// The particle cloud, when `edit.raw.cloud.n > 0` (made on the first
    /// frame that knows the adapter, remade when the setting or the request
    /// changes).
    pub cloud: Option<crate::cloud::Cloud>,
    /// Why the requested cloud could not be made.
    pub cloud_error: Option<String>,
    /// The fate map on the ellipsoid, computed a slice per frame while shown.
    pub fate_map: crate::cloud::fate_map::FateMapJob,
    /// A typed system's fate map on its level surface, likewise.
    pub typed_fates: crate::custom::fate_map::TypedFateMap,
    /// A system on ℝⁿ's fate map on a slice of its level, likewise.
    pub rn_fates: crate::rn::fate_map::RnFateMap,
    /// Its window's image and chosen slice.
    pub rn_slice: crate::rn::fate_window::SliceView,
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
    /// The last frame's layout.
    pub layout: Layout,
    /// Phone and tablet: whether the panel's drawer is open.
    pub drawer_open: bool,
    /// Phone and tablet: whether the plots' strip is open.
    pub plots_open: bool,
    /// Whether the pointer is coarse (a finger): set by the page from CSS
    /// `pointer: coarse`, and by the first touch seen. Buttons and value
    /// fields are then at least [`TOUCH_TARGET`] high.
    pub coarse_pointer: bool,
    /// Whether the help overlay is shown.
    pub help_open: bool,
    /// Whether the Case III Hessian window is open.
    pub hessian_open: bool,
    /// The 3D view's size in points, as last drawn.
    pub view_size: [f32; 2],
    momentum: View3d,
    body: View3d,
    /// A third view (a top's Γ, beside the top and its Π).
    third: View3d,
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
            run: Live::from(run),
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
            sweep: crate::live::sweep_job::SweepJob::default(),
            cloud: None,
            cloud_error: None,
            fate_map: crate::cloud::fate_map::FateMapJob::default(),
            typed_fates: crate::custom::fate_map::TypedFateMap::default(),
            rn_fates: crate::rn::fate_map::RnFateMap::default(),
            rn_slice: crate::rn::fate_window::SliceView::default(),
            levels: crate::custom::levels::LevelJob::default(),
            on_export: None,
            on_record: None,
            last_export: None,
            export_message: None,
            png_slot: None,
            png_scale: 1,
            scaled_png: None,
            view_rect: egui::Rect::NOTHING,
            layout: Layout::Desktop,
            drawer_open: false,
            plots_open: false,
            coarse_pointer: false,
            help_open: false,
            hessian_open: false,
            view_size: [0.0, 0.0],
            momentum: View3d::default(),
            body: View3d::default(),
            third: View3d::default(),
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
        if self.live().made_by(&self.edit.raw) {
            self.edit.error = None;
        } else {
            match Live::from_raw(&self.edit.raw, TRAIL_CAPACITY) {
                Ok(run) => {
                    self.edit.error = None;
                    self.run = run;
                    self.cloud = None;
                    self.cloud_error = None;
                    if !cloud_changed && let Some(callback) = &mut self.on_setting_change {
                        callback(&self.edit.raw);
                    }
                }
                Err(e) => self.edit.error = Some(e),
            }
        }
        if cloud_changed && let Some(callback) = &mut self.on_setting_change {
            callback(&self.edit.raw);
        }
    }

    /// The setting of the run on ℝ³, or the paper's where the run is on
    /// ℝⁿ (what a rigid-body job falls back to).
    #[must_use]
    pub fn run_setting(&self) -> Setting {
        self.run
            .r3()
            .map_or_else(Setting::paper, |run| *run.setting())
    }

    /// The run on ℝ³ (the rigid body or a typed system), if it is one.
    #[must_use]
    pub fn r3(&self) -> Option<&Run> {
        self.run.r3()
    }

    /// The run on ℝⁿ, if it is one.
    #[must_use]
    pub fn rn(&self) -> Option<&crate::live::rn_run::RnRun> {
        self.run.rn()
    }

    /// A link that reproduces this run: the page's address (on the web) plus the
    /// setting as a URL hash.
    #[must_use]
    pub fn link(&self) -> String {
        let raw = self.live().link_raw(&self.edit.raw);
        format!("{}{}", self.base_url, crate::setting::hash::format(&raw))
    }

    /// The momentum view as last built (what the renderer was handed).
    #[must_use]
    pub fn momentum_view(&self) -> &View3d {
        &self.momentum
    }

    /// Loads a URL hash as a fresh page load would: the parts that parse,
    /// a notice per part that does not, the run restarted and playing, the
    /// link updated.
    pub fn load_hash(&mut self, text: &str) {
        let (raw, messages) = crate::setting::hash::parse(text);
        self.notices = messages;
        let restart = self.live().made_by(&raw);
        match raw.window {
            Some(crate::setting::params::WindowKind::Hessian) => self.hessian_open = true,
            Some(crate::setting::params::WindowKind::Precision) => self.precision.open = true,
            None => {}
        }
        self.options.fate_map = raw.fate_map;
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
                let theme_changed =
                    raw.theme != self.edit.raw.theme || raw.sampling != self.edit.raw.sampling;
                self.edit.raw = *raw;
                self.apply_edit();
                // The theme and the export's sampling restart nothing, but
                // the link should keep them.
                if theme_changed && let Some(callback) = &mut self.on_setting_change {
                    callback(&self.edit.raw);
                }
            }
            Action::TogglePlay => self.playing = !self.playing,
            Action::Step => {
                self.playing = false;
                self.live_mut().step();
            }
            Action::Reset => self.reset(),
            Action::CopyLink => ctx.copy_text(self.link()),
            Action::RandomOnSphere => {
                let r = self
                    .run
                    .r3()
                    .map_or_else(
                        || norm(&self.edit.raw.x0),
                        |run| norm(&run.sim().momentum()),
                    )
                    .max(1e-3);
                let z = 2.0 * self.random() - 1.0;
                let phi = std::f64::consts::TAU * self.random();
                let s = (1.0 - z * z).sqrt();
                self.edit.raw.x0 = [r * s * phi.cos(), r * s * phi.sin(), r * z];
                self.apply_edit();
            }
            Action::TimeScale(scale) => self.time_scale = scale,
            Action::Options(options) => {
                let fates = options.fate_map != self.options.fate_map;
                self.options = options;
                // The fate map is in the link: a copied link shows it.
                if fates {
                    self.edit.raw.fate_map = options.fate_map;
                    if let Some(callback) = &mut self.on_setting_change {
                        callback(&self.edit.raw);
                    }
                }
            }
            Action::Precision(open) => self.precision.open = open,
            Action::Sweep(open) => self.sweep.open = open,
            Action::Hash(text) => self.load_hash(&text),
            Action::Help => self.help_open = !self.help_open,
            Action::Export(kind) => self.export(ctx, kind),
            Action::Hessian(open) => self.hessian_open = open,
            Action::PngScale(scale) => self.png_scale = scale.clamp(1, MAX_PNG_SCALE),
            Action::Record(seconds) => {
                let name = self.recording_name();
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

    /// Advances the run shown (the one on ℝⁿ where there is one) by a
    /// frame's time; a failed step pauses.
    fn advance_run(&mut self, ui: &egui::Ui) {
        if !self.playing {
            return;
        }
        let dt = self.frame_dt(ui) * self.time_scale;
        let live = self.live_mut();
        live.advance(dt);
        if live.error().is_some() {
            self.playing = false;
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
        self.advance_run(ui);
        let t = self.shown_time();
        if let Some(cloud) = &mut self.cloud {
            cloud.set_last_frame(f64::from(ui.input(|i| i.unstable_dt)));
            cloud.advance_to(t);
        }
        if let Some(run) = self.run.r3() {
            self.levels.step(run, crate::custom::levels::FRAME_BUDGET_S);
        }
        if !self.levels.idle() {
            ui.ctx().request_repaint();
        }
        self.step_fate_maps(ui, render_state);
        // A phone or a tablet in portrait gets the views on most of the
        // screen, the panel as a drawer and the plots as a strip, each
        // opened from the top bar (see [`Layout`]).
        let (width, height) = (ui.available_width(), ui.available_height());
        self.layout = Layout::of(width, height);
        if ui.input(|i| {
            i.events
                .iter()
                .any(|e| matches!(e, egui::Event::Touch { .. }))
        }) {
            self.coarse_pointer = true;
        }
        let drawer = self.layout.has_drawer();
        if drawer {
            self.top_bar(ui);
        }
        if !drawer || self.drawer_open {
            let panel_width = match self.layout {
                Layout::Phone => (width * 0.9).min(340.0),
                Layout::Tablet => 380.0,
                Layout::Desktop => 340.0,
            };
            egui::Panel::left("controls")
                .resizable(false)
                .exact_size(panel_width)
                .show(ui, |ui| {
                    self.touch_sized(ui);
                    self.show_panel(ui);
                });
        }
        if !drawer || self.plots_open {
            let plot_height = match self.layout {
                Layout::Phone => (ui.available_height() * 0.3).clamp(110.0, 200.0),
                Layout::Tablet => (ui.available_height() * 0.25).clamp(140.0, 280.0),
                Layout::Desktop => (ui.available_height() * 0.34).clamp(120.0, 320.0),
            };
            egui::Panel::bottom("plots")
                .resizable(false)
                .exact_size(plot_height)
                .show(ui, |ui| self.shown_run().plots(ui));
        }
        egui::CentralPanel::no_frame().show(ui, |ui| self.show_3d(ui, render_state));
        self.show_precision(ui);
        self.show_rn_fates(ui);
        self.show_sweep(ui);
        self.show_hessian(ui);
        self.show_help(ui);
        self.frames += 1;
        if self.playing {
            ui.ctx().request_repaint();
        }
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
