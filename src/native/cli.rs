//! The command line: `casimir` (the viewer), `casimir simulate`, `casimir check`
//! and `casimir screenshot`.
//!
//! Parsing is clap's; values go through [`crate::setting::params`], the same code the URL
//! hash uses. Any bad value ends the program with status 2 and one line naming the
//! flag — never a panic.

use std::process::ExitCode;

use casimir_core::Setting;
use clap::{Parser, Subcommand};

use crate::setting::params::{self};

use super::commands;
pub use super::commands::fate::{FateArgs, MAX_FATE_POINTS};
pub use super::commands::precision::PrecisionArgs;
pub use super::commands::screenshot::{MAX_FRAMES, ScreenshotArgs};
use super::commands::simulate::SimulateArgs;
pub use super::commands::simulate::{CSV_HEADER, MAX_SAMPLES};
pub use super::output::CliError;
pub use super::setting_flags::{Device, SettingFlags, setting_with_warnings};
use super::viewer::Opened;

/// casimir — dissipated Hamilton–Poisson systems made visible (Birtea & Comănescu).
#[derive(Parser, Debug)]
#[command(version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Integrate one run (the rigid body, a typed system or a system on ℝⁿ)
    /// and print samples (CSV or JSON).
    Simulate(SimulateArgs),
    /// Check the paper's lemmas, Hessians and limits numerically (or, with
    /// --hamiltonian and --casimir, the §2 lemmas on that system).
    Check(super::custom_cli::CheckArgs),
    /// Work against precision: every integrator over a range of steps or
    /// tolerances, error at t-end against DOP853 at rtol 1e-14 (or the exact
    /// solution for the free body).
    Precision(PrecisionArgs),
    /// The fate map: where each of N starts on the energy level H = H(x0)
    /// ends (an axis end, the critical sphere, or none by --t-max), and when.
    Fate(FateArgs),
    /// Basin stability across a parameter: the fate fractions of the starts
    /// on the level of x0 for each value of m0, an inertia or the gain, with
    /// the certified share and the median settle time; --shard I/N for a
    /// cluster's job array, --out for the stacked curves.
    Sweep(super::commands::sweep::SweepArgs),
    /// Join the CSV of a sweep's shards into the one-process result
    /// (refusing parts of other sweeps, missing and doubled shards).
    Merge(super::commands::sweep::MergeArgs),
    /// Render the scene (and with --ui the whole window) to a PNG without a window.
    Screenshot(ScreenshotArgs),
    /// Open the desktop viewer (the default).
    View(SettingFlags),
}

/// clap's error as one line naming the flag, with the offending value cut so
/// a 100 kB value is not echoed in full.
fn clap_message(err: &clap::Error) -> String {
    use clap::error::{ContextKind, ContextValue};
    let text = |kind| match err.get(kind) {
        Some(ContextValue::String(s)) => Some(s.clone()),
        _ => None,
    };
    if let (Some(arg), Some(value)) = (
        text(ContextKind::InvalidArg),
        text(ContextKind::InvalidValue),
    ) {
        let reason = std::error::Error::source(err).map_or(String::new(), |e| format!(": {e}"));
        return params::cut(
            &format!(
                "invalid value '{}' for '{arg}'{reason}",
                params::shown(&value)
            ),
            400,
        );
    }
    let full = err.to_string();
    let mut lines = full.lines().map(str::trim).filter(|l| !l.is_empty());
    let first = lines.next().unwrap_or("invalid arguments");
    // "the following required arguments were not provided:" names them on
    // the next line.
    let line = match lines.next() {
        Some(next) if first.ends_with(':') => format!("{first} {next}"),
        _ => first.to_owned(),
    };
    params::cut(line.trim_start_matches("error: "), 400)
}

/// Parses `casimir simulate ARGS…` and returns the validated setting or the
/// one-line message the command line would print (for the fuzz tests, which
/// feed it arbitrary strings).
///
/// # Errors
/// The usage message.
pub fn setting_from_args<I: IntoIterator<Item = String>>(args: I) -> Result<Setting, String> {
    let argv = ["casimir".to_owned(), "simulate".to_owned()]
        .into_iter()
        .chain(args);
    let cli = Cli::try_parse_from(argv).map_err(|e| clap_message(&e))?;
    match cli.command {
        Some(Command::Simulate(args)) => args.setting.setting(),
        _ => Err("not a simulate command".to_owned()),
    }
}

/// Runs the command line; returns the process exit code.
#[must_use]
pub fn run() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(err) => {
            use clap::error::ErrorKind;
            if matches!(
                err.kind(),
                ErrorKind::DisplayHelp | ErrorKind::DisplayVersion
            ) {
                let _ = err.print();
                return ExitCode::SUCCESS;
            }
            eprintln!("casimir: {}", clap_message(&err));
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Some(Command::Simulate(args)) => commands::simulate::simulate(&args),
        Some(Command::Check(args)) => match (args.poisson(), args.system()) {
            (Ok(Some(chosen)), _) => super::poisson_cli::check(&chosen),
            (Err(e), _) | (Ok(None), Err(e)) => Err(e),
            (Ok(None), Ok(Some((system, x0)))) => super::custom_cli::check(&system, x0),
            (Ok(None), Ok(None)) => commands::check::check(),
        },
        Some(Command::Precision(args)) => commands::precision::precision(&args),
        Some(Command::Fate(args)) => commands::fate::fate(&args),
        Some(Command::Screenshot(args)) => commands::screenshot::screenshot(&args),
        Some(Command::Sweep(args)) => commands::sweep::sweep(&args),
        Some(Command::Merge(args)) => commands::sweep::merge(&args),
        Some(Command::View(flags)) => view(&flags),
        None => super::viewer::run(casimir_core::Setting::paper(), Opened::RigidBody)
            .map_err(CliError::from),
    };
    match result {
        Ok(()) | Err(CliError::ClosedPipe) => ExitCode::SUCCESS,
        Err(CliError::ChecksFailed) => ExitCode::FAILURE,
        Err(CliError::Usage(message)) => {
            eprintln!("casimir: {message}");
            ExitCode::from(2)
        }
        Err(CliError::Failed(err)) => {
            eprintln!("casimir: {err:#}");
            ExitCode::FAILURE
        }
    }
}

/// `casimir view`: the viewer on the rigid body, a typed system or a
/// system on ℝⁿ, each as its link would load it.
fn view(flags: &SettingFlags) -> Result<(), CliError> {
    let opened = match flags.poisson_system()? {
        Some(c) => Opened::Rn(crate::setting::rn::RnSetting {
            spec: c.spec,
            structure: c.structure,
            x0: c.x0,
            coords: None,
            preset: c.preset.map(|p| p.key),
        }),
        None => {
            // Compiles the formulas (or names the flag that does not).
            flags.custom_system()?;
            flags.raw().system.map_or(Opened::RigidBody, Opened::Typed)
        }
    };
    let setting = setting_with_warnings(flags)?;
    super::viewer::run(setting, opened).map_err(CliError::from)
}
