//! The command line for systems on ℝⁿ: `--vars V --poisson ROWS` (or
//! `--algebra so3|se3|so4`, or `--preset NAME`) with `--hamiltonian H
//! --casimir C [--keep K]… [--param a=1]… --x0=…`, for `simulate` and `check`.
//!
//! [`PoissonFlags`] are flattened into every command's flags; the core
//! compiles and tests the structure ([`casimir_core::poisson`]), and each
//! refusal is a usage error (status 2) naming the flag it comes from.
//! `simulate` prints `t`, the variables by name, `H`, `C`, `K1`, `K2`…;
//! `check` prints the §2 checks, the level of the start, the critical points
//! of `C` on it with Theorem 3.4's verdicts, and where the simulation from
//! the start ends beside them. Their pictures are
//! [`crate::native::poisson_pictures`]'s.

use std::io::Write;

use casimir_core::Method;
use casimir_core::checks::Status;
use casimir_core::custom::Stability;
use casimir_core::poisson::equilibria::Critical;
use casimir_core::poisson::presets::{POISSON_PRESETS, PoissonPreset};
use casimir_core::poisson::{Algebra, PoissonError, PoissonSpec, PoissonSystem, Where};
use casimir_core::poisson_checks::poisson_checks;
use casimir_core::poisson_run::PoissonSample;
use clap::Args;

use super::output::{CliError, write_stdout};
use crate::setting::params::{self, Coordinates};

/// The flags that choose a system on ℝⁿ.
#[derive(Args, Debug, Clone, Default)]
pub struct PoissonFlags {
    /// A system on ℝⁿ instead of the rigid body: its variables, comma-separated
    /// (2 to 9 names; needs --poisson, --hamiltonian and --casimir).
    #[arg(long, requires = "poisson", conflicts_with_all = ["algebra", "preset"])]
    vars: Option<String>,
    /// The Poisson matrix Π(x) of --vars: rows separated by ';', entries by
    /// ',', each a formula in the variables ("0,-z,y; z,0,-x; -y,x,0").
    #[arg(long, requires = "vars", allow_hyphen_values = true)]
    poisson: Option<String>,
    /// A Lie–Poisson structure by name instead of --vars and --poisson: so3
    /// (x,y,z), se3 (m1,m2,m3,g1,g2,g3), so4 (a1,a2,a3,b1,b2,b3).
    #[arg(long, value_parser = algebra_name, conflicts_with = "preset")]
    algebra: Option<Algebra>,
    /// A Casimir of Π the dissipation keeps constant (repeat for several).
    #[arg(long = "keep", allow_hyphen_values = true)]
    keep: Vec<String>,
    /// A system on ℝⁿ by name: heavy-top, lagrange-top, so4, rotor (its
    /// formulas and start; --hamiltonian, --casimir, --keep, --param and --x0
    /// override them).
    #[arg(long, value_parser = preset_name)]
    preset: Option<&'static PoissonPreset>,
}

fn algebra_name(text: &str) -> Result<Algebra, String> {
    Algebra::named(text).ok_or_else(|| {
        let names: Vec<&str> = Algebra::ALL.iter().map(|a| a.name()).collect();
        format!(
            "'{}' is not an algebra ({})",
            params::shown(text),
            names.join(", ")
        )
    })
}

fn preset_name(text: &str) -> Result<&'static PoissonPreset, String> {
    PoissonPreset::named(text).ok_or_else(|| {
        let names: Vec<&str> = POISSON_PRESETS.iter().map(|p| p.key).collect();
        format!(
            "'{}' is not a system on R^n ({})",
            params::shown(text),
            names.join(", ")
        )
    })
}

/// The typed parts a command passes along with [`PoissonFlags`].
pub struct Typed<'a> {
    /// `--hamiltonian`.
    pub hamiltonian: Option<&'a str>,
    /// `--casimir`.
    pub casimir: Option<&'a str>,
    /// `--phi`.
    pub phi: Option<&'a str>,
    /// `--param`.
    pub params: &'a [(String, f64)],
    /// `--x0`.
    pub x0: Option<&'a Coordinates>,
    /// `--gain`.
    pub gain: f64,
}

/// A compiled system on ℝⁿ and its start.
pub struct Chosen {
    /// The system.
    pub system: PoissonSystem,
    /// The start, on the system's variables.
    pub x0: Vec<f64>,
    /// The structure's name (`se3`, or `typed` for --poisson).
    pub structure: String,
    /// The preset it came from, if any.
    pub preset: Option<&'static PoissonPreset>,
    /// Its text, as the app holds it.
    pub spec: PoissonSpec,
}

impl PoissonFlags {
    /// Whether these flags choose a system on ℝⁿ.
    #[must_use]
    pub fn is_set(&self) -> bool {
        self.vars.is_some() || self.algebra.is_some() || self.preset.is_some()
    }

    /// The system on ℝⁿ these flags choose, or `None`.
    ///
    /// # Errors
    /// The flag at fault and what is wrong, as one line.
    pub fn chosen(&self, typed: &Typed<'_>) -> Result<Option<Chosen>, CliError> {
        if !self.is_set() {
            if let Some(k) = self.keep.first() {
                return Err(usage(format!(
                    "--keep: '{}' keeps a Casimir of a system on R^n; choose one with --vars and --poisson, --algebra or --preset",
                    params::shown(k)
                )));
            }
            return Ok(None);
        }
        if typed.phi.is_some() {
            return Err(usage(
                "--phi: a system on R^n dissipates --casimir as typed (C = φ(K) is for systems on R^3)",
            ));
        }
        let spec = self.spec(typed)?;
        let structure = match (self.algebra, self.preset) {
            (Some(a), _) => a.name().to_owned(),
            (None, Some(p)) => p.algebra.name().to_owned(),
            (None, None) => "typed".to_owned(),
        };
        let system = spec.compile(typed.gain).map_err(|e| self.flag_error(&e))?;
        let x0 = match (typed.x0, self.preset) {
            (Some(c), _) => c.0.clone(),
            (None, Some(p)) => p.x0.to_vec(),
            (None, None) => {
                return Err(usage(format!(
                    "--x0: a system on R^n needs a start of {} numbers ({})",
                    system.dim(),
                    system.names().join(",")
                )));
            }
        };
        if x0.len() != system.dim() {
            return Err(usage(format!(
                "--x0: {} numbers, but the system has {} variables ({})",
                x0.len(),
                system.dim(),
                system.names().join(", ")
            )));
        }
        let h = system.energy(&x0);
        if !h.is_finite() || !system.casimir(&x0).is_finite() {
            return Err(usage(format!(
                "--x0: H or C is not finite at the start (H = {h})"
            )));
        }
        Ok(Some(Chosen {
            system,
            x0,
            structure,
            preset: self.preset,
            spec,
        }))
    }

    fn spec(&self, typed: &Typed<'_>) -> Result<PoissonSpec, CliError> {
        let mut spec = match (self.preset, self.algebra, &self.vars, &self.poisson) {
            (Some(p), ..) => p.spec(),
            (None, Some(a), ..) => PoissonSpec::with_algebra(a, "", "", &[], &[]),
            (None, None, Some(vars), Some(rows)) => PoissonSpec {
                variables: vars.split(',').map(|v| v.trim().to_owned()).collect(),
                rows: casimir_core::poisson::parse_rows(rows),
                hamiltonian: String::new(),
                casimir: String::new(),
                keep: Vec::new(),
                parameters: Vec::new(),
            },
            _ => return Err(usage("--vars: needs --poisson (the matrix Π)")),
        };
        match (typed.hamiltonian, typed.casimir) {
            (Some(h), Some(c)) => {
                spec.hamiltonian = h.to_owned();
                spec.casimir = c.to_owned();
            }
            _ if self.preset.is_some() => {}
            _ => {
                return Err(usage(
                    "--hamiltonian: a system on R^n needs --hamiltonian H and --casimir C (the Casimir to dissipate)",
                ));
            }
        }
        if !self.keep.is_empty() {
            spec.keep.clone_from(&self.keep);
        }
        for (i, (name, value)) in typed.params.iter().enumerate() {
            if typed.params[..i].iter().any(|(n, _)| n == name) {
                return Err(usage(format!(
                    "--param: '{name}' is given twice; give each parameter once"
                )));
            }
            match spec.parameters.iter_mut().find(|(n, _)| n == name) {
                Some(slot) => slot.1 = *value,
                None => spec.parameters.push((name.clone(), *value)),
            }
        }
        Ok(spec)
    }

    /// A core refusal as the command line says it: the flag, then why.
    fn flag_error(&self, e: &PoissonError) -> CliError {
        let structure_flag = if self.vars.is_some() {
            "--poisson"
        } else if self.algebra.is_some() {
            "--algebra"
        } else {
            "--preset"
        };
        let flag = match e.part {
            Where::Variables if self.vars.is_some() => "--vars",
            Where::Variables | Where::Poisson => structure_flag,
            Where::Hamiltonian => "--hamiltonian",
            Where::Casimir => "--casimir",
            Where::Keep(_) => "--keep",
            Where::Parameter => "--param",
        };
        usage(format!("{flag}: {}", e.message))
    }
}

pub(crate) fn usage(message: impl Into<String>) -> CliError {
    CliError::Usage(params::cut(&message.into(), 400))
}

/// `casimir simulate` on ℝⁿ.
///
/// # Errors
/// A failed step (status 1, after the rows computed before it) or a write error.
pub fn simulate(
    chosen: &Chosen,
    method: Method,
    times: &[f64],
    max_steps: u64,
    json: bool,
) -> Result<(), CliError> {
    // The core's one door (casimir_core::unified::simulate).
    let system = casimir_core::unified::System::Poisson(
        std::sync::Arc::new(chosen.system.clone()),
        chosen.spec.clone(),
    );
    let run = casimir_core::unified::simulate(&system, &chosen.x0, method, times, max_steps)
        .map_err(|e| usage(format!("--{}: {e}", e.key())))?;
    let failure = run.failure(&method);
    let rows = run.poisson_samples();
    write_stdout(|out| {
        if json {
            write_json(out, chosen, method, &rows, failure.as_deref())
        } else {
            writeln!(out, "{}", crate::export::rn_csv_header(&chosen.system))?;
            for r in &rows {
                writeln!(out, "{}", crate::export::rn_csv_row(r))?;
            }
            Ok(())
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
    chosen: &Chosen,
    method: Method,
    rows: &[PoissonSample],
    error: Option<&str>,
) -> std::io::Result<()> {
    let doc = crate::export::rn_json(
        &chosen.system,
        &chosen.structure,
        &chosen.x0,
        method.name(),
        rows,
        error,
    );
    serde_json::to_writer(&mut *out, &doc).map_err(std::io::Error::other)?;
    writeln!(out)
}

/// How long `check` follows the start to see where it settles.
const CHECK_T_END: f64 = casimir_core::poisson_run::LEVEL_SCAN_T;

fn vector(x: &[f64]) -> String {
    let parts: Vec<String> = x.iter().map(|v| format!("{v:.6}")).collect();
    format!("({})", parts.join(", "))
}

/// The critical points of `C` on the level of the start
/// ([`casimir_core::poisson_run::scan_level`], the app's list too): `check`
/// lists them, `fate` names its starts' ends by their numbers.
pub(crate) use casimir_core::poisson_run::LevelScan as Level;

pub(crate) fn level(chosen: &Chosen) -> Level {
    casimir_core::poisson_run::scan_level(&chosen.system, &chosen.x0)
}

/// The most starts `fate` follows on ℝⁿ.
pub const MAX_POISSON_FATES: usize = 100_000;

/// `casimir fate` on ℝⁿ: CSV `i,<vars>,fate,t_settle,<e_vars>` (`fate` is
/// `eq<k>`, `k` the number `check` gives the critical point, or `none`), and
/// the count of each fate on stderr; returns the starts and their fates.
///
/// # Errors
/// Too many starts, none on the level, or a write error.
pub fn fate(chosen: &Chosen, request: &FateRequest<'_>) -> Result<FateMap, CliError> {
    use casimir_core::poisson_fate::{poisson_fates, poisson_starts};
    let FateRequest {
        n,
        radius,
        t_max,
        json,
        gpu,
    } = *request;
    if n > MAX_POISSON_FATES {
        return Err(usage(format!(
            "--n: {n} starts on R^n is more than the limit of {MAX_POISSON_FATES}"
        )));
    }
    let s = &chosen.system;
    let Level { mut critical, .. } = level(chosen);
    let starts = poisson_starts(s, &chosen.x0, n, radius);
    if starts.is_empty() {
        return Err(CliError::Failed(anyhow::anyhow!(
            "no start within --radius {radius} of x0 could be moved onto its level; try a smaller --radius"
        )));
    }
    let threads = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    let clock = std::time::Instant::now();
    let (fates, engine) = match gpu {
        Some(gpu) => {
            let (fates, advanced) = crate::native::headless::gpu_rn_fates(
                gpu,
                s,
                &chosen.x0,
                &starts,
                &mut critical,
                t_max,
            )?;
            (fates, advanced.describe(gpu, t_max))
        }
        None => (
            poisson_fates(s, &chosen.x0, &starts, &mut critical, t_max, threads),
            format!("{threads} CPU threads"),
        ),
    };
    let seconds = clock.elapsed().as_secs_f64();
    let label = |f: Option<usize>| f.map_or("none".to_owned(), |i| format!("eq{}", i + 1));
    write_stdout(|out| {
        if json {
            let doc = serde_json::json!({
                "variables": s.names(),
                "critical": critical.iter().map(|c| serde_json::json!({
                    "x": c.x, "C": c.casimir, "stability": c.stability.label(), "eigenvalues": c.eigenvalues,
                })).collect::<Vec<_>>(),
                "starts": fates.iter().map(|f| serde_json::json!({
                    "x": f.start, "fate": label(f.fate), "t_settle": f.t_settle,
                })).collect::<Vec<_>>(),
            });
            serde_json::to_writer(&mut *out, &doc).map_err(std::io::Error::other)?;
            return writeln!(out);
        }
        let ends: Vec<String> = s.names().iter().map(|v| format!("e_{v}")).collect();
        writeln!(
            out,
            "i,{},fate,t_settle,{}",
            s.names().join(","),
            ends.join(",")
        )?;
        for (i, f) in fates.iter().enumerate() {
            let x: Vec<String> = f.start.iter().map(f64::to_string).collect();
            let e: Vec<String> = match f.fate {
                Some(k) => critical[k].x.iter().map(f64::to_string).collect(),
                None => vec![String::new(); s.dim()],
            };
            let t = f.t_settle.map_or(String::new(), |t| t.to_string());
            writeln!(
                out,
                "{i},{},{},{t},{}",
                x.join(","),
                label(f.fate),
                e.join(",")
            )?;
        }
        Ok(())
    })?;
    summarise(&fates, radius, &format!("{seconds:.2} s on {engine}"));
    Ok(FateMap {
        starts: fates.iter().map(|f| (f.start.clone(), f.fate)).collect(),
        critical,
    })
}

/// The share of each fate on stderr, with the time spent and where.
fn summarise(fates: &[casimir_core::poisson_fate::PoissonFate], radius: f64, spent: &str) {
    let mut counts: Vec<(String, usize)> = Vec::new();
    for f in fates {
        let l = f.fate.map_or("none".to_owned(), |i| format!("eq{}", i + 1));
        match counts.iter_mut().find(|c| c.0 == l) {
            Some(c) => c.1 += 1,
            None => counts.push((l, 1)),
        }
    }
    counts.sort();
    let summary: Vec<String> = counts
        .iter()
        .map(|(l, c)| format!("{l} {:.1} %", 100.0 * *c as f64 / fates.len() as f64))
        .collect();
    eprintln!(
        "casimir: {} starts within {radius}·|x0| of x0 on its level: {}; {spent}",
        fates.len(),
        summary.join(", ")
    );
}

/// What `fate` on ℝⁿ is asked for: `n` starts within `radius·|x0|` of x0,
/// followed to `t_max` on the CPU, or on `gpu` where given.
pub struct FateRequest<'a> {
    /// Starts.
    pub n: usize,
    /// Their distance from x0, relative to `|x0|`.
    pub radius: f64,
    /// The longest time a start is followed.
    pub t_max: f64,
    /// JSON rather than CSV.
    pub json: bool,
    /// The GPU, for `--device gpu`.
    pub gpu: Option<&'a crate::native::gpu::Gpu>,
}

/// What `fate` on ℝⁿ found, for its picture.
pub struct FateMap {
    /// Each start and the index of the critical point it reached.
    pub starts: Vec<(Vec<f64>, Option<usize>)>,
    /// The critical points, numbered as `check` numbers them.
    pub critical: Vec<Critical>,
}

/// `casimir check` on ℝⁿ.
///
/// # Errors
/// A failed check ([`CliError::ChecksFailed`]) or a write error.
pub fn check(chosen: &Chosen) -> Result<(), CliError> {
    let s = &chosen.system;
    let Level {
        critical,
        end,
        error,
    } = level(chosen);
    let at_rest: Vec<Vec<f64>> = critical
        .iter()
        .filter(|c| c.at_rest())
        .map(|c| c.x.clone())
        .collect();
    let checks = poisson_checks(s, &at_rest);
    let failed = checks.iter().filter(|c| c.status == Status::Fail).count();
    let names = s.names().join(", ");
    write_stdout(|out| {
        let sources = s.sources();
        writeln!(
            out,
            "system on R^{} ({}; {names}): H = {}, C = {}{}",
            s.dim(),
            chosen.structure,
            sources[0],
            sources[1],
            sources[2..]
                .iter()
                .enumerate()
                .map(|(j, k)| format!(", kept K{} = {k}", j + 1))
                .collect::<String>()
        )?;
        if let Some(p) = chosen.preset {
            writeln!(out, "{}: {}\n  ({})", p.name, p.about, p.source)?;
        }
        writeln!(
            out,
            "PASS    the structure: Π antisymmetric, the Jacobi identity, Π∇C = 0 and Π∇K_j = 0\n        at {} sample points in [-1.5, 1.5]^{} (a failing structure is refused before this)",
            casimir_core::poisson::structure::SAMPLES,
            s.dim()
        )?;
        super::output::write_checks(out, &checks)?;
        let kept = s.kept_values(&chosen.x0);
        let level: String = kept
            .iter()
            .enumerate()
            .map(|(j, k)| format!(", K{} = {k:.6}", j + 1))
            .collect();
        writeln!(
            out,
            "the level of x0 = {}: H = {:.6}{level}; the leaf of x0: C = {:.6}",
            vector(&chosen.x0),
            s.energy(&chosen.x0),
            s.casimir(&chosen.x0)
        )?;
        writeln!(
            out,
            "critical points of C on that level (Theorem 3.4 with psi = C: the Hessian of C - lambda H - sum mu_j K_j on the level's tangent space):"
        )?;
        write_critical(out, &critical)?;
        write_end(out, s, end.as_ref(), error.as_ref(), &critical)?;
        writeln!(
            out,
            "{} checks: {} passed, {failed} failed",
            checks.len() + 1,
            checks.len() + 1 - failed
        )
    })?;
    if failed == 0 {
        Ok(())
    } else {
        Err(CliError::ChecksFailed)
    }
}

/// The critical points, one line each (a family's points once).
fn write_critical(out: &mut dyn Write, critical: &[Critical]) -> std::io::Result<()> {
    for (i, c) in critical.iter().enumerate() {
        // Points of one family (a symmetry's orbit: the same C and
        // spectrum, a zero eigenvalue along it) are shown once.
        let same = |d: &Critical| {
            d.stability == Stability::Undecided
                && (d.casimir - c.casimir).abs() <= 1e-9 * (1.0 + c.casimir.abs())
                && d.eigenvalues
                    .iter()
                    .zip(&c.eigenvalues)
                    .all(|(a, b)| (a - b).abs() <= 1e-6)
        };
        if i > 0 && same(&critical[i - 1]) {
            continue;
        }
        let family = critical[i..].iter().take_while(|d| same(d)).count();
        let eig: Vec<String> = c.eigenvalues.iter().map(|e| format!("{e:.4e}")).collect();
        writeln!(
            out,
            "  [{}] {}  C = {:.6}  eigenvalues {}  {}{}{}",
            i + 1,
            vector(&c.x),
            c.casimir,
            eig.join(", "),
            c.stability.label(),
            if c.at_rest() {
                String::new()
            } else {
                format!(" (moving: |Π∇H| = {:.2e}, not an equilibrium)", c.speed)
            },
            if family > 1 {
                format!(
                    " (one of a family: {family} points of it found, [{}]..[{}])",
                    i + 1,
                    i + family
                )
            } else {
                String::new()
            }
        )?;
    }
    Ok(())
}

/// Where the simulation from the start ends, beside the critical points.
fn write_end(
    out: &mut dyn Write,
    s: &PoissonSystem,
    end: Option<&PoissonSample>,
    error: Option<&casimir_core::StepError>,
    critical: &[Critical],
) -> std::io::Result<()> {
    match (end, error) {
        (Some(r), _) => {
            let speed = s.field(&r.x).iter().map(|v| v * v).sum::<f64>().sqrt();
            let nearest = critical
                .iter()
                .enumerate()
                .map(|(i, c)| {
                    let d =
                        c.x.iter()
                            .zip(&r.x)
                            .map(|(a, b)| (a - b).powi(2))
                            .sum::<f64>();
                    (i, d.sqrt())
                })
                .min_by(|a, b| a.1.total_cmp(&b.1));
            let verdict = match nearest {
                Some((i, d)) if d < 1e-4 => format!(
                    "at critical point [{}] ({}), {d:.1e} from it",
                    i + 1,
                    critical[i].stability.label()
                ),
                _ => "at none of the critical points found".to_owned(),
            };
            writeln!(
                out,
                "the simulation from x0 (dop853, rtol 1e-11) ends at t = {CHECK_T_END}: {}  C = {:.6}  |x'| = {speed:.2e}: {verdict}",
                vector(&r.x),
                r.c
            )?;
        }
        (None, Some(e)) => writeln!(out, "the simulation from x0 stopped: {e}")?,
        (None, None) => writeln!(out, "the simulation from x0 wrote no samples")?,
    }
    Ok(())
}
