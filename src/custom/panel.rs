//! The panel's "System" section: the rigid body, or a custom Hamilton–Poisson
//! system typed as formulas.
//!
//! [`choice`] switches between them and a system on ℝⁿ (a custom system
//! starts from the rigid body written as formulas, so the switch changes
//! nothing visible until a formula is edited; ℝⁿ starts from the heavy top,
//! edited in [`crate::rn::panel`]). [`custom`] edits `H`, `K` and `φ` (each field with its
//! error beside it: the column and what was expected, while the last valid
//! system keeps running), the parameters (a drag value each, plus adding and
//! removing one), loads a preset, and lists the equilibria on the current
//! level with Theorem 3.4's verdict and the eigenvalues it rests on.

use casimir_core::custom::{Equilibrium, PRESETS, Preset, Stability, SystemSpec};
use egui::{Color32, RichText};

use crate::setting::params::{Field, RawSetting, SettingError};

const ERROR: Color32 = Color32::from_rgb(190, 30, 30);

/// Which system the panel edits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    RigidBody,
    Custom,
    Rn,
}

/// The rigid body, custom (ℝ³) or ℝⁿ choice. Returns whether it changed.
pub fn choice(ui: &mut egui::Ui, raw: &mut RawSetting) -> bool {
    let kind = |raw: &RawSetting| match (&raw.rn, &raw.system) {
        (Some(_), _) => Kind::Rn,
        (None, Some(_)) => Kind::Custom,
        (None, None) => Kind::RigidBody,
    };
    let before = kind(raw);
    let mut chosen = before;
    ui.horizontal_wrapped(|ui| {
        ui.strong("System");
        ui.radio_value(&mut chosen, Kind::RigidBody, "Rigid body")
            .on_hover_text(
                "Euler's free rigid body, dx/dt = x × ∇H, H = ½ Σ x²/I per axis, with the paper's Casimir cases",
            );
        ui.radio_value(&mut chosen, Kind::Custom, "Custom ℝ³").on_hover_text(
            "any Hamilton–Poisson system on ℝ³: dx/dt = ∇K × ∇H + k·∇H × (∇H × ∇C), C = φ(K)",
        );
        ui.radio_value(&mut chosen, Kind::Rn, "Poisson ℝⁿ").on_hover_text(
            "any Poisson matrix Π(x) on ℝⁿ (n = 2 to 9; the heavy top, so(4), typed matrices): dx/dt = Π∇H − k|∇H|² P∇C, P the projector off ∇H and the kept Casimirs",
        );
    });
    if chosen == before {
        return false;
    }
    raw.rn = None;
    raw.system = None;
    match chosen {
        Kind::Custom => {
            let preset = &PRESETS[0];
            raw.system = Some(preset.spec());
            raw.x0 = preset.x0;
        }
        Kind::Rn => {
            raw.rn = Some(crate::setting::rn::RnSetting::preset(
                &casimir_core::poisson::presets::POISSON_PRESETS[0],
            ));
        }
        Kind::RigidBody => {}
    }
    true
}

pub(crate) fn formula_field(
    ui: &mut egui::Ui,
    label: &str,
    hint: &str,
    text: &mut String,
    error: Option<&SettingError>,
    field: Field,
) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        let l = ui
            .label(RichText::new(label).monospace())
            .on_hover_text(hint);
        changed = ui
            .add(
                egui::TextEdit::singleline(text)
                    .code_editor()
                    .desired_width(f32::INFINITY),
            )
            .labelled_by(l.id)
            .on_hover_text(hint)
            .changed();
    });
    if let Some(e) = error
        && e.key == field
    {
        ui.label(
            RichText::new(format!("! {}", e.message))
                .color(ERROR)
                .small(),
        );
    }
    changed
}

/// The custom system's fields. Returns whether any changed.
pub fn custom(
    ui: &mut egui::Ui,
    raw: &mut RawSetting,
    error: Option<&SettingError>,
    equilibria: Option<&[Equilibrium]>,
    certified: &[String],
) -> bool {
    let Some(spec) = raw.system.as_mut() else {
        return false;
    };
    let mut changed = false;
    ui.label(
        RichText::new("dx/dt = ∇K × ∇H + k·∇H × (∇H × ∇C),  C = φ(K)")
            .monospace()
            .size(11.0),
    );
    let mut loaded: Option<&Preset> = None;
    egui::ComboBox::from_id_salt("preset")
        .selected_text("load a preset…")
        .show_ui(ui, |ui| {
            for p in &PRESETS {
                if ui
                    .selectable_label(false, p.name)
                    .on_hover_text(p.source)
                    .clicked()
                {
                    loaded = Some(p);
                }
            }
        })
        .response
        .on_hover_text("known Hamilton–Poisson systems on ℝ³, each with its H, K and a start");
    if let Some(p) = loaded {
        *spec = p.spec();
        raw.x0 = p.x0;
        return true;
    }
    let grammar = "+ − * / ^, parentheses, numbers (1.5e-3), x y z or x1 x2 x3, pi, e, sqrt exp ln sin cos tan sinh cosh tanh abs, and the parameters below";
    changed |= formula_field(
        ui,
        "H =",
        &format!("the Hamiltonian H(x, y, z): {grammar}"),
        &mut spec.hamiltonian,
        error,
        Field::Hamiltonian,
    );
    changed |= formula_field(
        ui,
        "K =",
        &format!("the Casimir K(x, y, z) of Π(x)v = ∇K × v: {grammar}"),
        &mut spec.casimir,
        error,
        Field::Casimir,
    );
    changed |= formula_field(
        ui,
        "φ =",
        "φ(c) in C = φ(K), in the variable c (c: C = K; -c turns the verdicts round)",
        &mut spec.phi,
        error,
        Field::Phi,
    );
    changed |= phi_forms(ui, spec);
    changed |= parameters(ui, &mut spec.parameters);
    if let Some(e) = error
        && e.key == Field::Param
    {
        ui.label(
            RichText::new(format!("! {}", e.message))
                .color(ERROR)
                .small(),
        );
    }
    changed |= gain_field(ui, &mut raw.gain);
    if let Some(e) = error
        && e.key == Field::Gain
    {
        ui.label(
            RichText::new(format!("! {}", e.message))
                .color(ERROR)
                .small(),
        );
    }
    equilibria_list(ui, equilibria);
    for line in certified {
        ui.label(RichText::new(format!("Theorem 3.4 {line}")).small())
            .on_hover_text("the component of {L < c} about this equilibrium on the level (L = C − C(x_e), ψ = H + C), for the first c at which it meets another equilibrium's value or the view box's faces: dL/dt ≤ 0 and LaSalle prove every start in it ends at the equilibrium. Outlined in warm white in the view; computed on a 40³ mesh of the level");
    }
    changed
}

/// The gain `k` as a labelled drag value (typed systems on ℝ³ and ℝⁿ).
/// Returns whether it changed.
pub(crate) fn gain_field(ui: &mut egui::Ui, gain: &mut f64) -> bool {
    ui.horizontal(|ui| {
        let label = ui.label("gain k");
        ui.add(
            egui::DragValue::new(gain)
                .speed(0.01)
                .range(0.001..=100.0)
                .max_decimals(3),
        )
        .labelled_by(label.id)
        .on_hover_text("the dissipation gain k > 0")
        .changed()
    })
    .inner
}

/// A case's φ: its label, formula, and the parameters it uses (with defaults).
type PhiForm = (&'static str, &'static str, &'static [(&'static str, f64)]);

/// The paper's Casimir cases as forms of φ (with K = C₀ they are the rigid
/// body's): picking one sets φ and adds the parameters it uses.
const PHI_FORMS: [PhiForm; 4] = [
    ("Case I: φ = c", "c", &[]),
    ("Case II: φ = −c", "-c", &[]),
    (
        "Remark: φ = c + (c − M0²/2)²",
        "c + (c - M0^2/2)^2",
        &[("M0", 0.25)],
    ),
    (
        "Case III: φ = (c − M0²/2)² − c/I1",
        "(c - M0^2/2)^2 - c/I1",
        &[("M0", 0.6), ("I1", 4.0)],
    ),
];

fn phi_forms(ui: &mut egui::Ui, spec: &mut SystemSpec) -> bool {
    let mut picked = None;
    egui::ComboBox::from_id_salt("phi forms")
        .selected_text("φ of a case…")
        .show_ui(ui, |ui| {
            for (i, (label, phi, _)) in PHI_FORMS.iter().enumerate() {
                if ui.selectable_label(spec.phi == *phi, *label).clicked() {
                    picked = Some(i);
                }
            }
        })
        .response
        .on_hover_text("the paper's Casimirs C = φ(C₀), as φ of this system's K");
    let Some(i) = picked else { return false };
    let (_, phi, parameters) = PHI_FORMS[i];
    spec.phi = phi.to_owned();
    for &(name, value) in parameters {
        if !spec.parameters.iter().any(|(n, _)| n == name) {
            spec.parameters.push((name.to_owned(), value));
        }
    }
    true
}

/// The parameters' editor: a name, a slider and a number each, removing
/// one, adding one. Returns whether any changed.
pub(crate) fn parameters(ui: &mut egui::Ui, list: &mut Vec<(String, f64)>) -> bool {
    let mut changed = false;
    let mut remove = None;
    for (i, (name, value)) in list.iter_mut().enumerate() {
        ui.horizontal(|ui| {
            changed |= ui
                .add(egui::TextEdit::singleline(name).desired_width(48.0))
                .on_hover_text("the parameter's name, as the formulas use it")
                .changed();
            let speed = (value.abs() * 0.01).max(0.001);
            changed |= ui
                .add(
                    egui::Slider::new(value, -10.0..=10.0)
                        .clamping(egui::SliderClamping::Never)
                        .show_value(false),
                )
                .on_hover_text(
                    "the parameter's value from −10 to 10 (the field beside takes any number)",
                )
                .changed();
            changed |= ui
                .add(egui::DragValue::new(value).speed(speed))
                .on_hover_text("the parameter's value (drag, or type any number)")
                .changed();
            if ui
                .small_button("remove")
                .on_hover_text("remove this parameter")
                .clicked()
            {
                remove = Some(i);
            }
        });
    }
    if let Some(i) = remove {
        list.remove(i);
        changed = true;
    }
    if ui
        .small_button("+ parameter")
        .on_hover_text("a new named constant for the formulas")
        .clicked()
    {
        let name = (b'a'..=b'w')
            .map(|c| char::from(c).to_string())
            .find(|n| {
                !list.iter().any(|(p, _)| p == n)
                    && !casimir_core::custom::RESERVED.contains(&n.as_str())
            })
            .unwrap_or_else(|| format!("p{}", list.len()));
        list.push((name, 1.0));
        changed = true;
    }
    changed
}

fn equilibria_list(ui: &mut egui::Ui, equilibria: Option<&[Equilibrium]>) {
    ui.label(RichText::new("Equilibria on this level (Theorem 3.4, ψ = H + C)").strong())
        .on_hover_text("points of H = h where ∇K × ∇H = 0 (Newton from a 7³ seed grid in the view box); δ²L on the level's tangent plane, (∇²C − λ∇²H) with ∇C = λ∇H: both eigenvalues > 0 is a strict minimum of C on the level, asymptotically stable there");
    let Some(list) = equilibria else {
        ui.label(RichText::new("searching…").small());
        return;
    };
    if list.is_empty() {
        ui.label(RichText::new("none in the view box").small());
    }
    for e in list {
        let color = stability_color(e.stability);
        ui.label(
            RichText::new(format!(
                "({:.4}, {:.4}, {:.4})  λ = {:.3e}, {:.3e}  {}",
                e.x[0],
                e.x[1],
                e.x[2],
                e.eigenvalues[0],
                e.eigenvalues[1],
                e.stability.label()
            ))
            .monospace()
            .size(10.5)
            .color(color),
        );
    }
}

/// The colour of a verdict, in the panel and (as linear RGBA) in the 3D view.
#[must_use]
pub fn stability_color(s: Stability) -> Color32 {
    match s {
        Stability::Asymptotic => Color32::from_rgb(13, 140, 128),
        Stability::Repelling | Stability::Saddle => Color32::from_rgb(209, 46, 51),
        Stability::Undecided => Color32::from_rgb(120, 120, 120),
    }
}

/// The display section's part for a typed system: its fate map on the
/// level ([`crate::custom::fate_map`]) and its progress.
pub fn fate_map_display(
    ui: &mut egui::Ui,
    options: &mut crate::scene::SceneOptions,
    map: &crate::custom::fate_map::TypedFateMap,
) {
    ui.checkbox(&mut options.fate_map, "fate map on the level")
        .on_hover_text("the level surface coloured by where a start ends (darker: settles later; eq1 light red, eq2 dark red, eq3 light green, eq4 dark green, eq5 light blue, eq6 dark blue, cycle amber), DP5(4) to t = 3000, on the (θ, φ) grid of the level seen from the origin, 16×32 to 256×512, a slice per frame; grey where a ray from the origin meets the level twice (or misses it): casimir fate --grid");
    if options.fate_map {
        for line in map.status() {
            ui.label(egui::RichText::new(line).small());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use casimir_core::custom::Stability;

    /// Each case's φ on the rigid body written as formulas gives the paper's
    /// verdict at the axis it names (Case I and the Remark: the minor axis;
    /// Case II and Case III with M₀ = 0.6: the major axis).
    #[test]
    fn the_case_forms_of_phi_give_the_papers_axes() {
        let axis_of = |phi: &str, params: &[(&str, f64)]| {
            let mut spec = PRESETS[0].spec();
            spec.phi = phi.to_owned();
            for &(n, v) in params {
                spec.parameters.push((n.to_owned(), v));
            }
            let sys = spec.compile(1.0).expect("compiles");
            let h = sys.energy(&PRESETS[0].x0);
            let eq = sys.equilibria(h, casimir_core::custom::view_radius(&PRESETS[0].x0));
            let stable: Vec<usize> = eq
                .iter()
                .filter(|e| e.stability == Stability::Asymptotic)
                .map(|e| {
                    (0..3)
                        .max_by(|&i, &j| e.x[i].abs().total_cmp(&e.x[j].abs()))
                        .unwrap_or(0)
                })
                .collect();
            stable
        };
        let want = [vec![2, 2], vec![0, 0], vec![2, 2], vec![0, 0]];
        for ((label, phi, params), want) in PHI_FORMS.iter().zip(want) {
            // I1 is the preset's own parameter already.
            let params: Vec<(&str, f64)> =
                params.iter().copied().filter(|(n, _)| *n != "I1").collect();
            assert_eq!(axis_of(phi, &params), want, "{label}");
        }
    }
}
