//! The app without a GPU: a frame of the whole window (panel, plots, the 3D
//! area left blank) run in an `egui::Context`. A value given on the command
//! line or in the URL is shown as given and never changed by the panel's
//! widget ranges (which used to clamp it on the first frame and restart the run).

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

use casimir::app::{CasimirApp, Clock};
use casimir::params::RawSetting;

fn frames(app: &mut CasimirApp, n: usize) {
    let ctx = egui::Context::default();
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

fn app_with(raw: RawSetting, t: f64) -> CasimirApp {
    let setting = raw.build().expect("valid");
    let mut app = CasimirApp::new(setting).expect("valid");
    app.run = casimir::live::Live::from(
        casimir::native::headless::run_until(setting, t, casimir::app::TRAIL_CAPACITY)
            .expect("runs"),
    );
    app.playing = false;
    app.clock = Clock::Fixed(0.0);
    app
}

#[test]
fn values_outside_the_widget_ranges_are_kept_as_given() {
    for raw in [
        RawSetting {
            gain: 200.0,
            ..RawSetting::default()
        },
        RawSetting {
            rtol: 1e-15,
            ..RawSetting::default()
        },
        RawSetting {
            atol: 0.5,
            ..RawSetting::default()
        },
        RawSetting {
            inertia: [2000.0, 1.5, 1.0],
            ..RawSetting::default()
        },
        RawSetting {
            x0: [150.0, 0.2, 0.175],
            ..RawSetting::default()
        },
        RawSetting {
            integrator: casimir_core::MethodKind::Rk4,
            dt: 7.0,
            ..RawSetting::default()
        },
        RawSetting {
            case: casimir_core::CaseKind::III,
            m0: Some(20.0),
            ..RawSetting::default()
        },
    ] {
        let mut app = app_with(raw.clone(), 0.5);
        let before = *app.r3().unwrap().setting();
        let t = app.r3().unwrap().sim().time();
        frames(&mut app, 3);
        assert_eq!(
            *app.r3().unwrap().setting(),
            before,
            "{raw:?}: the setting changed"
        );
        assert_eq!(
            app.r3().unwrap().sim().time(),
            t,
            "{raw:?}: the run restarted"
        );
        assert_eq!(
            app.edit.raw.build(),
            Ok(before),
            "{raw:?}: the panel's copy changed"
        );
    }
}

#[test]
fn a_blown_up_step_pauses_the_viewer_with_its_message() {
    let raw = RawSetting {
        integrator: casimir_core::MethodKind::Rk4,
        dt: 200.0,
        ..RawSetting::default()
    };
    let mut app = CasimirApp::new(raw.build().unwrap()).unwrap();
    app.clock = Clock::Fixed(0.1);
    app.time_scale = 4000.0;
    frames(&mut app, 3);
    assert!(!app.playing, "paused");
    let error = app.r3().unwrap().error.clone().expect("a message");
    assert!(
        error.contains("energy drifted") && error.contains("reset"),
        "{error}"
    );
}

/// A custom system from the URL runs, finds its equilibria and meshes its
/// level surfaces within a few frames; a bad formula typed afterwards is shown
/// beside its field and the last valid system keeps running.
#[test]
fn a_custom_system_runs_and_a_bad_formula_keeps_the_last_valid_one() {
    let mut app = CasimirApp::paper();
    app.clock = Clock::Fixed(0.05);
    let (raw, notices) = casimir::hash::parse("#system=maxwell-bloch&cloud=200&seed=ball:0.3");
    assert!(notices.is_empty(), "{notices:?}");
    app.edit.raw = raw;
    app.apply_edit();
    assert!(app.edit.error.is_none(), "{:?}", app.edit.error);
    assert!(app.r3().unwrap().spec().is_some(), "the custom system runs");
    frames(&mut app, 40);
    assert!(app.r3().unwrap().sim().time() > 1.0);
    let state = app.system_state();
    assert_eq!(state["H"], "x^2/2 + z");
    let equilibria = state["equilibria"]
        .as_array()
        .expect("found within 40 frames");
    assert_eq!(equilibria.len(), 1, "{state}");
    assert_eq!(equilibria[0]["stability"], "asymptotically stable");
    assert!(app.levels.energy.is_some() && app.levels.casimir.is_some());
    let cloud = app.cloud_state();
    assert_eq!(cloud["path"], "cpu", "{cloud}");
    assert_eq!(cloud["n"], 200);
    // H does not change along the run (Lemma 2.2) and K falls.
    let s = app.r3().unwrap().sim().sample();
    assert!((s.h - app.r3().unwrap().sim().initial_energy()).abs() < 1e-9);
    assert!(s.c0 < 0.26);
    // A link reproduces the system.
    let link = app.link();
    let (again, notices) = casimir::hash::parse(&link);
    assert!(notices.is_empty(), "{notices:?}");
    assert_eq!(again.system, app.edit.raw.system);
    // A bad formula: named, with its column; the run goes on.
    let t = app.r3().unwrap().sim().time();
    let mut bad = app.edit.raw.clone();
    if let Some(spec) = bad.system.as_mut() {
        spec.hamiltonian = "x^2/2 + ".to_owned();
    }
    app.edit.raw = bad;
    app.apply_edit();
    let error = app.edit.error.clone().expect("an error");
    assert_eq!(error.key, casimir::params::Field::Hamiltonian);
    assert!(error.message.contains("column 9"), "{}", error.message);
    frames(&mut app, 5);
    assert!(
        app.r3().unwrap().sim().time() > t,
        "the last valid system keeps running"
    );
    assert_eq!(
        app.r3().unwrap().spec().expect("custom").hamiltonian,
        "x^2/2 + z"
    );
    // Back to the rigid body.
    app.edit.raw.system = None;
    app.apply_edit();
    assert!(app.r3().unwrap().spec().is_none() && app.system_state().is_null());
}

/// The fate map exports as `casimir fate` writes it, once a level is done;
/// before that the export says why not.
#[test]
fn the_fate_map_exports_once_a_level_is_done() {
    use casimir::export::Kind;
    let mut app = CasimirApp::paper();
    let ctx = egui::Context::default();
    app.export(&ctx, Kind::Fates);
    assert!(app.last_export.is_none());
    assert!(
        app.export_message
            .as_deref()
            .is_some_and(|m| m.contains("no fate map yet")),
        "{:?}",
        app.export_message
    );
    let setting = *app.r3().unwrap().setting();
    while app.fate_map.done.is_none() {
        app.fate_map.step(&setting, 10.0);
    }
    let (rows, cols, _) = app.fate_map.outcomes_done().expect("a level");
    assert_eq!((rows, cols), casimir::fate_map::LEVELS[0]);
    app.export(&ctx, Kind::Fates);
    let (name, bytes) = app.last_export.clone().expect("exported");
    assert_eq!(name, "casimir-case-I-fates.csv");
    let text = String::from_utf8(bytes).unwrap();
    assert_eq!(text.lines().next(), Some("i,j,x1,x2,x3,fate,t_settle"));
    assert_eq!(text.lines().count(), rows * cols + 1);
    // Row and column of each line, row by row.
    let last: Vec<&str> = text.lines().last().unwrap().split(',').collect();
    assert_eq!(last[..2], [(rows - 1).to_string(), (cols - 1).to_string()]);
    // Case I: every start of the grid (none on an axis) ends on one of the
    // minor axis's ends.
    let fates: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(5).unwrap())
        .collect();
    assert!(fates.iter().all(|f| *f == "+3" || *f == "-3"), "{fates:?}");
    assert!(fates.contains(&"+3") && fates.contains(&"-3"));
}

/// `fates=on` for a typed system: the map of its level is computed over the
/// frames (the first level, 16×32, of the rigid body typed as formulas: both
/// minor ends, nothing grey), with no notice; `tests/formulas_gpu/typed.rs` draws it.
#[test]
fn a_typed_system_s_fate_map_is_drawn_on_its_level() {
    let mut app = CasimirApp::paper();
    app.load_hash("#system=rigid-body&fates=on");
    app.clock = Clock::Fixed(0.0);
    for _ in 0..400 {
        frames(&mut app, 1);
        if app.typed_fates.done.is_some() && app.levels.energy.is_some() {
            break;
        }
    }
    assert!(
        app.notices.iter().all(|n| !n.contains("fates=on")),
        "{:?}",
        app.notices
    );
    let done = app.typed_fates.done.as_ref().expect("a level of the map");
    assert_eq!(done.size, casimir::custom::fate_map::LEVELS[0]);
    assert_eq!(done.counts[0], 0, "{:?}", done.counts);
    assert!(
        done.counts[2] > 100 && done.counts[3] > 100,
        "{:?}",
        done.counts
    );
    // The page's state().fate_map reports it.
    let state = app.fate_map_state();
    assert_eq!(state["typed"], true);
    assert_eq!(state["done"], serde_json::json!([16, 32]));
    assert_eq!(state["counts"][2], done.counts[2]);
    // Its fates CSV is `casimir fate --grid 16x32`'s, byte for byte.
    let ctx = egui::Context::default();
    app.export(&ctx, casimir::export::Kind::Fates);
    let (name, bytes) = app.last_export.clone().expect("exported");
    assert_eq!(name, "casimir-custom-fates.csv");
    let preset = casimir_core::custom::Preset::named("rigid-body").unwrap();
    let x0 = preset.x0.map(|v| v.to_string()).join(",");
    let mut args = vec![
        "fate",
        "--grid",
        "16x32",
        "--hamiltonian",
        preset.hamiltonian,
    ];
    args.extend(["--casimir", preset.casimir]);
    let x0 = format!("--x0={x0}");
    args.push(&x0);
    let params: Vec<String> = preset
        .parameters
        .iter()
        .map(|(name, value)| format!("{name}={value}"))
        .collect();
    for p in &params {
        args.extend(["--param", p]);
    }
    args.extend(["--phi", preset.phi]);
    let (app_csv, cli_csv) = (String::from_utf8(bytes).unwrap(), cli_stdout(&args));
    assert_eq!(app_csv.lines().count(), 16 * 32 + 1);
    assert_eq!(app_csv, cli_csv);
}

/// Maxwell–Bloch from the start where its attractor is a point with `∇C = 0`
/// (`(√(2h), 0, 0)`, h = 0.28, which SciPy's DOP853 reaches from
/// (0.6, 0.3, 0.1)): the page's `state().system.equilibria` lists it as
/// asymptotically stable, and the run goes there.
#[test]
fn the_page_lists_the_equilibrium_where_grad_c_vanishes() {
    let mut app = CasimirApp::paper();
    app.clock = Clock::Fixed(0.05);
    let (raw, notices) = casimir::hash::parse("#system=maxwell-bloch&x0=0.6,0.3,0.1");
    assert!(notices.is_empty(), "{notices:?}");
    app.edit.raw = raw;
    app.apply_edit();
    frames(&mut app, 40);
    let state = app.system_state();
    let equilibria = state["equilibria"]
        .as_array()
        .expect("found within 40 frames");
    let end = (2.0_f64 * 0.28).sqrt();
    let listed = equilibria.iter().find(|e| {
        let x: Vec<f64> = e["x"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        (x[0] - end).abs() < 1e-6 && x[1].abs() < 1e-6 && x[2].abs() < 1e-6
    });
    let listed = listed.unwrap_or_else(|| panic!("(√(2h), 0, 0) not in {state}"));
    assert_eq!(listed["stability"], "asymptotically stable", "{state}");
}

/// The "Across a parameter" window fills in Case III's curve over the frames
/// and a value of it loads that setting with its fate map.
#[test]
fn the_sweep_window_fills_in_and_loads_a_value() {
    let (raw, notices) = casimir::hash::parse("#case=III&m0=0.6&inertia=4,1.5,1&x0=0.5,0.1,-0.08");
    assert!(notices.is_empty(), "{notices:?}");
    let mut app = app_with(raw, 1.0);
    app.sweep.open = true;
    app.sweep.start = 0.3;
    app.sweep.end = 0.9;
    app.sweep.count = 3;
    app.sweep.begin(app.run.r3().unwrap().setting());
    let mut n = 0;
    while !app.sweep.finished() {
        frames(&mut app, 1);
        n += 1;
        assert!(n < 20_000, "the window's sweep does not finish");
    }
    assert!(n > 3, "finished in {n} frames: not spread over frames");
    let fates: Vec<&str> = app
        .sweep
        .rows
        .iter()
        .filter(|r| r.index == 2)
        .map(|r| r.fate.as_str())
        .collect();
    assert_eq!(fates, ["+1", "-1"], "{:?}", app.sweep.rows);
    assert!(app.load_sweep_value(0));
    assert_eq!(
        app.r3().unwrap().setting().case,
        casimir_core::Case::III { m0: 0.3 }
    );
    assert!(app.edit.raw.fate_map, "the loaded value shows its fate map");
    assert!(!app.load_sweep_value(7));
}

/// A typed system whose `H` holds functions (so the viewer's map runs in
/// lock step over blocks): its first level's fates CSV is `casimir fate
/// --grid 16x32`'s, byte for byte (the CLI takes blocks too; a cell of
/// either is `classify`'s to the bit).
#[test]
fn a_typed_map_in_lock_step_is_the_command_line_s() {
    let h = "x^2/8+y^2/3+z^2/2+sin(x)*exp(-y^2)/10+abs(z)/20";
    let k = "(x^2+y^2+z^2)/2";
    let x0 = "0.4,-0.3,0.6";
    let enc = |s: &str| -> String {
        s.bytes()
            .map(|b| {
                if b.is_ascii_alphanumeric() || b == b'.' {
                    char::from(b).to_string()
                } else {
                    format!("%{b:02X}")
                }
            })
            .collect()
    };
    let mut app = CasimirApp::paper();
    app.load_hash(&format!("#H={}&K={}&x0={x0}&fates=on", enc(h), enc(k)));
    app.clock = Clock::Fixed(0.0);
    for _ in 0..2000 {
        frames(&mut app, 1);
        if app.typed_fates.done.is_some() {
            break;
        }
    }
    assert!(app.notices.is_empty(), "{:?}", app.notices);
    let done = app.typed_fates.done.as_ref().expect("a level of the map");
    assert_eq!(done.size, casimir::custom::fate_map::LEVELS[0]);
    let ctx = egui::Context::default();
    app.export(&ctx, casimir::export::Kind::Fates);
    let (_, bytes) = app.last_export.clone().expect("exported");
    let x0 = format!("--x0={x0}");
    let cli_csv = cli_stdout(&[
        "fate",
        "--grid",
        "16x32",
        "--hamiltonian",
        h,
        "--casimir",
        k,
        &x0,
    ]);
    let app_csv = String::from_utf8(bytes).unwrap();
    assert_eq!(app_csv.lines().count(), 16 * 32 + 1);
    assert!(app_csv.contains(",eq"), "some cells settle");
    assert_eq!(app_csv, cli_csv);
}

/// What `casimir ARGS` prints, once it succeeded.
fn cli_stdout(args: &[&str]) -> String {
    let cli = std::process::Command::new(env!("CARGO_BIN_EXE_casimir"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        cli.status.success(),
        "{}",
        String::from_utf8_lossy(&cli.stderr)
    );
    String::from_utf8(cli.stdout).unwrap()
}
