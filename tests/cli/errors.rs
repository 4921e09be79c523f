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
            // C₃ depends on M₀² only: −1 is the same system as 1, row for row.
            assert!(out.status.success(), "{err}");
            let again = casimir(&["simulate", flag, "1", "--case", "III"]);
            assert!(again.status.success());
            assert_eq!(rows(&out), rows(&again), "--m0 -1 is not --m0 1");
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

/// `casimir ARGS` under a 1 GiB address-space cap (`ulimit -v`): a limit
/// checked only after building what it limits aborts here instead of
/// answering (`--rate 1000 --t-end 1e6` once built 7.8 GB of sample times).
fn capped(args: &[&str]) -> std::process::Output {
    Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 1048576; exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_casimir"))
        .args(args)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("sh runs")
}

#[test]
fn every_size_limit_is_checked_before_memory_is_taken() {
    for (args, flag) in [
        (
            vec!["simulate", "--rate", "1000", "--t-end", "1e6"],
            "--rate",
        ),
        (
            vec!["simulate", "--every", "1e-9", "--t-end", "1e6"],
            "--every",
        ),
        (vec!["simulate", "--t-end", "1e300"], "--t-end"),
        (
            vec!["simulate", "--preset", "heavy-top", "--t-end", "1e300"],
            "--t-end",
        ),
        (
            vec![
                "simulate", "--preset", "so4", "--every", "1e-12", "--t-end", "1e3",
            ],
            "--every",
        ),
        (vec!["fate", "--n", "1000000000000", "--t-max", "1"], "--n"),
        (
            vec!["fate", "--grid", "100000x100000", "--t-max", "1"],
            "--grid",
        ),
        (
            vec![
                "screenshot",
                "--frames",
                "100000000",
                "--out",
                "/tmp/casimir-never",
            ],
            "--frames",
        ),
        (
            vec![
                "screenshot",
                "--cloud",
                "1000000000",
                "--out",
                "/tmp/casimir-never.png",
            ],
            "--cloud",
        ),
    ] {
        let out = capped(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(flag), "{args:?} does not name {flag}: {err}");
        // One number format: never a number written out in full.
        assert!(
            !err.contains("0000000000000000"),
            "{args:?}: a number in full: {err}"
        );
    }
    // The cap itself bites: 2 GiB asked for under it is refused.
    let greedy = Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 1048576; exec python3 -c 'bytearray(2**31)'")
        .output()
        .expect("sh runs");
    assert!(!greedy.status.success(), "the 1 GiB cap did not bite");
}

#[test]
fn parameters_and_kept_casimirs_that_change_nothing_are_refused() {
    let typed = [
        "simulate",
        "--hamiltonian",
        "x^2/2 + z",
        "--casimir",
        "(y^2 + z^2)/2",
    ];
    for (extra, flag, says) in [
        (
            vec!["--param", "zz=1"],
            "--param",
            "'zz' is not in the formulas",
        ),
        (
            vec!["--param", "zz=1", "--preset", "heavy-top"],
            "--param",
            "they use I1, I2, I3, Mgl",
        ),
        (
            vec!["--param", "k=0.5", "--param", "k=0.7", "--preset", "rotor"],
            "--param",
            "given twice",
        ),
        (
            vec![
                "--preset",
                "heavy-top",
                "--keep",
                "-(m1*g1 + m2*g2 + m3*g3)",
            ],
            "--keep",
            "would stop the dissipation",
        ),
        (
            vec![
                "--preset",
                "heavy-top",
                "--keep",
                "-2*(m1*g1 + m2*g2 + m3*g3)",
            ],
            "--keep",
            "would stop the dissipation",
        ),
        (
            vec![
                "--preset",
                "heavy-top",
                "--keep",
                "g1^2+g2^2+g3^2",
                "--keep",
                "2*(g1^2 + g2^2 + g3^2)",
            ],
            "--keep",
            "repeats K1",
        ),
    ] {
        let args: Vec<&str> = if extra.contains(&"--preset") {
            std::iter::once("simulate")
                .chain(extra.iter().copied())
                .collect()
        } else {
            typed.iter().chain(&extra).copied().collect()
        };
        assert_usage_error(&args, flag);
        let err = String::from_utf8_lossy(&casimir(&args).stderr).into_owned();
        assert!(err.contains(says), "{args:?}: {err}");
    }
    // A parameter the formulas do use, and a kept Casimir apart from C, pass.
    let ok = casimir(&[
        "simulate", "--preset", "rotor", "--param", "k=0.5", "--t-end", "1",
    ]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
}

#[test]
fn structure_messages_read_plainly() {
    // A row of the wrong length names the row and the variables once.
    let out = casimir(&[
        "simulate",
        "--vars",
        "x,y,z",
        "--poisson",
        "0,-z; z,0,-x; -y,x,0",
        "--hamiltonian",
        "x^2",
        "--casimir",
        "x^2+y^2+z^2",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("row 1 of Π has 2 entries; every row needs 3"),
        "{err}"
    );
    // A huge entry is written 1.2e26-style, not in 27 digits.
    let out = casimir(&[
        "simulate",
        "--vars",
        "x,y,z",
        "--poisson",
        "0,-z,y; 1e26*z,0,-x; -y,x,0",
        "--hamiltonian",
        "x^2",
        "--casimir",
        "x^2+y^2+z^2",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("e25") || err.contains("e26"), "{err}");
    assert!(!err.contains("000000"), "{err}");
}

#[test]
fn a_wgpu_backend_that_names_nothing_is_a_usage_error() {
    let out = Command::new(env!("CARGO_BIN_EXE_casimir"))
        .args(["screenshot", "--t", "1", "--out", "/tmp/casimir-never.png"])
        .env("WGPU_BACKEND", "bogus")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("WGPU_BACKEND=bogus") && err.contains("vulkan"),
        "{err}"
    );
}
