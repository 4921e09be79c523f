// The uniform blocks every scene shader shares, joined in front of each one
// when its module is built (`render::shaders::source`). The Rust mirrors are
// `render::ViewUniform` and `render::DrawUniform`; `tests/shaders.rs` checks
// that naga's layout of each struct has exactly their size.

// One per 3D view: camera, light, viewport size in pixels.
struct View {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    light: vec4<f32>,
    viewport: vec4<f32>,
};

// One per draw (a mesh instance or a polyline).
struct Draw {
    model: mat4x4<f32>,
    normal: mat4x4<f32>,
    color: vec4<f32>,
    // Meshes: x specular strength, y rim strength, z unlit (1) or lit (0).
    // Lines: x width in pixels, y colormap (1) or flat colour (0), z fade of the
    // oldest end (0 = none, 1 = fully transparent), w segment count.
    params: vec4<f32>,
    // Lines: x opacity factor for points on the far side of the origin from
    // the camera (the depth cue). Unused by meshes.
    extra: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(1) @binding(0) var<uniform> draw: Draw;
