//! A batch of fate-map starts classified on the GPU over several frames,
//! without blocking any: the cloud's compute shader ([`GpuCloud`]: f32 RK4,
//! the rescale onto the level, the settle test every `SAMPLE_DT`) advances
//! every start a slice of samples per frame until `t_max`, then the fates
//! and settling times are copied to mapped buffers and taken in a later
//! frame, once the map has resolved (a native poll, or the browser's event
//! loop).
//!
//! Each advance also copies the cloud's statistics (counts per fate) out,
//! read back a frame or more later without waiting; once they say every
//! start has settled, the batch stops advancing and reads its fates back
//! at once. A settled start's fate and settling time never change again, so
//! that ends the batch with the outcomes of the advance to `t_max`, at the
//! time the slowest start settles (in Case I the slowest of a 128 × 256
//! grid settles at t ≈ 390, where the map follows starts to 3000).
//!
//! The slice is at least [`FLOOR_PARTICLE_STEPS`] RK4 particle-steps a
//! frame (as much as the cloud's own GPU path records), so slow frames —
//! a CPU adapter drawing the page at 2 fps — do not starve it; it grows by
//! a quarter while frames take under 20 ms, up to [`MAX_SAMPLES_PER_FRAME`],
//! and falls back towards the floor by half when a frame takes over 50 ms.

use std::sync::{Arc, Mutex};

use casimir_core::RigidBody;
use casimir_core::fate::{Fate, Outcome, SAMPLE_DT};

use crate::render::cloud::{CloudSeed, GpuCloud, Particle};

/// The most samples a frame advances a batch.
pub const MAX_SAMPLES_PER_FRAME: u32 = 400;
/// The least work a frame gives a batch, in particle-steps.
pub const FLOOR_PARTICLE_STEPS: f64 = 2e6;

type Mapped = Arc<Mutex<[Option<bool>; 2]>>;

/// Fates on their way: advancing, then reading back.
pub struct FateBatch {
    cloud: GpuCloud,
    starts: Vec<[f64; 3]>,
    samples: u64,
    done: u64,
    per_frame: u32,
    floor: u32,
    /// Whether the statistics said every start has settled.
    all_settled: bool,
    reading: Option<(wgpu::Buffer, wgpu::Buffer, Mapped)>,
}

/// The outcome of each start from the shader's particle (its `w` is the
/// fate code) and settling time.
#[must_use]
pub fn outcomes_of(starts: &[[f64; 3]], particles: &[Particle], settle: &[f32]) -> Vec<Outcome> {
    starts
        .iter()
        .zip(particles.iter().zip(settle))
        .map(|(x, (p, t))| {
            let fate = Fate::from_code((p[3].max(0.0) + 0.5) as u32);
            Outcome {
                start: *x,
                fate,
                t_settle: if fate == Fate::Unsettled {
                    -1.0
                } else {
                    f64::from(*t)
                },
            }
        })
        .collect()
}

impl FateBatch {
    /// Uploads `starts` (on one level of `body`) to be followed to `t_max`.
    #[must_use]
    pub fn new(device: &wgpu::Device, body: &RigidBody, starts: &[[f64; 3]], t_max: f64) -> Self {
        let seed = CloudSeed::new(0, body, starts, true);
        let m = f64::from(casimir_core::cloud::steps_per_sample(body, seed.h));
        let floor = (FLOOR_PARTICLE_STEPS / (starts.len().max(1) as f64 * m))
            .clamp(1.0, f64::from(MAX_SAMPLES_PER_FRAME)) as u32;
        Self {
            cloud: GpuCloud::new(device, &seed),
            starts: starts.to_vec(),
            samples: (t_max / SAMPLE_DT).floor() as u64,
            done: 0,
            per_frame: floor,
            floor,
            all_settled: false,
            reading: None,
        }
    }

    /// `(samples advanced, samples to t_max)`.
    #[must_use]
    pub fn progress(&self) -> (u64, u64) {
        (self.done, self.samples)
    }

    /// Whether the batch stopped advancing because every start had settled
    /// (before `t_max`, or at it).
    #[must_use]
    pub fn all_settled(&self) -> bool {
        self.all_settled
    }

    /// Takes the statistics of an earlier advance if they have arrived, and
    /// notes when every start has settled.
    fn look_at_stats(&mut self, device: &wgpu::Device) {
        let _ = device.poll(wgpu::PollType::Poll);
        if let Some(all) = self.cloud.all_settled() {
            self.all_settled = all;
        }
    }

    /// One frame's work, `frame_s` the last frame's wall time: an advance,
    /// or the read-back's copy, or a look at whether it has arrived. The
    /// outcomes once they have, in the order of the starts.
    pub fn step(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame_s: f64,
    ) -> Option<Result<Vec<Outcome>, String>> {
        if self.done < self.samples && !self.all_settled {
            self.look_at_stats(device);
        }
        if self.done < self.samples && !self.all_settled {
            self.per_frame = if frame_s > 0.050 {
                (self.per_frame / 2).max(self.floor)
            } else if frame_s < 0.020 {
                (self.per_frame + self.per_frame.div_ceil(4)).min(MAX_SAMPLES_PER_FRAME)
            } else {
                self.per_frame
            };
            let now = u64::from(self.per_frame).min(self.samples - self.done);
            let mut encoder = device.create_command_encoder(&Default::default());
            self.cloud.record_advance(
                queue,
                &mut encoder,
                self.done as f64 * SAMPLE_DT,
                now as u32,
            );
            self.done += now;
            self.cloud
                .record_stats_copy(&mut encoder, self.done as f64 * SAMPLE_DT);
            queue.submit(Some(encoder.finish()));
            self.cloud.map_stats();
            return None;
        }
        let Some((particles, settle, mapped)) = &self.reading else {
            self.reading = Some(self.copy(device, queue));
            return None;
        };
        let _ = device.poll(wgpu::PollType::Poll);
        let state = mapped.lock().map(|m| *m).unwrap_or([Some(false); 2]);
        if state.contains(&Some(false)) {
            return Some(Err("reading the fates back from the GPU failed".to_owned()));
        }
        if state.contains(&None) {
            return None;
        }
        let read = |buffer: &wgpu::Buffer| -> Result<Vec<u8>, String> {
            let bytes = buffer
                .slice(..)
                .get_mapped_range()
                .map_err(|e| format!("reading the fates back: {e:?}"))?
                .to_vec();
            buffer.unmap();
            Ok(bytes)
        };
        Some(read(particles).and_then(|p| {
            let s = read(settle)?;
            let particles: Vec<Particle> = bytemuck::pod_collect_to_vec(&p);
            let settle: Vec<f32> = bytemuck::pod_collect_to_vec(&s);
            Ok(outcomes_of(&self.starts, &particles, &settle))
        }))
    }

    /// Copies the particles and settling times to buffers being mapped.
    fn copy(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> (wgpu::Buffer, wgpu::Buffer, Mapped) {
        let n = self.starts.len().max(1) as u64;
        let staging = |label: &str, size: u64| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let particles = staging("fate batch particles", n * 16);
        let settle = staging("fate batch settling times", n * 4);
        let mut encoder = device.create_command_encoder(&Default::default());
        self.cloud.record_copies(&mut encoder, &particles, &settle);
        queue.submit(Some(encoder.finish()));
        let mapped = Mapped::default();
        for (k, buffer) in [&particles, &settle].into_iter().enumerate() {
            let slot = Arc::clone(&mapped);
            buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
                if let Ok(mut m) = slot.lock() {
                    m[k] = Some(r.is_ok());
                }
            });
        }
        (particles, settle, mapped)
    }
}
