// The cloud's compute rasteriser (`render::splat`). One invocation per
// particle:
//
// - finds the pixels its disc covers in the view and keeps, in each, the key
//   of the nearest particle with an atomic max — nearness in the top bits,
//   the particle's index + 1 in the low ones (common.wgsl's SPLAT_*) — in
//   two layers: discs that cover the pixel whole (its centre within the
//   radius) and discs whose anti-aliased edge covers it;
// - writes its record — centre and colour (common.wgsl's
//   splat_records_start; the depth comes from the key's level) — so that
//   the composite reads a few words a pixel rather than placing and
//   colouring the particle again (which had made the composite 4× slower on
//   lavapipe);
// - lists each 16×16 tile of the view it touches, once, counting the tiles
//   into the instance count of the composite's indirect draw.
//
// The composite (sprites.wgsl, vs_splat/fs_splat) draws one quad per listed
// tile and shades each covered pixel: the nearest edge, where it is in front,
// blended over the nearest whole disc, so that in a dense cloud edges fall
// on the discs behind them, as in front-to-back compositing, not on the
// scene; depth-tested against the scene, and writing depth.
//
// On a CPU rasteriser (lavapipe) this replaces a triangle per particle, whose
// vertex and set-up work runs on one thread, by compute work on every core,
// and the tiles keep the composite's per-pixel work to where particles are;
// on a discrete GPU it is how large point clouds are drawn anyway.
//
// draw.params.x is the disc's diameter in pixels, draw.extra.x the particle
// count. With P the view's pixels and T its tiles (⌈w/16⌉·⌈h/16⌉): `keys`
// holds 2P words, the whole discs' layer then the edges', row-major; `tiles`
// holds the indirect draw's arguments (vertex count, instance count, first
// vertex, first instance), T flags, the list of up to T tiles, and 2 words a
// particle (one buffer: a device may allow only four storage buffers a
// stage). `keys`, the arguments and the flags are cleared to 0 before the
// dispatch.

@group(2) @binding(0) var<storage, read> particles: array<vec4<f32>>;
@group(2) @binding(1) var<storage, read> starts: array<vec4<f32>>;
@group(2) @binding(2) var<storage, read_write> keys: array<atomic<u32>>;
@group(2) @binding(3) var<storage, read_write> tiles: array<atomic<u32>>;

@compute @workgroup_size(64)
fn cs_splat(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i == 0u {
        atomicStore(&tiles[0], 6u);
    }
    if i >= u32(draw.extra.x) {
        return;
    }
    let particle = particles[i];
    let x = particle.xyz;
    let clip = particle_clip(x);
    // Behind the camera or outside the depth range: the rasteriser would clip it.
    if clip.w <= 0.0 || clip.z < 0.0 || clip.z > clip.w {
        return;
    }
    let center = clip_to_pixel(clip);
    let reach = 0.5 * draw.params.x + 0.5;
    let size = vec2<i32>(view.viewport.xy);
    let lo = max(vec2<i32>(floor(center - vec2<f32>(reach))), vec2<i32>(0));
    let hi = min(vec2<i32>(ceil(center + vec2<f32>(reach))), size - vec2<i32>(1));
    if any(lo > hi) {
        return;
    }
    let key = (splat_level(clip.z / clip.w) << SPLAT_INDEX_BITS) | (i + 1u);
    // A pixel whose centre lies within the radius is covered whole (its key
    // goes to the first layer), one further out by the anti-aliased edge
    // (the second layer, `pixels` further on).
    let radius = reach - 0.5;
    let pixels = u32(size.x * size.y);
    let record = splat_records_start() + 2u * i;
    atomicStore(&tiles[record], splat_pack_center(center));
    atomicStore(&tiles[record + 1u], pack4x8unorm(vec4<f32>(sprite_rgb(particle, starts[i]), draw.color.a)));
    for (var py = lo.y; py <= hi.y; py++) {
        // The row's pixels whose centres lie inside the disc: |dx| < half.
        let dy = f32(py) + 0.5 - center.y;
        let half = sqrt(max(reach * reach - dy * dy, 0.0));
        let first = max(i32(floor(center.x - half - 0.5)) + 1, lo.x);
        let last = min(i32(ceil(center.x + half - 0.5)) - 1, hi.x);
        for (var px = first; px <= last; px++) {
            let dx = f32(px) + 0.5 - center.x;
            let edge = dx * dx + dy * dy >= radius * radius;
            let at = u32(py * size.x + px) + select(0u, pixels, edge);
            // No plain read first to skip the atomic where a nearer disc
            // holds the pixel: on lavapipe that made the frames slower
            // (measured 0.5–1 ms with 10⁴ particles).
            atomicMax(&keys[at], key);
        }
    }
    let tiles_x = i32(splat_tiles_x());
    let count = splat_tile_count();
    let tlo = lo / SPLAT_TILE;
    let thi = hi / SPLAT_TILE;
    for (var ty = tlo.y; ty <= thi.y; ty++) {
        for (var tx = tlo.x; tx <= thi.x; tx++) {
            let t = u32(ty * tiles_x + tx);
            let flag = 4u + t;
            if atomicLoad(&tiles[flag]) == 0u && atomicExchange(&tiles[flag], 1u) == 0u {
                atomicStore(&tiles[4u + count + atomicAdd(&tiles[1], 1u)], t);
            }
        }
    }
}
