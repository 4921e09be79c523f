// Thick anti-aliased polylines, drawn as screen-space quads.
//
// Each instance is one segment: attribute 0 is point i and attribute 1 is point
// i + 1 (the same buffer bound twice, one point apart). The vertex shader projects
// both ends, and pushes the six corners of a quad out perpendicular to the
// segment's screen direction to where the coverage reaches zero (half the width
// plus half a pixel), and along it by half a pixel more so consecutive segments
// overlap into a continuous line. The fragment shader turns the distance from
// the centre line into coverage. The fourth component of a point is a scalar
// coloured through a perceptual colormap when `params.y` is 1; `params.z` fades
// the start of the line (the old end of a trail) towards transparent.

// `View`, `Draw` and their bindings come from common.wgsl, joined in front of
// this file when the module is built (render::shaders).

struct SegmentIn {
    @location(0) p0: vec4<f32>,
    @location(1) p1: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
    @location(1) across: f32,
    @location(2) half_width: f32,
};

// `viridis` comes from common.wgsl.

@vertex
fn vs_main(
    @builtin(vertex_index) vertex: u32,
    @builtin(instance_index) instance: u32,
    in: SegmentIn,
) -> VertexOut {
    // (end, side) of the six corners of two triangles.
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(0.0, -1.0), vec2<f32>(0.0, 1.0), vec2<f32>(1.0, -1.0),
        vec2<f32>(1.0, -1.0), vec2<f32>(0.0, 1.0), vec2<f32>(1.0, 1.0),
    );
    let corner = corners[vertex];
    let c0 = view.view_proj * draw.model * vec4<f32>(in.p0.xyz, 1.0);
    let c1 = view.view_proj * draw.model * vec4<f32>(in.p1.xyz, 1.0);
    let half_viewport = 0.5 * view.viewport.xy;
    let s0 = c0.xy / max(c0.w, 1e-6) * half_viewport;
    let s1 = c1.xy / max(c1.w, 1e-6) * half_viewport;
    var dir = s1 - s0;
    let len = length(dir);
    if len < 1e-6 {
        dir = vec2<f32>(1.0, 0.0);
    } else {
        dir = dir / len;
    }
    let normal = vec2<f32>(-dir.y, dir.x);
    // Across: out to zero coverage (fs_main), no further; the fragments
    // beyond were all discarded, at a CPU rasteriser's full cost.
    let reach = 0.5 * draw.params.x + 0.5;
    let half_width = reach + 0.5;
    let along = (2.0 * corner.x - 1.0) * min(half_width, 0.5 * len + 0.5);
    let offset = (normal * corner.y * reach + dir * along) / half_viewport;
    var clip = select(c0, c1, corner.x > 0.5);
    clip = vec4<f32>(clip.xy + offset * clip.w, clip.z, clip.w);
    // Pull lines slightly towards the camera so they sit on top of the surfaces they lie on.
    clip.z = clip.z - 2e-4 * clip.w;

    var out: VertexOut;
    out.clip = clip;
    let value = mix(in.p0.w, in.p1.w, corner.x);
    var rgb = draw.color.rgb;
    if draw.params.y > 0.5 {
        rgb = viridis(value);
    }
    let progress = (f32(instance) + corner.x) / max(draw.params.w, 1.0);
    let fade = mix(1.0 - draw.params.z, 1.0, sqrt(clamp(progress, 0.0, 1.0)));
    let p = mix(in.p0.xyz, in.p1.xyz, corner.x);
    let facing = dot(p, normalize(view.eye.xyz)) / max(length(p), 1e-6);
    let depth_cue = mix(1.0 - draw.extra.x, 1.0, smoothstep(-0.2, 0.2, facing));
    out.color = vec4<f32>(rgb, draw.color.a * fade * depth_cue);
    out.across = corner.y * reach;
    out.half_width = reach;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let coverage = clamp(in.half_width - abs(in.across), 0.0, 1.0);
    if coverage <= 0.0 {
        discard;
    }
    return vec4<f32>(in.color.rgb, in.color.a * coverage);
}
