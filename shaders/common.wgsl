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

// A compact fit of the viridis colormap (Matplotlib), sRGB output.
fn viridis(t_in: f32) -> vec3<f32> {
    let t = clamp(t_in, 0.0, 1.0);
    let c0 = vec3<f32>(0.2777273272234177, 0.005407344544966578, 0.3340998053353061);
    let c1 = vec3<f32>(0.1050930431085774, 1.404613529898575, 1.384590162594685);
    let c2 = vec3<f32>(-0.3308618287255563, 0.214847559468213, 0.09509516302823659);
    let c3 = vec3<f32>(-4.634230498983486, -5.799100973351585, -19.33244095627987);
    let c4 = vec3<f32>(6.228269936347081, 14.17993336680509, 56.69055260068105);
    let c5 = vec3<f32>(4.776384997670288, -13.74514537774601, -65.35303263337234);
    let c6 = vec3<f32>(-5.435455855934631, 4.645852612178535, 26.3124352495832);
    return c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * (c5 + t * c6)))));
}

@group(0) @binding(0) var<uniform> view: View;
@group(1) @binding(0) var<uniform> draw: Draw;
