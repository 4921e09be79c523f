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
    app.run = casimir::native::headless::run_until(setting, t, casimir::app::TRAIL_CAPACITY)
        .expect("runs");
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
        let before = *app.run.setting();
        let t = app.run.sim().time();
        frames(&mut app, 3);
        assert_eq!(*app.run.setting(), before, "{raw:?}: the setting changed");
        assert_eq!(app.run.sim().time(), t, "{raw:?}: the run restarted");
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
    let error = app.run.error.clone().expect("a message");
    assert!(
        error.contains("energy drifted") && error.contains("reset"),
        "{error}"
    );
}
