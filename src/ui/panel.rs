//! The side panel: the setting's fields, run controls and live readouts.
//!
//! [`show`] reads a [`PanelState`] (plain values and references, no app) and
//! returns the [`Action`]s the user took this frame; [`crate::app::CasimirApp`]
//! applies them. A field edit returns the whole edited setting
//! ([`Action::Edit`]), which the app applies at once: a valid setting restarts
//! the run, an invalid one is shown beside the field it names. One function
//! draws each section.

use casimir_core::rigid_body::inertias_are_physical;
use casimir_core::vector::norm;
use casimir_core::{Case, CaseKind, InertiaOrder, MethodKind, RigidBody};
use egui::{Color32, RichText};

use super::labels::{case_label, integrator_label};
use crate::live::Live;
use crate::live::run::Run;
use crate::scene::{SceneOptions, TrailColoring};
use crate::setting::params::{Field, RawSetting, SettingError};

const WARN: Color32 = Color32::from_rgb(170, 100, 0);
const ERROR: Color32 = Color32::from_rgb(190, 30, 30);

/// What the panel shows.
pub struct PanelState<'a> {
    /// The fields as typed.
    pub raw: &'a RawSetting,
    /// The part of the fields that is wrong, if any.
    pub error: Option<&'a SettingError>,
    /// Messages for the top of the panel (e.g. from the URL).
    pub notices: &'a [String],
    /// Whether time advances.
    pub playing: bool,
    /// Simulated time per wall-clock second.
    pub time_scale: f64,
    /// Display options.
    pub options: &'a SceneOptions,
    /// Whether the work–precision window is open.
    pub precision_open: bool,
    /// Whether the "Across a parameter" window is open.
    pub sweep_open: bool,
    /// Whether the Case III Hessian window is open.
    pub hessian_open: bool,
    /// The run shown (readouts, its error).
    pub run: &'a Live,
    /// The graphics backend's name.
    pub backend: &'a str,
    /// The particle cloud, if one runs.
    pub cloud: Option<&'a crate::cloud::Cloud>,
    /// Why the requested cloud could not be made.
    pub cloud_error: Option<&'a str>,
    /// The fate map's progress.
    pub fate_map: &'a crate::cloud::fate_map::FateMapJob,
    /// A typed system's fate map (its lines: [`crate::custom::fate_map::TypedFateMap::status`]).
    pub typed_fates: &'a crate::custom::fate_map::TypedFateMap,
    /// A system on ℝⁿ's fate map on a slice.
    pub rn_fates: &'a crate::rn::fate_map::RnFateMap,
    /// A custom system's equilibria on the current level, once found.
    pub equilibria: Option<&'a [casimir_core::custom::Equilibrium]>,
    /// Theorem 3.4's certified neighbourhoods of a custom system, one line each.
    pub certified: &'a [String],
    /// What the last export did.
    pub export_message: Option<&'a str>,
    /// Whether a recorder is there (the page).
    pub can_record: bool,
    /// The PNG export's scale (1 = the screenshot).
    pub png_scale: u32,
}

/// What the user asked for this frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// The fields changed: the whole edited setting.
    Edit(Box<RawSetting>),
    /// Run or pause.
    TogglePlay,
    /// The PNG export's scale.
    PngScale(u32),
    /// Open or close the Case III Hessian window.
    Hessian(bool),
    /// Pause and take one integrator step.
    Step,
    /// Restart the current setting.
    Reset,
    /// Copy a link that reproduces the run.
    CopyLink,
    /// A random start on the current momentum sphere.
    RandomOnSphere,
    /// A new time scale.
    TimeScale(f64),
    /// New display options.
    Options(SceneOptions),
    /// Open or close the work–precision window.
    Precision(bool),
    /// Open or close the "Across a parameter" window.
    Sweep(bool),
    /// Load a URL hash (a gallery entry).
    Hash(String),
    /// Show or hide the help overlay.
    Help,
    /// Export the run.
    Export(crate::export::Kind),
    /// Record the view for this many seconds (the page).
    Record(f64),
}

/// The gallery's entries as buttons; the hash of the one clicked.
fn gallery(ui: &mut egui::Ui) -> Option<&'static str> {
    let mut chosen = None;
    egui::CollapsingHeader::new("Gallery: the paper's settings and more")
        .default_open(false)
        .show(ui, |ui| {
            for e in &crate::setting::gallery::GALLERY {
                if ui.button(e.name).on_hover_text(e.line).clicked() {
                    chosen = Some(e.hash);
                }
                ui.label(RichText::new(e.line).small());
            }
        });
    chosen
}

/// Draws the panel and returns what the user did.
#[must_use]
pub fn show(ui: &mut egui::Ui, state: &PanelState<'_>) -> Vec<Action> {
    let mut actions = Vec::new();
    header(ui, state);
    let mut raw = state.raw.clone();
    ui.separator();
    let mut changed = crate::custom::panel::choice(ui, &mut raw);
    let rn = raw.rn.is_some();
    if rn {
        changed |= crate::rn::panel::editor(ui, &mut raw, state.error, state.run.rn());
    } else if raw.system.is_some() {
        changed |= crate::custom::panel::custom(
            ui,
            &mut raw,
            state.error,
            state.equilibria,
            state.certified,
        );
    } else {
        changed |= body_section(ui, &mut raw, state.error);
        changed |= dissipation_section(ui, &mut raw, state.error);
    }
    if !rn {
        changed |= initial_state_section(ui, &mut raw, state.error, &mut actions);
    }
    changed |= integrator_section(ui, &mut raw, state.error);
    if let Some(request) = crate::ui::cloud::show(ui, &raw.cloud, state.cloud, state.cloud_error) {
        raw.cloud = request;
        changed = true;
    }
    changed |= theme_choice(ui, &mut raw);
    if let Some(hash) = gallery(ui) {
        actions.push(Action::Hash(hash.to_owned()));
    }
    if changed {
        actions.insert(0, Action::Edit(Box::new(raw)));
    }
    controls_section(ui, state, &mut actions);
    ui.separator();
    match state.run {
        Live::Rn(rn) => crate::rn::panel::readouts(ui, rn),
        Live::Rigid(run) => readouts(ui, run),
        Live::Typed(run) => readouts(ui, run),
    }
    display_section(ui, state, &mut actions);
    actions
}

fn theme_choice(ui: &mut egui::Ui, raw: &mut RawSetting) -> bool {
    use crate::setting::params::Theme;
    let before = raw.theme;
    ui.horizontal(|ui| {
        ui.label("theme")
            .on_hover_text("light or dark; \"system\" follows the system's preference (theme=light|dark in the link)");
        ui.radio_value(&mut raw.theme, None, "system")
            .on_hover_text("follow the system's light or dark preference");
        ui.radio_value(&mut raw.theme, Some(Theme::Light), "light")
            .on_hover_text("dark ink on a light background (theme=light)");
        ui.radio_value(&mut raw.theme, Some(Theme::Dark), "dark")
            .on_hover_text("light ink on a dark background (theme=dark)");
    });
    raw.theme != before
}

fn field_error(ui: &mut egui::Ui, error: Option<&SettingError>, keys: &[Field]) {
    if let Some(e) = error
        && keys.contains(&e.key)
    {
        ui.label(RichText::new(format!("! {}", e.message)).color(ERROR));
    }
}

/// A labelled number field that keeps a value outside its drag range as
/// given (the label also names it for accessibility and the kittest tests);
/// `hint` is its tooltip, on the label and the field.
fn number(
    ui: &mut egui::Ui,
    label: &str,
    hint: &str,
    value: &mut f64,
    speed: f64,
    range: std::ops::RangeInclusive<f64>,
    decimals: usize,
) -> bool {
    let label = ui.label(label).on_hover_text(hint);
    ui.add(
        egui::DragValue::new(value)
            .speed(speed)
            .range(range)
            .clamp_existing_to_range(false)
            .max_decimals(decimals),
    )
    .labelled_by(label.id)
    .on_hover_text(hint)
    .changed()
}

/// A tolerance field, shown as a power of ten, with its tooltip.
fn tolerance(
    ui: &mut egui::Ui,
    value: &mut f64,
    range: std::ops::RangeInclusive<f64>,
    hint: &str,
) -> bool {
    ui.add(
        egui::DragValue::new(value)
            .speed(0.0)
            .range(range)
            .clamp_existing_to_range(false)
            .custom_formatter(|v, _| format!("{v:.0e}")),
    )
    .on_hover_text(hint)
    .changed()
}

fn header(ui: &mut egui::Ui, state: &PanelState<'_>) {
    ui.add_space(4.0);
    ui.heading("casimir");
    ui.label(
        RichText::new("dx/dt = Π∇H + k·G∇C,  G = ∇H⊗∇H − |∇H|² I")
            .monospace()
            .size(11.5),
    );
    ui.label(RichText::new("Birtea & Comănescu, dissipated Hamilton–Poisson systems").small());
    for notice in state.notices {
        ui.label(RichText::new(format!("! {notice}")).color(WARN));
    }
}

fn body_section(ui: &mut egui::Ui, raw: &mut RawSetting, error: Option<&SettingError>) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        for (i, name) in ["I₁", "I₂", "I₃"].iter().enumerate() {
            let hint = format!(
                "the moment of inertia about body axis {}: H = ½ Σ xᵢ²/Iᵢ; the paper orders I₁ > I₂ > I₃ (major, middle, minor axis)",
                i + 1
            );
            changed |= number(ui, name, &hint, &mut raw.inertia[i], 0.01, -1e6..=1e6, 4);
        }
    });
    field_error(ui, error, &[Field::Inertia]);
    if let Ok(body) = RigidBody::new(raw.inertia, Case::I, 1.0) {
        let order = body.inertia_order();
        if let Some(warning) = order.warning() {
            ui.label(RichText::new(warning).color(WARN).small());
        }
        if order != InertiaOrder::Degenerate && !inertias_are_physical(raw.inertia) {
            ui.label(RichText::new("No real body has these inertias (one exceeds the sum of the other two): the body view shows Poinsot's inertia ellipsoid.").small());
        }
    }
    changed
}

fn dissipation_section(
    ui: &mut egui::Ui,
    raw: &mut RawSetting,
    error: Option<&SettingError>,
) -> bool {
    let mut changed = false;
    ui.separator();
    ui.strong("Dissipation");
    let current = raw.case;
    egui::ComboBox::from_id_salt("case")
        .selected_text(case_label(current))
        .show_ui(ui, |ui| {
            for kind in CaseKind::ALL {
                if ui
                    .selectable_label(current == kind, case_label(kind))
                    .clicked()
                    && current != kind
                {
                    raw.case = kind;
                    if kind.needs_m0() && raw.m0.is_none() {
                        raw.m0 = Some(crate::setting::params::default_m0(kind));
                    }
                    changed = true;
                }
            }
        })
        .response
        .on_hover_text("the Casimir C whose torque k·G∇C is added (G = ∇H⊗∇H − |∇H|² I): it decides which axis the motion settles on");
    {
        let case = raw.case.with_m0(raw.m0.unwrap_or(0.0));
        ui.label(RichText::new(case.formula()).monospace());
        if case.m0().is_some() {
            ui.horizontal(|ui| {
                let mut m0 = raw.m0.unwrap_or(0.25);
                if number(
                    ui,
                    "M₀",
                    "the radius in the quartic Casimirs C₁ = C₀ + (C₀ − M₀²/2)² and C₃ = (C₀ − M₀²/2)² − C₀/I₁",
                    &mut m0,
                    0.005,
                    -10.0..=10.0,
                    4,
                ) {
                    raw.m0 = Some(m0);
                    changed = true;
                }
            });
        }
        if case.is_dissipative() {
            ui.horizontal(|ui| {
                changed |= number(
                    ui,
                    "gain k",
                    "k in dx/dt = Π∇H + k·G∇C: the torque's strength (the decay rates scale with k)",
                    &mut raw.gain,
                    0.01,
                    0.001..=100.0,
                    3,
                );
            });
        }
    }
    field_error(ui, error, &[Field::Case, Field::M0, Field::Gain]);
    changed
}

fn initial_state_section(
    ui: &mut egui::Ui,
    raw: &mut RawSetting,
    error: Option<&SettingError>,
    actions: &mut Vec<Action>,
) -> bool {
    let mut changed = false;
    ui.separator();
    ui.strong("Initial state x₀");
    ui.horizontal(|ui| {
        for (i, name) in ["x₁", "x₂", "x₃"].iter().enumerate() {
            let hint = format!(
                "component {} of the start x₀ (the body's angular momentum); its energy h = H(x₀) fixes the level the motion stays on",
                i + 1
            );
            changed |= number(ui, name, &hint, &mut raw.x0[i], 0.002, -100.0..=100.0, 4);
        }
    });
    field_error(ui, error, &[Field::X0]);
    if raw.system.is_some() {
        return changed;
    }
    ui.horizontal_wrapped(|ui| {
        if ui
            .button("Paper Fig. 1")
            .on_hover_text("the paper's Figure 1: Case I, I = (4, 1.5, 1), x₀ = (−0.1, 0.2, 0.175)")
            .clicked()
        {
            let paper = casimir_core::Setting::paper();
            raw.inertia = paper.inertia;
            raw.x0 = paper.x0;
            raw.case = CaseKind::I;
            changed = true;
        }
        let size = norm(&raw.x0).max(0.1);
        for (label, axis) in [("near major", 0), ("near middle", 1), ("near minor", 2)] {
            if ui
                .button(label)
                .on_hover_text("a start 10 % off this axis")
                .clicked()
            {
                let mut x = [0.08 * size, -0.06 * size, 0.07 * size];
                x[axis] = size;
                raw.x0 = x;
                changed = true;
            }
        }
        if ui
            .button("random on sphere")
            .on_hover_text("a random point of the current momentum sphere")
            .clicked()
        {
            actions.push(Action::RandomOnSphere);
        }
    });
    changed
}

fn integrator_section(
    ui: &mut egui::Ui,
    raw: &mut RawSetting,
    error: Option<&SettingError>,
) -> bool {
    let mut changed = false;
    ui.separator();
    ui.strong("Integrator");
    let integrator = raw.integrator;
    egui::ComboBox::from_id_salt("integrator")
        .selected_text(integrator_label(integrator))
        .show_ui(ui, |ui| {
            for kind in MethodKind::ALL {
                if ui
                    .selectable_label(integrator == kind, integrator_label(kind))
                    .clicked()
                    && integrator != kind
                {
                    raw.integrator = kind;
                    changed = true;
                }
            }
        })
        .response
        .on_hover_text("the method that advances the equations; the work–precision window (Display) compares them all on this setting");
    if raw.integrator.is_adaptive() {
        ui.horizontal(|ui| {
            ui.label("rtol");
            changed |= tolerance(
                ui,
                &mut raw.rtol,
                1e-14..=1e-2,
                "relative tolerance: a step is kept when its error estimate is below atol + rtol·|x|",
            );
            if step_button(ui, "÷10").on_hover_text("rtol ÷ 10 (down to 1e-14)").clicked() {
                raw.rtol = (raw.rtol / 10.0).max(1e-14);
                changed = true;
            }
            if step_button(ui, "×10").on_hover_text("rtol × 10 (up to 1e-2)").clicked() {
                raw.rtol = (raw.rtol * 10.0).min(1e-2);
                changed = true;
            }
            ui.label("atol");
            changed |= tolerance(
                ui,
                &mut raw.atol,
                1e-16..=1e-2,
                "absolute tolerance: a step is kept when its error estimate is below atol + rtol·|x|",
            );
        });
    } else if raw.integrator.has_fixed_step() {
        ui.horizontal(|ui| {
            changed |= number(
                ui,
                "dt",
                "the fixed step, in the model's time units",
                &mut raw.dt,
                0.001,
                1e-5..=5.0,
                5,
            );
        });
        if raw.integrator == MethodKind::DiscreteGradient {
            ui.weak("H kept to round-off, C non-increasing at every step, at any dt")
                .on_hover_text("each step is built from discrete gradients: ΔH = 0 and every kept Casimir unchanged to round-off, and ΔC = −h·k·|∇H|²·|P∇C|² ≤ 0 with those gradients (docs/integrators.md)");
        }
    }
    field_error(
        ui,
        error,
        &[Field::Integrator, Field::Dt, Field::Rtol, Field::Atol],
    );
    changed
}

/// The export buttons, the PNG's scale and the recorder.
fn export_row(ui: &mut egui::Ui, state: &PanelState<'_>, actions: &mut Vec<Action>) {
    ui.horizontal(|ui| {
        use crate::export::Kind;
        ui.label("export");
        for (label, kind, hint) in [
            (
                "CSV",
                Kind::Csv,
                "the trajectory from t = 0, sampled as the menu beside says: the columns of casimir simulate --rate",
            ),
            (
                "JSON",
                Kind::Json,
                "the trajectory and its setting, as casimir simulate --format json",
            ),
            (
                "PNG",
                Kind::Png,
                "a picture of the 3D view: at ×1 the screenshot with its labels; at ×2–×4 the 3D views alone, rendered at that many times the screen's pixels",
            ),
        ] {
            if ui.button(label).on_hover_text(hint).clicked() {
                actions.push(Action::Export(kind));
            }
        }
        sampling_choice(ui, state, actions);
        let mut scale = state.png_scale;
        egui::ComboBox::from_id_salt("png scale")
            .width(44.0)
            .selected_text(format!("×{scale}"))
            .show_ui(ui, |ui| {
                for s in 1..=crate::export::MAX_PNG_SCALE {
                    ui.selectable_value(&mut scale, s, format!("×{s}"));
                }
            })
            .response
            .on_hover_text("the PNG's scale: ×1 the screen's pixels (with labels), ×2–×4 the 3D views alone at that many times the pixels");
        if scale != state.png_scale {
            actions.push(Action::PngScale(scale));
        }
        if state.can_record
            && ui
                .button("Record 10 s")
                .on_hover_text("a WebM of the canvas for 10 s (MediaRecorder), then downloaded")
                .clicked()
        {
            actions.push(Action::Record(10.0));
        }
    });
}

fn controls_section(ui: &mut egui::Ui, state: &PanelState<'_>, actions: &mut Vec<Action>) {
    ui.separator();
    ui.horizontal(|ui| {
        let label = if state.playing { "Pause" } else { "Run" };
        if ui.button(label).on_hover_text("Space").clicked() {
            actions.push(Action::TogglePlay);
        }
        if ui
            .button("Step")
            .on_hover_text("one integrator step")
            .clicked()
        {
            actions.push(Action::Step);
        }
        if ui.button("Reset").on_hover_text("R").clicked() {
            actions.push(Action::Reset);
        }
        if ui
            .button("Copy link")
            .on_hover_text("a link (URL hash) that reproduces this run")
            .clicked()
        {
            actions.push(Action::CopyLink);
        }
        if ui
            .button("?")
            .on_hover_text("keys and gestures (?)")
            .clicked()
        {
            actions.push(Action::Help);
        }
    });
    ui.horizontal(|ui| {
        ui.label("time scale");
        let mut scale = state.time_scale;
        if ui
            .add(
                egui::DragValue::new(&mut scale)
                    .speed(0.1)
                    .range(0.01..=1000.0)
                    .clamp_existing_to_range(false)
                    .suffix(" t/s"),
            )
            .on_hover_text("model time units per second of wall-clock time")
            .changed()
        {
            actions.push(Action::TimeScale(scale));
        }
    });
    export_row(ui, state, actions);
    if let Some(message) = state.export_message {
        ui.label(RichText::new(message).small());
    }
    let lagging = state.run.r3().filter(|r| r.lagging);
    if let Some(error) = state.run.get().error() {
        ui.label(RichText::new(error).color(ERROR));
    } else if let Some(run) = lagging
        && state.playing
    {
        ui.label(
            RichText::new(format!(
                "The integrator cannot keep up: a frame's work budget advances t by only {:.2e} at this step size, so time runs slower than asked. Raise dt (or loosen rtol) or lower the time scale.",
                run.last_progress
            ))
            .color(WARN)
            .small(),
        );
    }
}

fn display_section(ui: &mut egui::Ui, state: &PanelState<'_>, actions: &mut Vec<Action>) {
    ui.separator();
    ui.strong("Display");
    let mut options = *state.options;
    ui.horizontal(|ui| {
        ui.label("trajectory colour");
        ui.radio_value(&mut options.coloring, TrailColoring::Time, "time")
            .on_hover_text("the trail shaded from its start (pale) to now");
        ui.radio_value(&mut options.coloring, TrailColoring::Casimir, "C")
            .on_hover_text("the trail coloured by the Casimir C(x(t)), which the torque decreases");
    });
    ui.checkbox(&mut options.ghost_sphere, "initial sphere (ghost)")
        .on_hover_text("the momentum sphere |x|² = 2C₀(0) of the start, beside the shrinking or growing current one");
    let mut precision = state.precision_open;
    ui.checkbox(&mut precision, "Integrators: work–precision diagram")
        .on_hover_text("every integrator over a range of steps and tolerances: error at t = 50 against RHS evaluations, computed one run per frame");
    if state.run.rn().is_some() {
        crate::rn::panel::display(ui, &mut options, state.rn_fates);
        display_tail(ui, state, actions, options, precision);
        return;
    }
    let typed = state
        .run
        .r3()
        .is_some_and(|r| r.sim().custom_system().is_some());
    if !typed {
        let mut sweep = state.sweep_open;
        ui.checkbox(&mut sweep, "Across a parameter: basin fractions")
            .on_hover_text("the fate of every start on this level for each value of M₀, an inertia or the gain, on a 16×32 grid, stacked; click a value to load it with its fate map (casimir sweep)");
        if sweep != state.sweep_open {
            actions.push(Action::Sweep(sweep));
        }
    }
    let mut hessian = state.hessian_open;
    ui.checkbox(&mut hessian, "Case III Hessian: as printed vs measured")
        .on_hover_text("the paper's δ²L₃(x_e) = diag(8M₀², …) beside the numerical Hessian and the corrected diag(2M₀², …), for this run's inertias and M₀ in Case III");
    if hessian != state.hessian_open {
        actions.push(Action::Hessian(hessian));
    }
    ui.checkbox(&mut options.separatrices, "free-body separatrices")
        .on_hover_text("the free body's separatrices on this energy level: the two curves through the middle axis's ends, where the level meets the sphere |x|² = 2I₂h");
    if typed {
        crate::custom::panel::fate_map_display(ui, &mut options, state.typed_fates);
    } else {
        ui.checkbox(&mut options.fate_map, "fate map on the ellipsoid")
            .on_hover_text("the energy level coloured by where a start at each point ends (darker: settles later), DP5(4) to t = 3000, on a (θ, φ) grid from 32×64 to 512×1024: each finer level classifies only the cells next to a boundary, a slice per frame");
        if options.fate_map && crate::ui::cloud::fate_map_status(ui, state.fate_map) {
            actions.push(Action::Export(crate::export::Kind::Fates));
        }
    }
    display_tail(ui, state, actions, options, precision);
}

/// The display section's last lines and the actions its choices make.
fn display_tail(
    ui: &mut egui::Ui,
    state: &PanelState<'_>,
    actions: &mut Vec<Action>,
    options: SceneOptions,
    precision: bool,
) {
    ui.label(
        RichText::new("Drag to rotate, right-drag or shift-drag to pan, wheel to zoom, double-click to reset the views.").small(),
    );
    if !state.backend.is_empty() {
        ui.label(RichText::new(format!("graphics: {}", state.backend)).small());
    }
    if options != *state.options {
        actions.push(Action::Options(options));
    }
    if precision != state.precision_open {
        actions.push(Action::Precision(precision));
    }
}

fn readouts(ui: &mut egui::Ui, run: &Run) {
    let sim = run.sim();
    let s = sim.sample();
    let work = sim.work();
    egui::Grid::new("readouts")
        .num_columns(2)
        .spacing([12.0, 2.0])
        .show(ui, |ui| {
            let mut row = |name: &str, value: String| {
                ui.label(name);
                ui.label(RichText::new(value).monospace());
                ui.end_row();
            };
            row("t", format!("{:.3}", s.t));
            row("H", format!("{:.12}", s.h));
            row("|H − H₀|/H₀", format!("{:.2e}", sim.energy_drift()));
            row("C₀ = ½|x|²", format!("{:.9}", s.c0));
            row("C", format!("{:.9}", s.c));
            // A typed system is measured against the stable equilibrium of
            // its level that the run approaches; without one there is no L.
            let typed = run.spec().is_some();
            let none = if typed {
                "no asymptotically stable equilibrium on this level (Theorem 3.4), so no L to measure against"
            } else {
                "no predicted limit point yet (the trajectory has not chosen an end)"
            };
            let measured = |ui: &mut egui::Ui, name: &str, value: Option<f64>| {
                ui.label(name);
                match value.filter(|v| v.is_finite()) {
                    Some(v) => ui.label(RichText::new(format!("{v:.3e}")).monospace()),
                    None => ui.label(RichText::new("—").monospace()).on_hover_text(none),
                };
                ui.end_row();
            };
            measured(ui, "L", run.lyapunov());
            ui.label("x");
            ui.label(
                RichText::new(format!("({:.5}, {:.5}, {:.5})", s.x[0], s.x[1], s.x[2])).monospace(),
            );
            ui.end_row();
            if typed {
                ui.label("x_e");
                ui.label(
                    RichText::new(run.limit().map_or("—".into(), |e| {
                        format!("({:.5}, {:.5}, {:.5})", e[0], e[1], e[2])
                    }))
                    .monospace(),
                )
                .on_hover_text(
                    "the asymptotically stable equilibrium of the level nearest the state: what L and |x − x_e| are measured against",
                );
                ui.end_row();
            }
            measured(ui, if typed { "|x − x_e|" } else { "|x − x_h|" }, run.distance_to_limit());
            let mut row = |name: &str, value: String| {
                ui.label(name);
                ui.label(RichText::new(value).monospace());
                ui.end_row();
            };
            row(
                "steps / RHS",
                format!("{} / {}", work.steps, work.rhs_evals),
            );
        });
    ui.label(RichText::new("predicted limit (Cor. 3.5)").strong());
    ui.label(
        RichText::new(run.prediction().describe())
            .monospace()
            .size(11.0),
    );
    let predicted = run.predicted_rate();
    let fitted = run.fitted_rate();
    ui.horizontal(|ui| {
        ui.label("decay rate σ:");
        ui.label(
            RichText::new(predicted.map_or("—".into(), |r| format!("{:.5} (linearised)", r.sigma)))
                .monospace(),
        );
    });
    ui.horizontal(|ui| {
        ui.label("            ");
        ui.label(
            RichText::new(
                fitted.map_or("— (fitted once |x − x_h| < 1 %)".into(), |f| {
                    format!("{f:.5} (fitted)")
                }),
            )
            .monospace(),
        );
    });
}

/// A small button, full height where the controls are touch-sized (the
/// app raises `interact_size` for a coarse pointer).
fn step_button(ui: &mut egui::Ui, text: &str) -> egui::Response {
    if ui.spacing().interact_size.y > 30.0 {
        ui.button(text)
    } else {
        ui.small_button(text)
    }
}

/// The CSV and JSON exports' sampling: rows per time unit, or every step.
fn sampling_choice(ui: &mut egui::Ui, state: &PanelState<'_>, actions: &mut Vec<Action>) {
    use crate::setting::sampling::Sampling;
    let mut sampling = state.raw.sampling;
    let label = |s: Sampling| match s {
        Sampling::PerUnit(n) => format!("{n}/t"),
        Sampling::Steps => "steps".to_owned(),
    };
    egui::ComboBox::from_id_salt("export sampling")
        .width(58.0)
        .selected_text(label(sampling))
        .show_ui(ui, |ui| {
            for n in [1, 10, 100, 1000] {
                ui.selectable_value(&mut sampling, Sampling::PerUnit(n), format!("{n} per time unit"));
            }
            ui.selectable_value(&mut sampling, Sampling::Steps, "every step (as drawn)");
        })
        .response
        .on_hover_text("the CSV and JSON exports' rows: so many per time unit of the model, or every step the integrator kept (samples= in the link)");
    if sampling != state.raw.sampling {
        let mut raw = state.raw.clone();
        raw.sampling = sampling;
        actions.push(Action::Edit(Box::new(raw)));
    }
}
