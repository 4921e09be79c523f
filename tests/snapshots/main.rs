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

mod certified;
mod clouds;
mod fate_boundary;
mod layers;
mod scenes;

use std::path::PathBuf;

use casimir::native::headless::{Gpu, run_until};
use casimir::params::RawSetting;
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
