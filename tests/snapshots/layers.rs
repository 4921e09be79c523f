//! The frame's parts: each layer left out and put back, the shader's grid
//! against plane geometry, and frames started from the cached backdrop.

use super::*;
use casimir::native::headless::{Gpu, render_views_edited, run_until};
use casimir::params::RawSetting;
use image::RgbaImage;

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
