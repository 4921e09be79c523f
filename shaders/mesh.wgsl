// Lit meshes: the energy ellipsoid, the momentum sphere, markers, the body, arrows.
//
// The vertex shader applies the per-draw model matrix and its inverse transpose
// (ellipsoids are non-uniformly scaled spheres). The fragment shader shades in
// linear light: hemispheric ambient + Lambert + Blinn–Phong, plus a Fresnel-like
// rim term that makes translucent surfaces read as glass. Back faces are shaded
// with the flipped normal so the inside of a translucent surface is lit too.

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
    return out;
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
    return shade(draw.color, in.world, in.normal, front);
}

// The fate map: the same lighting with a colour per vertex (attribute 2).
struct SurfaceOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
};

@vertex
fn vs_surface(in: VertexIn, @location(2) color: vec4<f32>) -> SurfaceOut {
    var out: SurfaceOut;
    let world = draw.model * vec4<f32>(in.position, 1.0);
    out.world = world.xyz;
    out.normal = (draw.normal * vec4<f32>(in.normal, 0.0)).xyz;
    out.clip = view.view_proj * world;
    out.color = color;
    return out;
}

@fragment
fn fs_surface(in: SurfaceOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    return shade(in.color, in.world, in.normal, front);
}
