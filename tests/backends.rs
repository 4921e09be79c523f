//! Every backend draws the same picture: the same scene on Mesa's lavapipe
//! (Vulkan) and llvmpipe (GL), in one process; the blank-view guard; a cloud
//! on GL without compute; and `casimir screenshot --backend`.
//!
//! They need both Mesa drivers (`mesa-vulkan-drivers` for lavapipe, EGL's
//! llvmpipe for GL), hence `#[ignore]`; `scripts/check.sh` installs both and
//! runs them. Tolerance between the two backends: a pixel differs when a
//! channel is off by more than 24/255 (as `tests/snapshots/`), and at most
//! 0.05 % of the pixels may differ. Measured on the Mesa 22.3 pair:
//! see `docs/` and the closing note of issue 21 for the figures.

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

use std::process::Command;

use casimir::native::headless::{
    Backend, Gpu, SceneRenderer, guard_views, render_views, run_until,
};
use casimir::params::RawSetting;
use casimir::render::Layers;
use image::RgbaImage;

const PIXEL_TOLERANCE: u8 = 24;
const MAX_DIFFERING: f64 = 0.0005;

fn gpu(backend: Backend) -> Gpu {
    Gpu::on(backend).unwrap_or_else(|e| {
        panic!(
            "{backend:?}: {e:#} (install mesa-vulkan-drivers for lavapipe; GL is EGL's llvmpipe)"
        )
    })
}

fn setting(case: &str, x0: [f64; 3]) -> casimir_core::Setting {
    RawSetting {
        case: casimir_core::CaseKind::parse(case).expect("a case name"),
        m0: (case == "III").then_some(0.6),
        x0,
        ..RawSetting::default()
    }
    .build()
    .expect("valid test setting")
}

/// The share of pixels that differ by more than [`PIXEL_TOLERANCE`].
fn differing(a: &RgbaImage, b: &RgbaImage) -> f64 {
    assert_eq!(a.dimensions(), b.dimensions());
    let n = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| (0..3).any(|c| p[c].abs_diff(q[c]) > PIXEL_TOLERANCE))
        .count();
    n as f64 / f64::from(a.width() * a.height())
}

/// The share of pixels of the left half (the momentum view) that are not
/// the background.
fn momentum_coverage(image: &RgbaImage) -> f64 {
    let bg = casimir::scene::BACKGROUND.map(|c| (c * 255.0).round() as u8);
    let half = image.width() / 2;
    let drawn = (0..image.height())
        .flat_map(|y| (0..half).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let p = image.get_pixel(x, y);
            (0..3).any(|c| p[c].abs_diff(bg[c]) > 2)
        })
        .count();
    drawn as f64 / f64::from(half * image.height())
}

/// The two-view scene (momentum left, body right) with 4× MSAA, as
/// `casimir screenshot` draws it: on GL the resolve once kept only the last
/// view (the body), and the momentum view came out as background. Each
/// backend's picture must show both views and match the other's.
#[test]
#[ignore = "needs lavapipe and llvmpipe; run by scripts/check.sh"]
fn every_view_is_drawn_the_same_on_vulkan_and_gl() {
    let cases = [
        ("I", [-0.1, 0.2, 0.175]),
        ("II", [0.5, 0.1, -0.08]),
        ("free", [-0.1, 0.2, 0.175]),
    ];
    let (vulkan, gl) = (gpu(Backend::Vulkan), gpu(Backend::Gl));
    assert!(
        vulkan.describe().contains("Vulkan"),
        "{}",
        vulkan.describe()
    );
    assert!(gl.describe().contains("Gl"), "{}", gl.describe());
    for (case, x0) in cases {
        let run = run_until(setting(case, x0), 60.0, 20_000).expect("runs");
        let a = render_views(&vulkan, &run, (640, 360)).expect("Vulkan draws every view");
        let b = render_views(&gl, &run, (640, 360)).expect("GL draws every view");
        for (name, image) in [("Vulkan", &a), ("GL", &b)] {
            let coverage = momentum_coverage(image);
            assert!(
                coverage > 0.2,
                "case {case} on {name}: the momentum view covers {:.1} % of its half",
                100.0 * coverage
            );
        }
        let share = differing(&a, &b);
        eprintln!(
            "case {case}: {:.4} % of pixels differ between Vulkan and GL",
            100.0 * share
        );
        assert!(
            share <= MAX_DIFFERING,
            "case {case}: {:.3} % of pixels differ between Vulkan and GL (allowed {:.3} %)",
            100.0 * share,
            100.0 * MAX_DIFFERING
        );
    }
}

/// The guard in the picture path fires on a deliberately broken pass (every
/// layer switched off, so the meshes the views ask for draw nothing) and
/// names both views; the same views drawn whole pass it.
#[test]
#[ignore = "needs lavapipe and llvmpipe; run by scripts/check.sh"]
fn the_blank_view_guard_fires_on_a_broken_pass() {
    for backend in [Backend::Vulkan, Backend::Gl] {
        let gpu = gpu(backend);
        let run = run_until(setting("I", [-0.1, 0.2, 0.175]), 10.0, 20_000).expect("runs");
        let mut scene = SceneRenderer::new(&gpu);
        let size = (320, 180);
        let mut draw = |layers: Layers| {
            scene.renderer_mut().set_layers(layers);
            let texture = gpu.target(size);
            let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
            let views = scene.render(&gpu, &run, &view, size);
            let image = gpu.read(&texture).expect("reads back");
            guard_views(&gpu, &image, &views)
        };
        draw(Layers::ALL).expect("the whole picture passes");
        let broken = Layers {
            opaque: false,
            cloud: false,
            glass: false,
            lines: false,
        };
        let message = draw(broken)
            .expect_err("a pass that draws nothing")
            .to_string();
        assert!(
            message.contains("momentum") && message.contains("body") && message.contains("blank"),
            "{backend:?}: {message}"
        );
    }
}

/// The cloud on a GL device without compute (WebGL2's limits, as on GLES
/// 3.0): the CPU path, drawn as instanced sprites, shows in the momentum view
/// and matches the same cloud drawn as sprites on Vulkan.
#[test]
#[ignore = "needs lavapipe and llvmpipe; run by scripts/check.sh"]
fn a_cloud_is_drawn_as_sprites_on_gl_without_compute() {
    let webgl2 = |limits: &mut wgpu::Limits| {
        *limits = wgpu::Limits::downlevel_webgl2_defaults().using_resolution(limits.clone());
    };
    let gl = Gpu::open(Backend::Gl, webgl2).expect("a GL device");
    assert!(
        !casimir::render::cloud::supports_compute(&gl.adapter, &gl.device),
        "the device still computes"
    );
    let vulkan = gpu(Backend::Vulkan);
    let setting = setting("III", [0.5, 0.1, -0.08]);
    let run = run_until(setting, 100.0, 20_000).expect("runs");
    let request = casimir::cloud::CloudRequest {
        n: 3000,
        ..casimir::cloud::CloudRequest::default()
    };
    let mut cloud = casimir::cloud::Cloud::new(&setting, request, false, false).expect("a cloud");
    cloud.advance_to(100.0);
    let scale = casimir::scene::momentum_scale(&run) as f32;
    let mut draw = |gpu: &Gpu, with_cloud: bool, splat: bool| {
        let mut scene = SceneRenderer::new(gpu);
        scene.renderer_mut().set_cloud_splat(splat);
        let texture = gpu.target((640, 360));
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        scene.render_edited(gpu, &run, &view, (640, 360), |momentum, _| {
            if with_cloud {
                momentum.cloud = Some(cloud.draw(scale, 3.0));
            }
        });
        gpu.read(&texture).expect("reads back")
    };
    let with = draw(&gl, true, true);
    let without = draw(&gl, false, true);
    let cloud_share = differing(&with, &without);
    assert!(
        cloud_share > 0.01,
        "the cloud changed {:.3} % of the GL picture",
        100.0 * cloud_share
    );
    let sprites_on_vulkan = draw(&vulkan, true, false);
    let share = differing(&with, &sprites_on_vulkan);
    eprintln!(
        "sprites: {:.4} % differ between GL and Vulkan; the cloud is {:.2} %",
        100.0 * share,
        100.0 * cloud_share
    );
    assert!(
        share <= MAX_DIFFERING,
        "{:.3} % of pixels differ between the sprites on GL and on Vulkan",
        100.0 * share
    );
}

fn casimir(args: &[&str], envs: &[(&str, &str)]) -> std::process::Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_casimir"));
    command.args(args);
    for (k, v) in envs {
        command.env(k, v);
    }
    command.output().expect("runs casimir")
}

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("casimir-backends-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// The pictures of [`every_picture_of_the_command_line_is_the_same_on_vulkan_and_gl`]:
/// a name and the command line (`--size 480x270` unless given).
fn command_line_pictures() -> Vec<(&'static str, String)> {
    [
        ("views", "screenshot --case I --t 30"),
        ("ui", "screenshot --case I --t 30 --ui --size 960x600"),
        (
            "cloud",
            "screenshot --case III --m0 0.6 --t 50 --cloud 2000",
        ),
        (
            "typed",
            "screenshot --hamiltonian x^2/2+z --casimir (y^2+z^2)/2 --x0=0.5,0.6,-0.4 --t 20",
        ),
        ("fate", "fate --n 50 --t-max 50"),
        ("precision", "precision --t-end 5 --size 900x600"),
        ("frames", "screenshot --frames 2 --every 5 --t 0"),
    ]
    .into_iter()
    .map(|(name, args)| (name, args.to_owned()))
    .collect()
}

/// `args` (split at spaces) drawn with `--backend backend` into the image
/// `name`; checks that the run names the adapter (`said`) and returns the
/// picture (a sequence's second frame).
fn picture_on(name: &str, args: &str, (backend, said): (&str, &str)) -> RgbaImage {
    let out = temp(&format!("{name}-{backend}"));
    let _ = std::fs::remove_dir_all(&out);
    let sequence = args.contains("--frames");
    let png = out.with_extension("png");
    let target = if sequence { out.clone() } else { png.clone() };
    let mut all: Vec<&str> = args.split(' ').collect();
    if !all.contains(&"--size") {
        all.extend(["--size", "480x270"]);
    }
    all.extend(["--backend", backend, "--out", target.to_str().unwrap()]);
    let o = casimir(&all, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{name} on {backend}: {err}");
    assert!(err.contains(said), "{name} on {backend}: {err}");
    let file = if sequence {
        out.join("frame-0001.png")
    } else {
        png
    };
    image::open(&file).unwrap().to_rgba8()
}

/// Every picture the command line makes — the 3D views, the whole window
/// (`--ui`), a CPU cloud, a typed system, the fate map, the work–precision
/// diagram and a frame of a sequence — drawn with `--backend vulkan` and `--backend gl`: each run
/// names the adapter it used, and the two pictures agree within the
/// tolerance.
#[test]
#[ignore = "needs lavapipe and llvmpipe; run by scripts/check.sh"]
fn every_picture_of_the_command_line_is_the_same_on_vulkan_and_gl() {
    for (name, args) in command_line_pictures() {
        let a = picture_on(name, &args, ("vulkan", "Vulkan"));
        let b = picture_on(name, &args, ("gl", "Gl"));
        let share = differing(&a, &b);
        eprintln!(
            "{name}: {:.4} % of pixels differ between Vulkan and GL",
            100.0 * share
        );
        assert!(
            share <= MAX_DIFFERING,
            "{name}: {:.3} % of pixels differ between Vulkan and GL (allowed {:.3} %)",
            100.0 * share,
            100.0 * MAX_DIFFERING
        );
    }
}

/// `screenshot --cloud --backend gl --limits webgl2` (a device without
/// compute, as the page's WebGL2 path): the CPU cloud, drawn as sprites,
/// shows, and the same picture comes out on Vulkan with those limits;
/// `--device gpu` there is a usage error naming the flag.
#[test]
#[ignore = "needs lavapipe and llvmpipe; run by scripts/check.sh"]
fn a_cloud_shows_on_a_device_without_compute() {
    let shot = |backend: &str, cloud: &str| {
        let out = temp(&format!("webgl2-{backend}-{cloud}.png"));
        let args = [
            "screenshot",
            "--case",
            "III",
            "--m0",
            "0.6",
            "--t",
            "50",
            "--size",
            "480x270",
            "--limits",
            "webgl2",
            "--backend",
            backend,
            "--cloud",
            cloud,
            "--out",
            out.to_str().unwrap(),
        ];
        let o = casimir(&args, &[]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        image::open(&out).unwrap().to_rgba8()
    };
    let with = shot("gl", "3000");
    let share = differing(&with, &shot("gl", "0"));
    assert!(
        share > 0.01,
        "the cloud changed {:.3} % of the picture",
        100.0 * share
    );
    let share = differing(&with, &shot("vulkan", "3000"));
    assert!(share <= MAX_DIFFERING, "{:.3} % differ", 100.0 * share);
    let o = casimir(
        &[
            "screenshot",
            "--limits",
            "webgl2",
            "--backend",
            "gl",
            "--cloud",
            "100",
            "--device",
            "gpu",
            "--out",
            temp("no.png").to_str().unwrap(),
        ],
        &[],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--device gpu") && err.contains("no compute"),
        "{err}"
    );
}

/// A backend that is not there: exit 2, one line naming `--backend` and the
/// adapters there are, nothing on stdout, no file.
#[test]
#[ignore = "needs lavapipe and llvmpipe; run by scripts/check.sh"]
fn a_missing_backend_is_a_usage_error_listing_what_is_there() {
    let out = temp("metal.png");
    let o = casimir(
        &[
            "screenshot",
            "--backend",
            "metal",
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(o.stdout.is_empty());
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("--backend metal") && err.contains("Vulkan: ") && err.contains("Gl: "),
        "{err}"
    );
    assert!(!out.exists());
}
