//! Live plots of the run: `C(t)`, `L(t)`, the distance `|x − x_h|` to the
//! predicted limit, `|H − H₀|/H₀` and `x(t)`.
//!
//! Every plot labels its time axis (in the model's time units) and shows the
//! value under the pointer. The distance and the drift span decades, so they
//! are plotted as `log₁₀` on a logarithmic grid; the drift is floored at 1e-17
//! so that an exactly conserved `H` (Gauss methods) shows as a flat line at the
//! floor. Beside the measured distance, a dashed line of slope `σ` (the
//! linearised decay rate at the limit, `|x − x_h| ∝ e^{σt}`) is drawn through
//! the latest point, so the two can be compared by eye.
//!
//! A run on ℝⁿ ([`show_rn`]) gets `C(t)`, `L(t) = C − C(x_e)`, the drifts
//! `|H − H₀|/|H₀|` and `|K_j − K_j(0)|/|K_j(0)|` on one log plot, and its
//! coordinates.

use egui_plot::{HoverPosition, Legend, Line, LineStyle, Plot, PlotPoints, log_grid_spacer};

use crate::live::rn_run::RnRun;
use crate::live::run::Run;

const TIME: &str = "t (time units of the model)";

/// Draws the plots in a row.
pub fn show(ui: &mut egui::Ui, run: &Run) {
    let h = &run.history;
    // Narrow screens scroll the strip sideways rather than squeeze a plot
    // below 160 points.
    let height = ui.available_height() - 18.0;
    let width = ((ui.available_width() - 30.0) / 5.0).max(160.0);
    let series = |values: &[f64]| -> PlotPoints<'static> {
        h.t.iter().zip(values).map(|(t, v)| [*t, *v]).collect()
    };
    egui::ScrollArea::horizontal().show(ui, |ui| {
        ui.horizontal(|ui| {
            plot(ui, "C(t)", width, height, "C", |p| {
                p.line(Line::new("C", series(&h.c)).color(egui::Color32::from_rgb(40, 90, 200)));
            });
            plot(ui, "L(t)  (Lyapunov)", width, height, "L", |p| {
                p.line(Line::new("L", series(&h.l)).color(egui::Color32::from_rgb(200, 110, 20)));
            });
            let distance: Vec<[f64; 2]> =
                h.t.iter()
                    .zip(&h.distance)
                    .filter(|(_, d)| d.is_finite() && **d > 0.0)
                    .map(|(t, d)| [*t, d.log10()])
                    .collect();
            let sigma = run.predicted_rate().map(|r| r.sigma);
            log_plot(ui, "|x − x_h|", width, height, |p| {
                if let (Some(sigma), Some(&[t_last, y_last])) = (sigma, distance.last()) {
                    let t0 = h.t.first().copied().unwrap_or(0.0);
                    let line: PlotPoints<'static> = [t0, t_last]
                        .iter()
                        .map(|&t| [t, y_last + sigma * (t - t_last) / std::f64::consts::LN_10])
                        .collect();
                    p.line(
                        Line::new(format!("σ = {sigma:.4} (linearised)"), line)
                            .color(egui::Color32::from_gray(120))
                            .style(LineStyle::dashed_loose()),
                    );
                }
                p.line(
                    Line::new("|x − x_h|", PlotPoints::from(distance.clone()))
                        .color(egui::Color32::from_rgb(20, 130, 120)),
                );
            });
            let drift: Vec<f64> = h.drift.iter().map(|d| d.max(1e-17).log10()).collect();
            log_plot(ui, "|H − H₀|/H₀", width, height, |p| {
                p.line(
                    Line::new("|H − H₀|/H₀", series(&drift))
                        .color(egui::Color32::from_rgb(150, 40, 120)),
                );
            });
            plot(ui, "x(t)", width, height, "x", |p| {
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
        })
    });
}

/// Draws the plots of a run on ℝⁿ in a row.
pub fn show_rn(ui: &mut egui::Ui, run: &RnRun) {
    let samples = run.shown();
    let height = ui.available_height() - 18.0;
    let width = ((ui.available_width() - 30.0) / 4.0).max(160.0);
    let series =
        |value: &dyn Fn(&casimir_core::poisson_run::PoissonSample) -> f64| -> PlotPoints<'static> {
            samples.iter().map(|s| [s.t, value(s)]).collect()
        };
    let first = &run.samples[0];
    let palette = [
        egui::Color32::from_rgb(190, 60, 60),
        egui::Color32::from_rgb(60, 150, 75),
        egui::Color32::from_rgb(60, 85, 200),
        egui::Color32::from_rgb(200, 130, 20),
        egui::Color32::from_rgb(130, 60, 170),
        egui::Color32::from_rgb(20, 140, 150),
        egui::Color32::from_rgb(120, 120, 120),
        egui::Color32::from_rgb(170, 90, 120),
        egui::Color32::from_rgb(90, 110, 40),
    ];
    egui::ScrollArea::horizontal().show(ui, |ui| {
        ui.horizontal(|ui| {
            plot(ui, "rn C(t)", width, height, "C", |p| {
                p.line(
                    Line::new("C", series(&|s| s.c)).color(egui::Color32::from_rgb(40, 90, 200)),
                );
            });
            let e = run.nearest_stable().map(|(_, e)| e.casimir);
            plot(ui, "rn L(t)", width, height, "L", |p| match e {
                Some(ce) => p.line(
                    Line::new("L = C − C(x_e)", series(&|s| s.c - ce))
                        .color(egui::Color32::from_rgb(200, 110, 20)),
                ),
                // No point for L to measure against: say so where it would be.
                None => p.text(egui_plot::Text::new(
                    "no L",
                    egui_plot::PlotPoint::new(0.0, 0.0),
                    "no stable point: no L",
                )),
            });
            let drift = |a: f64, b: f64| ((b - a).abs() / a.abs().max(1e-300)).max(1e-17).log10();
            log_plot(ui, "rn drifts", width, height, |p| {
                p.line(
                    Line::new("|H − H₀|/|H₀|", series(&|s| drift(first.h, s.h)))
                        .color(egui::Color32::from_rgb(150, 40, 120)),
                );
                for j in 0..first.k.len() {
                    p.line(
                        Line::new(
                            format!("K{} drift", j + 1),
                            series(&|s| drift(first.k[j], s.k[j])),
                        )
                        .color(palette[(j + 2) % palette.len()]),
                    );
                }
            });
            plot(ui, "rn x(t)", width, height, "x", |p| {
                for (i, name) in run.system.names().iter().enumerate() {
                    p.line(
                        Line::new(name.as_str(), series(&|s| s.x[i]))
                            .color(palette[i % palette.len()]),
                    );
                }
            });
        })
    });
}

fn plot(
    ui: &mut egui::Ui,
    id: &str,
    width: f32,
    height: f32,
    y_label: &str,
    content: impl FnOnce(&mut egui_plot::PlotUi<'_>),
) {
    let y_name = y_label.to_owned();
    Plot::new(id)
        .width(width)
        .height(height)
        .allow_scroll(false)
        .legend(Legend::default())
        .x_axis_label(TIME)
        .label_formatter(move |pos| Some(hover(pos, &y_name, |y| y)))
        .show(ui, content);
}

/// A plot of `log₁₀` values on a logarithmic grid, labelled in powers of ten.
fn log_plot(
    ui: &mut egui::Ui,
    id: &str,
    width: f32,
    height: f32,
    content: impl FnOnce(&mut egui_plot::PlotUi<'_>),
) {
    let y_name = id.to_owned();
    Plot::new(id)
        .width(width)
        .height(height)
        .allow_scroll(false)
        .y_grid_spacer(log_grid_spacer(10))
        .y_axis_formatter(|mark, _| {
            // Whole decades as powers of ten; marks between them (a range
            // under a decade) by their value.
            if (mark.value - mark.value.round()).abs() < 1e-9 {
                format!("1e{:.0}", mark.value)
            } else {
                format!("{:.1e}", 10f64.powf(mark.value))
            }
        })
        .legend(Legend::default())
        .x_axis_label(TIME)
        .label_formatter(move |pos| Some(hover(pos, &y_name, |y| 10f64.powf(y))))
        .show(ui, content);
}

/// The hover label: the time and the value (through `value`, which undoes a
/// log scale), named by the nearest series or by the plot.
fn hover(pos: &HoverPosition<'_>, plot: &str, value: impl Fn(f64) -> f64) -> String {
    let (name, p) = match pos {
        HoverPosition::NearDataPoint {
            plot_name,
            position,
            ..
        } => (*plot_name, position),
        HoverPosition::Elsewhere { position } => (plot, position),
    };
    format!("t = {:.3}\n{name} = {:.4e}", p.x, value(p.y))
}
