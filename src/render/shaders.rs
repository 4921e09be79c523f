//! The WGSL sources: every scene shader is `shaders/common.wgsl` (the shared
//! `View` and `Draw` uniform blocks) followed by its own file, joined here at
//! load time, so the structs are written once.

/// The shared declarations.
pub const COMMON: &str = include_str!("../../shaders/common.wgsl");
/// The mesh shader's own part.
pub const MESH: &str = include_str!("../../shaders/mesh.wgsl");
/// The polyline shader's own part.
pub const LINE: &str = include_str!("../../shaders/line.wgsl");

/// The cloud's sprites' own part.
pub const SPRITES: &str = include_str!("../../shaders/sprites.wgsl");
/// The cloud's compute rasteriser's own part (joined to the common part: it
/// reads the view and draw uniforms).
pub const CLOUD_SPLAT: &str = include_str!("../../shaders/cloud_splat.wgsl");
/// The cloud's compute shader (stands alone: no common part).
pub const CLOUD_ADVANCE: &str = super::cloud::ADVANCE_SHADER;

/// A complete shader: [`COMMON`] followed by `own`.
#[must_use]
pub fn source(own: &str) -> String {
    format!("{COMMON}\n{own}")
}

/// A shader module built from [`source`].
#[must_use]
pub fn module(device: &wgpu::Device, label: &str, own: &str) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source(own).into()),
    })
}
