//! `--integrator dg` on the command line: the two runs (Case I from
//! the paper's start at dt = 5, the heavy top at dt = 0.5) keep `H` and the
//! kept `|Γ|²` to 1e-13 in every row, `C` never rises by more than rounding,
//! and each ends where the paper says; `precision` measures the method.

use super::*;

/// `C(next) ≤ C(row) + 8ε|C(row)|` down the rows, for column `c`.
fn c_never_rises(rows: &[Vec<f64>], c: usize) -> Result<(), String> {
    for pair in rows.windows(2) {
        let (a, b) = (pair[0][c], pair[1][c]);
        if b > a + 8.0 * f64::EPSILON * a.abs() {
            return Err(format!("C rises from {a} to {b} at t = {}", pair[1][0]));
        }
    }
    Ok(())
}

#[test]
fn case_i_at_dt_5_ends_on_the_minor_axis_with_h_kept_in_every_row() {
    let out = casimir(&[
        "simulate",
        "--integrator",
        "dg",
        "--dt",
        "5",
        "--t-end",
        "2000",
        "--every",
        "5",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = rows(&out);
    assert_eq!(rows.len(), 401);
    let h0 = rows[0][4];
    for row in &rows {
        let drift = (row[4] - h0).abs() / h0;
        assert!(drift <= 1e-13, "t = {}: |H − H₀|/H₀ = {drift:e}", row[0]);
    }
    c_never_rises(&rows, 6).unwrap();
    let last = rows.last().unwrap();
    let limit = (2.0 * 1.0 * h0).sqrt();
    assert!(
        last[1].abs() < 1e-12 && last[2].abs() < 1e-12 && (last[3].abs() - limit).abs() < 1e-12,
        "ends at {last:?}, not (0, 0, ±{limit})"
    );
}

#[test]
fn the_check_fails_on_a_rising_c_and_a_drifting_h() {
    let rising = vec![vec![0.0, 1.0, 1.0], vec![1.0, 1.0, 1.0 + 1e-12]];
    assert!(c_never_rises(&rising, 2).is_err());
    // RK4 at the same step leaves the level.
    let out = casimir(&[
        "simulate",
        "--integrator",
        "rk4",
        "--dt",
        "5",
        "--t-end",
        "2000",
        "--every",
        "5",
    ]);
    let rows = rows(&out);
    let h0 = rows[0][4];
    let worst = rows
        .iter()
        .map(|r| (r[4] - h0).abs() / h0)
        .fold(0.0, f64::max);
    assert!(worst > 1e-5, "RK4 at dt = 5 kept H to {worst:e}");
}

#[test]
fn the_heavy_top_at_dt_half_keeps_h_and_gamma_and_ends_at_a_staude_rotation() {
    let out = casimir(&[
        "simulate",
        "--preset",
        "heavy-top",
        "--integrator",
        "dg",
        "--dt",
        "0.5",
        "--t-end",
        "300",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let header = String::from_utf8_lossy(&out.stdout)
        .lines()
        .next()
        .unwrap()
        .to_owned();
    assert_eq!(header, "t,m1,m2,m3,g1,g2,g3,H,C,K1");
    let rows = rows(&out);
    let (h0, k0) = (rows[0][7], rows[0][9]);
    for row in &rows {
        assert!(
            (row[7] - h0).abs() / h0 <= 1e-13,
            "H at t = {}: {}",
            row[0],
            row[7]
        );
        assert!(
            (row[9] - k0).abs() <= 1e-13,
            "|Γ|² at t = {}: {}",
            row[0],
            row[9]
        );
    }
    c_never_rises(&rows, 8).unwrap();
    // A Staude rotation: an equilibrium of the reduced equations (Ω ∥ Γ).
    let top = casimir_core::poisson::presets::PoissonPreset::named("heavy-top")
        .unwrap()
        .spec()
        .compile(1.0)
        .unwrap();
    let end = &rows.last().unwrap()[1..7];
    let speed: f64 = top.field(end).iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!(speed < 1e-8, "|ẋ| = {speed:e} at the end {end:?}");
    let omega = top.grad_energy(end);
    let g = &end[3..6];
    let cross = [
        omega[1] * g[2] - omega[2] * g[1],
        omega[2] * g[0] - omega[0] * g[2],
        omega[0] * g[1] - omega[1] * g[0],
    ];
    let along: f64 = cross.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!(
        along < 1e-8,
        "Ω × Γ = {cross:?}: not a rotation about the vertical"
    );
}

#[test]
fn precision_measures_the_discrete_gradient_method() {
    let out = casimir(&["precision", "--t-end", "20"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let rows: Vec<&str> = text
        .lines()
        .filter(|l| l.contains("discrete-gradient"))
        .collect();
    assert_eq!(rows.len(), 7, "{text}");
}
