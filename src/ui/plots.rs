//! Live plots of the run: `C(t)`, `L(t)`, `|H − H₀|/H₀` (log scale) and `x(t)`.
//!
//! The drift is plotted as `log₁₀` with a logarithmic grid, floored at 1e-17 so
//! that an exactly conserved `H` (Gauss methods) shows as a flat line at the floor.

use egui_plot::{Legend, Line, Plot, PlotPoints, log_grid_spacer};

use crate::run::Run;

/// Draws the four plots in a row.
pub fn show(ui: &mut egui::Ui, run: &Run) {
    let h = &run.history;
    let height = ui.available_height() - 6.0;
    let width = (ui.available_width() - 24.0) / 4.0;
    ui.horizontal(|ui| {
        let series = |values: &[f64]| -> PlotPoints<'static> {
            h.t.iter().zip(values).map(|(t, v)| [*t, *v]).collect()
        };
        plot(ui, "C(t)", width, height, |p| {
            p.line(Line::new("C", series(&h.c)).color(egui::Color32::from_rgb(40, 90, 200)));
        });
        plot(ui, "L(t)  (Lyapunov)", width, height, |p| {
            p.line(Line::new("L", series(&h.l)).color(egui::Color32::from_rgb(200, 110, 20)));
        });
        let drift: Vec<f64> = h.drift.iter().map(|d| d.max(1e-17).log10()).collect();
        Plot::new("|H − H₀|/H₀")
            .width(width)
            .height(height)
            .allow_scroll(false)
            .y_grid_spacer(log_grid_spacer(10))
            .y_axis_formatter(|mark, _| format!("1e{:.0}", mark.value))
            .legend(Legend::default())
            .show(ui, |p| {
                p.line(
                    Line::new("|H − H₀|/H₀", series(&drift))
                        .color(egui::Color32::from_rgb(150, 40, 120)),
                );
            });
        plot(ui, "x(t)", width, height, |p| {
            let colors = [
                egui::Color32::from_rgb(190, 60, 60),
                egui::Color32::from_rgb(60, 150, 75),
                egui::Color32::from_rgb(60, 85, 200),
            ];
            for (i, name) in ["x₁", "x₂", "x₃"].iter().enumerate() {
                let pts: PlotPoints<'static> =
                    h.t.iter().zip(&h.x).map(|(t, x)| [*t, x[i]]).collect();
                p.line(Line::new(*name, pts).color(colors[i]));
            }
        });
    });
}

fn plot(
    ui: &mut egui::Ui,
    id: &str,
    width: f32,
    height: f32,
    content: impl FnOnce(&mut egui_plot::PlotUi<'_>),
) {
    Plot::new(id)
        .width(width)
        .height(height)
        .allow_scroll(false)
        .legend(Legend::default())
        .show(ui, content);
}
