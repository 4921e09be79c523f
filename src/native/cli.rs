//! The command line: `casimir` (the viewer), `casimir simulate`, `casimir check`
//! and `casimir screenshot`.
//!
//! Parsing is clap's; values go through [`crate::params`], the same code the URL
//! hash uses. Any bad value ends the program with status 2 and one line naming the
//! flag — never a panic.

use std::io::Write;
use std::process::ExitCode;

use anyhow::Context as _;
use casimir_core::checks::{Status, paper_checks};
use casimir_core::simulation::observe;
use casimir_core::trajectory::sample;
use casimir_core::{Setting, WithAttitude};
use clap::{Args, Parser, Subcommand, ValueEnum};

use crate::params::{self, RawSetting};

/// casimir — dissipated Hamilton–Poisson systems made visible (Birtea & Comănescu).
#[derive(Parser, Debug)]
#[command(version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Integrate one rigid-body run and print samples (CSV or JSON).
    Simulate(SimulateArgs),
    /// Check the paper's lemmas, Hessians and limits numerically.
    Check,
    /// Render the scene (and with --ui the whole window) to a PNG without a window.
    Screenshot(ScreenshotArgs),
    /// Open the desktop viewer (the default).
    View(SettingFlags),
}

/// The flags that define a run, shared by `simulate`, `screenshot` and `view`.
#[derive(Args, Debug, Clone)]
pub struct SettingFlags {
    /// Dissipation case: free, I, I-C1, II, III.
    #[arg(long, default_value = "I", value_parser = params::case_name)]
    case: String,
    /// Moments of inertia I1,I2,I3 (the paper assumes I1 > I2 > I3).
    #[arg(long, default_value = "4,1.5,1", value_parser = params::inertia, allow_hyphen_values = true)]
    inertia: [f64; 3],
    /// Initial body angular momentum x1,x2,x3 (write --x0=-0.1,0.2,0.175).
    #[arg(long, default_value = "-0.1,0.2,0.175", value_parser = params::vec3, allow_hyphen_values = true)]
    x0: [f64; 3],
    /// The Casimir parameter M0 (required by I-C1 and III).
    #[arg(long, value_parser = params::number, allow_hyphen_values = true)]
    m0: Option<f64>,
    /// Dissipation gain k > 0 (k = 1 is the paper).
    #[arg(long, default_value_t = 1.0, value_parser = params::positive)]
    gain: f64,
    /// Integrator: rk4, dp54, midpoint, gauss4.
    #[arg(long, default_value = "dp54", value_parser = params::integrator_name)]
    integrator: String,
    /// Fixed step of rk4, midpoint and gauss4.
    #[arg(long, default_value_t = params::DEFAULT_DT, value_parser = params::positive)]
    dt: f64,
    /// Relative tolerance of dp54.
    #[arg(long, default_value_t = params::DEFAULT_RTOL, value_parser = params::positive)]
    rtol: f64,
    /// Absolute tolerance of dp54.
    #[arg(long, default_value_t = params::DEFAULT_ATOL, value_parser = params::positive)]
    atol: f64,
}

impl SettingFlags {
    /// The validated setting, or the flag that is wrong.
    pub fn setting(&self) -> Result<Setting, String> {
        RawSetting {
            case: self.case.clone(),
            inertia: self.inertia,
            x0: self.x0,
            m0: self.m0,
            gain: self.gain,
            integrator: self.integrator.clone(),
            dt: self.dt,
            rtol: self.rtol,
            atol: self.atol,
        }
        .build()
        .map_err(|e| format!("--{}: {}", e.key.replace('_', "-"), e.message))
    }
}

#[derive(Args, Debug)]
struct SimulateArgs {
    #[command(flatten)]
    setting: SettingFlags,
    /// End time of the run.
    #[arg(long, default_value_t = 200.0, value_parser = params::number, allow_hyphen_values = true)]
    t_end: f64,
    /// Output times, comma-separated (default: every 1 time unit).
    #[arg(long, value_delimiter = ',', value_parser = params::number, allow_hyphen_values = true, conflicts_with = "every")]
    samples: Option<Vec<f64>>,
    /// Output every DT time units.
    #[arg(long, value_parser = params::positive)]
    every: Option<f64>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    format: Format,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
enum Format {
    Csv,
    Json,
}

/// Arguments of `casimir screenshot`.
#[derive(Args, Debug)]
pub struct ScreenshotArgs {
    /// The setting.
    #[command(flatten)]
    pub setting: SettingFlags,
    /// Output PNG.
    #[arg(long)]
    pub out: std::path::PathBuf,
    /// Image size WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Draw the whole window (panel and plots), not only the 3D views.
    #[arg(long)]
    pub ui: bool,
    /// Simulated time at which to draw.
    #[arg(long, default_value_t = 60.0, value_parser = params::number, allow_hyphen_values = true)]
    pub t: f64,
}

fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT, got '{text}'"))?;
    let parse = |s: &str| {
        s.trim()
            .parse::<u32>()
            .ok()
            .filter(|v| (16..=8192).contains(v))
            .ok_or_else(|| format!("'{s}' is not a size between 16 and 8192"))
    };
    Ok((parse(w)?, parse(h)?))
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
            // One line, naming the flag.
            let text = err.to_string();
            let first = text.lines().next().unwrap_or("invalid arguments");
            eprintln!("casimir: {}", first.trim_start_matches("error: "));
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Some(Command::Simulate(args)) => simulate(&args),
        Some(Command::Check) => return check(),
        Some(Command::Screenshot(args)) => super::headless::screenshot_command(&args),
        Some(Command::View(flags)) => super::viewer::run(Some(&flags)),
        None => super::viewer::run(None),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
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

/// How a command failed: bad input (status 2) or a failure while running (status 1).
#[derive(Debug)]
pub enum CliError {
    /// A value the user must change.
    Usage(String),
    /// Something failed while running.
    Failed(anyhow::Error),
}

impl From<anyhow::Error> for CliError {
    fn from(err: anyhow::Error) -> Self {
        Self::Failed(err)
    }
}

/// Validates the flags and prints the paper's caveats about the inertias.
pub fn setting_with_warnings(flags: &SettingFlags) -> Result<Setting, CliError> {
    let setting = flags.setting().map_err(CliError::Usage)?;
    if let Ok(body) = setting.body()
        && let Some(warning) = body.inertia_order().warning()
    {
        eprintln!("casimir: warning: {warning}");
    }
    Ok(setting)
}

fn simulate(args: &SimulateArgs) -> Result<(), CliError> {
    let setting = setting_with_warnings(&args.setting)?;
    if args.t_end < 0.0 {
        return Err(CliError::Usage(format!(
            "--t-end: {} must be ≥ 0",
            args.t_end
        )));
    }
    let times: Vec<f64> = match (&args.samples, args.every) {
        (Some(list), _) => {
            if let Some(bad) = list.iter().find(|&&t| t < 0.0 || t > args.t_end) {
                return Err(CliError::Usage(format!(
                    "--samples: {bad} is outside [0, t-end = {}]",
                    args.t_end
                )));
            }
            let mut sorted = list.clone();
            sorted.sort_by(f64::total_cmp);
            sorted
        }
        (None, every) => {
            let every = every.unwrap_or(1.0);
            let n = (args.t_end / every).floor() as usize;
            if n > 10_000_000 {
                return Err(CliError::Usage(format!(
                    "--every: {every} gives more than 10⁷ samples"
                )));
            }
            (0..=n).map(|i| i as f64 * every).collect()
        }
    };
    let body = setting.body().map_err(|e| CliError::Usage(e.to_string()))?;
    let h0 = body.energy(&setting.x0);
    let field = WithAttitude(&body);
    let mut integrator = setting.method.build::<7>();
    let x0 = casimir_core::attitude::join(&setting.x0, &[1.0, 0.0, 0.0, 0.0]);
    let mut rows = Vec::with_capacity(times.len());
    let outcome = sample(&field, &mut integrator, &x0, &times, |t, state| {
        rows.push(observe(&body, h0, t, state));
    });
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    match args.format {
        Format::Csv => {
            writeln!(out, "t,x1,x2,x3,H,C0,C,L,q0,q1,q2,q3").context("writing output")?;
            for s in &rows {
                writeln!(
                    out,
                    "{},{},{},{},{},{},{},{},{},{},{},{}",
                    s.t,
                    s.x[0],
                    s.x[1],
                    s.x[2],
                    s.h,
                    s.c0,
                    s.c,
                    s.l,
                    s.q[0],
                    s.q[1],
                    s.q[2],
                    s.q[3]
                )
                .context("writing output")?;
            }
        }
        Format::Json => {
            let m0 = setting
                .case
                .m0()
                .map_or("null".to_owned(), |m| m.to_string());
            writeln!(
                out,
                "{{\"case\":\"{}\",\"inertia\":[{},{},{}],\"x0\":[{},{},{}],\"m0\":{m0},\"gain\":{},\"integrator\":\"{}\",\"samples\":[",
                setting.case.name(),
                setting.inertia[0], setting.inertia[1], setting.inertia[2],
                setting.x0[0], setting.x0[1], setting.x0[2],
                setting.gain,
                setting.method.name()
            )
            .context("writing output")?;
            for (i, s) in rows.iter().enumerate() {
                let sep = if i + 1 == rows.len() { "" } else { "," };
                writeln!(
                    out,
                    "{{\"t\":{},\"x\":[{},{},{}],\"H\":{},\"C0\":{},\"C\":{},\"L\":{},\"q\":[{},{},{},{}]}}{sep}",
                    s.t, s.x[0], s.x[1], s.x[2], s.h, s.c0, s.c, s.l, s.q[0], s.q[1], s.q[2], s.q[3]
                )
                .context("writing output")?;
            }
            writeln!(out, "]}}").context("writing output")?;
        }
    }
    out.flush().context("writing output")?;
    let work = integrator_work(&integrator);
    eprintln!(
        "casimir: {} samples, {} steps ({} rejected), {} RHS evaluations",
        rows.len(),
        work.steps,
        work.rejected,
        work.rhs_evals
    );
    outcome.map_err(|e| CliError::Failed(anyhow::anyhow!("integration stopped: {e}")))
}

fn integrator_work(integrator: &casimir_core::AnyIntegrator<7>) -> casimir_core::Work {
    casimir_core::Integrator::work(integrator)
}

fn check() -> ExitCode {
    let checks = paper_checks();
    let mut failed = 0;
    for c in &checks {
        println!(
            "{:<7} {}\n        {}",
            c.status.to_string(),
            c.claim,
            c.figure
        );
        if c.status == Status::Fail {
            failed += 1;
        }
    }
    let errata = checks
        .iter()
        .filter(|c| c.status == Status::Erratum)
        .count();
    println!(
        "{} checks: {} passed, {failed} failed, {errata} erratum in the paper",
        checks.len(),
        checks.len() - failed - errata
    );
    if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
