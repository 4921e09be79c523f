// What every scene shader shares, joined in front of each one when its
// module is built (`render::shaders::source`): the uniform blocks, viridis,
// and the cloud's placing, colouring and splat layout, which the instanced
// sprites (sprites.wgsl), the compute rasteriser (cloud_splat.wgsl) and its
// composite all use. The Rust mirrors of the blocks are `render::ViewUniform`
// and `render::DrawUniform`; `tests/shaders.rs` checks that naga's layout of
// each struct has exactly their size.

// One per 3D view: camera, light, viewport (xy its size in pixels, zw its
// top-left corner on the target).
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
    // the camera (the depth cue). Meshes with a grid: the grid's colour (sRGB,
    // straight alpha).
    extra: vec4<f32>,
    // Meshes (mesh.wgsl's `grid_coverage`): x the width in pixels of a
    // latitude-longitude grid drawn on the surface (0 = none), y its depth
    // cue (as a line's extra.x), z latitude bands (lines at polar angles
    // kπ/z, 0 < k < z), w meridians per half turn (lines at azimuths kπ/w).
    // Unused by lines and clouds.
    grid: vec4<f32>,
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

// A cloud particle's clip position (momentum x, placed by `draw.model`).
fn particle_clip(x: vec3<f32>) -> vec4<f32> {
    return view.view_proj * draw.model * vec4<f32>(x, 1.0);
}

// A clip position's point in pixels from the view's top-left corner (y down),
// as the rasteriser maps it: the splat shader and its composite both place
// particles with this, so they agree to the bit.
fn clip_to_pixel(clip: vec4<f32>) -> vec2<f32> {
    let ndc = clip.xy / clip.w;
    return vec2<f32>((0.5 + 0.5 * ndc.x) * view.viewport.x, (0.5 - 0.5 * ndc.y) * view.viewport.y);
}

// sRGB colours of the fates: grey while unsettled; per axis (in the order
// the inertias were given) a light tone for the + end and a dark one for the
// − end; gold for the critical sphere. `fate_map::FATE_COLORS` holds the
// same colours for the fate map: change both together.
// A module-scope constant: a function-local `var` array was built anew in
// every vertex invocation, which a CPU rasteriser pays for in full.
const PALETTE = array<vec3<f32>, 8>(
    vec3<f32>(0.55, 0.56, 0.60),
    vec3<f32>(0.93, 0.42, 0.36), vec3<f32>(0.62, 0.12, 0.14),
    vec3<f32>(0.45, 0.78, 0.42), vec3<f32>(0.12, 0.45, 0.20),
    vec3<f32>(0.42, 0.62, 0.95), vec3<f32>(0.13, 0.25, 0.62),
    vec3<f32>(0.96, 0.70, 0.08),
);

fn fate_color(code: u32) -> vec3<f32> {
    return PALETTE[min(code, 7u)];
}

// The sprite's colour: by start point, by C₀ through viridis, or by fate.
// All three are computed and one selected, because the compute splat calls
// this: in a compute shader a branch on a uniform alone (here the
// colouring) made lavapipe compile the shader again with the value inlined,
// ~2 ms a frame (`cargo bench --bench frame`; tests/shaders.rs keeps such
// branches out of the compute shaders).
fn sprite_rgb(particle: vec4<f32>, start: vec4<f32>) -> vec3<f32> {
    let c0 = 0.5 * dot(particle.xyz, particle.xyz);
    let by_c0 = viridis((c0 - draw.params.z) / max(draw.params.w - draw.params.z, 1e-30));
    let by_fate = fate_color(u32(max(particle.w, 0.0) + 0.5));
    return select(select(by_fate, by_c0, draw.params.y > 0.5), start.rgb, draw.params.y > 1.5);
}

// The depth of a sprite: a little in front of its particle, so a particle on
// the glass is not cut by it, and in front of the polylines (line.wgsl pulls
// them 2e-4 forward) by more than the splat's nearness step (1/2047 of
// depth, `splat_depth`). Clip z; divide by w for the depth buffer.
fn sprite_clip_z(clip: vec4<f32>) -> f32 {
    return clip.z - 1e-3 * clip.w;
}

// A splat key: the particle's nearness level (`splat_level`, 0 far … 2047
// near) in the top 11 bits, its index + 1 in the low 21 (0 is an empty
// pixel; casimir's clouds hold at most 2²⁰ particles). The atomic max keeps
// the nearest; within a level, the higher index.
const SPLAT_INDEX_BITS: u32 = 21u;
const SPLAT_INDEX_MASK: u32 = 2097151u;

// A depth's nearness level: (1 − depth) in 2048 steps.
fn splat_level(depth: f32) -> u32 {
    return u32(clamp(1.0 - depth, 0.0, 1.0) * 2047.0);
}

// The depth the composite writes for a key's disc: the far end of its level
// (behind the particle by less than a step, 1/2047), pulled forward like
// every sprite (`sprite_clip_z`, 1e-3): still in front of the polylines
// (2e-4) and of a surface the particle lies on. No depth in the record: one
// gather a pixel fewer.
fn splat_depth(key: u32) -> f32 {
    return max(1.0 - f32(key >> SPLAT_INDEX_BITS) / 2047.0 - 1e-3, 0.0);
}

// The side of the splat's tiles in pixels (`render::splat::TILE`).
const SPLAT_TILE: i32 = 16;

// Tiles across the view, and in all (T).
fn splat_tiles_x() -> u32 {
    return (u32(view.viewport.x) + u32(SPLAT_TILE) - 1u) / u32(SPLAT_TILE);
}
fn splat_tile_count() -> u32 {
    return splat_tiles_x() * ((u32(view.viewport.y) + u32(SPLAT_TILE) - 1u) / u32(SPLAT_TILE));
}

// Where the particle records start in the splat's tile buffer: after the
// indirect draw's 4 words, T flags and the list of up to T tiles. A record
// is 2 words: the centre (`splat_pack_center`) and the colour
// (`pack4x8unorm`).
fn splat_records_start() -> u32 {
    return 4u + 2u * splat_tile_count();
}

// A sprite's centre in pixels packed into 16 bits an axis over the view and
// a margin of SPLAT_MARGIN pixels around it (a disc may hang over the edge):
// steps of about 0.03 px at 1920 px.
const SPLAT_MARGIN: f32 = 256.0;
fn splat_pack_center(center: vec2<f32>) -> u32 {
    return pack2x16unorm((center + SPLAT_MARGIN) / (view.viewport.xy + 2.0 * SPLAT_MARGIN));
}
fn splat_unpack_center(packed: u32) -> vec2<f32> {
    return unpack2x16unorm(packed) * (view.viewport.xy + 2.0 * SPLAT_MARGIN) - SPLAT_MARGIN;
}
