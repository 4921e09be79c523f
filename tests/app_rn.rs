//! The app with a system on ℝⁿ loaded (`#rn=heavy-top`), without a GPU:
//! every door reads the system shown, never the ℝ³ run loaded before it: the
//! page's `state()` top level, the Integrators window, the fate map on a
//! slice of the level (its refinement against the whole grid), and the
//! fates CSV named after the heavy top.

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

use casimir::app::{CasimirApp, Clock};

fn frames(app: &mut CasimirApp, ctx: &egui::Context, n: usize) {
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

fn heavy_top(hash: &str) -> CasimirApp {
    let mut app = CasimirApp::paper();
    app.load_hash(hash);
    app.clock = Clock::Fixed(0.05);
    assert!(app.rn().is_some(), "{:?}", app.notices);
    app
}

/// Steps the ℝⁿ fate map (as the frames do, a short budget at a time) until
/// it has finished `levels` levels.
fn finish_levels(app: &mut CasimirApp, levels: usize) {
    let rn = app.rn().unwrap();
    let (system, x0) = (rn.system.clone(), rn.setting.x0.clone());
    let axes = app.rn_slice.axes();
    let side = casimir::rn::fate_map::LEVELS[levels - 1];
    while app
        .rn_fates
        .done
        .as_ref()
        .is_none_or(|(t, _)| t.grid.is_none_or(|(r, _)| r < side))
    {
        app.rn_fates.step(&system, &x0, axes, 0.02);
    }
    let done = app.rn_fates.done.as_ref().unwrap();
    assert_eq!(done.0.grid, Some((side, side)), "one level at a time");
}

/// The page's `state()` top level is the heavy top's: six variables, its
/// `H`, `K`, `L` against the Staude rotation it nears, no rigid-body case.
#[test]
fn the_state_describes_the_heavy_top_not_the_hidden_body() {
    let ctx = egui::Context::default();
    let mut app = heavy_top("#rn=heavy-top");
    frames(&mut app, &ctx, 20);
    let s = app.shown_state();
    assert_eq!(s["kind"], "poisson");
    assert_eq!(s["name"], "heavy-top on R^6");
    assert_eq!(s["variables"].as_array().unwrap().len(), 6);
    assert_eq!(s["x"].as_array().unwrap().len(), 6);
    assert!(s["case"].is_null() && s["inertia"].is_null(), "{s}");
    assert!(s["t"].as_f64().unwrap() > 0.5, "{s}");
    // The heavy top dissipates |Γ|²'s function C and keeps m·Γ.
    assert_eq!(s["K"].as_array().unwrap().len(), 1, "{s}");
    assert!(s["L"].as_f64().is_some(), "{s}");
    assert_eq!(s["equilibrium"].as_array().unwrap().len(), 6, "{s}");
    let drift = (s["H"].as_f64().unwrap() - s["H0"].as_f64().unwrap()).abs();
    assert!(drift < 1e-8, "{s}");
    // The page's state() is that top level and the rest beside it.
    let page = app.page_state();
    assert_eq!(page["name"], "heavy-top on R^6");
    assert!(page["case"].is_null() && page["rn"].is_object(), "{page}");
    assert_eq!(page["fate_map"]["kind"], "slice");
}

/// The Integrators window measures the heavy top, on its own field,
/// against DOP853, and says so in its title.
#[test]
fn the_integrators_window_measures_the_heavy_top() {
    let ctx = egui::Context::default();
    let mut app = heavy_top("#rn=heavy-top&window=precision");
    assert!(app.precision.open);
    frames(&mut app, &ctx, 6);
    let measured = app.precision.measured().expect("measuring");
    assert_eq!(measured.dim(), 6);
    assert_eq!(measured.kind(), casimir_core::unified::Kind::Poisson);
    assert!(!app.precision.points.is_empty());
    assert!(app.precision.reference_name().contains("DOP853"));
}

/// `fates=on` with the heavy top: its fate map on the slice through x0 is
/// computed over the frames and shown in its window; the fates CSV is the
/// CLI's, named after the heavy top, and holds both Staude rotations'
/// basins.
#[test]
fn the_fates_csv_holds_the_heavy_top_s_two_basins() {
    use casimir::export::Kind;
    let ctx = egui::Context::default();
    let mut app = heavy_top("#rn=heavy-top&fates=on");
    assert!(
        app.notices.iter().all(|n| !n.contains("fates=on")),
        "{:?}",
        app.notices
    );
    app.export(&ctx, Kind::Fates);
    assert!(
        app.export_message
            .as_deref()
            .is_some_and(|m| m.contains("no fate map yet")),
        "{:?}",
        app.export_message
    );
    frames(&mut app, &ctx, 3);
    assert!(app.rn_fates.progress().is_some(), "the frames work on it");
    assert_eq!(app.fate_map_state()["kind"], "slice");
    finish_levels(&mut app, 1);
    frames(&mut app, &ctx, 2);
    app.export(&ctx, Kind::Fates);
    let (name, bytes) = app.last_export.clone().expect("exported");
    assert_eq!(name, "casimir-heavy-top-fates.csv");
    let text = String::from_utf8(bytes).unwrap();
    let head = "i,j,m1,m2,m3,g1,g2,g3,fate,t_settle,e_m1,e_m2,e_m3,e_g1,e_g2,e_g3";
    assert_eq!(text.lines().next(), Some(head));
    assert_eq!(text.lines().count(), 16 * 16 + 1);
    let fates: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(8).unwrap())
        .collect();
    let eq1 = fates.iter().filter(|f| **f == "eq1").count();
    let eq2 = fates.iter().filter(|f| **f == "eq2").count();
    assert!(eq1 > 40 && eq2 > 40 && eq1 + eq2 == 256, "{eq1} {eq2}");
    let state = app.fate_map_state();
    assert_eq!(state["shown"], true);
    assert_eq!(state["done"], serde_json::json!([16, 16]));
    assert!(
        state["fractions"]["eq1"].as_f64().unwrap() > 0.15,
        "{state}"
    );
}

/// The refined levels are the whole grid's fates: 32×32 and 64×64 from the
/// 16×16 one, following only the cells near a boundary, agree with every
/// cell followed (`casimir fate --grid`'s table) on ≥ 99.5 % of the cells.
#[test]
fn the_refined_slice_is_the_whole_grid_s() {
    let mut app = heavy_top("#rn=heavy-top&fates=on");
    finish_levels(&mut app, 3);
    let (refined, followed) = app.rn_fates.done.clone().unwrap();
    let rn = app.rn().unwrap();
    let system = casimir_core::unified::System::Poisson(rn.system.clone(), rn.setting.spec.clone());
    let whole = casimir_core::unified::fates_sliced(
        &system,
        &rn.setting.x0,
        casimir_core::unified::fates::Starts::Grid(64, 64),
        casimir::rn::fate_map::HALF_WIDTH,
        (0, 1),
        casimir::rn::fate_map::T_MAX,
        2,
    )
    .unwrap();
    let agree = refined
        .labels
        .iter()
        .zip(&whole.labels)
        .filter(|(a, b)| a == b)
        .count();
    eprintln!("64×64: {followed} of 4096 cells followed, {agree} agree with the whole grid");
    assert!(agree * 1000 >= 995 * 4096, "{agree} of 4096 agree");
    assert!(
        followed < 4096 / 2,
        "{followed} followed: the refinement saves nothing"
    );
}

/// Runs the "Across a parameter" window's sweep of the system shown over
/// `name` from `a` to `b` (3 values) to the end, and checks its rows are
/// `casimir sweep --preset`'s: the core's sweep with the CLI's defaults.
fn sweep_window(app: &mut CasimirApp, name: &str, a: f64, b: f64) {
    use casimir::live::sweep_job::{FORMULA_RADIUS, FORMULA_STARTS, SweepJob};
    use casimir_core::studies::formula_sweep::{FormulaSweep, Text};
    use casimir_core::sweep::Range;
    use casimir_core::unified::fates::Starts;
    let (system, x0) = app.shown_system().unwrap();
    assert!(SweepJob::formula_parameters(&system).contains(&name.to_owned()));
    app.sweep.formula_parameter = name.to_owned();
    (app.sweep.start, app.sweep.end, app.sweep.count) = (a, b, 3);
    let raw = app.edit.raw.clone();
    app.sweep
        .begin_formula(&system, &x0, &raw, &app.run_setting());
    assert!(app.sweep.error.is_none(), "{:?}", app.sweep.error);
    let clock = std::time::Instant::now();
    while !app.sweep.finished() {
        assert!(clock.elapsed().as_secs() < 600, "the sweep does not finish");
        std::thread::sleep(std::time::Duration::from_millis(20));
        app.sweep.step(None);
    }
    let range = Range {
        start: a,
        end: b,
        count: 3,
    };
    let cli = FormulaSweep {
        text: Text::of(&system).unwrap(),
        gain: system.gain(),
        x0,
        parameter: name.to_owned(),
        range,
        starts: Starts::Count(FORMULA_STARTS),
        radius: FORMULA_RADIUS,
        axes: (0, 1),
        t_max: casimir::live::sweep_job::APP_T_MAX,
    };
    assert_eq!(app.sweep.rows, cli.rows(&[0, 1, 2], 1));
    assert!(app.sweep.rows.iter().all(|r| r.error.is_none()));
}

/// The sweep window on ℝⁿ (the rotor's `k`) and on a typed system (the
/// rigid body typed, its `I2`): computed on a thread, the CLI's rows, and
/// a click on the last value loads the system at that value.
#[test]
fn the_sweep_window_sweeps_the_system_shown() {
    // The rotor on ℝⁿ, then the rigid body typed.
    for (hash, name, a, b) in [
        ("#rn=rotor", "k", 0.2, 0.8),
        ("#system=rigid-body", "I2", 1.2, 3.0),
    ] {
        let mut app = CasimirApp::paper();
        app.load_hash(hash);
        sweep_window(&mut app, name, a, b);
        assert!(app.load_sweep_value(2));
        let (system, _) = app.shown_system().unwrap();
        assert_ne!(
            system.kind(),
            casimir_core::unified::Kind::RigidBody,
            "{hash}"
        );
        let parameters = system.parameters();
        assert!(
            parameters.contains(&(name.to_owned(), b)),
            "{hash}: {parameters:?}"
        );
    }
    // The rigid body built in keeps its own parameters (no formulas).
    let app = CasimirApp::paper();
    let (system, _) = app.shown_system().unwrap();
    assert!(casimir::live::sweep_job::SweepJob::formula_parameters(&system).is_empty());
}

/// The cloud on ℝⁿ (`#rn=heavy-top&cloud=…`): made on the CPU, it follows
/// the heavy top's clock (no ℝ³ run is kept behind it), its particles settle
/// on the Staude rotations, labelled `eq<k>` as `casimir fate` numbers the
/// critical points.
#[test]
fn the_cloud_runs_on_the_heavy_top_s_clock() {
    let ctx = egui::Context::default();
    let mut app = heavy_top("#rn=heavy-top&cloud=300&seed=ball:0.3");
    app.clock = Clock::Fixed(2.0);
    frames(&mut app, &ctx, 60);
    let cloud = app.cloud_state();
    assert_eq!(cloud["path"], "cpu", "{cloud}");
    assert_eq!(cloud["n"], 300, "{cloud}");
    let rn_time = app.rn().unwrap().time;
    let t = cloud["t"].as_f64().unwrap();
    assert!(rn_time > 50.0, "the run moved: t = {rn_time}");
    assert!(
        (t - rn_time).abs() <= casimir_core::fate::SAMPLE_DT,
        "the cloud at {t}, the heavy top at {rn_time}"
    );
    // The one run is the heavy top's: no ℝ³ run ticks behind it.
    assert!(app.r3().is_none(), "no ℝ³ run behind the heavy top");
    let fractions = cloud["fractions"].as_object().unwrap();
    assert!(!fractions.is_empty(), "{cloud}");
    let critical = &app.rn().unwrap().critical;
    for (label, share) in fractions {
        let k: usize = label.strip_prefix("eq").unwrap().parse().unwrap();
        assert!(k >= 1 && share.as_f64().unwrap() > 0.0, "{cloud}");
        if let Some(point) = critical.get(k - 1) {
            assert_eq!(point.stability, casimir_core::custom::Stability::Asymptotic);
        }
    }
    assert!(cloud["settled"].as_f64().unwrap() > 0.5, "{cloud}");
}

/// The slice window shows Theorem 3.4's certified neighbourhood of each
/// Staude rotation: bounded by the saddles' `C`, as `casimir fate --grid`
/// prints it, its certified cells drawn in the rotation's colour.
#[test]
fn the_slice_window_shows_each_rotation_s_certified_neighbourhood() {
    let ctx = egui::Context::default();
    let mut app = heavy_top("#rn=heavy-top&fates=on");
    frames(&mut app, &ctx, 3);
    let hoods = app.rn_slice.certified.hoods();
    assert_eq!(hoods.len(), 2, "both rotations");
    for hood in hoods {
        assert!(
            (hood.casimir_bound + 2.257_006).abs() < 1e-6,
            "{}",
            casimir::rn::certified::describe(hood)
        );
        let n = hood.count();
        assert!(
            n >= 4 && n < hood.on_level(),
            "{}",
            casimir::rn::certified::describe(hood)
        );
        let code = hood.index + 1;
        let [r, g, b] = casimir::cloud::fate_map::FATE_COLORS[code].map(|c| (c * 255.0) as u8);
        let coloured = casimir::rn::certified::pixels(hood)
            .iter()
            .filter(|p| **p == [r, g, b, 255])
            .count();
        // Every certified cell but the rotation's own (drawn dark).
        assert_eq!(
            coloured + 1,
            n,
            "{}",
            casimir::rn::certified::describe(hood)
        );
    }
    // The page's state() reports them under the fate map.
    let map = app.fate_map_state();
    let listed = map["certified"].as_array().expect("certified");
    assert_eq!(listed.len(), 2, "{map}");
    for (h, hood) in listed.iter().zip(app.rn_slice.certified.hoods()) {
        assert_eq!(h["fate"], hood.label.as_str(), "{map}");
        assert_eq!(h["cells"], hood.count(), "{map}");
        assert!(
            (h["casimir_bound"].as_f64().unwrap() + 2.257_006).abs() < 1e-6,
            "{map}"
        );
    }
}

/// The PNG export and the recording are named after the heavy top shown,
/// not after the rigid-body run loaded before it (they were, while that run
/// was kept behind the heavy top).
#[test]
fn exports_are_named_after_the_heavy_top_shown() {
    use casimir::export::Kind;
    let ctx = egui::Context::default();
    let mut app = heavy_top("#rn=heavy-top");
    frames(&mut app, &ctx, 3);
    let t = app.live().time().floor();
    assert!(t > 0.0, "the run moved: t = {t}");
    assert_eq!(
        app.shown_file_name(Kind::Png),
        format!("casimir-heavy-top-t{t}.png")
    );
    let named = std::rc::Rc::new(std::cell::RefCell::new(String::new()));
    let seen = std::rc::Rc::clone(&named);
    app.on_record = Some(Box::new(move |_, name| {
        *seen.borrow_mut() = name.to_owned();
        Ok(format!("recording {name}"))
    }));
    app.apply(&ctx, casimir::ui::panel::Action::Record(2.0));
    assert_eq!(*named.borrow(), format!("casimir-heavy-top-t{t}.webm"));
}

/// A typed system loaded before the heavy top is gone from the page's
/// `state()` once the heavy top is shown: no `system` of formulas, and the
/// views laid out for the heavy top, not for a typed level's one view.
#[test]
fn the_state_forgets_the_typed_system_loaded_before() {
    let mut app = CasimirApp::paper();
    app.load_hash("#system=maxwell-bloch");
    assert!(!app.system_state().is_null(), "the typed system is shown");
    assert_eq!(app.layout_state()["views"], "one");
    app.load_hash("#rn=heavy-top");
    assert!(app.rn().is_some(), "{:?}", app.notices);
    assert!(app.system_state().is_null(), "{}", app.system_state());
    assert_eq!(app.layout_state()["views"], "side by side");
}

/// The page's `state().layout` says "one" view where the system shown is
/// drawn in one (a system on ℝⁿ with one triple, the rotor on ℝ³), and
/// two for the heavy top, whatever was loaded before.
#[test]
fn the_layout_counts_the_views_of_the_system_shown() {
    let mut app = CasimirApp::paper();
    app.load_hash("#rn=rotor");
    assert!(app.rn().is_some(), "{:?}", app.notices);
    assert!(app.shown_run().one_view());
    assert_eq!(app.layout_state()["views"], "one");
    app.load_hash("#system=maxwell-bloch");
    app.load_hash("#rn=heavy-top");
    assert!(!app.shown_run().one_view());
    assert_eq!(app.layout_state()["views"], "side by side");
}
