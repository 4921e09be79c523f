//! `casimir fate`: where every start of a lattice (or, with `--grid`, of a
//! (θ, φ) grid) on the energy level ends, with its settling time; with
//! `--out` the fate map drawn on the ellipsoid, with `--equirect` the grid
//! itself as an image.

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
    /// Number of starts on the level (a Fibonacci lattice; default 20000,
    /// or 200 around x0 for a system on ℝⁿ).
    #[arg(long, value_parser = params::count, allow_hyphen_values = true)]
    n: Option<u64>,
    /// Starts on a (θ, φ) grid of ROWSxCOLS cells instead of the lattice:
    /// x = √(2Iₖh)·uₖ(θᵢ, φⱼ) with θᵢ = π(i + ½)/rows from the +x₃ pole and
    /// φⱼ = 2π(j + ½)/cols, every start classified; the CSV is then
    /// i,j,x1,x2,x3,fate,t_settle (row i, column j), and --out draws this grid.
    /// A typed system's grid is its level seen from the origin: the start of
    /// cell (i, j) is where the ray in the direction u(θᵢ, φⱼ) first meets
    /// H = h in the view cube (`off` where it does not); its CSV adds e1,e2,e3.
    #[arg(long, value_parser = parse_grid, conflicts_with = "n", allow_hyphen_values = true)]
    grid: Option<(usize, usize)>,
    /// Also write the --grid as a PNG, one pixel a start (row i from the top,
    /// column j from the left): the fate colours, darker the later a start
    /// settles, as the map on the ellipsoid (a typed cell off the level:
    /// transparent).
    #[arg(long, requires = "grid")]
    equirect: Option<std::path::PathBuf>,
    /// A typed system's starts: Fibonacci directions at this radius
    /// (relative to |x0|) around x0, moved onto the level along ∇H (on ℝⁿ:
    /// pseudo-random directions, moved onto the level of H and every kept K).
    #[arg(long, default_value_t = 0.3, value_parser = params::positive, allow_hyphen_values = true)]
    radius: f64,
    /// On ℝⁿ with --grid: the two variables whose directions, projected
    /// onto the level's tangent space at x0, span the slice the grid is laid
    /// on (VAR,VAR; default the first two variables).
    #[arg(long)]
    slice: Option<String>,
    /// On ℝⁿ with --grid: the slice's half-width, relative to |x0|.
    #[arg(long, default_value_t = 1.0, value_parser = params::positive, allow_hyphen_values = true)]
    half_width: f64,
    /// The longest time a start is followed.
    #[arg(long, default_value_t = 3000.0, value_parser = params::positive, allow_hyphen_values = true)]
    t_max: f64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    format: Format,
    /// Compute on the `cpu` (f64 DP5(4), rtol 1e-9; DOP853 on ℝⁿ) or the
    /// `gpu` (the cloud's f32 RK4 compute shader; for a typed system its
    /// formulas compiled to WGSL, on ℝⁿ its formulas and field, each step
    /// put back on the level of H and the kept Casimirs).
    #[arg(long, value_enum, default_value_t = Device::Cpu)]
    device: Device,
    /// Also draw the fate map on the energy ellipsoid to this PNG, as the
    /// app shows it: the --grid, or else the app's grids from 32×64 refined
    /// near the boundaries up to 512×1024 (on the CPU). A typed system: its
    /// level with each start a dot in its fate's colour, or with --grid the
    /// map drawn on the level surface; on ℝⁿ dots in the structure's views.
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

/// `casimir fate` on ℝⁿ: the flags it refuses there, then the starts
/// around x0 and, with `--out`, their picture.
fn fate_rn(args: &FateArgs, chosen: &crate::native::poisson_cli::Chosen) -> Result<(), CliError> {
    if let Some(grid) = args.grid {
        return super::fate_slice::fate_slice(&super::fate_slice::SliceRun {
            chosen,
            grid,
            slice: args.slice.as_deref(),
            half_width: args.half_width,
            t_max: args.t_max,
            json: args.format == Format::Json,
            equirect: args.equirect.as_deref(),
            out: args.out.as_deref(),
            size: args.size,
            backend: args.backend,
            device: args.device,
        });
    }
    if args.slice.is_some() {
        return Err(CliError::Usage(
            "--slice: the slice is the plane a --grid on R^n is laid on; give --grid ROWSxCOLS"
                .to_owned(),
        ));
    }
    if let Some(out) = &args.out {
        crate::native::flags::image_path("--out", out).map_err(CliError::Usage)?;
    }
    let gpu = match args.device {
        Device::Gpu => Some(crate::native::gpu::Gpu::on(args.backend)?),
        Device::Cpu => None,
    };
    let map = crate::native::poisson_cli::fate(
        chosen,
        &crate::native::poisson_cli::FateRequest {
            n: args.n.unwrap_or(200) as usize,
            radius: args.radius,
            t_max: args.t_max,
            json: args.format == Format::Json,
            gpu: gpu.as_ref(),
        },
    )?;
    match &args.out {
        Some(out) => crate::native::poisson_pictures::draw_fates(
            chosen,
            &map.starts,
            &map.critical.iter().map(|c| c.x.clone()).collect::<Vec<_>>(),
            &crate::native::poisson_pictures::FatePicture {
                out,
                size: args.size,
                backend: args.backend,
            },
        ),
        None => Ok(()),
    }
}

/// The most starts `casimir fate` takes.
pub const MAX_FATE_POINTS: u64 = 2_000_000;

/// Parses `--grid ROWSxCOLS`: each side at least 1, at most 8192 (a GPU
/// texture's side), and no more than [`MAX_FATE_POINTS`] starts in all.
pub(crate) fn parse_grid(text: &str) -> Result<(usize, usize), String> {
    let (r, c) = text.split_once(['x', 'X']).ok_or_else(|| {
        format!(
            "expected ROWSxCOLS, e.g. 256x512, got '{}'",
            params::shown(text)
        )
    })?;
    let side = |s: &str| {
        s.trim()
            .parse::<usize>()
            .ok()
            .filter(|v| (1..=8192).contains(v))
            .ok_or_else(|| format!("'{}' is not a side between 1 and 8192", params::shown(s)))
    };
    let (rows, cols) = (side(r)?, side(c)?);
    if (rows * cols) as u64 > MAX_FATE_POINTS {
        return Err(format!(
            "{rows}x{cols} is {} starts, more than the limit of {MAX_FATE_POINTS}",
            rows * cols
        ));
    }
    Ok((rows, cols))
}

/// `casimir fate`: the lattice, each start's fate and settling time, and one
/// summary line (counts per fate, time taken) on stderr.
pub(crate) fn fate(args: &FateArgs) -> Result<(), CliError> {
    use casimir_core::fate::lattice;
    let setting = setting_with_warnings(&args.setting)?;
    let n = args.n.unwrap_or(20_000);
    if n > MAX_FATE_POINTS {
        return Err(CliError::Usage(format!(
            "--n: {n} starts is more than the limit of {MAX_FATE_POINTS}"
        )));
    }
    if let Some(chosen) = args.setting.poisson_system()? {
        return fate_rn(args, &chosen);
    }
    if let Some(system) = args.setting.custom_system()? {
        if let Some(out) = &args.out {
            image_path("--out", out).map_err(CliError::Usage)?;
        }
        if let Some(out) = &args.equirect {
            image_path("--equirect", out).map_err(CliError::Usage)?;
        }
        let spec = args.setting.raw().system;
        let picture =
            args.out
                .as_deref()
                .zip(spec)
                .map(|(out, spec)| super::fate_typed::TypedPicture {
                    out,
                    size: args.size,
                    backend: args.backend,
                    setting,
                    spec,
                });
        return super::fate_typed::fate(&super::fate_typed::TypedFate {
            system,
            x0: setting.x0,
            n: n as usize,
            radius: args.radius,
            t_max: args.t_max,
            format: args.format,
            device: args.device,
            backend: args.backend,
            grid: args.grid,
            equirect: args.equirect.as_deref(),
            picture,
        });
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
    if let Some(out) = &args.equirect {
        image_path("--equirect", out).map_err(CliError::Usage)?;
    }
    let start = std::time::Instant::now();
    let starts = match args.grid {
        Some((rows, cols)) => casimir_core::fate_grid::grid(&body, h, rows, cols),
        None => lattice(&body, h, n as usize),
    };
    let (outcomes, device) = classify_all(args, &body, &starts)?;
    let seconds = start.elapsed().as_secs_f64();
    let grid = args.grid.map(|(rows, cols)| {
        casimir_core::fate_grid::FateGrid::from_outcomes(rows, cols, &outcomes)
    });
    let certified = certify(&body, h, &outcomes, grid.as_ref());
    write_points(args, &setting, h, &outcomes, &certified)?;
    // The pictures before the summary: a failure is then one line alone.
    if let (Some(path), Some(grid)) = (&args.equirect, &grid) {
        write_equirect(path, grid)?;
    }
    let wrote = match &args.out {
        Some(out) => Some(draw_map(args, out, setting, grid)?),
        None => None,
    };
    for c in &certified {
        eprintln!("casimir: Theorem 3.4 {}", c.line);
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

/// One certified neighbourhood as `fate` reports it.
struct Certified {
    /// The neighbourhood.
    hood: casimir_core::neighbourhood::Neighbourhood,
    /// Its basin's share: of the level's area on a grid, else of the starts.
    basin: f64,
    /// Starts inside it, and how many of those end elsewhere.
    inside: (usize, usize),
    /// What stderr says.
    line: String,
}

/// The level's certified neighbourhoods (`cloud::certified`), each with its
/// basin's share and the starts inside it, checked: every one should end at
/// its equilibrium (a line says so, or warns).
fn certify(
    body: &casimir_core::RigidBody,
    h: f64,
    outcomes: &[casimir_core::fate::Outcome],
    grid: Option<&casimir_core::fate_grid::FateGrid>,
) -> Vec<Certified> {
    use casimir_core::neighbourhood::rigid_body_cell;
    let (level, hoods) = crate::cloud::certified::neighbourhoods(body, h);
    hoods
        .into_iter()
        .map(|hood| {
            let basin = match grid {
                Some(g) => crate::cloud::certified::basin_share(g, &level, hood.fate),
                None => {
                    outcomes.iter().filter(|o| o.fate == hood.fate).count() as f64
                        / outcomes.len().max(1) as f64
                }
            };
            let of = if grid.is_some() { "" } else { " of the starts" };
            let mut inside = (0, 0);
            for o in outcomes {
                let cell = rigid_body_cell(body, &level, &o.start);
                if hood.contains(&level, cell, body.case_casimir(&o.start)) {
                    inside.0 += 1;
                    inside.1 += usize::from(o.fate != hood.fate);
                }
            }
            let checked = if inside.1 == 0 {
                format!("{} starts inside, all end there", inside.0)
            } else {
                format!(
                    "warning: {} of the {} starts inside end elsewhere",
                    inside.1, inside.0
                )
            };
            let line = format!(
                "{}{of}; {checked}",
                crate::cloud::certified::describe(&hood, Some(basin))
            );
            Certified {
                hood,
                basin,
                inside,
                line,
            }
        })
        .collect()
}

/// Every start's fate, on the device asked for, and the device in words.
fn classify_all(
    args: &FateArgs,
    body: &casimir_core::RigidBody,
    starts: &[casimir_core::Vector<3>],
) -> Result<(Vec<casimir_core::fate::Outcome>, String), CliError> {
    Ok(match args.device {
        Device::Cpu => {
            let threads = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
            (
                casimir_core::fate::map(body, starts, args.t_max, threads),
                format!("{threads} CPU threads"),
            )
        }
        Device::Gpu => {
            let gpu = crate::native::headless::Gpu::on(args.backend)?;
            let (outcomes, advanced) =
                crate::native::headless::gpu_fates_timed(&gpu, body, starts, args.t_max)?;
            (outcomes, advanced.describe(&gpu, args.t_max))
        }
    })
}

/// The starts and fates on stdout, as CSV or JSON.
fn write_points(
    args: &FateArgs,
    setting: &casimir_core::Setting,
    h: f64,
    outcomes: &[casimir_core::fate::Outcome],
    certified: &[Certified],
) -> Result<(), CliError> {
    write_stdout(|out| match args.format {
        Format::Csv => match args.grid {
            Some((_, cols)) => crate::export::write_grid_csv(out, cols, outcomes),
            None => crate::export::write_fates_csv(out, outcomes),
        },
        Format::Json => {
            let points: Vec<serde_json::Value> = outcomes
                .iter()
                .enumerate()
                .map(|(n, o)| {
                    let mut p = serde_json::json!({
                        "i": n, "x": o.start, "fate": o.fate.label(), "t_settle": o.t_settle,
                    });
                    if let Some((_, cols)) = args.grid {
                        p["i"] = serde_json::json!(n / cols);
                        p["j"] = serde_json::json!(n % cols);
                    }
                    p
                })
                .collect();
            let mut doc = serde_json::json!({
                "case": setting.case.name(), "inertia": setting.inertia, "x0": setting.x0,
                "m0": setting.case.m0(), "gain": setting.gain, "h": h, "t_max": args.t_max,
                "points": points,
            });
            if let Some((rows, cols)) = args.grid {
                doc["grid"] = serde_json::json!({ "rows": rows, "cols": cols });
            }
            doc["certified"] = certified
                .iter()
                .map(|c| {
                    serde_json::json!({
                        "fate": c.hood.fate.label(), "equilibrium": c.hood.equilibrium,
                        "lyapunov_bound": c.hood.lyapunov_bound,
                        "casimir_bound": c.hood.casimir_bound,
                        "through": c.hood.through, "fraction": c.hood.fraction,
                        "basin": c.basin, "starts_inside": c.inside.0,
                        "ending_elsewhere": c.inside.1,
                    })
                })
                .collect();
            serde_json::to_writer(&mut *out, &doc).map_err(std::io::Error::other)?;
            writeln!(out)
        }
    })?;
    Ok(())
}

/// Draws the fate map (`grid`, or else the app's refined grids) to `out`;
/// the line that says so.
fn draw_map(
    args: &FateArgs,
    out: &std::path::Path,
    setting: casimir_core::Setting,
    grid: Option<casimir_core::fate_grid::FateGrid>,
) -> Result<String, CliError> {
    let body = setting.body().map_err(|e| CliError::Usage(e.to_string()))?;
    let h = body.energy(&setting.x0);
    let gpu = crate::native::headless::Gpu::on(args.backend)?;
    let max = gpu.device.limits().max_texture_dimension_2d as usize;
    let grid = match grid {
        Some(g) if g.rows > max || g.cols > max => {
            return Err(CliError::Usage(format!(
                "--grid {}x{}: {} takes textures of at most {max} a side, so --out cannot draw it; use --equirect",
                g.rows,
                g.cols,
                gpu.describe()
            )));
        }
        Some(g) => g,
        None => {
            let threads = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
            crate::cloud::fate_map::refined_grid(
                &body,
                h,
                args.t_max,
                crate::cloud::fate_map::LEVELS.len(),
                threads,
            )
        }
    };
    let image = crate::native::headless::fate_map_image(&gpu, setting, &grid, args.size)?;
    let drawn = format!(
        "a {}×{} grid, {:.1} % of its cells classified from their own start",
        grid.rows,
        grid.cols,
        100.0 * grid.classified_share()
    );
    image
        .save(out)
        .map_err(|e| CliError::Failed(anyhow::anyhow!("writing {}: {e}", out.display())))?;
    Ok(format!(
        "casimir: wrote the fate map ({drawn}) to {} on {}",
        out.display(),
        gpu.describe()
    ))
}

/// Writes the grid as a PNG, one pixel a start.
fn write_equirect(
    path: &std::path::Path,
    grid: &casimir_core::fate_grid::FateGrid,
) -> Result<(), CliError> {
    let pixels = crate::cloud::fate_map::equirect_pixels(grid);
    let bytes: Vec<u8> = pixels.iter().flatten().copied().collect();
    let image = image::RgbaImage::from_raw(grid.cols as u32, grid.rows as u32, bytes)
        .ok_or_else(|| CliError::Failed(anyhow::anyhow!("the grid image has the wrong size")))?;
    image
        .save(path)
        .map_err(|e| CliError::Failed(anyhow::anyhow!("writing {}: {e}", path.display())))
}
