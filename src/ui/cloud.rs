//! The panel's "Cloud" section: the request (N, seeding, colouring, path)
//! and what the cloud has done — the path that runs it, the fraction settled
//! and per fate, the median settling time, and the settled fraction against t;
//! and the fate map's status, with Theorem 3.4's certified neighbourhoods
//! beside the basins the map measured.

use casimir_core::cloud::Seeding;
use egui::RichText;
use egui_plot::{Line, Plot};

use crate::cloud::{
    Cloud, CloudColoring, CloudPath, CloudRequest, DEFAULT_CLOUD, DeviceChoice, MAX_CLOUD,
};

/// Draws the section; returns the edited request if the user changed it.
pub fn show(
    ui: &mut egui::Ui,
    request: &CloudRequest,
    cloud: Option<&Cloud>,
    error: Option<&str>,
) -> Option<CloudRequest> {
    ui.separator();
    ui.strong("Cloud: many starts at once");
    let mut r = *request;
    let mut on = r.n > 0;
    if ui
        .checkbox(&mut on, "show a cloud of particles")
        .on_hover_text("N trajectories advanced with the run's clock: asymptotic stability is a property of neighbourhoods")
        .changed()
    {
        r.n = if on { DEFAULT_CLOUD } else { 0 };
    }
    if r.n > 0 {
        ui.horizontal(|ui| {
            let hint =
                "the number of particles (the CPU path caps it to keep a frame within budget)";
            let label = ui.label("N").on_hover_text(hint);
            let mut n = r.n as f64;
            if ui
                .add(
                    egui::DragValue::new(&mut n)
                        .speed(100.0)
                        .range(1.0..=MAX_CLOUD as f64)
                        .max_decimals(0),
                )
                .labelled_by(label.id)
                .on_hover_text(hint)
                .changed()
            {
                r.n = n as usize;
            }
        });
        ui.horizontal(|ui| {
            ui.label("start");
            let mut ball = matches!(r.seeding, Seeding::Ball { .. });
            ui.radio_value(&mut ball, false, "whole level")
                .on_hover_text("the Fibonacci lattice on H = h, as casimir fate");
            ui.radio_value(&mut ball, true, "ball around x₀")
                .on_hover_text("a ball of radius r·|x₀| around x₀, pushed radially onto H = h");
            r.seeding = match (ball, r.seeding) {
                (true, Seeding::Ball { radius }) => Seeding::Ball { radius },
                (true, Seeding::Level) => Seeding::Ball { radius: 0.1 },
                (false, _) => Seeding::Level,
            };
        });
        if let Seeding::Ball { radius } = &mut r.seeding {
            ui.horizontal(|ui| {
                let hint = "the ball's radius r as a fraction of |x₀|";
                ui.add(egui::Slider::new(radius, 0.01..=1.0).show_value(false))
                    .on_hover_text(hint);
                ui.add(egui::DragValue::new(radius).speed(0.005).range(0.01..=1.0))
                    .on_hover_text(hint);
                ui.label("r / |x₀|").on_hover_text(hint);
            });
        }
        ui.horizontal(|ui| {
            ui.label("colour");
            for c in CloudColoring::ALL {
                let (text, hint) = match c {
                    CloudColoring::Fate => (
                        "fate",
                        "by the axis end (or cycle) each particle settles on; grey until it does",
                    ),
                    CloudColoring::Casimir => (
                        "C₀",
                        "by C₀ = ½|x|² now: the momentum sphere each particle is on",
                    ),
                    CloudColoring::Start => (
                        "start",
                        "by where each particle began: shows how the level mixes",
                    ),
                };
                ui.radio_value(&mut r.coloring, c, text).on_hover_text(hint);
            }
        });
        ui.horizontal(|ui| {
            ui.label("path");
            ui.radio_value(&mut r.device, DeviceChoice::Auto, "GPU if it computes")
                .on_hover_text("a WGSL compute shader in f32 where the adapter has compute shaders (not WebGL2), else the CPU");
            ui.radio_value(&mut r.device, DeviceChoice::Cpu, "CPU")
                .on_hover_text("the core's f64 RK4 ensemble, on threads natively");
        });
    }
    if let Some(e) = error {
        ui.label(RichText::new(format!("! {e}")).color(egui::Color32::from_rgb(190, 30, 30)));
    }
    if let Some(cloud) = cloud {
        status(ui, cloud);
        if cloud.request.coloring == CloudColoring::Fate && !cloud.is_custom() {
            fate_legend(ui);
        }
    }
    (r != *request).then_some(r)
}

fn status(ui: &mut egui::Ui, cloud: &Cloud) {
    let path = match cloud.path {
        CloudPath::Gpu if cloud.is_custom() => {
            "GPU (WGSL compiled from the formulas, f32, back on the level every step); settled: within 10⁻³ of a stable equilibrium"
        }
        _ if cloud.is_custom() => "CPU (RK4, f64); settled: within 10⁻³ of a stable equilibrium",
        CloudPath::Gpu => "GPU (WGSL compute, f32, H rescaled every step)",
        CloudPath::Cpu => "CPU (RK4 ensemble, f64)",
    };
    ui.label(RichText::new(format!("{} particles on the {path}", cloud.len())).small());
    if let Some(why) = &cloud.gpu_refused {
        ui.label(
            RichText::new(format!("on the CPU: {why}"))
                .small()
                .color(egui::Color32::from_rgb(170, 100, 0)),
        );
    }
    if let Some(asked) = cloud.capped_from {
        ui.label(
            RichText::new(format!(
                "capped from {asked}: one sample of the whole cloud must fit in {:.0} ms here",
                1000.0 * crate::cloud::CPU_SAMPLE_BUDGET_S
            ))
            .small()
            .color(egui::Color32::from_rgb(170, 100, 0)),
        );
    }
    let stats = &cloud.stats;
    let mut line = format!(
        "t = {:.1}: settled {:.1} %",
        cloud.stats_t,
        100.0 * stats.settled()
    );
    for (label, f) in cloud.fractions() {
        line.push_str(&format!(",  {label}: {:.1} %", 100.0 * f));
    }
    ui.label(RichText::new(line).small());
    if let Some(m) = stats.median_t_settle {
        ui.label(RichText::new(format!("median t_settle {m:.1}")).small());
    }
    Plot::new("settled fraction")
        .height(90.0)
        .allow_scroll(false)
        .allow_drag(false)
        .include_y(0.0)
        .include_y(1.0)
        .x_axis_label("t")
        .y_axis_label("settled")
        .show(ui, |p| {
            p.line(
                Line::new("settled", cloud.history.clone())
                    .color(egui::Color32::from_rgb(20, 130, 120)),
            );
        });
}

/// The colours of the fates (those of the cloud and the fate map).
pub fn fate_legend(ui: &mut egui::Ui) {
    let to = |c: [f32; 3]| {
        egui::Color32::from_rgb(
            (c[0] * 255.0) as u8,
            (c[1] * 255.0) as u8,
            (c[2] * 255.0) as u8,
        )
    };
    ui.horizontal_wrapped(|ui| {
        for (code, color) in crate::cloud::fate_map::FATE_COLORS.iter().enumerate() {
            ui.label(RichText::new("●").color(to(*color)));
            ui.label(RichText::new(crate::cloud::fate_label(code)).small());
        }
    });
}

/// The fate map's progress, summary, Theorem 3.4's certified neighbourhoods
/// (one line each), legend and export button; whether that was clicked.
pub fn fate_map_status(ui: &mut egui::Ui, job: &crate::cloud::fate_map::FateMapJob) -> bool {
    if let Some(((rows, cols), (done, total))) = job.progress() {
        let text = match job.gpu_progress() {
            Some((s, of)) => format!(
                "fate map {rows}×{cols}: {total} starts on the GPU, t = {:.0} of {:.0}",
                s as f64 * casimir_core::fate::SAMPLE_DT,
                of as f64 * casimir_core::fate::SAMPLE_DT
            ),
            None => format!("fate map {rows}×{cols}: {done} / {total} starts"),
        };
        ui.label(RichText::new(text).small());
    }
    if let Some(e) = &job.gpu_error {
        ui.label(RichText::new(format!("fate map on the CPU: {e}")).small());
    }
    if let Some(why) = &job.stopped {
        ui.label(RichText::new(format!("fate map {why}")).small());
    }
    if let Some(summary) = &job.summary {
        let counts: Vec<String> = summary
            .counts
            .iter()
            .map(|(l, n)| format!("{l} {n}"))
            .collect();
        ui.label(RichText::new(format!("fates: {}", counts.join(", "))).small());
    }
    for line in job.certified_lines() {
        ui.label(RichText::new(format!("Theorem 3.4 {line}")).small())
            .on_hover_text("the component of {L < c} about this equilibrium on the level, with c the first critical value it meets (here the point named): dL/dt ≤ 0 and LaSalle prove that every start in it ends at the equilibrium; outlined in warm white on the map. Its basin, measured by the map, is larger");
    }
    fate_legend(ui);
    job.done.is_some()
        && ui
            .button("Export the fate map (CSV)")
            .on_hover_text("i,j,x1,x2,x3,fate,t_settle of the finest level done, row i and column j of its (θ, φ) grid: the columns of casimir fate --grid")
            .clicked()
}
