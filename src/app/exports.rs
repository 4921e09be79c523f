//! Exports from the window: the trajectory as CSV/JSON and the PNG of the
//! 3D views at a chosen scale (rendered offscreen, read back over frames),
//! delivered as a download in the page and a file natively.

use super::*;

impl CasimirApp {
    /// Exports the run as `kind`: the trajectory at once, a PNG of the 3D
    /// view from the next frame's screenshot (eframe's
    /// `ViewportCommand::Screenshot`). The page's `exportFile(kind)` and the
    /// panel's buttons call this.
    pub fn export(&mut self, ctx: &egui::Context, kind: crate::export::Kind) {
        use crate::export::Kind;
        self.export_message = None;
        match kind {
            Kind::Png if self.png_scale > 1 => {
                self.scaled_png = Some(ScaledPng::Requested(self.png_scale.min(MAX_PNG_SCALE)));
                ctx.request_repaint();
            }
            Kind::Png => {
                let slot = ScreenshotSlot::default();
                let (arrived, repaint) = (slot.clone(), ctx.clone());
                ctx.request_screenshot(move |image| {
                    if let Ok(mut s) = arrived.lock() {
                        *s = Some(image);
                    }
                    repaint.request_repaint();
                });
                self.png_slot = Some(slot);
                ctx.request_repaint();
            }
            Kind::Fates => match self.fates_csv() {
                Ok((name, bytes)) => self.deliver(name, kind, bytes),
                Err(e) => self.export_message = Some(format!("export failed: {e}")),
            },
            Kind::Csv | Kind::Json => {
                match self.shown_run().trajectory(kind, self.edit.raw.sampling) {
                    Ok((name, bytes)) => self.deliver(name, kind, bytes),
                    Err(e) => self.export_message = Some(format!("export failed: {e}")),
                }
            }
        }
    }

    pub(super) fn deliver(&mut self, name: String, kind: crate::export::Kind, bytes: Vec<u8>) {
        let size = bytes.len();
        self.export_message = Some(match &mut self.on_export {
            Some(save) => match save(&name, kind.mime(), bytes.clone()) {
                Ok(message) => message,
                Err(e) => format!("export failed: {e}"),
            },
            None => format!("{name}: {size} bytes"),
        });
        self.last_export = Some((name, bytes));
    }

    /// Takes the screenshot a PNG export asked for, crops it to the 3D view
    /// and delivers it.
    pub(super) fn finish_png(&mut self, ui: &egui::Ui) {
        let Some(slot) = &self.png_slot else { return };
        let Some(image) = slot.lock().ok().and_then(|mut s| s.take()) else {
            return;
        };
        self.png_slot = None;
        let ppp = ui.ctx().pixels_per_point();
        match crate::export::png_of(&image, self.view_rect, ppp) {
            Ok(bytes) => self.deliver(
                self.shown_file_name(crate::export::Kind::Png),
                crate::export::Kind::Png,
                bytes,
            ),
            Err(e) => self.export_message = Some(format!("export failed: {e}")),
        }
    }

    /// The scaled PNG export: renders the views at `png_scale` times `size`
    /// once asked, then polls the read-back each frame and delivers the PNG.
    pub(super) fn scaled_export(
        &mut self,
        render_state: &egui_wgpu::RenderState,
        size: (u32, u32),
        ppp: f32,
        split: super::views::Split,
    ) {
        use crate::export::Kind;
        match self.scaled_png.take() {
            None => {}
            Some(ScaledPng::Requested(scale)) => {
                let big = (size.0 * scale, size.1 * scale);
                let rects = self.build_views(big, ppp * scale as f32, split);
                let background = scene::background(self.options.dark);
                let mut viewport = self
                    .viewport
                    .take()
                    .unwrap_or_else(|| SceneTexture::new(render_state));
                let done =
                    viewport.render_offscreen(render_state, big, background, &self.views(&rects));
                self.viewport = Some(viewport);
                match done {
                    Ok(readback) => self.scaled_png = Some(ScaledPng::Reading(readback)),
                    Err(e) => {
                        self.export_message =
                            Some(format!("export failed: {e}; try a smaller scale"))
                    }
                }
                // The next frame rebuilds the views at the screen's size.
                if let Some(ctx) = &self.ctx {
                    ctx.request_repaint();
                }
            }
            Some(ScaledPng::Reading(readback)) => match readback.try_take(&render_state.device) {
                None => {
                    self.scaled_png = Some(ScaledPng::Reading(readback));
                    if let Some(ctx) = &self.ctx {
                        ctx.request_repaint();
                    }
                }
                Some(Ok((w, h, pixels))) => match crate::export::encode_png(w, h, &pixels) {
                    Ok(bytes) => {
                        self.deliver(self.shown_file_name(Kind::Png), Kind::Png, bytes);
                    }
                    Err(e) => self.export_message = Some(format!("export failed: {e}")),
                },
                Some(Err(e)) => self.export_message = Some(format!("export failed: {e}")),
            },
        }
    }
}
