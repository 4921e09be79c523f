// The cloud's particles as screen-space discs (WGSL has no point size, and
// one-pixel points vanish on a high-DPI screen).
//
// Each instance is one particle: attribute 0 is its momentum x (xyz, scaled
// into view units by `draw.model`) and its fate code in w (0 unsettled, 1–6
// the axis ends +1, −1, +2, −2, +3, −3, 7 the critical sphere); attribute 1
// holds the colour of its start point. The same vertex buffer serves both
// paths: the GPU path's storage buffer, written by cloud_advance.wgsl, or the
// CPU path's upload. The vertex shader pushes the three corners of a triangle
// out around the particle — equilateral, its inscribed circle the disc plus a
// pixel of edge: half the vertices of a quad, which on a CPU rasteriser
// (lavapipe) halved the sprites' cost — and the fragment shader cuts the disc
// with a one-pixel anti-aliased edge and shades it like a small ball.
//
// draw.params: x diameter in pixels, y colouring (0 fate, 1 C₀ through
// viridis, 2 start point), z/w the C₀ range of the colouring.

// `View`, `Draw`, `viridis` and the bindings come from common.wgsl.

struct ParticleIn {
    @location(0) particle: vec4<f32>,
    @location(1) start: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
    @location(1) offset: vec2<f32>,
    @location(2) radius: f32,
};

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

@vertex
fn vs_main(@builtin(vertex_index) vertex: u32, in: ParticleIn) -> VertexOut {
    // Circumradius 2 around an inscribed circle of radius 1: (0, 2),
    // (−√3, −1), (√3, −1), from the index without an array.
    let corner = vec2<f32>(
        select(select(1.7320508, -1.7320508, vertex == 1u), 0.0, vertex == 0u),
        select(-1.0, 2.0, vertex == 0u),
    );
    let radius = 0.5 * draw.params.x;
    let reach = radius + 1.0;
    var clip = view.view_proj * draw.model * vec4<f32>(in.particle.xyz, 1.0);
    let half_viewport = 0.5 * view.viewport.xy;
    clip = vec4<f32>(clip.xy + corner * reach / half_viewport * clip.w, clip.z - 3e-4 * clip.w, clip.w);

    var rgb: vec3<f32>;
    if draw.params.y > 1.5 {
        rgb = in.start.rgb;
    } else if draw.params.y > 0.5 {
        let c0 = 0.5 * dot(in.particle.xyz, in.particle.xyz);
        rgb = viridis((c0 - draw.params.z) / max(draw.params.w - draw.params.z, 1e-30));
    } else {
        rgb = fate_color(u32(max(in.particle.w, 0.0) + 0.5));
    }
    var out: VertexOut;
    out.clip = clip;
    out.color = vec4<f32>(rgb, draw.color.a);
    out.offset = corner * reach;
    out.radius = radius;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let d = length(in.offset);
    let coverage = clamp(in.radius + 0.5 - d, 0.0, 1.0);
    if coverage <= 0.0 {
        discard;
    }
    // A ball lit from the upper left, with a darker rim for contrast on the glass.
    let r = clamp(d / max(in.radius, 1e-3), 0.0, 1.0);
    let shade = 0.72 + 0.28 * sqrt(1.0 - r * r) + 0.08 * (-in.offset.x - in.offset.y) / max(in.radius, 1.0);
    return vec4<f32>(clamp(in.color.rgb * shade, vec3<f32>(0.0), vec3<f32>(1.0)), in.color.a * coverage);
}
