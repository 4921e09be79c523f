//! Time per frame on whatever adapter wgpu finds (the CPU adapter, lavapipe, on
//! CI machines): simulation step + scene build + render + GPU wait, at
//! 1280×720 with a 100 000-point trail. Prints the median and the 95th
//! percentile over 120 frames, and the parts separately. Then, for each
//! custom-system preset, the longest frame's share of the level job
//! (equilibria and level surfaces, `casimir::levels`) at its 4 ms budget.
//! Then the frame with a cloud of 1, 10⁴ and 10⁵ particles on the GPU path
//! (where the adapter computes: the compute pass in the frame's encoder and
//! the cloud drawn from the same buffer: every frame by the compute splat,
//! then by the splat and by instanced sprites on alternate frames), the run's
//! clock at 10 t/s; with 10⁴, the ellipsoid's grid drawn by the glass shader
//! against the polylines it replaced, frames from the cached backdrop against
//! frames drawn in full (the camera still, then turning), and each layer's
//! share of the frame.
//!
//! `cargo bench --bench frame`; `CASIMIR_BENCH_PROFILE=N[,LAYERS]` draws
//! only frames with a cloud of N, for a profiler ([`profile`]).

use std::time::Instant;

use casimir::app::{default_body_camera, default_momentum_camera};
use casimir::native::headless::{Gpu, run_until};
use casimir::render::{Layers, Renderer, View3d, ViewRect, supported_sample_count, target_texture};
use casimir::scene::{self, SceneOptions};

fn percentile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

/// The two views of `run` with the default cameras.
fn build_views(
    momentum: &mut View3d,
    body: &mut View3d,
    run: &casimir::run::Run,
    (left, right): (ViewRect, ViewRect),
    options: &SceneOptions,
) {
    scene::momentum_view(momentum, run, &default_momentum_camera(), left, options);
    scene::body_view(body, run, &default_body_camera(), right, options);
}

/// Renders the two views into `view` and waits for the GPU.
fn render_and_wait(
    gpu: &Gpu,
    renderer: &mut Renderer,
    view: &wgpu::TextureView,
    size: (u32, u32),
    (left, right): (ViewRect, ViewRect),
    momentum: &View3d,
    body: &View3d,
) {
    renderer.render(
        &gpu.device,
        &gpu.queue,
        view,
        size,
        scene::BACKGROUND,
        &[(left, momentum), (right, body)],
    );
    let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
}

fn main() {
    // `cargo bench` passes --bench; there is nothing to filter.
    let gpu = match Gpu::new() {
        Ok(gpu) => gpu,
        Err(e) => {
            eprintln!("frame benchmark: {e:#}");
            std::process::exit(1);
        }
    };
    let size = (1280, 720);
    if let Ok(spec) = std::env::var("CASIMIR_BENCH_PROFILE") {
        profile(&gpu, size, &spec);
        return;
    }
    // A run whose trail holds at least 100 000 points for the whole measurement:
    // RK4 at dt = 0.01 adds one point per step; the capacity is large enough that
    // no thinning happens while the ~2 200 points of the measured frames arrive.
    let mut setting = casimir_core::Setting::paper();
    setting.method = casimir_core::Method::Rk4 { dt: 0.01 };
    let mut run = run_until(setting, 1000.0, 110_000).expect("runs");
    assert!(
        run.trail.len() >= 100_000,
        "trail has {} points",
        run.trail.len()
    );
    let texture = target_texture(&gpu.device, "bench target", size);
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    let samples = std::env::var("CASIMIR_BENCH_SAMPLES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| supported_sample_count(&gpu.adapter, true));
    let mut renderer = Renderer::new(&gpu.device, samples);
    if std::env::var_os("CASIMIR_BENCH_NO_TRAIL").is_some() {
        run.trail = casimir::run::Trail::new(16);
    }
    let (mut momentum, mut body) = (View3d::default(), View3d::default());
    let options = SceneOptions::default();
    let (left, right) = scene::layout(ViewRect::full(size));
    let (mut total, mut sim, mut build, mut render) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for frame in 0..130 {
        let t0 = Instant::now();
        run.advance(10.0 / 60.0);
        let t1 = Instant::now();
        build_views(&mut momentum, &mut body, &run, (left, right), &options);
        let t2 = Instant::now();
        render_and_wait(
            &gpu,
            &mut renderer,
            &view,
            size,
            (left, right),
            &momentum,
            &body,
        );
        let t3 = Instant::now();
        if frame >= 10 {
            total.push((t3 - t0).as_secs_f64() * 1e3);
            sim.push((t1 - t0).as_secs_f64() * 1e3);
            build.push((t2 - t1).as_secs_f64() * 1e3);
            render.push((t3 - t2).as_secs_f64() * 1e3);
        }
    }
    println!(
        "adapter: {}, {} MSAA samples, 1280x720, trail {} points at the end",
        gpu.describe(),
        renderer.samples(),
        run.trail.len()
    );
    println!(
        "frame: median {:.2} ms, p95 {:.2} ms (simulation {:.3} ms, scene build {:.2} ms, render + GPU wait {:.2} ms, medians)",
        percentile(&mut total.clone(), 0.5),
        percentile(&mut total, 0.95),
        percentile(&mut sim, 0.5),
        percentile(&mut build, 0.5),
        percentile(&mut render, 0.5)
    );
    cloud_frames(&gpu, &mut renderer, &view, size);
    for preset in &casimir_core::custom::PRESETS {
        let setting = casimir_core::Setting {
            x0: preset.x0,
            ..casimir_core::Setting::paper()
        };
        let run =
            casimir::run::Run::with_system(setting, Some(&preset.spec()), 100).expect("valid");
        let mut job = casimir::levels::LevelJob::default();
        let (mut longest, mut frames) = (0.0_f64, 0);
        while !job.idle() {
            let t = Instant::now();
            job.step(&run, casimir::levels::FRAME_BUDGET_S);
            longest = longest.max(t.elapsed().as_secs_f64() * 1e3);
            frames += 1;
        }
        println!(
            "level job, {}: {frames} frames, longest {longest:.2} ms (budget {:.0} ms)",
            preset.key,
            casimir::levels::FRAME_BUDGET_S * 1e3
        );
    }
}

/// `CASIMIR_BENCH_PROFILE=N[,LAYERS]`: only frames with a GPU cloud of `N`
/// particles (600 measured after 100 of warm-up, MSAA off, drawn as
/// [`cloud_frame_times`] draws them), for a profiler (`perf record`) to
/// watch; `LAYERS` names the layers drawn (`o` opaque meshes, `c` the cloud,
/// `g` glass, `l` lines, or `none`; all when left out). Prints the median
/// frame time, and those of the first and the last tenth of the frames.
fn profile(gpu: &Gpu, size: (u32, u32), spec: &str) {
    let (n, names) = spec.split_once(',').unwrap_or((spec, "ocgl"));
    let known = names == "none" || names.chars().all(|c| "ocgl".contains(c));
    let (Ok(n), true) = (n.trim().parse::<usize>(), known) else {
        eprintln!(
            "CASIMIR_BENCH_PROFILE: expected N[,LAYERS], a particle count and any of the letters o, c, g, l (or none), got {spec:?}"
        );
        std::process::exit(2);
    };
    let layers = Layers {
        opaque: names.contains('o'),
        cloud: names.contains('c'),
        glass: names.contains('g'),
        lines: names.contains('l'),
    };
    let texture = target_texture(&gpu.device, "bench target", size);
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    let mut renderer = Renderer::new(&gpu.device, 1);
    let same: &Setting = &move |r, _| r.set_layers(layers);
    let (times, t) = cloud_frame_times(gpu, &mut renderer, &view, size, n, &[same; 10]);
    // Back in the order the frames were drawn (the settings took turns).
    let in_order: Vec<f64> = (0..times[0].len())
        .flat_map(|k| times.iter().map(move |setting| setting[k]))
        .collect();
    let tenth = in_order.len() / 10;
    let (mut first, mut last) = (
        in_order[..tenth].to_vec(),
        in_order[in_order.len() - tenth..].to_vec(),
    );
    let mut all = in_order;
    println!(
        "profile: {} frames with a GPU cloud of {n}, layers {names}: median {:.2} ms (first tenth {:.2} ms, last tenth {:.2} ms, t = {t:.0} at the end)",
        all.len(),
        percentile(&mut all, 0.5),
        percentile(&mut first, 0.5),
        percentile(&mut last, 0.5),
    );
}

/// One way of drawing a frame in [`cloud_frame_times`]: set on the renderer,
/// or an edit of the momentum view once the scene is built.
type Setting = dyn Fn(&mut Renderer, &mut View3d);

/// Frame times with a GPU cloud of `n` particles (the run's clock at 10
/// t/s), 60 frames per setting after 10 of warm-up: the frames take the
/// `settings` in turn, so every setting sees the same cloud and the same
/// machine. Returns one list of frame times (ms) per setting.
fn cloud_frame_times(
    gpu: &Gpu,
    renderer: &mut Renderer,
    view: &wgpu::TextureView,
    size: (u32, u32),
    n: usize,
    settings: &[&Setting],
) -> (Vec<Vec<f64>>, f64) {
    use casimir::cloud::{Cloud, CloudRequest, sprite_size};
    let setting = casimir_core::Setting::paper();
    let options = SceneOptions::default();
    let (left, right) = scene::layout(ViewRect::full(size));
    let mut run = run_until(setting, 1.0, 20_000).expect("runs");
    let request = CloudRequest {
        n,
        ..CloudRequest::default()
    };
    let mut cloud = Cloud::new(&setting, request, true, true).expect("a cloud");
    let (mut momentum, mut body) = (View3d::default(), View3d::default());
    let mut times = vec![Vec::new(); settings.len()];
    for frame in 0..(10 + 60) * settings.len() {
        let which = frame % settings.len();
        let t0 = Instant::now();
        run.advance(10.0 / 60.0);
        cloud.advance_to(run.sim().time());
        build_views(&mut momentum, &mut body, &run, (left, right), &options);
        let scale = scene::momentum_scale(&run) as f32;
        momentum.cloud = Some(cloud.draw(scale, sprite_size(n)));
        settings[which](renderer, &mut momentum);
        render_and_wait(gpu, renderer, view, size, (left, right), &momentum, &body);
        if frame >= 10 * settings.len() {
            times[which].push(t0.elapsed().as_secs_f64() * 1e3);
        }
    }
    renderer.set_cloud_splat(true);
    renderer.set_backdrop(true);
    renderer.set_layers(Layers::ALL);
    (times, run.sim().time())
}

/// Turns the view's camera by a frame-to-frame different small angle about
/// the vertical, as a drag would.
fn turn(view: &mut View3d) {
    use std::sync::atomic::{AtomicU32, Ordering};
    static FRAME: AtomicU32 = AtomicU32::new(0);
    let k = FRAME.fetch_add(1, Ordering::Relaxed);
    let angle = 1e-3 * (k % 100) as f32;
    view.view_proj *= glam::Mat4::from_rotation_z(angle);
}

/// [`cloud_frame_times`] with 10⁴ particles, the frame times alone.
fn cloud_10k(
    gpu: &Gpu,
    renderer: &mut Renderer,
    view: &wgpu::TextureView,
    size: (u32, u32),
    settings: &[&Setting],
) -> Vec<Vec<f64>> {
    cloud_frame_times(gpu, renderer, view, size, 10_000, settings).0
}

/// Median and p95 frame times with a GPU cloud of 1 (the frame's own
/// cost), 10⁴ and 10⁵ particles, drawn by the compute rasteriser and as
/// instanced sprites on alternate frames of one run, so both see the same
/// cloud and the same machine. Then each layer's share of the frame with
/// 10⁴ particles: frames with one layer left out, in turn with whole ones.
fn cloud_frames(gpu: &Gpu, renderer: &mut Renderer, view: &wgpu::TextureView, size: (u32, u32)) {
    if !casimir::render::cloud::supports_compute(&gpu.adapter, &gpu.device) {
        println!("cloud frames: the adapter has no compute shaders; not measured");
        return;
    }
    for n in [1, 10_000, 100_000] {
        let (times, _) = cloud_frame_times(
            gpu,
            renderer,
            view,
            size,
            n,
            &[&|r, _| r.set_cloud_splat(true)],
        );
        let mut frames = times.into_iter().next().expect("one setting");
        println!(
            "frame with a GPU cloud of {n}, every frame splatted: median {:.2} ms (p95 {:.2}, 60 frames)",
            percentile(&mut frames, 0.5),
            percentile(&mut frames, 0.95),
        );
        let (times, t) = cloud_frame_times(
            gpu,
            renderer,
            view,
            size,
            n,
            &[&|r, _| r.set_cloud_splat(true), &|r, _| {
                r.set_cloud_splat(false)
            }],
        );
        let [mut splat, mut sprites] = <[Vec<f64>; 2]>::try_from(times).expect("two settings");
        let (m_sprites, m_splat) = (percentile(&mut sprites, 0.5), percentile(&mut splat, 0.5));
        println!(
            "frame with a GPU cloud of {n}: compute splat median {m_splat:.2} ms (p95 {:.2}), instanced sprites median {m_sprites:.2} ms (p95 {:.2}), splat/sprites {:.2} (1280x720, 60 frames each, alternating, t = {t:.1})",
            percentile(&mut splat, 0.95),
            percentile(&mut sprites, 0.95),
            m_splat / m_sprites,
        );
    }
    drawing_choices(gpu, renderer, view, size);
    let without = |f: fn(&mut Layers)| {
        move |r: &mut Renderer, _: &mut View3d| {
            let mut layers = Layers::ALL;
            f(&mut layers);
            r.set_layers(layers);
        }
    };
    let (glass, lines, opaque, cloud) = (
        without(|l| l.glass = false),
        without(|l| l.lines = false),
        without(|l| l.opaque = false),
        without(|l| l.cloud = false),
    );
    let whole = without(|_| {});
    let times = cloud_10k(
        gpu,
        renderer,
        view,
        size,
        &[&whole, &glass, &lines, &opaque, &cloud],
    );
    let medians: Vec<f64> = times
        .into_iter()
        .map(|mut t| percentile(&mut t, 0.5))
        .collect();
    let share = |i: usize| medians[0] - medians[i];
    println!(
        "layers of the frame with a GPU cloud of 10000 (medians, frames taking each setting in turn): whole {:.2} ms; glass {:.2} ms, lines {:.2} ms, opaque meshes {:.2} ms, the cloud's draw {:.2} ms; the rest (simulation, scene build, compute, clears, submit) {:.2} ms",
        medians[0],
        share(1),
        share(2),
        share(3),
        share(4),
        medians[0] - share(1) - share(2) - share(3) - share(4),
    );
}

/// Frames with a GPU cloud of 10⁴ particles drawn two ways each, on
/// alternate frames of one run: the ellipsoid's grid by the glass shader or
/// as polylines, and the frame from the cached backdrop or in full, with the
/// camera still and turning.
fn drawing_choices(gpu: &Gpu, renderer: &mut Renderer, view: &wgpu::TextureView, size: (u32, u32)) {
    // The ellipsoid's grid drawn by the glass shader (as the scene builds
    // it) and as the 19 polylines of 96 segments it replaced.
    let times = cloud_10k(
        gpu,
        renderer,
        view,
        size,
        &[&|r, _| r.set_backdrop(false), &|r, momentum| {
            r.set_backdrop(false);
            momentum.grids_as_polylines(96);
        }],
    );
    let [mut shader, mut polylines] = <[Vec<f64>; 2]>::try_from(times).expect("two settings");
    let (m_shader, m_polylines) = (
        percentile(&mut shader, 0.5),
        percentile(&mut polylines, 0.5),
    );
    println!(
        "frame with a GPU cloud of 10000: ellipsoid grid in the glass shader median {m_shader:.2} ms (p95 {:.2}), as polylines median {m_polylines:.2} ms (p95 {:.2}), shader/polylines {:.2} (60 frames each, alternating)",
        percentile(&mut shader, 0.95),
        percentile(&mut polylines, 0.95),
        m_shader / m_polylines,
    );
    // Frames starting from the cached backdrop (the ellipsoid's back faces
    // over the clear colour) and frames drawing every layer; then the same
    // while the camera turns a little every frame (the backdrop is then
    // never drawn).
    let times = cloud_10k(
        gpu,
        renderer,
        view,
        size,
        &[
            &|r, _| r.set_backdrop(true),
            &|r, _| r.set_backdrop(false),
            &|r, momentum| {
                r.set_backdrop(true);
                turn(momentum);
            },
            &|r, momentum| {
                r.set_backdrop(false);
                turn(momentum);
            },
        ],
    );
    let [mut cached, mut drawn, mut turning_cached, mut turning_drawn] =
        <[Vec<f64>; 4]>::try_from(times).expect("four settings");
    println!(
        "frame with a GPU cloud of 10000, the camera turning: backdrop on median {:.2} ms, off median {:.2} ms",
        percentile(&mut turning_cached, 0.5),
        percentile(&mut turning_drawn, 0.5),
    );
    let (m_cached, m_drawn) = (percentile(&mut cached, 0.5), percentile(&mut drawn, 0.5));
    println!(
        "frame with a GPU cloud of 10000: from the cached backdrop median {m_cached:.2} ms (p95 {:.2}), back faces drawn median {m_drawn:.2} ms (p95 {:.2}), cached/drawn {:.2} (60 frames each, alternating)",
        percentile(&mut cached, 0.95),
        percentile(&mut drawn, 0.95),
        m_cached / m_drawn,
    );
}
