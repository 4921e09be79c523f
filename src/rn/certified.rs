//! Theorem 3.4's certified neighbourhoods of a system on ℝⁿ, drawn in the
//! slice window ([`super::fate_window`]): for each asymptotically stable
//! point of the run's list, its neighbourhood on the slice through it
//! ([`casimir_core::rn_neighbourhood`]) along the window's two variables,
//! over a [`CERTIFIED_GRID`]² grid of half-width `|x0|` (the fate map's).
//!
//! Each is a small image, a texel a cell: the certified cells in the
//! point's fate colour, the other cells of the level light grey, the cells
//! off the level left out, the point's own cell dark. They are computed
//! again only when the system or the two variables change, and take a
//! few milliseconds (Newton's step for each cell).

use std::sync::Arc;

use casimir_core::poisson::PoissonSystem;
use casimir_core::poisson::equilibria::Critical;
use casimir_core::rn_neighbourhood::{RnNeighbourhood, rn_neighbourhoods};

/// Cells per side of a neighbourhood's slice.
pub const CERTIFIED_GRID: usize = 32;

/// What the neighbourhoods were computed for: the system (by its
/// allocation) and the slice's variables.
type Key = (usize, (usize, usize));

/// The neighbourhoods for the system and slice shown, with their images.
#[derive(Default)]
pub struct CertifiedView {
    cached: Option<(Key, Vec<RnNeighbourhood>)>,
    textures: Vec<egui::TextureHandle>,
}

impl CertifiedView {
    /// The neighbourhoods of `system`'s stable points in `critical` on
    /// slices along `axes`, computed when the system or `axes` changed.
    pub fn ensure(
        &mut self,
        system: &Arc<PoissonSystem>,
        x0: &[f64],
        critical: &[Critical],
        axes: (usize, usize),
    ) -> &[RnNeighbourhood] {
        let key = (Arc::as_ptr(system) as usize, axes);
        if self.cached.as_ref().is_none_or(|(k, _)| *k != key) {
            let reach = x0.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-3);
            let hoods = rn_neighbourhoods(
                system,
                critical,
                axes,
                reach,
                (CERTIFIED_GRID, CERTIFIED_GRID),
            );
            self.cached = Some((key, hoods));
            self.textures.clear();
        }
        self.cached.as_ref().map_or(&[], |(_, h)| h.as_slice())
    }

    /// The neighbourhoods last computed.
    #[must_use]
    pub fn hoods(&self) -> &[RnNeighbourhood] {
        self.cached.as_ref().map_or(&[], |(_, h)| h.as_slice())
    }

    /// The section of the window: one line and one image each.
    pub fn show(&mut self, ui: &mut egui::Ui, names: &[String], axes: (usize, usize)) {
        let Some((_, hoods)) = &self.cached else {
            return;
        };
        ui.separator();
        ui.label("Theorem 3.4: certified neighbourhoods").on_hover_text(
            "on the level, C − C(x_e) is a Lyapunov function and C only falls: the part of {C < b} joined to the stable point, b the first critical value above it, flows there. Shown on the slice through each point along the same two variables (casimir fate --grid prints the same)",
        );
        if hoods.is_empty() {
            ui.label("no asymptotically stable point at rest on this level");
            return;
        }
        if self.textures.len() != hoods.len() {
            self.textures = hoods
                .iter()
                .map(|h| {
                    let rgba: Vec<u8> = pixels(h).into_iter().flatten().collect();
                    let image =
                        egui::ColorImage::from_rgba_unmultiplied([h.grid.1, h.grid.0], &rgba);
                    ui.ctx().load_texture(
                        format!("rn-certified-{}", h.label),
                        image,
                        egui::TextureOptions::NEAREST,
                    )
                })
                .collect();
        }
        let along = |i: usize| names.get(i).map_or("?", String::as_str);
        for (hood, texture) in hoods.iter().zip(&self.textures) {
            ui.horizontal(|ui| {
                ui.image((texture.id(), egui::vec2(96.0, 96.0)))
                    .on_hover_text(format!(
                        "the slice through {} along {} (right) and {} (up), half-width |x0|",
                        hood.label,
                        along(axes.0),
                        along(axes.1)
                    ));
                ui.label(describe(hood));
            });
        }
    }
}

/// A neighbourhood in words: its bound and its cells.
#[must_use]
pub fn describe(hood: &RnNeighbourhood) -> String {
    let bound = match &hood.through {
        Some(t) => format!("C < {:.6} (the value at {t})", hood.casimir_bound),
        None => "no critical value above: the slice bounds it".to_owned(),
    };
    let cut = if hood.cut {
        "; cut off by the slice"
    } else {
        ""
    };
    format!(
        "{}: {bound}; {} of {} cells of its slice{cut}",
        hood.label,
        hood.count(),
        hood.on_level()
    )
}

/// The neighbourhood's cells as RGBA texels, row by row (module docs).
#[must_use]
pub fn pixels(hood: &RnNeighbourhood) -> Vec<[u8; 4]> {
    let code = (hood.index + 1).min(6);
    let [r, g, b] = crate::cloud::fate_map::FATE_COLORS[code].map(|c| (c * 255.0) as u8);
    let own = hood.seed;
    hood.points
        .iter()
        .zip(&hood.cells)
        .enumerate()
        .map(|(c, (p, certified))| match (p, certified) {
            _ if Some(c) == own => [30, 30, 30, 255],
            (None, _) => [0, 0, 0, 0],
            (Some(_), true) => [r, g, b, 255],
            (Some(_), false) => [215, 215, 215, 255],
        })
        .collect()
}
