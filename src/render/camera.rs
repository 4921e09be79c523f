//! An orbit camera: yaw and pitch around a target, at a distance.
//!
//! Dragging changes yaw and pitch (pitch is clamped short of the poles), the
//! wheel scales the distance, panning moves the target in the view's plane
//! (by as much as the scene under the pointer moved), and a reset returns to
//! the default view. World space is right-handed with +z up, as in the paper's
//! figures.

use glam::{Mat4, Vec3};

/// Orbit camera state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// Rotation about +z, radians.
    pub yaw: f32,
    /// Elevation above the xy-plane, radians.
    pub pitch: f32,
    /// Distance from the target, in units of the scene radius.
    pub distance: f32,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    /// The point looked at, in units of the scene radius (the origin until
    /// panned).
    pub target: Vec3,
    default: (f32, f32, f32),
}

/// How far the target may be panned from the origin, in scene radii.
const MAX_PAN: f32 = 2.0;

impl OrbitCamera {
    /// A camera looking at the origin from `(yaw, pitch)` at `distance`.
    #[must_use]
    pub fn new(yaw: f32, pitch: f32, distance: f32) -> Self {
        Self {
            yaw,
            pitch,
            distance,
            fov_y: 30f32.to_radians(),
            target: Vec3::ZERO,
            default: (yaw, pitch, distance),
        }
    }

    /// Applies a drag of `(dx, dy)` pixels.
    pub fn drag(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * 0.008;
        self.pitch = (self.pitch + dy * 0.008).clamp(-1.5, 1.5);
    }

    /// Applies a wheel scroll (positive zooms in).
    pub fn zoom(&mut self, scroll: f32) {
        self.distance = (self.distance * (-scroll * 0.002).exp()).clamp(1.2, 20.0);
    }

    /// Zooms by `factor` (a pinch's; above 1 zooms in).
    pub fn zoom_by(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.distance = (self.distance / factor).clamp(1.2, 20.0);
        }
    }

    /// Pans by a drag of `(dx, dy)` pixels in a view `height_px` high: the
    /// target moves against the drag, so the scene follows the fingers.
    pub fn pan(&mut self, dx: f32, dy: f32, height_px: f32) {
        if !(dx.is_finite() && dy.is_finite()) || height_px < 1.0 {
            return;
        }
        // Scene radii per pixel at the target's depth.
        let per_px = 2.0 * self.distance * (0.5 * self.fov_y).tan() / height_px;
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        let right = Vec3::new(-sy, cy, 0.0);
        let up = Vec3::new(-sp * cy, -sp * sy, cp);
        self.target = (self.target - (right * dx - up * dy) * per_px).clamp_length_max(MAX_PAN);
    }

    /// Returns to the default view.
    pub fn reset(&mut self) {
        (self.yaw, self.pitch, self.distance) = self.default;
        self.target = Vec3::ZERO;
    }

    /// The eye position for a scene of this radius.
    #[must_use]
    pub fn eye(&self, radius: f32) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        (self.target + Vec3::new(cp * cy, cp * sy, sp) * self.distance) * radius
    }

    /// Projection × view for a scene of this radius and aspect ratio.
    #[must_use]
    pub fn view_proj(&self, radius: f32, aspect: f32) -> Mat4 {
        let eye = self.eye(radius);
        let view = glam::camera::rh::view::look_at_mat4(eye, self.target * radius, Vec3::Z);
        // The scene (radius 1 about the origin, with room for the trail) lies
        // within |target| of the target's depth.
        let offset = self.target.length();
        let near = (self.distance - 1.5 - offset).max(0.05) * radius;
        let far = (self.distance + 2.0 + offset) * radius;
        let aspect = aspect.max(0.1);
        // A portrait view (a phone) keeps the horizontal field of view the
        // vertical one would have had, so the scene fits across.
        let fov_y = if aspect < 1.0 {
            2.0 * ((0.5 * self.fov_y).tan() / aspect).atan()
        } else {
            self.fov_y
        };
        glam::camera::rh::proj::directx::perspective(fov_y, aspect, near, far) * view
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Where the origin lands in normalised device coordinates.
    fn origin_ndc(camera: &OrbitCamera) -> glam::Vec2 {
        let p = camera.view_proj(1.0, 1.0) * glam::Vec4::new(0.0, 0.0, 0.0, 1.0);
        glam::Vec2::new(p.x / p.w, p.y / p.w)
    }

    #[test]
    fn a_pan_moves_the_scene_with_the_fingers() {
        let mut camera = OrbitCamera::new(0.7, 0.4, 4.0);
        let before = origin_ndc(&camera);
        assert!(before.length() < 1e-5, "the origin starts in the middle");
        // 50 px right and 30 px down in a 500 × 500 view.
        camera.pan(50.0, 30.0, 500.0);
        let after = origin_ndc(&camera);
        assert!((after.x - 0.2).abs() < 1e-3, "x: {after}");
        assert!(
            (after.y + 0.12).abs() < 1e-3,
            "y (NDC up, screen down): {after}"
        );
        camera.reset();
        assert_eq!(camera.target, Vec3::ZERO);
    }

    #[test]
    fn a_pan_is_bounded_and_ignores_nonsense() {
        let mut camera = OrbitCamera::new(0.0, 0.0, 4.0);
        camera.pan(1e6, 0.0, 100.0);
        assert!((camera.target.length() - MAX_PAN).abs() < 1e-5);
        let t = camera.target;
        camera.pan(f32::NAN, 1.0, 100.0);
        camera.pan(1.0, 1.0, 0.0);
        assert_eq!(camera.target, t);
    }
}
