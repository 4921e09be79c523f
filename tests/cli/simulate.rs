//! `casimir simulate`: the paper's setting against an in-process reference,
//! JSON, sample times, runs that cannot finish, closed pipes and full disks.

use super::*;
use std::process::Command;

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

#[test]
fn rate_samples_as_the_viewer_exports_and_says_so() {
    let text = |out: &std::process::Output| String::from_utf8_lossy(&out.stdout).into_owned();
    let out = casimir(&["simulate", "--t-end", "3", "--rate", "20"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = text(&out);
    let lines: Vec<&str> = csv.lines().collect();
    // The header first (every reader's defaults take it so); how it was
    // sampled is said on stderr.
    assert_eq!(lines[0], "t,x1,x2,x3,H,C0,C,L,q0,q1,q2,q3");
    assert_eq!(lines.len(), 1 + 61);
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("61 rows, sampled at 20 rows per time unit"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The rows at whole times are those of the default sampling.
    let fine: Vec<Vec<f64>> = lines[1..]
        .iter()
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let coarse = rows(&casimir(&["simulate", "--t-end", "3"]));
    for row in &coarse {
        let same = fine
            .iter()
            .find(|r| r[0] == row[0])
            .expect("the time is there");
        for k in 1..4 {
            assert!(
                (same[k] - row[k]).abs() < 1e-9,
                "t = {}: {same:?} vs {row:?}",
                row[0]
            );
        }
    }
    // Every step: increasing times ending at t-end, the rk4 grid for a fixed step.
    let out = casimir(&[
        "simulate",
        "--t-end",
        "3",
        "--rate",
        "steps",
        "--integrator",
        "rk4",
        "--dt",
        "0.25",
    ]);
    let csv = text(&out);
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("every accepted step"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let t: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(t.len(), 13, "{t:?}");
    assert!(
        t.iter()
            .enumerate()
            .all(|(i, &t)| (t - 0.25 * i as f64).abs() < 1e-12),
        "{t:?}"
    );
    // A typed system and JSON.
    let out = casimir(&[
        "simulate",
        "--hamiltonian",
        RIGID_H,
        "--casimir",
        RIGID_K,
        "--t-end",
        "2",
        "--rate",
        "4",
        "--format",
        "json",
    ]);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["sampling"]["rate"], 4);
    assert_eq!(doc["samples"].as_array().map(Vec::len), Some(9));
    assert_usage_error(&["simulate", "--rate", "0"], "--rate");
    assert_usage_error(&["simulate", "--rate", "20", "--every", "0.5"], "--rate");
    assert_usage_error(&["simulate", "--t-end", "2000", "--rate", "1000"], "--rate");
}
