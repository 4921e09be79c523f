//! Pipelines, meshes and per-frame buffers; [`Renderer::prepare`] uploads a
//! frame and returns its draw lists ([`Frame`]), [`Renderer::draw`] records
//! them into a render pass, and [`Renderer::render`] does both into a texture
//! view — the split of egui-wgpu's `CallbackTrait` (`prepare` gets the frame's
//! encoder, `paint` the pass) and of re_renderer's draw data.
//!
//! One render pass per frame: it clears the (multisampled) colour and depth
//! attachments — or, without MSAA, starts the colour as a copy of the cached
//! backdrop, the back faces of the glass over the clear colour, drawn again
//! only when what it shows changes ([`Renderer::set_backdrop`]) — then for
//! each view sets its viewport and draws, in this order,
//! opaque meshes (depth write), the particle cloud's sprites (depth write),
//! translucent back faces (unless the backdrop holds them) and then
//! translucent front faces (blended, depth test only, far to near; back faces
//! only for double-sided meshes, such as the energy ellipsoid, whose inside
//! shows through its front, and whose grid its own shader draws), and last
//! the polylines (depth test against the opaque meshes, no depth write), which
//! stay crisp over the glass; a line's half that lies behind the origin as seen
//! from the camera is dimmed by its style's `back_dim`, which gives curves on the
//! surfaces their depth cue. Per-view and per-draw uniforms live in two buffers addressed with
//! dynamic offsets; polyline points in one vertex buffer bound twice (a point
//! apart) so each instance sees the two ends of its segment. Buffers grow by
//! doubling and are never shrunk, so a steady scene creates no GPU buffers per
//! frame. A cloud on the GPU path is advanced by a compute pass recorded in
//! `prepare`'s encoder (see [`super::cloud`]), so the render pass draws the
//! particles from the buffer the compute shader just wrote. Where the device
//! computes, a cloud (either path's) is drawn by the compute rasteriser of
//! [`super::splat`] — its splat pass also recorded in `prepare`, after the
//! advance, and its composite in the cloud's place in the pass — and
//! otherwise (WebGL2) as instanced sprites.

mod backdrop;
mod encode;
mod pipelines;
mod prepare;

use backdrop::*;
use encode::*;
use pipelines::*;
use prepare::*;

use super::cloud::{GpuCloud, GpuStats};
use super::draw_data::{LinePoint, MeshKind, View3d, ViewRect};
use super::geometry::{self};
use super::splat::Splat;

/// The colour format of every target: sRGB-encoded values in `Rgba8Unorm`, as
/// egui expects of native textures (the shaders encode).
pub const TARGET_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// A texture to render into: [`TARGET_FORMAT`], `size` pixels, usable as a render
/// attachment, a texture binding (egui shows it), a copy source (read-back)
/// and a copy destination (a frame starts as a copy of the cached backdrop,
/// see [`Renderer::set_backdrop`]).
#[must_use]
pub fn target_texture(device: &wgpu::Device, label: &str, size: (u32, u32)) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: size.0.max(1),
            height: size.1.max(1),
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: TARGET_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    })
}

/// 4× MSAA where the adapter supports it for the target format, else 1. For
/// interactive use on a CPU adapter (lavapipe, llvmpipe, SwiftShader) MSAA is
/// off: there it multiplies the frame time by about 2.6 (measured with
/// `cargo bench --bench frame`), while the lines are antialiased in their shader
/// anyway. Still images (`casimir screenshot`) always get it where supported.
#[must_use]
pub fn supported_sample_count(adapter: &wgpu::Adapter, interactive: bool) -> u32 {
    if interactive && adapter.get_info().device_type == wgpu::DeviceType::Cpu {
        return 1;
    }
    let flags = adapter.get_texture_format_features(TARGET_FORMAT).flags;
    if flags.sample_count_supported(4)
        && adapter
            .get_texture_format_features(DEPTH_FORMAT)
            .flags
            .sample_count_supported(4)
    {
        4
    } else {
        1
    }
}

/// The Rust mirror of `View` in `shaders/common.wgsl` (one per 3D view).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ViewUniform {
    /// Clip from world.
    pub view_proj: [[f32; 4]; 4],
    /// Camera position (w = 1).
    pub eye: [f32; 4],
    /// Light direction (w = 0).
    pub light: [f32; 4],
    /// The view's width and height in pixels, then its top-left corner on
    /// the target (clamped to it).
    pub viewport: [f32; 4],
}

/// The Rust mirror of `Draw` in `shaders/common.wgsl` (one per mesh or polyline).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct DrawUniform {
    /// World from model.
    pub model: [[f32; 4]; 4],
    /// The inverse transpose of `model`.
    pub normal: [[f32; 4]; 4],
    /// Colour (sRGB, straight alpha).
    pub color: [f32; 4],
    /// Per-shader parameters (see common.wgsl).
    pub params: [f32; 4],
    /// More per-shader parameters (see common.wgsl).
    pub extra: [f32; 4],
    /// A mesh's surface grid (see common.wgsl), zeros for none.
    pub grid: [f32; 4],
}

struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
}

struct UniformRing {
    buffer: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    stride: u64,
    capacity: u64,
    label: &'static str,
    item_size: u64,
}

impl UniformRing {
    fn new(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        label: &'static str,
        item_size: u64,
        stride: u64,
        capacity: u64,
    ) -> Self {
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: stride * capacity,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &buffer,
                    offset: 0,
                    size: wgpu::BufferSize::new(item_size),
                }),
            }],
        });
        Self {
            buffer,
            bind_group,
            stride,
            capacity,
            label,
            item_size,
        }
    }

    /// Uploads `items`, growing the buffer if needed.
    fn upload<T: bytemuck::Pod>(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layout: &wgpu::BindGroupLayout,
        items: &[T],
    ) {
        let needed = items.len() as u64;
        if needed > self.capacity {
            *self = Self::new(
                device,
                layout,
                self.label,
                self.item_size,
                self.stride,
                needed.next_power_of_two(),
            );
        }
        if items.is_empty() {
            return;
        }
        let mut bytes = vec![0u8; (self.stride * needed) as usize];
        for (i, item) in items.iter().enumerate() {
            let start = i * self.stride as usize;
            let src = bytemuck::bytes_of(item);
            bytes[start..start + src.len()].copy_from_slice(src);
        }
        queue.write_buffer(&self.buffer, 0, &bytes);
    }

    fn offset(&self, index: usize) -> u32 {
        (index as u64 * self.stride) as u32
    }
}

struct Targets {
    size: (u32, u32),
    msaa: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
}

/// The renderer's long-lived GPU state.
pub struct Renderer {
    samples: u32,
    mesh_opaque: wgpu::RenderPipeline,
    mesh_back: wgpu::RenderPipeline,
    mesh_front: wgpu::RenderPipeline,
    lines: wgpu::RenderPipeline,
    sprites: wgpu::RenderPipeline,
    surface: wgpu::RenderPipeline,
    view_layout: wgpu::BindGroupLayout,
    draw_layout: wgpu::BindGroupLayout,
    views: UniformRing,
    draws: UniformRing,
    points: wgpu::Buffer,
    points_capacity: u64,
    meshes: [GpuMesh; 5],
    targets: Option<Targets>,
    draw_scratch: Vec<DrawUniform>,
    /// The GPU path's cloud, kept between frames.
    gpu_cloud: Option<GpuCloud>,
    /// The CPU path's particles and start colours (vertex buffers, and
    /// storage where the device computes).
    cpu_cloud: Option<CpuCloudBuffers>,
    /// Bumped whenever `gpu_cloud` or `cpu_cloud` gets new buffers.
    cloud_generation: u64,
    /// The compute rasteriser of the cloud, where the device computes
    /// (else the cloud is drawn as instanced sprites).
    splat: Option<Splat>,
    /// Whether a cloud is splatted where `splat` exists.
    splat_enabled: bool,
    /// The layers `draw` records.
    layers: Layers,
    /// The cached backdrop: the clear colour with the back faces of
    /// double-sided glass over it, and the key of what it shows.
    backdrop: Option<Backdrop>,
    /// Whether frames start from the backdrop where they can.
    backdrop_enabled: bool,
    /// The backdrop key of the last frame that could not start from it.
    backdrop_seen: Option<u64>,
    /// The fate map's texture layout.
    fate_layout: wgpu::BindGroupLayout,
    /// The fate map's mesh (48 × 96, for the shape only).
    surface_mesh: GpuMesh,
    /// The fate map's texture bound, and the id it was made for.
    surface_fates: Option<(u64, wgpu::BindGroup)>,
    /// The level surfaces of [`MeshKind::Level`] and their ids.
    level_meshes: [Option<(u64, GpuMesh)>; super::draw_data::LEVEL_SLOTS],
}

struct CpuCloudBuffers {
    particles: wgpu::Buffer,
    colors: wgpu::Buffer,
    capacity: u64,
    colors_id: Option<u64>,
}

impl Renderer {
    /// Builds pipelines and meshes for targets of [`TARGET_FORMAT`] with `samples` MSAA samples.
    #[must_use]
    pub fn new(device: &wgpu::Device, samples: u32) -> Self {
        let mesh_shader = super::shaders::module(device, "mesh shader", super::shaders::MESH);
        let line_shader = super::shaders::module(device, "line shader", super::shaders::LINE);
        let sprite_shader =
            super::shaders::module(device, "sprite shader", super::shaders::SPRITES);
        let view_size = std::mem::size_of::<ViewUniform>() as u64;
        let draw_size = std::mem::size_of::<DrawUniform>() as u64;
        let compute = super::cloud::device_computes(device);
        let view_layout = uniform_layout(device, "view uniform layout", view_size, compute);
        let draw_layout = uniform_layout(device, "draw uniform layout", draw_size, compute);
        let (layout, surface_layout, fate_layout) =
            scene_layouts(device, &view_layout, &draw_layout);
        let [mesh_opaque, mesh_back, mesh_front, lines, sprites, surface] = pipelines(
            device,
            [&layout, &surface_layout],
            samples,
            &mesh_shader,
            &line_shader,
            &sprite_shader,
        );
        let splat = compute.then(|| {
            Splat::new(
                device,
                [&view_layout, &draw_layout],
                &sprite_shader,
                wgpu::ColorTargetState {
                    format: TARGET_FORMAT,
                    blend: Some(BLEND),
                    write_mask: wgpu::ColorWrites::ALL,
                },
                depth_state(true),
                wgpu::MultisampleState {
                    count: samples,
                    mask: !0,
                    alpha_to_coverage_enabled: false,
                },
            )
        });
        let align = u64::from(device.limits().min_uniform_buffer_offset_alignment);
        let stride = |size: u64| wgpu::util::align_to(size, align);
        let views = UniformRing::new(
            device,
            &view_layout,
            "view uniforms",
            view_size,
            stride(view_size),
            4,
        );
        let draws = UniformRing::new(
            device,
            &draw_layout,
            "draw uniforms",
            draw_size,
            stride(draw_size),
            64,
        );
        let points_capacity = 4096;
        let points = Self::point_buffer(device, points_capacity);
        let meshes = [
            upload_mesh(device, "sphere mesh", &geometry::sphere(24, 48)),
            upload_mesh(device, "small sphere mesh", &geometry::sphere(10, 20)),
            upload_mesh(device, "box mesh", &geometry::cube()),
            upload_mesh(device, "cone mesh", &geometry::cone_or_cylinder(32, true)),
            upload_mesh(
                device,
                "cylinder mesh",
                &geometry::cone_or_cylinder(32, false),
            ),
        ];
        Self {
            samples,
            mesh_opaque,
            mesh_back,
            mesh_front,
            lines,
            sprites,
            surface,
            view_layout,
            draw_layout,
            views,
            draws,
            points,
            points_capacity,
            meshes,
            targets: None,
            draw_scratch: Vec::new(),
            gpu_cloud: None,
            cpu_cloud: None,
            cloud_generation: 0,
            splat,
            splat_enabled: true,
            layers: Layers::ALL,
            backdrop: None,
            backdrop_enabled: true,
            backdrop_seen: None,
            fate_layout,
            surface_mesh: upload_mesh(device, "fate-map mesh", &geometry::sphere(48, 96)),
            surface_fates: None,
            level_meshes: [None, None, None],
        }
    }

    fn point_buffer(device: &wgpu::Device, capacity: u64) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("polyline points"),
            size: capacity * std::mem::size_of::<LinePoint>() as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// Draws only `layers` from now on (all by default); for measuring each
    /// layer's share of a frame.
    pub fn set_layers(&mut self, layers: Layers) {
        self.layers = layers;
    }

    /// Starts frames from a cached backdrop (on by default), or draws every
    /// layer every frame (off; for comparisons). Without MSAA the back faces
    /// of double-sided glass (the energy ellipsoid's inside) are drawn over
    /// the clear colour into a texture of their own while what they show
    /// changes — the energy level never does, the camera only when moved —
    /// once two frames in a row show the same, and each frame begins as a
    /// copy of it, before the opaque meshes.
    /// That leaves one blended layer out of a frame (on lavapipe a tenth of
    /// the frame with a cloud of 10⁴). The order differs from drawing the
    /// back faces after the opaque meshes only for what lies behind a back
    /// face, outside the glass: the far halves of markers centred on it are
    /// no longer seen through it. With MSAA (a frame cannot start from a
    /// resolved copy) or a target that is not a whole [`target_texture`],
    /// frames are drawn in full.
    pub fn set_backdrop(&mut self, on: bool) {
        self.backdrop_enabled = on;
    }

    /// Turns the compute rasteriser of clouds off (instanced sprites, as
    /// without compute) or back on where the device computes; for side-by-side
    /// comparisons (`cargo bench --bench frame`, the snapshot tests).
    pub fn set_cloud_splat(&mut self, on: bool) {
        self.splat_enabled = on;
    }

    /// MSAA samples in use.
    #[must_use]
    pub fn samples(&self) -> u32 {
        self.samples
    }

    fn ensure_targets(&mut self, device: &wgpu::Device, size: (u32, u32)) {
        if self.targets.as_ref().is_some_and(|t| t.size == size) {
            return;
        }
        let extent = wgpu::Extent3d {
            width: size.0.max(1),
            height: size.1.max(1),
            depth_or_array_layers: 1,
        };
        let texture = |label: &str, format| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: extent,
                    mip_level_count: 1,
                    sample_count: self.samples,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&wgpu::TextureViewDescriptor::default())
        };
        self.targets = Some(Targets {
            size,
            msaa: (self.samples > 1).then(|| texture("scene msaa colour", TARGET_FORMAT)),
            depth: texture("scene depth", DEPTH_FORMAT),
        });
    }

    /// Prepares, encodes and submits one frame: `views` (each in its viewport)
    /// drawn into `target`, a view of a [`TARGET_FORMAT`] texture of `size`
    /// pixels, cleared to `clear` (sRGB). The convenience every front door uses;
    /// [`Renderer::prepare`] and [`Renderer::encode`] are its two halves.
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        target: &wgpu::TextureView,
        size: (u32, u32),
        clear: [f32; 4],
        views: &[(ViewRect, &View3d)],
    ) {
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("scene encoder"),
        });
        let frame = self.prepare(device, queue, &mut encoder, size, clear, views);
        self.encode(&mut encoder, target, &frame);
        queue.submit(Some(encoder.finish()));
        self.after_submit(device);
    }

    /// After the submit of a prepared frame: starts the read-back of the
    /// cloud's statistics if the frame copied them, and polls the device
    /// without waiting so an earlier read-back can resolve.
    pub fn after_submit(&self, device: &wgpu::Device) {
        if let Some(cloud) = &self.gpu_cloud {
            cloud.map_stats();
            // Natively nothing else polls our buffers; in the browser this is
            // a no-op and the event loop resolves the map.
            let _ = device.poll(wgpu::PollType::Poll);
        }
    }

    /// The GPU cloud's statistics, when a read-back has resolved: the seed
    /// id and the cloud time they belong to, and the counts.
    pub fn take_cloud_stats(&self) -> Option<(u64, f64, GpuStats)> {
        let cloud = self.gpu_cloud.as_ref()?;
        cloud.take_stats().map(|(t, s)| (cloud.id, t, s))
    }

    /// Uploads what `views` need this frame — one view uniform per view, one
    /// draw uniform per mesh and polyline, the polyline points — into the
    /// renderer's buffers (grown by doubling, never per frame otherwise), makes
    /// sure the MSAA and depth targets have `size`, and returns the frame's
    /// draw lists. `encoder` is the frame's command encoder (egui's, inside a
    /// paint callback): work that must run before the render pass is recorded
    /// there.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        size: (u32, u32),
        clear: [f32; 4],
        views: &[(ViewRect, &View3d)],
    ) -> Frame {
        self.ensure_targets(device, size);
        let rects: Vec<Option<[f32; 4]>> =
            views.iter().map(|(vp, _)| pixel_rect(*vp, size)).collect();
        let view_uniforms: Vec<ViewUniform> = views
            .iter()
            .zip(&rects)
            .map(|((vp, v), rect)| {
                let [x, y, w, h] = rect.unwrap_or([0.0, 0.0, vp.width, vp.height]);
                ViewUniform {
                    view_proj: v.view_proj.to_cols_array_2d(),
                    eye: v.eye.extend(1.0).to_array(),
                    light: v.light.normalize_or_zero().extend(0.0).to_array(),
                    viewport: [w, h, x, y],
                }
            })
            .collect();
        self.views
            .upload(device, queue, &self.view_layout, &view_uniforms);
        // The clouds first: their counts go into their draw uniforms, and the
        // GPU path's advance is recorded before the splat that reads it.
        let cloud_counts: Vec<Option<(bool, u32)>> = views
            .iter()
            .map(|(_, v)| {
                v.cloud
                    .as_ref()
                    .and_then(|c| self.prepare_cloud(device, queue, encoder, c))
            })
            .collect();
        let mut draws = std::mem::take(&mut self.draw_scratch);
        draws.clear();
        let mut cloud_uniforms = Vec::with_capacity(views.len());
        for ((_, v), count) in views.iter().zip(&cloud_counts) {
            draws.extend(v.meshes.iter().map(mesh_uniform));
            draws.extend(v.lines.iter().map(line_uniform));
            cloud_uniforms.push(draws.len());
            let count = count.map_or(0, |(_, n)| n);
            draws.extend(v.cloud.iter().map(|c| cloud_uniform(c, count)));
            draws.extend(v.surface.iter().map(surface_uniform));
        }
        self.draws.upload(device, queue, &self.draw_layout, &draws);
        self.draw_scratch = draws;
        let splatted = self.record_splat(device, encoder, &rects, &cloud_counts, &cloud_uniforms);
        let point_base = self.upload_points(device, queue, views);
        for (_, v) in views {
            for level in &v.levels {
                self.prepare_level(device, level);
            }
        }
        let surface_ready: Vec<bool> = views
            .iter()
            .map(|(_, v)| {
                v.surface
                    .as_ref()
                    .is_some_and(|s| self.prepare_surface(device, queue, s))
            })
            .collect();
        let mut draw_index = 0usize;
        let lists: Vec<ViewDraws> = views
            .iter()
            .enumerate()
            .map(|(index, (_, v))| {
                let mut lists =
                    self.view_draws(index, rects[index], v, draw_index, point_base[index]);
                let cloud_uniform = cloud_uniforms[index];
                lists.cloud = cloud_counts[index].map(|(gpu, count)| CloudDrawList {
                    uniform: self.draws.offset(cloud_uniform),
                    gpu,
                    count,
                    splat: splatted == Some(index),
                });
                let surface_uniform = cloud_uniform + usize::from(v.cloud.is_some());
                lists.surface = surface_ready[index].then(|| {
                    (
                        self.draws.offset(surface_uniform),
                        v.surface.as_ref().and_then(|s| s.level),
                    )
                });
                draw_index += v.meshes.len()
                    + v.lines.len()
                    + usize::from(v.cloud.is_some())
                    + usize::from(v.surface.is_some());
                lists
            })
            .collect();
        let backdrop =
            self.prepare_backdrop(device, encoder, (size, clear), &lists, &view_uniforms);
        Frame {
            clear,
            size,
            views: lists,
            backdrop,
        }
    }
}

/// Which layers [`Renderer::draw`] records: all of them, unless one is
/// switched off to measure its share of a frame (`cargo bench --bench
/// frame`). Switching the cloud off leaves out its draw (the composite or
/// the sprites), not its compute work.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layers {
    /// Opaque meshes (markers, the body, arrows).
    pub opaque: bool,
    /// The cloud's draw.
    pub cloud: bool,
    /// Translucent meshes (the energy ellipsoid, the momentum sphere).
    pub glass: bool,
    /// Polylines.
    pub lines: bool,
}

impl Layers {
    /// Every layer: what a frame draws.
    pub const ALL: Self = Self {
        opaque: true,
        cloud: true,
        glass: true,
        lines: true,
    };
}

/// One frame's draw lists, from [`Renderer::prepare`] for [`Renderer::draw`]:
/// plain offsets into the renderer's buffers, valid until the next `prepare`.
#[derive(Clone, Debug)]
pub struct Frame {
    clear: [f32; 4],
    /// The target's size in pixels.
    size: (u32, u32),
    views: Vec<ViewDraws>,
    /// Whether [`Renderer::encode`] may start the frame from the backdrop.
    backdrop: bool,
}

impl Frame {
    /// Whether [`Renderer::encode`] starts this frame as a copy of the
    /// cached backdrop (where the target takes the copy) instead of
    /// clearing it and drawing the back faces of its glass.
    #[must_use]
    pub fn starts_from_backdrop(&self) -> bool {
        self.backdrop
    }
}

#[derive(Clone, Debug)]
struct ViewDraws {
    /// The viewport in pixels, `None` when it is empty.
    rect: Option<[f32; 4]>,
    view_uniform: u32,
    /// `(mesh, draw-uniform offset)` in drawing order.
    opaque: Vec<(MeshKind, u32)>,
    back: Vec<(MeshKind, u32)>,
    front: Vec<(MeshKind, u32)>,
    lines: Vec<LineDraw>,
    cloud: Option<CloudDrawList>,
    /// The fate map's draw-uniform offset, and the level slot that gives
    /// its shape (else the sphere).
    surface: Option<(u32, Option<u8>)>,
}

#[derive(Clone, Copy, Debug)]
struct CloudDrawList {
    uniform: u32,
    /// The GPU path's buffers (else the CPU path's).
    gpu: bool,
    count: u32,
    /// Drawn by the splat's composite (else as instanced sprites).
    splat: bool,
}

#[derive(Clone, Copy, Debug)]
struct LineDraw {
    uniform: u32,
    first_point: u64,
    segments: u32,
}
