//! The command line: `simulate` output, `check`, and clear failures on bad input.

use std::process::Command;

fn casimir(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_casimir"))
        .args(args)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("the binary runs")
}

#[test]
fn simulate_prints_the_paper_setting() {
    let out = casimir(&["simulate", "--samples", "0,1,10,200", "--t-end", "200"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,x1,x2,x3,H,C0,C,L,q0,q1,q2,q3"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 4);
    assert_eq!(rows[0][..4], [0.0, -0.1, 0.2, 0.175]);
    let h0 = rows[0][4];
    for row in &rows {
        assert_eq!(row.len(), 12);
        assert!((row[4] - h0).abs() / h0 < 1e-11, "H drifts: {row:?}");
        let q = (row[8] * row[8] + row[9] * row[9] + row[10] * row[10] + row[11] * row[11]).sqrt();
        assert!((q - 1.0).abs() < 1e-12);
    }
    // C₀ decreases towards I₃h: x tends to (0, 0, √(2 I₃ h)).
    let last = &rows[3];
    assert!(last[5] < rows[0][5]);
    assert!((last[3] - (2.0 * h0).sqrt()).abs() < 1e-2);
}

#[test]
fn simulate_json_and_every() {
    let out = casimir(&[
        "simulate",
        "--case",
        "II",
        "--x0=0.5,0.1,-0.08",
        "--integrator",
        "gauss4",
        "--dt",
        "0.05",
        "--t-end",
        "2",
        "--every",
        "0.5",
        "--format",
        "json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.starts_with("{\"case\":\"II\""));
    assert_eq!(text.matches("\"t\":").count(), 5);
}

fn assert_usage_error(args: &[&str], flag: &str) {
    let out = casimir(args);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: not one line: {err}"
    );
    assert!(
        err.contains(flag),
        "{args:?}: message does not name {flag}: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bad_values_exit_2_naming_the_flag() {
    assert_usage_error(&["simulate", "--inertia", "4,-1,1"], "--inertia");
    assert_usage_error(&["simulate", "--inertia", "4,nan,1"], "--inertia");
    assert_usage_error(&["simulate", "--x0=1,2"], "--x0");
    assert_usage_error(&["simulate", "--t-end", "-1"], "--t-end");
    assert_usage_error(&["simulate", "--case", "IV"], "--case");
    assert_usage_error(&["simulate", "--case", "III"], "--m0");
    assert_usage_error(&["simulate", "--integrator", "euler"], "--integrator");
    assert_usage_error(&["simulate", "--dt", "0"], "--dt");
    assert_usage_error(&["simulate", "--gain", "inf"], "--gain");
    assert_usage_error(&["simulate", "--samples", "1,x"], "--samples");
    assert_usage_error(&["screenshot", "--out", "x.png", "--size", "10x"], "--size");
}

#[test]
fn inertia_warnings() {
    let out = casimir(&["simulate", "--inertia", "2,2,1", "--t-end", "1"]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("degenerate"));
    let out = casimir(&["simulate", "--inertia", "1,1.5,4", "--t-end", "1"]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("order"));
}

#[test]
fn check_passes() {
    let out = casimir(&["check"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("PASS") && !text.contains("FAIL "), "{text}");
}

#[test]
fn viewer_without_display_says_so() {
    let out = casimir(&[]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no display") && err.contains("screenshot") && err.contains("web.sh"),
        "{err}"
    );
}
