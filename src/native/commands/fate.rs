//! `casimir fate`: where every start of a lattice on the energy level ends,
//! with its settling time, and (with `--out`) the fate map drawn.

use clap::Args;

use crate::native::flags::image_path;
use crate::native::output::{CliError, write_stdout};
use crate::native::setting_flags::{
    Device, Format, SettingFlags, parse_size, setting_with_warnings,
};
use crate::setting::params;

/// Arguments of `casimir fate`.
#[derive(Args, Debug)]
pub struct FateArgs {
    /// The setting: its x0 fixes the energy level (its integrator flags are
    /// ignored: DP5(4) at rtol 1e-9 classifies).
    #[command(flatten)]
    setting: SettingFlags,
    /// Number of starts on the level (a Fibonacci lattice).
    #[arg(long, default_value_t = 20_000, value_parser = params::count, allow_hyphen_values = true)]
    n: u64,
    /// The longest time a start is followed.
    #[arg(long, default_value_t = 3000.0, value_parser = params::positive, allow_hyphen_values = true)]
    t_max: f64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    format: Format,
    /// Compute on the `cpu` (f64 DP5(4), rtol 1e-9) or the `gpu` (the
    /// cloud's f32 RK4 compute shader).
    #[arg(long, value_enum, default_value_t = Device::Cpu)]
    device: Device,
    /// Also draw the fate map on the energy ellipsoid to this PNG, as the
    /// app shows it (the starts at the vertices of its 48 × 96 mesh, on the
    /// CPU).
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    /// Size of the PNG, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size, allow_hyphen_values = true)]
    size: (u32, u32),
    /// The graphics API to draw with: `vulkan`, `gl`, `metal`, `dx12`, or
    /// `any` (wgpu's choice, honouring `WGPU_BACKEND`).
    #[arg(long, value_enum, default_value_t = crate::native::headless::Backend::Any)]
    backend: crate::native::headless::Backend,
}

/// The most starts `casimir fate` takes.
pub const MAX_FATE_POINTS: u64 = 2_000_000;

/// `casimir fate`: the lattice, each start's fate and settling time, and one
/// summary line (counts per fate, time taken) on stderr.
pub(crate) fn fate(args: &FateArgs) -> Result<(), CliError> {
    use casimir_core::fate::{lattice, map};
    args.setting.rigid_body_only("fate")?;
    let setting = setting_with_warnings(&args.setting)?;
    if args.n > MAX_FATE_POINTS {
        return Err(CliError::Usage(format!(
            "--n: {} starts is more than the limit of {MAX_FATE_POINTS}",
            args.n
        )));
    }
    let body = setting.body().map_err(|e| CliError::Usage(e.to_string()))?;
    let h = body.energy(&setting.x0);
    if h <= 0.0 {
        return Err(CliError::Usage(
            "--x0: the energy level H(x0) is 0 (x0 = 0): there is no ellipsoid to map".to_owned(),
        ));
    }
    if let Some(out) = &args.out {
        image_path("--out", out).map_err(CliError::Usage)?;
    }
    let start = std::time::Instant::now();
    let starts = lattice(&body, h, args.n as usize);
    let (outcomes, device) = match args.device {
        Device::Cpu => {
            let threads = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
            (
                map(&body, &starts, args.t_max, threads),
                format!("{threads} CPU threads"),
            )
        }
        Device::Gpu => {
            let gpu = crate::native::headless::Gpu::on(args.backend)?;
            let (outcomes, rate) =
                crate::native::headless::gpu_fates_timed(&gpu, &body, &starts, args.t_max)?;
            (
                outcomes,
                format!("{} ({rate:.3e} particle-steps/s)", gpu.describe()),
            )
        }
    };
    let seconds = start.elapsed().as_secs_f64();
    write_stdout(|out| match args.format {
        Format::Csv => crate::export::write_fates_csv(out, &outcomes),
        Format::Json => {
            let points: Vec<serde_json::Value> = outcomes
                .iter()
                .enumerate()
                .map(|(i, o)| {
                    serde_json::json!({
                        "i": i, "x": o.start, "fate": o.fate.label(), "t_settle": o.t_settle,
                    })
                })
                .collect();
            let doc = serde_json::json!({
                "case": setting.case.name(), "inertia": setting.inertia, "x0": setting.x0,
                "m0": setting.case.m0(), "gain": setting.gain, "h": h, "t_max": args.t_max,
                "points": points,
            });
            serde_json::to_writer(&mut *out, &doc).map_err(std::io::Error::other)?;
            writeln!(out)
        }
    })?;
    // The picture before the summary: a failure is then one line alone.
    let mut wrote = None;
    if let Some(out) = &args.out {
        let gpu = crate::native::headless::Gpu::on(args.backend)?;
        let image = crate::native::headless::fate_map_image(&gpu, setting, args.t_max, args.size)?;
        image
            .save(out)
            .map_err(|e| CliError::Failed(anyhow::anyhow!("writing {}: {e}", out.display())))?;
        wrote = Some(format!(
            "casimir: wrote the fate map to {} on {}",
            out.display(),
            gpu.describe()
        ));
    }
    let summary = casimir_core::fate::summary(&outcomes);
    let counts: Vec<String> = summary
        .counts
        .iter()
        .map(|(l, n)| format!("{l} {n}"))
        .collect();
    let median = summary
        .median_t_settle
        .map_or("—".to_owned(), |t| format!("{t}"));
    eprintln!(
        "casimir: {} starts on H = {h:.6}: {}; {:.1} % settled, median t_settle {median}; {seconds:.2} s on {device}",
        outcomes.len(),
        counts.join(", "),
        100.0 * summary.settled
    );
    if let Some(line) = wrote {
        eprintln!("{line}");
    }
    Ok(())
}
