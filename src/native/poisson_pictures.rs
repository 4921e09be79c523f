//! The pictures of a system on ℝⁿ: `screenshot` (the structure's views, a
//! top on its pivot beside its Π and Γ, or with `--ui` the whole app) and
//! `fate --out` (each start a dot in its fate's colour). Each renders
//! through [`crate::native::headless`] and its blank-view guard.

use casimir_core::Method;
use casimir_core::poisson::PoissonSystem;
use casimir_core::poisson::equilibria::Critical;
use casimir_core::poisson_run::sample_poisson;

use super::output::CliError;
use super::poisson_cli::{Chosen, Level, level, usage};
use crate::setting::params;

/// Where `fate --out` on ℝⁿ draws, and how large.
pub struct FatePicture<'a> {
    /// `--out`.
    pub out: &'a std::path::Path,
    /// `--size`.
    pub size: (u32, u32),
    /// `--backend`.
    pub backend: crate::native::headless::Backend,
}

/// The fate map on ℝⁿ as a picture: the structure's views (Π and Γ for
/// se(3), a and b for so(4)), each start a dot in its fate's colour and each
/// critical point reached a larger one ([`crate::scene::poisson::fates_view`]).
pub(crate) fn draw_fates(
    chosen: &Chosen,
    starts: &[(Vec<f64>, Option<usize>)],
    critical: &[Vec<f64>],
    picture: &FatePicture<'_>,
) -> Result<(), CliError> {
    use crate::render::{View3d, ViewRect};
    let triples = crate::scene::poisson::triples(&chosen.structure, chosen.system.names(), None);
    let gpu = crate::native::gpu::Gpu::open(picture.backend, |_| {})?;
    let full = ViewRect::full(picture.size);
    let rects: Vec<ViewRect> = if triples.len() == 2 {
        let (l, r) = crate::scene::layout(full);
        vec![l, r]
    } else {
        vec![full]
    };
    let options = crate::scene::SceneOptions::default();
    let views: Vec<View3d> = triples
        .iter()
        .zip(&rects)
        .map(|(triple, rect)| {
            let mut view = View3d::default();
            crate::scene::poisson::fates_view(
                &mut view,
                starts,
                critical,
                triple,
                &crate::app::default_momentum_camera(),
                *rect,
                &options,
            );
            view
        })
        .collect();
    let pairs: Vec<(ViewRect, &View3d)> = rects.iter().copied().zip(&views).collect();
    let image = crate::native::headless::render_built(&gpu, &pairs, picture.size)?;
    image
        .save(picture.out)
        .map_err(|e| CliError::Failed(anyhow::anyhow!("writing {}: {e}", picture.out.display())))?;
    let titles: Vec<&str> = triples.iter().map(|t| t.title.as_str()).collect();
    eprintln!(
        "casimir: wrote {} ({}, a dot a start in its fate's colour: eq1 blue, eq2 orange, eq3 green, eq4 red, none grey) on {}",
        picture.out.display(),
        titles.join(" | "),
        gpu.describe()
    );
    Ok(())
}

/// What `screenshot` on ℝⁿ draws.
pub struct Shot<'a> {
    /// The time drawn.
    pub t: f64,
    /// The integrator.
    pub method: Method,
    /// The step budget.
    pub max_steps: u64,
    /// The image size.
    pub size: (u32, u32),
    /// `--coords`.
    pub coords: Option<&'a str>,
    /// `--out`.
    pub out: &'a std::path::Path,
    /// The graphics API.
    pub backend: crate::native::headless::Backend,
    /// `--limits`: the adapter's own, or the page's WebGL2 (no compute).
    pub limits: crate::native::headless::DeviceLimits,
    /// `--ui`: the whole app, with these fields (the integrator's and the
    /// gain) beside the system.
    pub ui: Option<crate::setting::params::RawSetting>,
    /// `--cloud` (N 0: none), advanced to `t` (on the GPU where its
    /// `device` is `Auto`: `--device gpu`, else on the CPU); drawn in the
    /// first triple's view.
    pub cloud: crate::cloud::CloudRequest,
    /// `--frames N --every DT`: N pictures at `t, t + DT, …` from one run,
    /// written into the directory `out` as `frame-0000.png`, …
    pub frames: Option<(u64, f64)>,
}

/// Samples a screenshot's trajectory is drawn from.
const SHOT_SAMPLES: usize = 4000;

/// `casimir screenshot --ui` on ℝⁿ: the whole app at `t`
/// ([`crate::native::headless::screenshot_rn_app`]), written to `--out`.
fn screenshot_ui(
    chosen: &Chosen,
    shot: &Shot<'_>,
    raw: &crate::setting::params::RawSetting,
    asked: Option<[usize; 3]>,
) -> Result<(), CliError> {
    let raw = crate::setting::params::RawSetting {
        rn: Some(crate::setting::rn::RnSetting {
            spec: chosen.spec.clone(),
            structure: chosen.structure.clone(),
            x0: chosen.x0.clone(),
            coords: asked,
            preset: chosen.preset.map(|p| p.key),
        }),
        cloud: shot.cloud,
        ..raw.clone()
    };
    let gpu = crate::native::gpu::Gpu::open(shot.backend, |l| shot.limits.apply(l))?;
    let image = crate::native::headless::screenshot_rn_app(&gpu, raw, shot.t, shot.size)?;
    image
        .save(shot.out)
        .map_err(|e| CliError::Failed(anyhow::anyhow!("writing {}: {e}", shot.out.display())))?;
    eprintln!(
        "casimir: wrote {} ({}x{}, the app at t = {}) on {}",
        shot.out.display(),
        shot.size.0,
        shot.size.1,
        shot.t,
        gpu.describe()
    );
    Ok(())
}

/// `--coords NAME,NAME,NAME` as three variables of `s` (`None`: not given).
fn asked_coords(s: &PoissonSystem, coords: Option<&str>) -> Result<Option<[usize; 3]>, CliError> {
    Ok(match coords {
        None => None,
        Some(text) => {
            let index = |name: &str| {
                s.names()
                    .iter()
                    .position(|v| v == name.trim())
                    .ok_or_else(|| {
                        usage(format!(
                            "--coords: '{}' is not a variable ({})",
                            params::shown(name),
                            s.names().join(", ")
                        ))
                    })
            };
            let parts: Vec<&str> = text.split(',').collect();
            let [a, b, c] = parts.as_slice() else {
                return Err(usage(format!(
                    "--coords: expected three variable names, got '{}'",
                    params::shown(text)
                )));
            };
            Some([index(a)?, index(b)?, index(c)?])
        }
    })
}

/// The cloud's shares at its time, on stderr.
fn report_cloud(cloud: &crate::cloud::Cloud) {
    let shares: Vec<String> = cloud
        .fractions()
        .iter()
        .map(|(label, f)| format!("{label} {:.1}%", 100.0 * f))
        .collect();
    eprintln!(
        "casimir: the cloud, {} particles at t = {}: {}; not yet {:.1}% (on the {})",
        cloud.len(),
        cloud.t(),
        if shares.is_empty() {
            "none settled".to_owned()
        } else {
            shares.join(", ")
        },
        100.0 * (1.0 - cloud.stats.settled()),
        match cloud.path {
            crate::cloud::CloudPath::Gpu => "GPU",
            crate::cloud::CloudPath::Cpu => "CPU",
        }
    );
}

/// The screenshot's cloud (none for `--cloud 0`): on the GPU where its
/// request says `Auto` (`--device gpu`; an adapter that computes, and
/// formulas that compile to WGSL, or a usage error naming the flag), else
/// on the CPU; drawn in the first triple's coordinates.
fn rn_cloud(
    chosen: &Chosen,
    shot: &Shot<'_>,
    gpu: &crate::native::gpu::Gpu,
    critical: &[Critical],
    triples: &[crate::scene::poisson::Triple],
) -> Result<Option<crate::cloud::Cloud>, CliError> {
    if shot.cloud.n == 0 {
        return Ok(None);
    }
    let wants_gpu = shot.cloud.device == crate::cloud::DeviceChoice::Auto;
    if wants_gpu {
        crate::native::gpu_fates::require_compute(gpu)?;
    }
    let system = std::sync::Arc::new(chosen.system.clone());
    let shown = triples
        .first()
        .map_or([Some(0), Some(1), Some(2)], |t| t.coords);
    let cloud = crate::cloud::Cloud::rn(
        &system,
        &chosen.x0,
        critical,
        shot.cloud,
        (wants_gpu, shown),
        false,
    )
    .map_err(usage)?;
    if let (true, Some(why)) = (wants_gpu, &cloud.gpu_refused) {
        // The cloud's own reason ends in what the app does (the CPU path);
        // the command refuses instead.
        let why = why.trim_end_matches(": the cloud runs on the CPU");
        return Err(usage(format!("--device gpu: {why}; use --device cpu")));
    }
    Ok(Some(cloud))
}

/// `casimir screenshot` on ℝⁿ: the run to `t` in the structure's views
/// ([`crate::scene::poisson`]), side by side, written to `--out`.
///
/// # Errors
/// A bad `--coords`, a failed step, no GPU, or a blank view.
pub fn screenshot(chosen: &Chosen, shot: &Shot<'_>) -> Result<(), CliError> {
    let s = &chosen.system;
    let asked = asked_coords(s, shot.coords)?;
    if let Some(raw) = &shot.ui {
        return screenshot_ui(chosen, shot, raw, asked);
    }
    let (count, every) = shot.frames.unwrap_or((1, 0.0));
    let frame_t = |i: u64| shot.t + every * i as f64;
    let t_last = frame_t(count.saturating_sub(1));
    // A fine grid to the last frame, and every frame's time exactly.
    let mut times: Vec<f64> = (0..=SHOT_SAMPLES)
        .map(|i| t_last * i as f64 / SHOT_SAMPLES as f64)
        .chain((0..count).map(frame_t))
        .collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let run = sample_poisson(s, &chosen.x0, shot.method, &times, shot.max_steps);
    if let Some(e) = run.error {
        return Err(CliError::Failed(anyhow::anyhow!(
            "integration stopped: {e}"
        )));
    }
    let Level { critical, .. } = level(chosen);
    let triples = crate::scene::poisson::triples(&chosen.structure, s.names(), asked);
    let gpu = crate::native::gpu::Gpu::open(shot.backend, |l| shot.limits.apply(l))?;
    let top = chosen.structure == "se3" && asked.is_none() && triples.len() == 2;
    let attitudes = if top {
        casimir_core::top_attitude::of_samples(s, &run.rows, None).rotations
    } else {
        Vec::new()
    };
    let mut cloud = rn_cloud(chosen, shot, &gpu, &critical, &triples)?;
    let on_gpu = cloud
        .as_ref()
        .is_some_and(|c| c.path == crate::cloud::CloudPath::Gpu);
    // One renderer for every frame: a GPU cloud advances in it.
    let mut renderer = crate::native::headless::renderer(&gpu);
    for i in 0..count {
        let t = frame_t(i);
        let shown = run
            .rows
            .iter()
            .take_while(|r| r.t <= t + 1e-9)
            .count()
            .max(1);
        let frame = Frame {
            rows: &run.rows[..shown],
            attitudes: attitudes.get(..shown).unwrap_or(&[]),
            critical: &critical,
            triples: &triples,
            top,
            size: shot.size,
        };
        if let Some(cloud) = &mut cloud {
            cloud.advance_to(t);
            if on_gpu && i + 1 == count {
                // The last frame reads the counts back, for the report.
                cloud.read_stats_next();
            }
        }
        let image = frame.render(&gpu, &mut renderer, cloud.as_mut())?;
        if on_gpu && let Some(cloud) = &mut cloud {
            // A read-back is taken as soon as it lands: one left waiting
            // would hold back every later copy, the last frame's too.
            if let Some((id, t, stats)) = renderer.take_cloud_stats() {
                cloud.receive(id, t, &stats);
            }
        }
        let path = match shot.frames {
            Some(_) => shot.out.join(format!("frame-{i:04}.png")),
            None => shot.out.to_path_buf(),
        };
        image
            .save(&path)
            .map_err(|e| CliError::Failed(anyhow::anyhow!("writing {}: {e}", path.display())))?;
    }
    if let Some(cloud) = &mut cloud {
        if on_gpu {
            let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
            if let Some((id, t, stats)) = renderer.take_cloud_stats() {
                cloud.receive(id, t, &stats);
            }
        }
        report_cloud(cloud);
    }
    let mut titles: Vec<&str> = triples.iter().map(|t| t.title.as_str()).collect();
    if top {
        titles.insert(0, "the top on its pivot");
    }
    let what = match shot.frames {
        Some((n, _)) => format!("{n} frames into"),
        None => "the picture".to_owned(),
    };
    eprintln!(
        "casimir: wrote {what} {} ({}x{}, {}) on {}",
        shot.out.display(),
        shot.size.0,
        shot.size.1,
        titles.join(" | "),
        gpu.describe()
    );
    Ok(())
}

/// One picture of a run on ℝⁿ: its samples and attitudes up to the frame's
/// time, in the structure's views (the top on its pivot beside its Π and
/// Γ, as the app lays them out).
struct Frame<'a> {
    rows: &'a [casimir_core::poisson_run::PoissonSample],
    attitudes: &'a [glam::DQuat],
    critical: &'a [Critical],
    triples: &'a [crate::scene::poisson::Triple],
    top: bool,
    size: (u32, u32),
}

impl Frame<'_> {
    fn render(
        &self,
        gpu: &crate::native::gpu::Gpu,
        renderer: &mut crate::render::Renderer,
        mut cloud: Option<&mut crate::cloud::Cloud>,
    ) -> Result<image::RgbaImage, CliError> {
        use crate::render::{View3d, ViewRect};
        let full = ViewRect::full(self.size);
        let options = crate::scene::SceneOptions::default();
        let camera = crate::app::default_momentum_camera();
        let mut views: Vec<View3d> = Vec::new();
        let rects: Vec<ViewRect> = if self.top {
            let (left, right) = crate::scene::layout(full);
            let (upper, lower) = crate::scene::poisson::halves(right, false);
            let mut view = View3d::default();
            crate::scene::poisson::top_view(
                &mut view,
                self.rows,
                self.attitudes,
                &camera,
                left,
                &options,
            );
            views.push(view);
            vec![left, upper, lower]
        } else if self.triples.len() == 2 {
            let (l, r) = crate::scene::layout(full);
            vec![l, r]
        } else {
            vec![full]
        };
        for (i, (triple, rect)) in self.triples.iter().zip(&rects[views.len()..]).enumerate() {
            let mut view = View3d::default();
            let scale = crate::scene::poisson::poisson_view(
                &mut view,
                self.rows,
                self.critical,
                triple,
                &camera,
                *rect,
                &options,
            );
            if let (0, Some(cloud)) = (i, cloud.as_deref_mut()) {
                cloud.draw_rn_into(&mut view, triple.coords, scale, 1.0);
            }
            views.push(view);
        }
        let pairs: Vec<(ViewRect, &View3d)> = rects.iter().copied().zip(&views).collect();
        Ok(crate::native::headless::render_built_on(
            gpu, renderer, &pairs, self.size,
        )?)
    }
}
