//! Rendering without a window: the 3D views, or the whole app through egui,
//! into an offscreen texture read back as an image.
//!
//! [`Gpu::new`] ([`super::gpu`]) asks wgpu for any adapter, a CPU one (lavapipe, llvmpipe)
//! included. [`render_views`] draws the same [`crate::render::View3d`]s the
//! window draws; [`render_app`] runs [`CasimirApp::show`] in an `egui::Context`
//! with a fixed clock and the light theme, tessellates it and paints it with
//! `egui_wgpu::Renderer` into the texture — the 3D area goes through the same
//! native-texture path as in the window. Textures come back through
//! [`crate::render::readback`], the same read-back as the app's scaled PNG.

use std::sync::Arc;

use anyhow::anyhow;
use image::RgbaImage;

use super::flags::{DEFAULT_MAX_STEPS, UsageError, fixed_step_budget, step_failure};
pub use super::gpu::{Backend, DeviceLimits, Gpu, available_adapters};
pub use super::gpu_fates::{
    Advanced, advance_until, gpu_fates, gpu_fates_timed, gpu_rn_fates, gpu_typed_fates,
    require_compute,
};
use crate::app::{CasimirApp, Clock, default_body_camera, default_momentum_camera};
use crate::live::run::Run;
use crate::render::guard::expects_pixels;
use crate::render::{Renderer, TARGET_FORMAT, View3d, ViewRect, supported_sample_count};
use crate::scene::{self, SceneOptions};

/// A run advanced to simulated time `t`, taking at most `max_steps` steps.
///
/// # Errors
/// The setting is invalid, or a step failed before `t` (the message names the
/// command-line flag to change).
pub fn run_until_with(
    setting: casimir_core::Setting,
    t: f64,
    trail_capacity: usize,
    max_steps: u64,
) -> Result<Run, String> {
    run_system_until(setting, None, t, trail_capacity, max_steps)
}

/// [`run_until_with`] for a custom system (`spec`) or the rigid body (`None`).
///
/// # Errors
/// As [`run_until_with`].
pub fn run_system_until(
    setting: casimir_core::Setting,
    spec: Option<&casimir_core::custom::SystemSpec>,
    t: f64,
    trail_capacity: usize,
    max_steps: u64,
) -> Result<Run, String> {
    let mut run = Run::with_system(setting, spec, trail_capacity)?;
    fixed_step_budget(&setting, t, 0, max_steps)?;
    run.advance_to(t, max_steps)
        .map_err(|e| step_failure(&e, &setting))?;
    Ok(run)
}

/// [`run_until_with`] with the command line's default step budget.
///
/// # Errors
/// As [`run_until_with`].
pub fn run_until(
    setting: casimir_core::Setting,
    t: f64,
    trail_capacity: usize,
) -> Result<Run, String> {
    run_until_with(setting, t, trail_capacity, DEFAULT_MAX_STEPS)
}

/// The 3D views (momentum left, body right) of `run`, at `size`.
pub struct SceneRenderer {
    renderer: Renderer,
    momentum: View3d,
    body: View3d,
}

impl SceneRenderer {
    /// A renderer for `gpu`.
    #[must_use]
    pub fn new(gpu: &Gpu) -> Self {
        Self {
            renderer: Renderer::new(&gpu.device, supported_sample_count(&gpu.adapter, false)),
            momentum: View3d::default(),
            body: View3d::default(),
        }
    }

    /// The renderer (to switch how clouds are drawn, for comparisons).
    pub fn renderer_mut(&mut self) -> &mut Renderer {
        &mut self.renderer
    }

    /// Builds the scene of `run` and renders it into `target` (a view of a
    /// `TARGET_FORMAT` texture of `size`). Returns each view's rectangle and
    /// whether it must leave pixels (for [`crate::render::guard`]).
    pub fn render(
        &mut self,
        gpu: &Gpu,
        run: &Run,
        target: &wgpu::TextureView,
        size: (u32, u32),
    ) -> Vec<(ViewRect, bool)> {
        self.render_edited(gpu, run, target, size, |_, _| {})
    }

    /// [`SceneRenderer::render`], with `edit(momentum, body)` applied to the
    /// built views before drawing (the tests remove parts of the picture to
    /// show that the snapshot comparison notices).
    pub fn render_edited(
        &mut self,
        gpu: &Gpu,
        run: &Run,
        target: &wgpu::TextureView,
        size: (u32, u32),
        edit: impl FnOnce(&mut View3d, &mut View3d),
    ) -> Vec<(ViewRect, bool)> {
        let options = SceneOptions::default();
        if run.spec().is_some() {
            // A custom system: the whole image, its surfaces computed in full.
            let mut levels = crate::custom::levels::LevelJob::default();
            while !levels.idle() {
                levels.step(run, 1.0);
            }
            let full = ViewRect::full(size);
            crate::custom::scene::custom_view(
                &mut self.momentum,
                run,
                &levels,
                &default_momentum_camera(),
                full,
                &options,
            );
            self.body.clear();
            edit(&mut self.momentum, &mut self.body);
            self.renderer.render(
                &gpu.device,
                &gpu.queue,
                target,
                size,
                scene::BACKGROUND,
                &[(full, &self.momentum)],
            );
            return vec![(full, expects_pixels(&self.momentum))];
        }
        let (left, right) = scene::layout(ViewRect::full(size));
        scene::momentum_view(
            &mut self.momentum,
            run,
            &default_momentum_camera(),
            left,
            &options,
        );
        scene::body_view(&mut self.body, run, &default_body_camera(), right, &options);
        edit(&mut self.momentum, &mut self.body);
        self.renderer.render(
            &gpu.device,
            &gpu.queue,
            target,
            size,
            scene::BACKGROUND,
            &[(left, &self.momentum), (right, &self.body)],
        );
        vec![
            (left, expects_pixels(&self.momentum)),
            (right, expects_pixels(&self.body)),
        ]
    }
}

/// Fails when a view that was asked to draw a mesh came out as one flat
/// colour (the background, or never written) (see [`crate::render::guard`]): no blank picture is ever
/// written with exit 0.
///
/// # Errors
/// The names of the blank views, the adapter, and what to try.
pub fn guard_views(gpu: &Gpu, image: &RgbaImage, views: &[(ViewRect, bool)]) -> anyhow::Result<()> {
    let blank = crate::render::guard::blank_views(image.as_raw(), image.dimensions(), views);
    blank_failure(gpu, &blank)
}

/// The error for the views `blank` (indices into [`VIEW_NAMES`]), if any.
fn blank_failure(gpu: &Gpu, blank: &[usize]) -> anyhow::Result<()> {
    if blank.is_empty() {
        return Ok(());
    }
    let which: Vec<&str> = blank
        .iter()
        .map(|&i| VIEW_NAMES.get(i).copied().unwrap_or("3D"))
        .collect();
    Err(anyhow!(
        "the {} view came out blank on {} although it was asked to draw meshes: a rendering failure on this adapter, so no picture was written; try another --backend (vulkan or gl) and report it",
        which.join(" and the "),
        gpu.describe()
    ))
}

/// The names of the views [`SceneRenderer::render`] draws, in order.
const VIEW_NAMES: [&str; 2] = ["momentum", "body"];

/// Renders the 3D views of `run` to an image.
///
/// # Errors
/// Read-back failed.
pub fn render_views(gpu: &Gpu, run: &Run, size: (u32, u32)) -> anyhow::Result<RgbaImage> {
    render_views_edited(gpu, run, size, |_, _| {})
}

/// [`render_views`] with `edit(momentum, body)` applied to the views first.
///
/// # Errors
/// Read-back failed.
pub fn render_views_edited(
    gpu: &Gpu,
    run: &Run,
    size: (u32, u32),
    edit: impl FnOnce(&mut View3d, &mut View3d),
) -> anyhow::Result<RgbaImage> {
    let texture = gpu.target(size);
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    let views = SceneRenderer::new(gpu).render_edited(gpu, run, &view, size, edit);
    let image = gpu.read(&texture)?;
    guard_views(gpu, &image, &views)?;
    Ok(image)
}

/// Renders views already built (a system on ℝⁿ's, say) side by side into
/// an image, through the same renderer and blank-view guard as every picture.
///
/// # Errors
/// Read-back failed, or a view that was asked to draw came out blank.
pub fn render_built(
    gpu: &Gpu,
    views: &[(ViewRect, &View3d)],
    size: (u32, u32),
) -> anyhow::Result<RgbaImage> {
    render_built_on(gpu, &mut renderer(gpu), views, size)
}

/// A renderer for pictures on `gpu`, to keep across frames (a GPU cloud
/// lives in it: [`render_built_on`]).
#[must_use]
pub fn renderer(gpu: &Gpu) -> Renderer {
    Renderer::new(&gpu.device, supported_sample_count(&gpu.adapter, false))
}

/// [`render_built`] with a renderer kept by the caller, so that a GPU
/// cloud advances from frame to frame in it.
///
/// # Errors
/// As [`render_built`].
pub fn render_built_on(
    gpu: &Gpu,
    renderer: &mut Renderer,
    views: &[(ViewRect, &View3d)],
    size: (u32, u32),
) -> anyhow::Result<RgbaImage> {
    let texture = gpu.target(size);
    let target = texture.create_view(&wgpu::TextureViewDescriptor::default());
    renderer.render(
        &gpu.device,
        &gpu.queue,
        &target,
        size,
        scene::BACKGROUND,
        views,
    );
    let image = gpu.read(&texture)?;
    let expected: Vec<(ViewRect, bool)> =
        views.iter().map(|(r, v)| (*r, expects_pixels(v))).collect();
    guard_views(gpu, &image, &expected)?;
    Ok(image)
}

/// Renders the whole app window (panel, plots, 3D views) to an image, after
/// `frames` frames of a fixed clock (the app should be paused or set up already).
///
/// # Errors
/// Read-back failed.
pub fn render_app(
    gpu: &Gpu,
    app: &mut CasimirApp,
    size: (u32, u32),
    frames: usize,
) -> anyhow::Result<RgbaImage> {
    app.backend = format!("{:?}", gpu.adapter.get_info().backend).to_lowercase();
    let image = render_ui(gpu, size, frames, |ui, render_state| {
        app.show(ui, Some(render_state))
    })?;
    if let Some(scene) = app.scene_texture() {
        let blank = scene
            .blank_views(&gpu.device, &gpu.queue)
            .map_err(|e| anyhow!(e))?;
        blank_failure(gpu, &blank)?;
    }
    Ok(image)
}

/// The whole app showing the system on ℝⁿ of `raw` at time `t`: its panel,
/// plots and views, through [`render_app`] (and its blank-view guard).
///
/// # Errors
/// A field the app refuses (a [`UsageError`] naming it), a failed step, or
/// a GPU failure.
pub fn screenshot_rn_app(
    gpu: &Gpu,
    raw: crate::setting::params::RawSetting,
    t: f64,
    size: (u32, u32),
) -> anyhow::Result<RgbaImage> {
    let mut app = CasimirApp::paper();
    app.edit.raw = raw;
    app.apply_edit();
    if let Some(e) = &app.edit.error {
        return Err(UsageError(format!("--{}: {}", e.key.key(), e.message)).into());
    }
    let crate::live::Live::Rn(rn) = &mut app.run else {
        return Err(anyhow!("the app holds no system on R^n"));
    };
    while rn.time < t && rn.error.is_none() {
        rn.advance(t - rn.time);
    }
    if let Some(e) = &rn.error {
        return Err(anyhow!("integration stopped: {e}"));
    }
    app.playing = false;
    app.clock = Clock::Fixed(0.0);
    render_app(gpu, &mut app, size, 3)
}

/// Runs `draw` for `frames` frames (at least two) of an `egui::Context` with a
/// fixed clock and the light theme over a window of `size` pixels, and paints
/// the last frame into an image with `egui_wgpu::Renderer`.
///
/// # Errors
/// Read-back failed.
pub fn render_ui(
    gpu: &Gpu,
    size: (u32, u32),
    frames: usize,
    mut draw: impl FnMut(&mut egui::Ui, &egui_wgpu::RenderState),
) -> anyhow::Result<RgbaImage> {
    let egui_renderer = egui_wgpu::Renderer::new(
        &gpu.device,
        TARGET_FORMAT,
        egui_wgpu::RendererOptions::default(),
    );
    let render_state = egui_wgpu::RenderState {
        adapter: gpu.adapter.clone(),
        available_adapters: vec![gpu.adapter.clone()],
        instance: gpu.instance.clone(),
        device: gpu.device.clone(),
        queue: gpu.queue.clone(),
        target_format: TARGET_FORMAT,
        renderer: Arc::new(egui::mutex::RwLock::new(egui_renderer)),
    };
    let ctx = egui::Context::default();
    ctx.set_theme(egui::Theme::Light);
    // The app's fonts (egui is built without its own): without them a
    // diagram drawn here (precision --out, sweep --out) showed boxes.
    crate::fonts::ensure(&ctx);
    let ppp = 1.0;
    let screen = egui::Rect::from_min_size(
        egui::Pos2::ZERO,
        egui::vec2(size.0 as f32 / ppp, size.1 as f32 / ppp),
    );
    let mut run_frame = |frame: usize| {
        let input = egui::RawInput {
            screen_rect: Some(screen),
            time: Some(frame as f64 / 60.0),
            predicted_dt: 1.0 / 60.0,
            ..Default::default()
        };
        ctx.run_ui(input, |ui| draw(ui, &render_state))
    };
    let mut output = run_frame(0);
    for frame in 0..frames.max(2) {
        if frame > 0 {
            output = run_frame(frame);
        }
        // Every frame's texture changes (the font atlas comes in the first) must be applied.
        let mut renderer = render_state.renderer.write();
        for (id, deltas) in &output.textures_delta.set {
            for delta in deltas {
                renderer.update_texture(&gpu.device, &gpu.queue, *id, delta);
            }
        }
        for id in &output.textures_delta.free {
            renderer.free_texture(id);
        }
        output.textures_delta.clear();
    }
    let jobs = ctx.tessellate(output.shapes, output.pixels_per_point);
    let screen_descriptor = egui_wgpu::ScreenDescriptor {
        size_in_pixels: [size.0, size.1],
        pixels_per_point: output.pixels_per_point,
    };
    let texture = gpu.target(size);
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    {
        let mut renderer = render_state.renderer.write();
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("egui encoder"),
            });
        let extra = renderer.update_buffers(
            &gpu.device,
            &gpu.queue,
            &mut encoder,
            &jobs,
            &screen_descriptor,
        );
        {
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("egui pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            renderer.render(&mut pass.forget_lifetime(), &jobs, &screen_descriptor);
        }
        gpu.queue
            .submit(extra.into_iter().chain(Some(encoder.finish())));
    }
    gpu.read(&texture)
}

/// What `casimir screenshot` draws.
#[derive(Clone, Debug, PartialEq)]
pub struct ScreenshotOptions {
    /// Image size in pixels.
    pub size: (u32, u32),
    /// The whole window (panel and plots), not only the 3D views.
    pub ui: bool,
    /// Simulated time at which to draw.
    pub t: f64,
    /// The step budget of the run to `t`.
    pub max_steps: u64,
    /// A particle cloud advanced to `t` and drawn in the momentum view.
    pub cloud: crate::cloud::CloudRequest,
    /// Run the cloud on the GPU (else the CPU, which is reproducible to the bit).
    pub cloud_gpu: bool,
    /// A custom system in place of the rigid body.
    pub system: Option<casimir_core::custom::SystemSpec>,
    /// The graphics API to draw with.
    pub backend: Backend,
    /// The device limits to ask for.
    pub limits: DeviceLimits,
}

/// Runs `setting` to `options.t` and renders it; returns the image and the
/// adapter's description. The run comes first, so one that cannot reach `t`
/// fails before any GPU work.
///
/// # Errors
/// The run stopped (its message names the flag to change), a size beyond the
/// adapter's largest texture (a [`UsageError`]), or a GPU failure.
pub fn screenshot(
    setting: casimir_core::Setting,
    options: &ScreenshotOptions,
) -> anyhow::Result<(RgbaImage, String)> {
    let run = run_system_until(
        setting,
        options.system.as_ref(),
        options.t,
        crate::app::TRAIL_CAPACITY,
        options.max_steps,
    )
    .map_err(|e| anyhow!(e))?;
    let mut levels = crate::custom::levels::LevelJob::default();
    while run.spec().is_some() && !levels.idle() {
        levels.step(&run, 1.0);
    }
    let live = crate::live::Live::from(run);
    let gpu = Gpu::open(options.backend, |l| options.limits.apply(l))?;
    let max_side = gpu.device.limits().max_texture_dimension_2d;
    if options.size.0 > max_side || options.size.1 > max_side {
        return Err(UsageError(format!(
            "--size: {}x{} exceeds this graphics adapter's largest texture, {max_side} pixels a side",
            options.size.0, options.size.1
        ))
        .into());
    }
    let mut cloud = if options.cloud.n > 0 {
        if options.cloud_gpu {
            require_compute(&gpu)?;
        }
        let gpu_ok = options.cloud_gpu;
        // The app's own cloud for the run (its levels are complete here).
        let made = crate::app::shown(&live)
            .cloud(&levels, options.cloud, gpu_ok, false)
            .unwrap_or_else(|| Err("the level's equilibria are not found".to_owned()));
        if let (
            true,
            Ok(crate::cloud::Cloud {
                gpu_refused: Some(why),
                ..
            }),
        ) = (options.cloud_gpu, &made)
        {
            return Err(UsageError(format!("--device gpu: {why}; use --device cpu")).into());
        }
        let mut cloud = made.map_err(|e| UsageError(format!("--cloud: {e}")))?;
        cloud.advance_to(options.t);
        Some(cloud)
    } else {
        None
    };
    let image = if options.ui {
        let mut app = CasimirApp::new(setting).map_err(|e| anyhow!(e))?;
        app.run = live;
        app.playing = false;
        app.clock = Clock::Fixed(0.0);
        app.edit.raw.cloud = options.cloud;
        app.edit.raw.system.clone_from(&options.system);
        app.levels = levels;
        app.cloud = cloud;
        render_app(&gpu, &mut app, options.size, 3)?
    } else {
        let run = live.r3().ok_or_else(|| anyhow!("the run is not on R^3"))?;
        let scale = scene::momentum_scale(run) as f32;
        render_views_edited(&gpu, run, options.size, |momentum, _| {
            if let Some(cloud) = &mut cloud {
                let size = crate::cloud::sprite_size(cloud.len())
                    * (options.size.1 as f32 / 720.0).max(1.0);
                momentum.cloud = Some(cloud.draw(scale, size));
            }
        })?
    };
    Ok((image, gpu.describe()))
}

/// The 3D views of one run at `t0, t0 + every, …` (`n` frames), written to
/// `dir/frame-0000.png` and on; returns how many were written and the
/// adapter's description.
///
/// # Errors
/// The run stopped (its message names the flag), a GPU failure, or a write.
#[allow(clippy::too_many_arguments, reason = "the flags of one command")]
pub fn frames(
    setting: casimir_core::Setting,
    spec: Option<&casimir_core::custom::SystemSpec>,
    t0: f64,
    every: f64,
    n: u64,
    size: (u32, u32),
    max_steps: u64,
    dir: &std::path::Path,
    backend: Backend,
) -> anyhow::Result<(u64, String)> {
    let mut run = run_system_until(setting, spec, t0, crate::app::TRAIL_CAPACITY, max_steps)
        .map_err(|e| anyhow!(e))?;
    let gpu = Gpu::on(backend)?;
    for i in 0..n {
        let t = t0 + every * i as f64;
        run.advance_to(t, max_steps)
            .map_err(|e| anyhow!(step_failure(&e, &setting)))?;
        let image = render_views(&gpu, &run, size)?;
        let path = dir.join(format!("frame-{i:04}.png"));
        image
            .save(&path)
            .map_err(|e| anyhow!("writing {}: {e}", path.display()))?;
    }
    Ok((n, gpu.describe()))
}

/// The fate map `grid` (of the level of `setting`) on the energy ellipsoid,
/// as the app shows it, drawn in the 3D views at t = 0.
///
/// # Errors
/// An invalid setting, or a GPU failure.
pub fn fate_map_image(
    gpu: &Gpu,
    setting: casimir_core::Setting,
    grid: &casimir_core::fate_grid::FateGrid,
    size: (u32, u32),
) -> anyhow::Result<RgbaImage> {
    let mut texture = crate::cloud::fate_map::texture_of(grid);
    let body = setting.body().map_err(|e| anyhow!(e))?;
    crate::cloud::certified::outline(&mut texture, &body, body.energy(&setting.x0));
    let fates = Arc::new(texture);
    let run = Run::new(setting, 16).map_err(|e| anyhow!(e))?;
    render_views_edited(gpu, &run, size, |momentum, _| {
        scene::attach_fate_map(momentum, &run, &fates, 1);
    })
}
