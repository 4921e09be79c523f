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
// (whole inside its radius, then a half-pixel anti-aliased edge) and shades
// it like a small ball. Where the device computes, the renderer draws the
// cloud with the compute rasteriser instead (cloud_splat.wgsl, then
// vs_splat/fs_splat below: the same discs), and this instanced path serves
// WebGL2.
//
// draw.params: x diameter in pixels, y colouring (0 fate, 1 C₀ through
// viridis, 2 start point), z/w the C₀ range of the colouring.

// `View`, `Draw`, `viridis`, the bindings, `sprite_rgb`, `particle_clip` and
// the splat layout come from common.wgsl.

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



// How much of a pixel `offset` pixels from the centre (y up) the disc of
// `radius` covers: whole inside the radius, then an anti-aliased half-pixel
// edge from 1/2 to 0. (A pixel the disc covers at least half is opaque: in a
// dense cloud it hides the discs behind rather than letting the scene through.)
fn disc_coverage(offset: vec2<f32>, radius: f32) -> f32 {
    let d = length(offset);
    return select(clamp(radius + 0.5 - d, 0.0, 0.5), 1.0, d < radius);
}

// The disc shaded like a small ball lit from the upper left, with a darker
// rim for contrast on the glass.
fn disc_shade(color: vec4<f32>, offset: vec2<f32>, radius: f32, coverage: f32) -> vec4<f32> {
    let r = clamp(length(offset) / max(radius, 1e-3), 0.0, 1.0);
    let shade = 0.72 + 0.28 * sqrt(1.0 - r * r) + 0.08 * (-offset.x - offset.y) / max(radius, 1.0);
    return vec4<f32>(clamp(color.rgb * shade, vec3<f32>(0.0), vec3<f32>(1.0)), color.a * coverage);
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
    var clip = particle_clip(in.particle.xyz);
    let half_viewport = 0.5 * view.viewport.xy;
    clip = vec4<f32>(clip.xy + corner * reach / half_viewport * clip.w, sprite_clip_z(clip), clip.w);
    var out: VertexOut;
    out.clip = clip;
    out.color = vec4<f32>(sprite_rgb(in.particle, in.start), draw.color.a);
    out.offset = corner * reach;
    out.radius = radius;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let coverage = disc_coverage(in.offset, in.radius);
    if coverage <= 0.0 {
        discard;
    }
    return disc_shade(in.color, in.offset, in.radius, coverage);
}

// ---- The composite of the compute rasteriser (cloud_splat.wgsl) ----------
// One quad per tile the splat pass listed (an instance each, from its list
// bound as a vertex buffer); each pixel looks up the particle the splat pass
// left there and that particle's record — its centre in pixels, depth and
// colour, written by the splat pass — and shades the same disc as fs_main.
// Two loads a pixel: on a CPU rasteriser each is a gather, and recomputing
// the particle's place and colour here had made the composite cost 4× more.

@group(2) @binding(0) var<storage, read> splat_keys: array<u32>;
@group(2) @binding(1) var<storage, read> splat_tiles: array<u32>;

@vertex
fn vs_splat(@builtin(vertex_index) vertex: u32, @location(0) tile: u32) -> @builtin(position) vec4<f32> {
    // Two triangles: corners (0,0) (1,0) (0,1), (0,1) (1,0) (1,1).
    let corner = vec2<u32>((0x32u >> vertex) & 1u, (0x2Cu >> vertex) & 1u);
    let tiles_x = splat_tiles_x();
    let cell = vec2<u32>(tile % tiles_x, tile / tiles_x) + corner;
    let pixel = min(vec2<f32>(cell * u32(SPLAT_TILE)), view.viewport.xy);
    let ndc = vec2<f32>(pixel.x / view.viewport.x * 2.0 - 1.0, 1.0 - pixel.y / view.viewport.y * 2.0);
    return vec4<f32>(ndc, 0.0, 1.0);
}

struct SplatOut {
    @location(0) color: vec4<f32>,
    @builtin(frag_depth) depth: f32,
};

// One layer's disc at a pixel: its colour shaded at `local`, its coverage
// and its depth, from the record of the particle `key` names (key ≠ 0).
struct SplatDisc {
    color: vec4<f32>,
    depth: f32,
};

fn splat_disc(key: u32, local: vec2<f32>) -> SplatDisc {
    let record = splat_records_start() + 2u * ((key & SPLAT_INDEX_MASK) - 1u);
    let center = splat_unpack_center(splat_tiles[record]);
    // y up, as the instanced sprites' corners.
    let offset = vec2<f32>(local.x - center.x, center.y - local.y);
    let radius = 0.5 * draw.params.x;
    let coverage = disc_coverage(offset, radius);
    let color = unpack4x8unorm(splat_tiles[record + 1u]);
    return SplatDisc(disc_shade(color, offset, radius, coverage), splat_depth(key));
}

@fragment
fn fs_splat(@builtin(position) frag: vec4<f32>) -> SplatOut {
    let local = frag.xy - view.viewport.zw;
    let size = vec2<i32>(view.viewport.xy);
    let cell = vec2<i32>(floor(local));
    if any(cell < vec2<i32>(0)) || any(cell >= size) {
        discard;
    }
    let at = u32(cell.y * size.x + cell.x);
    let whole = splat_keys[at];
    let edge = splat_keys[at + u32(size.x * size.y)];
    // The edge counts only in front of the whole disc (nearness: the top bits).
    let edge_in_front = edge != 0u && (whole == 0u || (edge >> SPLAT_INDEX_BITS) > (whole >> SPLAT_INDEX_BITS));
    if whole == 0u && !edge_in_front {
        discard;
    }
    var out: SplatOut;
    if edge_in_front {
        let front = splat_disc(edge, local);
        if front.color.a <= 0.0 && whole == 0u {
            discard;
        }
        out.color = front.color;
        out.depth = front.depth;
        if whole != 0u {
            // Over the whole disc behind it: opaque.
            let back = splat_disc(whole, local);
            out.color = vec4<f32>(mix(back.color.rgb, front.color.rgb, front.color.a), 1.0);
        }
    } else {
        let disc = splat_disc(whole, local);
        out.color = disc.color;
        out.depth = disc.depth;
    }
    return out;
}
