//! Systems typed as formulas on the command line: the rigid body typed
//! reproduces the built-in one, the checks on a typed system, bad formulas.

use super::*;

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
