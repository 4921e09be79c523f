//! The curves of a sweep: each fate's fraction of the starts against the
//! parameter, stacked (so every value's column fills 0 to 1), each fate in
//! its colour, with the share of the level Theorem 3.4 certifies for that
//! attractor drawn as a darker, hatched band at the bottom of its layer.
//! Shared by `casimir sweep --out` (rendered headless).

use casimir_core::sweep::Row;
use egui_plot::{Legend, Line, Plot, PlotPoints, Polygon};

/// The colour of a fate: the three axes in red, green and blue (the `+` end
/// light, the `−` end dark), the cycle violet, `none` grey, `error` black;
/// a matched attractor `A<k>` of a preset's sweep the axes' six colours in
/// turn (A1 light red, A2 light green, A3 light blue, A4 dark red, …),
/// `other` amber, `off` light grey.
#[must_use]
pub fn fate_colour(label: &str) -> egui::Color32 {
    if let Some(k) = label
        .strip_prefix('A')
        .and_then(|k| k.parse::<usize>().ok())
    {
        const TURN: [&str; 6] = ["+1", "+2", "+3", "-1", "-2", "-3"];
        return fate_colour(TURN[k.saturating_sub(1) % 6]);
    }
    match label {
        "other" => return egui::Color32::from_rgb(220, 160, 40),
        "off" => return egui::Color32::from_gray(215),
        _ => {}
    }
    let dark = label.starts_with('-');
    match (label.trim_start_matches(['+', '-']), dark) {
        ("1", false) => egui::Color32::from_rgb(230, 110, 80),
        ("1", true) => egui::Color32::from_rgb(170, 50, 30),
        ("2", false) => egui::Color32::from_rgb(110, 190, 100),
        ("2", true) => egui::Color32::from_rgb(40, 120, 50),
        ("3", false) => egui::Color32::from_rgb(100, 150, 230),
        ("3", true) => egui::Color32::from_rgb(40, 70, 170),
        ("cycle", _) => egui::Color32::from_rgb(150, 80, 180),
        ("none", _) => egui::Color32::from_gray(170),
        _ => egui::Color32::from_gray(30),
    }
}

/// The fates of `rows` in the order they are stacked (label order).
fn fates(rows: &[Row]) -> Vec<String> {
    let mut out: Vec<String> = rows.iter().map(|r| r.fate.clone()).collect();
    out.sort();
    out.dedup();
    out
}

/// Draws the stacked curves of `rows` (one sweep, `name` its parameter)
/// filling `size` (in points); returns the parameter's value where the plot
/// was clicked, if it was.
pub fn show(
    ui: &mut egui::Ui,
    rows: &[Row],
    name: &str,
    size: egui::Vec2,
    title: &str,
) -> Option<f64> {
    let mut values: Vec<(usize, f64)> = rows.iter().map(|r| (r.index, r.value)).collect();
    values.sort_by_key(|v| v.0);
    values.dedup_by_key(|v| v.0);
    let fates = fates(rows);
    let share = |index: usize, fate: &str, certified: bool| {
        rows.iter()
            .find(|r| r.index == index && r.fate == fate)
            .map_or(0.0, |r| {
                if certified {
                    r.certified.min(r.fraction)
                } else {
                    r.fraction
                }
            })
    };
    ui.vertical(|ui| {
        ui.strong(title);
        let shown = Plot::new("sweep-curves")
            .width(size.x)
            .height(size.y - 20.0)
            .allow_scroll(false)
            .include_y(0.0)
            .include_y(1.0)
            .x_axis_label(name.to_owned())
            .y_axis_label("fraction of the starts")
            .legend(Legend::default().position(egui_plot::Corner::RightTop))
            .show(ui, |p| {
                let mut base: Vec<f64> = vec![0.0; values.len()];
                for fate in &fates {
                    let colour = fate_colour(fate);
                    let top: Vec<f64> = values
                        .iter()
                        .zip(&base)
                        .map(|(&(i, _), b)| b + share(i, fate, false))
                        .collect();
                    let certified_top: Vec<f64> = values
                        .iter()
                        .zip(&base)
                        .map(|(&(i, _), b)| b + share(i, fate, true))
                        .collect();
                    // One trapezoid per interval: egui fills convex shapes only.
                    let band = |p: &mut egui_plot::PlotUi<'_>,
                                upper: &[f64],
                                label: &str,
                                fill: egui::Color32| {
                        for (k, w) in values.windows(2).enumerate() {
                            let (x0, x1) = (w[0].1, w[1].1);
                            let quad = vec![
                                [x0, base[k]],
                                [x1, base[k + 1]],
                                [x1, upper[k + 1]],
                                [x0, upper[k]],
                            ];
                            p.polygon(
                                Polygon::new(label.to_owned(), PlotPoints::from(quad))
                                    .fill_color(fill)
                                    .stroke(egui::Stroke::new(0.5, fill)),
                            );
                        }
                    };
                    band(p, &top, fate, colour.gamma_multiply(0.8));
                    if certified_top.iter().zip(&base).any(|(t, b)| t > b) {
                        let dark = colour.gamma_multiply(0.45);
                        band(p, &certified_top, &format!("{fate} certified"), dark);
                        // Hatching: light diagonal strokes across the band.
                        for (k, w) in values.windows(2).enumerate() {
                            let (x0, x1) = (w[0].1, w[1].1);
                            let (b0, t0) = (base[k], certified_top[k]);
                            if t0 <= b0 {
                                continue;
                            }
                            for s in 0..3 {
                                let f = f64::from(s) / 3.0;
                                let from = [x0 + f * (x1 - x0), b0];
                                let to = [(from[0] + 0.3 * (x1 - x0)).min(x1), t0];
                                p.line(
                                    Line::new(
                                        format!("{fate} certified"),
                                        PlotPoints::from(vec![from, to]),
                                    )
                                    .color(colour)
                                    .width(0.8),
                                );
                            }
                        }
                    }
                    base = top;
                }
            });
        let clicked = shown.response.clicked();
        let at = shown.response.interact_pointer_pos();
        at.filter(|_| clicked)
            .map(|pos| shown.transform.value_from_position(pos).x)
    })
    .inner
}

#[cfg(test)]
mod tests {
    use super::fate_colour;

    #[test]
    fn matched_attractors_get_distinct_colours() {
        let names = ["A1", "A2", "A3", "A4", "A5", "A6", "other", "off", "none"];
        let colours: std::collections::BTreeSet<[u8; 4]> =
            names.iter().map(|n| fate_colour(n).to_array()).collect();
        assert_eq!(colours.len(), names.len(), "each its own colour");
        assert_eq!(fate_colour("A1"), fate_colour("+1"));
        assert_eq!(fate_colour("A7"), fate_colour("A1"), "in turn after six");
    }
}
