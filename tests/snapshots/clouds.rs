//! The cloud: its snapshot, the splat composited front to back against a
//! CPU reference, sprites for a cloud too large to splat, and the splat
//! following the view as it and the cloud change.

use super::*;
use casimir::native::headless::{Gpu, render_views, render_views_edited};
use image::RgbaImage;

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
    // And the cloud is drawn at all: the same view without it differs in
    // many pixels (equal pictures would also pass if neither path drew it).
    let bare = render_cloud(&gpu, &mut scene, &run, ((640, 360), false), |momentum| {
        momentum.cloud = None;
    });
    let differing = instanced
        .pixels()
        .zip(bare.pixels())
        .filter(|(a, b)| a != b)
        .count();
    // (762 here on lavapipe: by t = 200 most particles sit near the two
    // ends of the major axis, drawn over each other.)
    assert!(
        differing > 300,
        "only {differing} pixels show the 3000 particles"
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
