// Lit meshes: the energy ellipsoid, the momentum sphere, markers, the body, arrows.
//
// The vertex shader applies the per-draw model matrix and its inverse transpose
// (ellipsoids are non-uniformly scaled spheres). The fragment shader shades in
// linear light: hemispheric ambient + Lambert + Blinn–Phong, plus a Fresnel-like
// rim term that makes translucent surfaces read as glass. Back faces are shaded
// with the flipped normal so the inside of a translucent surface is lit too.
//
// A sphere-shaped mesh may carry a latitude-longitude grid (`draw.grid`): from
// the model-space position, the polar angle θ = atan2(r, z) and the azimuth
// φ = atan2(y, x) and their screen gradients (by the chain rule from dpdx/dpdy
// of the position, so φ's jump at ±π never shows) give each fragment's
// distance in pixels to the nearest grid circle; that distance becomes
// coverage as in line.wgsl, and the line is composited over the surface's
// colour in the same fragment ("over" is associative, so blending the result
// equals blending the surface and then the line). One blended layer draws
// both, where polylines cost a line instance per segment.

// `View`, `Draw` and their bindings come from common.wgsl, joined in front of
// this file when the module is built (render::shaders).

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    // The model-space position (the grid's sphere).
    @location(2) local: vec3<f32>,
};

// Gamma 2 stands in for the exact sRGB curve: the lighting only needs to be
// roughly linear, and on CPU adapters the two `pow` calls per fragment of the
// exact curve cost more than the rest of the shading.
fn linear_from_srgb(c: vec3<f32>) -> vec3<f32> {
    return c * c;
}

fn srgb_from_linear(c: vec3<f32>) -> vec3<f32> {
    return sqrt(max(c, vec3<f32>(0.0)));
}

@vertex
fn vs_main(in: VertexIn) -> VertexOut {
    var out: VertexOut;
    let world = draw.model * vec4<f32>(in.position, 1.0);
    out.world = world.xyz;
    out.normal = (draw.normal * vec4<f32>(in.normal, 0.0)).xyz;
    out.clip = view.view_proj * world;
    out.local = in.position;
    return out;
}

const PI: f32 = 3.14159265358979;

// The grid's coverage at model-space point `p` (any radius): the distance
// in pixels to the nearest latitude (θ = kπ/grid.z, 0 < k < grid.z, the poles
// are no lines) or meridian (φ = kπ/grid.w), as coverage of a line
// `grid.x` pixels wide. Called in uniform control flow (derivatives).
// The polar angle θ and azimuth φ of model-space point `p` (any radius),
// and their screen gradients (along x, along y) by the chain rule from
// dpdx/dpdy of `p`, so φ's jump at ±π never shows. Called in uniform
// control flow (derivatives).
struct Angles {
    theta: f32,
    phi: f32,
    dtheta: vec2<f32>,
    dphi: vec2<f32>,
};

fn angles(p: vec3<f32>) -> Angles {
    let dx = dpdx(p);
    let dy = dpdy(p);
    let r2 = max(p.x * p.x + p.y * p.y, 1e-12);
    let r = sqrt(r2);
    let rho2 = r2 + p.z * p.z;
    // dr = (x dx + y dy) / r; dθ = (z dr − r dz) / ρ²; dφ = (x dy − y dx) / r².
    let dr = vec2<f32>(p.x * dx.x + p.y * dx.y, p.x * dy.x + p.y * dy.y) / r;
    let dtheta = (p.z * dr - r * vec2<f32>(dx.z, dy.z)) / rho2;
    let dphi = vec2<f32>(p.x * dx.y - p.y * dx.x, p.x * dy.y - p.y * dy.x) / r2;
    return Angles(atan2(r, p.z), atan2(p.y, p.x), dtheta, dphi);
}

fn grid_coverage(p: vec3<f32>) -> f32 {
    let a = angles(p);
    let dtheta = a.dtheta;
    let dphi = a.dphi;
    let lat = a.theta * (draw.grid.z / PI);
    let lat_k = round(lat);
    let lat_px = abs(lat - lat_k) / max(length(dtheta) * (draw.grid.z / PI), 1e-9);
    let on_pole = lat_k < 0.5 || lat_k > draw.grid.z - 0.5;
    let lon = a.phi * (draw.grid.w / PI);
    let lon_px = abs(lon - round(lon)) / max(length(dphi) * (draw.grid.w / PI), 1e-9);
    let px = min(select(lat_px, 1e9, on_pole), lon_px);
    return clamp(0.5 * draw.grid.x + 0.5 - px, 0.0, 1.0);
}

// `top` (straight alpha) over `under` (straight alpha), straight alpha.
fn over(top: vec4<f32>, under: vec4<f32>) -> vec4<f32> {
    let a = top.a + under.a * (1.0 - top.a);
    let rgb = (top.rgb * top.a + under.rgb * under.a * (1.0 - top.a)) / max(a, 1e-6);
    return vec4<f32>(rgb, a);
}

// `surface` with the draw's grid over it at this fragment, dimmed behind
// the origin as a line's depth cue is (line.wgsl). On a back face the line
// is made stronger by what the front face's glass (`draw.color.a`, without
// its rim) will take away, so that it reads as the polyline drawn on top
// of both did.
fn with_grid(surface: vec4<f32>, local: vec3<f32>, world: vec3<f32>, front: bool) -> vec4<f32> {
    let coverage = grid_coverage(local);
    let facing = dot(world, normalize(view.eye.xyz)) / max(length(world), 1e-6);
    let depth_cue = mix(1.0 - draw.grid.y, 1.0, smoothstep(-0.2, 0.2, facing));
    let through = select(1.0 / max(1.0 - draw.color.a, 0.1), 1.0, front);
    let alpha = min(draw.extra.a * coverage * depth_cue * through, 1.0);
    return over(vec4<f32>(draw.extra.rgb, alpha), surface);
}

// Lights a surface point: `color` (sRGB, straight alpha) with the draw's
// specular and rim strengths.
fn shade(color: vec4<f32>, world: vec3<f32>, normal: vec3<f32>, front: bool) -> vec4<f32> {
    let base = linear_from_srgb(color.rgb);
    var n = normalize(normal);
    if !front {
        n = -n;
    }
    let l = normalize(view.light.xyz);
    let v = normalize(view.eye.xyz - world);
    let h = normalize(l + v);
    let hemi = 0.5 + 0.5 * n.z;
    let ambient = mix(0.28, 0.42, hemi);
    let diffuse = 0.62 * max(dot(n, l), 0.0);
    // (n·h)^48 by repeated squaring.
    let s1 = max(dot(n, h), 0.0);
    let s4 = (s1 * s1) * (s1 * s1);
    let s16 = (s4 * s4) * (s4 * s4);
    let specular = draw.params.x * s16 * s16 * s16;
    let lit = base * (ambient + diffuse) + vec3<f32>(specular);
    let grazing = 1.0 - abs(dot(n, v));
    let rim = grazing * grazing * grazing;
    let alpha = clamp(color.a * (1.0 + draw.params.y * rim), 0.0, 1.0);
    return vec4<f32>(srgb_from_linear(lit), alpha);
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    if draw.params.z > 0.5 {
        return vec4<f32>(draw.color.rgb, draw.color.a);
    }
    let surface = shade(draw.color, in.world, in.normal, front);
    if draw.grid.x > 0.0 {
        return with_grid(surface, in.local, in.world, front);
    }
    return surface;
}

// The fate map: the same lighting, the colour read per fragment from the
// fate grid (render::FateTexture: r the fate code / 255, g the settling-time
// brightness; rows in θ from the +z pole, columns in φ from φ = 0, each
// texel a cell centre). At a fragment's (θ, φ) the four nearest cell centres
// give each fate a bilinear weight W; the fragment takes the heaviest fate
// P, and the boundary with the next heaviest S is where W_P = W_S. The
// distance to it in pixels is (W_P − W_S) over the screen gradient of
// W_P − W_S (by the chain rule through θ and φ, as the grid's lines), so the
// boundary is a smooth curve through the cells, anti-aliased over one pixel,
// however large a cell is on screen.
@group(2) @binding(0) var fates: texture_2d<f32>;

struct SurfaceOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(3) local: vec3<f32>,
};

@vertex
fn vs_surface(in: VertexIn) -> SurfaceOut {
    var out: SurfaceOut;
    let world = draw.model * vec4<f32>(in.position, 1.0);
    out.world = world.xyz;
    out.normal = (draw.normal * vec4<f32>(in.normal, 0.0)).xyz;
    out.clip = view.view_proj * world;
    out.local = in.position;
    return out;
}

// The fate grid's texel at row `i` (clamped at the poles) and column `j`
// (wrapped in φ): (fate code, brightness, certified channel).
fn fate_texel(i: i32, j: i32, size: vec2<i32>) -> vec3<f32> {
    let row = clamp(i, 0, size.y - 1);
    let col = ((j % size.x) + size.x) % size.x;
    let t = textureLoad(fates, vec2<i32>(col, row), 0);
    let certified = (round(t.b * 255.0) * 256.0 + round(t.a * 255.0)) / 65535.0;
    return vec3<f32>(round(t.r * 255.0), t.g, certified);
}

// Theorem 3.4's certified neighbourhoods (cloud::certified): the 16-bit
// value in blue (high byte) and alpha, interpolated bilinearly, crosses ½
// only on their boundaries, drawn as a
// warm white line about 2 px wide, anti-aliased like the fate boundary, and
// their inside lightened a little.
fn with_certified(rgb: vec3<f32>, m: vec4<f32>, fx: f32, fy: f32, du: vec2<f32>, dv: vec2<f32>) -> vec3<f32> {
    let value = mix(mix(m.x, m.y, fx), mix(m.z, m.w, fx), fy);
    let gu = mix(m.y - m.x, m.w - m.z, fy);
    let gv = mix(m.z - m.x, m.w - m.y, fx);
    let screen = vec2<f32>(gu * du.x + gv * dv.x, gu * du.y + gv * dv.y);
    let px = (value - 0.5) / max(length(screen), 1e-9);
    let line = clamp(1.5 - abs(px), 0.0, 1.0);
    let inside = select(0.0, 0.12, px > 0.0);
    let lit = mix(rgb, vec3<f32>(1.0), inside);
    return mix(lit, vec3<f32>(1.0, 0.96, 0.82), line);
}

// The fate map's sRGB colour at model-space point `p`. Called in uniform
// control flow (derivatives).
fn fate_map_rgb(p: vec3<f32>) -> vec3<f32> {
    let size = vec2<i32>(textureDimensions(fates));
    let a = angles(p);
    // Grid coordinates with cell centres at whole numbers, and their
    // screen gradients.
    let u = a.phi / (2.0 * PI) * f32(size.x) - 0.5;
    let v = a.theta / PI * f32(size.y) - 0.5;
    let du = a.dphi * (f32(size.x) / (2.0 * PI));
    let dv = a.dtheta * (f32(size.y) / PI);
    let j0 = i32(floor(u));
    let i0 = i32(floor(v));
    let fx = u - floor(u);
    let fy = v - floor(v);
    let t00 = fate_texel(i0, j0, size);
    let t01 = fate_texel(i0, j0 + 1, size);
    let t10 = fate_texel(i0 + 1, j0, size);
    let t11 = fate_texel(i0 + 1, j0 + 1, size);
    // Function-scope `var`s: every backend indexes those at run time.
    var code = array<f32, 4>(t00.x, t01.x, t10.x, t11.x);
    var light = array<f32, 4>(t00.y, t01.y, t10.y, t11.y);
    // Each corner's weight and its derivatives along u (fx) and v (fy).
    var w = array<f32, 4>((1.0 - fx) * (1.0 - fy), fx * (1.0 - fy), (1.0 - fx) * fy, fx * fy);
    var wu = array<f32, 4>(-(1.0 - fy), 1.0 - fy, -fy, fy);
    var wv = array<f32, 4>(-(1.0 - fx), -fx, 1.0 - fx, fx);
    // Per corner: the total weight of its fate, that weight's gradient in
    // (u, v), and the brightness of its fate's corners.
    var weight = array<f32, 4>();
    var grad = array<vec2<f32>, 4>();
    var bright = array<f32, 4>();
    for (var k = 0; k < 4; k++) {
        var total = 0.0;
        var g = vec2<f32>(0.0);
        var b = 0.0;
        for (var m = 0; m < 4; m++) {
            if code[m] == code[k] {
                total += w[m];
                g += vec2<f32>(wu[m], wv[m]);
                b += w[m] * light[m];
            }
        }
        weight[k] = total;
        grad[k] = g;
        bright[k] = b / max(total, 1e-6);
    }
    var first = 0;
    for (var k = 1; k < 4; k++) {
        if weight[k] > weight[first] {
            first = k;
        }
    }
    var second = -1;
    for (var k = 0; k < 4; k++) {
        if code[k] != code[first] && (second < 0 || weight[k] > weight[second]) {
            second = k;
        }
    }
    // The certified channel is 0 far from every neighbourhood.
    let m = vec4<f32>(t00.z, t01.z, t10.z, t11.z);
    let outlined = max(max(m.x, m.y), max(m.z, m.w)) > 0.0;
    let colour = fate_color(u32(code[first])) * bright[first];
    if second < 0 {
        if outlined {
            return with_certified(colour, m, fx, fy, du, dv);
        }
        return colour;
    }
    let d = weight[first] - weight[second];
    let g = grad[first] - grad[second];
    // d's screen gradient: along screen x, g·(∂u/∂x, ∂v/∂x); along y likewise.
    let screen = vec2<f32>(g.x * du.x + g.y * dv.x, g.x * du.y + g.y * dv.y);
    let px = d / max(length(screen), 1e-9);
    let coverage = clamp(0.5 + px, 0.0, 1.0);
    let other = fate_color(u32(code[second])) * bright[second];
    let mixed = mix(other, colour, coverage);
    if outlined {
        return with_certified(mixed, m, fx, fy, du, dv);
    }
    return mixed;
}

// Where the fragment's camera ray meets the unit sphere (the ellipsoid in
// its model space): the entry point on a front face, the exit on a back
// face. The rasterised point `local` lies on a flat triangle inside the
// sphere, and near the silhouette a grazing ray meets that chord far along
// the surface from where it meets the level — by several pixels of a fine
// map, the map then showing the fates of points the pixel does not see.
// The eye in model space is inverse(model) · eye, inverse(model) being
// the transpose of `draw.normal`. Written from the ray's point nearest the
// origin, q = e − (e·d) d, so nothing large cancels in f32.
fn on_sphere(local: vec3<f32>, front: bool) -> vec3<f32> {
    let eye = (transpose(draw.normal) * vec4<f32>(view.eye.xyz, 1.0)).xyz;
    let d = normalize(local - eye);
    let q = eye - dot(eye, d) * d;
    let half_chord = sqrt(max(1.0 - dot(q, q), 0.0));
    return select(q + half_chord * d, q - half_chord * d, front);
}

@fragment
fn fs_surface(in: SurfaceOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    // draw.params.w = 1: the mesh stands for the unit sphere (the energy
    // ellipsoid), so the map is read where the ray meets it; 0: the mesh is
    // the surface itself (a typed system's level).
    let p = select(in.local, on_sphere(in.local, front), draw.params.w > 0.5);
    let rgb = fate_map_rgb(p);
    let surface = shade(vec4<f32>(rgb, 1.0), in.world, in.normal, front);
    if draw.grid.x > 0.0 {
        return with_grid(surface, p, in.world, front);
    }
    return surface;
}
