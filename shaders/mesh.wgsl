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
fn grid_coverage(p: vec3<f32>) -> f32 {
    let dx = dpdx(p);
    let dy = dpdy(p);
    let r2 = max(p.x * p.x + p.y * p.y, 1e-12);
    let r = sqrt(r2);
    let rho2 = r2 + p.z * p.z;
    // dr = (x dx + y dy) / r; dθ = (z dr − r dz) / ρ²; dφ = (x dy − y dx) / r².
    let dr = vec2<f32>(p.x * dx.x + p.y * dx.y, p.x * dy.x + p.y * dy.y) / r;
    let dtheta = (p.z * dr - r * vec2<f32>(dx.z, dy.z)) / rho2;
    let dphi = vec2<f32>(p.x * dx.y - p.y * dx.x, p.x * dy.y - p.y * dy.x) / r2;
    let lat = atan2(r, p.z) * (draw.grid.z / PI);
    let lat_k = round(lat);
    let lat_px = abs(lat - lat_k) / max(length(dtheta) * (draw.grid.z / PI), 1e-9);
    let on_pole = lat_k < 0.5 || lat_k > draw.grid.z - 0.5;
    let lon = atan2(p.y, p.x) * (draw.grid.w / PI);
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

// The fate map: the same lighting with a colour per vertex (attribute 2).
struct SurfaceOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
    @location(3) local: vec3<f32>,
};

@vertex
fn vs_surface(in: VertexIn, @location(2) color: vec4<f32>) -> SurfaceOut {
    var out: SurfaceOut;
    let world = draw.model * vec4<f32>(in.position, 1.0);
    out.world = world.xyz;
    out.normal = (draw.normal * vec4<f32>(in.normal, 0.0)).xyz;
    out.clip = view.view_proj * world;
    out.color = color;
    out.local = in.position;
    return out;
}

@fragment
fn fs_surface(in: SurfaceOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let surface = shade(in.color, in.world, in.normal, front);
    if draw.grid.x > 0.0 {
        return with_grid(surface, in.local, in.world, front);
    }
    return surface;
}
