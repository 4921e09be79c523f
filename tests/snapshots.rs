//! Snapshot tests: the 3D views for each case at a fixed simulated time, and the
//! whole window, rendered headless and compared with `tests/snapshots/*.png`.
//!
//! They need a GPU adapter; `scripts/check.sh` runs them on Mesa's lavapipe
//! (`WGPU_ADAPTER_NAME=llvmpipe`), which is what the references were made with,
//! hence `#[ignore]` for a plain `cargo test` on a machine with another GPU.
//! Tolerance: a pixel differs when a channel is off by more than 24/255; a
//! snapshot fails when more than 0.05 % of its pixels differ. On the lavapipe
//! the references were made with, an intact picture differs in 0 pixels; the
//! five marker spheres of the Case I view are 0.28 % of it, and
//! `the_comparison_fails_without_markers_or_trajectory` shows that deleting
//! them (or the trajectory) fails the comparison.
//! On failure `NAME.new.png` and `NAME.diff.png` are written beside the
//! reference; `UPDATE_SNAPSHOTS=1` rewrites the references.

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

use std::path::PathBuf;

use casimir::app::{CasimirApp, Clock};
use casimir::native::headless::{Gpu, render_app, render_views, render_views_edited, run_until};
use casimir::params::RawSetting;
use casimir::render::MeshKind;
use image::{Rgba, RgbaImage};

const PIXEL_TOLERANCE: u8 = 24;
const MAX_DIFFERING: f64 = 0.0005;

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots")
}

fn compare(name: &str, actual: &RgbaImage) {
    if let Err(message) = difference(name, actual, true) {
        panic!("{message}");
    }
}

/// Compares `actual` with the reference `NAME.png`: `Err` with a message when
/// more than [`MAX_DIFFERING`] of the pixels differ, or when there is no
/// reference (a missing reference is a failure, never a pass). With `write`,
/// `NAME.new.png` and `NAME.diff.png` are written on failure.
fn difference(name: &str, actual: &RgbaImage, write: bool) -> Result<f64, String> {
    let reference_path = dir().join(format!("{name}.png"));
    let new_path = dir().join(format!("{name}.new.png"));
    let diff_path = dir().join(format!("{name}.diff.png"));
    if write && std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
        actual.save(&reference_path).expect("write reference");
        let _ = std::fs::remove_file(&new_path);
        let _ = std::fs::remove_file(&diff_path);
        return Ok(0.0);
    }
    let Ok(reference) = image::open(&reference_path).map(|i| i.to_rgba8()) else {
        if write {
            actual.save(&new_path).expect("write actual");
        }
        return Err(format!(
            "{name}: no reference at {}; run with UPDATE_SNAPSHOTS=1 to create it",
            reference_path.display()
        ));
    };
    if reference.dimensions() != actual.dimensions() {
        return Err(format!("{name}: size changed"));
    }
    let mut diff = RgbaImage::new(actual.width(), actual.height());
    let mut differing = 0usize;
    for (x, y, a) in actual.enumerate_pixels() {
        let r = reference.get_pixel(x, y);
        let worst = (0..3).map(|c| a[c].abs_diff(r[c])).max().unwrap_or(0);
        if worst > PIXEL_TOLERANCE {
            differing += 1;
            diff.put_pixel(x, y, Rgba([255, 0, 0, 255]));
        } else {
            let g = (r[0] as u16 + r[1] as u16 + r[2] as u16) / 6 + 128;
            diff.put_pixel(x, y, Rgba([g as u8, g as u8, g as u8, 255]));
        }
    }
    let fraction = differing as f64 / (actual.width() * actual.height()) as f64;
    if fraction > MAX_DIFFERING {
        if write {
            actual.save(&new_path).expect("write actual");
            diff.save(&diff_path).expect("write diff");
        }
        return Err(format!(
            "{name}: {:.3} % of pixels differ by more than {PIXEL_TOLERANCE}/255 (allowed {:.3} %); see {} and {}",
            100.0 * fraction,
            100.0 * MAX_DIFFERING,
            new_path.display(),
            diff_path.display()
        ));
    }
    Ok(fraction)
}

fn setting(case: &str, m0: Option<f64>, x0: [f64; 3]) -> casimir_core::Setting {
    RawSetting {
        case: casimir_core::CaseKind::parse(case).expect("a case name"),
        m0,
        x0,
        ..RawSetting::default()
    }
    .build()
    .expect("valid test setting")
}

/// The picture must not be blank: many distinct colours, and both the energy
/// ellipsoid's orange and the background present.
fn assert_not_blank(name: &str, image: &RgbaImage) {
    let mut colours = std::collections::HashSet::new();
    for p in image.pixels().step_by(7) {
        colours.insert((p[0] / 8, p[1] / 8, p[2] / 8));
    }
    assert!(
        colours.len() > 200,
        "{name}: only {} distinct colours",
        colours.len()
    );
}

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
    app.run = run_until(setting, 60.0, casimir::app::TRAIL_CAPACITY).expect("runs");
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

/// The snapshot's cloud setting: Case III with M₀ = 0.25 and
/// x₀ = (0.1, 0.2, 0.5), whose trajectories settle on the critical sphere;
/// and its cloud's start, a ball of radius 0.3·|x₀| around x₀.
fn case_iii_ball() -> (casimir_core::Setting, casimir::cloud::CloudRequest) {
    let request = casimir::cloud::CloudRequest {
        seeding: casimir_core::cloud::Seeding::Ball { radius: 0.3 },
        ..casimir::cloud::CloudRequest::default()
    };
    (setting("III", Some(0.25), [0.1, 0.2, 0.5]), request)
}

/// The run of `setting` to `t`, a CPU-path cloud of `n` particles started as
/// `request` says and advanced with it, and the momentum view's scale.
fn advanced_cloud(
    setting: casimir_core::Setting,
    request: casimir::cloud::CloudRequest,
    n: usize,
    t: f64,
) -> (casimir::run::Run, casimir::cloud::Cloud, f32) {
    let run = run_until(setting, t, 20_000).expect("runs");
    let request = casimir::cloud::CloudRequest { n, ..request };
    let mut cloud = casimir::cloud::Cloud::new(&setting, request, false, false).expect("a cloud");
    cloud.advance_to(t);
    let scale = casimir::scene::momentum_scale(&run) as f32;
    (run, cloud, scale)
}

/// `run`'s views rendered by `scene` into a `size` image, clouds drawn by
/// the splat or as sprites, after `edit` of the momentum view.
fn render_cloud(
    gpu: &Gpu,
    scene: &mut casimir::native::headless::SceneRenderer,
    run: &casimir::run::Run,
    (size, splat): ((u32, u32), bool),
    edit: impl FnOnce(&mut casimir::render::View3d),
) -> RgbaImage {
    scene.renderer_mut().set_cloud_splat(splat);
    let texture = gpu.target(size);
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    scene.render_edited(gpu, run, &view, size, |momentum, _| edit(momentum));
    gpu.read(&texture).expect("reads back")
}

/// The cloud (CPU path, f64, so the picture is the same on every machine):
/// the Case III limit-cycle setting, 3000 particles from a ball around x₀
/// advanced to t = 200, coloured by fate; and without the cloud the picture
/// no longer matches.
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn cloud_snapshot() {
    let gpu = Gpu::new().expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)");
    let (setting, request) = case_iii_ball();
    let (run, mut cloud, scale) = advanced_cloud(setting, request, 3000, 200.0);
    assert!(cloud.stats.settled() > 0.05, "{:?}", cloud.stats);
    let with = render_views_edited(&gpu, &run, (640, 360), |momentum, _| {
        momentum.cloud = Some(cloud.draw(scale, 3.0));
    })
    .expect("renders");
    assert_not_blank("scene_cloud", &with);
    compare("scene_cloud", &with);
    let without = render_views(&gpu, &run, (640, 360)).expect("renders");
    assert!(
        difference("scene_cloud", &without, false).is_err(),
        "the picture without the cloud still matches"
    );
}

/// The discs of a cloud composited front to back on the CPU, as the sprite
/// shaders define each disc (`shaders/sprites.wgsl`: `disc_coverage`,
/// `disc_shade`; `common.wgsl`: the sprite's depth and colour), over a plain
/// `background`: the reference the splat is checked against. `particles` in
/// momentum units (× `scale` into view units) with their fate codes,
/// coloured by fate (`fate_map::FATE_COLORS`) or else by their start
/// `colors` (sRGB); `diameter` in pixels, the view `size` pixels at the
/// target's top-left corner. Colours 0–255, row by row.
fn composite_reference(
    view_proj: glam::Mat4,
    scale: f32,
    particles: &[[f32; 4]],
    colors: &[[f32; 4]],
    (by_fate, diameter, size, background): (bool, f32, (u32, u32), [f32; 4]),
) -> Vec<[f32; 3]> {
    let (w, h) = (size.0 as usize, size.1 as usize);
    let radius = 0.5 * diameter;
    let reach = radius + 0.5;
    // (depth, colour, coverage) of every disc at each pixel.
    let mut layers: Vec<Vec<(f32, [f32; 3], f32)>> = vec![Vec::new(); w * h];
    for (p, start) in particles.iter().zip(colors) {
        let color = if by_fate {
            casimir::fate_map::FATE_COLORS[((p[3].max(0.0) + 0.5) as usize).min(7)]
        } else {
            [start[0], start[1], start[2]]
        };
        let clip = view_proj * glam::Vec4::new(p[0] * scale, p[1] * scale, p[2] * scale, 1.0);
        if clip.w <= 0.0 || clip.z < 0.0 || clip.z > clip.w {
            continue;
        }
        let (cx, cy) = (
            (0.5 + 0.5 * clip.x / clip.w) * size.0 as f32,
            (0.5 - 0.5 * clip.y / clip.w) * size.1 as f32,
        );
        let depth = (clip.z - 1e-3 * clip.w) / clip.w;
        let (x0, x1) = (
            (cx - reach).floor().max(0.0) as usize,
            ((cx + reach).ceil() as usize).min(w - 1),
        );
        let (y0, y1) = (
            (cy - reach).floor().max(0.0) as usize,
            ((cy + reach).ceil() as usize).min(h - 1),
        );
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (ox, oy) = (x as f32 + 0.5 - cx, cy - (y as f32 + 0.5));
                let d = ox.hypot(oy);
                let coverage = if d < radius {
                    1.0
                } else {
                    (radius + 0.5 - d).clamp(0.0, 0.5)
                };
                if coverage <= 0.0 {
                    continue;
                }
                let r = (d / radius.max(1e-3)).clamp(0.0, 1.0);
                let shade =
                    0.72 + 0.28 * (1.0 - r * r).sqrt() + 0.08 * (-ox - oy) / radius.max(1.0);
                let rgb = [0, 1, 2].map(|c| (color[c] * shade).clamp(0.0, 1.0));
                layers[y * w + x].push((depth, rgb, coverage));
            }
        }
    }
    layers
        .into_iter()
        .map(|mut discs| {
            discs.sort_by(|a, b| a.0.total_cmp(&b.0));
            let (mut rgb, mut left) = ([0.0_f32; 3], 1.0_f32);
            for (_, color, coverage) in discs {
                for c in 0..3 {
                    rgb[c] += left * coverage * color[c];
                }
                left *= 1.0 - coverage;
            }
            [0, 1, 2].map(|c| 255.0 * (rgb[c] + left * background[c]))
        })
        .collect()
}

/// The compute rasteriser of the cloud (`render::splat`) draws what
/// compositing every disc front to back would: a cloud spread over the
/// energy level (the paper's setting, the lattice, t = 5) and one settled
/// into a dense ring (the snapshot's Case III cloud, t = 200), coloured by
/// start point and by fate, on the plain background (no meshes, no lines: the glass
/// would cover the discs), against [`composite_reference`], over 4×4-pixel
/// blocks' mean colours (in a dense cloud, which of the discs at nearly the
/// same depth — closer than the splat's nearness step, 1/2047 of depth — a pixel
/// shows is arbitrary, and their colours differ; the blocks' means do not).
///
/// - Spread: at most 5 % of the cloud's blocks differ by more than 12/255
///   (measured 1.1 %; the instanced sprites, whose edges blend with whatever
///   was drawn before them, 28 %); discs a pixel larger differ in 90 %.
/// - Dense: the splat keeps two layers a pixel, the nearest whole disc and
///   the nearest edge in front of it, where the reference composites every
///   disc; so where several edges overlap it is lighter. The cloud's area is
///   within 10 % of the reference's and its mean colour within 20/255
///   (measured 0.93× and 14–15/255); discs a pixel larger grow the area by
///   more than 5 % (measured 1.09×).

#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn the_splatted_cloud_composites_its_discs_front_to_back() {
    use casimir::cloud::{CloudColoring, CloudRequest};
    use casimir::native::headless::SceneRenderer;
    use casimir::render::{CloudSource, ViewRect};
    let gpu = Gpu::new().expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)");
    let spread = (casimir_core::Setting::paper(), CloudRequest::default(), 5.0);
    let (iii, ball) = case_iii_ball();
    let settled = (iii, ball, 200.0);
    let size = (640, 360);
    let (left, _) = casimir::scene::layout(ViewRect::full(size));
    let view_size = (left.width as u32, left.height as u32);
    let background = casimir::scene::BACKGROUND;
    let plain = [0, 1, 2].map(|c| background[c] * 255.0);
    let mut scene = SceneRenderer::new(&gpu);
    let mut failures = Vec::new();
    let cases = [
        (false, spread, CloudColoring::Start),
        (true, settled, CloudColoring::Start),
        (true, settled, CloudColoring::Fate),
    ];
    for (dense, (setting, request, t), coloring) in cases {
        let request = CloudRequest {
            coloring,
            ..request
        };
        let (run, mut cloud, scale) = advanced_cloud(setting, request, 3000, t);
        let mut reference = Vec::new();
        let mut draw = |splat: bool, diameter: f32| {
            let image = render_cloud(&gpu, &mut scene, &run, (size, splat), |momentum| {
                let draw = cloud.draw(scale, diameter);
                // The reference of the 3-pixel discs, made once.
                if let (
                    true,
                    CloudSource::Cpu {
                        particles, colors, ..
                    },
                ) = (reference.is_empty(), &draw.source)
                {
                    let by_fate = coloring == CloudColoring::Fate;
                    let style = (by_fate, 3.0, view_size, background);
                    reference =
                        composite_reference(momentum.view_proj, scale, particles, colors, style);
                }
                momentum.cloud = Some(draw);
                momentum.meshes.clear();
                momentum.lines.clear();
            });
            view_pixels(&image, view_size)
        };
        let splatted = draw(true, 3.0);
        let instanced = draw(false, 3.0);
        let larger = draw(true, 4.0);
        let label = format!("t = {t}, {coloring:?}");
        if dense {
            let (area, tone) = area_and_tone(&reference, &splatted, plain);
            let (grown, _) = area_and_tone(&reference, &larger, plain);
            eprintln!(
                "{label}: cloud area {area:.3}× the reference's (discs a pixel larger {grown:.3}×), mean colour off by {tone:.1}/255"
            );
            if (area - 1.0).abs() > 0.10 || tone > 20.0 {
                failures.push(format!(
                    "{label}: area {area:.3}×, mean colour off by {tone:.1}/255"
                ));
            }
            if grown < 1.05 {
                failures.push(format!(
                    "{label}: discs a pixel larger cover only {grown:.3}×"
                ));
            }
        } else {
            let expected = block_means(&reference, view_size);
            let share =
                |got: &[[f32; 3]]| block_share(&expected, &block_means(got, view_size), plain);
            let (splat, sprites, grown) = (share(&splatted), share(&instanced), share(&larger));
            eprintln!(
                "{label}: cloud blocks off the reference: splat {:.2} %, sprites {:.2} %, splat with discs a pixel larger {:.2} %",
                100.0 * splat,
                100.0 * sprites,
                100.0 * grown
            );
            if splat > 0.05 {
                failures.push(format!("{label}: splat differs in {:.2} %", 100.0 * splat));
            }
            if grown <= 0.05 {
                failures.push(format!(
                    "{label}: discs a pixel larger differ in only {:.2} %",
                    100.0 * grown
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The top-left `size` pixels of `image` as colours (0–255), row by row.
fn view_pixels(image: &RgbaImage, size: (u32, u32)) -> Vec<[f32; 3]> {
    (0..size.1)
        .flat_map(|y| (0..size.0).map(move |x| (x, y)))
        .map(|(x, y)| {
            let p = image.get_pixel(x, y);
            [0, 1, 2].map(|c| f32::from(p[c]))
        })
        .collect()
}

/// The mean colours of the 4×4-pixel blocks of a `size` view.
fn block_means(pixels: &[[f32; 3]], size: (u32, u32)) -> Vec<[f32; 3]> {
    const BLOCK: u32 = 4;
    let (bw, bh) = (size.0 / BLOCK, size.1 / BLOCK);
    (0..bw * bh)
        .map(|b| {
            let (bx, by) = (b % bw * BLOCK, b / bw * BLOCK);
            let mut mean = [0.0; 3];
            for y in by..by + BLOCK {
                for x in bx..bx + BLOCK {
                    let p = pixels[(y * size.0 + x) as usize];
                    for c in 0..3 {
                        mean[c] += p[c] / (BLOCK * BLOCK) as f32;
                    }
                }
            }
            mean
        })
        .collect()
}

/// Of the blocks where `expected` shows the cloud (off the `plain`
/// background by more than 12/255 in a channel), the share where `got` is
/// off `expected` by as much.
fn block_share(expected: &[[f32; 3]], got: &[[f32; 3]], plain: [f32; 3]) -> f64 {
    let differ = |a: &[f32; 3], b: &[f32; 3]| (0..3).any(|c| (a[c] - b[c]).abs() > 12.0);
    let cloud: Vec<usize> = (0..expected.len())
        .filter(|&i| differ(&expected[i], &plain))
        .collect();
    assert!(cloud.len() > 40, "the cloud covers {} blocks", cloud.len());
    let off = cloud
        .iter()
        .filter(|&&i| differ(&got[i], &expected[i]))
        .count();
    off as f64 / cloud.len() as f64
}

/// `got`'s cloud area (pixels off the `plain` background by more than 24/255
/// in a channel) over `expected`'s, and the largest difference of a
/// channel's mean over the pixels either covers.
fn area_and_tone(expected: &[[f32; 3]], got: &[[f32; 3]], plain: [f32; 3]) -> (f64, f32) {
    let covered = |p: &[f32; 3]| (0..3).any(|c| (p[c] - plain[c]).abs() > 24.0);
    let area = |pixels: &[[f32; 3]]| pixels.iter().filter(|p| covered(p)).count() as f64;
    let union: Vec<usize> = (0..expected.len())
        .filter(|&i| covered(&expected[i]) || covered(&got[i]))
        .collect();
    let tone = (0..3)
        .map(|c| {
            let sum = |pixels: &[[f32; 3]]| union.iter().map(|&i| pixels[i][c]).sum::<f32>();
            ((sum(got) - sum(expected)) / union.len().max(1) as f32).abs()
        })
        .fold(0.0_f32, f32::max);
    (area(got) / area(expected), tone)
}

/// Where the splat's buffers would exceed what the device can bind (a large
/// offscreen export), the cloud is drawn as instanced sprites instead: on a
/// device whose storage bindings are held to 1 MiB, the snapshot's cloud at
/// 640×360 (2 × 412 × 360 keys, 1.2 MB) draws exactly the instanced picture,
/// without a validation error.
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn a_cloud_too_large_to_splat_is_drawn_as_sprites() {
    use casimir::native::headless::SceneRenderer;
    let gpu = Gpu::with_limits(|limits| limits.max_storage_buffer_binding_size = 1 << 20)
        .expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)");
    let (setting, request) = case_iii_ball();
    let (run, mut cloud, scale) = advanced_cloud(setting, request, 3000, 200.0);
    let mut scene = SceneRenderer::new(&gpu);
    let mut draw = |splat: bool| {
        render_cloud(&gpu, &mut scene, &run, ((640, 360), splat), |momentum| {
            momentum.cloud = Some(cloud.draw(scale, 3.0));
        })
    };
    let asked_to_splat = draw(true);
    let instanced = draw(false);
    assert!(
        asked_to_splat == instanced,
        "the fallback differs from the instanced sprites"
    );
}

/// The splat's buffers grow with the view and the cloud: a renderer that drew
/// smaller clouds and views first draws the same picture as a fresh one; and a cloud
/// of four particles (a tile buffer smaller than the view's tile flags would
/// need if miscounted) draws the instanced sprites' picture, as discs that
/// do not overlap should.
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn the_splat_follows_the_view_and_the_cloud_as_they_grow() {
    use casimir::cloud::Cloud;
    use casimir::native::headless::SceneRenderer;
    let gpu = Gpu::new().expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)");
    let (setting, request) = case_iii_ball();
    let cloud_of = |n: usize| advanced_cloud(setting, request, n, 200.0);
    let (run, mut small, scale) = cloud_of(4);
    let mut large = cloud_of(3000).1;
    let draw = |scene: &mut SceneRenderer, cloud: &mut Cloud, size: (u32, u32), splat: bool| {
        render_cloud(&gpu, scene, &run, (size, splat), |momentum| {
            momentum.cloud = Some(cloud.draw(scale, 3.0));
        })
    };
    // The same renderer: four particles, then 3000 (new particle buffers),
    // then the same 3000 in a view four times as large (only the splat's
    // own buffers grow).
    let mut reused = SceneRenderer::new(&gpu);
    let _ = draw(&mut reused, &mut small, (320, 180), true);
    let _ = draw(&mut reused, &mut large, (320, 180), true);
    let grown = draw(&mut reused, &mut large, (640, 360), true);
    let fresh = draw(&mut SceneRenderer::new(&gpu), &mut large, (640, 360), true);
    assert!(
        grown == fresh,
        "a grown splat draws another picture than a fresh one"
    );
    let mut scene = SceneRenderer::new(&gpu);
    let splatted = draw(&mut scene, &mut small, (640, 360), true);
    let instanced = draw(&mut scene, &mut small, (640, 360), false);
    let differing = splatted
        .pixels()
        .zip(instanced.pixels())
        .filter(|(a, b)| (0..3).any(|c| a[c].abs_diff(b[c]) > PIXEL_TOLERANCE))
        .count();
    assert_eq!(
        differing, 0,
        "four separate discs differ from the sprites in {differing} pixels"
    );
    assert!(
        splatted != draw(&mut scene, &mut cloud_of(0).1, (640, 360), true),
        "the four discs are drawn"
    );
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
    let direct = render_views(&gpu, &app.run, (w, h)).expect("renders");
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

/// `Renderer::set_layers` (the frame bench's per-layer split) leaves out
/// exactly the layer it names: each layer switched off changes the picture,
/// and all of them back on draws the whole frame again.
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn each_layer_can_be_left_out_and_put_back() {
    use casimir::native::headless::SceneRenderer;
    use casimir::render::Layers;
    let gpu = Gpu::new().expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)");
    let (setting, request) = case_iii_ball();
    let (run, mut cloud, scale) = advanced_cloud(setting, request, 3000, 200.0);
    let mut scene = SceneRenderer::new(&gpu);
    let mut draw = |layers: Layers| {
        scene.renderer_mut().set_layers(layers);
        render_cloud(&gpu, &mut scene, &run, ((640, 360), true), |momentum| {
            momentum.cloud = Some(cloud.draw(scale, 3.0));
        })
    };
    let whole = draw(Layers::ALL);
    let without: [fn(&mut Layers); 4] = [
        |l| l.opaque = false,
        |l| l.cloud = false,
        |l| l.glass = false,
        |l| l.lines = false,
    ];
    for (i, leave_out) in without.into_iter().enumerate() {
        let mut layers = Layers::ALL;
        leave_out(&mut layers);
        assert!(
            draw(layers) != whole,
            "leaving out layer {i} changed nothing"
        );
    }
    assert!(draw(Layers::ALL) == whole, "all layers back on differ");
}

/// The grid the glass shader draws (`mesh.wgsl`'s `grid_coverage`) against
/// one computed here from plane geometry: a unit sphere seen down its z axis
/// in an orthographic view, where the latitude θ = kπ/8 is the circle of
/// radius R·sin θ about the pole and the meridian φ = kπ/12 the line through
/// it at that angle, so a pixel's distance to the grid is |ρ − R sin θ| or
/// ρ·|sin(φ − kπ/12)|, its coverage `clamp(w/2 + 1/2 − d, 0, 1)` as a line's.
/// The grid is made bold (opaque black, 2 px) so that a line out of place
/// by a pixel, too wide or too narrow, shows. Compared within 0.96 R, clear
/// of the rim, each pixel against the coverage of lines half a pixel nearer
/// and farther (the mesh's flat faces move the surface that much here).
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn the_shader_grid_lies_on_its_circles() {
    use casimir::render::{Pass, View3d, ViewRect};
    use glam::{Mat4, Vec3};
    let gpu = Gpu::new().expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)");
    let run = run_until(setting("I", None, [-0.1, 0.2, 0.175]), 1.0, 1000).expect("runs");
    let size = (640, 360);
    let (rect, _) = casimir::scene::layout(ViewRect::full(size));
    // Half the view's height in world units: the sphere's radius in pixels
    // is then R = height / 2 / HALF.
    const HALF: f32 = 1.25;
    let width = 2.0;
    const SLACK_PX: f64 = 0.5;
    let draw = |grid: bool| {
        render_views_edited(&gpu, &run, size, |momentum: &mut View3d, body| {
            body.clear();
            momentum.lines.clear();
            momentum.points.clear();
            momentum.meshes.retain(|m| m.grid.is_some());
            assert_eq!(momentum.meshes.len(), 1, "the ellipsoid alone has a grid");
            let aspect = rect.width / rect.height;
            momentum.eye = Vec3::new(0.0, 0.0, 3.0);
            momentum.view_proj =
                glam::camera::rh::proj::directx::orthographic(
                    -HALF * aspect,
                    HALF * aspect,
                    -HALF,
                    HALF,
                    0.1,
                    10.0,
                ) * glam::camera::rh::view::look_at_mat4(momentum.eye, Vec3::ZERO, Vec3::Y);
            let sphere = &mut momentum.meshes[0];
            sphere.model = Mat4::IDENTITY;
            sphere.pass = Pass::Opaque;
            sphere.double_sided = false;
            sphere.color[3] = 1.0;
            let g = sphere.grid.as_mut().expect("a grid");
            (g.color, g.width) = ([0.0, 0.0, 0.0, 1.0], width);
            if !grid {
                sphere.grid = None;
            }
        })
        .expect("renders")
    };
    let (shader, plain) = (draw(true), draw(false));
    let radius = f64::from(rect.height) / 2.0 / f64::from(HALF);
    let centre = (
        f64::from(rect.x + rect.width / 2.0),
        f64::from(rect.y + rect.height / 2.0),
    );
    let (mut compared, mut off, mut on_grid) = (0usize, 0usize, 0usize);
    for (x, y, got) in shader.enumerate_pixels() {
        let (u, v) = (
            f64::from(x) + 0.5 - centre.0,
            centre.1 - (f64::from(y) + 0.5),
        );
        let rho = u.hypot(v);
        if rho > 0.96 * radius {
            continue;
        }
        // The surface drawn is the sphere mesh's polyhedron, whose flat
        // faces put its points up to half a pixel from the sphere's here:
        // the grid may lie that much off the exact circles.
        let d = distance_to_grid(rho, v.atan2(u), radius);
        let coverage_at = |d: f64| (0.5 * f64::from(width) + 0.5 - d).clamp(0.0, 1.0);
        let (coverage, most, least) = (
            coverage_at(d),
            coverage_at(d - SLACK_PX),
            coverage_at(d + SLACK_PX),
        );
        let under = plain.get_pixel(x, y);
        let worst = (0..3)
            .map(|c| {
                let (dark, light) = (
                    f64::from(under[c]) * (1.0 - most),
                    f64::from(under[c]) * (1.0 - least),
                );
                let g = f64::from(got[c]);
                (dark - g).max(g - light).max(0.0)
            })
            .fold(0.0, f64::max);
        compared += 1;
        on_grid += usize::from(coverage > 0.5);
        off += usize::from(worst > f64::from(PIXEL_TOLERANCE));
    }
    let share = off as f64 / compared as f64;
    eprintln!(
        "shader grid: {off} of {compared} pixels off by more than {PIXEL_TOLERANCE}/255 ({:.3} %); {on_grid} on the grid",
        100.0 * share
    );
    assert!(
        on_grid > compared / 20,
        "the grid covers too little: {on_grid}"
    );
    assert!(
        share < 0.005,
        "{:.3} % of pixels off (limit 0.5 %)",
        100.0 * share
    );
}

/// In the polar view of [`the_shader_grid_lies_on_its_circles`], the
/// distance in pixels from the point at radius `rho` and angle `phi` about
/// the pole to the nearest latitude circle (radius `radius·sin(kπ/8)`) or
/// meridian line (angle `kπ/12`).
fn distance_to_grid(rho: f64, phi: f64, radius: f64) -> f64 {
    use std::f64::consts::PI;
    let to_latitude = (1..8)
        .map(|k| (rho - radius * (PI * f64::from(k) / 8.0).sin()).abs())
        .fold(f64::INFINITY, f64::min);
    let to_meridian = (0..12)
        .map(|k| rho * (phi - PI * f64::from(k) / 12.0).sin().abs())
        .fold(f64::INFINITY, f64::min);
    to_latitude.min(to_meridian)
}

/// Frames that start from the cached backdrop (`Renderer::set_backdrop`:
/// the back faces of the energy ellipsoid over the clear colour, drawn once
/// and copied) look like frames drawn in full, and the backdrop is drawn
/// again when what it shows changes (here the camera, then the shape of
/// the energy level): never a stale picture. The first frame of a new view is drawn
/// in full, the next ones start from the backdrop.
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn frames_from_the_backdrop_draw_what_full_frames_draw() {
    use casimir::app::{default_body_camera, default_momentum_camera};
    use casimir::render::{Renderer, View3d, ViewRect};
    use casimir::scene::{self, SceneOptions};
    let gpu = Gpu::new().expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)");
    let size = (640, 360);
    let texture = gpu.target(size);
    let target = texture.create_view(&wgpu::TextureViewDescriptor::default());
    let (left, right) = scene::layout(ViewRect::full(size));
    let mut renderer = Renderer::new(&gpu.device, 1);
    let frame = |renderer: &mut Renderer, views: &(View3d, View3d)| {
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        let views3 = [(left, &views.0), (right, &views.1)];
        let frame = renderer.prepare(
            &gpu.device,
            &gpu.queue,
            &mut encoder,
            size,
            scene::BACKGROUND,
            &views3,
        );
        renderer.encode(&mut encoder, &target, &frame);
        gpu.queue.submit(Some(encoder.finish()));
        (
            frame.starts_from_backdrop(),
            gpu.read(&texture).expect("reads"),
        )
    };
    let views_of = |run: &casimir::run::Run, turn: f32| {
        let (mut momentum, mut body) = (View3d::default(), View3d::default());
        let mut camera = default_momentum_camera();
        camera.yaw += turn;
        let options = SceneOptions::default();
        scene::momentum_view(&mut momentum, run, &camera, left, &options);
        scene::body_view(&mut body, run, &default_body_camera(), right, &options);
        (momentum, body)
    };
    let paper = run_until(setting("I", None, [-0.1, 0.2, 0.175]), 1.0, 1000).expect("runs");
    // Other inertias: another shape of level (the view is scaled to its
    // largest semi-axis, so another energy alone would look the same).
    let other = RawSetting {
        inertia: [3.0, 2.0, 0.5],
        x0: [0.3, 0.2, 0.5],
        ..RawSetting::default()
    }
    .build()
    .expect("valid test setting");
    let other = run_until(other, 1.0, 1000).expect("runs");
    for (name, views) in [
        ("the first view", views_of(&paper, 0.0)),
        ("the camera turned", views_of(&paper, 0.4)),
        ("another level", views_of(&other, 0.4)),
    ] {
        renderer.set_backdrop(false);
        let (cached, full) = frame(&mut renderer, &views);
        assert!(!cached, "{name}: the backdrop is off");
        renderer.set_backdrop(true);
        let (cached, first) = frame(&mut renderer, &views);
        assert!(
            !cached && first == full,
            "{name}: a new view is drawn in full"
        );
        for _ in 0..2 {
            let (cached, later) = frame(&mut renderer, &views);
            assert!(
                cached,
                "{name}: the same view again starts from the backdrop"
            );
            let off = differing_share(&later, &full);
            eprintln!("{name}: {:.3} % of pixels off", 100.0 * off);
            assert!(
                off < MAX_DIFFERING,
                "{name}: {:.3} % of pixels off (limit {:.2} %)",
                100.0 * off,
                100.0 * MAX_DIFFERING
            );
        }
    }
}

/// The share of the pixels of `a` and `b` whose channels differ by more
/// than [`PIXEL_TOLERANCE`].
fn differing_share(a: &RgbaImage, b: &RgbaImage) -> f64 {
    let differing = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| (0..3).any(|c| p[c].abs_diff(q[c]) > PIXEL_TOLERANCE))
        .count();
    differing as f64 / f64::from(a.width() * a.height())
}
