//! The 3D area inside egui: our renderer drawing into an offscreen texture that
//! egui shows as an image.
//!
//! The texture is `Rgba8Unorm` (what egui-wgpu accepts as a native texture) and
//! is recreated when the area's pixel size changes; its egui id stays the same.
//! Rendering is submitted on egui's own queue before egui paints the frame, so
//! the image is always the current frame's.

use crate::render::readback::Readback;
use crate::render::{Renderer, View3d, ViewRect, supported_sample_count, target_texture};

/// The renderer and its target texture, kept between frames.
pub struct SceneTexture {
    renderer: Renderer,
    texture: Option<(wgpu::Texture, wgpu::TextureView, (u32, u32))>,
    texture_id: Option<egui::TextureId>,
    /// The last frame's views: each one's rectangle and whether it must
    /// leave pixels (for `SceneTexture::blank_views`, native only).
    #[cfg_attr(
        target_arch = "wasm32",
        allow(dead_code, reason = "read by the headless guard")
    )]
    last: Vec<(ViewRect, bool)>,
}

impl SceneTexture {
    /// Creates the renderer for egui's device.
    #[must_use]
    pub fn new(render_state: &egui_wgpu::RenderState) -> Self {
        Self {
            renderer: Renderer::new(
                &render_state.device,
                supported_sample_count(&render_state.adapter, true),
            ),
            texture: None,
            texture_id: None,
            last: Vec::new(),
        }
    }

    /// MSAA samples in use.
    #[must_use]
    pub fn samples(&self) -> u32 {
        self.renderer.samples()
    }

    /// The GPU cloud's statistics, when a read-back has resolved (see
    /// [`Renderer::take_cloud_stats`]).
    pub fn take_cloud_stats(&self) -> Option<(u64, f64, crate::render::cloud::GpuStats)> {
        self.renderer.take_cloud_stats()
    }

    /// Renders `views` into a texture of `size` pixels and returns its egui id.
    pub fn render(
        &mut self,
        render_state: &egui_wgpu::RenderState,
        size: (u32, u32),
        clear: [f32; 4],
        views: &[(ViewRect, &View3d)],
    ) -> egui::TextureId {
        let device = &render_state.device;
        let size = (size.0.clamp(1, 8192), size.1.clamp(1, 8192));
        let current = match (self.texture.take(), self.texture_id) {
            (Some(texture), Some(id)) if texture.2 == size => (texture, id),
            (_, old_id) => {
                let texture = target_texture(device, "3d view texture", size);
                let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
                let mut egui_renderer = render_state.renderer.write();
                let id = match old_id {
                    Some(id) => {
                        egui_renderer.update_egui_texture_from_wgpu_texture(
                            device,
                            &view,
                            wgpu::FilterMode::Linear,
                            id,
                        );
                        id
                    }
                    None => egui_renderer.register_native_texture(
                        device,
                        &view,
                        wgpu::FilterMode::Linear,
                    ),
                };
                ((texture, view, size), id)
            }
        };
        let ((_, view, _), id) = (&current.0, current.1);
        self.renderer
            .render(device, &render_state.queue, view, size, clear, views);
        // Kept for the headless guard; the list's capacity is reused, so a
        // frame allocates nothing for it.
        self.last.clear();
        self.last.extend(
            views
                .iter()
                .map(|(rect, v)| (*rect, crate::render::guard::expects_pixels(v))),
        );
        self.texture_id = Some(id);
        self.texture = Some(current.0);
        id
    }

    /// Reads the last frame back (blocking: native only) and returns the
    /// indices of its views that
    /// were asked to draw meshes and came out as one colour
    /// ([`crate::render::guard`]); the headless `--ui` picture checks it.
    ///
    /// # Errors
    /// The read-back failed.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn blank_views(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<usize>, String> {
        let Some((texture, _, _)) = &self.texture else {
            return Ok(Vec::new());
        };
        let (w, h, pixels) = Readback::start(device, queue, texture).wait(device)?;
        Ok(crate::render::guard::blank_views(
            &pixels,
            (w, h),
            &self.last,
        ))
    }

    /// Renders `views` into a fresh texture of `size` pixels (a PNG export
    /// larger than the screen) and starts its read-back.
    ///
    /// # Errors
    /// `size` exceeds the device's largest texture (the message names it).
    pub fn render_offscreen(
        &mut self,
        render_state: &egui_wgpu::RenderState,
        size: (u32, u32),
        clear: [f32; 4],
        views: &[(ViewRect, &View3d)],
    ) -> Result<Readback, String> {
        let device = &render_state.device;
        let max = device.limits().max_texture_dimension_2d;
        if size.0 > max || size.1 > max || size.0 < 2 || size.1 < 2 {
            return Err(format!(
                "{}×{} px is more than this GPU draws at once (its largest texture is {max} px a side)",
                size.0, size.1
            ));
        }
        let texture = target_texture(device, "export texture", size);
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        self.renderer
            .render(device, &render_state.queue, &view, size, clear, views);
        Ok(Readback::start(device, &render_state.queue, &texture))
    }
}
