//! The 3D views of the run shown, built one way per kind
//! ([`ShownScene`]): the rigid body's momentum view beside its body (alone
//! on a phone), with its fate map on the ellipsoid; a typed system's level
//! alone (it has no body to turn), with its fate map on the level; a system
//! on ℝⁿ's structure triples (a top on its pivot beside its Π and Γ). The
//! cloud goes into the view that shows its coordinates. The 3D area
//! chooses how it is divided ([`Split`]) and lends the views to fill
//! ([`Scene`]) to the run shown ([`super::CasimirApp::shown_run`]) instead
//! of branching on the kind.

use crate::cloud::Cloud;
use crate::cloud::fate_map::FateMapJob;
use crate::custom::fate_map::TypedFateMap;
use crate::custom::levels::LevelJob;
use crate::live::r3::{RigidRun, TypedRun};
use crate::live::rn_run::RnRun;
use crate::render::{OrbitCamera, View3d, ViewRect};
use crate::scene::{self, SceneOptions};

/// How the 3D area is divided between the momentum view and the body's
/// (the coordinate of the line between them, in points).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Split {
    /// The momentum view alone (a typed system, a phone).
    One,
    /// Side by side: the momentum view left of `x`.
    Columns(f32),
    /// Stacked: the momentum view above `y`.
    Rows(f32),
}

impl Split {
    /// Whether the point `p` is over the momentum view.
    pub(super) fn in_momentum(self, p: egui::Pos2) -> bool {
        match self {
            Self::One => true,
            Self::Columns(x) => p.x < x,
            Self::Rows(y) => p.y < y,
        }
    }
}

/// The views a frame fills and what they are drawn from beside the run:
/// lent by the app to [`ShownScene::build_views`].
pub struct Scene<'a> {
    /// The first view (momentum space, a typed level, the first triple or
    /// the top).
    pub momentum: &'a mut View3d,
    /// The second (the body, or the second triple).
    pub body: &'a mut View3d,
    /// The third (a top's second triple).
    pub third: &'a mut View3d,
    /// The cloud, if one is made.
    pub cloud: Option<&'a mut Cloud>,
    /// The first view's camera.
    pub momentum_camera: &'a OrbitCamera,
    /// The other views' camera.
    pub body_camera: &'a OrbitCamera,
    /// What the views show.
    pub options: &'a SceneOptions,
    /// A typed system's level and equilibria.
    pub levels: &'a LevelJob,
    /// The rigid body's fate map.
    pub fate_map: &'a FateMapJob,
    /// A typed system's fate map.
    pub typed_fates: &'a mut TypedFateMap,
}

/// How a run is drawn in the 3D area (module docs).
pub trait ShownScene {
    /// Whether the area holds one view: a typed system has no body to
    /// turn, and a system on ℝⁿ with one triple has one view.
    fn one_view(&self) -> bool;
    /// Fills `scene`'s views for the rectangles `left` and `right` of
    /// `split` at `ppp` pixels a point; returns the rectangles used, one a
    /// view in the order momentum, body, third.
    fn build_views(
        &self,
        scene: Scene<'_>,
        left: ViewRect,
        right: ViewRect,
        split: Split,
        ppp: f32,
    ) -> Vec<ViewRect>;
    /// The titles over the views of `split` in `rect`, in `ink`.
    fn labels(&self, painter: &egui::Painter, rect: egui::Rect, split: Split, ink: egui::Color32);
}

/// Scales the fate map (when shown and ready) and the cloud into the
/// momentum view, the rigid body's and a typed system's alike.
fn cloud_into(momentum: &mut View3d, cloud: Option<&mut Cloud>, scale: f32, ppp: f32) {
    if let Some(cloud) = cloud {
        let size_px = crate::cloud::sprite_size(cloud.len()) * ppp;
        momentum.cloud = Some(cloud.draw(scale, size_px));
    }
}

impl ShownScene for RigidRun {
    /// Two views beside each other: momentum space and the body.
    fn one_view(&self) -> bool {
        false
    }

    fn build_views(
        &self,
        s: Scene<'_>,
        left: ViewRect,
        right: ViewRect,
        split: Split,
        ppp: f32,
    ) -> Vec<ViewRect> {
        let full = split == Split::One;
        scene::momentum_view(s.momentum, self, s.momentum_camera, left, s.options);
        if full {
            s.body.clear();
        } else {
            scene::body_view(s.body, self, s.body_camera, right, s.options);
        }
        let scale = scene::momentum_scale(self) as f32;
        if s.options.fate_map
            && let Some(map) = &s.fate_map.done
        {
            scene::attach_fate_map(s.momentum, self, &map.fates, map.id);
        }
        cloud_into(s.momentum, s.cloud, scale, ppp);
        if full { vec![left] } else { vec![left, right] }
    }

    /// Momentum space beside the body (or its Poinsot ellipsoid where no
    /// real body has its inertias).
    fn labels(&self, painter: &egui::Painter, rect: egui::Rect, split: Split, ink: egui::Color32) {
        let font = egui::FontId::proportional(13.0);
        painter.text(
            rect.left_top() + egui::vec2(10.0, 8.0),
            egui::Align2::LEFT_TOP,
            "momentum space: energy ellipsoid H = h, sphere |x|² = 2C₀(t)",
            font.clone(),
            ink,
        );
        let body_label = if casimir_core::rigid_body::inertias_are_physical(self.setting().inertia)
        {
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
        painter.text(corner, egui::Align2::LEFT_TOP, body_label, font, ink);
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

impl ShownScene for TypedRun {
    /// The level alone: a typed system has no body to turn.
    fn one_view(&self) -> bool {
        true
    }

    fn build_views(
        &self,
        s: Scene<'_>,
        left: ViewRect,
        right: ViewRect,
        split: Split,
        ppp: f32,
    ) -> Vec<ViewRect> {
        crate::custom::scene::custom_view(
            s.momentum,
            self,
            s.levels,
            s.momentum_camera,
            left,
            s.options,
        );
        s.body.clear();
        let scale = scene::momentum_scale(self) as f32;
        if s.options.fate_map
            && let Some(energy) = &s.levels.energy
        {
            s.typed_fates.attach(s.momentum, energy, scale);
        }
        cloud_into(s.momentum, s.cloud, scale, ppp);
        if split == Split::One {
            vec![left]
        } else {
            vec![left, right]
        }
    }

    /// The level's surfaces and its equilibria.
    fn labels(&self, painter: &egui::Painter, rect: egui::Rect, _: Split, ink: egui::Color32) {
        let font = egui::FontId::proportional(13.0);
        painter.text(
            rect.left_top() + egui::vec2(10.0, 8.0),
            egui::Align2::LEFT_TOP,
            "phase space: level H = h (orange), level K = K(x(t)) (blue), in a box of half side 2|x₀|",
            font,
            ink,
        );
        painter.text(
            rect.left_top() + egui::vec2(10.0, 26.0),
            egui::Align2::LEFT_TOP,
            "equilibria on the level: teal asymptotically stable, red unstable (Theorem 3.4); no attitude: it belongs to the rigid body",
            egui::FontId::proportional(11.0),
            ink,
        );
    }
}

/// The triples a system on ℝⁿ is drawn in (its views' coordinates; the
/// first is the cloud's).
pub(super) fn triples(rn: &RnRun) -> Vec<scene::poisson::Triple> {
    scene::poisson::triples(&rn.setting.structure, rn.system.names(), rn.setting.coords)
}

impl ShownScene for RnRun {
    fn one_view(&self) -> bool {
        triples(self).len() < 2
    }

    /// A top on its pivot beside its Π and Γ (the top in the first view,
    /// the other two sharing the body's camera in the second area); else
    /// the structure's one or two triples. The cloud goes into the first
    /// triple's view.
    fn build_views(
        &self,
        s: Scene<'_>,
        left: ViewRect,
        right: ViewRect,
        split: Split,
        ppp: f32,
    ) -> Vec<ViewRect> {
        let triples = triples(self);
        let shown = self.shown();
        let full = split == Split::One;
        if self.is_top() && !full && triples.len() == 2 {
            let (upper, lower) = scene::poisson::halves(right, matches!(split, Split::Rows(_)));
            scene::poisson::top_view(
                s.momentum,
                shown,
                self.shown_attitudes(),
                s.momentum_camera,
                left,
                s.options,
            );
            let (camera, options) = (s.body_camera, s.options);
            let body = s.body;
            let [first_scale, _] = [
                (&mut *body, &triples[0], upper),
                (s.third, &triples[1], lower),
            ]
            .map(|(view, triple, rect)| {
                scene::poisson::poisson_view(
                    view,
                    shown,
                    &self.critical,
                    triple,
                    camera,
                    rect,
                    options,
                )
            });
            if let Some(cloud) = s.cloud {
                cloud.draw_rn_into(body, triples[0].coords, first_scale, ppp);
            }
            return vec![left, upper, lower];
        }
        let scale = scene::poisson::poisson_view(
            s.momentum,
            shown,
            &self.critical,
            &triples[0],
            s.momentum_camera,
            left,
            s.options,
        );
        if let Some(cloud) = s.cloud {
            cloud.draw_rn_into(s.momentum, triples[0].coords, scale, ppp);
        }
        match triples.get(1) {
            Some(second) if !full => {
                scene::poisson::poisson_view(
                    s.body,
                    shown,
                    &self.critical,
                    second,
                    s.body_camera,
                    right,
                    s.options,
                );
                vec![left, right]
            }
            _ => {
                s.body.clear();
                vec![left]
            }
        }
    }

    /// Each view's structure triple (a top's first view: the top on its
    /// pivot).
    fn labels(&self, painter: &egui::Painter, rect: egui::Rect, split: Split, ink: egui::Color32) {
        let triples = triples(self);
        let small = egui::FontId::proportional(11.0);
        let top = self.is_top() && split != Split::One;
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
}
