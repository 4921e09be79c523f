//! The panel, clicked and typed into with egui_kittest (no GPU): Run/Pause,
//! Step and Reset; a bad inertia typed into its field shows its message beside
//! it and the last valid run keeps going; choosing Case III shows the M₀ field;
//! Space and R do what the buttons do.

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

use casimir::app::{CasimirApp, Clock};
use egui_kittest::Harness;
use egui_kittest::kittest::NodeT as _;
use egui_kittest::kittest::Queryable as _;

fn harness() -> Harness<'static, CasimirApp> {
    harness_of_size(1280.0, 900.0)
}

/// The paper's app on a fixed clock, in a window of `w` × `h` points.
fn harness_of_size(w: f32, h: f32) -> Harness<'static, CasimirApp> {
    let mut app = CasimirApp::paper();
    app.clock = Clock::Fixed(0.01);
    let mut harness = Harness::builder()
        .with_size(egui::vec2(w, h))
        .build_ui_state(|ui, app: &mut CasimirApp| app.show(ui, None), app);
    harness.run_steps(2);
    harness
}

#[test]
fn run_pause_step_and_reset() {
    let mut h = harness();
    assert!(h.state().playing);
    h.get_by_label("Pause").click();
    h.run_steps(2);
    assert!(!h.state().playing, "Pause pauses");
    let t = h.state().r3().unwrap().sim().time();
    h.run_steps(3);
    assert_eq!(
        h.state().r3().unwrap().sim().time(),
        t,
        "paused time stands still"
    );
    h.get_by_label("Step").click();
    h.run_steps(2);
    assert!(
        h.state().r3().unwrap().sim().time() > t,
        "Step takes a step"
    );
    assert!(!h.state().playing);
    h.get_by_label("Run").click();
    h.run_steps(3);
    assert!(h.state().playing);
    let before = h.state().r3().unwrap().sim().time();
    h.get_by_label("Reset").click();
    h.step();
    let after = h.state().r3().unwrap().sim().time();
    assert!(
        after < before && after <= 0.2 + 1e-9,
        "Reset restarts at t = 0: {before} → {after}"
    );
}

#[test]
fn space_and_r_are_the_buttons() {
    let mut h = harness();
    h.key_press(egui::Key::Space);
    h.run_steps(2);
    assert!(!h.state().playing, "Space pauses");
    h.key_press(egui::Key::Space);
    h.run_steps(12);
    assert!(h.state().playing, "Space runs");
    assert!(h.state().r3().unwrap().sim().time() > 0.0);
    let before = h.state().r3().unwrap().sim().time();
    h.key_press(egui::Key::R);
    h.step();
    // Reset, then at most two frames' advance of 0.01 s × 10 t/s.
    let after = h.state().r3().unwrap().sim().time();
    assert!(
        before > 1.0 && after <= 0.2 + 1e-9,
        "R resets: {before} → {after}"
    );
}

#[test]
fn a_bad_inertia_is_named_beside_its_field_and_the_run_keeps_going() {
    let mut h = harness();
    // Focus the field (its text is selected), type over it, press Enter.
    h.get_by_label("I₂").focus();
    h.run_steps(2);
    h.get_by_label("I₂").type_text("-1");
    h.step();
    h.key_press(egui::Key::Enter);
    h.run_steps(3);
    let error = h.state().edit.error.clone().expect("the field's error");
    assert_eq!(error.key, casimir::params::Field::Inertia, "{error:?}");
    assert_eq!(h.state().edit.raw.inertia[1], -1.0, "shown as typed");
    h.get_by_label_contains("I2 = -1 must be a positive finite number");
    // The last valid run keeps its setting and goes on.
    assert_eq!(h.state().r3().unwrap().setting().inertia, [4.0, 1.5, 1.0]);
    let t = h.state().r3().unwrap().sim().time();
    h.run_steps(3);
    assert!(h.state().r3().unwrap().sim().time() > t);
}

#[test]
fn case_iii_shows_the_m0_field() {
    let mut h = harness();
    assert!(h.query_by_label("M₀").is_none(), "Case I has no M₀");
    h.get_by_value("Case I: C = C₀, to the minor axis").click();
    h.run_steps(2);
    h.get_by_label("Case III: C = C₃, to the major axis")
        .click();
    h.run_steps(3);
    h.get_by_label("M₀");
    assert_eq!(h.state().r3().unwrap().setting().case.name(), "III");
    assert_eq!(h.state().r3().unwrap().setting().case.m0(), Some(0.6));
}

#[test]
fn the_custom_system_is_typed_into_its_fields_and_errors_are_shown_beside_them() {
    let mut h = harness();
    assert!(
        h.query_by_label("H =").is_none(),
        "the rigid body has no formula fields"
    );
    h.get_by_label("Custom ℝ³").click();
    h.run_steps(3);
    assert!(h.state().r3().unwrap().spec().is_some(), "custom runs");
    // The rigid body as formulas: its equilibria are the six axis ends.
    h.run_steps(40);
    assert_eq!(h.state().levels.equilibria.as_ref().map(Vec::len), Some(6));
    assert_eq!(
        h.query_all_by_label_contains("asymptotically stable")
            .count(),
        2,
        "±minor axis"
    );
    // Type a bad K: its message, with the column, appears beside it.
    h.get_by_label("K =").focus();
    h.run_steps(2);
    // The text is appended to the field's: "(x^2 + y^2 + z^2)/2 + /".
    h.get_by_label("K =").type_text(" + /");
    h.run_steps(3);
    let error = h.state().edit.error.clone().expect("the field's error");
    assert_eq!(error.key, casimir::params::Field::Casimir, "{error:?}");
    assert_eq!(
        h.state().edit.raw.system.as_ref().expect("custom").casimir,
        "(x^2 + y^2 + z^2)/2 + /"
    );
    h.get_by_label_contains(&error.message);
    assert!(error.message.contains("at column 23"), "{}", error.message);
    assert_eq!(
        h.state().r3().unwrap().spec().expect("custom").casimir,
        "(x^2 + y^2 + z^2)/2",
        "the last valid system keeps running"
    );
}

/// The controls of the panel as it stands, without an explanation: each
/// control's tooltip (`on_hover_text`) is also its accessible description, so
/// a button, box, field or menu without one has none.
fn controls_without_tooltips(h: &Harness<'static, CasimirApp>) -> Vec<String> {
    use egui::accesskit::Role;
    let interactive = |role: Role| {
        matches!(
            role,
            Role::Button
                | Role::CheckBox
                | Role::RadioButton
                | Role::SpinButton
                | Role::ComboBox
                | Role::Slider
                | Role::TextInput
                | Role::MultilineTextInput
        )
    };
    // egui_plot's legend entries (a click shows or hides that curve) take no
    // tooltip of ours; the plots show values under the pointer instead.
    let legend = |role: Role, label: &str| {
        role == Role::CheckBox
            && (["C", "L", "x₁", "x₂", "x₃", "|H − H₀|/H₀", "|x − x_h|"].contains(&label)
                || label.starts_with("σ = "))
    };
    h.query_all(egui_kittest::kittest::by().predicate(move |n| {
        interactive(n.role()) && !legend(n.role(), &n.label().unwrap_or_default())
    }))
    .filter(|n| {
        n.accesskit_node()
            .description()
            .is_none_or(|d| d.trim().is_empty())
    })
    .map(|n| {
        let node = n.accesskit_node();
        format!(
            "{:?} '{}'",
            node.role(),
            node.label().or_else(|| node.value()).unwrap_or_default()
        )
    })
    .collect()
}

/// Fails with the list of the controls found without a tooltip.
fn assert_all_explained(mut missing: Vec<String>) {
    missing.sort();
    missing.dedup();
    assert!(
        missing.is_empty(),
        "{} controls without a tooltip: {missing:#?}",
        missing.len()
    );
}

#[test]
fn every_control_says_what_it_does() {
    let mut h = harness();
    // The cloud's controls, and the ball's radius.
    h.get_by_label("show a cloud of particles").click();
    h.run_steps(3);
    h.get_by_label("ball around x₀").click();
    h.run_steps(3);
    let mut missing = controls_without_tooltips(&h);
    // The custom system's fields, parameters and equilibria list.
    h.get_by_label("Custom ℝ³").click();
    h.run_steps(3);
    missing.extend(controls_without_tooltips(&h));
    assert_all_explained(missing);
}

#[test]
fn the_phone_layouts_controls_say_what_they_do_too() {
    let mut h = harness_of_size(390.0, 844.0);
    let mut missing = controls_without_tooltips(&h);
    h.get_by_label("Settings").click();
    h.run_steps(3);
    missing.extend(controls_without_tooltips(&h));
    assert_all_explained(missing);
}

#[test]
fn window_hessian_opens_the_erratum_side_by_side() {
    let mut h = harness();
    h.state_mut()
        .load_hash("#case=III&m0=0.6&inertia=4,1.5,1&x0=0.5,0.1,-0.08&window=hessian");
    h.run_steps(3);
    assert!(h.state().hessian_open);
    h.get_by_label("as printed (§4)");
    // M₀ = 0.6: printed 8M₀² = 2.88, measured and corrected 2M₀² = 0.72.
    h.get_by_label("8M₀² = 2.880000");
    h.get_by_label("0.720000");
    h.get_by_label("2M₀² = 0.720000");
    assert!(
        h.query_by_label_contains("The printed (1,1) entry is 4.000× the measured one")
            .is_some()
    );
}

/// Every label of the window whose text holds a non-finite number (`NaN`,
/// `inf`), as a word.
fn non_finite_text(h: &Harness<'static, CasimirApp>) -> Vec<String> {
    let bad = |text: &str| {
        text.split(|c: char| c.is_whitespace() || "(),=:;[]{}".contains(c))
            .any(|w| {
                matches!(
                    w.trim_start_matches(['-', '+']),
                    "NaN" | "nan" | "inf" | "∞"
                )
            })
    };
    // A label's text is its accesskit label or value.
    let text = |n: &egui_kittest::Node<'_>| {
        let node = n.accesskit_node();
        [node.label(), node.value()]
            .into_iter()
            .flatten()
            .collect::<Vec<_>>()
            .join(" ")
    };
    h.query_all(egui_kittest::kittest::by().predicate(move |n| {
        bad(&format!(
            "{} {}",
            n.label().unwrap_or_default(),
            n.value().unwrap_or_default()
        ))
    }))
    .map(|n| text(&n))
    .collect()
}

/// No NaN or inf anywhere in the window, for every gallery entry and every
/// preset (a typed system's `L` once read `NaN`, and `|x − x_e|` a dash, for
/// Maxwell–Bloch converging to a stable equilibrium); a typed system's `L`
/// and `x_e` are shown. The check itself finds a planted `NaN` label.
#[test]
fn no_nan_or_inf_in_the_window_for_any_gallery_entry_or_preset() {
    let mut links: Vec<String> = casimir::gallery::GALLERY
        .iter()
        .map(|e| e.hash.to_owned())
        .collect();
    links.extend(
        casimir_core::custom::PRESETS
            .iter()
            .map(|p| format!("#system={}", p.key)),
    );
    links.push("#system=maxwell-bloch&x0=0.5,0.6,-0.4".to_owned());
    // A few random systems of the grammar: quadratic Hamiltonians with
    // seeded coefficients, and the rigid body's Casimir or a quartic one.
    let mut seed = 11u64;
    let mut pick = |options: &[&'static str]| {
        seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        options[((seed >> 33) % options.len() as u64) as usize]
    };
    for _ in 0..4 {
        let [a, b, c, d] = [(); 4].map(|()| pick(&["0.5", "1", "2", "3"]));
        let k = pick(&["(x^2 + y^2 + z^2)/2", "(x^2 + y^2 + z^2)^2/4"]);
        links.push(format!(
            "#H={a}*x^2/2 + {b}*y^2/2 + {c}*z^2/2 + {d}*x*y&K={k}&x0=0.3,-0.2,0.5"
        ));
    }
    for link in &links {
        let mut h = harness();
        h.state_mut().load_hash(link);
        h.run_steps(40);
        assert_eq!(non_finite_text(&h), Vec::<String>::new(), "{link}");
        assert!(
            h.state().r3().is_some_and(|r| r.spec().is_some()) || !link.starts_with("#H="),
            "{link}: not loaded: {:?}",
            h.state().notices
        );
        if link.starts_with("#system=") {
            assert!(h.query_by_label("x_e").is_some(), "{link}: no x_e shown");
        }
    }
    let mut planted = Harness::builder()
        .with_size(egui::vec2(200.0, 100.0))
        .build_ui_state(
            |ui, _: &mut CasimirApp| {
                casimir::fonts::ensure(ui.ctx());
                ui.label("L");
                ui.label(format!("{:.3e}", f64::NAN));
            },
            CasimirApp::paper(),
        );
    planted.run_steps(4);
    let found = non_finite_text(&planted);
    assert!(
        !found.is_empty() && found.iter().all(|t| t == "NaN"),
        "{found:?}"
    );
}

/// System → Poisson ℝⁿ runs the heavy top: time advances, `H` and `|Γ|²`
/// stay, the critical points are listed with their verdicts; as a typed
/// matrix, an entry that breaks antisymmetry is refused with the entry
/// named and the last valid run goes on.
#[test]
fn a_system_on_rn_is_chosen_run_and_a_bad_entry_refused() {
    let mut h = harness();
    h.get_by_label("Poisson ℝⁿ").click();
    h.run_steps(3);
    let rn = h.state().rn().expect("a run on R^n");
    assert_eq!(rn.setting.preset, Some("heavy-top"));
    assert_eq!(rn.system.dim(), 6);
    h.run_steps(30);
    let rn = h.state().rn().unwrap();
    assert!(rn.time > 1.0, "time advances: {}", rn.time);
    let (first, now) = (&rn.samples[0], rn.current());
    assert!((now.h - first.h).abs() < 1e-8 * first.h.abs());
    assert!((now.k[0] - first.k[0]).abs() < 1e-8);
    assert!(now.c < first.c, "C falls: {} → {}", first.c, now.c);
    assert!(
        h.query_all_by_label_contains("asymptotically stable")
            .count()
            >= 1
    );
    h.get_by_label_contains("|ΔH|/|H|");
    h.get_by_label_contains("The paper's §2 checks: 4 of 4 pass");
    h.get_by_value("se3").click();
    h.run_steps(2);
    h.get_by_label("typed").click();
    h.run_steps(3);
    assert_eq!(h.state().edit.raw.rn.as_ref().unwrap().structure, "typed");
    // Π[1][2] (a TextEdit's value shows on its node and its text's).
    h.get_all_by_value("-m3").next().unwrap().focus();
    h.run_steps(2);
    h.get_all_by_value("-m3").next().unwrap().type_text("+1");
    h.run_steps(3);
    let error = h.state().edit.error.clone().expect("the entry's error");
    assert_eq!(error.key, casimir::params::Field::Poisson, "{error:?}");
    h.get_by_label_contains("Π is not antisymmetric: Π[1][2]");
    let t = h.state().rn().unwrap().time;
    h.run_steps(3);
    assert!(
        h.state().rn().unwrap().time > t,
        "the last valid run goes on"
    );
    h.get_by_label("Rigid body").click();
    h.run_steps(3);
    assert!(h.state().rn().is_none(), "back to the rigid body");
}

/// A system on ℝⁿ in every layout: the heavy top on a phone (one view),
/// a tablet in portrait (the top above, Π and Γ side by side under it) and
/// the desktop runs, its time advancing, with no panic and no NaN shown.
#[test]
fn a_system_on_rn_runs_in_every_layout() {
    for (w, h, mode) in [
        (390.0, 844.0, "phone"),
        (820.0, 1180.0, "tablet"),
        (1280.0, 900.0, "desktop"),
    ] {
        let mut harness = harness_of_size(w, h);
        harness.state_mut().load_hash("#rn=heavy-top");
        harness.run_steps(20);
        let app = harness.state();
        assert_eq!(app.layout.name(), mode);
        let rn = app.rn().expect("the heavy top runs");
        assert!(rn.time > 0.5, "{mode}: t = {}", rn.time);
        assert!(non_finite_text(&harness).is_empty(), "{mode}");
    }
}
