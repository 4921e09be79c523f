//! `check`, `precision`, `fate` and the defaults they share; the README's
//! figures held to their commands.

use super::*;

#[test]
fn check_passes() {
    let out = casimir(&["check"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("PASS") && !text.contains("FAIL "), "{text}");
}

/// The README's sample output is what `casimir simulate` prints, byte for byte,
/// and its sentence about `casimir check` matches the command's summary line:
/// the figures there come from this test, not from a hand copy.
#[test]
fn readme_figures_match_the_commands() {
    let cli_doc =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/cli.md")).unwrap();
    let math_doc =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/mathematics.md"))
            .unwrap();
    let after = cli_doc
        .split("The paper's setting (the defaults), DP5(4) at rtol 1e-12:")
        .nth(1)
        .expect("docs/cli.md's sample output section");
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
        "docs/cli.md's sample output is stale"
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
    assert!(
        math_doc.contains(&sentence),
        "docs/mathematics.md should say: {sentence}"
    );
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
    assert_eq!(rows.len(), 48);
    for name in [
        "rk4",
        "midpoint",
        "gauss4",
        "discrete-gradient",
        "dp54",
        "dop853",
    ] {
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
    assert_eq!(doc["runs"].as_array().unwrap().len(), 48);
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
        [20, 160, 170],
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

/// `casimir fate --grid 256x512`: the rows are the documented (θ, φ) grid,
/// row by row, and their fates are what an independent follow of the same
/// start gives (DOP853 at rtol 1e-11 through `Simulation`, to t = 3000,
/// ending near the +x₃ or −x₃ end) for ≥ 99 % of a random subset of about
/// 200; `--equirect` writes the grid one pixel a start; bad grids are
/// refused.
#[test]
fn fate_grid_is_the_grid_and_agrees_with_an_independent_follow() {
    let eq = std::env::temp_dir().join(format!("casimir-equirect-{}.png", std::process::id()));
    let out = casimir(&[
        "fate",
        "--grid",
        "256x512",
        "--equirect",
        eq.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("i,j,x1,x2,x3,fate,t_settle"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    const ROWS: usize = 256;
    const COLS: usize = 512;
    assert_eq!(rows.len(), ROWS * COLS);
    let paper = casimir_core::Setting::paper();
    let h = casimir_core::RigidBody::paper().energy(&paper.x0);
    let image = image::open(&eq).unwrap().to_rgba8();
    assert_eq!(image.dimensions(), (COLS as u32, ROWS as u32));
    let mut seed = 7u64;
    let mut agree = 0;
    let mut followed = 0;
    for (n, r) in rows.iter().enumerate() {
        let (i, j) = (n / COLS, n % COLS);
        assert_eq!(
            (r[0], r[1]),
            (i.to_string().as_str(), j.to_string().as_str())
        );
        let theta = std::f64::consts::PI * (i as f64 + 0.5) / ROWS as f64;
        let phi = std::f64::consts::TAU * (j as f64 + 0.5) / COLS as f64;
        let u = [
            theta.sin() * phi.cos(),
            theta.sin() * phi.sin(),
            theta.cos(),
        ];
        let x: [f64; 3] = std::array::from_fn(|k| r[2 + k].parse().unwrap());
        for k in 0..3 {
            let expected = (2.0 * paper.inertia[k] * h).sqrt() * u[k];
            assert!(
                (x[k] - expected).abs() < 1e-12,
                "{r:?}: x{} vs {expected}",
                k + 1
            );
        }
        // The equirect pixel is the fate's colour: +3 the light blue.
        let p = image.get_pixel(j as u32, i as u32);
        assert_eq!(p[0] > 55, r[5] == "+3", "{r:?}: pixel {p:?}");
        seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        if !(seed >> 33).is_multiple_of(640) {
            continue;
        }
        let mut setting = paper;
        setting.x0 = x;
        setting.method = casimir_core::Method::Dop853 {
            rtol: 1e-11,
            atol: 1e-14,
        };
        let mut sim = casimir_core::Simulation::new(setting).unwrap();
        sim.advance(3000.0, usize::MAX, |_, _| {}).unwrap();
        let end = sim.momentum();
        let fate = if end[2] > 0.0 { "+3" } else { "-3" };
        assert!(
            end[2].abs() > 0.99 * (2.0 * paper.inertia[2] * h).sqrt(),
            "{end:?}"
        );
        followed += 1;
        agree += usize::from(fate == r[5]);
    }
    eprintln!("fate --grid 256x512: {agree} of {followed} followed starts agree");
    assert!(followed > 150, "{followed}");
    assert!(agree * 100 >= 99 * followed, "{agree} of {followed} agree");
    let _ = std::fs::remove_file(&eq);
    assert_usage_error(&["fate", "--grid", "0x5"], "--grid");
    assert_usage_error(&["fate", "--grid", "3000x3000"], "--grid");
    assert_usage_error(&["fate", "--grid", "sixteen"], "--grid");
    assert_usage_error(&["fate", "--grid", "4x8", "--n", "10"], "--grid");
    assert_usage_error(&["fate", "--equirect", "/tmp/x.png"], "--grid");
    assert_usage_error(
        &["fate", "--grid", "4x8", "--equirect", "/nonexistent/x.png"],
        "--equirect",
    );
}

/// `casimir fate --grid … --device gpu`: the GPU path classifies the same
/// grid starts as the CPU (≥ 99 % of fates agree) and writes the same rows.
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn fate_grid_on_the_gpu_agrees_with_the_cpu() {
    let cpu = casimir(&["fate", "--grid", "16x32"]);
    let gpu = casimir(&["fate", "--grid", "16x32", "--device", "gpu"]);
    assert!(
        gpu.status.success(),
        "{}",
        String::from_utf8_lossy(&gpu.stderr)
    );
    let rows = |out: &std::process::Output| -> Vec<Vec<String>> {
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(str::to_owned).collect())
            .collect()
    };
    let (a, b) = (rows(&cpu), rows(&gpu));
    assert_eq!(a.len(), 512);
    assert_eq!(b.len(), 512);
    let same = a.iter().zip(&b).filter(|(x, y)| x[5] == y[5]).count();
    assert!(same * 100 >= 99 * 512, "{same} of 512 fates agree");
    assert!(
        a.iter().zip(&b).all(|(x, y)| x[..5] == y[..5]),
        "the same starts"
    );
}

#[test]
fn fate_prints_theorem_3_4s_certified_neighbourhoods_and_checks_their_starts() {
    // Case I: the caps C₀ < I₂h about both ends of the minor axis; Case II:
    // C = −C₀ < −I₂h about the major axis's ends.
    let paper = casimir_core::Setting::paper();
    let h = casimir_core::RigidBody::paper().energy(&paper.x0);
    for (case, sign, ends) in [("I", 1.0, ["+3", "-3"]), ("II", -1.0, ["+1", "-1"])] {
        let out = casimir(&["fate", "--case", case, "--n", "3000", "--format", "json"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{err}");
        let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let certified = doc["certified"].as_array().unwrap();
        assert_eq!(certified.len(), 2, "{certified:?}");
        for (c, end) in certified.iter().zip(ends) {
            assert_eq!(c["fate"], end);
            let bound = c["casimir_bound"].as_f64().unwrap();
            assert!(
                (bound - sign * paper.inertia[1] * h).abs() < 1e-12,
                "{bound}"
            );
            assert!(c["starts_inside"].as_u64().unwrap() > 300, "{c}");
            assert_eq!(c["ending_elsewhere"], 0, "{c}");
            let (share, basin) = (
                c["fraction"].as_f64().unwrap(),
                c["basin"].as_f64().unwrap(),
            );
            assert!(share > 0.1 && share < basin, "{c}");
        }
        assert!(
            err.contains(&format!("Theorem 3.4 {}: certified L <", ends[0]))
                && err.contains("starts inside, all end there"),
            "{err}"
        );
    }
    // The free body dissipates nothing: no neighbourhood is certified.
    let out = casimir(&[
        "fate", "--case", "free", "--n", "50", "--t-max", "1", "--format", "json",
    ]);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["certified"], serde_json::json!([]));
}
