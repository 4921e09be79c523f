//! The cloud on the GPU: particles in a storage buffer advanced by the WGSL
//! compute shader `shaders/cloud_advance.wgsl`, and drawn from the same
//! buffer (by the renderer's compute rasteriser, `render::splat`) with no per-frame
//! read-back.
//!
//! [`GpuCloud::new`] uploads a [`CloudSeed`]; [`GpuCloud::record_advance`]
//! records one compute pass into a caller's encoder (the renderer does it in
//! [`crate::render::Renderer::prepare`], before the render pass); the
//! statistics — counts per fate and a log histogram of settling times,
//! gathered with atomics in the shader — come back through a 1 KiB staging
//! buffer: [`GpuCloud::record_stats_copy`] after an advance,
//! [`GpuCloud::map_stats`] after the submit, [`GpuCloud::take_stats`] once the
//! map has resolved (a later frame; nothing waits). [`GpuCloud::read_back`]
//! is the blocking read of everything, for `casimir fate --device gpu` and the
//! tests.
//!
//! A seed with an [`AdvanceKernel`] runs that shader (a typed system's or a
//! system on ℝⁿ's, its formulas compiled to WGSL: `crate::render::kernels`)
//! instead of the rigid body's, with the same buffers and statistics (and,
//! on ℝⁿ, the particles' whole states after them in the particles' buffer). An advance of
//! many samples is recorded as several passes of at most
//! [`GpuCloud::samples_per_pass`] each ([`LOOP_BUDGET`]: lavapipe silently
//! ends a shader's loops after 65 535 iterations).

use std::sync::Arc;
use std::sync::atomic::{AtomicU8, Ordering};

use casimir_core::RigidBody;
use casimir_core::cloud::steps_per_sample;
use casimir_core::fate::{SAMPLE_DT, SETTLE_TOL, Settler, critical_casimir};
use wgpu::util::DeviceExt as _;

use super::kernels::AdvanceKernel;

/// The compute shader.
pub const ADVANCE_SHADER: &str = include_str!("../../shaders/cloud_advance.wgsl");
/// Slots in the statistics buffer: 8 fate counts and 256 histogram bins.
pub const STATS_LEN: usize = 264;
const WORKGROUP: u32 = 64;
/// Loop iterations one invocation of an advance may run: Mesa's
/// llvmpipe/lavapipe ends a shader's loops after 65 535 iterations in all,
/// silently (a dispatch of 4 000 samples of 64 steps stopped at sample 964,
/// with no error), so a long advance is split into passes that stay at half
/// of that ([`GpuCloud::samples_per_pass`]).
pub const LOOP_BUDGET: u32 = 32_768;
/// Loop iterations of one sample's settle test: the six axis ends and the
/// sphere, or a typed system's targets and its cycle test (8 each at most).
const SETTLE_LOOPS: u32 = 16;

/// Whether the adapter runs compute shaders (WebGL2 does not) and `device`
/// was created with limits that allow this one.
#[must_use]
pub fn supports_compute(adapter: &wgpu::Adapter, device: &wgpu::Device) -> bool {
    adapter
        .get_downlevel_capabilities()
        .flags
        .contains(wgpu::DownlevelFlags::COMPUTE_SHADERS)
        && device_computes(device)
}

/// Whether `device`'s limits allow the cloud's compute shaders (the advance
/// and the splat rasteriser, four storage buffers each): a WebGL2 device's
/// compute limits are all 0.
#[must_use]
pub fn device_computes(device: &wgpu::Device) -> bool {
    let limits = device.limits();
    limits.max_storage_buffers_per_shader_stage >= 4
        && limits.max_compute_invocations_per_workgroup >= WORKGROUP
        && limits.max_compute_workgroup_size_x >= WORKGROUP
}

/// One particle as both paths hand it to the sprite shader: momentum (xyz)
/// and fate code (w).
pub type Particle = [f32; 4];

/// What a cloud starts from.
#[derive(Clone, Debug)]
pub struct CloudSeed {
    /// Identifies the seed: a new id re-uploads.
    pub id: u64,
    /// The particles at `t = 0` (fate codes of those already settled).
    pub particles: Vec<Particle>,
    /// The colour of each start point (sRGB, for "colour by start"; shared
    /// with the CPU path's draws).
    pub colors: Arc<Vec<[f32; 4]>>,
    /// The rigid body the compute shader integrates.
    pub body: RigidBody,
    /// The energy level.
    pub h: f64,
    /// Put the particles back on the level after every step.
    pub rescale: bool,
    /// A system's kernel, which the compute shader integrates instead of
    /// `body` ([`crate::render::kernels`]).
    pub kernel: Option<Arc<dyn AdvanceKernel>>,
}

impl CloudSeed {
    /// The seed of `starts` (all on the level of the first) for `body`: each
    /// particle's fate code is that of a start already settled (the core's
    /// `fate::Settler`; none for the free body), each colour [`start_color`].
    #[must_use]
    pub fn new(id: u64, body: &RigidBody, starts: &[[f64; 3]], rescale: bool) -> Self {
        let h = starts.first().map_or(0.0, |x| body.energy(x));
        let settler = Settler::new(body, h);
        let dissipative = body.case().is_dissipative();
        let particles = starts
            .iter()
            .map(|x| {
                let code = if dissipative {
                    settler.fate_of(x).map_or(0, |f| f.code())
                } else {
                    0
                };
                [x[0] as f32, x[1] as f32, x[2] as f32, code as f32]
            })
            .collect();
        Self {
            id,
            particles,
            colors: Arc::new(starts.iter().map(start_color).collect()),
            body: *body,
            h,
            rescale,
            kernel: None,
        }
    }
}

/// The Rust mirror of `Params` in `shaders/cloud_advance.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct AdvanceParams {
    /// 1/I₁, 1/I₂, 1/I₃, dt.
    pub inv: [f32; 4],
    /// k·a, k·b, h, rescale.
    pub gain: [f32; 4],
    /// √(2Iⱼh), c*.
    pub ends: [f32; 4],
    /// t at the start, SAMPLE_DT, tolerance, dissipative.
    pub time: [f32; 4],
    /// Samples, steps per sample, particles, unused.
    pub counts: [u32; 4],
}

impl AdvanceParams {
    /// The parameters for `seed`, at time `t`, for `samples` samples.
    #[must_use]
    pub fn new(seed: &CloudSeed, t: f64, samples: u32) -> Self {
        let body = &seed.body;
        let inertia = body.inertia();
        let m = steps_per_sample(body, seed.h);
        let (a, b) = body.case().phi_prime_coefficients(body.major_moment());
        let k = body.effective_gain();
        let c_star = critical_casimir(body, seed.h).unwrap_or(-1.0);
        let ends = inertia.map(|i| (2.0 * i * seed.h).sqrt() as f32);
        Self {
            inv: [
                (1.0 / inertia[0]) as f32,
                (1.0 / inertia[1]) as f32,
                (1.0 / inertia[2]) as f32,
                (SAMPLE_DT / f64::from(m)) as f32,
            ],
            gain: [
                (k * a) as f32,
                (k * b) as f32,
                seed.h as f32,
                if seed.rescale { 1.0 } else { 0.0 },
            ],
            ends: [ends[0], ends[1], ends[2], c_star as f32],
            time: [
                t as f32,
                SAMPLE_DT as f32,
                SETTLE_TOL as f32,
                if body.case().is_dissipative() {
                    1.0
                } else {
                    0.0
                },
            ],
            counts: [samples, m, seed.particles.len() as u32, 0],
        }
    }
}

/// Counts per fate code and the log histogram of settling times, as read back.
#[derive(Clone, Debug, PartialEq)]
pub struct GpuStats {
    /// Particles per fate code (index 0 unused: the unsettled are the rest).
    pub counts: [u32; 8],
    /// Settled particles per bin `⌊16·log₂(1 + t)⌋`.
    pub histogram: Vec<u32>,
}

impl GpuStats {
    /// The particles settled so far (on any fate code).
    #[must_use]
    pub fn settled(&self) -> u64 {
        self.counts[1..].iter().map(|&c| u64::from(c)).sum()
    }

    /// The median settling time from the histogram (the geometric centre of
    /// the median's bin, so within about 2 %).
    #[must_use]
    pub fn median_t_settle(&self) -> Option<f64> {
        let total: u64 = self.histogram.iter().map(|&c| u64::from(c)).sum();
        if total == 0 {
            return None;
        }
        let mut seen = 0u64;
        for (bin, &c) in self.histogram.iter().enumerate() {
            seen += u64::from(c);
            if 2 * seen >= total {
                return Some(((bin as f64 + 0.5) / 16.0).exp2() - 1.0);
            }
        }
        None
    }
}

const MAP_IDLE: u8 = 0;
const MAP_COPIED: u8 = 1;
const MAP_PENDING: u8 = 2;
const MAP_READY: u8 = 3;

/// A cloud's GPU buffers and its compute pipeline.
pub struct GpuCloud {
    /// The seed's id.
    pub id: u64,
    /// The parameters of every dispatch but its start time and sample count
    /// (computed once, at upload).
    base: AdvanceParams,
    n: u32,
    pipeline: wgpu::ComputePipeline,
    bind_group: wgpu::BindGroup,
    params: wgpu::Buffer,
    /// Particles (storage and vertex).
    pub particles: wgpu::Buffer,
    /// Start colours (vertex).
    pub colors: wgpu::Buffer,
    settle: wgpu::Buffer,
    stats: wgpu::Buffer,
    /// Where the particles' whole states begin in `particles`, and their
    /// bytes, for a kernel that keeps them after the drawn `vec4`s.
    states: Option<(u64, u64)>,
    /// The kernel's fate code that is not final (no particle holding it has
    /// settled).
    provisional: Option<u32>,
    staging: wgpu::Buffer,
    map_state: Arc<AtomicU8>,
    /// The device, for the per-pass parameters' buffer.
    device: wgpu::Device,
    /// The per-pass parameters' buffer, made on the first long advance.
    pass_params: std::sync::Mutex<Option<wgpu::Buffer>>,
    /// The cloud time of the statistics in the staging buffer.
    copied_t: std::sync::Mutex<f64>,
}

impl GpuCloud {
    /// Uploads `seed` and builds the compute pipeline.
    #[must_use]
    pub fn new(device: &wgpu::Device, seed: &CloudSeed) -> Self {
        let n = seed.particles.len().max(1);
        let (pipeline, base, tail) = advance_pipeline(device, seed);
        let mut particles = seed.particles.clone();
        particles.resize(n, [0.0; 4]);
        // A kernel's states go after the drawn vec4s (a draw reads the first
        // n; four storage buffers is all WebGL-class and GL devices bind).
        let states = seed.kernel.as_ref().and_then(|k| k.states()).map(|states| {
            let start = particles.len();
            particles.extend(states.chunks(4).map(|c| {
                let mut v = [0.0f32; 4];
                v[..c.len()].copy_from_slice(c);
                v
            }));
            let offset = (start * 16) as u64;
            (offset, (particles.len() * 16) as u64 - offset)
        });
        let mut colors = seed.colors.to_vec();
        colors.resize(n, [0.0; 4]);
        let storage = wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_DST
            | wgpu::BufferUsages::COPY_SRC;
        let particles = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("cloud particles"),
            contents: bytemuck::cast_slice(&particles),
            usage: storage | wgpu::BufferUsages::VERTEX,
        });
        let colors = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("cloud start colours"),
            contents: bytemuck::cast_slice(&colors),
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::STORAGE,
        });
        let settle = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("cloud settling times"),
            contents: bytemuck::cast_slice(&initial_settle(seed, n)),
            usage: storage,
        });
        let stats = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("cloud statistics"),
            contents: bytemuck::cast_slice(&initial_stats(seed)),
            usage: storage,
        });
        let staging = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("cloud statistics read-back"),
            size: (STATS_LEN * 4) as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut contents = bytemuck::bytes_of(&base).to_vec();
        contents.extend_from_slice(&tail);
        let params = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("cloud advance parameters"),
            contents: &contents,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        });
        let entries: Vec<wgpu::BindGroupEntry<'_>> = [&params, &particles, &settle, &stats]
            .into_iter()
            .enumerate()
            .map(|(binding, buffer)| wgpu::BindGroupEntry {
                binding: binding as u32,
                resource: buffer.as_entire_binding(),
            })
            .collect();
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("cloud advance bindings"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        Self {
            id: seed.id,
            base,
            n: seed.particles.len() as u32,
            pipeline,
            bind_group,
            params,
            particles,
            colors,
            settle,
            stats,
            states,
            provisional: seed
                .kernel
                .as_ref()
                .and_then(|k| k.provisional_code())
                .filter(|&c| (c as usize) < 8),
            staging,
            map_state: Arc::new(AtomicU8::new(MAP_IDLE)),
            device: device.clone(),
            pass_params: std::sync::Mutex::new(None),
            copied_t: std::sync::Mutex::new(0.0),
        }
    }

    /// Particles.
    #[must_use]
    pub fn len(&self) -> u32 {
        self.n
    }

    /// Whether the cloud has no particles.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Records compute passes advancing every particle by `samples` samples
    /// from time `t`: as many passes as [`GpuCloud::samples_per_pass`]
    /// needs, each with its own start time and count, copied into the
    /// parameters buffer before it from a buffer written through `queue`
    /// (which orders the write before the passes).
    pub fn record_advance(
        &self,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        t: f64,
        samples: u32,
    ) {
        if samples == 0 || self.n == 0 {
            return;
        }
        let per_pass = self.samples_per_pass();
        let passes = samples.div_ceil(per_pass);
        let size = std::mem::size_of::<AdvanceParams>() as u64;
        let mut sets = Vec::with_capacity(passes as usize * size as usize);
        for k in 0..passes {
            let mut params = self.base;
            let first = k * per_pass;
            params.time[0] = (t + f64::from(first) * SAMPLE_DT) as f32;
            params.counts[0] = per_pass.min(samples - first);
            sets.extend_from_slice(bytemuck::bytes_of(&params));
        }
        let staging = self.pass_params(u64::from(passes) * size);
        queue.write_buffer(&staging, 0, &sets);
        for k in 0..u64::from(passes) {
            encoder.copy_buffer_to_buffer(&staging, k * size, &self.params, 0, size);
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("cloud advance pass"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.bind_group, &[]);
            pass.dispatch_workgroups(self.n.div_ceil(WORKGROUP), 1, 1);
        }
    }

    /// The most samples one pass advances: an invocation's loops may run
    /// [`LOOP_BUDGET`] iterations in all (steps, samples and the settle
    /// test's loops over targets).
    #[must_use]
    pub fn samples_per_pass(&self) -> u32 {
        (LOOP_BUDGET / (self.base.counts[1].max(1) + 1 + SETTLE_LOOPS)).max(1)
    }

    /// A buffer of at least `size` bytes for the passes' parameters (the
    /// last one made, where it is large enough).
    fn pass_params(&self, size: u64) -> wgpu::Buffer {
        let mut held = self
            .pass_params
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Some(buffer) = held.as_ref().filter(|b| b.size() >= size) {
            return buffer.clone();
        }
        let buffer = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("cloud advance parameters per pass"),
            size: size.max(1024),
            usage: wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        *held = Some(buffer.clone());
        buffer
    }

    /// Records a copy of the statistics — those of cloud time `t`, after
    /// this frame's advance — into the staging buffer, unless a read-back is
    /// already under way. Returns whether it did.
    pub fn record_stats_copy(&self, encoder: &mut wgpu::CommandEncoder, t: f64) -> bool {
        if self.map_state.load(Ordering::Acquire) != MAP_IDLE {
            return false;
        }
        if let Ok(mut copied) = self.copied_t.lock() {
            *copied = t;
        }
        encoder.copy_buffer_to_buffer(&self.stats, 0, &self.staging, 0, (STATS_LEN * 4) as u64);
        self.map_state.store(MAP_COPIED, Ordering::Release);
        true
    }

    /// After the submit that holds a [`GpuCloud::record_stats_copy`]: asks
    /// for the staging buffer to be mapped (resolved by a later poll, or by
    /// the browser's event loop).
    pub fn map_stats(&self) {
        if self.map_state.load(Ordering::Acquire) != MAP_COPIED {
            return;
        }
        self.map_state.store(MAP_PENDING, Ordering::Release);
        let state = Arc::clone(&self.map_state);
        self.staging
            .slice(..)
            .map_async(wgpu::MapMode::Read, move |result| {
                state.store(
                    if result.is_ok() { MAP_READY } else { MAP_IDLE },
                    Ordering::Release,
                );
            });
    }

    /// The statistics of the last resolved read-back, if one has resolved
    /// since the last call, with the cloud time they belong to.
    pub fn take_stats(&self) -> Option<(f64, GpuStats)> {
        if self.map_state.load(Ordering::Acquire) != MAP_READY {
            return None;
        }
        let words: Vec<u32> = match self.staging.slice(..).get_mapped_range() {
            Ok(view) => bytemuck::pod_collect_to_vec(&view),
            Err(_) => Vec::new(),
        };
        self.staging.unmap();
        self.map_state.store(MAP_IDLE, Ordering::Release);
        let t = self.copied_t.lock().map_or(0.0, |t| *t);
        Some((
            t,
            GpuStats {
                counts: std::array::from_fn(|i| words.get(i).copied().unwrap_or(0)),
                histogram: words.get(8..).unwrap_or_default().to_vec(),
            },
        ))
    }

    /// Whether every particle had settled, by the statistics of a
    /// read-back that resolved since the last look ([`GpuCloud::take_stats`]);
    /// `None` while none has.
    pub fn all_settled(&self) -> Option<bool> {
        self.take_stats().map(|(_, stats)| {
            let provisional = self
                .provisional
                .map_or(0, |code| u64::from(stats.counts[code as usize]));
            stats.settled() - provisional.min(stats.settled()) >= u64::from(self.len())
        })
    }

    /// Records copies of the particles and the settling times into `particles`
    /// and `settle` (16 and 4 bytes a particle).
    pub fn record_copies(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        particles: &wgpu::Buffer,
        settle: &wgpu::Buffer,
    ) {
        let n = u64::from(self.n.max(1));
        encoder.copy_buffer_to_buffer(&self.particles, 0, particles, 0, n * 16);
        encoder.copy_buffer_to_buffer(&self.settle, 0, settle, 0, n * 4);
    }

    /// Everything, waiting for the GPU: the particles and the settling times.
    ///
    /// # Errors
    /// The device was lost or the buffers could not be mapped.
    pub fn read_back(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<(Vec<Particle>, Vec<f32>), String> {
        let n = u64::from(self.n.max(1));
        let read = |source: &wgpu::Buffer, size: u64| read_buffer(device, queue, source, 0, size);
        let particles = read(&self.particles, n * 16)?;
        let settle = read(&self.settle, n * 4)?;
        let mut particles: Vec<Particle> = bytemuck::pod_collect_to_vec(&particles);
        let mut settle: Vec<f32> = bytemuck::pod_collect_to_vec(&settle);
        particles.truncate(self.n as usize);
        settle.truncate(self.n as usize);
        Ok((particles, settle))
    }
}

impl GpuCloud {
    /// The particles' whole states (the kernel's numbers per particle, in
    /// order), waiting for the GPU; `None` for a cloud whose particles hold
    /// their states.
    ///
    /// # Errors
    /// The device was lost or the buffer could not be mapped.
    pub fn read_states(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Option<Vec<f32>>, String> {
        let Some((offset, size)) = self.states else {
            return Ok(None);
        };
        let bytes = read_buffer(device, queue, &self.particles, offset, size)?;
        Ok(Some(bytemuck::pod_collect_to_vec(&bytes)))
    }
}

/// `size` bytes of `source` from `offset`, waiting for the GPU.
fn read_buffer(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    source: &wgpu::Buffer,
    offset: u64,
    size: u64,
) -> Result<Vec<u8>, String> {
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("cloud read-back"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.copy_buffer_to_buffer(source, offset, &staging, 0, size);
    queue.submit(Some(encoder.finish()));
    let (tx, rx) = std::sync::mpsc::channel();
    staging
        .slice(..)
        .map_async(wgpu::MapMode::Read, move |r| tx.send(r).unwrap_or(()));
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| format!("waiting for the GPU: {e}"))?;
    rx.recv()
        .map_err(|e| e.to_string())?
        .map_err(|e| format!("reading the cloud back: {e}"))?;
    let bytes = staging
        .slice(..)
        .get_mapped_range()
        .map_err(|e| format!("reading the cloud back: {e}"))?
        .to_vec();
    staging.unmap();
    Ok(bytes)
}

/// The advance's pipeline for `seed` — the rigid body's shader, or a typed
/// system's — with its parameters (the five vec4s every advance starts
/// with, and the bytes a typed kernel's targets add).
fn advance_pipeline(
    device: &wgpu::Device,
    seed: &CloudSeed,
) -> (wgpu::ComputePipeline, AdvanceParams, Vec<u8>) {
    let (source, mut base, tail) = match &seed.kernel {
        None => (
            std::borrow::Cow::Borrowed(ADVANCE_SHADER),
            AdvanceParams::new(seed, 0.0, 0),
            Vec::new(),
        ),
        Some(kernel) => (
            std::borrow::Cow::Owned(kernel.source().to_owned()),
            bytemuck::cast::<_, AdvanceParams>(kernel.base()),
            kernel.tail(),
        ),
    };
    base.counts[2] = seed.particles.len() as u32;
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("cloud advance shader"),
        source: wgpu::ShaderSource::Wgsl(source),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("cloud advance pipeline"),
        layout: None,
        module: &module,
        entry_point: Some("cs_advance"),
        compilation_options: Default::default(),
        cache: None,
    });
    (pipeline, base, tail)
}

fn initial_settle(seed: &CloudSeed, n: usize) -> Vec<f32> {
    let mut settle: Vec<f32> = seed
        .particles
        .iter()
        .map(|p| if p[3] > 0.5 { 0.0 } else { -1.0 })
        .collect();
    settle.resize(n, -1.0);
    settle
}

/// The statistics of the particles settled at `t = 0`.
fn initial_stats(seed: &CloudSeed) -> Vec<u32> {
    let mut stats = vec![0u32; STATS_LEN];
    for p in &seed.particles {
        let code = (p[3].max(0.0) + 0.5) as usize;
        if (1..8).contains(&code) {
            stats[code] += 1;
            stats[8] += 1;
        }
    }
    stats
}

/// The colour of a start point: its direction mapped into RGB (so the mixing
/// of the cloud shows as the colours spread).
#[must_use]
pub fn start_color(x: &[f64; 3]) -> [f32; 4] {
    let r = casimir_core::vector::norm(x).max(1e-300);
    let c = x.map(|v| (0.5 + 0.45 * v / r) as f32);
    [c[0], c[1], c[2], 1.0]
}
