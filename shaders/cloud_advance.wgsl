// The GPU path of the cloud: every invocation advances one particle in f32
// by fixed RK4 steps of the dissipated rigid body
//
//   ẋ = x × ω + g(C₀)·(ω(ω·x) − |ω|²x),   ω = x/I,   g = k·a + k·b·C₀,
//
// the same field as the core's ensemble (k·φ′(C₀) = k·(a + b·C₀)). After
// every step, if `gain.w` is 1, the particle is put back on its energy level
// by x ← x·√(h/H(x)) (H is quadratic and homogeneous, so this is exact up to
// f32 rounding). After every sample (`counts.y` steps, SAMPLE_DT of time) a
// particle that has not settled is tested like the core's fate::Settler: the
// critical sphere |C₀ − c*| ≤ tol·c*, then the six axis ends
// |x − x_end| ≤ tol·|x_end|. Its first settled sample writes its fate code
// into w and the time into `settle`, and counts it in `stats`: [0, 8) per
// fate code, [8, 264) a histogram of t_settle with bin ⌊16·log₂(1 + t)⌋, from
// which the host reads the median. No other host read-back is needed: the
// render pass draws the same buffer as vertices.

struct Params {
    // 1/I₁, 1/I₂, 1/I₃, dt.
    inv: vec4<f32>,
    // k·a, k·b, h, rescale (1) or not (0).
    gain: vec4<f32>,
    // √(2Iⱼh) for j = 1, 2, 3; c* (≤ 0: no critical sphere on this level).
    ends: vec4<f32>,
    // Time at the start of this dispatch, SAMPLE_DT, the settle tolerance,
    // dissipative (1) or not (0).
    time: vec4<f32>,
    // Samples in this dispatch, steps per sample, particles, unused.
    counts: vec4<u32>,
};

@group(0) @binding(0) var<storage, read> p: Params;
@group(0) @binding(1) var<storage, read_write> particles: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> settle: array<f32>;
@group(0) @binding(3) var<storage, read_write> stats: array<atomic<u32>, 264>;

// The parameters come in as an argument, read from storage once per
// invocation: on lavapipe a storage read is a masked per-lane load that
// LLVM cannot move out of a loop, and reading `p` in every field evaluation
// made the advance 3× slower (`casimir fate --device gpu`, 2.2×10⁷ against
// 7×10⁷ particle-steps/s; tests/shaders.rs fails on a loop that reads it).
fn field(q: Params, x: vec3<f32>) -> vec3<f32> {
    let w = x * q.inv.xyz;
    let g = q.gain.x + q.gain.y * 0.5 * dot(x, x);
    return cross(x, w) + g * (w * dot(w, x) - dot(w, w) * x);
}

fn energy(q: Params, x: vec3<f32>) -> f32 {
    return 0.5 * dot(x, x * q.inv.xyz);
}

// The fate code x has settled at, or 0.
fn settled(q: Params, x: vec3<f32>) -> u32 {
    let tol = q.time.z;
    let c_star = q.ends.w;
    if c_star > 0.0 && abs(0.5 * dot(x, x) - c_star) <= tol * c_star {
        return 7u;
    }
    for (var j = 0u; j < 3u; j = j + 1u) {
        let m = q.ends[j];
        var e = vec3<f32>(0.0);
        e[j] = m;
        if length(x - e) <= tol * m {
            return 1u + 2u * j;
        }
        if length(x + e) <= tol * m {
            return 2u + 2u * j;
        }
    }
    return 0u;
}

@compute @workgroup_size(64)
fn cs_advance(@builtin(global_invocation_id) id: vec3<u32>) {
    let q = p;
    let i = id.x;
    if i >= q.counts.z {
        return;
    }
    var x = particles[i].xyz;
    var code = u32(max(particles[i].w, 0.0) + 0.5);
    let dt = q.inv.w;
    let h = q.gain.z;
    for (var s = 0u; s < q.counts.x; s = s + 1u) {
        for (var k = 0u; k < q.counts.y; k = k + 1u) {
            let k1 = field(q, x);
            let k2 = field(q, x + 0.5 * dt * k1);
            let k3 = field(q, x + 0.5 * dt * k2);
            let k4 = field(q, x + dt * k3);
            x = x + (dt / 6.0) * (k1 + 2.0 * (k2 + k3) + k4);
            if q.gain.w > 0.5 {
                let e = energy(q, x);
                if e > 0.0 {
                    x = x * sqrt(h / e);
                }
            }
        }
        if code == 0u && q.time.w > 0.5 {
            code = settled(q, x);
            if code != 0u {
                let t = q.time.x + f32(s + 1u) * q.time.y;
                settle[i] = t;
                atomicAdd(&stats[code], 1u);
                let bin = min(u32(16.0 * log2(1.0 + t)), 255u);
                atomicAdd(&stats[8u + bin], 1u);
            }
        }
    }
    particles[i] = vec4<f32>(x, f32(code));
}
