//! The flags every command shares: the setting ([`SettingFlags`]: case,
//! inertia, x0, integrator, a typed system), the output format, the device
//! and the image size, each parsed with the messages of
//! [`crate::setting::params`].

use casimir_core::Setting;
use clap::{Args, ValueEnum};

use super::flags::MAX_IMAGE_SIDE;
use super::output::CliError;
use crate::setting::params::{self, RawSetting};

/// The flags that define a run, shared by `simulate`, `screenshot` and `view`.
#[derive(Args, Debug, Clone)]
pub struct SettingFlags {
    /// Dissipation case: free, I, I-C1, II, III.
    #[arg(long, default_value = "I", value_parser = params::case_name)]
    case: casimir_core::CaseKind,
    /// Moments of inertia I1,I2,I3 (the paper assumes I1 > I2 > I3).
    #[arg(long, default_value = "4,1.5,1", value_parser = params::inertia, allow_hyphen_values = true)]
    inertia: [f64; 3],
    /// Initial state: the body angular momentum x1,x2,x3 (write
    /// --x0=-0.1,0.2,0.175, the default), or n numbers for a system on ℝⁿ
    /// (default: the preset's start).
    #[arg(long, value_parser = params::coordinates, allow_hyphen_values = true)]
    x0: Option<params::Coordinates>,
    /// The Casimir parameter M0 (required by I-C1 and III).
    #[arg(long, value_parser = params::number, allow_hyphen_values = true)]
    m0: Option<f64>,
    /// Dissipation gain k > 0 (k = 1 is the paper).
    #[arg(long, default_value_t = 1.0, value_parser = params::positive, allow_hyphen_values = true)]
    gain: f64,
    /// Integrator: rk4, dp54, dop853, midpoint, gauss4, discrete-gradient (dg: H kept, C never rises), or exact (the free body's closed form).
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
    /// body: its Hamiltonian H(x, y, z) (grammar: docs/typed-systems.md). Needs --casimir.
    #[arg(long, requires = "casimir", conflicts_with_all = ["case", "inertia", "m0"], allow_hyphen_values = true)]
    hamiltonian: Option<String>,
    /// The custom system's Casimir K(x, y, z).
    #[arg(long, requires = "hamiltonian", allow_hyphen_values = true)]
    casimir: Option<String>,
    /// φ of the dissipated Casimir C = φ(K), in the variable c (default: c).
    #[arg(long, requires = "hamiltonian", allow_hyphen_values = true)]
    phi: Option<String>,
    /// A parameter of the formulas, NAME=VALUE (repeat for several).
    #[arg(long = "param", value_parser = super::custom_cli::parse_param, allow_hyphen_values = true)]
    params: Vec<(String, f64)>,
    #[command(flatten)]
    pub(crate) poisson: super::poisson_cli::PoissonFlags,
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
        if self.poisson.is_set() {
            return Ok(None);
        }
        self.start().map_err(CliError::Usage)?;
        if self.hamiltonian.is_none()
            && let Some((name, _)) = self.params.first()
        {
            return Err(CliError::Usage(format!(
                "--param: {name} is a parameter of a typed system's formulas; type the system with --hamiltonian and --casimir (or --preset on R^n)"
            )));
        }
        self.raw()
            .custom_system()
            .map_err(|e| CliError::Usage(flag_message(&e)))
    }

    /// The start in ℝ³: `--x0`, or the paper's.
    fn start(&self) -> Result<[f64; 3], String> {
        self.x0
            .as_ref()
            .map_or(Ok(casimir_core::base::paper::PAPER_X0), |c| {
                c.triple().map_err(|e| format!("--x0: {e}"))
            })
    }

    /// The system on ℝⁿ of `--vars`/`--algebra`/`--preset`, or `None`.
    ///
    /// # Errors
    /// The flag at fault, as one line.
    pub fn poisson_system(&self) -> Result<Option<super::poisson_cli::Chosen>, CliError> {
        self.poisson.chosen(&super::poisson_cli::Typed {
            hamiltonian: self.hamiltonian.as_deref(),
            casimir: self.casimir.as_deref(),
            phi: self.phi.as_deref(),
            params: &self.params,
            x0: self.x0.as_ref(),
            gain: self.gain,
        })
    }

    /// The system these flags choose, as the core's one type, and its start
    /// (the rigid body's validated inertias and case, a typed system's
    /// formulas with their text, or the system on ℝⁿ).
    ///
    /// # Errors
    /// The flag at fault, as one line.
    pub fn system(&self) -> Result<(casimir_core::unified::System, Vec<f64>), CliError> {
        use casimir_core::unified::System;
        if let Some(c) = self.poisson_system()? {
            return Ok((System::Poisson(std::sync::Arc::new(c.system), c.spec), c.x0));
        }
        let setting = self.setting().map_err(CliError::Usage)?;
        let x0 = setting.x0.to_vec();
        if let Some(system) = self.custom_system()? {
            let Some(spec) = self.raw().system else {
                return Err(CliError::Usage(
                    "--hamiltonian: a typed system needs its formulas".to_owned(),
                ));
            };
            return Ok((System::Typed(system, spec), x0));
        }
        let body = setting.body().map_err(|e| CliError::Usage(e.to_string()))?;
        Ok((System::RigidBody(body), x0))
    }

    /// Refuses a system on ℝⁿ where `command` does not take one yet.
    ///
    /// # Errors
    /// A usage error naming the flag.
    pub fn refuse_poisson(&self, command: &str) -> Result<(), CliError> {
        if self.poisson.is_set() {
            return Err(CliError::Usage(format!(
                "--vars/--algebra/--preset: `casimir {command}` does not take systems on R^n yet; `simulate`, `check`, `fate`, `precision`, `screenshot` and `sweep --preset` do"
            )));
        }
        Ok(())
    }

    /// The fields as the app's setting holds them (a start that is not
    /// three numbers, or a system on ℝⁿ, leaves the paper's start and no
    /// typed system: [`SettingFlags::setting`] says why first).
    pub(crate) fn raw(&self) -> RawSetting {
        let poisson = self.poisson.is_set();
        RawSetting {
            case: self.case,
            inertia: self.inertia,
            x0: if poisson {
                casimir_core::base::paper::PAPER_X0
            } else {
                self.start().unwrap_or([f64::NAN; 3])
            },
            m0: self.m0,
            gain: self.gain,
            integrator: self.integrator,
            dt: self.dt,
            rtol: self.rtol,
            atol: self.atol,
            cloud: crate::cloud::CloudRequest::default(),
            system: self.hamiltonian.as_ref().filter(|_| !poisson).map(|h| {
                casimir_core::custom::SystemSpec {
                    hamiltonian: h.clone(),
                    casimir: self.casimir.clone().unwrap_or_default(),
                    phi: self.phi.clone().unwrap_or_else(|| "c".to_owned()),
                    parameters: self.params.clone(),
                }
            }),
            rn: None,
            theme: None,
            window: None,
            sampling: crate::setting::sampling::Sampling::default(),
            fate_map: false,
        }
    }

    /// The validated setting, or the flag that is wrong.
    pub fn setting(&self) -> Result<Setting, String> {
        if !self.poisson.is_set() {
            self.start()?;
        }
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

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum Format {
    Csv,
    Json,
}

/// Where a cloud or a fate map is computed.
#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum Device {
    /// The core in f64, on threads.
    Cpu,
    /// The WGSL compute shader in f32.
    Gpu,
}

pub(crate) fn parse_size(text: &str) -> Result<(u32, u32), String> {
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
