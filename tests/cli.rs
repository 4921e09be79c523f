//! The command line: `simulate` output, `check`, and clear failures on bad input.

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

use std::process::Command;

fn casimir(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_casimir"))
        .args(args)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("the binary runs")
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
        // x and the attitude q against an independent, tighter run: the CLI's
        // rtol 1e-12 run is good to about 1e-9 here.
        let exact = reference(row[0]);
        for (k, column) in [1, 2, 3, 8, 9, 10, 11].into_iter().enumerate() {
            assert!(
                (row[column] - exact[k]).abs() < 1e-8,
                "t = {}: column {column} = {} vs {}",
                row[0],
                row[column],
                exact[k]
            );
        }
    }
    // C₀ decreases towards I₃h.
    assert!(rows[3][5] < rows[0][5]);
    // The statistics line is the last line of stderr on success.
    let err = String::from_utf8_lossy(&out.stderr);
    let last = err.trim_end().lines().last().unwrap_or("");
    assert!(
        last.contains("steps (") && last.contains("RHS evaluations"),
        "{err}"
    );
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
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("valid JSON");
    assert_eq!(doc["case"], "II");
    assert_eq!(doc["integrator"], "gauss4");
    assert_eq!(doc["m0"], serde_json::Value::Null);
    let samples = doc["samples"].as_array().expect("samples");
    let times: Vec<f64> = samples.iter().map(|s| s["t"].as_f64().unwrap()).collect();
    assert_eq!(times, [0.0, 0.5, 1.0, 1.5, 2.0]);
    for s in samples {
        assert_eq!(s["x"].as_array().unwrap().len(), 3);
        assert_eq!(s["q"].as_array().unwrap().len(), 4);
        for key in ["H", "C0", "C", "L"] {
            assert!(s[key].as_f64().is_some(), "{key} in {s}");
        }
    }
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

#[test]
fn runs_that_cannot_finish_stop_with_one_line() {
    assert_runtime_failure(
        &[
            "simulate",
            "--integrator",
            "rk4",
            "--dt",
            "200",
            "--t-end",
            "200",
            "--samples",
            "200",
        ],
        "--dt",
    );
    assert_runtime_failure(
        &["simulate", "--t-end", "1e300", "--samples", "1e300"],
        "--max-steps",
    );
    assert_runtime_failure(
        &["simulate", "--t-end", "1e9", "--samples", "1e9"],
        "--max-steps",
    );
    assert_runtime_failure(
        &["simulate", "--t-end", "1e7", "--every", "1e6"],
        "--max-steps",
    );
    assert_runtime_failure(&["simulate", "--gain", "1e10", "--t-end", "5"], "--gain");
    assert_runtime_failure(&["simulate", "--x0=1e5,0.2,0.175", "--t-end", "5"], "--x0");
    assert_runtime_failure(
        &["simulate", "--t-end", "100", "--max-steps", "100"],
        "--max-steps",
    );
}

#[test]
fn json_of_a_failed_run_is_still_valid_and_says_why() {
    let out = casimir(&[
        "simulate",
        "--integrator",
        "rk4",
        "--dt",
        "200",
        "--t-end",
        "400",
        "--every",
        "200",
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("valid JSON");
    assert!(doc["error"].as_str().unwrap().contains("--dt"), "{doc}");
    for s in doc["samples"].as_array().unwrap() {
        assert!(s["H"].as_f64().unwrap().is_finite());
    }
}

#[test]
fn tiny_sample_times_work() {
    let out = casimir(&["simulate", "--t-end", "10", "--samples", "5e-16"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 2);
}

#[test]
fn closed_pipe_is_quiet_and_full_disk_is_an_error() {
    use std::process::Stdio;
    for sub in ["check", "simulate"] {
        // A reader that goes away at once: no panic, exit 0, nothing on stderr
        // but the statistics line of simulate.
        let mut child = Command::new(env!("CARGO_BIN_EXE_casimir"))
            .arg(sub)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{sub}: {err}");
        assert_eq!(out.status.code(), Some(0), "{sub}: {err}");
        if let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") {
            let out = Command::new(env!("CARGO_BIN_EXE_casimir"))
                .arg(sub)
                .stdout(full)
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(1), "{sub}: {err}");
            assert!(err.contains("No space left"), "{sub}: {err}");
            assert!(!err.contains("panicked"), "{sub}: {err}");
        }
    }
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

/// The README's sample output is what `casimir simulate` prints, byte for byte,
/// and its sentence about `casimir check` matches the command's summary line:
/// the figures there come from this test, not from a hand copy.
#[test]
fn readme_figures_match_the_commands() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let after = readme
        .split("The paper's setting (the defaults), DP5(4) at rtol 1e-12:")
        .nth(1)
        .expect("the README's sample output section");
    let block = after
        .split("```text\n")
        .nth(1)
        .and_then(|b| b.split("```").next())
        .expect("a text block");
    let out = casimir(&["simulate", "--samples", "1,10,50,100,200", "--t-end", "200"]);
    assert!(out.status.success());
    assert_eq!(
        block,
        String::from_utf8_lossy(&out.stdout),
        "README sample output is stale"
    );

    let out = casimir(&["check"]);
    let text = String::from_utf8_lossy(&out.stdout);
    let summary = text.trim_end().lines().last().unwrap();
    // "15 checks: 14 passed, 0 failed, 1 erratum in the paper"
    let numbers: Vec<usize> = summary
        .split(|c: char| !c.is_ascii_digit())
        .filter_map(|s| s.parse().ok())
        .collect();
    let [total, passed, failed, errata] = numbers[..] else {
        panic!("unexpected summary: {summary}");
    };
    assert_eq!(failed, 0);
    let sentence = format!(
        "`casimir check` reports {total} checks; {passed} pass and {errata} is an **erratum**"
    );
    assert!(readme.contains(&sentence), "README should say: {sentence}");
}

/// `casimir precision` prints one row per run with the documented columns,
/// and its JSON parses; the diagram PNG is drawn by the GPU test below.
#[test]
fn precision_prints_every_method() {
    let out = casimir(&["precision", "--t-end", "50"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("method,dt,rtol,rhs_evals,steps,wall_ms,error,max_energy_drift")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 41);
    for name in ["rk4", "midpoint", "gauss4", "dp54", "dop853"] {
        assert!(rows.iter().any(|r| r[0] == name), "{name}");
    }
    for r in &rows {
        let error: f64 = r[6].parse().unwrap();
        assert!(error.is_finite() && error >= 0.0);
    }
    let out = casimir(&[
        "precision",
        "--case",
        "free",
        "--t-end",
        "20",
        "--format",
        "json",
    ]);
    assert!(out.status.success());
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["reference"], "the exact solution");
    assert_eq!(doc["runs"].as_array().unwrap().len(), 41);
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn precision_draws_the_diagram() {
    let path = std::env::temp_dir().join("casimir-work-precision-test.png");
    let out = casimir(&[
        "precision",
        "--t-end",
        "20",
        "--out",
        path.to_str().unwrap(),
        "--size",
        "640x400",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let image = image::open(&path).unwrap().to_rgba8();
    assert_eq!(image.dimensions(), (640, 400));
    // The five method colours are all on the picture.
    for rgb in [
        [200, 70, 50],
        [150, 120, 30],
        [60, 150, 75],
        [50, 90, 200],
        [140, 50, 160],
    ] {
        assert!(
            image
                .pixels()
                .any(|p| (0..3).all(|c| p[c].abs_diff(rgb[c]) < 12)),
            "colour {rgb:?} missing"
        );
    }
}

/// The command line's defaults are the core's paper setting (clap needs them
/// as text; this keeps the text and `Setting::paper` one value), and so are
/// the URL hash's.
#[test]
fn defaults_are_the_paper_setting_everywhere() {
    let paper = casimir_core::Setting::paper();
    assert_eq!(
        casimir::native::cli::setting_from_args(Vec::new()),
        Ok(paper)
    );
    assert_eq!(casimir::params::RawSetting::default().build(), Ok(paper));
    assert_eq!(casimir::hash::parse("").0.build(), Ok(paper));
}

/// `casimir fate`: one row per start with the documented columns and labels,
/// a summary line on stderr, JSON that parses, and bad counts refused.
#[test]
fn fate_maps_the_level() {
    let out = casimir(&["fate", "--n", "40", "--t-max", "2000"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("i,x1,x2,x3,fate,t_settle"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 40);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r[0], i.to_string());
        assert!(
            ["+3", "-3", "none"].contains(&r[4]),
            "Case I ends on the minor axis: {r:?}"
        );
        let t: f64 = r[5].parse().unwrap();
        assert!(t == -1.0 || t > 0.0, "{r:?}");
    }
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.trim_end()
            .lines()
            .last()
            .unwrap()
            .contains("40 starts on H ="),
        "{err}"
    );
    let out = casimir(&[
        "fate",
        "--case",
        "III",
        "--m0",
        "0.25",
        "--x0=0.1,0.2,0.5",
        "--n",
        "10",
        "--format",
        "json",
    ]);
    assert!(out.status.success());
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let points = doc["points"].as_array().unwrap();
    assert_eq!(points.len(), 10);
    assert!(points.iter().all(|p| p["fate"] == "cycle"), "{doc}");
    assert_usage_error(&["fate", "--n", "0"], "--n");
    assert_usage_error(&["fate", "--n", "1e9"], "--n");
    assert_usage_error(&["fate", "--x0=0,0,0"], "--x0");
}

/// `casimir fate --device gpu` prints the same CSV as the CPU (fates agree
/// on the Case I lattice), its summary names the adapter and the dispatch
/// rate; `--out` draws the fate map, whose ellipsoid is the minor axis's two
/// blues (and `--device gpu` names the flag when the adapter cannot compute:
/// not testable here, lavapipe computes).
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn fate_runs_on_the_gpu_and_draws_its_map() {
    let path = std::env::temp_dir().join("casimir-fate-map-test.png");
    let common = ["fate", "--n", "400", "--t-max", "400"];
    let cpu = casimir(&common);
    let mut args = common.to_vec();
    args.extend([
        "--device",
        "gpu",
        "--out",
        path.to_str().unwrap(),
        "--size",
        "640x360",
    ]);
    let gpu = casimir(&args);
    assert!(
        gpu.status.success(),
        "{}",
        String::from_utf8_lossy(&gpu.stderr)
    );
    let summary = String::from_utf8_lossy(&gpu.stderr);
    assert!(summary.contains("particle-steps/s"), "{summary}");
    let fates = |out: &std::process::Output| -> Vec<String> {
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(4).unwrap().to_owned())
            .collect()
    };
    let (a, b) = (fates(&cpu), fates(&gpu));
    assert_eq!(a.len(), 400);
    let same = a.iter().zip(&b).filter(|(x, y)| x == y).count();
    assert!(same >= 396, "{same} of 400 fates agree");
    let image = image::open(&path).unwrap().to_rgba8();
    assert_eq!(image.dimensions(), (640, 360));
    let blue = image
        .pixels()
        .filter(|p| {
            let [r, g, b] = [p[0], p[1], p[2]].map(i32::from);
            b > 120 && b > r + 40 && b > g + 20
        })
        .count();
    assert!(blue > 640 * 360 / 20, "only {blue} blue pixels");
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

#[test]
fn simulate_a_custom_system_matches_the_built_in_rigid_body() {
    let typed = casimir(&[
        "simulate",
        "--hamiltonian",
        RIGID_H,
        "--casimir",
        RIGID_K,
        "--samples",
        "0,50,200",
    ]);
    assert!(
        typed.status.success(),
        "{}",
        String::from_utf8_lossy(&typed.stderr)
    );
    let header = String::from_utf8_lossy(&typed.stdout)
        .lines()
        .next()
        .unwrap()
        .to_owned();
    assert_eq!(header, "t,x1,x2,x3,H,K,C");
    let built_in = casimir(&[
        "simulate",
        "--case",
        "I",
        "--inertia",
        "4,1.5,1",
        "--samples",
        "0,50,200",
    ]);
    let (a, b) = (rows(&typed), rows(&built_in));
    assert_eq!(a.len(), 3);
    for (ra, rb) in a.iter().zip(&b) {
        // t, x, H, K = C0, C: the same columns, to 1e-12.
        for i in 0..7 {
            assert!(
                (ra[i] - rb[i]).abs() <= 1e-12,
                "column {i}: {ra:?} vs {rb:?}"
            );
        }
    }
    // Parameters and φ: the same body with a = 8 and C = −K runs to the major axis.
    let major = casimir(&[
        "simulate",
        "--hamiltonian",
        "x^2/a + y^2/3 + z^2/2",
        "--param",
        "a=8",
        "--casimir",
        RIGID_K,
        "--phi=-c",
        "--samples",
        "0,400",
        "--t-end",
        "400",
        "--format",
        "json",
    ]);
    assert!(
        major.status.success(),
        "{}",
        String::from_utf8_lossy(&major.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&major.stdout).unwrap();
    let end = &doc["samples"][1]["x"];
    let x1 = end[0].as_f64().unwrap().abs();
    let h = doc["samples"][0]["H"].as_f64().unwrap();
    assert!((x1 - (8.0 * h).sqrt()).abs() < 1e-6, "{end} (H = {h})");
    assert_eq!(doc["system"]["phi"], "-c");
}

#[test]
fn check_runs_the_lemmas_on_a_custom_system_and_fails_a_wrong_one() {
    let out = casimir(&[
        "check",
        "--hamiltonian",
        "x*y*z",
        "--casimir",
        "x + y + z",
        "--x0=0.5,1,2",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("4 checks: 4 passed, 0 failed"), "{text}");
    assert!(
        text.contains("(1.000000, 1.000000, 1.000000)") && text.contains("asymptotically stable"),
        "{text}"
    );
    // The rigid body with its three axes: minor stable, major repelling, middle a saddle.
    let out = casimir(&[
        "check",
        "--hamiltonian",
        RIGID_H,
        "--casimir",
        RIGID_K,
        "--x0=-0.1,0.2,0.175",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    for (word, n) in [
        ("asymptotically stable", 2),
        ("repelling", 2),
        ("saddle", 2),
    ] {
        assert_eq!(text.matches(word).count(), n, "{word}: {text}");
    }
    // A system without equilibria (K = y, H = y² + z² + eˣ: ∇H ∥ e₂ would need
    // eˣ = 0): the claims at equilibria cannot be tested, and check says so
    // with status 1 rather than passing vacuously.
    let out = casimir(&[
        "check",
        "--hamiltonian",
        "y^2 + z^2 + exp(x)",
        "--casimir",
        "y",
        "--x0=0.1,0.5,0.5",
    ]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
}

#[test]
fn bad_formulas_exit_2_with_one_line_and_no_panic() {
    let deep = format!("{}x{}", "(".repeat(5000), ")".repeat(5000));
    let long = "x+".repeat(50_000) + "x";
    let corpus: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--hamiltonian", "x^2 +", "--casimir", "y"],
            "--hamiltonian: at column 6",
        ),
        (
            vec!["--hamiltonian", "x^2", "--casimir", "y +* z"],
            "--casimir: at column 4",
        ),
        (
            vec!["--hamiltonian", "x^2", "--casimir", "y", "--phi", "c^^2"],
            "--phi: at column 3",
        ),
        (
            vec!["--hamiltonian", "q*x", "--casimir", "y"],
            "unknown name 'q'",
        ),
        (vec!["--hamiltonian", "log(x)", "--casimir", "y"], "use ln"),
        (
            vec!["--hamiltonian", "", "--casimir", "y"],
            "--hamiltonian: the formula is empty",
        ),
        (vec!["--hamiltonian", " ", "--casimir", "y"], "empty"),
        (
            vec!["--hamiltonian", &deep, "--casimir", "y"],
            "nested more than 64",
        ),
        (
            vec!["--hamiltonian", &long, "--casimir", "y"],
            "characters long",
        ),
        (
            vec!["--hamiltonian", "x", "--casimir", "y", "--param", "pi=3"],
            "--param",
        ),
        (
            vec!["--hamiltonian", "x", "--casimir", "y", "--param", "a=nan"],
            "--param",
        ),
        (vec!["--hamiltonian", "x^2"], "--casimir"),
        (vec!["--casimir", "x^2"], "--hamiltonian"),
        (
            vec!["--hamiltonian", "x", "--casimir", "y", "--case", "II"],
            "--case",
        ),
        (
            vec![
                "--hamiltonian",
                "x",
                "--casimir",
                "y",
                "--integrator",
                "exact",
            ],
            "integrator",
        ),
        (
            vec!["--hamiltonian", "1/x", "--casimir", "y", "--x0=0,1,1"],
            "--x0",
        ),
    ];
    for (flags, needle) in corpus {
        let args: Vec<&str> = std::iter::once("simulate")
            .chain(flags.iter().copied())
            .collect();
        assert_usage_error(&args, needle);
    }
    assert_usage_error(
        &["fate", "--hamiltonian", "x", "--casimir", "y"],
        "--hamiltonian",
    );
    assert_usage_error(
        &[
            "check",
            "--hamiltonian",
            "x +",
            "--casimir",
            "y",
            "--x0=1,1,1",
        ],
        "--hamiltonian: at column 4",
    );
}

/// The command line's defaults are written as text in clap's attributes
/// ("4,1.5,1", "-0.1,0.2,0.175", "dp54"): they must stay the paper's setting.
#[test]
fn the_command_line_defaults_are_the_paper_setting() {
    let out = casimir(&[
        "simulate",
        "--samples",
        "0",
        "--t-end",
        "0",
        "--format",
        "json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let paper = casimir_core::Setting::paper();
    let numbers = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    assert_eq!(numbers(&doc["inertia"]), paper.inertia.to_vec());
    assert_eq!(numbers(&doc["x0"]), paper.x0.to_vec());
    assert_eq!(doc["case"], paper.case.name());
    assert_eq!(doc["gain"].as_f64(), Some(paper.gain));
    assert_eq!(doc["integrator"], paper.method.name());
    let parsed = casimir::native::cli::setting_from_args(Vec::<String>::new()).unwrap();
    assert_eq!(parsed, paper, "every default, the tolerances included");
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn screenshot_frames_writes_a_numbered_sequence_of_distinct_frames() {
    let dir = std::env::temp_dir().join(format!("casimir-frames-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = casimir(&[
        "screenshot",
        "--frames",
        "4",
        "--every",
        "5",
        "--t",
        "0",
        "--size",
        "160x90",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let frames: Vec<Vec<u8>> = (0..4)
        .map(|i| std::fs::read(dir.join(format!("frame-{i:04}.png"))).unwrap())
        .collect();
    assert!(
        frames.windows(2).all(|w| w[0] != w[1]),
        "each frame shows a later time"
    );
    assert!(!dir.join("frame-0004.png").exists());
    assert_usage_error(
        &["screenshot", "--frames", "3", "--ui", "--out", "/tmp/x"],
        "--frames",
    );
    assert_usage_error(
        &["screenshot", "--frames", "2e6", "--out", "/tmp/x"],
        "--frames",
    );
    let _ = std::fs::remove_dir_all(&dir);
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
        vec!["screenshot", "--t", "1", "--out", "/tmp"],
        vec!["screenshot", "--frames", "3", "--out", "notadir.png"],
    ] {
        let out = casimir(&args);
        assert!(out.stdout.is_empty(), "{args:?}: something on stdout");
        assert_usage_error(&args, "--out");
    }
    assert!(!std::path::Path::new("notadir.png").exists());
}

/// A typed system whose formulas are not finite at x₀ says so in its own
/// terms (it has no inertias).
#[test]
fn a_typed_system_not_finite_at_x0_names_its_formulas() {
    let args = [
        "simulate",
        "--hamiltonian",
        "x^2/2 + 1/z",
        "--casimir",
        "(x^2 + y^2 + z^2)/2",
        "--x0=1,1,0",
    ];
    assert_usage_error(&args, "--x0");
    let err = String::from_utf8(casimir(&args).stderr).unwrap();
    assert!(
        err.contains("formulas") && !err.contains("inertias"),
        "{err}"
    );
}
