//! Theorem 3.4's certified neighbourhoods drawn on the fate map: the line
//! lies on their boundary, `C₀ = I₂h` for Case I.
//!
//! The paper's level is drawn with one fate everywhere, once without the
//! neighbourhoods and once with them (`cloud::certified::outline`); the
//! pixels that change by more than 60/255 in a channel are the line. Each is
//! cast onto the ellipsoid, and its `C₀/(I₂h)` must be within 3 % of 1.

use super::*;
use casimir_core::fate::{Fate, Outcome};
use casimir_core::fate_grid::FateGrid;
use glam::{Mat4, Vec4};

const SIZE: (u32, u32) = (1280, 720);

/// The level drawn all `+3` from a 256 × 512 texture, its certified channel
/// filled and then edited by `edit`; with the clip-from-unit matrix.
fn draw(
    gpu: &Gpu,
    outline: bool,
    edit: impl Fn(&mut casimir::render::FateTexture),
) -> (RgbaImage, Mat4) {
    let setting = casimir_core::Setting::paper();
    let body = setting.body().unwrap();
    let h = body.energy(&setting.x0);
    let one = Outcome {
        start: [0.0; 3],
        fate: Fate::AxisEnd { axis: 2, sign: 1 },
        t_settle: 0.0,
    };
    let grid = FateGrid::from_outcomes(256, 512, &vec![one; 256 * 512]);
    let mut texture = casimir::fate_map::texture_of(&grid);
    if outline {
        assert_eq!(
            casimir::cloud::certified::outline(&mut texture, &body, h),
            2
        );
        edit(&mut texture);
    }
    let fates = std::sync::Arc::new(texture);
    let run = casimir::run::Run::new(setting, 16).unwrap();
    let mut clip_from_unit = Mat4::IDENTITY;
    let image = casimir::native::headless::render_views_edited(gpu, &run, SIZE, |momentum, _| {
        casimir::scene::attach_fate_map(momentum, &run, &fates, 1);
        clip_from_unit = momentum.view_proj * momentum.surface.as_ref().unwrap().model;
    })
    .unwrap();
    (image, clip_from_unit)
}

/// The line's pixels in the momentum view, and the share of them whose
/// point on the ellipsoid has `C₀` within 3 % of `I₂h`.
fn line_on_the_separatrix(
    gpu: &Gpu,
    edit: impl Fn(&mut casimir::render::FateTexture),
) -> (usize, f64) {
    let (plain, clip_from_unit) = draw(gpu, false, |_| {});
    let (lined, _) = draw(gpu, true, edit);
    let body = casimir_core::RigidBody::paper();
    let h = body.energy(&casimir_core::simulation::PAPER_X0);
    let semi = body.inertia().map(|i| (2.0 * i * h).sqrt());
    let (momentum, _) = casimir::scene::layout(casimir::render::ViewRect::full(SIZE));
    let (w, hgt) = (momentum.width as u32, momentum.height as u32);
    let unit_from_clip = clip_from_unit.inverse();
    let (mut line, mut on) = (0usize, 0usize);
    for y in 0..hgt {
        for x in 0..w {
            let (a, b) = (plain.get_pixel(x, y).0, lined.get_pixel(x, y).0);
            if !(0..3).any(|k| a[k].abs_diff(b[k]) > 60) {
                continue;
            }
            let ndc = (
                2.0 * (x as f32 + 0.5) / w as f32 - 1.0,
                1.0 - 2.0 * (y as f32 + 0.5) / hgt as f32,
            );
            let unproject = |z: f32| {
                let p = unit_from_clip * Vec4::new(ndc.0, ndc.1, z, 1.0);
                p.truncate() / p.w
            };
            let Some(p) = super::fate_boundary::first_hit(unproject(0.0), unproject(1.0)) else {
                continue;
            };
            line += 1;
            let x0: [f64; 3] = std::array::from_fn(|k| semi[k] * f64::from(p[k]));
            let c0 = 0.5 * x0.iter().map(|v| v * v).sum::<f64>();
            if (c0 / (body.inertia()[1] * h) - 1.0).abs() < 0.03 {
                on += 1;
            }
        }
    }
    (line, on as f64 / line.max(1) as f64)
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn the_certified_neighbourhoods_are_outlined_on_the_separatrix() {
    let gpu = Gpu::new().expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)");
    let (line, share) = line_on_the_separatrix(&gpu, |_| {});
    eprintln!(
        "certified outline: {line} px, {:.1} % on C₀ = I₂h ± 3 %",
        100.0 * share
    );
    assert!(line > 500, "only {line} pixels of line");
    assert!(
        share > 0.95,
        "{:.1} % of the line on the separatrix",
        100.0 * share
    );
    // The measure fails on a misplaced outline: the channel turned by a
    // sixteenth of a turn in φ.
    let (moved, moved_share) = line_on_the_separatrix(&gpu, |t| {
        let cols = t.cols as usize;
        for row in t.texels.chunks_mut(cols) {
            let channel: Vec<[u8; 2]> = row.iter().map(|p| [p[2], p[3]]).collect();
            for (j, p) in row.iter_mut().enumerate() {
                [p[2], p[3]] = channel[(j + cols / 16) % cols];
            }
        }
    });
    eprintln!("turned: {moved} px, {:.1} %", 100.0 * moved_share);
    assert!(moved_share < 0.6, "{moved_share}");
}
