//! An orbit camera: yaw and pitch around a target, at a distance.
//!
//! Dragging changes yaw and pitch (pitch is clamped short of the poles), the
//! wheel scales the distance, and a reset returns to the default view. World
//! space is right-handed with +z up, as in the paper's figures.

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
    default: (f32, f32, f32),
}

impl OrbitCamera {
    /// A camera looking at the origin from `(yaw, pitch)` at `distance`.
    #[must_use]
    pub fn new(yaw: f32, pitch: f32, distance: f32) -> Self {
        Self {
            yaw,
            pitch,
            distance,
            fov_y: 30f32.to_radians(),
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

    /// Returns to the default view.
    pub fn reset(&mut self) {
        (self.yaw, self.pitch, self.distance) = self.default;
    }

    /// The eye position for a scene of this radius.
    #[must_use]
    pub fn eye(&self, radius: f32) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        Vec3::new(cp * cy, cp * sy, sp) * self.distance * radius
    }

    /// Projection × view for a scene of this radius and aspect ratio.
    #[must_use]
    pub fn view_proj(&self, radius: f32, aspect: f32) -> Mat4 {
        let eye = self.eye(radius);
        let view = glam::camera::rh::view::look_at_mat4(eye, Vec3::ZERO, Vec3::Z);
        let near = (self.distance - 1.5).max(0.05) * radius;
        let far = (self.distance + 2.0) * radius;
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
