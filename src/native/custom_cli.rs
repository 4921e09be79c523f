//! The command line for custom systems: `casimir simulate --hamiltonian H
//! --casimir K [--phi φ] [--param a=1.5 …]` and `casimir check --hamiltonian …`.
//!
//! The formulas are compiled by the core ([`casimir_core::custom`]); a formula
//! that does not compile is a usage error (status 2) naming its flag, the column
//! and the problem. `simulate` runs [`casimir_core::unified::simulate`] from sample time to
//! sample time and prints `t,x1,x2,x3,H,K,C` (the rigid body's columns, with
//! `C0` become `K`; no `L`, which needs a chosen equilibrium, and no attitude,
//! which belongs to the rigid body). The rows computed before a failed step are
//! written, then one line says why, with status 1. `check` runs Lemma 2.1,
//! Lemma 2.2 and Prop. 2.3 at the system's own equilibria on the level of
//! `--x0`, and lists those equilibria with Theorem 3.4's verdict.

use std::io::Write;
use std::sync::Arc;

use casimir_core::custom::{CustomSystem, Part, SystemSpec};
use casimir_core::system_checks::system_checks;
use casimir_core::{Sample, Setting};
use clap::Args;

use super::output::{CliError, write_stdout};
use crate::setting::params;

/// `NAME=VALUE` of `--param`.
///
/// # Errors
/// A message for clap when the text is not `NAME=NUMBER`.
pub fn parse_param(text: &str) -> Result<(String, f64), String> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| format!("expected NAME=VALUE, got '{}'", params::shown(text)))?;
    let value = params::number(value.trim())?;
    Ok((name.trim().to_owned(), value))
}

/// The flag that holds each part of a system.
fn flag(part: Part) -> &'static str {
    match part {
        Part::Hamiltonian => "--hamiltonian",
        Part::Casimir => "--casimir",
        Part::Phi => "--phi",
        Part::Parameter => "--param",
    }
}

/// Compiles the formulas of the flags.
///
/// # Errors
/// One line naming the flag, the column and the problem.
pub fn compile(
    hamiltonian: &str,
    casimir: &str,
    phi: Option<&str>,
    parameters: &[(String, f64)],
    gain: f64,
) -> Result<CustomSystem, String> {
    SystemSpec {
        hamiltonian: hamiltonian.to_owned(),
        casimir: casimir.to_owned(),
        phi: phi.unwrap_or("c").to_owned(),
        parameters: parameters.to_vec(),
    }
    .compile(gain)
    .map_err(|e| format!("{}: {}", flag(e.part), e.error))
}

/// Arguments of `casimir check`.
#[derive(Args, Debug)]
pub struct CheckArgs {
    /// Check this system's Hamiltonian H(x, y, z) instead of the paper (needs --casimir).
    #[arg(long, requires = "casimir", allow_hyphen_values = true)]
    hamiltonian: Option<String>,
    /// The system's Casimir K(x, y, z).
    #[arg(long, requires = "hamiltonian", allow_hyphen_values = true)]
    casimir: Option<String>,
    /// φ of the dissipated Casimir C = φ(K), in the variable c (default: c).
    #[arg(long, requires = "hamiltonian", allow_hyphen_values = true)]
    phi: Option<String>,
    /// A parameter of the formulas, NAME=VALUE (repeat for several).
    #[arg(long = "param", value_parser = parse_param, allow_hyphen_values = true)]
    params: Vec<(String, f64)>,
    /// A point on the energy level whose equilibria are checked (x1,x2,x3,
    /// or n numbers on ℝⁿ).
    #[arg(long, value_parser = params::coordinates, allow_hyphen_values = true)]
    x0: Option<params::Coordinates>,
    /// Dissipation gain k > 0.
    #[arg(long, default_value_t = 1.0, value_parser = params::positive, allow_hyphen_values = true)]
    gain: f64,
    #[command(flatten)]
    poisson: super::poisson_cli::PoissonFlags,
}

impl CheckArgs {
    /// The system to check and its point, or `None` for the paper's checks.
    ///
    /// # Errors
    /// A formula that does not compile, or a custom system without `--x0`.
    pub fn system(&self) -> Result<Option<(CustomSystem, [f64; 3])>, CliError> {
        let (Some(h), Some(k)) = (&self.hamiltonian, &self.casimir) else {
            if let Some(flag) = [
                self.params.first().map(|_| "--param"),
                self.x0.as_ref().map(|_| "--x0"),
            ]
            .into_iter()
            .flatten()
            .next()
            {
                return Err(CliError::Usage(format!(
                    "{flag}: the paper's checks take no {flag}; check a typed system with --hamiltonian and --casimir"
                )));
            }
            return Ok(None);
        };
        let system =
            compile(h, k, self.phi.as_deref(), &self.params, self.gain).map_err(CliError::Usage)?;
        let x0 = self
            .x0
            .as_ref()
            .ok_or_else(|| {
                "--x0: a custom system's checks need a point on the energy level (--x0=X1,X2,X3)"
                    .to_owned()
            })
            .and_then(|c| c.triple().map_err(|e| format!("--x0: {e}")))
            .map_err(CliError::Usage)?;
        Ok(Some((system, x0)))
    }

    /// The system on ℝⁿ to check, or `None`.
    ///
    /// # Errors
    /// The flag at fault, as one line.
    pub fn poisson(&self) -> Result<Option<super::poisson_cli::Chosen>, CliError> {
        self.poisson.chosen(&super::poisson_cli::Typed {
            hamiltonian: self.hamiltonian.as_deref(),
            casimir: self.casimir.as_deref(),
            phi: self.phi.as_deref(),
            params: &self.params,
            x0: self.x0.as_ref(),
            gain: self.gain,
        })
    }
}

/// `casimir check --hamiltonian …`.
///
/// # Errors
/// A failed check ([`CliError::ChecksFailed`]) or a write error.
pub fn check(system: &CustomSystem, x0: [f64; 3]) -> Result<(), CliError> {
    let h = system.energy(&x0);
    if !h.is_finite() {
        return Err(CliError::Usage(format!("--x0: H(x0) = {h} is not finite")));
    }
    let radius = casimir_core::custom::view_radius(&x0);
    let equilibria = system.equilibria(h, radius);
    let points: Vec<_> = equilibria.iter().map(|e| e.x).collect();
    let checks = system_checks(system, &points);
    let failed = checks
        .iter()
        .filter(|c| c.status == casimir_core::checks::Status::Fail)
        .count();
    write_stdout(|out| {
        super::output::write_checks(out, &checks)?;
        writeln!(
            out,
            "equilibria on H = {h:.6} in |xi| <= {radius:.3} (Theorem 3.4, psi = H + C: second variation on the level's tangent plane):"
        )?;
        for e in &equilibria {
            writeln!(
                out,
                "  ({:.6}, {:.6}, {:.6})  eigenvalues {:.4e}, {:.4e}  {}",
                e.x[0],
                e.x[1],
                e.x[2],
                e.eigenvalues[0],
                e.eigenvalues[1],
                e.stability.label()
            )?;
        }
        writeln!(
            out,
            "{} checks: {} passed, {failed} failed",
            checks.len(),
            checks.len() - failed
        )
    })?;
    if failed == 0 {
        Ok(())
    } else {
        Err(CliError::ChecksFailed)
    }
}

/// `casimir simulate --hamiltonian …` at the given sample times.
///
/// # Errors
/// A start where the system is not finite (status 2), a failed step (status 1,
/// after the rows computed before it), or a write error.
pub fn simulate(
    setting: Setting,
    system: Arc<CustomSystem>,
    times: &[f64],
    max_steps: u64,
    json: bool,
) -> Result<(), CliError> {
    // The core's one door (casimir_core::unified::simulate); the text only
    // names the system there.
    let spec = casimir_core::systems::custom::SystemSpec {
        hamiltonian: String::new(),
        casimir: String::new(),
        phi: String::new(),
        parameters: Vec::new(),
    };
    let run = casimir_core::unified::simulate(
        &casimir_core::unified::System::Typed(system.clone(), spec),
        &setting.x0,
        setting.method,
        times,
        max_steps,
    )
    .map_err(|e| CliError::Usage(format!("--{}: {e}", e.key())))?;
    let failure = run.failure(&setting.method);
    let rows = run.samples();
    write_stdout(|out| {
        if json {
            write_json(out, &setting, &system, &rows, failure.as_deref())
        } else {
            crate::export::write_csv(out, &rows, true)
        }
    })?;
    if let Some(message) = failure {
        return Err(CliError::Failed(anyhow::anyhow!(message)));
    }
    super::output::print_work(rows.len(), run.work);
    Ok(())
}

fn write_json(
    out: &mut dyn Write,
    setting: &Setting,
    system: &CustomSystem,
    rows: &[Sample],
    error: Option<&str>,
) -> std::io::Result<()> {
    let doc = crate::export::json(setting, Some(system), rows, error);
    serde_json::to_writer(&mut *out, &doc).map_err(std::io::Error::other)?;
    writeln!(out)
}
