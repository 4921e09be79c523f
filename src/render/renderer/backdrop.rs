//! The cached backdrop: the back faces of double-sided glass over the clear
//! colour, drawn into their own texture once two frames in a row show the
//! same (a hash of everything they show) and copied into the target before
//! the opaque meshes.

use super::*;
use crate::render::draw_data::MeshKind;

/// A frame's clear colour with the back faces of its double-sided glass
/// drawn over it, in a texture of the target's size; `key` hashes everything
/// those draws depend on, the size included (see `Renderer::backdrop_key`).
pub(super) struct Backdrop {
    pub(super) texture: wgpu::Texture,
    pub(super) key: u64,
}

/// Whether `backdrop` can be copied into `target` whole: a single-sampled
/// texture of the same size and format that takes copies.
pub(super) fn copies_into(backdrop: &Backdrop, target: &wgpu::Texture) -> bool {
    target.size() == backdrop.texture.size()
        && target.format() == TARGET_FORMAT
        && target.sample_count() == 1
        && target.mip_level_count() == 1
        && target.usage().contains(wgpu::TextureUsages::COPY_DST)
}

impl Renderer {
    /// Where a frame can start from the backdrop (no MSAA, the glass layer
    /// on, double-sided glass in a view; see [`Renderer::set_backdrop`]),
    /// draws it again into its texture, recorded in `encoder`, when its key
    /// has changed. Returns whether this frame starts from it.
    pub(super) fn prepare_backdrop(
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
    pub(super) fn backdrop_key(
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
}
