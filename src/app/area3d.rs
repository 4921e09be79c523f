//! The 3D area: the cloud kept in step with the setting, the orbit cameras
//! driven by the pointer, the views built and rendered into the scene
//! texture, and their labels.

use super::*;

use super::views::Split;

impl CasimirApp {
    /// Makes the requested cloud if there is none: on the GPU where the
    /// adapter of `render_state` computes, capped to this machine on an interactive CPU
    /// path.
    pub fn ensure_cloud(&mut self, render_state: Option<&egui_wgpu::RenderState>) {
        let request = self.edit.raw.cloud;
        if request.n == 0 || self.cloud.is_some() || self.cloud_error.is_some() {
            return;
        }
        let interactive = self.clock == Clock::Wall;
        let gpu = render_state
            .is_some_and(|rs| crate::render::cloud::supports_compute(&rs.adapter, &rs.device));
        match self
            .shown_run()
            .cloud(&self.levels, request, gpu, interactive)
        {
            Some(Ok(cloud)) => self.cloud = Some(cloud),
            Some(Err(e)) => self.cloud_error = Some(e),
            // A typed system's targets are its level's stable equilibria:
            // it waits for them.
            None => {}
        }
    }

    /// Drag orbits and the wheel zooms the camera of the view under the
    /// pointer; a double click resets both.
    pub(super) fn orbit_cameras(&mut self, ui: &egui::Ui, response: &egui::Response, split: Split) {
        let ppp = ui.ctx().pixels_per_point();
        let height_px = response.rect.height() * ppp;
        // Two fingers (or a trackpad pinch, or ctrl + wheel): zoom by the
        // pinch, pan by the fingers' common motion.
        let (pinch, touch) = ui.input(|i| (i.zoom_delta(), i.multi_touch()));
        if response.contains_pointer() || touch.is_some() {
            let camera = if response.hover_pos().is_none_or(|p| split.in_momentum(p)) {
                &mut self.momentum_camera
            } else {
                &mut self.body_camera
            };
            if pinch != 1.0 {
                camera.zoom_by(pinch);
            }
            if let Some(t) = touch {
                let d = t.translation_delta * ppp;
                camera.pan(d.x, d.y, height_px);
                return;
            }
        }
        if response.dragged() {
            let delta = response.drag_delta() * ppp;
            let in_momentum = response
                .interact_pointer_pos()
                .is_some_and(|p| split.in_momentum(p));
            let camera = if in_momentum {
                &mut self.momentum_camera
            } else {
                &mut self.body_camera
            };
            let pan = response.dragged_by(egui::PointerButton::Secondary)
                || response.dragged_by(egui::PointerButton::Middle)
                || ui.input(|i| i.modifiers.shift);
            if pan {
                camera.pan(delta.x, delta.y, height_px);
            } else {
                camera.drag(delta.x, delta.y);
            }
        }
        if response.double_clicked() {
            self.momentum_camera.reset();
            self.body_camera.reset();
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                let in_momentum = response.hover_pos().is_some_and(|p| split.in_momentum(p));
                let camera = if in_momentum {
                    &mut self.momentum_camera
                } else {
                    &mut self.body_camera
                };
                camera.zoom(scroll);
            }
        }
    }

    /// Fills the views for a target of `size` pixels at `ppp` pixels per
    /// point, as the run shown draws itself ([`super::views::ShownScene`]);
    /// returns their rectangles, one per view in the order
    /// [`CasimirApp::views`] pairs them (momentum, body, third).
    pub(super) fn build_views(
        &mut self,
        size: (u32, u32),
        ppp: f32,
        split: Split,
    ) -> Vec<ViewRect> {
        self.options.pixels_per_point = ppp;
        let (left, right) = match split {
            Split::One => (ViewRect::full(size), ViewRect::full((0, 0))),
            Split::Columns(_) => scene::layout(ViewRect::full(size)),
            Split::Rows(_) => scene::stacked(ViewRect::full(size)),
        };
        let scene = super::views::Scene {
            momentum: &mut self.momentum,
            body: &mut self.body,
            third: &mut self.third,
            cloud: self.cloud.as_mut(),
            momentum_camera: &self.momentum_camera,
            body_camera: &self.body_camera,
            options: &self.options,
            levels: &self.levels,
            fate_map: &self.fate_map,
            typed_fates: &mut self.typed_fates,
        };
        super::kinds::shown(&self.run).build_views(scene, left, right, split, ppp)
    }

    /// The views built, paired with their rectangles.
    pub(super) fn views(&self, rects: &[ViewRect]) -> Vec<(ViewRect, &View3d)> {
        rects
            .iter()
            .copied()
            .zip([&self.momentum, &self.body, &self.third])
            .collect()
    }

    pub(super) fn show_3d(
        &mut self,
        ui: &mut egui::Ui,
        render_state: Option<&egui_wgpu::RenderState>,
    ) {
        let rect = ui.available_rect_before_wrap();
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        let ppp = ui.ctx().pixels_per_point();
        // A typed system has no body to turn, and a phone has no room for
        // it: the momentum view takes the whole area. A tablet in portrait
        // stacks the two views.
        let split = match self.layout {
            _ if self.shown_run().one_view() => Split::One,
            Layout::Phone => Split::One,
            Layout::Tablet => Split::Rows(rect.top() + rect.height() * scene::MOMENTUM_SHARE),
            Layout::Desktop => Split::Columns(rect.left() + rect.width() * scene::MOMENTUM_SHARE),
        };
        self.view_size = [rect.width(), rect.height()];
        self.view_rect = rect;
        self.orbit_cameras(ui, &response, split);
        let Some(render_state) = render_state else {
            ui.painter()
                .rect_filled(rect, 0.0, egui::Color32::from_gray(240));
            return;
        };
        let size = (
            (rect.width() * ppp).round() as u32,
            (rect.height() * ppp).round() as u32,
        );
        if size.0 < 2 || size.1 < 2 {
            return;
        }
        let rects = self.build_views(size, ppp, split);
        let mut viewport = self
            .viewport
            .take()
            .unwrap_or_else(|| SceneTexture::new(render_state));
        let id = viewport.render(
            render_state,
            size,
            scene::background(self.options.dark),
            &self.views(&rects),
        );
        let stats = viewport.take_cloud_stats();
        self.viewport = Some(viewport);
        if let (Some(cloud), Some((id, t, stats))) = (&mut self.cloud, stats) {
            cloud.receive(id, t, &stats);
        }
        self.scaled_export(render_state, size, ppp, split);
        let painter = ui.painter_at(rect);
        painter.image(
            id,
            rect,
            egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
            egui::Color32::WHITE,
        );
        if self.layout != Layout::Phone {
            self.view_labels(&painter, rect, split);
        }
    }

    /// The titles over the 3D views, the run shown's own
    /// ([`super::views::ShownScene::labels`]).
    pub(super) fn view_labels(&self, painter: &egui::Painter, rect: egui::Rect, split: Split) {
        let ink = if self.options.dark {
            egui::Color32::from_rgb(205, 208, 215)
        } else {
            egui::Color32::from_rgb(60, 62, 70)
        };
        super::kinds::shown(&self.run).labels(painter, rect, split, ink);
    }
}
