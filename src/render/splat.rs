//! The cloud drawn by a compute rasteriser, where the device computes.
//!
//! [`Splat::record`] clears the splat buffers and dispatches
//! `shaders/cloud_splat.wgsl`: one invocation per particle keeps, in each
//! pixel its disc covers, the key (nearness, index) of the nearest particle
//! with an atomic max — in two layers, discs covering the pixel whole and
//! anti-aliased edges — writes the particle's record (centre, colour),
//! and lists each 16×16 tile it touches into an indirect draw. It is
//! recorded in the frame's encoder after the cloud's advance and before the
//! render pass. [`Splat::draw`] then draws one quad per listed tile
//! (`draw_indirect`, the list bound as an instance vertex buffer) with
//! `vs_splat`/`fs_splat` (`shaders/sprites.wgsl`): the nearest edge, where it
//! is in front, blended over the nearest whole disc — the discs, colours and
//! depths of the instanced sprites, composited front to back two layers
//! deep — depth-tested and depth-writing like the sprites.
//!
//! Why: on a CPU rasteriser (lavapipe, llvmpipe) every instanced triangle
//! goes through vertex processing and triangle set-up on one thread, about
//! 0.6 µs a particle here, while compute runs on every core; the composite
//! costs per pixel, so the tiles keep it to where particles are. On a
//! discrete GPU compute splatting is how large point clouds are drawn. What
//! it gives up: where several edges overlap, only the nearest counts, so
//! such places are a little lighter than full compositing
//! (`tests/snapshots.rs` measures it against a CPU reference).
//!
//! One view a frame is splatted, and only where its buffers fit the
//! device's binding and buffer limits ([`Splat::bind`] says); the renderer
//! gives any other cloud instanced sprites. The buffers grow by doubling and
//! are never shrunk; bind groups are rebuilt only when the particle buffers
//! or the splat buffers change.

/// Particles per workgroup of `cs_splat`.
const WORKGROUP: u32 = 64;
/// The side of a tile in pixels (`SPLAT_TILE` in `shaders/common.wgsl`).
pub const TILE: u32 = 16;

/// The splat buffers: `keys` one u32 per pixel in each of two layers (discs
/// covering the pixel whole, and edges); `tiles` the composite's
/// indirect draw arguments (4 u32), then a flag per tile, the list of tiles
/// and 2 words per particle (storage for the splat; indirect, vertex and
/// storage for the composite; one buffer, since a device may allow only
/// four storage buffers a stage).
struct Buffers {
    keys: wgpu::Buffer,
    tiles: wgpu::Buffer,
    /// Capacity in words of `keys` and of `tiles`.
    key_words: u64,
    words: u64,
}

/// Words to allocate for `needed`, grown by doubling from `have`, never
/// above `limit`; `None` when `needed` is above it.
fn capacity(needed: u64, have: u64, limit: u64) -> Option<u64> {
    (needed <= limit).then(|| needed.max(have).next_power_of_two().min(limit))
}

/// The words the splat of `count` particles into a `width × height` view
/// needs: keys (two layers of a word a pixel) and the tile buffer (the draw's
/// 4 arguments, a flag and a list entry a tile, 2 record words a particle).
fn needed_words(size: (u32, u32), count: u32) -> (u64, u64) {
    (
        2 * pixel_count(size),
        4 + 2 * tile_count(size) + 2 * u64::from(count),
    )
}

/// Pixels of a `width × height` view.
fn pixel_count((width, height): (u32, u32)) -> u64 {
    u64::from(width) * u64::from(height)
}

/// Tiles of a `width × height` view (`splat_tile_count` in the shaders).
fn tile_count((width, height): (u32, u32)) -> u64 {
    u64::from(width.div_ceil(TILE)) * u64::from(height.div_ceil(TILE))
}

/// The capacities to hold `need` (keys, tiles) given `have`: `have` itself
/// where it suffices, else each short one grown ([`capacity`]); `None` when
/// a need is above `limit`.
fn grown(have: (u64, u64), need: (u64, u64), limit: u64) -> Option<(u64, u64)> {
    let keys = if need.0 <= have.0 {
        have.0
    } else {
        capacity(need.0, have.0, limit)?
    };
    let tiles = if need.1 <= have.1 {
        have.1
    } else {
        capacity(need.1, have.1, limit)?
    };
    Some((keys, tiles))
}

impl Buffers {
    fn new(device: &wgpu::Device, key_words: u64, words: u64) -> Self {
        let buffer = |label, words: u64, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: words.max(1) * 4,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | usage,
                mapped_at_creation: false,
            })
        };
        Self {
            keys: buffer("cloud splat keys", key_words, wgpu::BufferUsages::empty()),
            tiles: buffer(
                "cloud splat tiles and records",
                words,
                wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::INDIRECT,
            ),
            key_words,
            words,
        }
    }
}

/// The pipelines, the splat buffers and their bind groups.
pub(super) struct Splat {
    compute: wgpu::ComputePipeline,
    composite: wgpu::RenderPipeline,
    compute_layout: wgpu::BindGroupLayout,
    composite_layout: wgpu::BindGroupLayout,
    buffers: Buffers,
    /// The largest buffer the device binds, in words.
    limit_words: u64,
    /// The size in pixels of the view last bound.
    view: (u32, u32),
    /// Bumped whenever `buffers` are replaced.
    generation: u64,
    /// The bind groups and the (particle buffers, splat buffers) generations
    /// they were built for.
    bind_groups: Option<((u64, u64), wgpu::BindGroup, wgpu::BindGroup)>,
}

/// A bind-group layout of storage buffers at bindings 0, 1, … visible to
/// `stage`, read-only where `read_only` says.
fn storage_layout(
    device: &wgpu::Device,
    label: &str,
    stage: wgpu::ShaderStages,
    read_only: &[bool],
) -> wgpu::BindGroupLayout {
    let entries: Vec<wgpu::BindGroupLayoutEntry> = read_only
        .iter()
        .enumerate()
        .map(|(binding, &read_only)| wgpu::BindGroupLayoutEntry {
            binding: binding as u32,
            visibility: stage,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        })
        .collect();
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &entries,
    })
}

fn entries<'a>(buffers: &[&'a wgpu::Buffer]) -> Vec<wgpu::BindGroupEntry<'a>> {
    buffers
        .iter()
        .enumerate()
        .map(|(binding, buffer)| wgpu::BindGroupEntry {
            binding: binding as u32,
            resource: buffer.as_entire_binding(),
        })
        .collect()
}

impl Splat {
    /// Builds both pipelines. `view_layout` and `draw_layout` are the
    /// renderer's uniform layouts (visible to compute); `target`, `depth`
    /// and `multisample` are the instanced sprites' states, so the composite
    /// matches them.
    pub(super) fn new(
        device: &wgpu::Device,
        uniform_layouts: [&wgpu::BindGroupLayout; 2],
        sprite_shader: &wgpu::ShaderModule,
        target: wgpu::ColorTargetState,
        depth: wgpu::DepthStencilState,
        multisample: wgpu::MultisampleState,
    ) -> Self {
        let compute_layout = storage_layout(
            device,
            "cloud splat bindings",
            wgpu::ShaderStages::COMPUTE,
            &[true, true, false, false],
        );
        let composite_layout = storage_layout(
            device,
            "cloud splat composite bindings",
            wgpu::ShaderStages::FRAGMENT,
            &[true, true],
        );
        let [view_layout, draw_layout] = uniform_layouts;
        let layout = |label, group2| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: &[Some(view_layout), Some(draw_layout), Some(group2)],
                immediate_size: 0,
            })
        };
        let splat_shader =
            super::shaders::module(device, "cloud splat shader", super::shaders::CLOUD_SPLAT);
        let compute = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("cloud splat pipeline"),
            layout: Some(&layout("cloud splat layout", &compute_layout)),
            module: &splat_shader,
            entry_point: Some("cs_splat"),
            compilation_options: Default::default(),
            cache: None,
        });
        let composite = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("cloud splat composite pipeline"),
            layout: Some(&layout("cloud splat composite layout", &composite_layout)),
            vertex: wgpu::VertexState {
                module: sprite_shader,
                entry_point: Some("vs_splat"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: 4,
                    step_mode: wgpu::VertexStepMode::Instance,
                    attributes: &wgpu::vertex_attr_array![0 => Uint32],
                })],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(depth),
            multisample,
            fragment: Some(wgpu::FragmentState {
                module: sprite_shader,
                entry_point: Some("fs_splat"),
                compilation_options: Default::default(),
                targets: &[Some(target)],
            }),
            multiview_mask: None,
            cache: None,
        });
        Self {
            compute,
            composite,
            compute_layout,
            composite_layout,
            buffers: Buffers::new(device, 1, 1),
            limit_words: device
                .limits()
                .max_storage_buffer_binding_size
                .min(device.limits().max_buffer_size)
                / 4,
            view: (1, 1),
            generation: 0,
            bind_groups: None,
        }
    }

    /// Gets ready to splat `count` particles into a view of `width × height`
    /// pixels with the cloud's `particles` and `colors` (`source` identifies
    /// those buffers): grows the splat buffers if needed and builds the bind
    /// groups unless they are current. Returns `false`, changing nothing,
    /// when the buffers would exceed what the device can bind (a large
    /// offscreen export): the caller then draws instanced sprites.
    pub(super) fn bind(
        &mut self,
        device: &wgpu::Device,
        view: (u32, u32),
        count: u32,
        source: u64,
        [particles, colors]: [&wgpu::Buffer; 2],
    ) -> bool {
        let need = needed_words(view, count);
        let have = (self.buffers.key_words, self.buffers.words);
        let Some(capacities) = grown(have, need, self.limit_words) else {
            return false;
        };
        self.view = view;
        if capacities != have {
            self.buffers = Buffers::new(device, capacities.0, capacities.1);
            self.generation += 1;
        }
        let key = (source, self.generation);
        if self.bind_groups.as_ref().is_some_and(|(k, _, _)| *k == key) {
            return true;
        }
        let b = &self.buffers;
        let compute = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("cloud splat bindings"),
            layout: &self.compute_layout,
            entries: &entries(&[particles, colors, &b.keys, &b.tiles]),
        });
        let composite = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("cloud splat composite bindings"),
            layout: &self.composite_layout,
            entries: &entries(&[&b.keys, &b.tiles]),
        });
        self.bind_groups = Some((key, compute, composite));
        true
    }

    /// Where the tile list starts in the tile buffer, in words: after the
    /// draw's 4 arguments and the view's tile flags.
    fn list_start(&self) -> u64 {
        4 + tile_count(self.view)
    }

    /// Records the clears and the splat of `count` particles with the view
    /// uniform and the cloud's draw uniform at the given offsets.
    pub(super) fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        views: (&wgpu::BindGroup, u32),
        draws: (&wgpu::BindGroup, u32),
        count: u32,
    ) {
        let Some((_, bind_group, _)) = &self.bind_groups else {
            return;
        };
        let b = &self.buffers;
        encoder.clear_buffer(&b.keys, 0, Some(2 * pixel_count(self.view) * 4));
        // The arguments and the flags; the list is written before it is read.
        encoder.clear_buffer(&b.tiles, 0, Some(self.list_start() * 4));
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("cloud splat pass"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.compute);
        pass.set_bind_group(0, views.0, &[views.1]);
        pass.set_bind_group(1, draws.0, &[draws.1]);
        pass.set_bind_group(2, bind_group, &[]);
        pass.dispatch_workgroups(count.max(1).div_ceil(WORKGROUP), 1, 1);
    }

    /// Draws the composite with the cloud's draw uniform at the given offset
    /// (the view's uniform is bound by the caller).
    pub(super) fn draw(&self, pass: &mut wgpu::RenderPass<'_>, draws: (&wgpu::BindGroup, u32)) {
        let Some((_, _, bind_group)) = &self.bind_groups else {
            return;
        };
        pass.set_pipeline(&self.composite);
        pass.set_bind_group(1, draws.0, &[draws.1]);
        pass.set_bind_group(2, bind_group, &[]);
        let tiles = &self.buffers.tiles;
        pass.set_vertex_buffer(0, tiles.slice(self.list_start() * 4..));
        pass.draw_indirect(tiles, 0);
    }
}

#[cfg(test)]
mod tests {
    use super::{capacity, grown, needed_words};

    #[test]
    fn the_buffers_hold_two_key_layers_the_tiles_and_the_records() {
        // 412 × 360: 26 × 23 tiles of 16 (the last ones partial); 3000 particles.
        assert_eq!(
            needed_words((412, 360), 3000),
            (2 * 412 * 360, 4 + 2 * 26 * 23 + 6000)
        );
        assert_eq!(needed_words((16, 16), 0), (512, 6));
    }

    #[test]
    fn only_a_short_buffer_grows() {
        let limit = 1 << 30;
        assert_eq!(grown((1024, 64), (1000, 60), limit), Some((1024, 64)));
        assert_eq!(grown((1024, 64), (1000, 100), limit), Some((1024, 128)));
        assert_eq!(grown((1024, 64), (3000, 10), limit), Some((4096, 64)));
        assert_eq!(grown((1024, 64), (3000, 100), limit), Some((4096, 128)));
        assert_eq!(grown((1024, 64), (10, 1 << 31), limit), None);
        assert_eq!(grown((1024, 64), (1 << 31, 10), limit), None);
    }

    #[test]
    fn buffers_grow_by_doubling_up_to_the_limit_and_refuse_beyond_it() {
        assert_eq!(capacity(1000, 1, 1 << 20), Some(1024));
        assert_eq!(capacity(1000, 4096, 1 << 20), Some(4096));
        // A power of two above the limit is cut to it; a need above it fails.
        assert_eq!(
            capacity(600_000, 1, 1 << 19 | 1 << 18),
            Some(1 << 19 | 1 << 18)
        );
        assert_eq!(capacity(1 << 20 | 1, 1, 1 << 20), None);
    }
}
