//! Recording a prepared frame: the scene pass (started from the backdrop
//! where it can, its scissor reset before the MSAA resolve) and the draws of
//! each view, layer by layer.

use super::*;
use crate::render::draw_data::{LinePoint, MeshKind};

/// Begins a render pass on `view` (resolved into `resolve`, if any), its
/// colour loaded as `load`, with `depth` cleared to 1 and discarded at the
/// end: the frame's pass and the backdrop's.
pub(super) fn begin_scene_pass<'e>(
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

impl Renderer {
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
    pub(super) fn draw_layers(&self, pass: &mut wgpu::RenderPass<'_>, frame: &Frame, back: bool) {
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
            if let (Some((uniform, level)), Some((_, fates))) = (v.surface, &self.surface_fates) {
                let mesh = match level {
                    None => Some(&self.surface_mesh),
                    Some(slot) => self
                        .level_meshes
                        .get(usize::from(slot))
                        .and_then(Option::as_ref)
                        .map(|(_, mesh)| mesh),
                };
                if let Some(mesh) = mesh {
                    pass.set_pipeline(&self.surface);
                    pass.set_bind_group(1, &self.draws.bind_group, &[uniform]);
                    pass.set_bind_group(2, fates, &[]);
                    pass.set_vertex_buffer(0, mesh.vertices.slice(..));
                    pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
                    pass.draw_indexed(0..mesh.count, 0, 0..1);
                }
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
    pub(super) fn begin_view(&self, pass: &mut wgpu::RenderPass<'_>, v: &ViewDraws) -> bool {
        let Some([x, y, w, h]) = v.rect else {
            return false;
        };
        pass.set_viewport(x, y, w, h, 0.0, 1.0);
        pass.set_scissor_rect(x as u32, y as u32, w as u32, h as u32);
        pass.set_bind_group(0, &self.views.bind_group, &[v.view_uniform]);
        true
    }

    pub(super) fn draw_cloud(&self, pass: &mut wgpu::RenderPass<'_>, cloud: &CloudDrawList) {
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

    pub(super) fn draw_mesh(&self, pass: &mut wgpu::RenderPass<'_>, kind: MeshKind, uniform: u32) {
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
