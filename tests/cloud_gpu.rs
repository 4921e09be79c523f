//! The GPU path of the cloud (WGSL compute in f32) against the CPU: fates on
//! a lattice for Cases I, II, III (the limit-cycle setting) and I-C1, the H
//! drift over t = 1000 with the per-step rescale and without it, the
//! particles of the first frames, and the device limit below which the cloud
//! takes the CPU path.
//!
//! They need an adapter that computes; `scripts/check.sh` runs them on Mesa's
//! lavapipe, hence `#[ignore]` for a plain `cargo test`.

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

use casimir::native::headless::{Gpu, gpu_fates};
use casimir::render::cloud::{CloudSeed, GpuCloud, supports_compute};
use casimir_core::cloud::{CpuCloud, Seeding, seed};
use casimir_core::fate::{self, Fate};
use casimir_core::{Case, RigidBody};

fn gpu() -> Gpu {
    let gpu = Gpu::new().expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)");
    assert!(
        supports_compute(&gpu.adapter, &gpu.device),
        "{} runs no compute shaders",
        gpu.describe()
    );
    gpu
}

fn body(case: Case) -> RigidBody {
    RigidBody::new([4.0, 1.5, 1.0], case, 1.0).unwrap()
}

fn gpu_against_cpu(gpu: &Gpu, case: Case, x0: [f64; 3], n: usize, t_max: f64) {
    let rb = body(case);
    let starts = fate::lattice(&rb, rb.energy(&x0), n);
    let cpu = fate::map(&rb, &starts, t_max, 2);
    let on_gpu = gpu_fates(gpu, &rb, &starts, t_max).unwrap();
    let same = cpu
        .iter()
        .zip(&on_gpu)
        .filter(|(a, b)| a.fate == b.fate)
        .count();
    assert!(same * 100 >= n * 99, "{case:?}: {same} of {n} agree");
    let settled = on_gpu.iter().filter(|o| o.fate != Fate::Unsettled).count();
    assert!(settled * 10 >= n * 9, "{case:?}: {settled} of {n} settled");
    eprintln!("{case:?}: {same} of {n} GPU fates agree with the CPU's");
}

#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn gpu_fates_agree_with_the_cpu_for_every_dissipative_case() {
    let gpu = gpu();
    gpu_against_cpu(&gpu, Case::I, [-0.1, 0.2, 0.175], 600, 400.0);
    gpu_against_cpu(&gpu, Case::II, [-0.1, 0.2, 0.175], 600, 400.0);
    gpu_against_cpu(&gpu, Case::IC1 { m0: 0.3 }, [-0.1, 0.2, 0.175], 600, 400.0);
    // The limit-cycle setting: every start ends on the critical sphere.
    let rb = body(Case::III { m0: 0.25 });
    let starts = fate::lattice(&rb, rb.energy(&[0.1, 0.2, 0.5]), 300);
    let outcomes = gpu_fates(&gpu, &rb, &starts, 3000.0).unwrap();
    let cycles = outcomes.iter().filter(|o| o.fate == Fate::Cycle).count();
    assert_eq!(cycles, 300, "{cycles} of 300 on the critical sphere");
}

/// A level of many steps per sample and slow settling (energy ×100, gain
/// 3·10⁻⁴: 63 steps a sample, 4 000 samples a dispatch): an advance runs more
/// loop iterations than lavapipe lets one invocation run (it ended them
/// silently at 65 535), so `record_advance` splits it into passes. Unsplit,
/// 875 of 1 000 such starts stayed unsettled by t = 300 (12.5 % agreed).
#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn a_long_advance_is_split_into_passes_and_loses_no_step() {
    let gpu = gpu();
    let rb = RigidBody::new([4.0, 1.5, 1.0], Case::I, 3e-4).unwrap();
    let h = rb.energy(&[-10.0, 20.0, 17.5]);
    let m = casimir_core::cloud::steps_per_sample(&rb, h);
    let starts = fate::lattice(&rb, h, 200);
    let seed = CloudSeed::new(0, &rb, &starts, true);
    let cloud = GpuCloud::new(&gpu.device, &seed);
    assert!(
        u64::from(cloud.samples_per_pass()) * u64::from(m + 1) < 65_535,
        "a pass stays under lavapipe's loop limit"
    );
    assert!(
        4000 * u64::from(m) > 65_535,
        "m = {m}: the test must need more than one pass"
    );
    let cpu = fate::map(&rb, &starts, 300.0, 2);
    let on_gpu = gpu_fates(&gpu, &rb, &starts, 300.0).unwrap();
    let same = cpu
        .iter()
        .zip(&on_gpu)
        .filter(|(a, b)| a.fate == b.fate)
        .count();
    assert!(same * 100 >= 200 * 99, "{same} of 200 agree");
    assert!(on_gpu.iter().all(|o| o.fate != Fate::Unsettled));
}

/// Advances a GPU cloud of `starts` by `samples` samples and reads it back.
fn advance_on_gpu(
    gpu: &Gpu,
    rb: &RigidBody,
    starts: &[[f64; 3]],
    samples: u32,
    rescale: bool,
) -> Vec<[f32; 4]> {
    let seed = CloudSeed::new(1, rb, starts, rescale);
    let cloud = GpuCloud::new(&gpu.device, &seed);
    let mut done = 0;
    while done < samples {
        let now = 500.min(samples - done);
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        cloud.record_advance(
            &gpu.queue,
            &mut encoder,
            f64::from(done) * fate::SAMPLE_DT,
            now,
        );
        gpu.queue.submit(Some(encoder.finish()));
        done += now;
    }
    cloud.read_back(&gpu.device, &gpu.queue).unwrap().0
}

fn worst_drift(rb: &RigidBody, h: f64, particles: &[[f32; 4]]) -> f64 {
    particles
        .iter()
        .map(|p| {
            let x = [f64::from(p[0]), f64::from(p[1]), f64::from(p[2])];
            (rb.energy(&x) - h).abs() / h
        })
        .fold(0.0, f64::max)
}

/// With the rescale after every step H stays within 1e-5 over t = 1000 in
/// f32; without it the drift is measured and must be larger. The free body
/// (no dissipation) and Case I both.
#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn the_rescale_keeps_h_on_the_gpu() {
    let gpu = gpu();
    for case in [Case::Free, Case::I] {
        let rb = body(case);
        let x0 = [-0.1, 0.2, 0.175];
        let h = rb.energy(&x0);
        let starts = seed(&rb, &x0, 256, Seeding::Level);
        let samples = (1000.0 / fate::SAMPLE_DT) as u32;
        let with = worst_drift(&rb, h, &advance_on_gpu(&gpu, &rb, &starts, samples, true));
        let without = worst_drift(&rb, h, &advance_on_gpu(&gpu, &rb, &starts, samples, false));
        eprintln!(
            "{case:?}: worst |H − h|/h at t = 1000 in f32: {with:.2e} with the rescale, {without:.2e} without"
        );
        assert!(with <= 1e-5, "{case:?}: {with}");
        assert!(without > 2.0 * with, "{case:?}: {without} vs {with}");
    }
}

/// The first frames: the GPU's f32 particles follow the CPU's f64 ones to
/// f32 accuracy.
#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn gpu_and_cpu_particles_agree_on_the_first_frames() {
    let gpu = gpu();
    let rb = body(Case::I);
    let x0 = [-0.1, 0.2, 0.175];
    let starts = seed(&rb, &x0, 500, Seeding::Ball { radius: 0.2 });
    for samples in [1u32, 4] {
        let on_gpu = advance_on_gpu(&gpu, &rb, &starts, samples, true);
        let mut cpu = CpuCloud::new(&rb, starts.clone());
        cpu.advance(u64::from(samples), 1);
        let r = casimir_core::vector::norm(&x0);
        for (i, p) in on_gpu.iter().enumerate() {
            let x = cpu.ensemble.state(i);
            let d = (0..3)
                .map(|k| (f64::from(p[k]) - x[k]).abs())
                .fold(0.0, f64::max);
            assert!(d <= 2e-5 * r, "particle {i} after {samples} samples: {d}");
        }
    }
}

/// The paper's app with a cloud of `n` particles, on a fixed clock of one
/// second a frame.
fn app_with_cloud(n: usize) -> casimir::app::CasimirApp {
    let mut app = casimir::app::CasimirApp::new(casimir_core::Setting::paper()).unwrap();
    app.edit.raw.cloud = casimir::cloud::CloudRequest {
        n,
        ..casimir::cloud::CloudRequest::default()
    };
    app.apply_edit();
    app.clock = casimir::app::Clock::Fixed(1.0);
    app
}

/// The app's GPU cloud end to end: the compute pass runs inside the frames,
/// the statistics come back by the non-blocking read-back, stamped with the
/// cloud time of their copy, and the panel's numbers follow (Case I: the
/// minor axis's two ends only).
#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn the_apps_gpu_cloud_reports_its_statistics() {
    use casimir::cloud::CloudPath;
    let gpu = gpu();
    let mut app = app_with_cloud(2000);
    app.time_scale = 10.0;
    casimir::native::headless::render_app(&gpu, &mut app, (800, 500), 60).unwrap();
    let cloud = app.cloud.as_ref().expect("a cloud");
    assert_eq!(cloud.path, CloudPath::Gpu);
    let t_run = app.r3().unwrap().sim().time();
    assert!(
        cloud.stats_t > 0.5 * t_run && cloud.stats_t <= t_run,
        "statistics of t = {} at run time {t_run}",
        cloud.stats_t
    );
    assert!(cloud.stats.settled() > 0.9, "{:?}", cloud.stats);
    let labels: Vec<String> = cloud.fractions().into_iter().map(|(l, _)| l).collect();
    assert!(labels.iter().all(|l| l == "+3" || l == "-3"), "{labels:?}");
    assert!(
        cloud.history.len() > 3,
        "{} history points",
        cloud.history.len()
    );
}

/// The cloud's compute shaders bind four storage buffers in a stage (the
/// advance: its parameters, the particles, the settle times, the statistics;
/// the splat: particles, colours, keys, tiles). A device that allows three
/// runs the app's cloud on the CPU path, without a validation error; one
/// that allows four, on the GPU path.
#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn the_cloud_computes_only_where_four_storage_buffers_a_stage_are_allowed() {
    use casimir::cloud::CloudPath;
    for (allowed, path) in [(3, CloudPath::Cpu), (4, CloudPath::Gpu)] {
        let gpu = Gpu::with_limits(|l| l.max_storage_buffers_per_shader_stage = allowed)
            .expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)");
        let mut app = app_with_cloud(500);
        casimir::native::headless::render_app(&gpu, &mut app, (400, 300), 5).unwrap();
        let cloud = app.cloud.as_ref().expect("a cloud");
        assert_eq!(cloud.path, path, "{allowed} storage buffers a stage");
    }
}

/// The app's fate map on the GPU path (`FateMapJob::step_gpu`, batches
/// advanced over frames and read back without blocking, another batch
/// where a level's list grew along the boundaries found) gives the CPU
/// path's grids: the first two levels of the paper's Case I map and the
/// first three of Case III at M₀ = 0.6 (where the lists grow), ≥ 99 % of
/// cells the same fate at each.
#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn the_app_fate_map_on_the_gpu_is_the_cpu_map() {
    let gpu = gpu();
    let mut case_iii = casimir_core::Setting::paper();
    case_iii.case = Case::III { m0: 0.6 };
    app_fate_map_on_both_paths(&gpu, casimir_core::Setting::paper(), &[32, 64]);
    // Case III's short rounds (under `GPU_MIN_BATCH` starts) take the CPU.
    let cpu_frames = app_fate_map_on_both_paths(&gpu, case_iii, &[32, 64, 128]);
    assert!(cpu_frames > 0);
}

/// Runs the GPU job and the CPU job through `levels`, checking each level;
/// the GPU job's frames that took the CPU's slice after its first level.
fn app_fate_map_on_both_paths(
    gpu: &Gpu,
    setting: casimir_core::Setting,
    levels: &[usize],
) -> usize {
    use casimir::fate_map::FateMapJob;
    let (mut on_gpu, mut on_cpu) = (FateMapJob::default(), FateMapJob::default());
    let mut cpu_frames = 0;
    for &level in levels {
        let (mut frames, mut gpu_frames) = (0, 0);
        while on_gpu.done.as_ref().is_none_or(|d| d.grid.rows < level) {
            on_gpu.step_gpu(&setting, &gpu.device, &gpu.queue, 0.01);
            frames += 1;
            // (A job's first frame takes the CPU: it sets the level up.)
            if on_gpu.path() == "gpu" {
                gpu_frames += 1;
            } else if on_gpu.done.is_some() {
                cpu_frames += 1;
            }
            assert!(frames < 100_000, "the GPU path stalls at {level}");
        }
        assert!(on_gpu.gpu_error.is_none(), "{:?}", on_gpu.gpu_error);
        assert!(gpu_frames > 0, "{level}: no frame on the GPU");
        while on_cpu.done.as_ref().is_none_or(|d| d.grid.rows < level) {
            on_cpu.step(&setting, 1.0);
        }
        assert_eq!(on_cpu.path(), "cpu");
        let (a, b) = (
            &on_gpu.done.as_ref().unwrap().grid,
            &on_cpu.done.as_ref().unwrap().grid,
        );
        assert_eq!((a.rows, a.cols), (b.rows, b.cols));
        let same = a
            .cells
            .iter()
            .zip(&b.cells)
            .filter(|(x, y)| x.fate == y.fate)
            .count();
        assert!(
            same * 100 >= 99 * a.cells.len(),
            "{level}: {same} of {} cells agree ({frames} frames)",
            a.cells.len()
        );
    }
    cpu_frames
}

/// Every start followed to `t_max` on the GPU with no early end (one
/// submit, no statistics looked at): what the early ends are checked
/// against.
fn gpu_fates_to_t_max(
    gpu: &Gpu,
    body: &RigidBody,
    starts: &[[f64; 3]],
    t_max: f64,
) -> Vec<casimir_core::fate::Outcome> {
    let cloud = GpuCloud::new(&gpu.device, &CloudSeed::new(0, body, starts, true));
    let samples = (t_max / fate::SAMPLE_DT).floor() as u32;
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    cloud.record_advance(&gpu.queue, &mut encoder, 0.0, samples);
    gpu.queue.submit(Some(encoder.finish()));
    let (particles, settle) = cloud.read_back(&gpu.device, &gpu.queue).unwrap();
    casimir::render::fate_batch::outcomes_of(starts, &particles, &settle)
}

/// A fate batch (the app's map) and `gpu_fates` (`casimir fate --device
/// gpu`) stop advancing once the statistics say every start has settled,
/// and their outcomes are then those of the advance to `t_max`: the same
/// fate for every start, the same settling time.
#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn the_gpu_paths_end_once_every_start_has_settled() {
    use casimir::render::fate_batch::FateBatch;
    let gpu = gpu();
    let body = RigidBody::paper();
    let h = body.energy(&casimir_core::simulation::PAPER_X0);
    let starts = casimir_core::fate_grid::grid(&body, h, 64, 128);
    let t_max = 3000.0;
    let mut batch = FateBatch::new(&gpu.device, &body, &starts, t_max);
    let mut frames = 0;
    let outcomes = loop {
        if let Some(r) = batch.step(&gpu.device, &gpu.queue, 0.1) {
            break r.expect("the batch's read-back");
        }
        frames += 1;
        assert!(frames < 10_000, "the batch stalls");
    };
    let (advanced, samples) = batch.progress();
    assert!(batch.all_settled(), "{advanced} of {samples} samples");
    assert!(
        advanced * 3 < samples,
        "advanced {advanced} of {samples} samples, in {frames} frames"
    );
    let (early, reached) =
        casimir::native::headless::gpu_fates_timed(&gpu, &body, &starts, t_max).unwrap();
    assert!(reached.t < t_max / 3.0, "{reached:?}");
    let full = gpu_fates_to_t_max(&gpu, &body, &starts, t_max);
    for (name, outcomes) in [("the batch", &outcomes), ("gpu_fates", &early)] {
        for (a, b) in outcomes.iter().zip(&full) {
            assert_eq!(a.fate, b.fate, "{name}: {:?}", a.start);
            assert!(
                (a.t_settle - b.t_settle).abs() < 1e-3,
                "{name}: {a:?} vs {b:?}"
            );
        }
    }
}

/// The app's cloud on ℝⁿ on the GPU (`#rn=heavy-top&cloud=…`): the system's
/// formulas and field compiled to WGSL run inside the frames, the
/// statistics come back, and the shares per Staude rotation are those of
/// the CPU's cloud of the same starts at the same time (f32 RK4 against
/// f64, within 5 points).
#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn the_apps_cloud_on_rn_runs_on_the_gpu_as_on_the_cpu() {
    use casimir::cloud::CloudPath;
    let gpu = gpu();
    let mut app = casimir::app::CasimirApp::paper();
    app.load_hash("#rn=heavy-top&cloud=500&seed=ball:1");
    app.clock = casimir::app::Clock::Fixed(1.0);
    casimir::native::headless::render_app(&gpu, &mut app, (800, 500), 90).unwrap();
    let cloud = app.cloud.as_ref().expect("a cloud");
    assert_eq!(cloud.path, CloudPath::Gpu, "{:?}", cloud.gpu_refused);
    assert!(cloud.is_rn());
    let t = cloud.stats_t;
    assert!(t > 20.0, "statistics of t = {t}");
    let rn = app.rn().unwrap();
    let mut cpu = casimir_core::rn_ensemble::RnCloud::new(
        std::sync::Arc::clone(&rn.system),
        &rn.setting.x0,
        1.0,
        500,
        &rn.critical,
    );
    cpu.advance((t / casimir_core::fate::SAMPLE_DT).round() as u64);
    let labels = cpu.target_labels();
    let stats = cpu.stats();
    let gpu_shares = cloud.fractions();
    assert!(
        !gpu_shares.is_empty() && cloud.stats.settled() > 0.3,
        "{gpu_shares:?}"
    );
    for (j, label) in labels.iter().enumerate() {
        let on_cpu = stats.counts[j + 1] as f64 / cpu.len() as f64;
        let on_gpu = gpu_shares
            .iter()
            .find(|(l, _)| l == label)
            .map_or(0.0, |(_, f)| *f);
        assert!(
            (on_cpu - on_gpu).abs() <= 0.05,
            "{label} at t = {t}: {on_cpu} on the CPU, {on_gpu} on the GPU ({gpu_shares:?})"
        );
    }
}
