//! `casimir simulate`: a run sampled at the times asked, as CSV or JSON on
//! stdout, with one summary line on stderr.

use std::io::Write;

use casimir_core::Sample;
use casimir_core::Setting;
use clap::Args;

use crate::native::flags::{DEFAULT_MAX_STEPS, fixed_step_budget};
use crate::native::output::{CliError, print_work, write_stdout};
use crate::native::setting_flags::{Format, SettingFlags, setting_with_warnings};
use crate::setting::params;
use crate::setting::sampling::Sampling;

#[derive(Args, Debug)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub(crate) setting: SettingFlags,
    /// End time of the run.
    #[arg(long, default_value_t = 200.0, value_parser = params::number, allow_hyphen_values = true)]
    t_end: f64,
    /// Output times, comma-separated (default: every 1 time unit).
    #[arg(long, value_delimiter = ',', value_parser = params::number, allow_hyphen_values = true, conflicts_with = "every")]
    samples: Option<Vec<f64>>,
    /// Output every DT time units.
    #[arg(long, value_parser = params::positive, allow_hyphen_values = true)]
    every: Option<f64>,
    /// Rows per time unit (1 to 1000: t = 0, 1/N, 2/N, … and t-end), or
    /// `steps` for every step the integrator kept, as the viewer's exports
    /// sample; the JSON's `sampling` and the closing line on stderr
    /// then say how it was sampled.
    #[arg(long, value_parser = Sampling::parse, conflicts_with_all = ["samples", "every"])]
    rate: Option<Sampling>,
    /// The most integrator steps the run may take; a run that needs more stops
    /// with a message (a fixed-step run that needs more is refused at once).
    #[arg(long, default_value_t = DEFAULT_MAX_STEPS, value_parser = params::count, allow_hyphen_values = true)]
    max_steps: u64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    format: Format,
}

fn sample_times(args: &SimulateArgs) -> Result<Vec<f64>, CliError> {
    match (&args.samples, args.every) {
        (Some(list), _) => {
            if let Some(bad) = list.iter().find(|&&t| t < 0.0 || t > args.t_end) {
                return Err(CliError::Usage(format!(
                    "--samples: {bad} is outside [0, t-end = {}]",
                    args.t_end
                )));
            }
            if list.len() > MAX_SAMPLES {
                return Err(CliError::Usage(format!(
                    "--samples: {} times is more than the limit of {MAX_SAMPLES}",
                    list.len()
                )));
            }
            let mut sorted = list.clone();
            sorted.sort_by(f64::total_cmp);
            Ok(sorted)
        }
        (None, given) => {
            let every = given.unwrap_or(1.0);
            let n = (args.t_end / every).floor();
            if n >= MAX_SAMPLES as f64 {
                let n = casimir_core::error::number(n + 1.0);
                let t_end = casimir_core::error::number(args.t_end);
                return Err(CliError::Usage(match given {
                    Some(_) => format!(
                        "--every {}: {n} samples up to --t-end {t_end} is more than the limit of {MAX_SAMPLES}; choose a larger --every",
                        casimir_core::error::number(every)
                    ),
                    None => format!(
                        "--t-end {t_end}: {n} samples at one per time unit is more than the limit of {MAX_SAMPLES}; give --every or --samples"
                    ),
                }));
            }
            Ok((0..=n as usize).map(|i| i as f64 * every).collect())
        }
    }
}

/// The most output rows `simulate` writes (about 1 GB of CSV).
pub const MAX_SAMPLES: usize = 10_000_000;

pub(crate) fn simulate(args: &SimulateArgs) -> Result<(), CliError> {
    let setting = setting_with_warnings(&args.setting)?;
    if let Some(chosen) = args.setting.poisson_system()? {
        // --rate: the viewer's export of the run (crate::export::rn_times).
        let times = match args.rate {
            Some(sampling) => crate::export::rn_times(args.t_end.max(0.0), sampling)
                .map_err(|e| CliError::Usage(format!("--rate {}: {e}", sampling.name())))?,
            None => sample_times(args)?,
        };
        let t_last = times.last().copied().unwrap_or(0.0);
        fixed_step_budget(&setting, t_last, times.len(), args.max_steps)
            .map_err(CliError::Usage)?;
        let json = args.format == Format::Json;
        return crate::native::poisson_cli::simulate(
            &chosen,
            setting.method,
            &times,
            args.max_steps,
            json,
        );
    }
    if let Some(sampling) = args.rate {
        return simulate_at_rate(args, setting, sampling);
    }
    if let Some(system) = args.setting.custom_system()? {
        let times = sample_times(args)?;
        let t_last = times.last().copied().unwrap_or(0.0);
        fixed_step_budget(&setting, t_last, times.len(), args.max_steps)
            .map_err(CliError::Usage)?;
        let json = args.format == Format::Json;
        return crate::native::custom_cli::simulate(setting, system, &times, args.max_steps, json);
    }
    if args.t_end < 0.0 {
        return Err(CliError::Usage(format!(
            "--t-end: {} must be ≥ 0",
            args.t_end
        )));
    }
    let times = sample_times(args)?;
    // A fixed-step run's work is known: refuse at once if it cannot fit.
    let t_last = times.last().copied().unwrap_or(0.0);
    fixed_step_budget(&setting, t_last, times.len(), args.max_steps).map_err(CliError::Usage)?;
    let body = setting.body().map_err(|e| CliError::Usage(e.to_string()))?;
    // The run is the core's one door (casimir_core::unified::simulate), as
    // the Python package's.
    let run = casimir_core::unified::simulate(
        &casimir_core::unified::System::RigidBody(body),
        &setting.x0,
        setting.method,
        &times,
        args.max_steps,
    )
    .map_err(|e| CliError::Usage(e.to_string()))?;
    let failure = run.failure(&setting.method);
    let rows = run.samples();
    write_stdout(|out| match args.format {
        Format::Csv => write_csv(out, &rows),
        Format::Json => write_json(out, &setting, &rows, failure.as_deref()),
    })?;
    if let Some(message) = failure {
        return Err(CliError::Failed(anyhow::anyhow!(message)));
    }
    print_work(rows.len(), run.work);
    Ok(())
}

/// `simulate --rate`: the viewer's export of the run to `t-end`, sampled as
/// asked: the CSV's header first, the JSON's `sampling` and the line on
/// stderr saying how.
fn simulate_at_rate(
    args: &SimulateArgs,
    setting: Setting,
    sampling: Sampling,
) -> Result<(), CliError> {
    if args.t_end < 0.0 {
        return Err(CliError::Usage(format!(
            "--t-end: {} must be ≥ 0",
            args.t_end
        )));
    }
    if let Some(count) = sampling.rows(args.t_end) {
        if count > crate::export::EXPORT_MAX_ROWS as f64 {
            return Err(CliError::Usage(format!(
                "--rate {}: {} rows up to --t-end {} is more than the limit of {}; choose fewer rows per time unit",
                sampling.name(),
                casimir_core::error::number(count),
                casimir_core::error::number(args.t_end),
                crate::export::EXPORT_MAX_ROWS
            )));
        }
        fixed_step_budget(&setting, args.t_end, count as usize, args.max_steps)
            .map_err(CliError::Usage)?;
    }
    let system = args.setting.custom_system()?;
    let spec = args.setting.raw().system;
    let (rows, failure) =
        crate::export::rows(setting, spec.as_ref(), args.t_end, sampling, args.max_steps);
    write_stdout(|out| match args.format {
        Format::Csv => crate::export::write_csv(out, &rows, system.is_some()),
        Format::Json => {
            let mut doc =
                crate::export::json(&setting, system.as_deref(), &rows, failure.as_deref());
            doc["sampling"] = crate::export::sampling_json(sampling, rows.len());
            serde_json::to_writer(&mut *out, &doc).map_err(std::io::Error::other)?;
            writeln!(out)
        }
    })?;
    if let Some(message) = failure {
        return Err(CliError::Failed(anyhow::anyhow!(message)));
    }
    eprintln!("{} rows, sampled at {}", rows.len(), sampling.describe());
    Ok(())
}

/// The CSV header of `casimir simulate`.
pub const CSV_HEADER: &str = crate::export::CSV_HEADER;

fn write_csv(out: &mut dyn Write, rows: &[Sample]) -> std::io::Result<()> {
    crate::export::write_csv(out, rows, false)
}

fn write_json(
    out: &mut dyn Write,
    setting: &Setting,
    rows: &[Sample],
    error: Option<&str>,
) -> std::io::Result<()> {
    let doc = crate::export::json(setting, None, rows, error);
    serde_json::to_writer(&mut *out, &doc).map_err(std::io::Error::other)?;
    writeln!(out)
}
