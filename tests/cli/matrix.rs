//! The matrix of kinds × doors: the rigid body (Case I), a typed system
//! (Maxwell–Bloch, as formulas), the heavy top on se(3)* and the so(4) free
//! body, each through every door that runs without a GPU: `simulate
//! --rate`, `check`, `fate --n`, `fate --grid`, `precision`, `sweep`,
//! `view`, and the app (the page's `state()` top level, the Integrators
//! window, the fate map, the trajectory export, the cloud on the CPU). Each cell runs the door
//! and asserts a real result (rows at the asked times with `H` kept, fates
//! that name a point the system has, a work–precision table whose RK4 error
//! falls with its step, fractions that add up to one, a window that names
//! the system it measured), so a door that forgets a kind fails here. The
//! GPU doors' cells are `tests/cloud_gpu.rs`, `tests/formulas_gpu/` and the
//! `*_gpu` tests of this binary, [`fate_on_the_gpu_on_every_kind`] among
//! them.

use super::*;

/// A kind: its name, its flags on the command line, its hash in the page.
struct KindRow {
    name: &'static str,
    flags: &'static [&'static str],
    hash: &'static str,
    /// A parameter the sweep moves, NAME=START:END:COUNT.
    sweep: &'static [&'static str],
    /// The app's name for it (`CasimirApp::shown_name`).
    shown: &'static str,
}

const KINDS: [KindRow; 4] = [
    KindRow {
        name: "rigid body",
        flags: &["--case", "I"],
        hash: "#case=I",
        sweep: &["--case", "III", "--param", "m0=0.3:0.6:2"],
        shown: "rigid body, case I",
    },
    KindRow {
        name: "typed (Maxwell–Bloch)",
        flags: &[
            "--hamiltonian",
            "x^2/2 + z",
            "--casimir",
            "(y^2 + z^2)/2",
            "--x0=0.6,0.3,0.1",
        ],
        hash: "#system=maxwell-bloch",
        sweep: &["--preset", "maxwell-bloch", "--param", "gain=0.5:1:2"],
        shown: "typed: H = x^2/2 + z, K = (y^2 + z^2)/2",
    },
    KindRow {
        name: "heavy top",
        flags: &["--preset", "heavy-top"],
        hash: "#rn=heavy-top",
        sweep: &["--preset", "heavy-top", "--param", "Mgl=0.8:1.2:2"],
        shown: "heavy-top on R^6",
    },
    KindRow {
        name: "so(4)",
        flags: &["--preset", "so4"],
        hash: "#rn=so4",
        sweep: &["--preset", "so4", "--param", "J1=1:1.5:2"],
        shown: "so4 on R^6",
    },
];

fn run(door: &[&str], kind: &KindRow) -> (String, String) {
    let args: Vec<&str> = door.iter().chain(kind.flags).copied().collect();
    let out = casimir(&args);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    assert!(
        out.status.success(),
        "{} × {door:?}: exit {:?}: {stderr}",
        kind.name,
        out.status.code()
    );
    (stdout, stderr)
}

/// A CSV's header and rows.
fn table(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut lines = text.lines();
    let head = lines
        .next()
        .unwrap_or_default()
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect();
    (head, rows)
}

fn column(head: &[String], name: &str) -> usize {
    head.iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {head:?}"))
}

/// A fate label a start of this kind may end with.
fn is_fate(kind: &KindRow, label: &str) -> bool {
    if kind.name == "rigid body" {
        ["+3", "-3"].contains(&label)
    } else {
        label
            .strip_prefix("eq")
            .is_some_and(|k| k.parse::<usize>().is_ok())
    }
}

#[test]
fn simulate_at_a_rate_on_every_kind() {
    for kind in &KINDS {
        let (out, _) = run(&["simulate", "--t-end", "2", "--rate", "10"], kind);
        let (head, rows) = table(&out);
        assert_eq!(rows.len(), 21, "{}: {out}", kind.name);
        let (t, h) = (column(&head, "t"), column(&head, "H"));
        for (i, row) in rows.iter().enumerate() {
            let ti: f64 = row[t].parse().unwrap();
            assert!(
                (ti - i as f64 / 10.0).abs() < 1e-9,
                "{}: t = {ti}",
                kind.name
            );
        }
        let h0: f64 = rows[0][h].parse().unwrap();
        let h1: f64 = rows[20][h].parse().unwrap();
        assert!(
            (h1 - h0).abs() <= 1e-8 * h0.abs(),
            "{}: H {h0} → {h1}",
            kind.name
        );
    }
}

#[test]
fn check_passes_on_every_kind() {
    for kind in &KINDS {
        // The rigid body's checks run the paper's every case at once.
        let flags: &[&str] = if kind.name == "rigid body" {
            &[]
        } else {
            kind.flags
        };
        let row = KindRow { flags, ..*kind };
        let (out, _) = run(&["check"], &row);
        let passed = out.lines().filter(|l| l.starts_with("PASS")).count();
        assert!(passed >= 4, "{}: {out}", kind.name);
        assert!(
            !out.lines().any(|l| l.starts_with("FAIL")),
            "{}: {out}",
            kind.name
        );
    }
}

#[test]
fn fate_of_starts_and_of_a_grid_on_every_kind() {
    for kind in &KINDS {
        for (door, count) in [
            (&["fate", "--n", "8"][..], 8),
            (&["fate", "--grid", "4x8"][..], 32),
        ] {
            let (out, _) = run(door, kind);
            let (head, rows) = table(&out);
            assert_eq!(rows.len(), count, "{} × {door:?}", kind.name);
            let fate = column(&head, "fate");
            // A grid cell whose ray misses a typed level is `off`.
            let on = rows.iter().filter(|r| r[fate] != "off").count();
            let settled = rows.iter().filter(|r| is_fate(kind, &r[fate])).count();
            assert!(
                on >= count / 4 && settled * 4 >= on * 3,
                "{} × {door:?}: {settled} of {on} on the level settled at a point: {out}",
                kind.name
            );
        }
    }
}

#[test]
fn precision_measures_every_kind() {
    for kind in &KINDS {
        let (out, err) = run(&["precision"], kind);
        let (head, rows) = table(&out);
        // A run that fails (on the heavy top RK4 at dt 0.4 blows up, the
        // implicit methods' stages do not converge at dt 0.2 and 0.4) is
        // left out, with its line on stderr.
        assert!(rows.len() >= 40, "{}: {out}", kind.name);
        let (method, dt, error) = (
            column(&head, "method"),
            column(&head, "dt"),
            column(&head, "error"),
        );
        let rk4 = |step: &str| -> f64 {
            rows.iter()
                .find(|r| r[method] == "rk4" && r[dt] == step)
                .map(|r| r[error].parse().unwrap())
                .unwrap_or_else(|| panic!("{}: no rk4 at dt {step}: {out}", kind.name))
        };
        // Halving RK4's step from 0.1 to 0.05 cuts the error at t = 50 by
        // about 2⁴ (more than 4 on every kind).
        assert!(rk4("0.1") > 4.0 * rk4("0.05"), "{}: {out}", kind.name);
        assert!(err.contains("runs against DOP853"), "{}: {err}", kind.name);
    }
}

#[test]
fn sweep_on_every_kind_adds_up() {
    for kind in &KINDS {
        let args: Vec<&str> = ["sweep", "--n", "8"]
            .iter()
            .chain(kind.sweep)
            .copied()
            .collect();
        let out = casimir(&args);
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{}: {}",
            kind.name,
            String::from_utf8_lossy(&out.stderr)
        );
        let (head, rows) = table(&text);
        let (index, fraction) = (column(&head, "index"), column(&head, "fraction"));
        for value in ["0", "1"] {
            let sum: f64 = rows
                .iter()
                .filter(|r| r[index] == value)
                .map(|r| r[fraction].parse::<f64>().unwrap())
                .sum();
            assert!(
                (sum - 1.0).abs() < 1e-9,
                "{} value {value}: {sum}: {text}",
                kind.name
            );
        }
    }
}

#[test]
fn view_takes_every_kind() {
    for kind in &KINDS {
        let args: Vec<&str> = std::iter::once("view")
            .chain(kind.flags.iter().copied())
            .collect();
        let out = casimir(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        // No display here: the system is accepted, then there is no window.
        assert_eq!(out.status.code(), Some(1), "{}: {err}", kind.name);
        assert!(err.contains("no display found"), "{}: {err}", kind.name);
    }
}

fn frames(app: &mut casimir::app::CasimirApp, ctx: &egui::Context, n: usize) {
    for frame in 0..n {
        let input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(1280.0, 800.0),
            )),
            time: Some(frame as f64 / 60.0),
            predicted_dt: 1.0 / 60.0,
            ..Default::default()
        };
        let mut output = ctx.run_ui(input, |ui| app.show(ui, None));
        output.textures_delta.clear();
    }
}

/// The app on every kind: the page's `state()` describes the system shown,
/// the Integrators window measures it, the fate map works on it and the
/// trajectory export is its own.
#[test]
fn the_app_shows_every_kind_through_one_description() {
    for kind in &KINDS {
        let ctx = egui::Context::default();
        let mut app = casimir::app::CasimirApp::paper();
        // A Case III body first, which no window may measure once another
        // system is loaded after it.
        app.load_hash("#case=III");
        app.load_hash(&format!("{}&window=precision&fates=on", kind.hash));
        app.clock = casimir::app::Clock::Fixed(0.05);
        frames(&mut app, &ctx, 4);
        let s = app.shown_state();
        assert_eq!(app.shown_name(), kind.shown, "{}", kind.name);
        let dim = s["variables"].as_array().map_or(0, Vec::len);
        assert_eq!(
            s["x"].as_array().map(Vec::len),
            Some(dim),
            "{}: {s}",
            kind.name
        );
        assert!(
            s["t"].as_f64().is_some_and(|t| t > 0.0),
            "{}: {s}",
            kind.name
        );
        assert_eq!(
            s["case"].is_null(),
            kind.name != "rigid body",
            "{}: {s}",
            kind.name
        );
        // The Hessian window tabulates the rigid body shown, and names any
        // other system shown (never the body loaded before it).
        let (body, other) = app.hessian_body();
        let rigid = kind.name == "rigid body";
        let expected = (!rigid).then(|| kind.shown.to_owned());
        assert_eq!(other, expected, "{}", kind.name);
        let want = if rigid {
            *app.r3().unwrap().setting()
        } else {
            casimir_core::Setting::paper()
        };
        assert_eq!(body, want, "{}", kind.name);
        let measured = app
            .precision
            .measured()
            .expect("the Integrators window measures");
        assert_eq!(measured.dim(), dim, "{}", kind.name);
        assert!(!app.precision.points.is_empty(), "{}", kind.name);
        let map = app.fate_map_state();
        assert!(
            map["computing"].is_object() || map["computing"].is_array() || !map["done"].is_null(),
            "{}: the fate map is not worked on: {map}",
            kind.name
        );
        app.export(&ctx, casimir::export::Kind::Csv);
        let (name, bytes) = app.last_export.clone().expect("exported");
        let text = String::from_utf8(bytes).unwrap();
        let (head, rows) = table(&text);
        assert!(!rows.is_empty(), "{}: {name}", kind.name);
        for v in s["variables"].as_array().unwrap() {
            let v = v.as_str().unwrap();
            let v = if dim == 3 && kind.name == "rigid body" {
                ["x1", "x2", "x3"][["x", "y", "z"].iter().position(|n| *n == v).unwrap_or(0)]
            } else {
                v
            };
            assert!(
                head.iter().any(|h| h == v),
                "{}: {v} not in {head:?}",
                kind.name
            );
        }
    }
}

/// The app's cloud on every kind (on the CPU: no GPU here): made, moving
/// on the shown system's clock, its shares and the unsettled adding up to
/// one.
#[test]
fn the_app_s_cloud_runs_on_every_kind() {
    for kind in &KINDS {
        let ctx = egui::Context::default();
        let mut app = casimir::app::CasimirApp::paper();
        app.load_hash(&format!("{}&cloud=100&seed=ball:0.3", kind.hash));
        app.clock = casimir::app::Clock::Fixed(0.5);
        frames(&mut app, &ctx, 40);
        let cloud = app.cloud_state();
        assert_eq!(cloud["path"], "cpu", "{}: {cloud}", kind.name);
        let n = cloud["n"].as_u64().unwrap_or(0);
        assert!((90..=100).contains(&n), "{}: {cloud}", kind.name);
        assert!(
            cloud["t"].as_f64().is_some_and(|t| t > 1.0),
            "{}: {cloud}",
            kind.name
        );
        let shares: f64 = cloud["fractions"]
            .as_object()
            .unwrap()
            .values()
            .map(|v| v.as_f64().unwrap())
            .sum();
        let settled = cloud["settled"].as_f64().unwrap();
        assert!((shares - settled).abs() < 1e-9, "{}: {cloud}", kind.name);
    }
}

/// `fate --device gpu` on every kind: the rigid body's shader, a typed
/// system's formulas compiled to WGSL, and on ℝⁿ its formulas and field
/// (`src/render/kernels`); the same rows as the CPU's door, and the same
/// fates in all but a few starts (f32 RK4 against f64).
#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn fate_on_the_gpu_on_every_kind() {
    for kind in &KINDS {
        for door in [
            &["fate", "--n", "16", "--t-max", "600"][..],
            &["fate", "--grid", "4x8", "--t-max", "600"][..],
        ] {
            let (cpu, _) = run(door, kind);
            let gpu_door: Vec<&str> = door.iter().chain(&["--device", "gpu"]).copied().collect();
            let (gpu, stderr) = run(&gpu_door, kind);
            assert!(
                stderr.contains("particle-steps/s"),
                "{}: {stderr}",
                kind.name
            );
            let ((head, cpu_rows), (_, gpu_rows)) = (table(&cpu), table(&gpu));
            assert_eq!(cpu_rows.len(), gpu_rows.len(), "{} × {door:?}", kind.name);
            let fate = column(&head, "fate");
            // A grid cell whose ray misses a typed level is `off`.
            let on = gpu_rows.iter().filter(|r| r[fate] != "off").count();
            let settled = gpu_rows.iter().filter(|r| is_fate(kind, &r[fate])).count();
            let same = cpu_rows
                .iter()
                .zip(&gpu_rows)
                .filter(|(a, b)| a[fate] == b[fate])
                .count();
            assert!(
                on > 0 && settled * 4 >= on * 3 && same * 8 >= gpu_rows.len() * 7,
                "{} × {door:?}: {settled} settled, {same} of {} as the CPU's:\n{cpu}\n{gpu}",
                kind.name,
                gpu_rows.len()
            );
        }
    }
}

/// `sweep --device gpu`: the rigid body's sweep and a preset on ℝⁿ's run on
/// the GPU with the CPU's rows (each value's fates, their shares within an
/// eighth); a typed preset's is refused with the reason.
#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn sweep_on_the_gpu_on_every_kind() {
    for kind in &KINDS {
        let cpu_args: Vec<&str> = ["sweep", "--n", "16", "--t-max", "600"]
            .iter()
            .chain(kind.sweep)
            .copied()
            .collect();
        let gpu_args: Vec<&str> = cpu_args
            .iter()
            .chain(&["--device", "gpu"])
            .copied()
            .collect();
        let out = casimir(&gpu_args);
        let err = String::from_utf8_lossy(&out.stderr).into_owned();
        if kind.name.starts_with("typed") {
            assert_eq!(out.status.code(), Some(2), "{}: {err}", kind.name);
            assert!(err.contains("typed preset"), "{}: {err}", kind.name);
            continue;
        }
        assert!(out.status.success(), "{}: {err}", kind.name);
        let gpu = String::from_utf8_lossy(&out.stdout).into_owned();
        let cpu = casimir(&cpu_args);
        let cpu = String::from_utf8_lossy(&cpu.stdout).into_owned();
        let ((head, cpu_rows), (_, gpu_rows)) = (table(&cpu), table(&gpu));
        let (index, fate, fraction) = (
            column(&head, "index"),
            column(&head, "fate"),
            column(&head, "fraction"),
        );
        let shares = |rows: &[Vec<String>]| -> Vec<(String, String, f64)> {
            rows.iter()
                .map(|r| {
                    (
                        r[index].clone(),
                        r[fate].clone(),
                        r[fraction].parse().unwrap(),
                    )
                })
                .collect()
        };
        let (a, b) = (shares(&cpu_rows), shares(&gpu_rows));
        for (i, f, share) in &a {
            let on_gpu = b
                .iter()
                .find(|(j, g, _)| j == i && g == f)
                .map_or(0.0, |r| r.2);
            assert!(
                (share - on_gpu).abs() <= 0.125,
                "{} value {i}, {f}: {share} on the CPU, {on_gpu} on the GPU:\n{cpu}\n{gpu}",
                kind.name
            );
        }
    }
}

/// `screenshot --cloud` with `--device cpu` and `--device gpu`: every kind's
/// picture holds its cloud on both paths (pixels that the picture without a
/// cloud lacks, as many within a factor of three), so neither path forgets
/// a kind.
#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn screenshot_with_its_cloud_on_the_cpu_and_the_gpu_on_every_kind() {
    let dir = std::env::temp_dir();
    for (k, kind) in KINDS.iter().enumerate() {
        let shot = |cloud: &str, device: &str| {
            let path = dir.join(format!(
                "casimir-matrix-{k}-{cloud}-{device}-{}.png",
                std::process::id()
            ));
            let door = [
                "screenshot",
                "--t",
                "0.5",
                "--cloud",
                cloud,
                "--device",
                device,
                "--size",
                "480x270",
                "--out",
                path.to_str().unwrap(),
            ];
            run(&door, kind);
            let image = image::open(&path).unwrap().to_rgba8();
            let _ = std::fs::remove_file(&path);
            image
        };
        let plain = shot("0", "cpu");
        let changed = |image: &image::RgbaImage| {
            image
                .enumerate_pixels()
                .filter(|(x, y, p)| plain.get_pixel(*x, *y) != *p)
                .count()
        };
        let (cpu, gpu) = (changed(&shot("300", "cpu")), changed(&shot("300", "gpu")));
        eprintln!("{}: the cloud's pixels, CPU {cpu}, GPU {gpu}", kind.name);
        assert!(
            cpu > 50 && gpu > 50 && cpu <= 3 * gpu && gpu <= 3 * cpu,
            "{}: the cloud's pixels, CPU {cpu}, GPU {gpu}",
            kind.name
        );
    }
}
