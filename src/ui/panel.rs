//! The side panel: the setting's fields, run controls and live readouts.
//!
//! Fields edit [`crate::app::Edit`]; any change is applied at once through
//! [`CasimirApp::apply_edit`], which restarts the run when the new setting is
//! valid and otherwise shows the message beside the field it names.

use casimir_core::vector::norm;
use casimir_core::{Case, InertiaOrder, Method, RigidBody};
use egui::{Color32, RichText};

use crate::app::CasimirApp;
use crate::scene::{TrailColoring, body_shape};

const WARN: Color32 = Color32::from_rgb(170, 100, 0);
const ERROR: Color32 = Color32::from_rgb(190, 30, 30);

fn field_error(ui: &mut egui::Ui, app: &CasimirApp, keys: &[&str]) {
    if let Some(e) = &app.edit.error
        && keys.contains(&e.key)
    {
        ui.label(RichText::new(format!("! {}", e.message)).color(ERROR));
    }
}

/// Draws the panel.
pub fn show(ui: &mut egui::Ui, app: &mut CasimirApp) {
    ui.add_space(4.0);
    ui.heading("casimir");
    ui.label(
        RichText::new("dx/dt = Π∇H + k·G∇C,  G = ∇H⊗∇H − |∇H|² I")
            .monospace()
            .size(11.5),
    );
    ui.label(RichText::new("Birtea & Comănescu, dissipated Hamilton–Poisson systems").small());
    for notice in &app.notices {
        ui.label(RichText::new(format!("! {notice}")).color(WARN));
    }
    let mut changed = false;

    ui.separator();
    ui.strong("Rigid body");
    ui.horizontal(|ui| {
        for (i, name) in ["I₁", "I₂", "I₃"].iter().enumerate() {
            ui.label(*name);
            changed |= ui
                .add(
                    egui::DragValue::new(&mut app.edit.raw.inertia[i])
                        .speed(0.01)
                        .range(0.001..=1000.0)
                        .clamp_existing_to_range(false)
                        .max_decimals(4),
                )
                .changed();
        }
    });
    field_error(ui, app, &["inertia"]);
    if let Ok(body) = RigidBody::new(app.edit.raw.inertia, Case::I, 1.0) {
        let order = body.inertia_order();
        if let Some(warning) = order.warning() {
            ui.label(RichText::new(warning).color(WARN).small());
        }
        if order != InertiaOrder::Degenerate {
            let (_, _, real) = body_shape(app.edit.raw.inertia);
            if !real {
                ui.label(RichText::new("No real body has these inertias (one exceeds the sum of the other two): the body view shows Poinsot's inertia ellipsoid.").small());
            }
        }
    }

    ui.separator();
    ui.strong("Dissipation");
    let current = app.edit.raw.case.clone();
    egui::ComboBox::from_id_salt("case")
        .selected_text(case_label(&current))
        .show_ui(ui, |ui| {
            for name in Case::NAMES {
                if ui
                    .selectable_label(current == name, case_label(name))
                    .clicked()
                    && current != name
                {
                    app.edit.raw.case = name.to_owned();
                    if matches!(name, "I-C1" | "III") && app.edit.raw.m0.is_none() {
                        app.edit.raw.m0 = Some(if name == "III" { 0.6 } else { 0.25 });
                    }
                    changed = true;
                }
            }
        });
    if let Ok(case) = Case::parse(&app.edit.raw.case, app.edit.raw.m0.unwrap_or(0.0)) {
        ui.label(RichText::new(case.formula()).monospace());
        if case.m0().is_some() {
            ui.horizontal(|ui| {
                ui.label("M₀");
                let mut m0 = app.edit.raw.m0.unwrap_or(0.25);
                if ui
                    .add(
                        egui::DragValue::new(&mut m0)
                            .speed(0.005)
                            .range(-10.0..=10.0)
                            .clamp_existing_to_range(false)
                            .max_decimals(4),
                    )
                    .changed()
                {
                    app.edit.raw.m0 = Some(m0);
                    changed = true;
                }
            });
        }
        if case.is_dissipative() {
            ui.horizontal(|ui| {
                ui.label("gain k");
                changed |= ui
                    .add(
                        egui::DragValue::new(&mut app.edit.raw.gain)
                            .speed(0.01)
                            .range(0.001..=100.0)
                            .clamp_existing_to_range(false)
                            .max_decimals(3),
                    )
                    .changed();
            });
        }
    }
    field_error(ui, app, &["case", "m0", "gain"]);

    ui.separator();
    ui.strong("Initial state x₀");
    ui.horizontal(|ui| {
        for (i, name) in ["x₁", "x₂", "x₃"].iter().enumerate() {
            ui.label(*name);
            changed |= ui
                .add(
                    egui::DragValue::new(&mut app.edit.raw.x0[i])
                        .speed(0.002)
                        .range(-100.0..=100.0)
                        .clamp_existing_to_range(false)
                        .max_decimals(4),
                )
                .changed();
        }
    });
    field_error(ui, app, &["x0"]);
    ui.horizontal_wrapped(|ui| {
        if ui.button("Paper Fig. 1").clicked() {
            let paper = casimir_core::Setting::paper();
            app.edit.raw.inertia = paper.inertia;
            app.edit.raw.x0 = paper.x0;
            app.edit.raw.case = "I".into();
            changed = true;
        }
        let size = norm(&app.edit.raw.x0).max(0.1);
        for (label, axis) in [("near major", 0), ("near middle", 1), ("near minor", 2)] {
            if ui
                .button(label)
                .on_hover_text("a start 10 % off this axis")
                .clicked()
            {
                let mut x = [0.08 * size, -0.06 * size, 0.07 * size];
                x[axis] = size;
                app.edit.raw.x0 = x;
                changed = true;
            }
        }
        if ui
            .button("random on sphere")
            .on_hover_text("a random point of the current momentum sphere")
            .clicked()
        {
            let r = norm(&app.run.sim().momentum()).max(1e-3);
            let z = 2.0 * app.random() - 1.0;
            let phi = std::f64::consts::TAU * app.random();
            let s = (1.0 - z * z).sqrt();
            app.edit.raw.x0 = [r * s * phi.cos(), r * s * phi.sin(), r * z];
            changed = true;
        }
    });

    ui.separator();
    ui.strong("Integrator");
    let integrator = app.edit.raw.integrator.clone();
    egui::ComboBox::from_id_salt("integrator")
        .selected_text(integrator_label(&integrator))
        .show_ui(ui, |ui| {
            for name in Method::NAMES {
                if ui
                    .selectable_label(integrator == name, integrator_label(name))
                    .clicked()
                    && integrator != name
                {
                    app.edit.raw.integrator = name.to_owned();
                    changed = true;
                }
            }
        });
    if matches!(app.edit.raw.integrator.as_str(), "dp54" | "dop853") {
        ui.horizontal(|ui| {
            ui.label("rtol");
            changed |= ui
                .add(
                    egui::DragValue::new(&mut app.edit.raw.rtol)
                        .speed(0.0)
                        .range(1e-14..=1e-2)
                        .clamp_existing_to_range(false)
                        .custom_formatter(|v, _| format!("{v:.0e}")),
                )
                .changed();
            if ui.small_button("÷10").clicked() {
                app.edit.raw.rtol = (app.edit.raw.rtol / 10.0).max(1e-14);
                changed = true;
            }
            if ui.small_button("×10").clicked() {
                app.edit.raw.rtol = (app.edit.raw.rtol * 10.0).min(1e-2);
                changed = true;
            }
            ui.label("atol");
            changed |= ui
                .add(
                    egui::DragValue::new(&mut app.edit.raw.atol)
                        .speed(0.0)
                        .range(1e-16..=1e-2)
                        .clamp_existing_to_range(false)
                        .custom_formatter(|v, _| format!("{v:.0e}")),
                )
                .changed();
        });
    } else if app.edit.raw.integrator != "exact" {
        ui.horizontal(|ui| {
            ui.label("dt");
            changed |= ui
                .add(
                    egui::DragValue::new(&mut app.edit.raw.dt)
                        .speed(0.001)
                        .range(1e-5..=5.0)
                        .clamp_existing_to_range(false)
                        .max_decimals(5),
                )
                .changed();
        });
    }
    field_error(ui, app, &["integrator", "dt", "rtol", "atol"]);
    if changed {
        app.apply_edit();
    }

    ui.separator();
    ui.horizontal(|ui| {
        let label = if app.playing { "Pause" } else { "Run" };
        if ui.button(label).on_hover_text("Space").clicked() {
            app.playing = !app.playing;
        }
        if ui
            .button("Step")
            .on_hover_text("one integrator step")
            .clicked()
        {
            app.playing = false;
            let h = app.run.setting().method.fixed_step().unwrap_or(0.1);
            app.run.step_once(h);
        }
        if ui.button("Reset").on_hover_text("R").clicked() {
            app.reset();
        }
        if ui
            .button("Copy link")
            .on_hover_text("a link (URL hash) that reproduces this run")
            .clicked()
        {
            ui.ctx().copy_text(app.link());
        }
    });
    ui.horizontal(|ui| {
        ui.label("time scale");
        ui.add(
            egui::DragValue::new(&mut app.time_scale)
                .speed(0.1)
                .range(0.01..=1000.0)
                .clamp_existing_to_range(false)
                .suffix(" t/s"),
        );
    });
    if let Some(error) = &app.run.error {
        ui.label(RichText::new(error).color(ERROR));
    } else if app.run.lagging && app.playing {
        ui.label(
            RichText::new(format!(
                "The integrator cannot keep up: a frame's work budget advances t by only {:.2e} at this step size, so time runs slower than asked. Raise dt (or loosen rtol) or lower the time scale.",
                app.run.last_progress
            ))
            .color(WARN)
            .small(),
        );
    }

    ui.separator();
    readouts(ui, app);

    ui.separator();
    ui.strong("Display");
    ui.horizontal(|ui| {
        ui.label("trajectory colour");
        ui.radio_value(&mut app.options.coloring, TrailColoring::Time, "time");
        ui.radio_value(&mut app.options.coloring, TrailColoring::Casimir, "C");
    });
    ui.checkbox(&mut app.options.ghost_sphere, "initial sphere (ghost)");
    ui.checkbox(&mut app.precision.open, "Integrators: work–precision diagram")
        .on_hover_text("every integrator over a range of steps and tolerances: error at t = 50 against RHS evaluations, computed one run per frame");
    ui.checkbox(&mut app.options.separatrices, "free-body separatrices");
    ui.label(
        RichText::new("Drag to rotate, wheel to zoom, double-click to reset the views.").small(),
    );
    if !app.backend.is_empty() {
        ui.label(RichText::new(format!("graphics: {}", app.backend)).small());
    }
}

fn case_label(name: &str) -> String {
    match name {
        "free" => "Free body (no torque)".into(),
        "I" => "Case I: C = C₀, to the minor axis".into(),
        "I-C1" => "Remark: C = C₁, to the minor axis".into(),
        "II" => "Case II: C = −C₀, to the major axis".into(),
        "III" => "Case III: C = C₃, to the major axis".into(),
        other => other.into(),
    }
}

fn integrator_label(name: &str) -> &'static str {
    match name {
        "rk4" => "RK4 (fixed step)",
        "dp54" => "Dormand–Prince 5(4), adaptive",
        "dop853" => "DOP853 (Dormand–Prince 8), adaptive",
        "midpoint" => "implicit midpoint (conserves H)",
        "gauss4" => "Gauss–Legendre 4 (conserves H)",
        "exact" => "exact (Jacobi elliptic; free body only)",
        _ => "unknown integrator",
    }
}

fn readouts(ui: &mut egui::Ui, app: &CasimirApp) {
    let run = &app.run;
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
            row("L", format!("{:.3e}", s.l));
            row(
                "x",
                format!("({:.5}, {:.5}, {:.5})", s.x[0], s.x[1], s.x[2]),
            );
            row(
                "|x − x_h|",
                run.distance_to_limit()
                    .map_or("—".into(), |d| format!("{d:.3e}")),
            );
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
