// The GPU path of a typed system's cloud and fate map: every invocation
// advances one particle of ẋ = ∇K × ∇H + k·φ′(K)·G∇K in f32 by fixed RK4
// steps, G∇K = ∇H(∇H·∇K) − |∇H|²∇K, the same field as the core's
// CustomSystem. The shader is put together at run time
// (src/render/typed_kernel.rs): shaders/jets.wgsl, then the system's
// formulas compiled to WGSL (src/render/formula_wgsl.rs) as
//
//   fn h_jet(x: vec3<f32>) -> vec4<f32>     H and ∇H
//   fn k_jet(x: vec3<f32>) -> vec4<f32>     K and ∇K
//   fn phi_jet(c: f32) -> vec3<f32>         φ, φ′, φ″ at c
//
// then this file. After every step, if `gain.w` is 1, the particle is put
// back on its level by one Newton step along ∇H, x ← x − (H − h)∇H/|∇H|²
// (a typed H is not homogeneous, so the rigid body's radial rescale does not
// apply). After every sample (`counts.y` steps, SAMPLE_DT of time) a particle
// that has not settled is tested like the core's custom_fate::classify: the
// targets (|x − x_j| ≤ tol_j gives code j + 1), then, where `level.w` > 0,
// the cycle test (at least view/20 from every target, and K within 10⁻³|K|
// of a critical value of φ by the Newton step |φ′/φ″|) held for `level.w`
// samples in a row gives code 7, timed from the first of them; the run of
// such samples is kept in `settle` as −1 − count while unsettled. A state
// past `level.y` (10⁶·view) in any coordinate, or not finite, stops where it
// was and stays unsettled (the core's `none`). The statistics are those of
// cloud_advance.wgsl: [0, 8) per fate code, [8, 264) a histogram of t_settle.

struct Params {
    // Unused ×3, dt.
    step: vec4<f32>,
    // k, unused, h, rescale (1) or not (0).
    gain: vec4<f32>,
    // The view's half side, the bound on |xᵢ|, unused, samples a cycle
    // needs (0: no cycle test).
    level: vec4<f32>,
    // Time at the start of this dispatch, SAMPLE_DT, unused, dissipative (1)
    // or not (0).
    time: vec4<f32>,
    // Samples in this dispatch, steps per sample, particles, targets.
    counts: vec4<u32>,
    // Each target's position and tolerance.
    targets: array<vec4<f32>, 8>,
};

@group(0) @binding(0) var<storage, read> p: Params;
@group(0) @binding(1) var<storage, read_write> particles: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> settle: array<f32>;
@group(0) @binding(3) var<storage, read_write> stats: array<atomic<u32>, 264>;

fn field(k: f32, x: vec3<f32>) -> vec3<f32> {
    let gh = h_jet(x).yzw;
    let kj = k_jet(x);
    let gk = kj.yzw;
    let d = k * phi_jet(kj.x).y;
    return cross(gk, gh) + d * (gh * dot(gh, gk) - dot(gh, gh) * gk);
}

fn inside(x: vec3<f32>, bound: f32) -> bool {
    // False for a NaN too: every comparison with NaN is.
    return all(abs(x) <= vec3<f32>(bound));
}

// The targets, copied out of storage once per invocation (a storage read in
// a loop is a masked per-lane load on lavapipe; tests/shaders.rs).
alias Targets = array<vec4<f32>, 8>;

// The code of the target x is at (1 + its index), or 0.
fn on_target(x: vec3<f32>, n: u32, all: Targets) -> u32 {
    var targets = all;
    for (var j = 0u; j < n; j = j + 1u) {
        let t = targets[j];
        if length(x - t.xyz) <= t.w {
            return j + 1u;
        }
    }
    return 0u;
}

// At least view/20 from every target, and on a critical level of φ.
fn on_cycle(x: vec3<f32>, n: u32, view: f32, all: Targets) -> bool {
    var targets = all;
    for (var j = 0u; j < n; j = j + 1u) {
        if length(x - targets[j].xyz) < 0.05 * view {
            return false;
        }
    }
    let k = k_jet(x).x;
    let f = phi_jet(k);
    return f.z != 0.0 && abs(f.y / f.z) <= 1e-3 * max(abs(k), 1e-37);
}

@compute @workgroup_size(64)
fn cs_advance(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    let samples = p.counts.x;
    let steps = p.counts.y;
    let n_targets = min(p.counts.w, 8u);
    if i >= p.counts.z {
        return;
    }
    let dt = p.step.w;
    let k = p.gain.x;
    let h = p.gain.z;
    let rescale = p.gain.w > 0.5;
    let view = p.level.x;
    let bound = p.level.y;
    let needed = u32(p.level.w + 0.5);
    let t0 = p.time.x;
    let sample_dt = p.time.y;
    let dissipative = p.time.w > 0.5;
    let targets = p.targets;
    var x = particles[i].xyz;
    var code = u32(max(particles[i].w, 0.0) + 0.5);
    var aligned = 0u;
    if code == 0u {
        aligned = u32(max(-settle[i] - 1.0, 0.0) + 0.5);
    }
    var stopped = !inside(x, bound);
    for (var s = 0u; s < samples; s = s + 1u) {
        for (var m = 0u; m < steps; m = m + 1u) {
            if stopped {
                break;
            }
            let k1 = field(k, x);
            let k2 = field(k, x + 0.5 * dt * k1);
            let k3 = field(k, x + 0.5 * dt * k2);
            let k4 = field(k, x + dt * k3);
            var next = x + (dt / 6.0) * (k1 + 2.0 * (k2 + k3) + k4);
            if rescale {
                let e = h_jet(next);
                let g2 = dot(e.yzw, e.yzw);
                if g2 > 0.0 {
                    next = next - ((e.x - h) / g2) * e.yzw;
                }
            }
            if inside(next, bound) {
                x = next;
            } else {
                stopped = true;
            }
        }
        if code == 0u && dissipative && !stopped {
            let t = t0 + f32(s + 1u) * sample_dt;
            var when = t;
            code = on_target(x, n_targets, targets);
            if code == 0u && needed > 0u {
                if on_cycle(x, n_targets, view, targets) {
                    aligned = aligned + 1u;
                    if aligned >= needed {
                        code = 7u;
                        when = t - f32(aligned - 1u) * sample_dt;
                    }
                } else {
                    aligned = 0u;
                }
            }
            if code != 0u {
                settle[i] = when;
                atomicAdd(&stats[code], 1u);
                let bin = min(u32(16.0 * log2(1.0 + when)), 255u);
                atomicAdd(&stats[8u + bin], 1u);
            }
        }
    }
    if code == 0u {
        settle[i] = -1.0 - f32(aligned);
    }
    particles[i] = vec4<f32>(x, f32(code));
}
