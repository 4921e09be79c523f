//! The layout by screen size and pointer, with egui_kittest (no GPU): a
//! phone gets the momentum view alone, a tablet in portrait (820×1180,
//! 768×1024) the two views stacked over at least 60 % of the screen with the
//! panel as a drawer, a desktop the side panel; where the pointer is coarse
//! (a finger) the top bar's buttons and the drawer's buttons and value
//! fields are at least 44 points high, and the first touch makes it so.

use casimir::app::{CasimirApp, Clock, Layout, TOUCH_TARGET};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::NodeT as _;
use egui_kittest::kittest::Queryable as _;

/// The paper's app on a fixed clock in a window of `w` × `h` points.
fn harness(w: f32, h: f32, coarse: bool) -> Harness<'static, CasimirApp> {
    let mut app = CasimirApp::paper();
    app.clock = Clock::Fixed(0.01);
    app.coarse_pointer = coarse;
    let mut harness = Harness::builder()
        .with_size(egui::vec2(w, h))
        .build_ui_state(|ui, app: &mut CasimirApp| app.show(ui, None), app);
    harness.run_steps(3);
    harness
}

/// The share of the window the 3D area covers.
fn view_share(h: &Harness<'static, CasimirApp>, w: f32, height: f32) -> f32 {
    let [vw, vh] = h.state().view_size;
    vw * vh / (w * height)
}

#[test]
fn each_screen_gets_its_layout() {
    for (w, ht, layout, views) in [
        (390.0, 844.0, Layout::Phone, "one"),
        (820.0, 1180.0, Layout::Tablet, "stacked"),
        (768.0, 1024.0, Layout::Tablet, "stacked"),
        (1280.0, 800.0, Layout::Desktop, "side by side"),
        (1100.0, 1100.0, Layout::Desktop, "side by side"),
    ] {
        let h = harness(w, ht, false);
        let state = h.state().layout_state();
        assert_eq!(h.state().layout, layout, "{w}×{ht}");
        assert_eq!(state["mode"], layout.name(), "{w}×{ht}: {state}");
        assert_eq!(state["views"], views, "{w}×{ht}: {state}");
        let share = view_share(&h, w, ht);
        if layout == Layout::Desktop {
            assert_eq!(state["panel"], "side", "{w}×{ht}: {state}");
            assert!(share < 0.6, "{w}×{ht}: the desktop's views {share}");
        } else {
            assert_eq!(state["panel"], "drawer", "{w}×{ht}: {state}");
            assert!(
                share >= 0.6,
                "{w}×{ht}: the 3D views cover {:.0} % of the screen",
                100.0 * share
            );
        }
    }
}

#[test]
fn a_tablet_keeps_most_of_the_screen_with_the_plots_open() {
    for (w, ht) in [(820.0, 1180.0), (768.0, 1024.0)] {
        let mut h = harness(w, ht, false);
        h.get_by_label("Plots").click();
        h.run_steps(3);
        let share = view_share(&h, w, ht);
        assert!(
            (0.6..0.9).contains(&share),
            "{w}×{ht} with plots: {:.0} %",
            100.0 * share
        );
        // The plots are there: the C axis's legend entry.
        assert!(h.query_by_label("C").is_some(), "{w}×{ht}: no plots shown");
    }
}

/// The heights of the buttons, fields and boxes in the window, by label.
fn heights(h: &Harness<'static, CasimirApp>) -> Vec<(String, Role, f32)> {
    h.query_all(egui_kittest::kittest::by().predicate(|n| {
        matches!(
            n.role(),
            Role::Button | Role::SpinButton | Role::TextInput | Role::ComboBox
        )
    }))
    .map(|n| {
        let node = n.accesskit_node();
        let label = node.label().or_else(|| node.value()).unwrap_or_default();
        (label, node.role(), n.rect().height())
    })
    .collect()
}

/// The controls lower than a finger's target.
fn too_small(h: &Harness<'static, CasimirApp>) -> Vec<String> {
    heights(h)
        .into_iter()
        .filter(|(_, _, height)| *height < TOUCH_TARGET - 0.5)
        .map(|(label, role, height)| format!("{role:?} '{label}' {height:.1}"))
        .collect()
}

#[test]
fn a_coarse_pointer_gets_touch_sized_controls() {
    for (w, ht) in [(820.0, 1180.0), (390.0, 844.0)] {
        let mut h = harness(w, ht, true);
        for label in ["Settings", "Plots", "Pause", "?"] {
            let height = h.get_by_label(label).rect().height();
            assert!(height >= TOUCH_TARGET - 0.5, "{w}×{ht}: '{label}' {height}");
        }
        h.get_by_label("Settings").click();
        h.run_steps(3);
        let all = heights(&h);
        assert!(
            all.iter()
                .filter(|(_, r, _)| *r == Role::SpinButton || *r == Role::TextInput)
                .count()
                >= 6,
            "{w}×{ht}: the drawer's value fields: {all:?}"
        );
        assert_eq!(too_small(&h), Vec::<String>::new(), "{w}×{ht}");
    }
}

#[test]
fn a_fine_pointer_keeps_the_compact_controls_until_a_touch() {
    let mut h = harness(820.0, 1180.0, false);
    h.get_by_label("Settings").click();
    h.run_steps(3);
    // The checker sees egui's default 20-point controls as too small.
    assert!(
        !too_small(&h).is_empty(),
        "a fine pointer's controls are compact"
    );
    assert!(!h.state().coarse_pointer);
    h.event(egui::Event::Touch {
        device_id: egui::TouchDeviceId(1),
        id: egui::TouchId(1),
        phase: egui::TouchPhase::Start,
        pos: egui::pos2(600.0, 700.0),
        force: None,
    });
    h.event(egui::Event::Touch {
        device_id: egui::TouchDeviceId(1),
        id: egui::TouchId(1),
        phase: egui::TouchPhase::End,
        pos: egui::pos2(600.0, 700.0),
        force: None,
    });
    h.run_steps(3);
    assert!(h.state().coarse_pointer, "a touch makes the pointer coarse");
    assert_eq!(too_small(&h), Vec::<String>::new());
}
