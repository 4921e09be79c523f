//! The app's particle cloud: what the user asked for ([`CloudRequest`]), which
//! path runs it ([`CloudPath`]), and its statistics over time.
//!
//! The **GPU path** keeps the particles on the device: each frame
//! [`Cloud::advance_to`] decides how many samples of `SAMPLE_DT` are due, and
//! [`Cloud::draw`] hands them to the renderer, which records the compute pass
//! in the frame's encoder ([`crate::render::cloud`]); every few frames the
//! counts come back through a small read-back ([`Cloud::receive`]). The **CPU
//! path** (no compute shaders, as on WebGL2, or chosen by the user) advances
//! the core's [`CpuCloud`] in f64 on the frame's thread(s) and uploads the
//! particles as vertex data; interactively its N is capped so that one sample
//! of the whole cloud costs at most [`CPU_SAMPLE_BUDGET_S`] (measured on this
//! machine by a short calibration run when the cloud is made), and a frame
//! does at most that much work (or, where frames are slow anyway, a quarter
//! of the last one: [`CPU_FRAME_SHARE`]), so the cloud lags the clock rather
//! than freezing the frame. Both paths follow the run's clock.

pub mod certified;
pub mod fate_map;
mod rn;

use std::sync::Arc;

use casimir_core::Setting;
use casimir_core::cloud::{CloudStats, CpuCloud, Seeding, seed};
use casimir_core::custom::CustomSystem;
use casimir_core::custom_cloud::CustomCloud;
use casimir_core::fate::{Fate, SAMPLE_DT};

pub use crate::setting::cloud_request::{
    CloudColoring, CloudPath, CloudRequest, DEFAULT_CLOUD, DeviceChoice, MAX_CLOUD, parse_count,
    parse_seeding, seeding_name,
};

use crate::render::cloud::{CloudSeed, GpuStats};
use crate::render::{CloudDraw, CloudSource};
use rn::FormulaCloud;

/// CPU path, interactive: the most wall time one sample of the whole cloud
/// may take, and the most cloud work per frame (with the rest of a 33 ms frame
/// left to drawing).
pub const CPU_SAMPLE_BUDGET_S: f64 = 0.015;
/// CPU path, interactive: where frames are slow anyway (a CPU WebGL2 draws
/// one in ~0.5 s), the cloud may take this share of the last frame's time
/// instead of [`CPU_SAMPLE_BUDGET_S`], so that it keeps up with the clock
/// at the cost of a third more time a frame; the share of a frame of at
/// most 1 s (a tab brought back from the background must not get seconds).
pub const CPU_FRAME_SHARE: f64 = 0.25;
/// GPU path: the most samples recorded in one frame.
pub const MAX_GPU_SAMPLES_PER_FRAME: u64 = 64;
/// GPU path: frames between two statistics read-backs.
const READ_EVERY: u32 = 6;
/// Points kept in the settled-fraction history (thinned by two when full).
const HISTORY: usize = 2048;

/// A running cloud.
pub struct Cloud {
    /// What was asked for.
    pub request: CloudRequest,
    /// The path that runs it.
    pub path: CloudPath,
    /// The N asked for when the CPU path capped it.
    pub capped_from: Option<usize>,
    /// Counts per fate and the median settling time, as last known.
    pub stats: CloudStats,
    /// `(t, settled fraction)` over time.
    pub history: Vec<[f64; 2]>,
    /// The time of [`Cloud::stats`].
    pub stats_t: f64,
    seed: Arc<CloudSeed>,
    cpu: Option<CpuCloud>,
    /// A cloud of formulas on the CPU path: a typed system's (on the GPU
    /// path its seed only) or a system on ℝⁿ's (CPU only).
    formula: Option<Box<dyn FormulaCloud>>,
    /// The three coordinates a cloud on ℝⁿ is drawn in (the view's:
    /// [`Cloud::draw_rn_into`]).
    coords: [Option<usize>; 3],
    /// A custom system's targets, labelled (both paths).
    labels: Option<Vec<String>>,
    /// Why a custom system's cloud is on the CPU although the GPU computes
    /// (its formulas have no WGSL form, or its level too many targets).
    pub gpu_refused: Option<String>,
    threads: usize,
    /// Samples done (CPU) or handed to the renderer (GPU).
    samples: u64,
    /// GPU: samples due this frame, not yet handed over.
    pending: u64,
    frames_since_read: u32,
    /// CPU path: measured seconds per particle-step.
    seconds_per_step: f64,
    /// CPU path, interactive: the most cloud work this frame, in seconds.
    frame_budget_s: f64,
    interactive: bool,
    c_range: [f32; 2],
}

static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

impl Cloud {
    /// A cloud for `setting`: on the GPU if `gpu` (the adapter computes) and
    /// the request allows, else on the CPU; `interactive` caps a CPU cloud to
    /// this machine's speed (a screenshot is never capped).
    ///
    /// # Errors
    /// An invalid setting, or `n` above [`MAX_CLOUD`].
    pub fn new(
        setting: &Setting,
        request: CloudRequest,
        gpu: bool,
        interactive: bool,
    ) -> Result<Self, String> {
        check_size(request.n)?;
        let body = setting.body().map_err(|e| e.to_string())?;
        let path = if gpu && request.device == DeviceChoice::Auto {
            CloudPath::Gpu
        } else {
            CloudPath::Cpu
        };
        let threads = if cfg!(target_arch = "wasm32") {
            1
        } else {
            std::thread::available_parallelism().map_or(1, usize::from)
        };
        let mut n = request.n;
        let mut capped_from = None;
        let mut seconds_per_step = 0.0;
        let h = body.energy(&setting.x0);
        if path == CloudPath::Cpu && interactive && n > 0 {
            seconds_per_step = calibrate(&body, setting, threads);
            let steps = f64::from(casimir_core::cloud::steps_per_sample(&body, h));
            (capped_from, n) = cap_to_budget(seconds_per_step * steps, n, 256);
        }
        let starts = seed(&body, &setting.x0, n, request.seeding);
        let id = NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let seed = CloudSeed::new(id, &body, &starts, true);
        let stats = seed_stats(&seed);
        let inertia = body.inertia();
        let i_min = inertia.iter().copied().fold(f64::INFINITY, f64::min);
        let c_range = [(i_min * h) as f32, (body.major_moment() * h) as f32];
        Ok(Self {
            request,
            path,
            capped_from,
            history: vec![[0.0, stats.settled()]],
            stats,
            stats_t: 0.0,
            seed: Arc::new(seed),
            cpu: (path == CloudPath::Cpu).then(|| CpuCloud::new(&body, starts)),
            formula: None,
            coords: [Some(0), Some(1), Some(2)],
            labels: None,
            gpu_refused: None,
            threads,
            samples: 0,
            pending: 0,
            frames_since_read: 0,
            seconds_per_step,
            frame_budget_s: CPU_SAMPLE_BUDGET_S,
            interactive,
            c_range,
        })
    }

    /// A cloud of a custom system heading for `targets`, the level's
    /// asymptotically stable equilibria: on the GPU if `gpu` (the adapter
    /// computes), the request allows and the formulas compile to WGSL
    /// ([`crate::render::typed_kernel`]), else on the CPU, where
    /// `interactive` caps N to this machine's speed.
    ///
    /// # Errors
    /// `n` above [`MAX_CLOUD`].
    pub fn custom(
        setting: &Setting,
        system: &Arc<CustomSystem>,
        targets: &[[f64; 3]],
        request: CloudRequest,
        gpu: bool,
        interactive: bool,
    ) -> Result<Self, String> {
        check_size(request.n)?;
        let radius = formula_seed_radius(request.seeding);
        let view = casimir_core::custom::view_radius(&setting.x0);
        let make =
            |n: usize| CustomCloud::new(Arc::clone(system), &setting.x0, radius, n, targets, view);
        let wants_gpu = gpu && request.device == DeviceChoice::Auto;
        let mut n = request.n;
        let mut capped_from = None;
        let mut seconds_per_step = 0.0;
        if interactive && n > 0 && !wants_gpu {
            (seconds_per_step, capped_from, n) = cap_formula(make, n);
        }
        let cloud = make(n);
        let h = system.energy(&setting.x0);
        let (kernel, gpu_refused) = if wants_gpu {
            match typed_kernel(system, &cloud, h, view) {
                Ok(kernel) => (Some(Arc::new(kernel)), None),
                Err(why) => (None, Some(why)),
            }
        } else {
            (None, None)
        };
        // Refused the GPU: the CPU path, capped as it always is.
        let cloud = if gpu_refused.is_some() && interactive && n > 0 {
            (seconds_per_step, capped_from, n) = cap_formula(make, n);
            make(n)
        } else {
            cloud
        };
        let labels = cloud
            .targets()
            .iter()
            .map(|t| format!("({:.3}, {:.3}, {:.3})", t[0], t[1], t[2]))
            .collect();
        let path = if kernel.is_some() {
            CloudPath::Gpu
        } else {
            CloudPath::Cpu
        };
        let seed = custom_seed(
            &cloud,
            h,
            kernel.map(|k| -> Arc<dyn crate::render::kernels::AdvanceKernel> { k }),
        );
        let stats = cloud.stats();
        // The sprites colour by C₀ = |x|²/2 (what the shader computes).
        let (lo, hi) = cloud
            .starts
            .iter()
            .map(|x| 0.5 * casimir_core::vector::norm_squared(x))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        Ok(Self {
            request,
            path,
            capped_from,
            history: vec![[0.0, stats.settled()]],
            stats,
            stats_t: 0.0,
            seed: Arc::new(seed),
            cpu: None,
            formula: (path == CloudPath::Cpu).then(|| Box::new(cloud) as Box<dyn FormulaCloud>),
            coords: [Some(0), Some(1), Some(2)],
            labels: Some(labels),
            gpu_refused,
            threads: 1,
            samples: 0,
            pending: 0,
            frames_since_read: 0,
            seconds_per_step,
            frame_budget_s: CPU_SAMPLE_BUDGET_S,
            interactive,
            c_range: [lo as f32, hi.max(lo + 1e-12) as f32],
        })
    }

    /// Whether this is a custom system's cloud.
    #[must_use]
    pub fn is_custom(&self) -> bool {
        self.labels.is_some()
    }

    /// Particles.
    #[must_use]
    pub fn len(&self) -> usize {
        self.seed.particles.len()
    }

    /// Whether the cloud is empty.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.seed.particles.is_empty()
    }

    /// The cloud's time: samples done (or handed to the GPU) × SAMPLE_DT.
    #[must_use]
    pub fn t(&self) -> f64 {
        (self.samples + self.pending) as f64 * SAMPLE_DT
    }

    /// Tells an interactive CPU cloud how long the last frame took: its
    /// work in the next frames is then at most [`CPU_SAMPLE_BUDGET_S`] or
    /// [`CPU_FRAME_SHARE`] of that (of at most a second), whichever is more.
    pub fn set_last_frame(&mut self, seconds: f64) {
        let seconds = if seconds.is_finite() {
            seconds.clamp(0.0, 1.0)
        } else {
            0.0
        };
        self.frame_budget_s = CPU_SAMPLE_BUDGET_S.max(CPU_FRAME_SHARE * seconds);
    }

    /// Moves towards the run's time `t`: whole samples only, at most
    /// [`MAX_GPU_SAMPLES_PER_FRAME`] on the GPU and a frame budget of work
    /// on an interactive CPU path ([`Cloud::set_last_frame`]; the cloud then
    /// lags the clock).
    pub fn advance_to(&mut self, t: f64) {
        let target = (t / SAMPLE_DT).floor().max(0.0) as u64;
        let due = target.saturating_sub(self.samples + self.pending);
        if due == 0 {
            return;
        }
        match self.path {
            CloudPath::Gpu => {
                self.pending += if self.interactive {
                    due.min(MAX_GPU_SAMPLES_PER_FRAME.saturating_sub(self.pending))
                } else {
                    due
                };
            }
            CloudPath::Cpu if self.formula.is_some() => {
                let (interactive, per_step, budget) =
                    (self.interactive, self.seconds_per_step, self.frame_budget_s);
                let Some(cloud) = self.formula.as_mut() else {
                    return;
                };
                let samples =
                    cpu_samples(due, interactive, per_step, cloud.cost_per_sample(), budget);
                cloud.advance(samples);
                (self.stats, self.stats_t) = (cloud.stats(), cloud.t());
                self.samples += samples;
                self.push_history();
            }
            CloudPath::Cpu => {
                let Some(cpu) = self.cpu.as_mut() else { return };
                let samples = cpu_samples(
                    due,
                    self.interactive,
                    self.seconds_per_step,
                    cpu.cost_per_sample(),
                    self.frame_budget_s,
                );
                let start = web_time::Instant::now();
                cpu.advance(samples, self.threads);
                let spent = start.elapsed().as_secs_f64();
                let steps = (samples * cpu.cost_per_sample()).max(1) as f64;
                if self.interactive {
                    self.seconds_per_step = 0.8 * self.seconds_per_step + 0.2 * spent / steps;
                }
                self.samples += samples;
                self.stats = cpu.stats();
                self.stats_t = cpu.t();
                self.push_history();
            }
        }
    }

    /// This frame's draw of the cloud at `scale` view units per momentum unit,
    /// `size` pixels across; on the GPU path it carries the due samples (and
    /// every few frames asks for the statistics).
    pub fn draw(&mut self, scale: f32, size: f32) -> CloudDraw {
        let source = match (&self.cpu, self.path) {
            _ if self.formula.is_some() => CloudSource::Cpu {
                particles: self
                    .formula
                    .as_ref()
                    .map_or_else(Vec::new, |c| c.particles(self.coords)),
                colors: Arc::clone(&self.seed.colors),
                colors_id: self.seed.id,
            },
            (Some(cpu), CloudPath::Cpu) => CloudSource::Cpu {
                particles: (0..cpu.ensemble.len())
                    .map(|i| {
                        let x = cpu.ensemble.state(i);
                        [
                            x[0] as f32,
                            x[1] as f32,
                            x[2] as f32,
                            cpu.fate[i].code() as f32,
                        ]
                    })
                    .collect(),
                colors: Arc::clone(&self.seed.colors),
                colors_id: self.seed.id,
            },
            _ => {
                let t = self.samples as f64 * SAMPLE_DT;
                let samples = self.pending as u32;
                self.samples += self.pending;
                self.pending = 0;
                // The renderer skips the copy while an earlier read-back is
                // under way, and stamps the copy it makes with its time.
                self.frames_since_read += 1;
                let read_stats = self.frames_since_read >= READ_EVERY;
                if read_stats {
                    self.frames_since_read = 0;
                }
                CloudSource::Gpu {
                    seed: Arc::clone(&self.seed),
                    t,
                    samples,
                    read_stats,
                }
            }
        };
        CloudDraw {
            source,
            scale,
            size,
            coloring: match self.request.coloring {
                CloudColoring::Fate => 0,
                CloudColoring::Casimir => 1,
                CloudColoring::Start => 2,
            },
            c_range: self.c_range,
        }
    }

    /// Makes the next [`Cloud::draw`] on the GPU path ask for the
    /// statistics (a picture's last frame, for its report).
    pub fn read_stats_next(&mut self) {
        self.frames_since_read = READ_EVERY;
    }

    /// Takes the GPU statistics of cloud time `t` read back for the seed `id`
    /// (others are stale).
    pub fn receive(&mut self, id: u64, t: f64, gpu: &GpuStats) {
        if id != self.seed.id {
            return;
        }
        let mut counts = [0usize; 8];
        for (c, &v) in counts.iter_mut().zip(&gpu.counts).skip(1) {
            *c = v as usize;
        }
        counts[0] = self.len().saturating_sub(gpu.settled() as usize);
        self.stats = CloudStats {
            n: self.len(),
            counts,
            median_t_settle: gpu.median_t_settle(),
        };
        self.stats_t = t;
        self.push_history();
    }

    fn push_history(&mut self) {
        if self.history.len() >= HISTORY {
            let kept: Vec<[f64; 2]> = self.history.iter().step_by(2).copied().collect();
            self.history = kept;
        }
        self.history.push([self.stats_t, self.stats.settled()]);
    }

    /// The fraction per fate label (`"+3"`, `"-3"`, `"cycle"`, …).
    #[must_use]
    pub fn fractions(&self) -> Vec<(String, f64)> {
        // A cloud on ℝⁿ may find targets as it runs: its labels now.
        let found = self.formula.as_ref().and_then(|c| c.labels());
        let Some(labels) = found.as_ref().or(self.labels.as_ref()) else {
            return self.stats.fractions();
        };
        labels
            .iter()
            .enumerate()
            .filter(|(j, _)| self.stats.counts[j + 1] > 0)
            .map(|(j, l)| {
                (
                    l.clone(),
                    self.stats.counts[j + 1] as f64 / self.len().max(1) as f64,
                )
            })
            .collect()
    }
}

/// `n` capped so that one sample of `n` particles, at `per_particle`
/// seconds a particle's sample, fits in [`CPU_SAMPLE_BUDGET_S`]: the one
/// budget rule of every CPU cloud, rigid body or formulas (a multiple of
/// 16, at least `floor`); with the N asked for where it was capped.
fn cap_to_budget(per_particle: f64, n: usize, floor: usize) -> (Option<usize>, usize) {
    let cap = ((CPU_SAMPLE_BUDGET_S / per_particle) as usize / 16 * 16).clamp(floor, MAX_CLOUD);
    if n > cap { (Some(n), cap) } else { (None, n) }
}

/// The measured seconds per particle-step of a cloud of formulas (typed or
/// on ℝⁿ; `make(n)` makes one of `n` particles), and `n` capped by
/// [`cap_to_budget`] (with the N asked for where it was capped). Timed
/// with [`calibrate`]'s two precautions: in the browser after
/// [`WARM_UP_S`] of short calls, so that the optimised code is the one
/// timed, and the faster of two probes (here 64 particles for one sample
/// each, a formula being slower than the rigid body's 1024 for two).
fn cap_formula<P: FormulaCloud>(
    make: impl Fn(usize) -> P,
    n: usize,
) -> (f64, Option<usize>, usize) {
    if cfg!(target_arch = "wasm32") {
        let mut warm = make(16);
        let start = web_time::Instant::now();
        while start.elapsed().as_secs_f64() < WARM_UP_S {
            warm.advance(1);
        }
    }
    let (mut seconds_per_step, mut per_particle) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..2 {
        let mut probe = make(64);
        let start = web_time::Instant::now();
        probe.advance(1);
        let cost = probe.cost_per_sample().max(1) as f64;
        let step = (start.elapsed().as_secs_f64() / cost).max(1e-12);
        if step < seconds_per_step {
            seconds_per_step = step;
            per_particle = step * cost / probe.len().max(1) as f64;
        }
    }
    let (capped_from, n) = cap_to_budget(per_particle, n, 64);
    (seconds_per_step, capped_from, n)
}

/// The GPU kernel of a custom cloud: its targets, tolerances and schedule,
/// particles put back on the level every step.
fn typed_kernel(
    system: &CustomSystem,
    cloud: &CustomCloud,
    h: f64,
    view: f64,
) -> Result<crate::render::typed_kernel::TypedKernel, String> {
    let targets: Vec<([f64; 3], f64)> = cloud
        .targets()
        .iter()
        .copied()
        .zip(cloud.tolerances().iter().copied())
        .collect();
    crate::render::typed_kernel::TypedKernel::new(
        system,
        &crate::render::typed_kernel::KernelLevel {
            h,
            targets: &targets,
            view,
            cycle_samples: 0,
            steps_per_sample: cloud.steps_per_sample(),
            rescale: true,
        },
    )
}

/// The seed of a custom cloud's starts (with the fates of those settled at
/// t = 0), integrated by `kernel` on the GPU path.
fn custom_seed(
    cloud: &CustomCloud,
    h: f64,
    kernel: Option<Arc<dyn crate::render::kernels::AdvanceKernel>>,
) -> CloudSeed {
    CloudSeed {
        id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        particles: cloud
            .starts
            .iter()
            .zip(&cloud.fate)
            .map(|(x, &f)| [x[0] as f32, x[1] as f32, x[2] as f32, f as f32])
            .collect(),
        colors: Arc::new(
            cloud
                .starts
                .iter()
                .map(crate::render::cloud::start_color)
                .collect(),
        ),
        // Not integrated: the kernel (or the CPU) runs the custom system.
        body: casimir_core::RigidBody::paper(),
        h,
        rescale: true,
        kernel,
    }
}

/// The radius (relative to |x₀|) of a cloud of formulas' ball: a level can
/// be unbounded, so "the whole level" is seeded as a ball of radius 0.5.
fn formula_seed_radius(seeding: Seeding) -> f64 {
    match seeding {
        Seeding::Level => 0.5,
        Seeding::Ball { radius } => radius,
    }
}

/// Refuses a cloud above [`MAX_CLOUD`].
fn check_size(n: usize) -> Result<(), String> {
    if n > MAX_CLOUD {
        return Err(format!(
            "a cloud of {n} particles is above the limit of {MAX_CLOUD}"
        ));
    }
    Ok(())
}

/// The samples a CPU cloud takes this frame: all that are `due`, or on an
/// interactive path at most `budget_s` of work at the measured
/// `seconds_per_step` (at least one).
fn cpu_samples(
    due: u64,
    interactive: bool,
    seconds_per_step: f64,
    cost_per_sample: u64,
    budget_s: f64,
) -> u64 {
    if !interactive || seconds_per_step <= 0.0 {
        return due;
    }
    let per_sample = seconds_per_step * cost_per_sample as f64;
    due.min(((budget_s / per_sample) as u64).max(1))
}

/// The counts of a seed's codes (the starts already settled, at t = 0).
fn seed_stats(seed: &CloudSeed) -> CloudStats {
    let mut counts = [0usize; 8];
    for p in &seed.particles {
        counts[((p[3].max(0.0) + 0.5) as usize).min(7)] += 1;
    }
    let settled = seed.particles.len() - counts[0];
    CloudStats {
        n: seed.particles.len(),
        counts,
        median_t_settle: (settled > 0).then_some(0.0),
    }
}

/// Seconds per particle-step of the CPU ensemble on this machine: a short
/// run of up to 1024 particles of `setting`'s level, timed, the faster of two.
///
/// In the browser the kernel first runs as V8's baseline code, several times
/// slower than the optimised code it is replaced by once it has run a while
/// (at a call, never inside one): timed cold, the page capped a 20 000-particle
/// cloud anywhere between 1 800 and 19 200 from run to run. So there it first
/// runs short calls for [`WARM_UP_S`], to have the optimised code in place.
fn calibrate(body: &casimir_core::RigidBody, setting: &Setting, threads: usize) -> f64 {
    if cfg!(target_arch = "wasm32") {
        let mut warm = CpuCloud::new(body, seed(body, &setting.x0, 64, Seeding::Level));
        let start = web_time::Instant::now();
        while start.elapsed().as_secs_f64() < WARM_UP_S {
            warm.advance(1, threads);
        }
    }
    let starts = seed(body, &setting.x0, 1024, Seeding::Level);
    let mut best = f64::INFINITY;
    for _ in 0..2 {
        let mut probe = CpuCloud::new(body, starts.clone());
        let start = web_time::Instant::now();
        probe.advance(2, threads);
        let spent = start.elapsed().as_secs_f64();
        best = best.min(spent / (2 * probe.cost_per_sample()).max(1) as f64);
    }
    best.max(1e-12)
}

/// How long the page runs the CPU kernel before timing it ([`calibrate`]).
const WARM_UP_S: f64 = 0.05;

/// The sprite diameter in logical pixels for a cloud of `n`: smaller as the
/// cloud grows, so 20 000 particles still read as a cloud and 500 as dots.
#[must_use]
pub fn sprite_size(n: usize) -> f32 {
    (600.0 / (n.max(1) as f32).sqrt()).clamp(2.0, 7.0)
}

/// The label of a fate code, for the panel.
#[must_use]
pub fn fate_label(code: usize) -> String {
    match Fate::from_code(code as u32) {
        Fate::Unsettled => "not yet".to_owned(),
        Fate::Cycle => "critical sphere (cycle)".to_owned(),
        f => format!("axis end {}", f.label()),
    }
}

#[cfg(test)]
mod budget_tests {
    use super::*;

    /// One rule for every CPU cloud: a sample of the capped cloud fits the
    /// budget, the cap is a multiple of 16 and at least the floor, and a
    /// cloud within it is left as asked.
    #[test]
    fn the_budget_caps_a_cloud_to_one_sample_s_time() {
        let per_particle = CPU_SAMPLE_BUDGET_S / 1000.5;
        assert_eq!(cap_to_budget(per_particle, 5000, 64), (Some(5000), 992));
        assert_eq!(cap_to_budget(per_particle, 900, 64), (None, 900));
        assert_eq!(
            cap_to_budget(CPU_SAMPLE_BUDGET_S, 5000, 64),
            (Some(5000), 64)
        );
        assert_eq!(
            cap_to_budget(1e-15, MAX_CLOUD + 1, 256),
            (Some(MAX_CLOUD + 1), MAX_CLOUD)
        );
    }

    /// A typed cloud takes the GPU path where the adapter computes and its
    /// formulas compile to WGSL, and says why where they do not (a constant
    /// beyond f32), keeping the CPU path.
    #[test]
    fn a_typed_cloud_takes_the_gpu_unless_its_formulas_cannot() {
        let p = casimir_core::custom::Preset::named("rigid-body").expect("preset");
        let setting = Setting {
            x0: p.x0,
            ..Setting::paper()
        };
        let request = CloudRequest {
            n: 64,
            ..CloudRequest::default()
        };
        let cloud_of = |spec: casimir_core::custom::SystemSpec, gpu: bool| {
            let system = Arc::new(spec.compile(1.0).expect("compiles"));
            let targets = [[0.0, 0.0, -0.2445], [0.0, 0.0, 0.2445]];
            Cloud::custom(&setting, &system, &targets, request, gpu, false).expect("a cloud")
        };
        let on = cloud_of(p.spec(), true);
        assert_eq!(on.path, CloudPath::Gpu);
        assert!(on.gpu_refused.is_none() && on.is_custom() && on.seed.kernel.is_some());
        assert_eq!(on.len(), 64);
        let off = cloud_of(p.spec(), false);
        assert_eq!(off.path, CloudPath::Cpu);
        assert!(off.gpu_refused.is_none() && off.seed.kernel.is_none());
        let mut huge = p.spec();
        huge.hamiltonian = format!("({}) + 1e39 - 1e39", huge.hamiltonian);
        let refused = cloud_of(huge, true);
        assert_eq!(refused.path, CloudPath::Cpu);
        assert!(
            refused
                .gpu_refused
                .as_deref()
                .is_some_and(|why| why.contains("finite f32")),
            "{:?}",
            refused.gpu_refused
        );
    }

    #[test]
    fn a_slow_frame_lends_the_cloud_a_share_of_its_time() {
        let request = CloudRequest {
            n: 64,
            ..CloudRequest::default()
        };
        let mut cloud = Cloud::new(&Setting::paper(), request, false, true).expect("a CPU cloud");
        assert_eq!(cloud.frame_budget_s, CPU_SAMPLE_BUDGET_S);
        cloud.set_last_frame(0.030);
        assert_eq!(
            cloud.frame_budget_s, CPU_SAMPLE_BUDGET_S,
            "a fast frame keeps the fixed budget"
        );
        cloud.set_last_frame(0.5);
        assert!(
            (cloud.frame_budget_s - 0.125).abs() < 1e-12,
            "a quarter of a slow one"
        );
        cloud.set_last_frame(30.0);
        assert!(
            (cloud.frame_budget_s - 0.25).abs() < 1e-12,
            "of a second at most"
        );
        cloud.set_last_frame(f64::NAN);
        assert_eq!(cloud.frame_budget_s, CPU_SAMPLE_BUDGET_S);
    }

    #[test]
    fn an_interactive_cpu_cloud_takes_one_frame_budget_of_samples() {
        // 1 µs a particle-step, 1 000 a sample: 1 ms a sample, 15 in the budget.
        let b = CPU_SAMPLE_BUDGET_S;
        assert_eq!(cpu_samples(100, true, 1e-6, 1000, b), 15);
        assert_eq!(cpu_samples(100, true, 1e-6, 1000, 0.05), 50);
        assert_eq!(
            cpu_samples(10, true, 1e-6, 1000, b),
            10,
            "no more than are due"
        );
        assert_eq!(
            cpu_samples(100, false, 1e-6, 1000, b),
            100,
            "a screenshot takes them all"
        );
        assert_eq!(
            cpu_samples(100, true, 1.0, 1000, b),
            1,
            "always at least one"
        );
        assert_eq!(
            cpu_samples(100, true, 0.0, 1000, b),
            100,
            "not yet measured"
        );
        assert!(check_size(MAX_CLOUD).is_ok() && check_size(MAX_CLOUD + 1).is_err());
    }
}
