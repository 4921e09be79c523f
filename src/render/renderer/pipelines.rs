//! The renderer's pipelines and their layouts: the mesh (opaque, back and
//! front faces of the glass), the fate-map surface, lines and sprites, with
//! the depth states and blending they share, and mesh upload.

use super::*;
use crate::render::draw_data::LinePoint;
use crate::render::geometry::{MeshData, Vertex};
use wgpu::util::DeviceExt as _;

/// Every scene pipeline's depth test (less or equal), writing or not.
pub(super) fn depth_state(write: bool) -> wgpu::DepthStencilState {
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
pub(super) fn uniform_layout(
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

/// The fate map's texture, read texel by texel (`textureLoad`) in the
/// surface's fragment shader.
pub(super) fn fate_texture_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("fate-map texture layout"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: false },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        }],
    })
}

/// The scene pipelines' layout (view and draw uniforms), the fate-map
/// surface's (the same and its texture), and the texture's bind group layout.
pub(super) fn scene_layouts(
    device: &wgpu::Device,
    view_layout: &wgpu::BindGroupLayout,
    draw_layout: &wgpu::BindGroupLayout,
) -> (
    wgpu::PipelineLayout,
    wgpu::PipelineLayout,
    wgpu::BindGroupLayout,
) {
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("scene pipeline layout"),
        bind_group_layouts: &[Some(view_layout), Some(draw_layout)],
        immediate_size: 0,
    });
    let fate_layout = fate_texture_layout(device);
    let surface_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("fate-map surface pipeline layout"),
        bind_group_layouts: &[Some(view_layout), Some(draw_layout), Some(&fate_layout)],
        immediate_size: 0,
    });
    (layout, surface_layout, fate_layout)
}

pub(super) fn upload_mesh(device: &wgpu::Device, label: &str, data: &MeshData) -> GpuMesh {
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

pub(super) const BLEND: wgpu::BlendState = wgpu::BlendState {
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
pub(super) fn pipelines(
    device: &wgpu::Device,
    [layout, surface_layout]: [&wgpu::PipelineLayout; 2],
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
                         layout: &wgpu::PipelineLayout,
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
            layout,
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
    let surface = pipeline_with(
        "fate-map surface pipeline",
        surface_layout,
        ["vs_surface", "fs_surface"],
        mesh_shader,
        &mesh_buffers,
        Some(wgpu::Face::Back),
        None,
        true,
    );
    [mesh_opaque, mesh_back, mesh_front, lines, sprites, surface]
}

impl Renderer {}
