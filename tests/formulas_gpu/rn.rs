//! Systems on ℝⁿ on the GPU: the kernel's generated `field` and
//! `onto_level` (`casimir::render::rn_kernel`) evaluated by a compute shader
//! against the core's f64 field at points of every preset's level, and the
//! fates of a slice's cells on the GPU against the CPU's (DOP853), as
//! `casimir fate --grid --device gpu` computes them.
//!
//! They need an adapter that computes; `scripts/check.sh` runs them on Mesa's
//! lavapipe, hence `#[ignore]` for a plain `cargo test`.

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

use casimir::native::headless::{Gpu, gpu_rn_fates};
use casimir::render::rn_kernel::{STATE_FLOATS, functions, pack, unpack};
use casimir_core::poisson::PoissonSystem;
use casimir_core::poisson::presets::PoissonPreset;
use casimir_core::poisson_fate::poisson_starts;
use casimir_core::unified::fates::Starts;
use casimir_core::unified::{System, fates_followed};

fn gpu() -> Gpu {
    Gpu::new().expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)")
}

/// `call` (WGSL of the state `x`, a `mat3x3<f32>`, giving one) at each
/// state, on the GPU.
fn evaluate(gpu: &Gpu, system: &PoissonSystem, call: &str, states: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let source = format!(
        "{}\n@group(0) @binding(0) var<storage, read> points: array<mat3x3<f32>>;\n\
         @group(0) @binding(1) var<storage, read_write> out: array<mat3x3<f32>>;\n\
         @compute @workgroup_size(64) fn main(@builtin(global_invocation_id) id: vec3<u32>) {{\n\
         let i = id.x; if i >= arrayLength(&points) {{ return; }} let x = points[i]; out[i] = {call}; }}\n",
        functions(system).expect("has WGSL")
    );
    let packed: Vec<f32> = states.iter().flat_map(|x| pack(x)).collect();
    let data = super::dispatch(gpu, source, bytemuck::cast_slice(&packed), states.len());
    let floats: Vec<f32> = bytemuck::pod_collect_to_vec(&data);
    floats
        .chunks(STATE_FLOATS)
        .map(|m| unpack(m, system.dim()))
        .collect()
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|a| a * a).sum::<f64>().sqrt()
}

/// At points of each preset's level around x0, the GPU's field is the core's
/// to f32 rounding, and `onto_level` from a point pushed off the level
/// brings `H` and every kept `Kⱼ` back as Newton's step does (the error
/// squared, to f32's rounding).
#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn the_gpu_field_and_level_step_are_the_core_s() {
    let gpu = gpu();
    for p in &casimir_core::poisson::presets::POISSON_PRESETS {
        let system = p.spec().compile(1.0).expect("compiles");
        let points = poisson_starts(&system, p.x0, 64, 0.5);
        assert!(points.len() > 50, "{}", p.key);
        let got = evaluate(&gpu, &system, "field(1.0, x)", &points);
        for (x, g) in points.iter().zip(&got) {
            let want = system.field(x);
            let error = norm(&want.iter().zip(g).map(|(a, b)| a - b).collect::<Vec<_>>());
            let scale = norm(&want).max(1e-3 * norm(x));
            assert!(
                error <= 2e-4 * scale,
                "{}: at {x:?} the GPU's field {g:?}, the core's {want:?}",
                p.key
            );
        }
        // Off the level by 1 % of |x| along a fixed direction, then one step back.
        let (h, k) = (system.energy(p.x0), system.kept_values(p.x0));
        let pushed: Vec<Vec<f64>> = points
            .iter()
            .map(|x| {
                let r = 0.01 * norm(x);
                x.iter()
                    .enumerate()
                    .map(|(i, v)| v + r * (0.3 + 0.1 * i as f64))
                    .collect()
            })
            .collect();
        let kept: Vec<String> = (0..4)
            .map(|j| format!("{:e}", k.get(j).copied().unwrap_or(0.0) as f32))
            .collect();
        let call = format!(
            "onto_level(x, {:e}, vec4<f32>({}))",
            h as f32,
            kept.join(", ")
        );
        let back = evaluate(&gpu, &system, &call, &pushed);
        for (x, b) in pushed.iter().zip(&back) {
            let off = |y: &[f64]| {
                let mut r = vec![(system.energy(y) - h).abs() / (1.0 + h.abs())];
                for (a, b) in system.kept_values(y).iter().zip(&k) {
                    r.push((a - b).abs() / (1.0 + b.abs()));
                }
                r.into_iter().fold(0.0, f64::max)
            };
            // Newton's step: quadratic, to f32's rounding of H and K.
            assert!(
                off(b) <= 0.1 * off(x) && off(b) <= 4.0 * off(x) * off(x) + 1e-5,
                "{}: off the level by {:e} before the step, {:e} after",
                p.key,
                off(x),
                off(b)
            );
        }
    }
}

/// Every preset's slice through x0 along its first two variables, to
/// t = 600 (the heavy top 24 × 24 cells, the others 16 × 16): the GPU's
/// fates (f32 RK4 on the level) are the CPU's (DOP853 at rtol 1e-10) in at
/// least 99 % of the cells on the level. The heavy top's two Staude
/// rotations each hold a basin; the Lagrange top's steady rotations are a
/// circle of undecided points, named by their `C` as the CPU names them.
#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn every_preset_s_slice_has_the_same_fates_on_the_gpu() {
    let gpu = gpu();
    let follow = |s: &PoissonSystem,
                  x0: &[f64],
                  starts: &[Vec<f64>],
                  critical: &mut Vec<casimir_core::poisson::equilibria::Critical>,
                  t_max: f64| {
        gpu_rn_fates(&gpu, s, x0, starts, critical, t_max)
            .map(|(fates, _)| fates)
            .map_err(|e| e.to_string())
    };
    for p in &casimir_core::poisson::presets::POISSON_PRESETS {
        let spec = p.spec();
        let compiled = spec.compile(1.0).expect("compiles");
        let system = System::Poisson(std::sync::Arc::new(compiled), spec);
        let side = if p.key == "heavy-top" { 24 } else { 16 };
        let run = |follow: Option<casimir_core::unified::RnFollower<'_>>| {
            fates_followed(
                &system,
                p.x0,
                Starts::Grid(side, side),
                1.0,
                (0, 1),
                600.0,
                2,
                follow,
            )
            .expect("the slice's fates")
        };
        let cpu = run(None);
        let on_gpu = run(Some(&follow));
        let on_level: Vec<usize> = (0..cpu.len()).filter(|&i| cpu.labels[i] != "off").collect();
        assert!(
            on_level.len() > 100,
            "{}: {} cells on the level",
            p.key,
            on_level.len()
        );
        let same = on_level
            .iter()
            .filter(|&&i| cpu.labels[i] == on_gpu.labels[i])
            .count();
        let differing: Vec<String> = on_level
            .iter()
            .filter(|&&i| cpu.labels[i] != on_gpu.labels[i])
            .map(|&i| format!("cell {i}: CPU {}, GPU {}", cpu.labels[i], on_gpu.labels[i]))
            .take(10)
            .collect();
        assert!(
            same as f64 >= 0.99 * on_level.len() as f64,
            "{}: {same} of {} cells agree; the first that differ: {differing:?}",
            p.key,
            on_level.len()
        );
        let settled = on_level
            .iter()
            .filter(|&&i| on_gpu.labels[i] != "none")
            .count();
        assert!(
            settled * 2 > on_level.len(),
            "{}: {:?}",
            p.key,
            on_gpu.fractions()
        );
        if p.key == "heavy-top" {
            for label in ["eq1", "eq2"] {
                let n = on_gpu.labels.iter().filter(|l| *l == label).count();
                assert!(
                    n >= 10,
                    "{label} holds {n} cells on the GPU: {:?}",
                    on_gpu.fractions()
                );
            }
        }
    }
}

/// The kernel's particles show the coordinates asked for: the heavy top's
/// cloud drawn in (g1, g2, g3) sits on the unit sphere |Γ| = 1 (the kept
/// Casimir) after an advance, each particle's shown coordinates are those
/// of its state, and an axis that is no coordinate is drawn as 0.
#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn the_kernel_shows_the_coordinates_asked_for() {
    use casimir::render::cloud::{CloudSeed, GpuCloud};
    use casimir::render::rn_kernel::RnKernel;
    use casimir_core::rn_ensemble::RnCloud;
    let gpu = gpu();
    let p = PoissonPreset::named("heavy-top").expect("preset");
    let system = std::sync::Arc::new(p.spec().compile(1.0).expect("compiles"));
    let critical = system.critical_points(p.x0, &[]);
    let cloud = RnCloud::new(std::sync::Arc::clone(&system), p.x0, 0.3, 64, &critical);
    for (shown, sphere) in [
        ([Some(3), Some(4), Some(5)], true),
        ([Some(0), None, Some(2)], false),
    ] {
        let kernel = RnKernel::new(&system, p.x0, &cloud, shown).expect("a kernel");
        let seed = CloudSeed {
            id: 0,
            particles: vec![[0.0, 0.0, 0.0, 0.0]; cloud.len()],
            colors: std::sync::Arc::new(vec![[1.0; 4]; cloud.len()]),
            body: casimir_core::RigidBody::paper(),
            h: system.energy(p.x0),
            rescale: true,
            kernel: Some(std::sync::Arc::new(kernel)),
        };
        let gpu_cloud = GpuCloud::new(&gpu.device, &seed);
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        gpu_cloud.record_advance(&gpu.queue, &mut encoder, 0.0, 8);
        gpu.queue.submit(Some(encoder.finish()));
        let (particles, _) = gpu_cloud.read_back(&gpu.device, &gpu.queue).unwrap();
        let states = gpu_cloud
            .read_states(&gpu.device, &gpu.queue)
            .unwrap()
            .unwrap();
        for (i, q) in particles.iter().enumerate() {
            let x = unpack(&states[i * STATE_FLOATS..(i + 1) * STATE_FLOATS], 6);
            let want: Vec<f32> = shown
                .iter()
                .map(|k| k.map_or(0.0, |k| x[k] as f32))
                .collect();
            assert_eq!(
                &q[..3],
                &want[..],
                "particle {i}: {q:?} against its state {x:?}"
            );
            let r = q[..3].iter().map(|v| v * v).sum::<f32>().sqrt();
            assert_eq!(
                (r - 1.0).abs() < 1e-5,
                sphere,
                "particle {i}: |shown| = {r}"
            );
        }
    }
}

/// A weak dissipation (the heavy top at k = 0.02, 64 starts to t = 1500):
/// the GPU's settling times on the run's listed rotation are the CPU
/// cloud's (`RnCloud`, the same rule in f64: the first sample within the
/// target's tolerance) to within 2 time units (measured: within 0.25). The
/// starts that end on the other rotation, which the CPU cloud finds at rest
/// later and times from then, are left out.
#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn slow_settling_times_on_the_gpu_are_the_cpu_cloud_s() {
    use casimir_core::rn_ensemble::RnCloud;
    let gpu = gpu();
    let p = PoissonPreset::named("heavy-top").expect("preset");
    let system = std::sync::Arc::new(p.spec().compile(0.02).expect("compiles"));
    let mut critical = system.critical_points(p.x0, &[]);
    let starts = poisson_starts(&system, p.x0, 64, 0.5);
    let flat: Vec<f64> = starts.iter().flatten().copied().collect();
    let mut cpu = RnCloud::of_starts(std::sync::Arc::clone(&system), p.x0, flat, &critical);
    cpu.advance(6000);
    let (fates, _) = gpu_rn_fates(&gpu, &system, p.x0, &starts, &mut critical, 1500.0).unwrap();
    let (mut worst, mut compared) = (0.0f64, 0);
    for (i, f) in fates.iter().enumerate() {
        // Only those on a point of the run's list: the CPU cloud times a
        // point it finds at rest from when it finds it.
        let (Some(t), true) = (f.t_settle, cpu.fate[i] == 1) else {
            continue;
        };
        compared += 1;
        worst = worst.max((t - cpu.t_settle[i]).abs());
    }
    assert!(
        compared >= 10,
        "{compared} starts settled on the listed rotation"
    );
    assert!(worst <= 2.0, "settling times differ by up to {worst}");
}
