//! Every start's fate on the GPU, for `casimir fate --device gpu` and the
//! tests: the cloud's compute shader ([`crate::render::cloud::GpuCloud`];
//! a typed system's kernel compiled from its formulas) advanced in
//! dispatches the caller waits for ([`advance_until`]), each followed by a
//! read of the cloud's statistics, until every start has settled or `t_max`;
//! then the fates and settling times read back once.

use std::sync::Arc;

use anyhow::anyhow;

use super::flags::UsageError;
use super::gpu::Gpu;
/// The fate of every start on the GPU: the cloud's compute shader in f32
/// (RK4 with the H rescale after every step) until `t_max`, read back once.
/// The dispatches are cut so that none holds more than about 4·10⁸
/// particle-steps (a desktop GPU's watchdog allows a few seconds).
///
/// # Errors
/// The adapter runs no compute shaders, or the GPU failed.
pub fn gpu_fates(
    gpu: &Gpu,
    body: &casimir_core::RigidBody,
    starts: &[casimir_core::Vector<3>],
    t_max: f64,
) -> anyhow::Result<Vec<casimir_core::fate::Outcome>> {
    gpu_fates_timed(gpu, body, starts, t_max).map(|(outcomes, _)| outcomes)
}

/// [`gpu_fates`], and how far its dispatches went ([`Advanced`]: the rate
/// from the first submit to the last one's completion, no upload, pipeline
/// build or read-back; the time reached).
///
/// # Errors
/// As [`gpu_fates`].
pub fn gpu_fates_timed(
    gpu: &Gpu,
    body: &casimir_core::RigidBody,
    starts: &[casimir_core::Vector<3>],
    t_max: f64,
) -> anyhow::Result<(Vec<casimir_core::fate::Outcome>, Advanced)> {
    use crate::render::cloud::{CloudSeed, GpuCloud};
    require_compute(gpu)?;
    let seed = CloudSeed::new(0, body, starts, true);
    let m = casimir_core::cloud::steps_per_sample(body, seed.h);
    let cloud = GpuCloud::new(&gpu.device, &seed);
    let advanced = advance_until(gpu, &cloud, m, t_max)?;
    let (particles, settle) = cloud
        .read_back(&gpu.device, &gpu.queue)
        .map_err(|e| anyhow!(e))?;
    let outcomes = crate::render::fate_batch::outcomes_of(starts, &particles, &settle);
    Ok((outcomes, advanced))
}

/// Every start's fate on the level of the first (all on one level) on the GPU ([`crate::render::typed_kernel`]): the
/// system's formulas compiled to WGSL, every equilibrium of the level a
/// target in its listed order and the cycle test on, RK4 in f32 at the CPU
/// cloud's steps per sample, back on the level every step; with how far
/// its dispatches went ([`Advanced`]).
///
/// # Errors
/// No compute shaders on the adapter, formulas with no WGSL form, more
/// equilibria than the kernel tells apart, or a lost device.
pub fn gpu_typed_fates(
    gpu: &Gpu,
    system: &casimir_core::custom::CustomSystem,
    settler: &casimir_core::custom_fate::CustomSettler,
    points: &[[f64; 3]],
    t_max: f64,
) -> anyhow::Result<(Vec<casimir_core::custom_fate::CustomOutcome>, Advanced)> {
    use crate::render::cloud::{CloudSeed, GpuCloud, start_color};
    use crate::render::typed_kernel::{CYCLE_CODE, KernelLevel, TypedKernel};
    use casimir_core::custom_fate::{CustomFate, CustomOutcome, CustomSettler};
    require_compute(gpu)?;
    let h = points.first().map_or(0.0, |x| system.energy(x));
    let view = settler.view();
    let targets: Vec<([f64; 3], f64)> = settler.targets().collect();
    let places: Vec<[f64; 3]> = targets.iter().map(|t| t.0).collect();
    let m = casimir_core::custom_cloud::steps_per_sample(system, points, &places, view);
    let level = KernelLevel {
        h,
        targets: &targets,
        view,
        cycle_samples: CustomSettler::cycle_samples(),
        steps_per_sample: m,
        rescale: true,
    };
    let kernel = TypedKernel::new(system, &level)
        .map_err(|why| UsageError(format!("--device gpu: {why}; use --device cpu")))?;
    let seed = CloudSeed {
        id: 0,
        particles: points
            .iter()
            .map(|x| {
                let code = settler.equilibrium_at(x).map_or(0, |k| k + 1);
                [x[0] as f32, x[1] as f32, x[2] as f32, code as f32]
            })
            .collect(),
        colors: Arc::new(points.iter().map(start_color).collect()),
        body: casimir_core::RigidBody::paper(),
        h,
        rescale: true,
        kernel: Some(Arc::new(kernel)),
    };
    let cloud = GpuCloud::new(&gpu.device, &seed);
    let advanced = advance_until(gpu, &cloud, m, t_max)?;
    let (particles, settle) = cloud
        .read_back(&gpu.device, &gpu.queue)
        .map_err(|e| anyhow!(e))?;
    let outcomes = points
        .iter()
        .zip(particles.iter().zip(&settle))
        .map(|(x, (p, &t))| {
            let code = (p[3].max(0.0) + 0.5) as u32;
            let fate = match code {
                0 => CustomFate::Unsettled,
                CYCLE_CODE => CustomFate::Cycle,
                k => CustomFate::Equilibrium(k as usize - 1),
            };
            CustomOutcome {
                start: *x,
                fate,
                t_settle: if fate == CustomFate::Unsettled {
                    -1.0
                } else {
                    f64::from(t)
                },
            }
        })
        .collect();
    Ok((outcomes, advanced))
}

/// Every start's fate on ℝⁿ on the GPU ([`crate::render::rn_kernel`]): the
/// system's formulas and field compiled to WGSL, RK4 in f32 at the CPU
/// cloud's steps per sample, back on the level `{H = h, Kⱼ = kⱼ}` every
/// step, the level's asymptotically stable points at rest the targets; a
/// particle that comes to rest elsewhere is handed to Newton's method on the
/// CPU afterwards ([`casimir_core::rn_ensemble::RnCloud::adopt`]), which may
/// append points to `critical`. With how far its dispatches went.
///
/// # Errors
/// No compute shaders on the adapter, a system or formulas the kernel does not take, or a lost device.
pub fn gpu_rn_fates(
    gpu: &Gpu,
    system: &casimir_core::poisson::PoissonSystem,
    x0: &[f64],
    starts: &[Vec<f64>],
    critical: &mut Vec<casimir_core::poisson::equilibria::Critical>,
    t_max: f64,
) -> anyhow::Result<(Vec<casimir_core::poisson_fate::PoissonFate>, Advanced)> {
    use crate::render::cloud::{CloudSeed, GpuCloud, start_color};
    use crate::render::rn_kernel::{RnKernel, STATE_FLOATS, unpack};
    use casimir_core::rn_ensemble::RnCloud;
    require_compute(gpu)?;
    let n = system.dim();
    let flat: Vec<f64> = starts.iter().flatten().copied().collect();
    let mut cloud = RnCloud::of_starts(Arc::new(system.clone()), x0, flat, critical);
    let shown = [0, 1, 2].map(|i| (i < n).then_some(i));
    let kernel = RnKernel::new(system, x0, &cloud, shown)
        .map_err(|why| UsageError(format!("--device gpu: {why}; use --device cpu")))?;
    let m = cloud.steps_per_sample();
    let seed = CloudSeed {
        id: 0,
        particles: (0..cloud.len())
            .map(|i| {
                let x = cloud.particle(i);
                let s = shown.map(|k| k.map_or(0.0, |k| x[k] as f32));
                [s[0], s[1], s[2], cloud.fate[i] as f32]
            })
            .collect(),
        colors: Arc::new(
            (0..cloud.len())
                .map(|i| {
                    let x = cloud.particle(i);
                    start_color(&shown.map(|k| k.map_or(0.0, |k| x[k])))
                })
                .collect(),
        ),
        body: casimir_core::RigidBody::paper(),
        h: system.energy(x0),
        rescale: true,
        kernel: Some(Arc::new(kernel)),
    };
    let gpu_cloud = GpuCloud::new(&gpu.device, &seed);
    let advanced = advance_until(gpu, &gpu_cloud, m, t_max)?;
    let (particles, settle) = gpu_cloud
        .read_back(&gpu.device, &gpu.queue)
        .map_err(|e| anyhow!(e))?;
    let states = gpu_cloud
        .read_states(&gpu.device, &gpu.queue)
        .map_err(|e| anyhow!(e))?
        .unwrap_or_default();
    let x: Vec<f64> = states
        .chunks(STATE_FLOATS)
        .take(cloud.len())
        .flat_map(|m| unpack(m, n))
        .collect();
    let codes: Vec<u32> = particles
        .iter()
        .map(|p| (p[3].max(0.0) + 0.5) as u32)
        .collect();
    let t_settle: Vec<f64> = settle.iter().map(|&t| f64::from(t)).collect();
    let samples = (advanced.t / casimir_core::fate::SAMPLE_DT).round() as u64;
    cloud.adopt(x, &codes, &t_settle, samples);
    *critical = cloud.critical().to_vec();
    Ok((cloud.fates(), advanced))
}

/// `--device gpu` needs an adapter that computes: a usage error naming it
/// where it does not.
///
/// # Errors
/// The adapter runs no compute shaders.
pub fn require_compute(gpu: &Gpu) -> anyhow::Result<()> {
    if crate::render::cloud::supports_compute(&gpu.adapter, &gpu.device) {
        return Ok(());
    }
    Err(UsageError(format!(
        "--device gpu: {} runs no compute shaders; use --device cpu",
        gpu.describe()
    ))
    .into())
}

/// How far [`advance_until`] went: its rate in particle-steps per second
/// (over the steps it took) and the cloud time it reached.
#[derive(Clone, Copy, Debug)]
pub struct Advanced {
    /// Particle-steps per second of its dispatches.
    pub rate: f64,
    /// The cloud time reached: `t_max`, or earlier where every particle had
    /// settled.
    pub t: f64,
}

impl Advanced {
    /// The advance on `gpu` in words, for `casimir fate --device gpu`: the
    /// adapter, the rate, and "every start settled by t = …" or "followed
    /// to t = t_max".
    #[must_use]
    pub fn describe(&self, gpu: &Gpu, t_max: f64) -> String {
        let reached = if self.t < t_max - casimir_core::fate::SAMPLE_DT {
            format!("every start settled by t = {}", self.t)
        } else {
            format!("followed to t = {t_max}")
        };
        format!(
            "{} ({:.3e} particle-steps/s, {reached})",
            gpu.describe(),
            self.rate
        )
    }
}

/// Advances `cloud` (`m` steps a sample) to `t_max` in dispatches of at most
/// about 4·10⁸ particle-steps and 400 samples (t = 100), waiting for each,
/// and stops early once its
/// statistics say every particle has settled (a settled fate and settling
/// time never change, so the outcomes are those at `t_max`).
///
/// # Errors
/// The device was lost.
pub fn advance_until(
    gpu: &Gpu,
    cloud: &crate::render::cloud::GpuCloud,
    m: u32,
    t_max: f64,
) -> anyhow::Result<Advanced> {
    use casimir_core::fate::SAMPLE_DT;
    let n = u64::from(cloud.len().max(1));
    let samples = (t_max / SAMPLE_DT).floor() as u64;
    let m = u64::from(m.max(1));
    let per_dispatch = (4e8 as u64 / (n * m)).clamp(1, 400);
    let mut done = 0u64;
    let clock = std::time::Instant::now();
    while done < samples {
        let now = per_dispatch.min(samples - done);
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        cloud.record_advance(
            &gpu.queue,
            &mut encoder,
            done as f64 * SAMPLE_DT,
            now as u32,
        );
        done += now;
        cloud.record_stats_copy(&mut encoder, done as f64 * SAMPLE_DT);
        gpu.queue.submit(Some(encoder.finish()));
        cloud.map_stats();
        gpu.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| anyhow!("waiting for the GPU: {e}"))?;
        if cloud.all_settled() == Some(true) {
            break;
        }
    }
    Ok(Advanced {
        rate: (n * done * m) as f64 / clock.elapsed().as_secs_f64().max(1e-9),
        t: done as f64 * SAMPLE_DT,
    })
}
