//! The command line: `casimir` (the viewer), `casimir simulate`, `casimir check`
//! and `casimir screenshot`.
//!
//! Parsing is clap's; values go through [`crate::setting::params`], the same code the URL
//! hash uses. Any bad value ends the program with status 2 and one line naming the
//! flag — never a panic.

use std::io::Write;
use std::process::ExitCode;

use casimir_core::checks::{Status, paper_checks};
use casimir_core::simulation::observe;
use casimir_core::trajectory::{ENERGY_DRIFT_BOUND, EnergyWatch, Guard, sample_guarded};
use casimir_core::{Sample, Setting, WithAttitude};
use clap::{Args, Parser, Subcommand, ValueEnum};

use super::flags::{
    DEFAULT_MAX_STEPS, MAX_IMAGE_SIDE, UsageError, fixed_step_budget, has_image_extension,
    image_path, step_failure,
};
use crate::setting::params::{self, RawSetting};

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
    case: casimir_core::CaseKind,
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
    #[arg(long, default_value_t = 1.0, value_parser = params::positive, allow_hyphen_values = true)]
    gain: f64,
    /// Integrator: rk4, dp54, dop853, midpoint, gauss4, or exact (the free body's closed form).
    #[arg(long, default_value = "dp54", value_parser = params::integrator_name)]
    integrator: casimir_core::MethodKind,
    /// Fixed step of rk4, midpoint and gauss4.
    #[arg(long, default_value_t = params::DEFAULT_DT, value_parser = params::positive, allow_hyphen_values = true)]
    dt: f64,
    /// Relative tolerance of dp54 and dop853.
    #[arg(long, default_value_t = params::DEFAULT_RTOL, value_parser = params::positive, allow_hyphen_values = true)]
    rtol: f64,
    /// Absolute tolerance of dp54 and dop853.
    #[arg(long, default_value_t = params::DEFAULT_ATOL, value_parser = params::positive, allow_hyphen_values = true)]
    atol: f64,
    /// A custom Hamilton–Poisson system ẋ = ∇K × ∇H instead of the rigid
    /// body: its Hamiltonian H(x, y, z) (grammar in the README). Needs --casimir.
    #[arg(long, requires = "casimir", conflicts_with_all = ["case", "inertia", "m0"], allow_hyphen_values = true)]
    hamiltonian: Option<String>,
    /// The custom system's Casimir K(x, y, z).
    #[arg(long, requires = "hamiltonian", allow_hyphen_values = true)]
    casimir: Option<String>,
    /// φ of the dissipated Casimir C = φ(K), in the variable c (default: c).
    #[arg(long, requires = "hamiltonian", allow_hyphen_values = true)]
    phi: Option<String>,
    /// A parameter of the formulas, NAME=VALUE (repeat for several).
    #[arg(long = "param", requires = "hamiltonian", value_parser = super::custom_cli::parse_param, allow_hyphen_values = true)]
    params: Vec<(String, f64)>,
}

impl SettingFlags {
    /// The custom system of `--hamiltonian` and `--casimir`, compiled, or
    /// `None` for the rigid body.
    ///
    /// # Errors
    /// The flag of the formula that does not compile, with its column.
    pub fn custom_system(
        &self,
    ) -> Result<Option<std::sync::Arc<casimir_core::custom::CustomSystem>>, CliError> {
        self.raw()
            .custom_system()
            .map_err(|e| CliError::Usage(flag_message(&e)))
    }

    /// Refuses a custom system in a command that handles only the rigid body.
    ///
    /// # Errors
    /// The usage error naming the command.
    pub fn rigid_body_only(&self, command: &str) -> Result<(), CliError> {
        if self.hamiltonian.is_some() {
            return Err(CliError::Usage(format!(
                "--hamiltonian: `casimir {command}` handles the rigid body only; custom systems run in `casimir simulate`, `check` and `screenshot`"
            )));
        }
        Ok(())
    }

    /// The fields as the app's setting holds them.
    fn raw(&self) -> RawSetting {
        RawSetting {
            case: self.case,
            inertia: self.inertia,
            x0: self.x0,
            m0: self.m0,
            gain: self.gain,
            integrator: self.integrator,
            dt: self.dt,
            rtol: self.rtol,
            atol: self.atol,
            cloud: crate::cloud::CloudRequest::default(),
            system: self
                .hamiltonian
                .as_ref()
                .map(|h| casimir_core::custom::SystemSpec {
                    hamiltonian: h.clone(),
                    casimir: self.casimir.clone().unwrap_or_default(),
                    phi: self.phi.clone().unwrap_or_else(|| "c".to_owned()),
                    parameters: self.params.clone(),
                }),
            theme: None,
            window: None,
        }
    }

    /// The validated setting, or the flag that is wrong.
    pub fn setting(&self) -> Result<Setting, String> {
        self.raw().build().map_err(|e| flag_message(&e))
    }
}

/// A setting error as the command line says it: `--flag: message`.
fn flag_message(e: &crate::setting::params::SettingError) -> String {
    use crate::setting::params::Field;
    let flag = match e.key {
        Field::Hamiltonian => "hamiltonian",
        Field::Casimir => "casimir",
        key => key.key(),
    };
    format!("--{flag}: {}", e.message)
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
    #[arg(long, value_parser = params::positive, allow_hyphen_values = true)]
    every: Option<f64>,
    /// The most integrator steps the run may take; a run that needs more stops
    /// with a message (a fixed-step run that needs more is refused at once).
    #[arg(long, default_value_t = DEFAULT_MAX_STEPS, value_parser = params::count, allow_hyphen_values = true)]
    max_steps: u64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    format: Format,
}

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
    #[arg(long, value_enum, default_value_t = super::headless::Backend::Any)]
    backend: super::headless::Backend,
}

/// The most starts `casimir fate` takes.
pub const MAX_FATE_POINTS: u64 = 2_000_000;

/// Arguments of `casimir precision`.
#[derive(Args, Debug)]
pub struct PrecisionArgs {
    /// The setting (its integrator flags are ignored: every method runs).
    #[command(flatten)]
    setting: SettingFlags,
    /// End time of each run.
    #[arg(long, default_value_t = 200.0, value_parser = params::positive, allow_hyphen_values = true)]
    t_end: f64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    format: Format,
    /// Also draw the log–log diagram (error against RHS evaluations) to this PNG.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    /// Size of the diagram WIDTHxHEIGHT.
    #[arg(long, default_value = "900x600", value_parser = parse_size, allow_hyphen_values = true)]
    size: (u32, u32),
    /// The graphics API to draw with: `vulkan`, `gl`, `metal`, `dx12`, or
    /// `any` (wgpu's choice, honouring `WGPU_BACKEND`).
    #[arg(long, value_enum, default_value_t = super::headless::Backend::Any)]
    backend: super::headless::Backend,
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
    #[arg(long, value_enum, default_value_t = super::headless::Backend::Any)]
    pub backend: super::headless::Backend,
    /// The device limits: `adapter` (what the cloud's compute needs, where
    /// the adapter computes) or `webgl2` (as the page's WebGL2 path: no
    /// compute, the cloud on the CPU drawn as sprites).
    #[arg(long, value_enum, default_value_t = super::headless::DeviceLimits::Adapter)]
    pub limits: super::headless::DeviceLimits,
}

/// The most frames `casimir screenshot --frames` writes.
pub const MAX_FRAMES: u64 = 100_000;

/// Where a cloud or a fate map is computed.
#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum Device {
    /// The core in f64, on threads.
    Cpu,
    /// The WGSL compute shader in f32.
    Gpu,
}

fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT, got '{}'", params::shown(text)))?;
    let parse = |s: &str| {
        s.trim()
            .parse::<u32>()
            .ok()
            .filter(|v| (16..=MAX_IMAGE_SIDE).contains(v))
            .ok_or_else(|| {
                format!(
                    "'{}' is not a size between 16 and {MAX_IMAGE_SIDE}",
                    params::shown(s)
                )
            })
    };
    Ok((parse(w)?, parse(h)?))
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
        Some(Command::Simulate(args)) => simulate(&args),
        Some(Command::Check(args)) => match args.system() {
            Ok(Some((system, x0))) => super::custom_cli::check(&system, x0),
            Ok(None) => check(),
            Err(e) => Err(e),
        },
        Some(Command::Precision(args)) => args
            .setting
            .rigid_body_only("precision")
            .and_then(|()| precision(&args)),
        Some(Command::Fate(args)) => fate(&args),
        Some(Command::Screenshot(args)) => screenshot(&args),
        Some(Command::View(flags)) => flags
            .rigid_body_only("view")
            .and_then(|()| setting_with_warnings(&flags))
            .and_then(|s| super::viewer::run(s).map_err(CliError::from)),
        None => super::viewer::run(casimir_core::Setting::paper()).map_err(CliError::from),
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

/// How a command failed: bad input (status 2) or a failure while running (status 1).
#[derive(Debug)]
pub enum CliError {
    /// A value the user must change.
    Usage(String),
    /// Something failed while running.
    Failed(anyhow::Error),
    /// The reader of standard output went away (`casimir check | head -1`): end
    /// quietly, as other Unix tools do.
    ClosedPipe,
    /// `casimir check` ran and reported a failed check (its output says which).
    ChecksFailed,
}

/// Runs `write` on a buffered, locked standard output and flushes it. A closed
/// pipe becomes [`CliError::ClosedPipe`]; any other failure (a full disk) is a
/// runtime failure naming what was being written.
pub(super) fn write_stdout(
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), CliError> {
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let result = write(&mut out).and_then(|()| out.flush());
    match result {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(CliError::ClosedPipe),
        Err(e) => Err(CliError::Failed(
            anyhow::Error::new(e).context("writing to standard output"),
        )),
    }
}

impl From<anyhow::Error> for CliError {
    /// A [`UsageError`] anywhere in the chain is a usage error (status 2);
    /// anything else is a failure while running (status 1).
    fn from(err: anyhow::Error) -> Self {
        match err.downcast_ref::<UsageError>() {
            Some(usage) => Self::Usage(usage.0.clone()),
            None => Self::Failed(err),
        }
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
        (None, every) => {
            let every = every.unwrap_or(1.0);
            let n = (args.t_end / every).floor();
            if n >= MAX_SAMPLES as f64 {
                return Err(CliError::Usage(format!(
                    "--every: {every} gives {n:.0} samples up to t-end = {}, more than the limit of {MAX_SAMPLES}",
                    args.t_end
                )));
            }
            Ok((0..=n as usize).map(|i| i as f64 * every).collect())
        }
    }
}

/// The most output rows `simulate` writes (about 1 GB of CSV).
pub const MAX_SAMPLES: usize = 10_000_000;

fn simulate(args: &SimulateArgs) -> Result<(), CliError> {
    let setting = setting_with_warnings(&args.setting)?;
    if let Some(system) = args.setting.custom_system()? {
        let times = sample_times(args)?;
        let t_last = times.last().copied().unwrap_or(0.0);
        fixed_step_budget(&setting, t_last, times.len(), args.max_steps)
            .map_err(CliError::Usage)?;
        let json = args.format == Format::Json;
        return super::custom_cli::simulate(setting, system, &times, args.max_steps, json);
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
    let h0 = body.energy(&setting.x0);
    let field = WithAttitude(&body);
    let mut integrator = setting.method.build::<7>();
    let x0 = casimir_core::attitude::join(&setting.x0, &[1.0, 0.0, 0.0, 0.0]);
    let energy = |s: &casimir_core::Vector<7>| body.energy(&[s[0], s[1], s[2]]);
    let mut guard = Guard::new(args.max_steps).with_energy(EnergyWatch {
        energy: &energy,
        h0,
        bound: ENERGY_DRIFT_BOUND,
    });
    let mut rows: Vec<Sample> = Vec::with_capacity(times.len());
    let mut overflow = None;
    let outcome = sample_guarded(
        &field,
        &mut integrator,
        &x0,
        &times,
        &mut guard,
        |t, state| {
            let row = observe(&body, h0, t, state);
            if overflow.is_none() && !sample_is_finite(&row) {
                overflow = Some(t);
            }
            if overflow.is_none() {
                rows.push(row);
            }
        },
    );
    let failure = match (outcome, overflow) {
        (Err(e), _) => Some(step_failure(&e, &setting)),
        (Ok(()), Some(t)) => Some(format!(
            "integration stopped: an observable (H, C0, C or L) is not finite at t = {t}; the state overflows double precision"
        )),
        (Ok(()), None) => None,
    };
    write_stdout(|out| match args.format {
        Format::Csv => write_csv(out, &rows),
        Format::Json => write_json(out, &setting, &rows, failure.as_deref()),
    })?;
    if let Some(message) = failure {
        return Err(CliError::Failed(anyhow::anyhow!(message)));
    }
    print_work(rows.len(), integrator_work(&integrator));
    Ok(())
}

/// The summary line `simulate` ends with on stderr.
pub(super) fn print_work(samples: usize, work: casimir_core::Work) {
    eprintln!(
        "casimir: {samples} samples, {} steps ({} rejected), {} RHS evaluations",
        work.steps, work.rejected, work.rhs_evals
    );
}

fn sample_is_finite(s: &Sample) -> bool {
    s.x.iter()
        .chain(&s.q)
        .chain(&[s.t, s.h, s.c0, s.c, s.l])
        .all(|v| v.is_finite())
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

fn integrator_work(integrator: &casimir_core::AnyIntegrator<7>) -> casimir_core::Work {
    casimir_core::Integrator::work(integrator)
}

/// Each check as two lines: its status and claim, then its measured figure.
///
/// # Errors
/// A failed write.
pub(super) fn write_checks(
    out: &mut dyn Write,
    checks: &[casimir_core::checks::Check],
) -> std::io::Result<()> {
    for c in checks {
        writeln!(
            out,
            "{:<7} {}\n        {}",
            c.status.to_string(),
            c.claim,
            c.figure
        )?;
    }
    Ok(())
}

fn check() -> Result<(), CliError> {
    let checks = paper_checks();
    let failed = checks.iter().filter(|c| c.status == Status::Fail).count();
    let errata = checks
        .iter()
        .filter(|c| c.status == Status::Erratum)
        .count();
    write_stdout(|out| {
        write_checks(out, &checks)?;
        writeln!(
            out,
            "{} checks: {} passed, {failed} failed, {errata} erratum in the paper",
            checks.len(),
            checks.len() - failed - errata
        )
    })?;
    if failed == 0 {
        Ok(())
    } else {
        Err(CliError::ChecksFailed)
    }
}

/// One row of `casimir precision`: a point of the diagram and its wall time.
struct TimedPoint {
    point: casimir_core::precision::Point,
    wall_ms: f64,
}

fn precision(args: &PrecisionArgs) -> Result<(), CliError> {
    use casimir_core::precision::{measure, methods, reference, reference_is_exact};
    let setting = setting_with_warnings(&args.setting)?;
    let body = setting.body().map_err(|e| CliError::Usage(e.to_string()))?;
    let budget =
        args.t_end / casimir_core::precision::STEPS[casimir_core::precision::STEPS.len() - 1];
    if budget > DEFAULT_MAX_STEPS as f64 {
        return Err(CliError::Usage(format!(
            "--t-end: {} needs {budget:.2e} steps at the smallest dt, over the budget of {DEFAULT_MAX_STEPS}",
            args.t_end
        )));
    }
    let x_ref = reference(&body, &setting.x0, args.t_end)
        .map_err(|e| CliError::Failed(anyhow::anyhow!("the reference run failed: {e}")))?;
    let mut rows = Vec::new();
    for method in methods() {
        // Time by repetition until 20 ms have passed (at most 50 runs), so the
        // fast runs are not lost in the clock's resolution.
        let start = std::time::Instant::now();
        let mut reps = 0u32;
        let point = loop {
            let p = measure(&body, &setting.x0, args.t_end, method, &x_ref);
            reps += 1;
            if p.is_err() || reps >= 50 || start.elapsed().as_secs_f64() > 0.02 {
                break p;
            }
        };
        let wall_ms = start.elapsed().as_secs_f64() * 1e3 / f64::from(reps);
        match point {
            Ok(point) => rows.push(TimedPoint { point, wall_ms }),
            // A method that fails at this setting is a point of the diagram too:
            // report it and go on.
            Err(e) => eprintln!("casimir: {} failed: {e}", method_label(&method)),
        }
    }
    let against = if reference_is_exact(&body) {
        "the exact solution"
    } else {
        "DOP853 at rtol 1e-14"
    };
    write_stdout(|out| match args.format {
        Format::Csv => {
            writeln!(
                out,
                "method,dt,rtol,rhs_evals,steps,wall_ms,error,max_energy_drift"
            )?;
            for r in &rows {
                let (dt, rtol) = method_parameters(&r.point.method);
                writeln!(
                    out,
                    "{},{},{},{},{},{:.6},{:e},{:e}",
                    r.point.method.name(),
                    dt.map_or(String::new(), |v| v.to_string()),
                    rtol.map_or(String::new(), |v| format!("{v:e}")),
                    r.point.rhs_evals,
                    r.point.steps,
                    r.wall_ms,
                    r.point.error,
                    r.point.max_drift
                )?;
            }
            Ok(())
        }
        Format::Json => {
            let runs: Vec<serde_json::Value> = rows
                .iter()
                .map(|r| {
                    let (dt, rtol) = method_parameters(&r.point.method);
                    serde_json::json!({
                        "method": r.point.method.name(), "dt": dt, "rtol": rtol,
                        "rhs_evals": r.point.rhs_evals, "steps": r.point.steps,
                        "wall_ms": r.wall_ms, "error": r.point.error,
                        "max_energy_drift": r.point.max_drift,
                    })
                })
                .collect();
            let doc = serde_json::json!({
                "case": setting.case.name(), "inertia": setting.inertia, "x0": setting.x0,
                "m0": setting.case.m0(), "gain": setting.gain, "t_end": args.t_end,
                "reference": against, "runs": runs,
            });
            serde_json::to_writer(&mut *out, &doc).map_err(std::io::Error::other)?;
            writeln!(out)
        }
    })?;
    if let Some(path) = &args.out {
        let gpu = super::headless::Gpu::on(args.backend)?;
        let points: Vec<_> = rows.iter().map(|r| r.point).collect();
        let title = format!(
            "work–precision, case {} to t = {}: error against {against}",
            setting.case, args.t_end
        );
        let size = egui::vec2(args.size.0 as f32 - 16.0, args.size.1 as f32 - 16.0);
        let image = super::headless::render_ui(&gpu, args.size, 3, |ui, _| {
            egui::CentralPanel::default().show(ui, |ui| {
                crate::ui::precision::show(ui, &points, size, &title);
            });
        })?;
        image
            .save(path)
            .map_err(|e| CliError::Failed(anyhow::anyhow!("writing {}: {e}", path.display())))?;
        eprintln!("casimir: wrote {}", path.display());
    }
    eprintln!("casimir: {} runs against {against}", rows.len());
    Ok(())
}

fn method_parameters(method: &casimir_core::Method) -> (Option<f64>, Option<f64>) {
    match *method {
        casimir_core::Method::Rk4 { dt }
        | casimir_core::Method::Midpoint { dt }
        | casimir_core::Method::Gauss4 { dt } => (Some(dt), None),
        casimir_core::Method::Dp54 { rtol, .. } | casimir_core::Method::Dop853 { rtol, .. } => {
            (None, Some(rtol))
        }
        casimir_core::Method::Exact => (None, None),
    }
}

fn method_label(method: &casimir_core::Method) -> String {
    match method_parameters(method) {
        (Some(dt), _) => format!("{} dt = {dt}", method.name()),
        (_, Some(rtol)) => format!("{} rtol = {rtol:e}", method.name()),
        _ => method.name().to_owned(),
    }
}

/// `casimir screenshot`: validates the flags, renders through
/// [`super::headless::screenshot`] and writes the PNG.
fn screenshot(args: &ScreenshotArgs) -> Result<(), CliError> {
    let setting = setting_with_warnings(&args.setting)?;
    if args.t < 0.0 {
        return Err(CliError::Usage(format!("--t: {} must be ≥ 0", args.t)));
    }
    fixed_step_budget(&setting, args.t, 0, args.max_steps).map_err(CliError::Usage)?;
    if args.frames > 1 {
        return frame_sequence(args, setting);
    }
    image_path("--out", &args.out).map_err(CliError::Usage)?;
    let options = super::headless::ScreenshotOptions {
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
    let (image, adapter) = super::headless::screenshot(setting, &options)?;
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

/// `casimir fate`: the lattice, each start's fate and settling time, and one
/// summary line (counts per fate, time taken) on stderr.
/// `casimir screenshot --frames N --every DT --out DIR`: the 3D views at
/// `t, t + DT, …`, numbered, from one run.
fn frame_sequence(args: &ScreenshotArgs, setting: Setting) -> Result<(), CliError> {
    if args.frames > MAX_FRAMES {
        return Err(CliError::Usage(format!(
            "--frames: {} is more than the limit of {MAX_FRAMES}",
            args.frames
        )));
    }
    if args.ui || args.cloud > 0 {
        return Err(CliError::Usage(
            "--frames: a sequence draws the 3D views only (no --ui, no --cloud)".to_owned(),
        ));
    }
    if has_image_extension(&args.out) {
        return Err(CliError::Usage(format!(
            "--out: a sequence of {} frames is written into a directory, and {} names an image file; give a directory such as {}",
            args.frames,
            args.out.display(),
            args.out.with_extension("").display()
        )));
    }
    let t_last = args.t + args.every * (args.frames - 1) as f64;
    fixed_step_budget(&setting, t_last, 0, args.max_steps).map_err(CliError::Usage)?;
    std::fs::create_dir_all(&args.out).map_err(|e| {
        CliError::Usage(format!(
            "--out: cannot make the directory {}: {e}",
            args.out.display()
        ))
    })?;
    let spec = args.setting.raw().system;
    let (written, adapter) = super::headless::frames(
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

fn fate(args: &FateArgs) -> Result<(), CliError> {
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
            let gpu = super::headless::Gpu::on(args.backend)?;
            let (outcomes, rate) =
                super::headless::gpu_fates_timed(&gpu, &body, &starts, args.t_max)?;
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
        let gpu = super::headless::Gpu::on(args.backend)?;
        let image = super::headless::fate_map_image(&gpu, setting, args.t_max, args.size)?;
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
