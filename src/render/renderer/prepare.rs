//! The per-frame upload: level and fate-map meshes, the cloud (its GPU
//! compute or CPU vertex data, and the splat), polyline points, and each
//! view's draw lists with the uniforms they point at.

use super::*;
use crate::render::cloud::GpuCloud;
use crate::render::draw_data::{
    CloudDraw, CloudSource, LinePoint, Pass, SurfaceDraw, SurfaceGrid, View3d, ViewRect,
};
use crate::render::geometry::MeshData;
use glam::{Mat4, Vec4};
use wgpu::util::DeviceExt as _;

pub(super) fn mesh_uniform(m: &crate::render::draw_data::MeshDraw) -> DrawUniform {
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
pub(super) fn pixel_rect(vp: ViewRect, size: (u32, u32)) -> Option<[f32; 4]> {
    let x = vp.x.clamp(0.0, size.0 as f32);
    let y = vp.y.clamp(0.0, size.1 as f32);
    let w = vp.width.min(size.0 as f32 - x);
    let h = vp.height.min(size.1 as f32 - y);
    (w >= 1.0 && h >= 1.0).then_some([x, y, w, h])
}

/// A cloud's draw uniform; `count` particles (the splat pass's bound; exact
/// in f32 up to 2²⁴, above `MAX_CLOUD`).
pub(super) fn cloud_uniform(c: &CloudDraw, count: u32) -> DrawUniform {
    DrawUniform {
        model: Mat4::from_scale(glam::Vec3::splat(c.scale)).to_cols_array_2d(),
        normal: Mat4::IDENTITY.to_cols_array_2d(),
        color: [1.0, 1.0, 1.0, 1.0],
        params: [c.size, c.coloring as f32, c.c_range[0], c.c_range[1]],
        extra: [count as f32, 0.0, 0.0, 0.0],
        grid: [0.0; 4],
    }
}

pub(super) fn surface_uniform(s: &SurfaceDraw) -> DrawUniform {
    let (grid, extra) = SurfaceGrid::uniform(s.grid.as_ref());
    DrawUniform {
        model: s.model.to_cols_array_2d(),
        normal: s.model.inverse().transpose().to_cols_array_2d(),
        color: [1.0; 4],
        // w: the mesh stands for the unit sphere (`on_sphere` in mesh.wgsl).
        params: [0.2, 0.0, 0.0, if s.level.is_none() { 1.0 } else { 0.0 }],
        extra,
        grid,
    }
}

pub(super) fn line_uniform(l: &crate::render::draw_data::Polyline) -> DrawUniform {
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

impl Renderer {
    /// Where the device computes, records the splat (clears and dispatch,
    /// `render::splat`) of the first view in `rects` that shows a cloud, and
    /// returns that view's index (any other view's cloud is drawn as
    /// instanced sprites, as every cloud is without compute).
    pub(super) fn record_splat(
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
    pub(super) fn prepare_level(
        &mut self,
        device: &wgpu::Device,
        level: &crate::render::draw_data::LevelSurface,
    ) {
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

    /// Uploads the fate map's texture when its id is new. Returns whether
    /// there is something to draw (an empty or inconsistent map draws
    /// nothing rather than a wrong picture; one larger than the device's
    /// textures is refused the same way).
    pub(super) fn prepare_surface(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        surface: &SurfaceDraw,
    ) -> bool {
        let fates = &surface.fates;
        let max = device.limits().max_texture_dimension_2d;
        if fates.rows == 0
            || fates.cols == 0
            || fates.rows > max
            || fates.cols > max
            || fates.texels.len() != (fates.rows * fates.cols) as usize
        {
            return false;
        }
        if self
            .surface_fates
            .as_ref()
            .is_none_or(|(id, _)| *id != surface.id)
        {
            let texture = device.create_texture_with_data(
                queue,
                &wgpu::TextureDescriptor {
                    label: Some("fate-map texture"),
                    size: wgpu::Extent3d {
                        width: fates.cols,
                        height: fates.rows,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: wgpu::TextureFormat::Rgba8Unorm,
                    usage: wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                },
                wgpu::util::TextureDataOrder::LayerMajor,
                bytemuck::cast_slice(&fates.texels),
            );
            let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
            let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("fate-map texture"),
                layout: &self.fate_layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&view),
                }],
            });
            self.surface_fates = Some((surface.id, group));
        }
        true
    }

    /// Gets a cloud's particles ready to draw: the GPU path (re)uploads a new
    /// seed and records its advance into `encoder`, before the render pass;
    /// the CPU path uploads this frame's particles. Returns which buffers to
    /// draw (GPU or CPU) and how many particles.
    pub(super) fn prepare_cloud(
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
    pub(super) fn upload_points(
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
    pub(super) fn view_draws(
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
}
