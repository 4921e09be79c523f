//! The Case III Hessian window: the paper's printed Hessian of `L₃` at
//! `x_e = (M₀, 0, 0)` beside the one measured by central differences and the
//! corrected diagonal, entry by entry.
//!
//! §4 prints `δ²L₃(x_e) = diag(8M₀², 1/I₂ − 1/I₁, 1/I₃ − 1/I₁)`; the measured
//! (1,1) entry is `2M₀²` (`casimir check` reports it as an erratum). The table
//! is computed for the run's inertias and `M₀` when the run is Case III, and
//! for the paper's (`I = (4, 1.5, 1)`, `M₀ = 0.6`) otherwise. Marked cells:
//! red where the printed entry is off the measurement, green where it agrees.

use casimir_core::Case;
use casimir_core::checks::{CaseIiiHessian, case_iii_hessian};
use egui::{Color32, RichText};

/// The paper's body for the table when the run is not Case III.
const PAPER: ([f64; 3], f64) = ([4.0, 1.5, 1.0], 0.6);

/// The table for a run's setting: its own inertias and `M₀` in Case III, the
/// paper's otherwise (`true` in the second place says the run's own).
#[must_use]
pub fn table_for(setting: &casimir_core::Setting) -> Option<(CaseIiiHessian, bool)> {
    let lyapunov = |rb: &casimir_core::RigidBody, x: &[f64; 3], h: f64| rb.lyapunov(x, h);
    match setting.case {
        Case::III { m0 } => case_iii_hessian(&lyapunov, setting.inertia, m0).map(|t| (t, true)),
        _ => case_iii_hessian(&lyapunov, PAPER.0, PAPER.1).map(|t| (t, false)),
    }
}

/// Relative agreement of two entries, as the cell colours use it.
fn agrees(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-6 * a.abs().max(b.abs()).max(1e-12)
}

/// Draws the window's content for `setting`; `other` names the system
/// shown where it is no rigid body (the paper's body is shown then).
pub fn show(ui: &mut egui::Ui, setting: &casimir_core::Setting, other: Option<&str>) {
    let Some((t, own)) = table_for(setting) else {
        ui.label("The Case III body could not be made for these inertias.");
        return;
    };
    let [i1, i2, i3] = if own { setting.inertia } else { PAPER.0 };
    ui.label(format!(
        "L₃ at x_e = (M₀, 0, 0), M₀ = {}, I = ({i1}, {i2}, {i3}){}",
        t.m0,
        match (own, other) {
            (true, _) => String::new(),
            (false, Some(name)) => format!(" — the paper's body (the system shown is {name})"),
            (false, None) => " — the paper's body (the run is not Case III)".to_owned(),
        }
    ));
    let red = Color32::from_rgb(200, 40, 40);
    let green = Color32::from_rgb(20, 140, 70);
    egui::Grid::new("case iii hessian")
        .num_columns(4)
        .spacing([18.0, 4.0])
        .striped(true)
        .show(ui, |ui| {
            ui.label(RichText::new("entry").strong());
            ui.label(RichText::new("as printed (§4)").strong())
                .on_hover_text("diag(8M₀², 1/I₂ − 1/I₁, 1/I₃ − 1/I₁)");
            ui.label(RichText::new("measured").strong())
                .on_hover_text("Richardson-extrapolated central differences of L₃ at x_e");
            ui.label(RichText::new("corrected").strong())
                .on_hover_text("diag(2M₀², 1/I₂ − 1/I₁, 1/I₃ − 1/I₁)");
            ui.end_row();
            let printed_formula = ["8M₀²", "1/I₂ − 1/I₁", "1/I₃ − 1/I₁"];
            let corrected_formula = ["2M₀²", "1/I₂ − 1/I₁", "1/I₃ − 1/I₁"];
            for i in 0..3 {
                let m = t.measured[i][i];
                ui.label(format!("({}, {})", i + 1, i + 1));
                let p = t.printed[i];
                ui.label(
                    RichText::new(format!("{} = {p:.6}", printed_formula[i]))
                        .color(if agrees(p, m) { green } else { red }),
                );
                ui.label(RichText::new(format!("{m:.6}")).monospace());
                let c = t.corrected[i];
                ui.label(
                    RichText::new(format!("{} = {c:.6}", corrected_formula[i]))
                        .color(if agrees(c, m) { green } else { red }),
                );
                ui.end_row();
            }
            let off = (0..3)
                .flat_map(|i| (0..3).filter(move |&j| j != i).map(move |j| (i, j)))
                .map(|(i, j)| t.measured[i][j].abs())
                .fold(0.0_f64, f64::max);
            ui.label("off-diagonal");
            ui.label("0");
            ui.label(RichText::new(format!("max |·| = {off:.1e}")).monospace());
            ui.label("0");
            ui.end_row();
        });
    let ratio = t.printed[0] / t.measured[0][0];
    ui.label(format!(
        "The printed (1,1) entry is {ratio:.3}× the measured one; the corrected Hessian matches to {:.1e} and is {}positive definite (|δL₃(x_e)| = {:.1e}), so x_e is still a strict minimum of L₃ on the level and the paper's conclusion stands.",
        t.error(t.corrected),
        if t.positive_definite() { "" } else { "NOT " },
        t.gradient,
    ));
    ui.label(RichText::new("The same comparison is a line of `casimir check`.").small());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_shows_the_printed_entry_four_times_the_measured_one() {
        let (t, own) = table_for(&casimir_core::Setting::paper()).expect("the paper's body");
        assert!(
            !own,
            "the paper's Case I setting shows the paper's Case III body"
        );
        assert!(
            (t.measured[0][0] - 0.72).abs() < 1e-6,
            "{}",
            t.measured[0][0]
        );
        assert!((t.printed[0] / t.measured[0][0] - 4.0).abs() < 1e-6);
        assert!(t.error(t.corrected) < 1e-6 && t.positive_definite());
        assert!(
            !agrees(t.printed[0], t.measured[0][0]) && agrees(t.corrected[0], t.measured[0][0])
        );
    }

    #[test]
    fn a_case_iii_run_gets_its_own_m0_and_inertias() {
        let mut setting = casimir_core::Setting::paper();
        setting.case = Case::III { m0: 0.3 };
        setting.inertia = [5.0, 2.0, 1.0];
        let (t, own) = table_for(&setting).expect("a Case III body");
        assert!(own);
        assert!(
            (t.measured[0][0] - 2.0 * 0.09).abs() < 1e-6,
            "{}",
            t.measured[0][0]
        );
        assert!(
            (t.measured[1][1] - (0.5 - 0.2)).abs() < 1e-6,
            "{}",
            t.measured[1][1]
        );
        assert!(
            (t.measured[2][2] - (1.0 - 0.2)).abs() < 1e-6,
            "{}",
            t.measured[2][2]
        );
    }
}
