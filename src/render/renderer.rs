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

use glam::{Mat4, Vec4};
use wgpu::util::DeviceExt as _;

use super::cloud::{GpuCloud, GpuStats};
use super::draw_data::{
    CloudDraw, CloudSource, LinePoint, MeshKind, Pass, SurfaceDraw, SurfaceGrid, View3d, ViewRect,
};
use super::geometry::{self, MeshData, Vertex};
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
    /// The fate map's mesh and colours, and the id they were made for.
    surface_mesh: Option<(u64, GpuMesh, wgpu::Buffer)>,
    /// The level surfaces of [`MeshKind::Level`] and their ids.
    level_meshes: [Option<(u64, GpuMesh)>; super::draw_data::LEVEL_SLOTS],
}

/// A frame's clear colour with the back faces of its double-sided glass
/// drawn over it, in a texture of the target's size; `key` hashes everything
/// those draws depend on, the size included (see `Renderer::backdrop_key`).
struct Backdrop {
    texture: wgpu::Texture,
    key: u64,
}

struct CpuCloudBuffers {
    particles: wgpu::Buffer,
    colors: wgpu::Buffer,
    capacity: u64,
    colors_id: Option<u64>,
}

/// Every scene pipeline's depth test (less or equal), writing or not.
fn depth_state(write: bool) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format: DEPTH_FORMAT,
        depth_write_enabled: Some(write),
        depth_compare: Some(wgpu::CompareFunction::LessEqual),
        stencil: Default::default(),
        bias: Default::default(),
    }
}

/// A uniform block's layout, visible to compute too where the device
/// computes (the cloud's splat pass reads the view and draw uniforms).
fn uniform_layout(
    device: &wgpu::Device,
    label: &str,
    size: u64,
    compute: bool,
) -> wgpu::BindGroupLayout {
    let visibility = if compute {
        wgpu::ShaderStages::VERTEX_FRAGMENT | wgpu::ShaderStages::COMPUTE
    } else {
        wgpu::ShaderStages::VERTEX_FRAGMENT
    };
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: true,
                min_binding_size: wgpu::BufferSize::new(size),
            },
            count: None,
        }],
    })
}

fn upload_mesh(device: &wgpu::Device, label: &str, data: &MeshData) -> GpuMesh {
    GpuMesh {
        vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytemuck::cast_slice(&data.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        }),
        indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytemuck::cast_slice(&data.indices),
            usage: wgpu::BufferUsages::INDEX,
        }),
        count: data.indices.len() as u32,
    }
}

const BLEND: wgpu::BlendState = wgpu::BlendState {
    color: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::SrcAlpha,
        dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
        operation: wgpu::BlendOperation::Add,
    },
    alpha: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
        operation: wgpu::BlendOperation::Add,
    },
};

/// The four scene pipelines: opaque meshes, translucent back faces,
/// translucent front faces, polylines.
#[allow(
    clippy::too_many_lines,
    reason = "one descriptor per pipeline, in drawing order"
)]
fn pipelines(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    samples: u32,
    mesh_shader: &wgpu::ShaderModule,
    line_shader: &wgpu::ShaderModule,
    sprite_shader: &wgpu::ShaderModule,
) -> [wgpu::RenderPipeline; 6] {
    let mesh_buffers = [Some(wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<Vertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
    })];
    let point_stride = std::mem::size_of::<LinePoint>() as u64;
    let line_buffers = [
        Some(wgpu::VertexBufferLayout {
            array_stride: point_stride,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &wgpu::vertex_attr_array![0 => Float32x4],
        }),
        Some(wgpu::VertexBufferLayout {
            array_stride: point_stride,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &wgpu::vertex_attr_array![1 => Float32x4],
        }),
    ];
    let particle_stride = std::mem::size_of::<[f32; 4]>() as u64;
    let sprite_buffers = [
        Some(wgpu::VertexBufferLayout {
            array_stride: particle_stride,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &wgpu::vertex_attr_array![0 => Float32x4],
        }),
        Some(wgpu::VertexBufferLayout {
            array_stride: particle_stride,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &wgpu::vertex_attr_array![1 => Float32x4],
        }),
    ];
    let multisample = wgpu::MultisampleState {
        count: samples,
        mask: !0,
        alpha_to_coverage_enabled: false,
    };
    let pipeline_with = |label: &str,
                         [vs, fs]: [&str; 2],
                         shader: &wgpu::ShaderModule,
                         buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
                         cull: Option<wgpu::Face>,
                         blend: Option<wgpu::BlendState>,
                         depth_write: bool| {
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: Some(layout),
            vertex: wgpu::VertexState {
                module: shader,
                entry_point: Some(vs),
                compilation_options: Default::default(),
                buffers,
            },
            primitive: wgpu::PrimitiveState {
                cull_mode: cull,
                front_face: wgpu::FrontFace::Ccw,
                ..Default::default()
            },
            depth_stencil: Some(depth_state(depth_write)),
            multisample,
            fragment: Some(wgpu::FragmentState {
                module: shader,
                entry_point: Some(fs),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: TARGET_FORMAT,
                    blend,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        })
    };
    let pipeline = |label: &str,
                    shader: &wgpu::ShaderModule,
                    buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
                    cull: Option<wgpu::Face>,
                    blend: Option<wgpu::BlendState>,
                    depth_write: bool| {
        pipeline_with(
            label,
            ["vs_main", "fs_main"],
            shader,
            buffers,
            cull,
            blend,
            depth_write,
        )
    };
    let mesh_opaque = pipeline(
        "mesh opaque pipeline",
        mesh_shader,
        &mesh_buffers,
        Some(wgpu::Face::Back),
        None,
        true,
    );
    let mesh_back = pipeline(
        "mesh translucent back-face pipeline",
        mesh_shader,
        &mesh_buffers,
        Some(wgpu::Face::Front),
        Some(BLEND),
        false,
    );
    let mesh_front = pipeline(
        "mesh translucent front-face pipeline",
        mesh_shader,
        &mesh_buffers,
        Some(wgpu::Face::Back),
        Some(BLEND),
        false,
    );
    let lines = pipeline(
        "polyline pipeline",
        line_shader,
        &line_buffers,
        None,
        Some(BLEND),
        false,
    );
    // Sprites write depth (they hide each other) and blend only their
    // anti-aliased edge.
    let sprites = pipeline(
        "sprite pipeline",
        sprite_shader,
        &sprite_buffers,
        None,
        Some(BLEND),
        true,
    );
    let surface_buffers = [
        mesh_buffers[0].clone(),
        Some(wgpu::VertexBufferLayout {
            array_stride: particle_stride,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![2 => Float32x4],
        }),
    ];
    let surface = pipeline_with(
        "fate-map surface pipeline",
        ["vs_surface", "fs_surface"],
        mesh_shader,
        &surface_buffers,
        Some(wgpu::Face::Back),
        None,
        true,
    );
    [mesh_opaque, mesh_back, mesh_front, lines, sprites, surface]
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
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene pipeline layout"),
            bind_group_layouts: &[Some(&view_layout), Some(&draw_layout)],
            immediate_size: 0,
        });
        let [mesh_opaque, mesh_back, mesh_front, lines, sprites, surface] = pipelines(
            device,
            &layout,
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
            surface_mesh: None,
            level_meshes: [None, None],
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
                    .is_some_and(|s| self.prepare_surface(device, s))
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
                lists.surface = surface_ready[index].then(|| self.draws.offset(surface_uniform));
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

    /// Where a frame can start from the backdrop (no MSAA, the glass layer
    /// on, double-sided glass in a view; see [`Renderer::set_backdrop`]),
    /// draws it again into its texture, recorded in `encoder`, when its key
    /// has changed. Returns whether this frame starts from it.
    fn prepare_backdrop(
        &mut self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        (size, clear): ((u32, u32), [f32; 4]),
        lists: &[ViewDraws],
        view_uniforms: &[ViewUniform],
    ) -> bool {
        let has_back = lists.iter().any(|l| l.rect.is_some() && !l.back.is_empty());
        if !self.backdrop_enabled || self.samples != 1 || !self.layers.glass || !has_back {
            return false;
        }
        let key = self.backdrop_key((size, clear), lists, view_uniforms);
        if self.backdrop.as_ref().is_some_and(|b| b.key == key) {
            return true;
        }
        // Drawn again only for what the previous frame showed too: while the
        // camera is dragged every frame differs, and drawing the backdrop
        // and copying it would cost more than the layer it saves.
        if self.backdrop_seen.replace(key) != Some(key) {
            return false;
        }
        let Some(targets) = self.targets.as_ref() else {
            return false;
        };
        let texture = match self.backdrop.take() {
            Some(b)
                if (b.texture.width(), b.texture.height()) == (size.0.max(1), size.1.max(1)) =>
            {
                b.texture
            }
            _ => target_texture(device, "backdrop", size),
        };
        {
            let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
            let [r, g, b, a] = clear.map(f64::from);
            let mut pass = begin_scene_pass(
                encoder,
                "backdrop pass",
                (&view, None),
                wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
                &targets.depth,
            );
            pass.set_pipeline(&self.mesh_back);
            for l in lists {
                if !self.begin_view(&mut pass, l) {
                    continue;
                }
                for &(kind, uniform) in &l.back {
                    self.draw_mesh(&mut pass, kind, uniform);
                }
            }
        }
        self.backdrop = Some(Backdrop { texture, key });
        true
    }

    /// Hashes everything the backdrop shows: the target's size and clear
    /// colour, and per view its rectangle, its view uniform and its back
    /// faces' draws in order — mesh (a level surface by its id) and the draw
    /// uniform this frame uploaded for it.
    fn backdrop_key(
        &self,
        (size, clear): ((u32, u32), [f32; 4]),
        lists: &[ViewDraws],
        view_uniforms: &[ViewUniform],
    ) -> u64 {
        use std::hash::{Hash as _, Hasher as _};
        let mut hasher = std::hash::DefaultHasher::new();
        size.hash(&mut hasher);
        bytemuck::bytes_of(&clear).hash(&mut hasher);
        for (l, uniform) in lists.iter().zip(view_uniforms) {
            let Some(rect) = l.rect else {
                continue;
            };
            bytemuck::bytes_of(&rect).hash(&mut hasher);
            bytemuck::bytes_of(uniform).hash(&mut hasher);
            for &(kind, offset) in &l.back {
                kind.hash(&mut hasher);
                if let MeshKind::Level(slot) = kind {
                    self.level_meshes
                        .get(usize::from(slot))
                        .and_then(|l| l.as_ref().map(|(id, _)| *id))
                        .hash(&mut hasher);
                }
                let draw = self
                    .draw_scratch
                    .get((u64::from(offset) / self.draws.stride) as usize);
                draw.map(bytemuck::bytes_of).hash(&mut hasher);
            }
        }
        hasher.finish()
    }

    /// Where the device computes, records the splat (clears and dispatch,
    /// `render::splat`) of the first view in `rects` that shows a cloud, and
    /// returns that view's index (any other view's cloud is drawn as
    /// instanced sprites, as every cloud is without compute).
    fn record_splat(
        &mut self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        rects: &[Option<[f32; 4]>],
        cloud_counts: &[Option<(bool, u32)>],
        cloud_uniforms: &[usize],
    ) -> Option<usize> {
        if !self.splat_enabled {
            return None;
        }
        let splat = self.splat.as_mut()?;
        let (index, [_, _, w, h], (gpu, count)) = cloud_counts
            .iter()
            .zip(rects)
            .enumerate()
            .find_map(|(i, (c, r))| Some((i, (*r)?, (*c)?)))?;
        let buffers = if gpu {
            self.gpu_cloud.as_ref().map(|c| [&c.particles, &c.colors])
        } else {
            self.cpu_cloud.as_ref().map(|c| [&c.particles, &c.colors])
        }?;
        if !splat.bind(
            device,
            (w as u32, h as u32),
            count,
            self.cloud_generation,
            buffers,
        ) {
            return None;
        }
        splat.record(
            encoder,
            (&self.views.bind_group, self.views.offset(index)),
            (
                &self.draws.bind_group,
                self.draws.offset(cloud_uniforms[index]),
            ),
            count,
        );
        Some(index)
    }

    /// Uploads a level surface when its id is new for its slot (an empty one
    /// empties the slot).
    fn prepare_level(&mut self, device: &wgpu::Device, level: &super::draw_data::LevelSurface) {
        let Some(slot) = self.level_meshes.get_mut(usize::from(level.slot)) else {
            return;
        };
        if slot.as_ref().is_some_and(|(id, _)| *id == level.id) {
            return;
        }
        *slot = (!level.indices.is_empty() && !level.vertices.is_empty()).then(|| {
            let data = MeshData {
                vertices: level.vertices.to_vec(),
                indices: level.indices.to_vec(),
            };
            (level.id, upload_mesh(device, "level surface", &data))
        });
    }

    /// Uploads the fate map's mesh (a UV sphere of its size) and colours when
    /// its id is new. Returns whether there is something to draw.
    fn prepare_surface(&mut self, device: &wgpu::Device, surface: &SurfaceDraw) -> bool {
        let vertices = ((surface.rings + 1) * (surface.segments + 1)) as usize;
        if surface.colors.len() != vertices || surface.rings == 0 || surface.segments == 0 {
            return false;
        }
        if self
            .surface_mesh
            .as_ref()
            .is_none_or(|(id, _, _)| *id != surface.id)
        {
            let mesh = upload_mesh(
                device,
                "fate-map mesh",
                &geometry::sphere(surface.rings, surface.segments),
            );
            let colors = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("fate-map colours"),
                contents: bytemuck::cast_slice(&surface.colors),
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            });
            self.surface_mesh = Some((surface.id, mesh, colors));
        }
        true
    }

    /// Gets a cloud's particles ready to draw: the GPU path (re)uploads a new
    /// seed and records its advance into `encoder`, before the render pass;
    /// the CPU path uploads this frame's particles. Returns which buffers to
    /// draw (GPU or CPU) and how many particles.
    fn prepare_cloud(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        cloud: &CloudDraw,
    ) -> Option<(bool, u32)> {
        match &cloud.source {
            CloudSource::Gpu {
                seed,
                t,
                samples,
                read_stats,
            } => {
                if self.gpu_cloud.as_ref().is_none_or(|c| c.id != seed.id) {
                    self.gpu_cloud = Some(GpuCloud::new(device, seed));
                    self.cloud_generation += 1;
                }
                let gpu = self.gpu_cloud.as_ref()?;
                gpu.record_advance(queue, encoder, *t, *samples);
                if *read_stats {
                    let t_after = t + f64::from(*samples) * casimir_core::fate::SAMPLE_DT;
                    gpu.record_stats_copy(encoder, t_after);
                }
                Some((true, gpu.len()))
            }
            CloudSource::Cpu {
                particles,
                colors,
                colors_id,
            } => {
                let n = particles.len() as u64;
                if n == 0 {
                    return None;
                }
                let stride = std::mem::size_of::<[f32; 4]>() as u64;
                if self.cpu_cloud.as_ref().is_none_or(|b| b.capacity < n) {
                    let capacity = n.next_power_of_two();
                    let storage = if self.splat.is_some() {
                        wgpu::BufferUsages::STORAGE
                    } else {
                        wgpu::BufferUsages::empty()
                    };
                    let buffer = |label| {
                        device.create_buffer(&wgpu::BufferDescriptor {
                            label: Some(label),
                            size: capacity * stride,
                            usage: wgpu::BufferUsages::VERTEX
                                | wgpu::BufferUsages::COPY_DST
                                | storage,
                            mapped_at_creation: false,
                        })
                    };
                    self.cloud_generation += 1;
                    self.cpu_cloud = Some(CpuCloudBuffers {
                        particles: buffer("cloud particles (CPU path)"),
                        colors: buffer("cloud start colours (CPU path)"),
                        capacity,
                        colors_id: None,
                    });
                }
                let buffers = self.cpu_cloud.as_mut()?;
                queue.write_buffer(&buffers.particles, 0, bytemuck::cast_slice(particles));
                if buffers.colors_id != Some(*colors_id) && colors.len() as u64 >= n {
                    queue.write_buffer(
                        &buffers.colors,
                        0,
                        bytemuck::cast_slice(&colors[..n as usize]),
                    );
                    buffers.colors_id = Some(*colors_id);
                }
                Some((false, n as u32))
            }
        }
    }

    /// Writes every view's points one after the other into the point buffer
    /// and returns where each view's points start.
    fn upload_points(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        views: &[(ViewRect, &View3d)],
    ) -> Vec<u64> {
        let total: u64 = views.iter().map(|(_, v)| v.points.len() as u64).sum();
        // +1 point of padding so the second binding of an empty list stays in range.
        if total + 1 > self.points_capacity {
            self.points_capacity = (total + 1).next_power_of_two();
            self.points = Self::point_buffer(device, self.points_capacity);
        }
        let mut base = Vec::with_capacity(views.len());
        let mut offset = 0u64;
        for (_, v) in views {
            base.push(offset);
            if !v.points.is_empty() {
                queue.write_buffer(
                    &self.points,
                    offset * std::mem::size_of::<LinePoint>() as u64,
                    bytemuck::cast_slice(&v.points),
                );
            }
            offset += v.points.len() as u64;
        }
        base
    }

    /// One view's draw lists: opaque meshes; translucent meshes far to near,
    /// back faces (double-sided only) then front faces; then the polylines.
    fn view_draws(
        &self,
        index: usize,
        rect: Option<[f32; 4]>,
        v: &View3d,
        first_draw: usize,
        first_point: u64,
    ) -> ViewDraws {
        let offset = |i: usize| self.draws.offset(first_draw + i);
        let opaque = v
            .meshes
            .iter()
            .enumerate()
            .filter(|(_, m)| m.pass == Pass::Opaque)
            .map(|(i, m)| (m.kind, offset(i)))
            .collect();
        let mut translucent: Vec<(usize, f32)> = v
            .meshes
            .iter()
            .enumerate()
            .filter(|(_, m)| m.pass == Pass::Translucent)
            .map(|(i, m)| (i, m.model.w_axis.truncate().distance(v.eye)))
            .collect();
        translucent.sort_by(|a, b| b.1.total_cmp(&a.1));
        let back = translucent
            .iter()
            .filter(|(i, _)| v.meshes[*i].double_sided)
            .map(|&(i, _)| (v.meshes[i].kind, offset(i)))
            .collect();
        let front = translucent
            .iter()
            .map(|&(i, _)| (v.meshes[i].kind, offset(i)))
            .collect();
        // A polyline of fewer than two points has no segment to draw.
        let lines = v
            .lines
            .iter()
            .enumerate()
            .filter(|(_, l)| l.len >= 2)
            .map(|(i, l)| LineDraw {
                uniform: offset(v.meshes.len() + i),
                first_point: first_point + u64::from(l.start),
                segments: l.len - 1,
            })
            .collect();
        ViewDraws {
            rect,
            view_uniform: self.views.offset(index),
            opaque,
            back,
            front,
            lines,
            cloud: None,
            surface: None,
        }
    }

    /// Records the frame: one render pass on the renderer's MSAA/depth targets,
    /// resolved into `target`, cleared to the frame's colour, then
    /// [`Renderer::draw`].
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        frame: &Frame,
    ) {
        let Some(targets) = self.targets.as_ref() else {
            return;
        };
        // The target is Rgba8Unorm holding sRGB-encoded values: clear with them as they are.
        let [r, g, b, a] = frame.clear.map(f64::from);
        let (view, resolve) = match &targets.msaa {
            Some(msaa) => (msaa, Some(target)),
            None => (target, None),
        };
        let backdrop = self
            .backdrop
            .as_ref()
            .filter(|b| frame.backdrop && copies_into(b, target.texture()));
        let load = match backdrop {
            Some(b) => {
                encoder.copy_texture_to_texture(
                    b.texture.as_image_copy(),
                    target.texture().as_image_copy(),
                    b.texture.size(),
                );
                wgpu::LoadOp::Load
            }
            None => wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
        };
        let mut pass =
            begin_scene_pass(encoder, "scene pass", (view, resolve), load, &targets.depth);
        self.draw_layers(&mut pass, frame, backdrop.is_none());
        // The scissor back to the whole target before the pass ends: on GL
        // (wgpu-hal's GLES backend) the MSAA resolve at the end of a pass is
        // a glBlitFramebuffer, which the scissor test still clips, so only
        // the last view's rectangle was resolved and every other view came
        // out as the clear colour (tests/backends.rs).
        let (w, h) = frame.size;
        pass.set_scissor_rect(0, 0, w.max(1), h.max(1));
    }

    /// Records the frame's draws into `pass`, which must target attachments
    /// like the renderer's own ([`TARGET_FORMAT`] with its sample count, and a
    /// depth buffer).
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, frame: &Frame) {
        self.draw_layers(pass, frame, true);
    }

    /// [`Renderer::draw`], with the back faces of double-sided glass left
    /// out unless `back` (the pass started from the backdrop, which holds
    /// them).
    fn draw_layers(&self, pass: &mut wgpu::RenderPass<'_>, frame: &Frame, back: bool) {
        let layers = self.layers;
        let stride = std::mem::size_of::<LinePoint>() as u64;
        for v in &frame.views {
            if !self.begin_view(pass, v) {
                continue;
            }
            pass.set_pipeline(&self.mesh_opaque);
            let opaque: &[_] = if layers.opaque { &v.opaque } else { &[] };
            for &(kind, uniform) in opaque {
                self.draw_mesh(pass, kind, uniform);
            }
            if let (Some(uniform), Some((_, mesh, colors))) = (v.surface, &self.surface_mesh) {
                pass.set_pipeline(&self.surface);
                pass.set_bind_group(1, &self.draws.bind_group, &[uniform]);
                pass.set_vertex_buffer(0, mesh.vertices.slice(..));
                pass.set_vertex_buffer(1, colors.slice(..));
                pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..mesh.count, 0, 0..1);
            }
            if let Some(cloud) = v.cloud.as_ref().filter(|_| layers.cloud) {
                self.draw_cloud(pass, cloud);
            }
            let back: &[_] = if back { &v.back } else { &[] };
            for (pipeline, list) in [(&self.mesh_back, back), (&self.mesh_front, &v.front)] {
                pass.set_pipeline(pipeline);
                let list: &[_] = if layers.glass { list } else { &[] };
                for &(kind, uniform) in list {
                    self.draw_mesh(pass, kind, uniform);
                }
            }
            pass.set_pipeline(&self.lines);
            let lines: &[_] = if layers.lines { &v.lines } else { &[] };
            for l in lines {
                pass.set_bind_group(1, &self.draws.bind_group, &[l.uniform]);
                pass.set_vertex_buffer(0, self.points.slice(l.first_point * stride..));
                pass.set_vertex_buffer(1, self.points.slice((l.first_point + 1) * stride..));
                pass.draw(0..6, 0..l.segments);
            }
        }
    }

    /// Points `pass` at the view `v` (its viewport, scissor and view
    /// uniform); `false` when the view is empty and draws nothing.
    fn begin_view(&self, pass: &mut wgpu::RenderPass<'_>, v: &ViewDraws) -> bool {
        let Some([x, y, w, h]) = v.rect else {
            return false;
        };
        pass.set_viewport(x, y, w, h, 0.0, 1.0);
        pass.set_scissor_rect(x as u32, y as u32, w as u32, h as u32);
        pass.set_bind_group(0, &self.views.bind_group, &[v.view_uniform]);
        true
    }

    fn draw_cloud(&self, pass: &mut wgpu::RenderPass<'_>, cloud: &CloudDrawList) {
        if let (true, Some(splat)) = (cloud.splat, &self.splat) {
            splat.draw(pass, (&self.draws.bind_group, cloud.uniform));
            return;
        }
        let (particles, colors) = if cloud.gpu {
            let Some(gpu) = &self.gpu_cloud else { return };
            (&gpu.particles, &gpu.colors)
        } else {
            let Some(cpu) = &self.cpu_cloud else { return };
            (&cpu.particles, &cpu.colors)
        };
        pass.set_pipeline(&self.sprites);
        pass.set_bind_group(1, &self.draws.bind_group, &[cloud.uniform]);
        pass.set_vertex_buffer(0, particles.slice(..));
        pass.set_vertex_buffer(1, colors.slice(..));
        // One triangle per particle (sprites.wgsl): half a quad's vertices,
        // which is most of a sprite's cost on a CPU rasteriser.
        pass.draw(0..3, 0..cloud.count);
    }

    fn draw_mesh(&self, pass: &mut wgpu::RenderPass<'_>, kind: MeshKind, uniform: u32) {
        let mesh = match kind {
            MeshKind::Sphere => &self.meshes[0],
            MeshKind::SmallSphere => &self.meshes[1],
            MeshKind::Box => &self.meshes[2],
            MeshKind::Cone => &self.meshes[3],
            MeshKind::Cylinder => &self.meshes[4],
            MeshKind::Level(slot) => {
                match self
                    .level_meshes
                    .get(usize::from(slot))
                    .and_then(Option::as_ref)
                {
                    Some((_, mesh)) => mesh,
                    None => return,
                }
            }
        };
        pass.set_bind_group(1, &self.draws.bind_group, &[uniform]);
        pass.set_vertex_buffer(0, mesh.vertices.slice(..));
        pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..mesh.count, 0, 0..1);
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

/// Begins a render pass on `view` (resolved into `resolve`, if any), its
/// colour loaded as `load`, with `depth` cleared to 1 and discarded at the
/// end: the frame's pass and the backdrop's.
fn begin_scene_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    label: &str,
    (view, resolve): (&wgpu::TextureView, Option<&wgpu::TextureView>),
    load: wgpu::LoadOp<wgpu::Color>,
    depth: &wgpu::TextureView,
) -> wgpu::RenderPass<'e> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: resolve,
            ops: wgpu::Operations {
                load,
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Discard,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// Whether `backdrop` can be copied into `target` whole: a single-sampled
/// texture of the same size and format that takes copies.
fn copies_into(backdrop: &Backdrop, target: &wgpu::Texture) -> bool {
    target.size() == backdrop.texture.size()
        && target.format() == TARGET_FORMAT
        && target.sample_count() == 1
        && target.mip_level_count() == 1
        && target.usage().contains(wgpu::TextureUsages::COPY_DST)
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
    /// The fate map's draw-uniform offset.
    surface: Option<u32>,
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

fn mesh_uniform(m: &super::draw_data::MeshDraw) -> DrawUniform {
    let (grid, extra) = SurfaceGrid::uniform(m.grid.as_ref());
    DrawUniform {
        model: m.model.to_cols_array_2d(),
        normal: m.model.inverse().transpose().to_cols_array_2d(),
        color: m.color,
        params: [m.specular, m.rim, 0.0, 0.0],
        extra,
        grid,
    }
}

/// A view's pixel rectangle `[x, y, w, h]` on a target of `size`, clamped
/// to it; `None` when less than a pixel is left.
fn pixel_rect(vp: ViewRect, size: (u32, u32)) -> Option<[f32; 4]> {
    let x = vp.x.clamp(0.0, size.0 as f32);
    let y = vp.y.clamp(0.0, size.1 as f32);
    let w = vp.width.min(size.0 as f32 - x);
    let h = vp.height.min(size.1 as f32 - y);
    (w >= 1.0 && h >= 1.0).then_some([x, y, w, h])
}

/// A cloud's draw uniform; `count` particles (the splat pass's bound; exact
/// in f32 up to 2²⁴, above `MAX_CLOUD`).
fn cloud_uniform(c: &CloudDraw, count: u32) -> DrawUniform {
    DrawUniform {
        model: Mat4::from_scale(glam::Vec3::splat(c.scale)).to_cols_array_2d(),
        normal: Mat4::IDENTITY.to_cols_array_2d(),
        color: [1.0, 1.0, 1.0, 1.0],
        params: [c.size, c.coloring as f32, c.c_range[0], c.c_range[1]],
        extra: [count as f32, 0.0, 0.0, 0.0],
        grid: [0.0; 4],
    }
}

fn surface_uniform(s: &SurfaceDraw) -> DrawUniform {
    let (grid, extra) = SurfaceGrid::uniform(s.grid.as_ref());
    DrawUniform {
        model: s.model.to_cols_array_2d(),
        normal: s.model.inverse().transpose().to_cols_array_2d(),
        color: [1.0; 4],
        params: [0.2, 0.0, 0.0, 0.0],
        extra,
        grid,
    }
}

fn line_uniform(l: &super::draw_data::Polyline) -> DrawUniform {
    DrawUniform {
        model: Mat4::IDENTITY.to_cols_array_2d(),
        normal: Mat4::IDENTITY.to_cols_array_2d(),
        color: l.style.color,
        params: Vec4::new(
            l.style.width,
            if l.style.colormap { 1.0 } else { 0.0 },
            l.style.fade,
            l.len.saturating_sub(1) as f32,
        )
        .to_array(),
        extra: [l.style.back_dim, 0.0, 0.0, 0.0],
        grid: [0.0; 4],
    }
}
