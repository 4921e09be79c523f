//! Bad input on every command: exit 2 and one line naming the flag, before
//! any work; warnings; a viewer without a display.

use super::*;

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
    // Negative values written with a space name their flag.
    for flag in ["--gain", "--dt", "--rtol", "--atol", "--every", "--m0"] {
        let out = casimir(&["simulate", flag, "-1", "--case", "III"]);
        let err = String::from_utf8_lossy(&out.stderr);
        if flag == "--m0" {
            assert!(out.status.success() || err.contains("--m0"), "{err}");
        } else {
            assert_usage_error(&["simulate", flag, "-1"], flag);
        }
    }
    assert_usage_error(
        &["screenshot", "--out", "x.png", "--size", "-16x16"],
        "--size",
    );
    assert_usage_error(
        &["screenshot", "--out", "x.png", "--size", "8192x8192"],
        "--size",
    );
    // Derived quantities that overflow.
    assert_usage_error(&["simulate", "--inertia", "4,1.5,1e-310"], "--inertia");
    assert_usage_error(&["simulate", "--x0=1e200,0,0"], "--x0");
    assert_usage_error(&["simulate", "--x0=1e155,0,0"], "--x0");
    assert_usage_error(&["simulate", "--case", "I-C1", "--m0", "1e200"], "--m0");
    assert_usage_error(
        &[
            "simulate", "--case", "III", "--m0", "1e200", "--format", "json",
        ],
        "--m0",
    );
    assert_usage_error(&["simulate", "--rtol", "1e300"], "--rtol");
    assert_usage_error(&["simulate", "--atol", "1e300"], "--atol");
    // Fixed-step work known to exceed the budget is refused at once.
    assert_usage_error(
        &[
            "simulate",
            "--integrator",
            "rk4",
            "--dt",
            "1e-17",
            "--t-end",
            "1",
        ],
        "--dt",
    );
    assert_usage_error(
        &["simulate", "--integrator", "rk4", "--dt", "1e-300"],
        "--dt",
    );
    assert_usage_error(
        &["simulate", "--integrator", "gauss4", "--dt", "1e-9"],
        "--dt",
    );
    assert_usage_error(
        &[
            "simulate",
            "--integrator",
            "rk4",
            "--t-end",
            "1e6",
            "--every",
            "1e5",
        ],
        "--dt",
    );
    assert_usage_error(
        &[
            "screenshot",
            "--out",
            "x.png",
            "--integrator",
            "rk4",
            "--dt",
            "1e-17",
            "--t",
            "1",
        ],
        "--dt",
    );
    assert_usage_error(&["simulate", "--max-steps", "0"], "--max-steps");
    assert_usage_error(&["simulate", "--max-steps", "1.5"], "--max-steps");
}

#[test]
fn a_huge_value_is_not_echoed_in_full() {
    let huge = format!("--x0={},1,1", "1".repeat(100_000));
    let out = casimir(&["simulate", &huge]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1);
    assert!(err.len() < 1000, "{} bytes", err.len());
    assert!(err.contains("--x0"), "{err}");
}

#[test]
fn screenshot_runs_that_cannot_finish_fail_before_any_gpu_work() {
    for args in [
        &[
            "screenshot",
            "--out",
            "/tmp/casimir-never.png",
            "--t",
            "1e300",
        ][..],
        &[
            "screenshot",
            "--out",
            "/tmp/casimir-never.png",
            "--gain",
            "1e10",
            "--t",
            "1",
        ],
        &[
            "screenshot",
            "--out",
            "/tmp/casimir-never.png",
            "--integrator",
            "rk4",
            "--dt",
            "200",
            "--t",
            "400",
        ],
    ] {
        let out = casimir(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(
            err.contains("integration stopped") && err.contains("--"),
            "{err}"
        );
        assert!(
            !err.contains("change the setting or reset"),
            "GUI wording: {err}"
        );
    }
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
fn viewer_without_display_says_so() {
    let out = casimir(&[]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no display") && err.contains("screenshot") && err.contains("web.sh"),
        "{err}"
    );
}

/// Paths that cannot take the picture are refused before any work, with one
/// line naming `--out` and nothing on stdout: a missing folder (`screenshot`,
/// `fate`, which once printed its statistics line first), a folder given as
/// the image, and an image name given to a frame sequence (which once made a
/// directory called `notadir.png`).
#[test]
fn out_paths_that_cannot_take_the_picture_are_refused_first() {
    let missing = "/nonexistent-casimir-dir/map.png";
    for args in [
        vec!["fate", "--n", "10", "--t-max", "1", "--out", missing],
        vec!["screenshot", "--t", "1", "--out", missing],
        vec!["precision", "--t-end", "1", "--out", missing],
        vec!["screenshot", "--t", "1", "--out", "/tmp"],
        vec!["screenshot", "--frames", "3", "--out", "notadir.png"],
    ] {
        let out = casimir(&args);
        assert!(out.stdout.is_empty(), "{args:?}: something on stdout");
        assert_usage_error(&args, "--out");
    }
    assert!(!std::path::Path::new("notadir.png").exists());
}
