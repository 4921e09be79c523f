// The GPU path of a system on ℝⁿ's cloud and `casimir fate --device gpu`:
// every invocation advances one particle of ẋ = Π∇H − k‖∇H‖²P∇C (P the
// projector off span{∇H, ∇Kⱼ}, the kept Casimirs) in f32 by fixed RK4 steps,
// the core's PoissonSystem field. The shader is put together at run time
// (src/render/kernels/rn_kernel.rs): shaders/jets.wgsl, shaders/rn_jets.wgsl,
// then the system's formulas and
//
//   fn field(k: f32, x: mat3x3<f32>) -> mat3x3<f32>
//   fn onto_level(x: mat3x3<f32>, h: f32, kept: vec4<f32>) -> mat3x3<f32>
//
// generated there, then this file. A state is a mat3x3 (coordinates 1–9 in
// its columns), kept as three vec4s after the particles' own: particle i's
// at particles[n + 3i …], n the particle count (four storage buffers is what
// GL devices bind); `particles[i]` holds the three shown coordinates and the
// fate code, for the sprite shader. After every step the
// particle is put back on its level by onto_level (one Newton minimum-norm
// step). After every sample (`counts.y` steps, SAMPLE_DT of time) a particle
// that has not settled is tested like the core's RnCloud: within its
// tolerance of target j gives code j + 1; otherwise, where it moved less
// than `level.z`·(1 + |x|) in each of `level.w` samples in a row, code 7
// (at rest away from every target, timed from the first of them: provisional,
// a particle with code 7 is still tested and takes a target's code if it
// reaches one), which the CPU names afterwards (RnCloud::adopt); the run of such samples is
// kept in `settle` as −1 − count while unsettled. A state past `level.y`
// (10⁶·view) in any coordinate, or not finite, stops where it was and stays
// unsettled. The statistics are those of cloud_advance.wgsl: [0, 8) per fate
// code, [8, 264) a histogram of t_settle.

struct Target {
    x: mat3x3<f32>,
    // Tolerance, unused ×3.
    tol: vec4<f32>,
};

struct Params {
    // Unused ×3, dt.
    step: vec4<f32>,
    // k, unused, h, put back on the level (1) or not (0).
    gain: vec4<f32>,
    // The view's size |x0|, the bound on |xᵢ|, the rest tolerance, samples
    // at rest the code 7 needs.
    level: vec4<f32>,
    // Time at the start of this dispatch, SAMPLE_DT, unused, dissipative (1)
    // or not (0).
    time: vec4<f32>,
    // Samples in this dispatch, steps per sample, particles, targets.
    counts: vec4<u32>,
    // The kept Casimirs' values k₁ … k₄.
    kept: vec4<f32>,
    // The coordinates (0-based; ≥ 9: none, drawn as 0) particles[i].xyz
    // shows, unused.
    shown: vec4<u32>,
    targets: array<Target, 6>,
};

@group(0) @binding(0) var<storage, read> p: Params;
@group(0) @binding(1) var<storage, read_write> particles: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> settle: array<f32>;
@group(0) @binding(3) var<storage, read_write> stats: array<atomic<u32>, 264>;

fn inside(x: mat3x3<f32>, bound: f32) -> bool {
    // False for a NaN too: every comparison with NaN is.
    let b = vec3<f32>(bound);
    return all(abs(x[0]) <= b) && all(abs(x[1]) <= b) && all(abs(x[2]) <= b);
}

// The targets, copied out of storage once per invocation (a storage read in
// a loop is a masked per-lane load on lavapipe; tests/shaders.rs).
alias Targets = array<Target, 6>;

// The code of the target x is at (1 + its index), or 0.
fn on_target(x: mat3x3<f32>, n: u32, all: Targets) -> u32 {
    var targets = all;
    for (var j = 0u; j < n; j = j + 1u) {
        let d = x - targets[j].x;
        if sqrt(m_dot(d, d)) <= targets[j].tol.x {
            return j + 1u;
        }
    }
    return 0u;
}

fn load_state(i: u32, n: u32) -> mat3x3<f32> {
    let b = n + 3u * i;
    return mat3x3<f32>(particles[b].xyz, particles[b + 1u].xyz, particles[b + 2u].xyz);
}

fn store_state(i: u32, n: u32, x: mat3x3<f32>) {
    let b = n + 3u * i;
    particles[b] = vec4<f32>(x[0], 0.0);
    particles[b + 1u] = vec4<f32>(x[1], 0.0);
    particles[b + 2u] = vec4<f32>(x[2], 0.0);
}

// Coordinate i of x, or 0 for an axis that is no coordinate (i ≥ 9).
fn coordinate(x: mat3x3<f32>, i: u32) -> f32 {
    if i >= 9u {
        return 0.0;
    }
    return x[i / 3u][i % 3u];
}

@compute @workgroup_size(64)
fn cs_advance(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    let samples = p.counts.x;
    let steps = p.counts.y;
    let n_targets = min(p.counts.w, 6u);
    if i >= p.counts.z {
        return;
    }
    let dt = p.step.w;
    let k = p.gain.x;
    let h = p.gain.z;
    let rescale = p.gain.w > 0.5;
    let bound = p.level.y;
    let rest_tol = p.level.z;
    let needed = u32(p.level.w + 0.5);
    let t0 = p.time.x;
    let sample_dt = p.time.y;
    let dissipative = p.time.w > 0.5;
    let kept = p.kept;
    let targets = p.targets;
    let count = p.counts.z;
    var x = load_state(i, count);
    var code = u32(max(particles[i].w, 0.0) + 0.5);
    var resting = 0u;
    if code == 0u {
        resting = u32(max(-settle[i] - 1.0, 0.0) + 0.5);
    }
    var stopped = !inside(x, bound);
    for (var s = 0u; s < samples; s = s + 1u) {
        let before = x;
        for (var m = 0u; m < steps; m = m + 1u) {
            if stopped {
                break;
            }
            let k1 = field(k, x);
            let k2 = field(k, x + k1 * (0.5 * dt));
            let k3 = field(k, x + k2 * (0.5 * dt));
            let k4 = field(k, x + k3 * dt);
            var next = x + (k1 + (k2 + k3) * 2.0 + k4) * (dt / 6.0);
            if rescale {
                next = onto_level(next, h, kept);
            }
            if inside(next, bound) {
                x = next;
            } else {
                stopped = true;
            }
        }
        // Code 7 is provisional: a particle at rest away from every target
        // is still tested, and takes a target's code (and the time it came
        // within its tolerance) if it reaches one later.
        if (code == 0u || code == 7u) && dissipative && !stopped {
            let t = t0 + f32(s + 1u) * sample_dt;
            var when = t;
            let was = code;
            var next = on_target(x, n_targets, targets);
            if next == 0u && code == 0u && needed > 0u {
                let moved = x - before;
                if sqrt(m_dot(moved, moved)) <= rest_tol * (1.0 + sqrt(m_dot(x, x))) {
                    resting = resting + 1u;
                    if resting >= needed {
                        next = 7u;
                        when = t - f32(resting - 1u) * sample_dt;
                    }
                } else {
                    resting = 0u;
                }
            }
            if next != 0u && next != was {
                if was == 7u {
                    atomicSub(&stats[7u], 1u);
                    let old = min(u32(16.0 * log2(1.0 + settle[i])), 255u);
                    atomicSub(&stats[8u + old], 1u);
                }
                code = next;
                settle[i] = when;
                atomicAdd(&stats[code], 1u);
                let bin = min(u32(16.0 * log2(1.0 + when)), 255u);
                atomicAdd(&stats[8u + bin], 1u);
            }
        }
    }
    if code == 0u {
        settle[i] = -1.0 - f32(resting);
    }
    store_state(i, count, x);
    let shown = p.shown;
    particles[i] = vec4<f32>(
        coordinate(x, shown.x),
        coordinate(x, shown.y),
        coordinate(x, shown.z),
        f32(code),
    );
}
