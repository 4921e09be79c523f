//! `casimir sweep`: the fate fractions of every start on the level of `x₀`
//! across one parameter of the rigid body ([`casimir_core::sweep`]), as CSV or
//! JSON and (with `--out`) the stacked curves; `--shard I/N` computes one
//! share of the values, and `casimir merge` joins the shards' CSV back into
//! the one-process result, refusing parts of other sweeps, missing shards
//! and doubled ones.
//!
//! Every row carries the sweep's key and its shard (`sweep`, `shard`), so a
//! part says what it is part of; the merged file says `shard` 0/1, as the
//! unsharded run does, so the two are equal byte for byte.

use std::fmt::Write as _;
use std::path::PathBuf;

use casimir_core::studies::formula_sweep::{AnySweep, FormulaSweep};
use casimir_core::sweep::{Parameter, Range, Row, Starts, Sweep, parse_named};
use clap::Args;

use crate::native::flags::image_path;
use crate::native::output::{CliError, write_stdout};
use crate::native::setting_flags::{Device, parse_size};
use crate::setting::params::{self, RawSetting};

/// Arguments of `casimir sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    /// The parameter and its values, NAME=START:END:COUNT (COUNT ≥ 2): m0,
    /// an inertia I1, I2, I3, or the gain k. `m0` puts a case without one
    /// into Case III.
    #[arg(long, value_parser = parse_named, allow_hyphen_values = true)]
    param: (String, Range),
    /// The Casimir case: free, I, I-C1, II, III.
    #[arg(long, default_value = "I", value_parser = params::case_name)]
    case: casimir_core::CaseKind,
    /// Moments of inertia I1,I2,I3.
    #[arg(long, default_value = "4,1.5,1", value_parser = params::inertia, allow_hyphen_values = true)]
    inertia: [f64; 3],
    /// The start whose energy level is mapped (default: the paper's).
    #[arg(long, value_parser = params::coordinates, allow_hyphen_values = true)]
    x0: Option<params::Coordinates>,
    /// M0 where the case needs one and the sweep does not move it.
    #[arg(long, value_parser = params::number, allow_hyphen_values = true)]
    m0: Option<f64>,
    /// Dissipation gain k.
    #[arg(long, default_value_t = 1.0, value_parser = params::positive, allow_hyphen_values = true)]
    gain: f64,
    /// Sweep a typed or ℝⁿ preset instead of the rigid body (heavy-top,
    /// lagrange-top, so4, rotor; maxwell-bloch, rikitake, …): --param then
    /// names one of its formula parameters (the rotor's k) or `gain`, and
    /// its attractors are matched from value to value by distance (A1,
    /// A2, …).
    #[arg(long)]
    preset: Option<String>,
    /// A preset's starts: within this radius (relative to |x0|) of x0, as
    /// `fate --radius`.
    #[arg(long, default_value_t = 0.3, value_parser = params::positive, allow_hyphen_values = true)]
    radius: f64,
    /// The starts of each value: the ROWSxCOLS (θ, φ) grid of the energy
    /// ellipsoid (the chart `fate --grid` uses).
    #[arg(long, value_parser = super::fate::parse_grid, conflicts_with = "n", allow_hyphen_values = true)]
    grid: Option<(usize, usize)>,
    /// Or a Fibonacci lattice of N starts (default 2000).
    #[arg(long, value_parser = params::count, allow_hyphen_values = true)]
    n: Option<u64>,
    /// How long a start may take to settle.
    #[arg(long, default_value_t = 3000.0, value_parser = params::positive, allow_hyphen_values = true)]
    t_max: f64,
    /// Only this shard's values, I/N (0 ≤ I < N: values I, I + N, …), or
    /// `auto`: I and N from SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT, or
    /// from Kubernetes' JOB_COMPLETION_INDEX with --shards N.
    #[arg(long, allow_hyphen_values = true)]
    shard: Option<String>,
    /// N for `--shard auto` under Kubernetes (an Indexed Job's completions).
    #[arg(long)]
    shards: Option<usize>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = SweepFormat::Csv)]
    format: SweepFormat,
    /// Classify each value's starts on the `cpu` (f64 DP5(4), rtol 1e-9) or
    /// the `gpu` (the fate map's f32 RK4 compute shader, as `fate --device
    /// gpu`; the rigid body's sweeps and a preset on ℝⁿ's).
    #[arg(long, value_enum, default_value_t = Device::Cpu)]
    device: Device,
    /// Also draw the stacked curves to this PNG.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Size of the picture WIDTHxHEIGHT.
    #[arg(long, default_value = "900x600", value_parser = parse_size, allow_hyphen_values = true)]
    size: (u32, u32),
    /// The graphics API to draw with (see `casimir screenshot --help`).
    #[arg(long, value_enum, default_value_t = crate::native::headless::Backend::Any)]
    backend: crate::native::headless::Backend,
}

/// Arguments of `casimir merge`.
/// How `sweep` writes its rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SweepFormat {
    /// Comma-separated, a header first.
    Csv,
    /// One JSON document.
    Json,
    /// Apache Parquet (typed columns, one row group per shard), binary on
    /// standard output: redirect it to a file.
    Parquet,
}

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The shards' files (`casimir sweep --shard I/N` each, CSV or
    /// `.parquet`), any order.
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    /// Write the merged rows here instead of standard output (Parquet
    /// where the name ends in `.parquet`, else CSV).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// `--shard`: `I/N`, or `auto` from the cluster's environment.
fn shard_of(args: &SweepArgs) -> Result<(usize, usize), CliError> {
    let usage = |m: String| CliError::Usage(format!("--shard: {m}"));
    let Some(text) = args.shard.as_deref() else {
        if args.shards.is_some() {
            return Err(CliError::Usage(
                "--shards: only with --shard auto".to_owned(),
            ));
        }
        return Ok((0, 1));
    };
    let env = |name: &str| std::env::var(name).ok().filter(|v| !v.trim().is_empty());
    let number = |name: &str, v: &str| {
        v.trim()
            .parse::<usize>()
            .map_err(|_| usage(format!("{name}={v} is not a whole number")))
    };
    let (i, n) = if text == "auto" {
        match (
            env("SLURM_ARRAY_TASK_ID"),
            env("SLURM_ARRAY_TASK_COUNT"),
            env("JOB_COMPLETION_INDEX"),
        ) {
            (Some(i), Some(n), _) => (
                number("SLURM_ARRAY_TASK_ID", &i)?,
                number("SLURM_ARRAY_TASK_COUNT", &n)?,
            ),
            (_, _, Some(i)) => {
                let n = args.shards.ok_or_else(|| {
                    usage(
                        "auto under Kubernetes (JOB_COMPLETION_INDEX) needs --shards N".to_owned(),
                    )
                })?;
                (number("JOB_COMPLETION_INDEX", &i)?, n)
            }
            _ => {
                return Err(usage(
                    "auto needs SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT (sbatch --array) or JOB_COMPLETION_INDEX (an Indexed Job)".to_owned(),
                ));
            }
        }
    } else {
        let (i, n) = text.split_once('/').ok_or_else(|| {
            usage(format!(
                "expected I/N or auto, got '{}'",
                params::shown(text)
            ))
        })?;
        (number("I", i)?, number("N", n)?)
    };
    if n == 0 || i >= n {
        return Err(usage(format!("{i}/{n}: the shard is I/N with 0 ≤ I < N")));
    }
    Ok((i, n))
}

fn sweep_of(args: &SweepArgs) -> Result<AnySweep, CliError> {
    if let Some(key) = &args.preset {
        return preset_sweep(args, key);
    }
    let (name, range) = args.param.clone();
    let parameter =
        Parameter::parse(&name).map_err(|e| CliError::Usage(format!("--param: {e}")))?;
    let x0 = match &args.x0 {
        Some(c) => c
            .triple()
            .map_err(|e| CliError::Usage(format!("--x0: {e}")))?,
        None => casimir_core::base::paper::PAPER_X0,
    };
    // M0 is needed by the case unless the sweep moves it.
    let m0 = args
        .m0
        .or((parameter == Parameter::M0).then_some(range.start));
    let raw = RawSetting {
        case: args.case,
        inertia: args.inertia,
        x0,
        m0,
        gain: args.gain,
        ..RawSetting::default()
    };
    let base = raw
        .build()
        .map_err(|e| CliError::Usage(format!("--{}: {}", e.key.key(), e.message)))?;
    let starts = match (args.grid, args.n) {
        (Some((r, c)), _) => Starts::Grid(r, c),
        (None, Some(n)) => Starts::Lattice(n as usize),
        (None, None) => Starts::Lattice(2000),
    };
    let cells = starts.count() as f64 * range.count as f64;
    if cells > 1e9 {
        return Err(CliError::Usage(format!(
            "--param: {} values × {} starts is {} particles to follow, more than the limit of 1e9",
            range.count,
            starts.count(),
            casimir_core::error::number(cells)
        )));
    }
    Ok(AnySweep::RigidBody(Sweep {
        base,
        parameter,
        range,
        starts,
        t_max: args.t_max,
    }))
}

/// The sweep of a preset's formula parameter (or `gain`).
fn preset_sweep(args: &SweepArgs, key: &str) -> Result<AnySweep, CliError> {
    use casimir_core::studies::formula_sweep::Text;
    use casimir_core::unified::System;
    let usage = |flag: &str, e: String| CliError::Usage(format!("--{flag}: {e}"));
    let (system, start) = System::preset(key, args.gain).map_err(|e| usage("preset", e))?;
    let x0 = match &args.x0 {
        Some(c) => system.point(&c.0).map_err(|e| usage("x0", e))?,
        None => start,
    };
    let text = Text::of(&system).ok_or_else(|| {
        usage(
            "preset",
            format!("{key} is the rigid body: sweep it with --case"),
        )
    })?;
    let starts = match (args.grid, args.n) {
        (Some((r, c)), _) => casimir_core::unified::fates::Starts::Grid(r, c),
        (None, n) => casimir_core::unified::fates::Starts::Count(n.unwrap_or(200) as usize),
    };
    let (parameter, range) = args.param.clone();
    let sweep = FormulaSweep {
        text,
        gain: args.gain,
        x0,
        parameter,
        range,
        starts,
        radius: args.radius,
        axes: (0, 1),
        t_max: args.t_max,
    };
    sweep.check().map_err(|e| usage("param", e))?;
    Ok(AnySweep::Formula(sweep))
}

/// The CSV header of a sweep of `name`.
fn header(name: &str) -> String {
    format!("{name},fate,count,fraction,certified,median_t_settle,error,index,shard,sweep")
}

/// A field for a CSV row: quoted where it holds a comma or a quote.
fn field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_owned()
    }
}

fn csv_line(row: &Row, shard: (usize, usize), key: &str) -> String {
    let median = row.median_t_settle.map_or(String::new(), |t| t.to_string());
    format!(
        "{},{},{},{},{},{median},{},{},{}/{},{key}",
        row.value,
        field(&row.fate),
        row.count,
        row.fraction,
        row.certified,
        field(row.error.as_deref().unwrap_or("")),
        row.index,
        shard.0,
        shard.1
    )
}

pub(crate) fn sweep(args: &SweepArgs) -> Result<(), CliError> {
    let shard = shard_of(args)?;
    let sweep = sweep_of(args)?;
    if let Some(out) = &args.out {
        image_path("--out", out).map_err(CliError::Usage)?;
    }
    if shard.1 > sweep.count() {
        return Err(CliError::Usage(format!(
            "--shard: {} shards for {} values; give at most one shard a value",
            shard.1,
            sweep.count()
        )));
    }
    let indices = sweep
        .indices(Some(shard))
        .map_err(|e| CliError::Usage(format!("--shard: {e}")))?;
    let threads = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
    let start = std::time::Instant::now();
    let (rows, device) = match (args.device, &sweep) {
        (Device::Cpu, _) => (
            sweep.rows(&indices, threads),
            format!("{threads} CPU threads"),
        ),
        (Device::Gpu, AnySweep::RigidBody(s)) => gpu_rows(s, &indices, args.backend)?,
        (Device::Gpu, AnySweep::Formula(s)) if s.is_rn() => {
            rn_gpu_rows(s, &indices, threads, args.backend)?
        }
        (Device::Gpu, AnySweep::Formula(_)) => {
            return Err(CliError::Usage(
                "--device: a typed preset's sweep is computed on the CPU for now (a preset on R^n's takes the GPU)".to_owned(),
            ));
        }
    };
    let seconds = start.elapsed().as_secs_f64();
    let key = sweep.key();
    let name = sweep.name();
    let name = name.as_str();
    write_stdout(|out| match args.format {
        SweepFormat::Csv => {
            writeln!(out, "{}", header(name))?;
            for row in &rows {
                writeln!(out, "{}", csv_line(row, shard, &key))?;
            }
            Ok(())
        }
        SweepFormat::Parquet => {
            let fields: Vec<Vec<String>> = rows
                .iter()
                .map(|r| split_csv(&csv_line(r, shard, &key)))
                .collect();
            let bytes =
                super::sweep_parquet::write(name, &[fields]).map_err(std::io::Error::other)?;
            out.write_all(&bytes)
        }
        SweepFormat::Json => {
            let doc = serde_json::json!({
                "sweep": key,
                "parameter": name,
                "values": sweep.count(),
                "shard": format!("{}/{}", shard.0, shard.1),
                "starts": sweep.starts(),
                "rows": rows.iter().map(|r| serde_json::json!({
                    name: r.value,
                    "index": r.index,
                    "fate": r.fate,
                    "count": r.count,
                    "fraction": r.fraction,
                    "certified": r.certified,
                    "median_t_settle": r.median_t_settle,
                    "error": r.error,
                })).collect::<Vec<_>>(),
            });
            serde_json::to_writer(&mut *out, &doc).map_err(std::io::Error::other)?;
            writeln!(out)
        }
    })?;
    if let Some(path) = &args.out {
        draw_curves(args, path, &rows, name)?;
    }
    for line in casimir_core::sweep::transitions(name, &rows) {
        eprintln!("casimir: {line}");
    }
    eprintln!(
        "casimir: sweep of {name} over {} of {} values (shard {}/{}), {} starts each: {seconds:.1} s on {device}",
        indices.len(),
        sweep.count(),
        shard.0,
        shard.1,
        sweep.starts()
    );
    Ok(())
}

/// The rows of the values `indices`, each value's starts classified on the
/// GPU (one dispatch chain a value), and the device in words.
fn gpu_rows(
    sweep: &Sweep,
    indices: &[usize],
    backend: crate::native::headless::Backend,
) -> Result<(Vec<Row>, String), CliError> {
    let gpu = crate::native::headless::Gpu::on(backend)?;
    let mut rows = Vec::new();
    for &i in indices {
        match sweep.value_at(i) {
            Ok(value) => {
                let (outcomes, _) = crate::native::gpu_fates::gpu_fates_timed(
                    &gpu,
                    &value.body,
                    &value.starts,
                    sweep.t_max,
                )
                .map_err(CliError::Failed)?;
                rows.extend(value.rows(&outcomes));
            }
            Err(row) => rows.push(row),
        }
    }
    Ok((rows, gpu.describe()))
}

/// A sweep on ℝⁿ with every value's starts followed on the GPU
/// ([`crate::native::headless::gpu_rn_fates`], as `fate --device gpu`).
fn rn_gpu_rows(
    sweep: &FormulaSweep,
    indices: &[usize],
    threads: usize,
    backend: crate::native::headless::Backend,
) -> Result<(Vec<Row>, String), CliError> {
    let gpu = crate::native::headless::Gpu::on(backend)?;
    crate::native::headless::require_compute(&gpu)?;
    let follow = |s: &casimir_core::poisson::PoissonSystem,
                  x0: &[f64],
                  starts: &[Vec<f64>],
                  critical: &mut Vec<casimir_core::poisson::equilibria::Critical>,
                  t_max: f64| {
        crate::native::headless::gpu_rn_fates(&gpu, s, x0, starts, critical, t_max)
            .map(|(fates, _)| fates)
            .map_err(|e| e.to_string())
    };
    let rows = sweep.rows_followed(indices, threads, Some(&follow));
    Ok((rows, gpu.describe()))
}

fn draw_curves(
    args: &SweepArgs,
    path: &std::path::Path,
    rows: &[Row],
    name: &str,
) -> Result<(), CliError> {
    let title = format!(
        "fate fractions across {name} (darker, hatched: Theorem 3.4's certified share of the level)"
    );
    super::draw_png(args.backend, args.size, path, |ui, size| {
        crate::ui::sweep::show(ui, rows, name, size, &title);
    })
}

/// A CSV line split at the commas outside quotes.
fn split_csv(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur)),
            c => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// One shard's CSV, read and checked on its own.
struct Part {
    header: String,
    /// The sweep's key (`None` for a part without rows).
    key: Option<String>,
    /// Its shard `(i, n)`.
    shard: Option<(usize, usize)>,
    /// Its rows, each with its value's index, written for the merged file.
    rows: Vec<(usize, String)>,
}

use super::sweep_parquet::COLUMNS;

/// Whether `path` names a Parquet file (by its extension).
fn is_parquet(path: &std::path::Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("parquet"))
}

fn read_part(path: &std::path::Path) -> Result<Part, CliError> {
    let usage = |m: String| CliError::Usage(format!("{}: {m}", path.display()));
    let text = if is_parquet(path) {
        // The Parquet part as the CSV it stands for: the same checks follow.
        let (parameter, rows) = super::sweep_parquet::read(path).map_err(usage)?;
        let mut text = header(&parameter);
        for r in rows {
            text.push('\n');
            text.push_str(&r.iter().map(|f| field(f)).collect::<Vec<_>>().join(","));
        }
        text
    } else {
        std::fs::read_to_string(path).map_err(|e| usage(format!("cannot be read ({e})")))?
    };
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default().to_owned();
    let columns = split_csv(&header);
    if columns.len() != 10 || columns[1..] != COLUMNS {
        return Err(usage(format!(
            "not the CSV of casimir sweep (its header is '{}')",
            params::shown(&header)
        )));
    }
    let mut part = Part {
        header,
        key: None,
        shard: None,
        rows: Vec::new(),
    };
    for line in lines.filter(|l| !l.trim().is_empty()) {
        let mut f = split_csv(line);
        if f.len() != 10 {
            return Err(usage(format!(
                "a row of {} fields, not 10: '{}'",
                f.len(),
                params::shown(line)
            )));
        }
        let shard = f[8]
            .split_once('/')
            .and_then(|(i, n)| Some((i.parse::<usize>().ok()?, n.parse::<usize>().ok()?)))
            .ok_or_else(|| usage(format!("shard '{}' is not I/N", params::shown(&f[8]))))?;
        if part.key.as_ref().is_some_and(|k| *k != f[9]) || part.shard.is_some_and(|s| s != shard) {
            return Err(usage("rows of more than one sweep or shard".to_owned()));
        }
        part.key = Some(f[9].clone());
        part.shard = Some(shard);
        let index: usize = f[7]
            .parse()
            .map_err(|_| usage(format!("index '{}' is not a number", params::shown(&f[7]))))?;
        f[8] = "0/1".to_owned();
        part.rows.push((
            index,
            f.iter().map(|s| field(s)).collect::<Vec<_>>().join(","),
        ));
    }
    Ok(part)
}

pub(crate) fn merge(args: &MergeArgs) -> Result<(), CliError> {
    let usage = CliError::Usage;
    let parts: Vec<(PathBuf, Part)> = args
        .parts
        .iter()
        .map(|p| read_part(p).map(|part| (p.clone(), part)))
        .collect::<Result<_, _>>()?;
    let (first_path, first) = &parts[0];
    let key = parts.iter().find_map(|(_, p)| p.key.clone());
    let n = parts
        .iter()
        .find_map(|(_, p)| p.shard.map(|s| s.1))
        .ok_or_else(|| usage("the parts hold no rows".to_owned()))?;
    let mut seen: Vec<Option<&PathBuf>> = vec![None; n];
    for (path, part) in &parts {
        if part.header != first.header {
            return Err(usage(format!(
                "{}: a sweep of another parameter ({} against {} in {})",
                path.display(),
                split_csv(&part.header)[0],
                split_csv(&first.header)[0],
                first_path.display()
            )));
        }
        if part.key.is_some() && part.key != key {
            return Err(usage(format!(
                "{}: a part of another sweep (its setting, range, starts or --t-max differ from {}'s)",
                path.display(),
                first_path.display()
            )));
        }
        let Some((i, m)) = part.shard else { continue };
        if m != n {
            return Err(usage(format!(
                "{}: shard {i}/{m} of a {m}-way split, the others are of {n}",
                path.display()
            )));
        }
        if let Some(other) = seen[i] {
            return Err(usage(format!(
                "shard {i} is given twice: {} and {}",
                other.display(),
                path.display()
            )));
        }
        seen[i] = Some(path);
    }
    let missing: Vec<String> = (0..n)
        .filter(|&i| seen[i].is_none())
        .map(|i| format!("{i}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(usage(format!(
            "shard{} {} missing",
            if missing.len() > 1 { "s" } else { "" },
            missing.join(", ")
        )));
    }
    // Stable: within a value, the rows keep their order (fate order).
    let mut rows: Vec<&(usize, String)> = parts.iter().flat_map(|(_, p)| &p.rows).collect();
    rows.sort_by_key(|r| r.0);
    let mut text = String::new();
    let _ = writeln!(text, "{}", first.header);
    for (_, line) in &rows {
        let _ = writeln!(text, "{line}");
    }
    let write_failed = |path: &std::path::Path, e: String| {
        CliError::Failed(anyhow::anyhow!("writing {}: {e}", path.display()))
    };
    match &args.out {
        Some(path) if is_parquet(path) => {
            let fields: Vec<Vec<String>> = rows.iter().map(|(_, line)| split_csv(line)).collect();
            let name = split_csv(&first.header).remove(0);
            let bytes =
                super::sweep_parquet::write(&name, &[fields]).map_err(|e| write_failed(path, e))?;
            std::fs::write(path, bytes).map_err(|e| write_failed(path, e.to_string()))?;
        }
        Some(path) => std::fs::write(path, text).map_err(|e| write_failed(path, e.to_string()))?,
        None => write_stdout(|out| out.write_all(text.as_bytes()))?,
    }
    eprintln!("casimir: merged {n} shards, {} rows", rows.len());
    Ok(())
}
