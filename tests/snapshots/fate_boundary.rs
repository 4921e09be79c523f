//! The fate map's basin boundaries, measured in the picture: how far the
//! drawn boundary lies from the true one, in pixels, at 1280×720, for
//! Case I and for Case III at M₀ = 0.6 (its basins spiralling about an end
//! of the minor axis near the silhouette).
//!
//! The map is drawn three times with the same camera and shade: as computed,
//! with every cell `+3`, and with every cell `−3`. A pixel of the first is
//! *drawn* `+3` or `−3` by which of the other two its chromaticity (the
//! colour over its length, so a settling-time shade cancels) is nearer;
//! lighting, glass and lines over the surface are the same in all three.
//! Pixels where the two uniform pictures agree show no surface and are
//! skipped. Around the drawn
//! boundaries (within 4 px of a pixel whose neighbour is drawn otherwise),
//! each sampled pixel's ray is cast onto the ellipsoid and its start
//! classified by the core's `classify`: its *true* fate. Where the drawn fate
//! is wrong, the pixel's displacement is its distance to the nearest pixel
//! drawn with the true fate — the height of the staircase there.

use super::*;
use casimir::fate_map::{LEVELS, refined_grid};
use casimir::native::headless::render_views_edited;
use casimir_core::fate::{Fate, classify};
use casimir_core::fate_grid::FateGrid;
use glam::{Mat4, Vec3, Vec4};

const SIZE: (u32, u32) = (1280, 720);
const PLUS: Fate = Fate::AxisEnd { axis: 2, sign: 1 };
const MINUS: Fate = Fate::AxisEnd { axis: 2, sign: -1 };

/// What the measure found.
#[derive(Debug)]
struct Displacement {
    /// Pixels sampled near the drawn boundaries.
    sampled: usize,
    /// Of those, the ones drawn with the wrong fate.
    wrong: usize,
    /// The largest displacement, in pixels.
    max: f64,
    /// The 99th percentile over the sampled pixels (0 for a right one).
    p99: f64,
    /// The start of the worst pixel, and its angle in degrees from the
    /// nearest end of the minor axis (where the basins spiral).
    #[allow(dead_code, reason = "printed through Debug, never asserted")]
    worst: ([f64; 3], f64),
}

/// A level whose map has two fates: its setting and the two.
#[derive(Clone, Copy)]
struct Level {
    setting: casimir_core::Setting,
    plus: Fate,
    minus: Fate,
}

/// The paper's Case I level: the two ends of the minor axis.
fn case_i() -> Level {
    Level {
        setting: casimir_core::Setting::paper(),
        plus: PLUS,
        minus: MINUS,
    }
}

/// The level of `level` with its map drawn from `grid` (every cell's
/// settling time set to 0, so the shade is uniform), and the clip-from-model
/// matrix and rectangle of its momentum view.
fn draw(gpu: &Gpu, grid: &FateGrid, level: Level) -> (RgbaImage, Mat4) {
    let run = casimir::run::Run::new(level.setting, 16).unwrap();
    let mut flat = grid.clone();
    for c in &mut flat.cells {
        c.t_settle = 0.0;
    }
    let fates = std::sync::Arc::new(casimir::fate_map::texture_of(&flat));
    let mut clip_from_unit = Mat4::IDENTITY;
    let image = render_views_edited(gpu, &run, SIZE, |momentum, _| {
        casimir::scene::attach_fate_map(momentum, &run, &fates, 1);
        let surface = momentum.surface.as_ref().unwrap();
        clip_from_unit = momentum.view_proj * surface.model;
    })
    .unwrap();
    (image, clip_from_unit)
}

fn uniform(grid: &FateGrid, fate: Fate) -> FateGrid {
    let mut g = grid.clone();
    for c in &mut g.cells {
        c.fate = fate;
    }
    g
}

/// Measures `grid`'s drawn boundaries against the true fates.
fn measure(gpu: &Gpu, grid: &FateGrid, level: Level) -> Displacement {
    let (map, _) = draw(gpu, grid, level);
    measure_image(gpu, &map, level)
}

/// Measures the boundaries of a fate map of the paper's Case I level drawn
/// at 1280×720 as `casimir fate --out` draws it (`map`) against the true
/// fates.
fn measure_image(gpu: &Gpu, map: &RgbaImage, level: Level) -> Displacement {
    let body = level.setting.body().unwrap();
    let h = body.energy(&level.setting.x0);
    let grid = FateGrid::from_outcomes(
        1,
        1,
        &[casimir_core::fate::Outcome {
            start: [0.0; 3],
            fate: level.plus,
            t_settle: 0.0,
        }],
    );
    let grid = &grid;
    let (plus, clip_from_unit) = draw(gpu, &uniform(grid, level.plus), level);
    let (minus, _) = draw(gpu, &uniform(grid, level.minus), level);
    let (momentum, _) = casimir::scene::layout(casimir::render::ViewRect::full(SIZE));
    let (w, hgt) = (momentum.width as i32, momentum.height as i32);
    let drawn = drawn_fates([map, &plus, &minus], w, hgt);
    let at = |x: i32, y: i32| {
        (x >= 0 && y >= 0 && x < w && y < hgt)
            .then(|| drawn[(y * w + x) as usize])
            .flatten()
    };
    let candidates = near_boundaries(&drawn, w, hgt);
    let stride = (candidates.len() / 1500).max(1);
    let unit_from_clip = clip_from_unit.inverse();
    let semi = body.inertia().map(|i| (2.0 * i * h).sqrt());
    let mut displacements = Vec::new();
    let mut worst = ([0.0; 3], 0.0, 0.0);
    for &n in candidates.iter().step_by(stride) {
        let (x, y) = (n % w, n / w);
        let ndc = (
            2.0 * (x as f32 + 0.5) / w as f32 - 1.0,
            1.0 - 2.0 * (y as f32 + 0.5) / hgt as f32,
        );
        let unproject = |z: f32| {
            let p = unit_from_clip * Vec4::new(ndc.0, ndc.1, z, 1.0);
            p.truncate() / p.w
        };
        let (near_p, far_p) = (unproject(0.0), unproject(1.0));
        let Some(p) = first_hit(near_p, far_p) else {
            continue;
        };
        let x0 = std::array::from_fn(|k| semi[k] * f64::from(p[k]));
        let truth = classify(&body, &x0, casimir::fate_map::T_MAX).fate;
        let truly_plus = if truth == level.plus {
            true
        } else if truth == level.minus {
            false
        } else {
            continue;
        };
        let shown = drawn[n as usize].unwrap();
        if shown == truly_plus {
            displacements.push(0.0);
            continue;
        }
        let mut best = f64::INFINITY;
        for dy in -16..=16 {
            for dx in -16..=16 {
                if at(x + dx, y + dy) == Some(truly_plus) {
                    best = best.min(f64::from(dx * dx + dy * dy).sqrt());
                }
            }
        }
        displacements.push(best.min(17.0));
        if best > worst.2 {
            let r = casimir_core::vector::norm(&x0);
            let angle = (x0[2].abs() / r).clamp(-1.0, 1.0).acos().to_degrees();
            worst = (x0, angle, best);
        }
    }
    let wrong = displacements.iter().filter(|&&d| d > 0.0).count();
    let mut sorted = displacements.clone();
    sorted.sort_by(f64::total_cmp);
    let p99 = sorted
        .get((sorted.len() as f64 * 0.99) as usize)
        .copied()
        .unwrap_or(0.0);
    Displacement {
        sampled: displacements.len(),
        wrong,
        max: sorted.last().copied().unwrap_or(0.0),
        p99,
        worst: (worst.0, worst.1),
    }
}

/// The drawn fate of each pixel of the momentum view (`w × h`, row by row):
/// `Some(true)` for `+3`, `Some(false)` for `−3`, `None` where the pictures
/// with every cell `+3` and every cell `−3` agree (no surface there).
fn drawn_fates([map, plus, minus]: [&RgbaImage; 3], w: i32, h: i32) -> Vec<Option<bool>> {
    let d2 = |a: &Rgba<u8>, b: &Rgba<u8>| -> i32 {
        (0..3)
            .map(|c| (i32::from(a[c]) - i32::from(b[c])).pow(2))
            .sum()
    };
    let chroma = |a: &Rgba<u8>| {
        let v = Vec3::new(f32::from(a[0]), f32::from(a[1]), f32::from(a[2]));
        v / v.length().max(1.0)
    };
    (0..w * h)
        .map(|n| {
            let (x, y) = ((n % w) as u32, (n / w) as u32);
            let (p, m, a) = (
                plus.get_pixel(x, y),
                minus.get_pixel(x, y),
                map.get_pixel(x, y),
            );
            let (cp, cm, ca) = (chroma(p), chroma(m), chroma(a));
            (d2(p, m) > 12 * 12).then(|| ca.distance(cp) < ca.distance(cm))
        })
        .collect()
}

/// The pixels within 4 px of a drawn boundary (a pixel with a 4-neighbour
/// drawn otherwise), by index.
fn near_boundaries(drawn: &[Option<bool>], w: i32, h: i32) -> Vec<i32> {
    let at = |x: i32, y: i32| {
        (x >= 0 && y >= 0 && x < w && y < h)
            .then(|| drawn[(y * w + x) as usize])
            .flatten()
    };
    let edge = |x: i32, y: i32| {
        at(x, y).is_some_and(|c| {
            [(1, 0), (-1, 0), (0, 1), (0, -1)]
                .iter()
                .any(|(dx, dy)| at(x + dx, y + dy).is_some_and(|o| o != c))
        })
    };
    let mut near = vec![false; (w * h) as usize];
    for (x, y) in (0..w * h)
        .map(|n| (n % w, n / w))
        .filter(|&(x, y)| edge(x, y))
    {
        for dy in -4..=4 {
            for dx in -4..=4 {
                if at(x + dx, y + dy).is_some() {
                    near[((y + dy) * w + x + dx) as usize] = true;
                }
            }
        }
    }
    (0..w * h).filter(|&n| near[n as usize]).collect()
}

/// The first point where the segment from `a` to `b` meets the unit sphere.
pub(super) fn first_hit(a: Vec3, b: Vec3) -> Option<Vec3> {
    let d = b - a;
    let (qa, qb, qc) = (d.dot(d), 2.0 * a.dot(d), a.dot(a) - 1.0);
    let disc = qb * qb - 4.0 * qa * qc;
    (disc >= 0.0).then(|| a + d * ((-qb - disc.sqrt()) / (2.0 * qa)))
}

/// The Remark's Case III at M₀ = 0.6 from the paper's x0: every start ends
/// at an end of the major axis, the two basins spiralling about the minor
/// axis, whose `+x₃` end lies near the silhouette in the default view.
fn case_iii() -> Level {
    let mut setting = casimir_core::Setting::paper();
    setting.case = casimir_core::Case::III { m0: 0.6 };
    Level {
        setting,
        plus: Fate::AxisEnd { axis: 0, sign: 1 },
        minus: Fate::AxisEnd { axis: 0, sign: -1 },
    }
}

/// Asserts that `level`'s refined 512×1024 map is drawn within 2 px of the
/// true boundaries (p99 within 1 px), and that the measure sees the
/// staircase of the first level (32×64) alone.
fn assert_sharp(gpu: &Gpu, level: Level, name: &str) {
    let body = level.setting.body().unwrap();
    let h = body.energy(&level.setting.x0);
    let threads = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    let fine = refined_grid(&body, h, casimir::fate_map::T_MAX, LEVELS.len(), threads);
    assert_eq!((fine.rows, fine.cols), (512, 1024));
    let sharp = measure(gpu, &fine, level);
    eprintln!("{name} 512×1024: {sharp:?}");
    assert!(sharp.sampled > 500, "{name}: {sharp:?}");
    assert!(
        sharp.max <= 2.0 && sharp.p99 <= 1.0,
        "{name}: the boundary is off by more than 2 px: {sharp:?}"
    );
    let coarse = refined_grid(&body, h, casimir::fate_map::T_MAX, 1, threads);
    let stairs = measure(gpu, &coarse, level);
    eprintln!("{name} 32×64: {stairs:?}");
    assert!(
        stairs.max > 4.0 && stairs.wrong > sharp.wrong,
        "{name}: {stairs:?} vs {sharp:?}"
    );
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn the_basin_boundaries_are_drawn_within_two_pixels() {
    let gpu = Gpu::new().expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)");
    assert_sharp(&gpu, case_i(), "Case I");
    // The spiral's centre near the silhouette: there the map must be read
    // where the pixel's ray meets the ellipsoid, not on the mesh's chord
    // (`on_sphere` in shaders/mesh.wgsl; read on the chord, max 2.24 px).
    assert_sharp(&gpu, case_iii(), "Case III (M₀ = 0.6)");
    // Any other picture of Case I's map, e.g. an older casimir's `fate --out`.
    if let Some(path) = std::env::var_os("FATE_BOUNDARY_IMAGE") {
        let other = image::open(&path).unwrap().to_rgba8();
        eprintln!(
            "{}: {:?}",
            path.to_string_lossy(),
            measure_image(&gpu, &other, case_i())
        );
    }
}
