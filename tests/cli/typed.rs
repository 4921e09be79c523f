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

#[test]
fn fate_of_a_typed_system_lists_its_equilibria_and_where_each_start_ends() {
    // Maxwell–Bloch: one equilibrium on the level of (0.5, 0.6, −0.4),
    // asymptotically stable, and every start around x0 ends there.
    let (h_text, k_text) = ("x^2/2 + z", "(y^2 + z^2)/2");
    let out = casimir(&[
        "fate",
        "--hamiltonian",
        h_text,
        "--casimir",
        k_text,
        "--x0=0.5,0.6,-0.4",
        "--n",
        "400",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let text = String::from_utf8_lossy(&out.stdout);
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("i,x1,x2,x3,fate,t_settle,e1,e2,e3"));
    let h = 0.5 * 0.25 - 0.4;
    let mut n = 0;
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), 9, "{line}");
        let x: Vec<f64> = f[1..4].iter().map(|v| v.parse().unwrap()).collect();
        let energy = 0.5 * x[0] * x[0] + x[2];
        assert!(((energy - h) / h).abs() <= 1e-12, "{line}");
        assert_eq!(f[4], "eq1", "{line}");
        assert_eq!(f[6..9], ["0", "0", "-0.275"], "{line}");
        n += 1;
    }
    assert_eq!(n, 400);
    assert!(
        err.contains("eq1 = (0.000000, 0.000000, -0.275000), asymptotically stable"),
        "{err}"
    );
    // The list is `casimir check`'s.
    let check = casimir(&[
        "check",
        "--hamiltonian",
        h_text,
        "--casimir",
        k_text,
        "--x0=0.5,0.6,-0.4",
    ]);
    assert!(String::from_utf8_lossy(&check.stdout).contains("-0.275000)  eigenvalues"));
}

#[test]
fn fate_of_the_rigid_body_typed_agrees_with_the_built_in_follow() {
    let out = casimir(&[
        "fate",
        "--hamiltonian",
        RIGID_H,
        "--casimir",
        RIGID_K,
        "--n",
        "300",
        "--radius",
        "1",
        "--format",
        "json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let body = casimir_core::RigidBody::new([4.0, 1.5, 1.0], casimir_core::Case::I, 1.0).unwrap();
    let points = doc["points"].as_array().unwrap();
    assert!(points.len() >= 290, "{}", points.len());
    let mut agree = 0;
    let mut ends = std::collections::BTreeSet::new();
    for p in points {
        let x: [f64; 3] = std::array::from_fn(|k| p["x"][k].as_f64().unwrap());
        let built = casimir_core::fate::classify(&body, &x, 3000.0).fate.label();
        // eq<k>'s point, as the built-in body labels its axis end.
        let e: Vec<f64> = p["e"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let axis = (0..3)
            .max_by(|&a, &b| e[a].abs().total_cmp(&e[b].abs()))
            .unwrap();
        let typed = format!("{}{}", if e[axis] > 0.0 { '+' } else { '-' }, axis + 1);
        ends.insert(typed.clone());
        agree += usize::from(typed == built);
    }
    assert!(
        agree * 100 >= points.len() * 99,
        "{agree} of {}",
        points.len()
    );
    assert_eq!(ends.into_iter().collect::<Vec<_>>(), ["+3", "-3"]);
}

#[test]
fn fate_of_a_typed_case_iii_ends_on_the_cycle_and_refuses_what_it_lacks() {
    let args = [
        "fate",
        "--hamiltonian",
        "x^2/4 + y^2/3 + z^2/2",
        "--casimir",
        "(x^2 + y^2 + z^2)/2",
        "--phi",
        "(c - m^2/2)^2 - c/2",
        "--param",
        "m=0.6",
        "--x0=0.6,0.5,0.45",
        "--n",
        "40",
    ];
    let out = casimir(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.lines()
            .skip(1)
            .all(|l| l.contains(",cycle,") && l.ends_with(",,,")),
        "{text}"
    );
    for (extra, flag) in [
        (&["--grid", "8x16"][..], "--grid"),
        (
            &["--out", "/no-such-dir/casimir-typed-map.png"][..],
            "--out",
        ),
    ] {
        let mut all = args.to_vec();
        all.extend_from_slice(extra);
        assert_usage_error(&all, flag);
    }
}

/// The fates' column of a `casimir fate` CSV.
fn fate_column(out: &std::process::Output) -> Vec<String> {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Found by its name: `--n` and `--grid` put it in different columns
    // (reading column 4 of `--grid` once compared x3, not the fates).
    let text = String::from_utf8_lossy(&out.stdout);
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let column = header
        .iter()
        .position(|h| *h == "fate")
        .unwrap_or_else(|| panic!("no fate column in {header:?}"));
    lines
        .map(|l| l.split(',').nth(column).unwrap_or_default().to_owned())
        .collect()
}

/// `fate --device gpu` of a typed system runs the formulas compiled to WGSL:
/// the rigid body typed as formulas (the two minor ends' spirals) gives the
/// CPU's fates to ≥ 99 %, the typed Case III ends on the cycle, and stderr
/// names the adapter and its rate.
#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn fate_of_a_typed_system_on_the_gpu_is_the_cpu_s() {
    let rigid = [
        "fate",
        "--hamiltonian",
        "x^2/8 + y^2/3 + z^2/2",
        "--casimir",
        "(x^2 + y^2 + z^2)/2",
        "--x0=-0.1,0.2,0.175",
        "--n",
        "600",
        "--radius",
        "3",
    ];
    let cpu = fate_column(&casimir(&[&rigid[..], &["--device", "cpu"]].concat()));
    let out = casimir(&[&rigid[..], &["--device", "gpu"]].concat());
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(err.contains("particle-steps/s"), "{err}");
    let gpu = fate_column(&out);
    assert_eq!(cpu.len(), 600);
    let same = cpu.iter().zip(&gpu).filter(|(a, b)| a == b).count();
    assert!(same * 100 >= 600 * 99, "{same} of 600 agree");
    assert!(gpu.iter().any(|f| f == "eq2") && gpu.iter().any(|f| f == "eq3"));
    let cycle = casimir(&[
        "fate",
        "--hamiltonian",
        "x^2/4 + y^2/3 + z^2/2",
        "--casimir",
        "(x^2 + y^2 + z^2)/2",
        "--phi",
        "(c - m^2/2)^2 - c/2",
        "--param",
        "m=0.6",
        "--x0=0.6,0.5,0.45",
        "--n",
        "40",
        "--device",
        "gpu",
    ]);
    assert!(fate_column(&cycle).iter().all(|f| f == "cycle"));
}

/// `fate --out` of the rigid body typed as formulas draws its level with
/// each start a dot in its fate's colour: Case I's two minor-axis ends
/// (eq2 dark red, eq3 light green) share the starts, and both colours are there in
/// proportion to their counts.
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn fate_out_of_a_typed_system_draws_its_starts_on_the_level() {
    let path = std::env::temp_dir().join(format!("casimir-typed-fates-{}.png", std::process::id()));
    let out = casimir(&[
        "fate",
        "--hamiltonian",
        "x^2/8 + y^2/3 + z^2/2",
        "--casimir",
        "(x^2 + y^2 + z^2)/2",
        "--x0=-0.1,0.2,0.175",
        "--n",
        "1500",
        "--radius",
        "3",
        "--size",
        "480x270",
        "--out",
        path.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{err}");
    let csv = String::from_utf8_lossy(&out.stdout).into_owned();
    let count = |fate: &str| {
        csv.lines()
            .filter(|l| l.contains(&format!(",{fate},")))
            .count()
    };
    let (two, three) = (count("eq2"), count("eq3"));
    assert!(
        two > 300 && three > 300,
        "both minor-axis ends: {two} and {three}"
    );
    let image = image::open(&path).unwrap().to_rgba8();
    let _ = std::fs::remove_file(&path);
    // eq2 dark red (158, 31, 36), eq3 light green (115, 199, 107), shaded:
    // the fate map's colours of codes 2 and 3.
    let rgb = |p: &image::Rgba<u8>| [p[0], p[1], p[2]].map(i32::from);
    let orange = image
        .pixels()
        .map(rgb)
        .filter(|[r, g, b]| *r > 90 && *g < 60 && *b < 60 && *r > *g + 50)
        .count();
    let green = image
        .pixels()
        .map(rgb)
        .filter(|[r, g, b]| *g > 110 && *g > *r + 40 && *g > *b + 40)
        .count();
    eprintln!("eq2 {two} starts, {orange} pixels; eq3 {three} starts, {green} pixels");
    assert!(
        orange > 1000 && green > 1000,
        "{orange} orange, {green} green"
    );
    let ratio = (orange as f64 / green as f64) / (two as f64 / three as f64);
    assert!(
        (0.5..2.0).contains(&ratio),
        "pixels in proportion to starts: {ratio}"
    );
}

#[test]
fn view_takes_a_typed_system_and_refuses_a_bad_formula_first() {
    // No display here: the typed system is accepted and loaded, and the
    // viewer then says it has no window to open.
    let out = casimir(&[
        "view",
        "--hamiltonian",
        "x^2/2 + z",
        "--casimir",
        "(y^2 + z^2)/2",
        "--x0=0.5,0.6,-0.4",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("no display found") && !err.contains("rigid body only"),
        "{err}"
    );
    assert_usage_error(
        &["view", "--hamiltonian", "x^", "--casimir", "y"],
        "--hamiltonian",
    );
    // The app the viewer opens runs the typed system.
    let spec = casimir_core::custom::SystemSpec {
        hamiltonian: "x^2/2 + z".to_owned(),
        casimir: "(y^2 + z^2)/2".to_owned(),
        phi: "c".to_owned(),
        parameters: vec![],
    };
    let mut setting = casimir_core::Setting::paper();
    setting.x0 = [0.5, 0.6, -0.4];
    let app = casimir::native::viewer::app_for(
        setting,
        casimir::native::viewer::Opened::Typed(spec.clone()),
    )
    .unwrap();
    assert_eq!(app.r3().unwrap().spec(), Some(&spec));
}

#[test]
fn precision_of_the_rigid_body_typed_is_the_built_in_diagram() {
    let typed = casimir(&[
        "precision",
        "--hamiltonian",
        RIGID_H,
        "--casimir",
        RIGID_K,
        "--t-end",
        "20",
        "--format",
        "json",
    ]);
    assert!(
        typed.status.success(),
        "{}",
        String::from_utf8_lossy(&typed.stderr)
    );
    let built = casimir(&[
        "precision",
        "--case",
        "I",
        "--inertia",
        "4,1.5,1",
        "--t-end",
        "20",
        "--format",
        "json",
    ]);
    let (a, b): (serde_json::Value, serde_json::Value) = (
        serde_json::from_slice(&typed.stdout).unwrap(),
        serde_json::from_slice(&built.stdout).unwrap(),
    );
    assert_eq!(a["system"]["hamiltonian"], RIGID_H);
    assert_eq!(a["reference"], "DOP853 at rtol 1e-14");
    let (ra, rb) = (a["runs"].as_array().unwrap(), b["runs"].as_array().unwrap());
    assert_eq!(ra.len(), rb.len());
    assert!(ra.len() >= 40, "{}", ra.len());
    for (p, q) in ra.iter().zip(rb) {
        assert_eq!(p["method"], q["method"]);
        let (e, f) = (p["error"].as_f64().unwrap(), q["error"].as_f64().unwrap());
        // The same field: the same error, down to where round-off and the
        // two references' own error (1e-14) take over.
        assert!((e - f).abs() <= 1e-3 * f + 1e-11, "{p} vs {q}");
        if p["dt"].is_number() {
            assert_eq!(p["rhs_evals"], q["rhs_evals"], "{p} vs {q}");
        }
    }
}

/// `fate --grid` of a typed system: a (θ, φ) grid of the level seen from the
/// origin, `i,j,x1,x2,x3,fate,t_settle,e1,e2,e3` row by row. The rigid body
/// typed as formulas meets every ray, each start on its ray and its level,
/// both minor ends reached, and a start's fate is where `simulate` takes it;
/// Maxwell–Bloch's open level is met by the rays that descend only (`off`
/// elsewhere, transparent in `--equirect`).
#[test]
fn fate_grid_of_a_typed_system_is_its_level_seen_from_the_origin() {
    let rigid = [
        "fate",
        "--hamiltonian",
        "x^2/8 + y^2/3 + z^2/2",
        "--casimir",
        "(x^2 + y^2 + z^2)/2",
        "--x0=-0.1,0.2,0.175",
        "--grid",
        "8x16",
    ];
    let out = casimir(&rigid);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("i,j,x1,x2,x3,fate,t_settle,e1,e2,e3"));
    let cells: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(cells.len(), 128);
    let h = 0.5 * (0.01 / 4.0 + 0.04 / 1.5 + 0.175f64.powi(2));
    let mut ends = std::collections::BTreeSet::new();
    for (n, r) in cells.iter().enumerate() {
        assert_eq!(
            (
                r[0].parse::<usize>().unwrap(),
                r[1].parse::<usize>().unwrap()
            ),
            (n / 16, n % 16)
        );
        let x: Vec<f64> = r[2..5].iter().map(|v| v.parse().unwrap()).collect();
        let energy = x[0] * x[0] / 8.0 + x[1] * x[1] / 3.0 + x[2] * x[2] / 2.0;
        assert!((energy - h).abs() <= 1e-12 * h, "row {n}: H = {energy}");
        ends.insert(r[5].to_owned());
    }
    assert_eq!(ends.into_iter().collect::<Vec<_>>(), ["eq2", "eq3"]);
    // An independent follow of a few cells: simulate ends at the equilibrium
    // the grid names (eq2 at −x₃, eq3 at +x₃).
    for n in [0, 37, 64, 90, 127] {
        let r = &cells[n];
        let x0 = format!("--x0={},{},{}", r[2], r[3], r[4]);
        let run = casimir(&[
            "simulate",
            "--hamiltonian",
            "x^2/8 + y^2/3 + z^2/2",
            "--casimir",
            "(x^2 + y^2 + z^2)/2",
            &x0,
            "--t-end",
            "3000",
            "--every",
            "3000",
        ]);
        let last = super::rows(&run);
        let z = last.last().unwrap()[3];
        assert_eq!(
            if z > 0.0 { "eq3" } else { "eq2" },
            r[5],
            "cell {n}: ends at x3 = {z}"
        );
    }
    let png =
        std::env::temp_dir().join(format!("casimir-typed-equirect-{}.png", std::process::id()));
    let out = casimir(&[
        "fate",
        "--hamiltonian",
        "x^2/2 + z",
        "--casimir",
        "(y^2 + z^2)/2",
        "--x0=0.5,0.6,-0.4",
        "--grid",
        "8x16",
        "--equirect",
        png.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let off = text.lines().filter(|l| l.contains(",off,")).count();
    assert!(off > 0 && off < 128, "{off} of 128 cells off the level");
    assert!(
        text.lines().skip(1).take(16).all(|l| l.contains(",off,")),
        "row 0 looks up"
    );
    let image = image::open(&png).unwrap().to_rgba8();
    std::fs::remove_file(&png).ok();
    assert_eq!(image.dimensions(), (16, 8));
    let clear = image.pixels().filter(|p| p.0[3] == 0).count();
    assert_eq!(
        clear, off,
        "a transparent pixel for each cell off the level"
    );
}

/// The same grid on the GPU: the typed kernel's fates are the CPU's.
#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn fate_grid_of_a_typed_system_on_the_gpu_is_the_cpu_s() {
    let args = [
        "fate",
        "--hamiltonian",
        "x^2/8 + y^2/3 + z^2/2",
        "--casimir",
        "(x^2 + y^2 + z^2)/2",
        "--x0=-0.1,0.2,0.175",
        "--grid",
        "24x48",
    ];
    let cpu = fate_column(&casimir(&[&args[..], &["--device", "cpu"]].concat()));
    let gpu = fate_column(&casimir(&[&args[..], &["--device", "gpu"]].concat()));
    assert_eq!(cpu.len(), 24 * 48);
    let same = cpu.iter().zip(&gpu).filter(|(a, b)| a == b).count();
    assert!(
        same * 100 >= cpu.len() * 99,
        "{same} of {} agree",
        cpu.len()
    );
}
