//! The command line: `simulate` output, `check`, and clear failures on bad input.

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

mod commands;
mod discrete_gradient;
mod errors;
mod matrix;
mod poisson;
mod rn_doors;
mod rn_generated;
mod simulate;
mod sweep;
mod typed;

use std::process::Command;

fn casimir(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_casimir"))
        .args(args)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("the binary runs")
}

/// `casimir ARGS`, asserted to succeed (stderr in the message if not).
fn ok(args: &[&str]) -> std::process::Output {
    let out = casimir(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The state at `t` of the paper's setting, computed in-process with DP5(4) at
/// rtol 1e-13 (the CLI's default is 1e-12): the reference the CLI's rows are
/// compared with.
fn reference(t: f64) -> casimir_core::Vector<7> {
    let mut setting = casimir_core::Setting::paper();
    setting.method = casimir_core::Method::Dp54 {
        rtol: 1e-13,
        atol: 1e-15,
    };
    let mut sim = casimir_core::Simulation::new(setting).unwrap();
    sim.advance(t, usize::MAX, |_, _| {}).unwrap();
    sim.state()
}

/// A run that fails: exit 1, exactly one line on stderr (no statistics line),
/// naming what to change; no non-finite number on stdout.
fn assert_runtime_failure(args: &[&str], names: &str) {
    let out = casimir(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: not one line: {err}"
    );
    assert!(
        err.contains(names),
        "{args:?}: does not name {names}: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    let text = String::from_utf8_lossy(&out.stdout).to_lowercase();
    assert!(
        !text.contains("nan") && !text.contains("inf"),
        "{args:?}: {text}"
    );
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

const RIGID_H: &str = "x^2/8 + y^2/3 + z^2/2";
const RIGID_K: &str = "(x^2 + y^2 + z^2)/2";

fn rows(out: &std::process::Output) -> Vec<Vec<f64>> {
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}
