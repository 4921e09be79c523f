//! The views of every case and of typed systems, the whole window, and the
//! comparison shown to fail when markers or the trajectory are missing.

use super::*;
use casimir::app::{CasimirApp, Clock};
use casimir::native::headless::{Gpu, render_app, render_views, render_views_edited, run_until};
use casimir::render::MeshKind;

#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn scene_snapshots_for_every_case() {
    let gpu = Gpu::new().expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)");
    let cases = [
        ("scene_free", setting("free", None, [-0.1, 0.2, 0.175])),
        ("scene_case_i", setting("I", None, [-0.1, 0.2, 0.175])),
        (
            "scene_case_i_c1",
            setting("I-C1", Some(0.25), [-0.1, 0.2, 0.175]),
        ),
        ("scene_case_ii", setting("II", None, [0.5, 0.1, -0.08])),
        (
            "scene_case_iii",
            setting("III", Some(0.6), [0.5, 0.1, -0.08]),
        ),
    ];
    for (name, setting) in cases {
        let run = run_until(setting, 40.0, 20_000).expect("runs to t = 40");
        let image = render_views(&gpu, &run, (640, 360)).expect("renders");
        assert_not_blank(name, &image);
        compare(name, &image);
    }
}

/// The GPU and the app on the paper's setting at t = 60, paused.
fn paused_paper_app() -> (Gpu, CasimirApp) {
    let gpu = Gpu::new().expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)");
    let setting = casimir_core::Setting::paper();
    let mut app = CasimirApp::new(setting).expect("paper setting");
    app.run = casimir::live::Live::from(
        run_until(setting, 60.0, casimir::app::TRAIL_CAPACITY).expect("runs"),
    );
    app.playing = false;
    app.clock = Clock::Fixed(0.0);
    (gpu, app)
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn full_ui_snapshot() {
    let (gpu, mut app) = paused_paper_app();
    let image = render_app(&gpu, &mut app, (1280, 800), 3).expect("renders");
    assert_not_blank("ui", &image);
    compare("ui", &image);
}

/// The tolerance is tight enough to notice a small part of the picture going
/// missing: the five marker spheres, or the trajectory, deleted from the
/// paper's Case I view each make the comparison fail.
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn the_comparison_fails_without_markers_or_trajectory() {
    let gpu = Gpu::new().expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)");
    let run = run_until(setting("I", None, [-0.1, 0.2, 0.175]), 40.0, 20_000).expect("runs");
    let same = render_views(&gpu, &run, (640, 360)).expect("renders");
    let fraction = difference("scene_case_i", &same, false).expect("the intact picture matches");
    let no_markers = render_views_edited(&gpu, &run, (640, 360), |momentum, _| {
        momentum.meshes.retain(|m| m.kind != MeshKind::SmallSphere);
    })
    .expect("renders");
    let no_trail = render_views_edited(&gpu, &run, (640, 360), |momentum, _| {
        momentum.lines.retain(|l| !l.style.colormap);
    })
    .expect("renders");
    for (what, image) in [("markers", &no_markers), ("trajectory", &no_trail)] {
        let result = difference("scene_case_i", image, false);
        assert!(
            result.is_err(),
            "deleting the {what} still passes ({result:?}; the intact picture differs by {fraction})"
        );
    }
    assert!(
        difference("no_such_reference", &same, false).is_err(),
        "a missing reference fails"
    );
}

/// Polylines of zero and one point have no segment: they are skipped, never an
/// underflow in the draw range.
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn polylines_shorter_than_two_points_draw_nothing() {
    let gpu = Gpu::new().expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)");
    let run = run_until(setting("I", None, [-0.1, 0.2, 0.175]), 1.0, 1000).expect("runs");
    let style = casimir::render::LineStyle {
        color: [0.0, 0.0, 0.0, 1.0],
        width: 3.0,
        colormap: false,
        fade: 0.0,
        back_dim: 0.0,
    };
    let plain = render_views(&gpu, &run, (320, 180)).expect("renders");
    let edited = render_views_edited(&gpu, &run, (320, 180), |momentum, body| {
        // `View3d::polyline` drops these itself; the renderer must cope with
        // them too, since `lines` is public.
        momentum.polyline([(glam::Vec3::ZERO, 0.0)], style);
        for len in [0, 1] {
            momentum.lines.push(casimir::render::Polyline {
                start: 0,
                len,
                style,
            });
            body.lines.push(casimir::render::Polyline {
                start: 0,
                len,
                style,
            });
        }
    })
    .expect("renders");
    assert_eq!(plain, edited, "nothing is drawn for them");
}

/// A custom system (Maxwell–Bloch, and the cyclic Lotka–Volterra system with
/// its open level surfaces clipped to the view box): the level surfaces, the
/// equilibria and the trajectory; without the level surfaces the picture no
/// longer matches.
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn custom_system_snapshots() {
    use casimir::native::headless::run_system_until;
    use casimir_core::custom::Preset;
    let gpu = Gpu::new().expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)");
    for (name, key, t) in [
        ("scene_custom_maxwell_bloch", "maxwell-bloch", 2.0),
        ("scene_custom_lotka_volterra", "lotka-volterra", 3.0),
    ] {
        let preset = Preset::named(key).expect("preset");
        let setting = casimir_core::Setting {
            x0: preset.x0,
            ..casimir_core::Setting::paper()
        };
        let run =
            run_system_until(setting, Some(&preset.spec()), t, 20_000, 1_000_000).expect("runs");
        let image = render_views(&gpu, &run, (640, 360)).expect("renders");
        assert_not_blank(name, &image);
        compare(name, &image);
        let bare = render_views_edited(&gpu, &run, (640, 360), |momentum, _| {
            momentum
                .meshes
                .retain(|m| !matches!(m.kind, MeshKind::Level(_)));
        })
        .expect("renders");
        assert!(
            difference(name, &bare, false).is_err(),
            "{name}: the picture without its level surfaces still matches"
        );
    }
}

/// The PNG export at ×2: the 3D views alone, rendered offscreen at twice the
/// view's pixels and read back over frames (as in the page, where the read-back
/// cannot block). Its size is twice the view's, and halved it is the same
/// picture as the views rendered at the view's size.
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn the_png_export_at_twice_the_pixels() {
    let (gpu, mut app) = paused_paper_app();
    render_app(&gpu, &mut app, (1280, 800), 2).expect("renders");
    app.png_scale = 2;
    let ctx = app.ctx.clone().expect("a frame was drawn");
    app.export(&ctx, casimir::export::Kind::Png);
    render_app(&gpu, &mut app, (1280, 800), 4).expect("renders");
    let (name, bytes) = app.last_export.clone().expect("the PNG arrived");
    assert!(name.ends_with(".png"), "{name}");
    let image = image::load_from_memory(&bytes).expect("a PNG").to_rgba8();
    let [vw, vh] = app.view_size;
    let (w, h) = (vw.round() as u32, vh.round() as u32);
    assert_eq!(
        image.dimensions(),
        (2 * w, 2 * h),
        "twice the view's pixels"
    );
    let halved = image::imageops::resize(&image, w, h, image::imageops::FilterType::Triangle);
    let direct = render_views(&gpu, app.run.r3().unwrap(), (w, h)).expect("renders");
    let differing = halved
        .pixels()
        .zip(direct.pixels())
        .filter(|(a, b)| (0..3).any(|c| a[c].abs_diff(b[c]) > 48))
        .count() as f64
        / f64::from(w * h);
    println!(
        "×2 export halved vs the views at ×1: {:.3} % of pixels differ by more than 48/255",
        100.0 * differing
    );
    // Measured: 0.007 % as built; 1.5 % with the body view left out, 0.44 %
    // with the lines and sprites not scaled (each made the test fail).
    assert!(
        differing < 0.002,
        "the ×2 export is another picture ({:.3} % of pixels differ)",
        100.0 * differing
    );
}
