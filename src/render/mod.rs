//! The wgpu renderer: draws a plain [`View3d`] into any `wgpu::TextureView`.
//!
//! Long-lived GPU objects (pipelines, meshes, buffers) live in [`Renderer`];
//! what changes every frame is plain data ([`View3d`]: mesh instances, polyline
//! points and styles, a camera), built by [`crate::scene`] from the simulation.
//! The window, the browser and the headless tests all call
//! [`Renderer::render`] with a texture view, so they share one path;
//! [`Renderer::prepare`] and [`Renderer::draw`] are its halves, for a caller
//! that owns the encoder or the pass. No egui types appear here.

mod camera;
pub mod cloud;
pub mod draw_data;
pub mod fate_batch;
pub mod geometry;
pub mod guard;
pub mod kernels;
pub mod readback;
mod renderer;
pub mod shaders;
mod splat;

pub use camera::OrbitCamera;
pub use draw_data::{
    CloudDraw, CloudSource, FateTexture, LinePoint, LineStyle, MeshDraw, MeshKind, Pass, Polyline,
    SurfaceDraw, SurfaceGrid, View3d, ViewRect,
};
pub use kernels::{formula_wgsl, rn_kernel, typed_kernel};
pub use renderer::{
    DrawUniform, Frame, Layers, Renderer, TARGET_FORMAT, ViewUniform, supported_sample_count,
    target_texture,
};
