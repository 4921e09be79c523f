//! The doors on ℝⁿ added after `poisson.rs` filled up: the cloud in a
//! screenshot, and Theorem 3.4's certified neighbourhoods printed by `fate
//! --grid`.

use super::*;

/// `screenshot --cloud` on ℝⁿ: the heavy top's cloud is drawn in its Π view
/// (and only there), advanced to `--t` on the CPU, and its shares printed.
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn screenshot_on_rn_draws_the_cloud_in_the_first_view() {
    let dir = std::env::temp_dir();
    let shot = |cloud: &str| {
        let path = dir.join(format!(
            "casimir-rn-cloud{cloud}-{}.png",
            std::process::id()
        ));
        let out = casimir(&[
            "screenshot",
            "--preset",
            "heavy-top",
            "--t",
            "4",
            "--cloud",
            cloud,
            "--seed",
            "ball:0.3",
            "--size",
            "960x540",
            "--out",
            path.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "{err}");
        let image = image::open(&path).unwrap().to_rgba8();
        let _ = std::fs::remove_file(&path);
        (image, err)
    };
    let ((with, err), (without, plain)) = (shot("600"), shot("0"));
    assert!(err.contains("the cloud, 600 particles at t = 4:"), "{err}");
    assert!(!plain.contains("the cloud"), "{plain}");
    // The shares printed are of the 600 and add up to 100 %.
    let line = err.lines().find(|l| l.contains("the cloud")).unwrap();
    let total: f64 = line
        .split_once("t = 4:")
        .unwrap()
        .1
        .split_whitespace()
        .filter(|w| w.trim_end_matches([',', ';']).ends_with('%'))
        .map(|w| w.trim_end_matches([',', ';', '%']).parse::<f64>().unwrap())
        .sum();
    assert!((total - 100.0).abs() < 0.3, "{line}: {total}");
    let (left, middle) = (596, 270);
    let differ = |xs: std::ops::Range<u32>, ys: std::ops::Range<u32>| {
        with.enumerate_pixels()
            .filter(|(x, y, p)| xs.contains(x) && ys.contains(y) && without.get_pixel(*x, *y) != *p)
            .count()
    };
    let (pi, gamma, top) = (
        differ(left..960, 0..middle),
        differ(left..960, middle..540),
        differ(0..left, 0..540),
    );
    eprintln!("pixels the cloud changes: Π {pi}, Γ {gamma}, the top {top}");
    assert!(pi > 150, "the cloud in Π's view: {pi} pixels");
    assert_eq!((gamma, top), (0, 0), "the cloud is drawn in one view");
}

/// `screenshot --cloud --device gpu` on ℝⁿ: the heavy top's cloud runs in
/// the formulas' compute kernel, is drawn in its Π view and reports the
/// shares the CPU's cloud of the same starts reports (within 5 points).
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn screenshot_on_rn_runs_the_cloud_on_the_gpu_as_on_the_cpu() {
    let dir = std::env::temp_dir();
    let shot = |device: &str, cloud: &str| {
        let path = dir.join(format!(
            "casimir-rn-gpu-{device}{cloud}-{}.png",
            std::process::id()
        ));
        let out = casimir(&[
            "screenshot",
            "--preset",
            "heavy-top",
            "--t",
            "300",
            "--cloud",
            cloud,
            "--device",
            device,
            "--size",
            "640x360",
            "--out",
            path.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "--device {device}: {err}");
        let image = image::open(&path).unwrap().to_rgba8();
        let _ = std::fs::remove_file(&path);
        (image, err)
    };
    let share = |err: &str, label: &str| -> f64 {
        let line = err
            .lines()
            .find(|l| l.contains("the cloud, 500 particles"))
            .unwrap_or_else(|| panic!("{err}"));
        line.split([',', ':', ';'])
            .filter_map(|part| part.trim().strip_prefix(&format!("{label} ")))
            .find_map(|v| v.trim_end_matches('%').parse().ok())
            .unwrap_or(0.0)
    };
    let (gpu, gpu_err) = shot("gpu", "500");
    let (cpu, cpu_err) = shot("cpu", "500");
    let (plain, _) = shot("gpu", "0");
    for label in ["eq1", "eq2"] {
        let (g, c) = (share(&gpu_err, label), share(&cpu_err, label));
        eprintln!("{label}: GPU {g} %, CPU {c} %");
        assert!(
            (g - c).abs() <= 5.0,
            "{label}: GPU {g} %, CPU {c} %\n{gpu_err}\n{cpu_err}"
        );
    }
    assert!(
        share(&gpu_err, "eq1") + share(&gpu_err, "eq2") > 90.0,
        "{gpu_err}"
    );
    assert!(
        gpu_err.contains("(on the GPU)") && cpu_err.contains("(on the CPU)"),
        "{gpu_err}\n{cpu_err}"
    );
    // Settled, the cloud is two dots: as many pixels on both paths.
    let changed = |image: &image::RgbaImage| {
        image
            .enumerate_pixels()
            .filter(|(x, y, p)| plain.get_pixel(*x, *y) != *p)
            .count()
    };
    let (g, c) = (changed(&gpu), changed(&cpu));
    eprintln!("pixels the cloud changes: GPU {g}, CPU {c}");
    assert!(
        g > 20 && 2 * g >= c && g <= 2 * c,
        "the cloud drew {g} pixels on the GPU, {c} on the CPU"
    );
}

/// `screenshot --frames --cloud --device gpu` on ℝⁿ: the report is of the
/// last frame, as the single picture at its time reports it.
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn screenshot_frames_on_rn_report_the_last_frame_s_gpu_cloud() {
    let dir = std::env::temp_dir();
    // A sequence's report is of its last frame, t = 2 + 7·2 = 16, as the
    // single picture's at t = 16 (every read-back taken as it lands: one
    // left waiting held back the last frame's); at t = 16 the shares still
    // move, so a frame's stale counts show.
    let gpu_at = |extra: &[&str], out: &std::path::Path| {
        let mut args = vec![
            "screenshot",
            "--preset",
            "heavy-top",
            "--cloud",
            "500",
            "--device",
            "gpu",
            "--size",
            "320x180",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let out = casimir(&args);
        let err = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "{err}");
        err
    };
    let frames = dir.join(format!("casimir-rn-gpu-frames-{}", std::process::id()));
    let single = dir.join(format!("casimir-rn-gpu-16-{}.png", std::process::id()));
    let seq_err = gpu_at(&["--t", "2", "--frames", "8", "--every", "2"], &frames);
    let one_err = gpu_at(&["--t", "16"], &single);
    let _ = (
        std::fs::remove_dir_all(&frames),
        std::fs::remove_file(&single),
    );
    let line = |err: &str| {
        err.lines()
            .find(|l| l.contains("the cloud, 500"))
            .map(str::to_owned)
    };
    assert!(seq_err.contains("at t = 16:"), "{seq_err}");
    assert_eq!(line(&seq_err), line(&one_err), "{seq_err}\n{one_err}");
}

/// `fate --grid` on ℝⁿ certifies each Staude rotation's neighbourhood
/// (Theorem 3.4) on the slice through it: bounded by the saddles' `C`,
/// a part of the slice's cells, and every certified cell's start followed
/// ends at its rotation.
#[test]
fn the_heavy_top_s_staude_rotations_get_certified_neighbourhoods() {
    let out = ok(&[
        "fate",
        "--preset",
        "heavy-top",
        "--grid",
        "16x16",
        "--t-max",
        "600",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err.lines().filter(|l| l.contains("Theorem 3.4")).collect();
    assert_eq!(lines.len(), 2, "{err}");
    for (k, line) in lines.iter().enumerate() {
        assert!(
            line.contains(&format!("Theorem 3.4 eq{}:", k + 1)),
            "{line}"
        );
        assert!(
            line.contains("certified C < -2.257006, the value at eq3"),
            "{line}"
        );
        let cells: Vec<usize> = line
            .split(" of 256 cells on the level")
            .next()
            .and_then(|head| head.rsplit(' ').next())
            .and_then(|n| n.parse().ok())
            .into_iter()
            .collect();
        assert!(
            cells.first().is_some_and(|n| (4..256).contains(n)),
            "{line}"
        );
        assert!(
            line.ends_with(&format!("the {} followed all end there", cells[0])),
            "{line}"
        );
    }
    // The same in `--format json`: each neighbourhood's bound, its cells
    // listed (as many as counted) and none of those followed elsewhere.
    let out = ok(&[
        "fate",
        "--preset",
        "heavy-top",
        "--grid",
        "8x8",
        "--t-max",
        "600",
        "--format",
        "json",
    ]);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let hoods = doc["certified"].as_array().expect("certified");
    assert_eq!(hoods.len(), 2, "{doc}");
    for h in hoods {
        assert!(
            (h["casimir_bound"].as_f64().unwrap() + 2.257_006).abs() < 1e-6,
            "{h}"
        );
        let listed = h["certified"].as_array().unwrap().len();
        assert!(
            listed >= 1 && listed as u64 == h["cells"].as_u64().unwrap(),
            "{h}"
        );
        assert_eq!(h["ending_elsewhere"], 0, "{h}");
    }
}

/// `screenshot --frames` on ℝⁿ: one run, a picture a frame in the
/// directory, the run (and the cloud) moving from frame to frame; an image
/// name for the directory and `--ui` are refused.
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn screenshot_frames_on_rn_write_a_moving_sequence() {
    let dir = std::env::temp_dir().join(format!("casimir-rn-frames-{}", std::process::id()));
    let out = casimir(&[
        "screenshot",
        "--preset",
        "so4",
        "--t",
        "1",
        "--frames",
        "3",
        "--every",
        "5",
        "--cloud",
        "200",
        "--seed",
        "ball:0.3",
        "--size",
        "320x180",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{err}");
    assert!(err.contains("wrote 3 frames into"), "{err}");
    assert!(err.contains("the cloud, 200 particles at t = 11"), "{err}");
    let frame = |i: usize| {
        image::open(dir.join(format!("frame-{i:04}.png")))
            .unwrap()
            .to_rgba8()
    };
    let (first, last) = (frame(0), frame(2));
    let _ = frame(1);
    // The b view (the right half) has no cloud: what changes there is the
    // run, drawn to each frame's time.
    let differ = first
        .enumerate_pixels()
        .filter(|(x, y, p)| *x >= 160 && last.get_pixel(*x, *y) != *p)
        .count();
    assert!(
        differ > 40,
        "only {differ} pixels of b's view change from t = 1 to t = 11"
    );
    assert!(!dir.join("frame-0003.png").exists());
    std::fs::remove_dir_all(&dir).ok();
    for (args, flag) in [
        (vec!["--frames", "3", "--out", "/tmp/never.png"], "--out"),
        (
            vec!["--frames", "3", "--ui", "--out", "/tmp/never-dir"],
            "--frames",
        ),
    ] {
        let mut full = vec!["screenshot", "--preset", "so4"];
        full.extend(args);
        let out = casimir(&full);
        assert_eq!(out.status.code(), Some(2), "{full:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(flag), "{full:?}: {err}");
    }
}

/// `screenshot --cloud --device gpu` on ℝⁿ with a formula WGSL cannot hold
/// (a constant beyond f32) is refused, naming `--device` and the formula,
/// and pointing to `--device cpu`; no picture is written.
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn screenshot_on_rn_refuses_the_gpu_for_formulas_wgsl_cannot_hold() {
    let path = std::env::temp_dir().join(format!("casimir-rn-refused-{}.png", std::process::id()));
    let out = casimir(&[
        "screenshot",
        "--algebra",
        "so3",
        "--hamiltonian",
        "x^2/8 + y^2/3 + z^2/2 + (x/1e39)*1e39",
        "--casimir",
        "(x^2+y^2+z^2)/2",
        "--x0=0.3,0.4,0.5",
        "--cloud",
        "50",
        "--device",
        "gpu",
        "--out",
        path.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--device gpu: H: the constant") && err.contains("use --device cpu"),
        "{err}"
    );
    assert!(!path.exists(), "a refused picture is not written");
}
