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
        super::kinds::pick(&self.run, self.rn.as_ref()).build_views(scene, left, right, split, ppp)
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

    /// The coordinate triples the views of the ℝⁿ run show (empty without one).
    pub(super) fn rn_triples(&self) -> Vec<scene::poisson::Triple> {
        self.rn
            .as_ref()
            .map_or_else(Vec::new, super::views::triples)
    }

    /// The titles over the views of the ℝⁿ run.
    fn rn_labels(
        &self,
        painter: &egui::Painter,
        rect: egui::Rect,
        split: Split,
        ink: egui::Color32,
    ) {
        let triples = self.rn_triples();
        let small = egui::FontId::proportional(11.0);
        let top = self.rn.as_ref().is_some_and(|r| r.is_top()) && split != Split::One;
        // Where each view's title goes: the first view's corner, the
        // second area's, and (a top's third view) the second area's middle.
        let corner = |i: usize| match (i, split) {
            (1, Split::Columns(x)) => egui::pos2(x + 10.0, rect.top() + 8.0),
            (1, Split::Rows(y)) => egui::pos2(rect.left() + 10.0, y + 8.0),
            (2, Split::Columns(x)) => egui::pos2(x + 10.0, rect.center().y + 8.0),
            (2, Split::Rows(y)) => egui::pos2(rect.center().x + 10.0, y + 8.0),
            _ => rect.left_top() + egui::vec2(10.0, 8.0),
        };
        let mut titles: Vec<String> = triples
            .iter()
            .take(if split == Split::One { 1 } else { 2 })
            .map(|t| {
                let sphere = if t.sphere {
                    ", on the sphere of its kept length"
                } else {
                    ""
                };
                format!("{}{sphere}", t.title)
            })
            .collect();
        if top {
            titles.insert(
                0,
                "the top on its pivot, vertical up: figure axis and the apex's path (attitude from Ω = ∂H/∂Π)".to_owned(),
            );
        }
        for (i, title) in titles.iter().enumerate() {
            painter.text(
                corner(i),
                egui::Align2::LEFT_TOP,
                title,
                egui::FontId::proportional(13.0),
                ink,
            );
        }
        painter.text(
            corner(0) + egui::vec2(0.0, 18.0),
            egui::Align2::LEFT_TOP,
            "trajectory coloured by C (viridis: early to late); critical points teal asymptotically stable, red unstable; dot: now",
            small,
            ink,
        );
        if let Split::Columns(x) = split {
            painter.line_segment(
                [egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())],
                egui::Stroke::new(1.0, egui::Color32::from_gray(210)),
            );
        }
    }

    /// The titles over the 3D views.
    pub(super) fn view_labels(&self, painter: &egui::Painter, rect: egui::Rect, split: Split) {
        let custom = self.shown_kind() == casimir_core::unified::Kind::Typed;
        // Labels over the views.
        let font = egui::FontId::proportional(13.0);
        let ink = if self.options.dark {
            egui::Color32::from_rgb(205, 208, 215)
        } else {
            egui::Color32::from_rgb(60, 62, 70)
        };
        if self.rn.is_some() {
            self.rn_labels(painter, rect, split, ink);
            return;
        }
        if custom {
            painter.text(
                rect.left_top() + egui::vec2(10.0, 8.0),
                egui::Align2::LEFT_TOP,
                "phase space: level H = h (orange), level K = K(x(t)) (blue), in a box of half side 2|x₀|",
                font.clone(),
                ink,
            );
            painter.text(
                rect.left_top() + egui::vec2(10.0, 26.0),
                egui::Align2::LEFT_TOP,
                "equilibria on the level: teal asymptotically stable, red unstable (Theorem 3.4); no attitude: it belongs to the rigid body",
                egui::FontId::proportional(11.0),
                ink,
            );
            return;
        }
        painter.text(
            rect.left_top() + egui::vec2(10.0, 8.0),
            egui::Align2::LEFT_TOP,
            "momentum space: energy ellipsoid H = h, sphere |x|² = 2C₀(t)",
            font.clone(),
            ink,
        );
        let body_label =
            if casimir_core::rigid_body::inertias_are_physical(self.run.setting().inertia) {
                "the body (uniform box), space frame"
            } else {
                "Poinsot inertia ellipsoid (no real body has these inertias)"
            };
        // The body view's corner, and the line between the two views.
        let (corner, line) = match split {
            Split::Columns(x) => (
                egui::pos2(x + 10.0, rect.top() + 8.0),
                [egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())],
            ),
            Split::Rows(y) => (
                egui::pos2(rect.left() + 10.0, y + 8.0),
                [egui::pos2(rect.left(), y), egui::pos2(rect.right(), y)],
            ),
            Split::One => return,
        };
        painter.text(
            corner,
            egui::Align2::LEFT_TOP,
            body_label,
            font.clone(),
            ink,
        );
        painter.text(
            corner + egui::vec2(0.0, 18.0),
            egui::Align2::LEFT_TOP,
            "orange: angular momentum Rx   violet: angular velocity Rω",
            egui::FontId::proportional(11.0),
            ink,
        );
        painter.line_segment(line, egui::Stroke::new(1.0, egui::Color32::from_gray(210)));
    }
}
