//! The work–precision diagram: error at `t_end` against RHS evaluations, on
//! log–log axes, one line per method (the points of
//! [`casimir_core::precision`]). Shared by `casimir precision --out` and the
//! panel's "Integrators" section.

use casimir_core::Method;
use casimir_core::precision::Point;
use egui_plot::{Legend, Line, MarkerShape, Plot, PlotPoints, Points, log_grid_spacer};

/// The colour of a method's line.
fn color(name: &str) -> egui::Color32 {
    match name {
        "rk4" => egui::Color32::from_rgb(200, 70, 50),
        "midpoint" => egui::Color32::from_rgb(150, 120, 30),
        "gauss4" => egui::Color32::from_rgb(60, 150, 75),
        "dp54" => egui::Color32::from_rgb(50, 90, 200),
        "discrete-gradient" => egui::Color32::from_rgb(20, 160, 170),
        _ => egui::Color32::from_rgb(140, 50, 160),
    }
}

/// Errors at the round-off floor are drawn at 1e-17 rather than dropped.
const FLOOR: f64 = 1e-17;

/// Draws the diagram of `points` filling `size` (in points).
pub fn show(ui: &mut egui::Ui, points: &[Point], size: egui::Vec2, title: &str) {
    ui.vertical(|ui| {
        ui.strong(title);
        Plot::new("work-precision")
            .width(size.x)
            .height(size.y - 20.0)
            .allow_scroll(false)
            .x_grid_spacer(log_grid_spacer(10))
            .y_grid_spacer(log_grid_spacer(10))
            .x_axis_label("RHS evaluations")
            .y_axis_label("error at t_end")
            .x_axis_formatter(|mark, _| format!("1e{:.0}", mark.value))
            .y_axis_formatter(|mark, _| format!("1e{:.0}", mark.value))
            .legend(Legend::default().position(egui_plot::Corner::RightTop))
            .show(ui, |p| {
                for name in Method::INTEGRATORS {
                    let pts: Vec<[f64; 2]> = points
                        .iter()
                        .filter(|q| q.method.name() == name && q.rhs_evals > 0)
                        .map(|q| [(q.rhs_evals as f64).log10(), q.error.max(FLOOR).log10()])
                        .collect();
                    if pts.is_empty() {
                        continue;
                    }
                    p.line(
                        Line::new(name, PlotPoints::from(pts.clone()))
                            .color(color(name))
                            .width(2.0),
                    );
                    p.points(
                        Points::new(name, PlotPoints::from(pts))
                            .shape(MarkerShape::Circle)
                            .radius(3.0)
                            .color(color(name)),
                    );
                }
            });
    });
}
