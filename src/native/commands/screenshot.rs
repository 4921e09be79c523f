//! `casimir screenshot`: the 3D views (or the whole window) at a time, one
//! PNG or a numbered sequence, drawn headless on the adapter asked for.

use casimir_core::Setting;
use clap::Args;

use crate::native::flags::{DEFAULT_MAX_STEPS, fixed_step_budget, has_image_extension, image_path};
use crate::native::output::CliError;
use crate::native::setting_flags::{Device, SettingFlags, parse_size, setting_with_warnings};
use crate::setting::params;

/// Arguments of `casimir screenshot`.
#[derive(Args, Debug)]
pub struct ScreenshotArgs {
    /// The setting.
    #[command(flatten)]
    pub setting: SettingFlags,
    /// Output PNG.
    #[arg(long)]
    pub out: std::path::PathBuf,
    /// A system on ℝⁿ: three of its variables to draw, comma-separated
    /// (default: the structure's own views, or the first three).
    #[arg(long)]
    pub coords: Option<String>,
    /// Image size WIDTHxHEIGHT, each between 16 and 4096.
    #[arg(long, default_value = "1280x720", value_parser = parse_size, allow_hyphen_values = true)]
    pub size: (u32, u32),
    /// Draw the whole window (panel and plots), not only the 3D views.
    #[arg(long)]
    pub ui: bool,
    /// Simulated time at which to draw.
    #[arg(long, default_value_t = 60.0, value_parser = params::number, allow_hyphen_values = true)]
    pub t: f64,
    /// The most integrator steps taken to reach `--t`.
    #[arg(long, default_value_t = DEFAULT_MAX_STEPS, value_parser = params::count, allow_hyphen_values = true)]
    pub max_steps: u64,
    /// Draw a cloud of N particles advanced to `--t` (0: none).
    #[arg(long, default_value_t = 0, value_parser = crate::cloud::parse_count, allow_hyphen_values = true)]
    pub cloud: usize,
    /// Where the cloud starts: `level` (the whole energy level) or `ball:R`.
    #[arg(long, default_value = "level", value_parser = crate::cloud::parse_seeding, allow_hyphen_values = true)]
    pub seed: casimir_core::cloud::Seeding,
    /// Colour the cloud by `fate`, `c0` or `start`.
    #[arg(long, default_value = "fate", value_parser = crate::cloud::CloudColoring::parse, allow_hyphen_values = true)]
    pub color: crate::cloud::CloudColoring,
    /// Run the cloud on the `cpu` (f64, reproducible) or the `gpu` (f32 compute).
    #[arg(long, value_enum, default_value_t = Device::Cpu)]
    pub device: Device,
    /// Write a sequence of N frames instead of one: `--out` is then a
    /// directory, which gets frame-0000.png, frame-0001.png, … from `--t` on.
    #[arg(long, default_value_t = 1, value_parser = params::count, allow_hyphen_values = true)]
    pub frames: u64,
    /// Simulated time between two frames of a sequence.
    #[arg(long, default_value_t = 1.0, value_parser = params::positive, allow_hyphen_values = true)]
    pub every: f64,
    /// The graphics API to draw with: `vulkan`, `gl`, `metal`, `dx12`, or
    /// `any` (wgpu's choice, honouring `WGPU_BACKEND`).
    #[arg(long, value_enum, default_value_t = crate::native::headless::Backend::Any)]
    pub backend: crate::native::headless::Backend,
    /// The device limits: `adapter` (what the cloud's compute needs, where
    /// the adapter computes) or `webgl2` (as the page's WebGL2 path: no
    /// compute, the cloud on the CPU drawn as sprites).
    #[arg(long, value_enum, default_value_t = crate::native::headless::DeviceLimits::Adapter)]
    pub limits: crate::native::headless::DeviceLimits,
}

/// The most frames `casimir screenshot --frames` writes.
pub const MAX_FRAMES: u64 = 100_000;

/// `casimir screenshot`: validates the flags, renders through
/// [`crate::native::headless::screenshot`] and writes the PNG.
pub(crate) fn screenshot(args: &ScreenshotArgs) -> Result<(), CliError> {
    let setting = setting_with_warnings(&args.setting)?;
    if args.t < 0.0 {
        return Err(CliError::Usage(format!("--t: {} must be ≥ 0", args.t)));
    }
    if let Some(chosen) = args.setting.poisson_system()? {
        let frames = (args.frames > 1).then_some((args.frames, args.every));
        if frames.is_some() {
            if args.ui {
                return Err(CliError::Usage(
                    "--frames: a sequence draws the 3D views only (no --ui)".to_owned(),
                ));
            }
            frames_directory(args)?;
        } else {
            image_path("--out", &args.out).map_err(CliError::Usage)?;
        }
        return crate::native::poisson_pictures::screenshot(
            &chosen,
            &crate::native::poisson_pictures::Shot {
                t: args.t,
                method: setting.method,
                max_steps: args.max_steps,
                size: args.size,
                coords: args.coords.as_deref(),
                out: &args.out,
                backend: args.backend,
                limits: args.limits,
                ui: args.ui.then(|| args.setting.raw()),
                cloud: crate::cloud::CloudRequest {
                    n: args.cloud,
                    seeding: args.seed,
                    coloring: args.color,
                    device: if args.device == Device::Gpu {
                        crate::cloud::DeviceChoice::Auto
                    } else {
                        crate::cloud::DeviceChoice::Cpu
                    },
                },
                frames,
            },
        );
    }
    if let Some(coords) = &args.coords {
        return Err(CliError::Usage(format!(
            "--coords: '{}' picks coordinates of a system on R^n (--vars, --algebra or --preset)",
            params::shown(coords)
        )));
    }
    fixed_step_budget(&setting, args.t, 0, args.max_steps).map_err(CliError::Usage)?;
    if args.frames > 1 {
        return frame_sequence(args, setting);
    }
    image_path("--out", &args.out).map_err(CliError::Usage)?;
    let options = crate::native::headless::ScreenshotOptions {
        size: args.size,
        ui: args.ui,
        t: args.t,
        max_steps: args.max_steps,
        cloud: crate::cloud::CloudRequest {
            n: args.cloud,
            seeding: args.seed,
            coloring: args.color,
            device: crate::cloud::DeviceChoice::Auto,
        },
        cloud_gpu: args.device == Device::Gpu,
        system: args.setting.raw().system,
        backend: args.backend,
        limits: args.limits,
    };
    let (image, adapter) = crate::native::headless::screenshot(setting, &options)?;
    image
        .save(&args.out)
        .map_err(|e| CliError::Failed(anyhow::anyhow!("writing {}: {e}", args.out.display())))?;
    eprintln!(
        "casimir: wrote {} ({}x{}) on {adapter}",
        args.out.display(),
        args.size.0,
        args.size.1,
    );
    Ok(())
}

/// `--frames N`: at most [`MAX_FRAMES`], written into the directory `--out`
/// (made here), which must not look like an image file's name.
fn frames_directory(args: &ScreenshotArgs) -> Result<(), CliError> {
    if args.frames > MAX_FRAMES {
        return Err(CliError::Usage(format!(
            "--frames: {} is more than the limit of {MAX_FRAMES}",
            args.frames
        )));
    }
    if has_image_extension(&args.out) {
        return Err(CliError::Usage(format!(
            "--out: a sequence of {} frames is written into a directory, and {} names an image file; give a directory such as {}",
            args.frames,
            args.out.display(),
            args.out.with_extension("").display()
        )));
    }
    std::fs::create_dir_all(&args.out).map_err(|e| {
        CliError::Usage(format!(
            "--out: cannot make the directory {}: {e}",
            args.out.display()
        ))
    })
}

/// `casimir screenshot --frames N --every DT --out DIR`: the 3D views at
/// `t, t + DT, …`, numbered, from one run.
fn frame_sequence(args: &ScreenshotArgs, setting: Setting) -> Result<(), CliError> {
    if args.ui || args.cloud > 0 {
        return Err(CliError::Usage(
            "--frames: a sequence draws the 3D views only (no --ui, no --cloud)".to_owned(),
        ));
    }
    frames_directory(args)?;
    let t_last = args.t + args.every * (args.frames - 1) as f64;
    fixed_step_budget(&setting, t_last, 0, args.max_steps).map_err(CliError::Usage)?;
    let spec = args.setting.raw().system;
    let (written, adapter) = crate::native::headless::frames(
        setting,
        spec.as_ref(),
        args.t,
        args.every,
        args.frames,
        args.size,
        args.max_steps,
        &args.out,
        args.backend,
    )?;
    eprintln!(
        "casimir: wrote {written} frames ({}x{}) to {} on {adapter}",
        args.size.0,
        args.size.1,
        args.out.display()
    );
    Ok(())
}
