//! The panel's "Poisson ℝⁿ" section: a system on ℝⁿ edited field by field.
//!
//! [`editor`] shows, top to bottom: the equation, a preset (with its one
//! line and its source), the structure (so3, se3, so4, or a matrix typed
//! by hand), the variables and the matrix `Π(x)` as a grid of formula
//! fields (read-only for a Lie algebra; the entry a refusal names is
//! outlined red and the refusal is written under the grid), `H`, the
//! dissipated Casimir `C`, the kept Casimirs `K_j` (added and removed
//! here), the parameters, the gain, the start (one field per variable),
//! the coordinates the view shows, the critical points of `C` on the
//! level with Theorem 3.4's verdicts, and the paper's §2 checks on it. [`readouts`] is the run's time and
//! drifts. Edits change a copy of the setting; the app applies it.

use casimir_core::custom::Stability;
use casimir_core::poisson::Algebra;
use casimir_core::poisson::presets::{POISSON_PRESETS, PoissonPreset};
use egui::{Color32, RichText};

use crate::custom::panel::{formula_field, gain_field, parameters, stability_color};
use crate::live::rn_run::RnRun;
use crate::setting::params::{Field, RawSetting, SettingError};
use crate::setting::rn::{RnSetting, TYPED};

const ERROR: Color32 = Color32::from_rgb(190, 30, 30);

const GRAMMAR: &str = "+ − * / ^, parentheses, numbers, the variables, pi, e, sqrt exp ln sin cos tan sinh cosh tanh abs, and the parameters below";

fn error_line(ui: &mut egui::Ui, error: Option<&SettingError>, keys: &[Field]) {
    if let Some(e) = error
        && keys.contains(&e.key)
    {
        ui.label(
            RichText::new(format!("! {}", e.message))
                .color(ERROR)
                .small(),
        );
    }
}

/// The preset menu; the preset picked, if one was.
fn preset_menu(ui: &mut egui::Ui, current: Option<&str>) -> Option<&'static PoissonPreset> {
    let mut loaded = None;
    let shown = current
        .and_then(PoissonPreset::named)
        .map_or("load a preset…", |p| p.name);
    egui::ComboBox::from_id_salt("rn preset")
        .selected_text(shown)
        .width(260.0)
        .show_ui(ui, |ui| {
            for p in &POISSON_PRESETS {
                if ui
                    .selectable_label(current == Some(p.key), p.name)
                    .on_hover_text(format!("{}\n{}", p.about, p.source))
                    .clicked()
                {
                    loaded = Some(p);
                }
            }
        })
        .response
        .on_hover_text("Lie–Poisson systems from the literature, each with its H, C, kept Casimirs and a start");
    loaded
}

/// The structure menu: an algebra, or the matrix typed by hand.
fn structure_menu(ui: &mut egui::Ui, rn: &mut RnSetting) -> bool {
    let before = rn.structure.clone();
    let mut picked = None;
    ui.horizontal(|ui| {
        ui.label("Π").on_hover_text("the Poisson structure");
        egui::ComboBox::from_id_salt("rn structure")
            .selected_text(before.as_str())
            .show_ui(ui, |ui| {
                for a in Algebra::ALL {
                    let hint = match a {
                        Algebra::So3 => "so(3)*: Π v = x × v in x, y, z (the rigid body's)",
                        Algebra::Se3 => "se(3)*: Π (u, w) = (m × u + g × w, g × u) in m1 m2 m3 g1 g2 g3 (the heavy top's)",
                        Algebra::So4 => "so(4)* split into two so(3)*: Π (u, w) = (a × u, b × w) in a1 a2 a3 b1 b2 b3",
                    };
                    if ui
                        .selectable_label(before == a.name(), a.name())
                        .on_hover_text(hint)
                        .clicked()
                    {
                        picked = Some(a.name().to_owned());
                    }
                }
                if ui
                    .selectable_label(before == TYPED, TYPED)
                    .on_hover_text("type the variables and every entry of Π(x) yourself (tested for antisymmetry and the Jacobi identity)")
                    .clicked()
                {
                    picked = Some(TYPED.to_owned());
                }
            });
    });
    let Some(name) = picked.filter(|n| *n != before) else {
        return false;
    };
    match Algebra::named(&name) {
        // An algebra brings its variables, so its first preset comes too.
        Some(a) => *rn = RnSetting::algebra(a),
        // Typed starts from the matrix shown, now editable.
        None => {
            rn.structure = TYPED.to_owned();
            rn.preset = None;
        }
    }
    true
}

/// The variables' field (typed matrices only): resizing the list resizes
/// the matrix and the start, keeping what fits.
fn variables(ui: &mut egui::Ui, rn: &mut RnSetting) -> bool {
    let mut text = rn.spec.variables.join(", ");
    let mut changed = false;
    ui.horizontal(|ui| {
        let l = ui
            .label("variables")
            .on_hover_text("2 to 9 names, comma-separated");
        changed = ui
            .add(egui::TextEdit::singleline(&mut text).desired_width(f32::INFINITY))
            .labelled_by(l.id)
            .changed();
    });
    if !changed {
        return false;
    }
    let names: Vec<String> = text
        .split(',')
        .map(|v| v.trim().to_owned())
        .filter(|v| !v.is_empty())
        .collect();
    let n = names.len().min(casimir_core::poisson::MAX_VARS);
    rn.spec.variables = names.into_iter().take(n).collect();
    rn.spec.rows.resize_with(n, Vec::new);
    for row in &mut rn.spec.rows {
        row.resize_with(n, || "0".to_owned());
    }
    rn.x0.resize(n, 0.1);
    rn.coords = None;
    true
}

/// The entry `Π[i][j]` (1-based) a refusal names first, if it names one (a
/// formula that does not parse, or the first of a pair that is not
/// antisymmetric).
fn named_entry(error: Option<&SettingError>) -> Option<(usize, usize)> {
    let e = error.filter(|e| e.key == Field::Poisson)?;
    let at = e.message.find("Π[")? + "Π[".len();
    let rest = &e.message[at..];
    let (i, rest) = rest.split_once("][")?;
    let (j, _) = rest.split_once(']')?;
    Some((i.parse().ok()?, j.parse().ok()?))
}

/// The matrix as a grid of formula fields.
fn matrix(ui: &mut egui::Ui, rn: &mut RnSetting, error: Option<&SettingError>) -> bool {
    let editable = rn.structure == TYPED;
    let bad = named_entry(error);
    let n = rn.spec.variables.len();
    let width = ((ui.available_width() - 40.0) / n.max(1) as f32 - 6.0).clamp(22.0, 90.0);
    let mut changed = false;
    egui::Grid::new("rn matrix")
        .spacing([4.0, 3.0])
        .show(ui, |ui| {
            ui.label("");
            for name in &rn.spec.variables {
                ui.label(RichText::new(name).monospace().small());
            }
            ui.end_row();
            for (i, row) in rn.spec.rows.iter_mut().enumerate() {
                let name = rn.spec.variables.get(i).map_or("", String::as_str);
                ui.label(RichText::new(name).monospace().small());
                for (j, entry) in row.iter_mut().enumerate() {
                    let mut edit = egui::TextEdit::singleline(entry)
                        .code_editor()
                        .desired_width(width)
                        .interactive(editable);
                    if bad == Some((i + 1, j + 1)) {
                        edit = edit.background_color(Color32::from_rgb(250, 215, 215));
                    }
                    changed |= ui
                        .add(edit)
                        .on_hover_text(format!("Π[{}][{}](x): {GRAMMAR}", i + 1, j + 1))
                        .changed();
                }
                ui.end_row();
            }
        });
    error_line(ui, error, &[Field::Poisson, Field::Vars]);
    changed
}

/// The kept Casimirs: a field each, removing one, adding one.
fn kept(ui: &mut egui::Ui, rn: &mut RnSetting, error: Option<&SettingError>) -> bool {
    let mut changed = false;
    let mut remove = None;
    for (j, k) in rn.spec.keep.iter_mut().enumerate() {
        ui.horizontal(|ui| {
            changed |= formula_field(
                ui,
                &format!("K{} =", j + 1),
                "a Casimir of Π the dissipation keeps constant (P projects ∇C off ∇K too)",
                k,
                None,
                Field::Keep,
            );
        });
        if ui.small_button(format!("remove K{}", j + 1)).clicked() {
            remove = Some(j);
        }
    }
    if let Some(j) = remove {
        rn.spec.keep.remove(j);
        changed = true;
    }
    if rn.spec.keep.len() + 2 < rn.spec.variables.len()
        && ui
            .small_button("+ keep a Casimir")
            .on_hover_text("name a second Casimir to conserve (|Γ|² of the heavy top is physics)")
            .clicked()
    {
        rn.spec.keep.push(String::new());
        changed = true;
    }
    error_line(ui, error, &[Field::Keep]);
    changed
}

/// The start: one number per variable.
fn start(ui: &mut egui::Ui, rn: &mut RnSetting, error: Option<&SettingError>) -> bool {
    let mut changed = false;
    ui.label(RichText::new("Initial state x(0)").strong());
    ui.horizontal_wrapped(|ui| {
        for (name, value) in rn.spec.variables.iter().zip(&mut rn.x0) {
            let l = ui.label(RichText::new(name).monospace());
            changed |= ui
                .add(egui::DragValue::new(value).speed(0.005).max_decimals(4))
                .labelled_by(l.id)
                .on_hover_text(format!("{name}(0)"))
                .changed();
        }
    });
    error_line(ui, error, &[Field::X0]);
    changed
}

/// Which three coordinates the view shows.
fn view_coords(ui: &mut egui::Ui, rn: &mut RnSetting, error: Option<&SettingError>) -> bool {
    let names = rn.spec.variables.clone();
    let n = names.len();
    if n == 0 {
        return false;
    }
    let mut own = rn.coords.is_none();
    let mut changed = false;
    ui.horizontal(|ui| {
        changed |= ui
            .checkbox(&mut own, "the structure's views")
            .on_hover_text("se3: Π and Γ; so4: a and b; so3: x on its sphere; else the first three coordinates. Off: pick any three")
            .changed();
    });
    if own {
        rn.coords = None;
        return changed;
    }
    let mut coords = rn.coords.unwrap_or([0, 1.min(n - 1), 2.min(n - 1)]);
    ui.horizontal(|ui| {
        for (axis, c) in ["x", "y", "z"].iter().zip(&mut coords) {
            ui.label(*axis);
            egui::ComboBox::from_id_salt(format!("rn view {axis}"))
                .selected_text(names.get(*c).map_or("?", String::as_str))
                .width(44.0)
                .show_ui(ui, |ui| {
                    for (i, name) in names.iter().enumerate() {
                        changed |= ui.selectable_value(c, i, name).changed();
                    }
                });
        }
    });
    rn.coords = Some(coords);
    error_line(ui, error, &[Field::View]);
    changed || own != rn.coords.is_none()
}

/// The critical points of `C` on the level, with their verdicts.
fn critical_list(ui: &mut egui::Ui, run: Option<&RnRun>) {
    ui.label(RichText::new("Critical points of C on the level (Theorem 3.4)").strong())
        .on_hover_text("points where ∇C = λ∇H + Σ μ_j ∇K_j on H = H(x0), K_j = K_j(x0) (Newton from seeds around x0); the Hessian of C − λH − Σ μ_j K_j on the level's tangent space: all eigenvalues > 0 is a strict minimum of C there, asymptotically stable. A point where Π∇H ≠ 0 moves (a family, not an equilibrium)");
    let Some(run) = run else {
        ui.label(RichText::new("no run: fix the field named above").small());
        return;
    };
    let nearest = run.nearest_stable().map(|(i, _)| i);
    for (i, c) in run.critical.iter().enumerate() {
        let x: Vec<String> = c.x.iter().map(|v| format!("{v:.3}")).collect();
        let eig: Vec<String> = c.eigenvalues.iter().map(|v| format!("{v:.2}")).collect();
        let what = if c.at_rest() {
            c.stability.label()
        } else {
            "moves (not at rest)"
        };
        let mark = if nearest == Some(i) { "→ " } else { "" };
        let color = if c.at_rest() {
            stability_color(c.stability)
        } else {
            stability_color(Stability::Undecided)
        };
        ui.label(
            RichText::new(format!(
                "{mark}eq{} ({})  C = {:.4}  eig {}  {what}",
                i + 1,
                x.join(", "),
                c.casimir,
                eig.join(" ")
            ))
            .monospace()
            .size(10.0)
            .color(color),
        );
    }
    if run.critical.is_empty() {
        ui.label(RichText::new("none found near the start").small());
    }
}

/// The paper's §2 checks on the system, under one header that counts them.
fn checks_list(ui: &mut egui::Ui, run: Option<&RnRun>) {
    let Some(run) = run else { return };
    let passed = run
        .checks
        .iter()
        .filter(|c| c.status == casimir_core::checks::Status::Pass)
        .count();
    egui::CollapsingHeader::new(format!(
        "The paper's §2 checks: {passed} of {} pass",
        run.checks.len()
    ))
    .id_salt("rn checks")
    .default_open(false)
    .show(ui, |ui| {
        for c in &run.checks {
            let color = if c.status == casimir_core::checks::Status::Pass {
                stability_color(Stability::Asymptotic)
            } else {
                ERROR
            };
            ui.label(
                RichText::new(format!("{} {}: {}", c.status, c.claim, c.figure))
                    .size(10.5)
                    .color(color),
            );
        }
    })
    .header_response
    .on_hover_text("at sample states: Lemma 2.1 (i) G∇H = 0 and G∇K_j = 0, (ii) ∇C·G∇C = −|∇H|²|P∇C|² ≤ 0, Lemma 2.2 dH/dt = 0, dK_j/dt = 0, dC/dt ≤ 0; Prop. 2.3 at the critical points at rest: the field vanishes and ∇C lies in span{∇H, ∇K_j}. What casimir check prints");
}

/// The ℝⁿ editor. Returns whether any field changed.
pub fn editor(
    ui: &mut egui::Ui,
    raw: &mut RawSetting,
    error: Option<&SettingError>,
    run: Option<&RnRun>,
) -> bool {
    let gain = &mut raw.gain;
    let Some(rn) = raw.rn.as_mut() else {
        return false;
    };
    ui.label(
        RichText::new("dx/dt = Π(x)∇H − k|∇H|²·P∇C,  P: projector off ∇H, ∇K_j")
            .monospace()
            .size(11.0),
    );
    if let Some(p) = preset_menu(ui, rn.preset) {
        *rn = RnSetting::preset(p);
        return true;
    }
    if let Some(p) = rn.preset.and_then(PoissonPreset::named) {
        ui.label(RichText::new(p.about).small())
            .on_hover_text(p.source);
    }
    let mut changed = structure_menu(ui, rn);
    if rn.structure == TYPED {
        changed |= variables(ui, rn);
    }
    changed |= matrix(ui, rn, error);
    changed |= formula_field(
        ui,
        "H =",
        &format!("the Hamiltonian: {GRAMMAR}"),
        &mut rn.spec.hamiltonian,
        error,
        Field::Hamiltonian,
    );
    changed |= formula_field(
        ui,
        "C =",
        &format!("the Casimir the dissipation lowers (Π∇C = 0 is tested): {GRAMMAR}"),
        &mut rn.spec.casimir,
        error,
        Field::Casimir,
    );
    changed |= kept(ui, rn, error);
    changed |= parameters(ui, &mut rn.spec.parameters);
    error_line(ui, error, &[Field::Param]);
    changed |= gain_field(ui, gain);
    error_line(ui, error, &[Field::Gain]);
    changed |= start(ui, rn, error);
    changed |= view_coords(ui, rn, error);
    critical_list(ui, run);
    checks_list(ui, run);
    if changed
        && rn.preset.is_some_and(|key| {
            PoissonPreset::named(key).is_some_and(|p| {
                let spec = p.spec();
                spec.rows != rn.spec.rows || spec.variables != rn.spec.variables
            })
        })
    {
        rn.preset = None;
    }
    changed
}

/// The run's time, `H` and `K_j` drifts, `C` and `L`, and its error.
pub fn readouts(ui: &mut egui::Ui, run: &RnRun) {
    let now = run.current();
    let first = &run.samples[0];
    let rel = |a: f64, b: f64| (b - a).abs() / a.abs().max(1e-300);
    ui.label(RichText::new(format!("t = {:.2}", now.t)).monospace());
    ui.label(
        RichText::new(format!(
            "H = {:.10}  |ΔH|/|H| = {:.1e}",
            now.h,
            rel(first.h, now.h)
        ))
        .monospace()
        .size(11.0),
    );
    for (j, (k0, k)) in first.k.iter().zip(&now.k).enumerate() {
        ui.label(
            RichText::new(format!("K{} = {k:.10}  drift {:.1e}", j + 1, rel(*k0, *k)))
                .monospace()
                .size(11.0),
        );
    }
    let l = run.lyapunov(now).map_or_else(
        || "no stable point found".to_owned(),
        |l| format!("{l:.3e}"),
    );
    ui.label(
        RichText::new(format!("C = {:.8}  L = C − C(x_e) = {l}", now.c))
            .monospace()
            .size(11.0),
    )
    .on_hover_text(
        "x_e: the asymptotically stable critical point nearest the state (→ in the list)",
    );
    if let Some(e) = &run.error {
        ui.label(RichText::new(format!("! {e}")).color(ERROR));
    }
}

/// The display section's part for a system on ℝⁿ: the fate map on a slice
/// of the level (its window, [`crate::rn::fate_window`]) and its progress.
pub fn display(
    ui: &mut egui::Ui,
    options: &mut crate::scene::SceneOptions,
    map: &crate::rn::fate_map::RnFateMap,
) {
    ui.checkbox(&mut options.fate_map, "fate map on a slice")
        .on_hover_text("the basins on a 2-D slice of the level through x0: a plane spanned by two variables' directions (projected onto the level's tangent space), each point taken onto the level and followed to rest with DOP853 to t = 3000; 16×16 to 128×128, each finer grid following only the cells near a boundary, a slice per frame, in its own window (casimir fate --grid --equirect)");
    if options.fate_map {
        for line in map.status() {
            ui.label(RichText::new(line).small());
        }
    }
}
