//! The window that shows the fate map of a system on ℝⁿ
//! ([`super::fate_map::RnFateMap`]): the slice's grid as an image (a texel
//! a cell, nearest-filtered so the cells stay sharp), the two variables the
//! slice runs along as two choices, a legend of the critical points the
//! fates name with their verdicts and shares, the map's progress, and
//! Theorem 3.4's certified neighbourhoods on slices along the same two
//! variables ([`super::certified`]).
//!
//! The image is uploaded again only when the map shows a new level (its
//! `generation` changed).

use super::fate_map::{RnFateMap, pixels};

/// The window's texture and the slice the user chose.
#[derive(Default)]
pub struct SliceView {
    texture: Option<(u64, egui::TextureHandle)>,
    /// The two variables the slice runs along.
    pub axes: Option<(usize, usize)>,
    /// The certified neighbourhoods along them.
    pub certified: super::certified::CertifiedView,
}

impl SliceView {
    /// The slice's variables (the first two by default).
    #[must_use]
    pub fn axes(&self) -> (usize, usize) {
        self.axes.unwrap_or((0, 1))
    }
}

/// What the window shows the fate map of: the system, its start and the
/// critical points of its level (the run's list).
pub struct Shown<'a> {
    /// The window's title: the system in a few words.
    pub title: &'a str,
    /// The system.
    pub system: &'a std::sync::Arc<casimir_core::poisson::PoissonSystem>,
    /// Its start.
    pub x0: &'a [f64],
    /// The critical points of its level.
    pub critical: &'a [casimir_core::poisson::equilibria::Critical],
}

/// Draws the window while `open`; returns whether the user asked for the
/// fates CSV.
pub fn show(
    ctx: &egui::Context,
    open: &mut bool,
    shown: &Shown<'_>,
    map: &RnFateMap,
    view: &mut SliceView,
) -> bool {
    let title = shown.title;
    let names = shown.system.names();
    let mut export = false;
    egui::Window::new(format!("Fate map on a slice: {title}"))
        .id(egui::Id::unique("rn-fate-map"))
        .open(open)
        .default_width(300.0)
        .show(ctx, |ui| {
            let (mut a, mut b) = view.axes();
            ui.horizontal(|ui| {
                ui.label("slice along")
                    .on_hover_text("the plane through x0 spanned by these two variables' directions, projected onto the level's tangent space there; each point of it taken onto the level {H = h, K_j = k_j} (casimir fate --grid --slice A,B)");
                pick(ui, "rn-slice-a", names, &mut a);
                pick(ui, "rn-slice-b", names, &mut b);
            });
            if a == b {
                ui.label("choose two different variables");
            } else {
                view.axes = Some((a, b));
            }
            if let Some((table, _)) = &map.done {
                let generation = map.generation;
                if view.texture.as_ref().is_none_or(|(g, _)| *g != generation) {
                    let (rows, cols) = table.grid.unwrap_or_default();
                    let rgba: Vec<u8> = pixels(table).into_iter().flatten().collect();
                    let image = egui::ColorImage::from_rgba_unmultiplied([cols, rows], &rgba);
                    let handle =
                        ctx.load_texture("rn-fate-map", image, egui::TextureOptions::NEAREST);
                    view.texture = Some((generation, handle));
                }
                if let Some((_, handle)) = &view.texture {
                    let side = ui.available_width().clamp(160.0, 420.0);
                    ui.image((handle.id(), egui::vec2(side, side)))
                        .on_hover_text(format!(
                            "x0 at the centre; {} to the right, {} up (projected onto the level); half-width |x0|",
                            names.get(a).map_or("?", String::as_str),
                            names.get(b).map_or("?", String::as_str)
                        ));
                }
                legend(ui, &table.fractions(), &table.criticals);
                if ui.button("Export fates CSV").clicked() {
                    export = true;
                }
            }
            for line in map.status() {
                ui.label(egui::RichText::new(line).small());
            }
            let axes = view.axes();
            view.certified
                .ensure(shown.system, shown.x0, shown.critical, axes);
            view.certified.show(ui, names, axes);
        });
    export
}

fn pick(ui: &mut egui::Ui, id: &str, names: &[String], index: &mut usize) {
    egui::ComboBox::from_id_salt(id)
        .selected_text(names.get(*index).map_or("?", String::as_str))
        .show_ui(ui, |ui| {
            for (k, name) in names.iter().enumerate() {
                ui.selectable_value(index, k, name);
            }
        });
}

/// Each fate's colour, share and (for `eq<k>`) the point's verdict.
fn legend(
    ui: &mut egui::Ui,
    shares: &[(String, f64)],
    criticals: &[casimir_core::unified::Critical],
) {
    for (label, share) in shares {
        let code = label
            .strip_prefix("eq")
            .and_then(|k| k.parse::<usize>().ok())
            .filter(|&k| k <= 6)
            .unwrap_or(0);
        let [r, g, b] = crate::cloud::fate_map::FATE_COLORS[code];
        let colour =
            egui::Color32::from_rgb((r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8);
        let verdict = label
            .strip_prefix("eq")
            .and_then(|k| k.parse::<usize>().ok())
            .and_then(|k| criticals.get(k - 1))
            .map_or(String::new(), |c| format!(", {}", c.stability));
        ui.horizontal(|ui| {
            let (rect, _) = ui.allocate_exact_size(egui::vec2(12.0, 12.0), egui::Sense::hover());
            if label != "off" {
                ui.painter().rect_filled(rect, 2.0, colour);
            }
            ui.label(format!("{label}: {:.1} %{verdict}", 100.0 * share));
        });
    }
}
