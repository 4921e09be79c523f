//! `casimir fate --hamiltonian H --casimir K …`: the fate map of a typed
//! system, N starts around `x0` on its level ([`casimir_core::custom_fate`]),
//! each followed with DP5(4) until it settles on one of the level's
//! equilibria (`eq<k>`, numbered as `casimir check` lists them), on a cycle
//! where the torque vanishes, or not at all (`none`). The CSV is
//! `i,x1,x2,x3,fate,t_settle,e1,e2,e3` (the equilibrium reached, empty
//! otherwise); stderr lists the equilibria and the counts. `--out` draws
//! the starts on the level, each a dot in its fate's colour.

use std::sync::Arc;

use casimir_core::custom::{CustomSystem, view_radius};
use casimir_core::custom_fate::{CustomFate, CustomOutcome, CustomSettler, map, starts};

use crate::native::output::{CliError, write_stdout};
use crate::native::setting_flags::{Device, Format};

/// What the typed path needs from `casimir fate`'s arguments.
pub(crate) struct TypedFate<'a> {
    /// The system.
    pub system: Arc<CustomSystem>,
    /// The start that fixes the level.
    pub x0: [f64; 3],
    /// Number of starts.
    pub n: usize,
    /// The starts' radius, relative to `|x0|`.
    pub radius: f64,
    /// The longest time a start is followed.
    pub t_max: f64,
    /// Output format.
    pub format: Format,
    /// The device asked for.
    pub device: Device,
    /// `--backend`, for `--device gpu`.
    pub backend: crate::native::headless::Backend,
    /// `--grid ROWSxCOLS`: the starts of a (θ, φ) grid of the level seen
    /// from the origin instead of the starts around x0.
    pub grid: Option<(usize, usize)>,
    /// `--equirect`: the grid as an image, one pixel a cell.
    pub equirect: Option<&'a std::path::Path>,
    /// `--out`: the map drawn on the level, with what drawing it needs.
    pub picture: Option<TypedPicture<'a>>,
}

/// Where `fate --out` draws a typed system's map, and what it draws it from.
pub(crate) struct TypedPicture<'a> {
    /// `--out`.
    pub out: &'a std::path::Path,
    /// `--size`.
    pub size: (u32, u32),
    /// `--backend`.
    pub backend: crate::native::headless::Backend,
    /// The setting (gain, start, integrator) the system runs with.
    pub setting: casimir_core::Setting,
    /// The system's text, as the app's level picture takes it.
    pub spec: casimir_core::custom::SystemSpec,
}

/// The starts of `run` on the level `h`: the grid's cells (each on the level
/// or `None`) with the points of those on it, or the starts around x0; and
/// how many were left out.
///
/// # Errors
/// No start on the level.
#[allow(clippy::type_complexity, reason = "a private helper's three results")]
fn level_starts(
    run: &TypedFate<'_>,
    h: f64,
    view: f64,
) -> Result<(Option<Vec<Option<[f64; 3]>>>, Vec<[f64; 3]>, usize), CliError> {
    let system = &*run.system;
    let cells = run
        .grid
        .map(|(rows, cols)| casimir_core::custom_fate::grid_starts(system, h, view, rows, cols));
    let (points, missed) = match &cells {
        Some(cells) => {
            let points: Vec<[f64; 3]> = cells.iter().flatten().copied().collect();
            let off = cells.len() - points.len();
            (points, off)
        }
        None => starts(system, &run.x0, run.radius, run.n),
    };
    if points.is_empty() {
        return Err(CliError::Usage(match run.grid {
            Some((rows, cols)) => format!(
                "--grid {rows}x{cols}: no ray from the origin meets the level H = {h} inside the view cube |xi| <= {view:.3}; use --n and --radius (starts around x0)"
            ),
            None => format!(
                "--x0: Newton's method along ∇H brought none of the {} starts around x0 onto the level H = {h}; try a smaller --radius",
                run.n
            ),
        }));
    }
    Ok((cells, points, missed))
}

/// `casimir fate` for a typed system.
///
/// # Errors
/// A level where `H(x0)` is not finite, no start on the level, or a write
/// error.
pub(crate) fn fate(run: &TypedFate<'_>) -> Result<(), CliError> {
    let system = &*run.system;
    let h = system.energy(&run.x0);
    if !h.is_finite() {
        return Err(CliError::Usage(format!("--x0: H(x0) = {h} is not finite")));
    }
    let view = view_radius(&run.x0);
    let equilibria = system.equilibria(h, view);
    let settler = CustomSettler::new(&equilibria, view);
    let start = std::time::Instant::now();
    let (cells, points, missed) = level_starts(run, h, view)?;
    let (outcomes, device) = match run.device {
        Device::Cpu => {
            let threads = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
            let outcomes = map(system, &settler, &points, run.t_max, threads);
            (outcomes, format!("{threads} CPU threads"))
        }
        Device::Gpu => {
            let gpu = crate::native::gpu::Gpu::on(run.backend)?;
            let (outcomes, advanced) = crate::native::headless::gpu_typed_fates(
                &gpu, system, &settler, &points, run.t_max,
            )?;
            (outcomes, advanced.describe(&gpu, run.t_max))
        }
    };
    let seconds = start.elapsed().as_secs_f64();
    let written = crate::custom::fate_map::written(&equilibria);
    let (certified, lines) = certify(run, h, view, &equilibria, &outcomes);
    match (&cells, run.grid) {
        (Some(cells), Some((_, cols))) => {
            write_grid(run, cols, cells, &written, &outcomes)?;
            if let Some(path) = run.equirect {
                write_equirect(path, run.grid.unwrap_or_default(), cells, &outcomes)?;
            }
        }
        _ => write_points(run, h, &equilibria, &written, &outcomes, missed, &certified)?,
    }
    for (k, e) in equilibria.iter().enumerate() {
        eprintln!(
            "casimir: eq{} = ({:.6}, {:.6}, {:.6}), {}",
            k + 1,
            written[k][0],
            written[k][1],
            written[k][2],
            e.stability.label()
        );
    }
    for line in lines {
        eprintln!("{line}");
    }
    let mut counts: Vec<(String, usize)> = Vec::new();
    for o in &outcomes {
        let label = o.fate.label();
        match counts.iter_mut().find(|(l, _)| *l == label) {
            Some((_, n)) => *n += 1,
            None => counts.push((label, 1)),
        }
    }
    counts.sort();
    let counts: Vec<String> = counts.iter().map(|(l, n)| format!("{l} {n}")).collect();
    let dropped = match (missed, run.grid) {
        (0, _) => String::new(),
        (_, Some((rows, cols))) => format!(
            " ({missed} of {} cells' rays miss the level in the view cube: `off`)",
            rows * cols
        ),
        _ => format!(
            " ({missed} of {} starts could not be brought onto the level and were left out)",
            run.n
        ),
    };
    eprintln!(
        "casimir: {} starts {} on H = {h:.6}{dropped}: {}; {seconds:.2} s on {device}",
        outcomes.len(),
        run.grid.map_or("around x0".to_owned(), |(r, c)| format!(
            "of a {r}x{c} grid seen from the origin"
        )),
        counts.join(", ")
    );
    match &run.picture {
        Some(picture) => {
            let map = match (&cells, run.grid) {
                (Some(cells), Some(size)) => Some(grid_texture(run, size, cells, &outcomes)),
                _ => None,
            };
            draw(picture, &outcomes, map)
        }
        None => Ok(()),
    }
}

/// Each grid cell's outcome, row by row: `outcomes` hold those of the cells
/// on the level, in order; a cell off the level has none.
fn cell_outcomes<'a>(
    cells: &'a [Option<[f64; 3]>],
    outcomes: &'a [CustomOutcome],
) -> impl Iterator<Item = Option<&'a CustomOutcome>> + 'a {
    let mut next = outcomes.iter();
    cells.iter().map(move |c| c.and_then(|_| next.next()))
}

/// The grid's texture for the picture: each cell's fate, grey where its ray
/// misses the level or meets it again further out
/// ([`crate::custom::fate_map`]).
fn grid_texture(
    run: &TypedFate<'_>,
    (rows, cols): (usize, usize),
    cells: &[Option<[f64; 3]>],
    outcomes: &[CustomOutcome],
) -> crate::render::FateTexture {
    let system = &*run.system;
    let h = system.energy(&run.x0);
    let view = view_radius(&run.x0);
    let cells: Vec<Option<(CustomFate, f64)>> = cell_outcomes(cells, outcomes)
        .map(|o| {
            let o = o?;
            (!casimir_core::custom_fate::meets_level_again(system, &o.start, h, view))
                .then_some((o.fate, o.t_settle))
        })
        .collect();
    crate::custom::fate_map::texture(rows, cols, &cells)
}

/// The fate map on the level as a picture: the app's view of the typed
/// system (its level surfaces, equilibria by verdict and certified
/// outlines, [`crate::custom::scene::custom_view`]) with, for a grid, the
/// map drawn per fragment on the level surface as the app draws it
/// ([`crate::custom::fate_map::attach`]), else each start a dot in its
/// fate's colour ([`fate_rgba`]).
fn draw(
    picture: &TypedPicture<'_>,
    outcomes: &[CustomOutcome],
    map: Option<crate::render::FateTexture>,
) -> Result<(), CliError> {
    use crate::render::{View3d, ViewRect};
    let run = crate::live::run::Run::with_system(picture.setting, Some(&picture.spec), 16)
        .map_err(|e| CliError::Usage(format!("--hamiltonian: {e}")))?;
    let mut levels = crate::custom::levels::LevelJob::default();
    while !levels.idle() {
        levels.step(&run, 1.0);
    }
    let rect = ViewRect::full(picture.size);
    let mut view = View3d::default();
    let options = crate::scene::SceneOptions::default();
    crate::custom::scene::custom_view(
        &mut view,
        &run,
        &levels,
        &crate::app::default_momentum_camera(),
        rect,
        &options,
    );
    let scale = crate::scene::momentum_scale(&run);
    let what = match (map, &levels.energy) {
        (Some(map), Some(energy)) => {
            let (vertices, indices) =
                crate::custom::fate_map::both_sides(&energy.vertices, &energy.indices);
            let two_sided = (energy.id, Arc::new(vertices), Arc::new(indices));
            crate::custom::fate_map::attach(&mut view, &two_sided, scale as f32, &Arc::new(map), 1);
            "the level coloured by the fate of the grid start on each point's ray"
        }
        _ => {
            let radius =
                (0.012 * (2000.0 / outcomes.len().max(1) as f32).sqrt()).clamp(0.004, 0.016);
            for o in outcomes {
                view.mesh(crate::scene::marker(
                    crate::scene::v3(&o.start, scale),
                    radius,
                    fate_rgba(o.fate),
                ));
            }
            "the level, a dot a start in its fate's colour"
        }
    };
    let gpu = crate::native::gpu::Gpu::open(picture.backend, |_| {})?;
    let image = crate::native::headless::render_built(&gpu, &[(rect, &view)], picture.size)?;
    image
        .save(picture.out)
        .map_err(|e| CliError::Failed(anyhow::anyhow!("writing {}: {e}", picture.out.display())))?;
    eprintln!(
        "casimir: wrote {} ({what}: {COLOURS}) on {}",
        picture.out.display(),
        gpu.describe()
    );
    Ok(())
}

/// The typed pictures' colours, in words.
const COLOURS: &str = "eq1 light red, eq2 dark red, eq3 light green, eq4 dark green, eq5 light blue, eq6 dark blue, cycle amber, none grey";

/// The colour of a fate in the typed pictures: the fate map's and the
/// cloud's colour of its code ([`crate::custom::fate_map::code_of`]).
fn fate_rgba(fate: CustomFate) -> [f32; 4] {
    let [r, g, b] =
        crate::cloud::fate_map::FATE_COLORS[usize::from(crate::custom::fate_map::code_of(fate))];
    [r, g, b, 1.0]
}

/// The grid's fates on stdout: CSV `i,j,x1,x2,x3,fate,t_settle,e1,e2,e3`
/// row by row (a cell whose ray misses the level: `off`, no coordinates),
/// or JSON with the same rows as objects.
fn write_grid(
    run: &TypedFate<'_>,
    cols: usize,
    cells: &[Option<[f64; 3]>],
    written: &[[f64; 3]],
    outcomes: &[CustomOutcome],
) -> Result<(), CliError> {
    let rows: Vec<(usize, usize, Option<&CustomOutcome>)> = cell_outcomes(cells, outcomes)
        .enumerate()
        .map(|(n, o)| (n / cols, n % cols, o))
        .collect();
    let reached = |o: &CustomOutcome| match o.fate {
        CustomFate::Equilibrium(k) => Some(written[k]),
        _ => None,
    };
    write_stdout(|out| match run.format {
        Format::Csv => {
            let cells: Vec<_> = rows
                .iter()
                .map(|(_, _, o)| o.map(|o| (o.start, o.fate, o.t_settle)))
                .collect();
            crate::custom::fate_map::write_grid_csv(out, cols, &cells, written)
        }
        Format::Json => {
            let cells: Vec<serde_json::Value> = rows
                .iter()
                .map(|(i, j, o)| match o {
                    Some(o) => serde_json::json!({
                        "i": i, "j": j, "x": o.start, "fate": o.fate.label(),
                        "t_settle": o.t_settle, "e": reached(o),
                    }),
                    None => serde_json::json!({ "i": i, "j": j, "fate": "off" }),
                })
                .collect();
            let doc = serde_json::json!({
                "grid": { "rows": cells.len() / cols.max(1), "cols": cols },
                "x0": run.x0, "t_max": run.t_max, "cells": cells,
            });
            serde_json::to_writer(&mut *out, &doc).map_err(std::io::Error::other)?;
            writeln!(out)
        }
    })
}

/// `--equirect`: the grid as an image, row `i` from the top, a pixel a cell
/// in its fate's colour, darker the later it settled (as the rigid body's:
/// brightness `1 − 0.35·√(t / t_longest)`), a cell whose ray misses the
/// level transparent.
fn write_equirect(
    path: &std::path::Path,
    (rows, cols): (usize, usize),
    cells: &[Option<[f64; 3]>],
    outcomes: &[CustomOutcome],
) -> Result<(), CliError> {
    let mut image = image::RgbaImage::new(cols as u32, rows as u32);
    let longest = outcomes.iter().map(|o| o.t_settle).fold(1e-9, f64::max);
    for (n, o) in cell_outcomes(cells, outcomes).enumerate() {
        let rgba = match o {
            Some(o) => {
                let k = if o.fate == CustomFate::Unsettled {
                    1.0
                } else {
                    crate::cloud::fate_map::settle_shade(o.t_settle, longest)
                };
                let c = fate_rgba(o.fate);
                let byte = |v: f32| (v.clamp(0.0, 1.0) * k * 255.0).round() as u8;
                [byte(c[0]), byte(c[1]), byte(c[2]), 255]
            }
            None => [0; 4],
        };
        image.put_pixel((n % cols) as u32, (n / cols) as u32, image::Rgba(rgba));
    }
    image
        .save(path)
        .map_err(|e| CliError::Failed(anyhow::anyhow!("writing {}: {e}", path.display())))?;
    eprintln!(
        "casimir: wrote {} ({cols}x{rows}, a pixel a cell, row 0 at the +x3 pole; off the level transparent)",
        path.display()
    );
    Ok(())
}

/// The starts and fates on stdout, as CSV or JSON (`written`: the
/// equilibria as written).
fn write_points(
    run: &TypedFate<'_>,
    h: f64,
    equilibria: &[casimir_core::custom::Equilibrium],
    written: &[[f64; 3]],
    outcomes: &[CustomOutcome],
    missed: usize,
    certified: &[serde_json::Value],
) -> Result<(), CliError> {
    let system = &*run.system;
    let reached = |o: &CustomOutcome| match o.fate {
        CustomFate::Equilibrium(k) => Some(written[k]),
        _ => None,
    };
    write_stdout(|out| match run.format {
        Format::Csv => {
            writeln!(out, "i,x1,x2,x3,fate,t_settle,e1,e2,e3")?;
            for (i, o) in outcomes.iter().enumerate() {
                let e =
                    reached(o).map_or(",,".to_owned(), |e| format!("{},{},{}", e[0], e[1], e[2]));
                writeln!(
                    out,
                    "{i},{},{},{},{},{},{e}",
                    o.start[0],
                    o.start[1],
                    o.start[2],
                    o.fate.label(),
                    o.t_settle
                )?;
            }
            Ok(())
        }
        Format::Json => {
            let list: Vec<serde_json::Value> = equilibria
                .iter()
                .enumerate()
                .map(|(k, e)| {
                    serde_json::json!({
                        "label": format!("eq{}", k + 1), "x": written[k],
                        "eigenvalues": e.eigenvalues, "stability": e.stability.label(),
                    })
                })
                .collect();
            let points: Vec<serde_json::Value> = outcomes
                .iter()
                .enumerate()
                .map(|(i, o)| {
                    serde_json::json!({
                        "i": i, "x": o.start, "fate": o.fate.label(),
                        "t_settle": o.t_settle, "e": reached(o),
                    })
                })
                .collect();
            let [hs, ks, phi] = system.sources();
            let doc = serde_json::json!({
                "system": { "hamiltonian": hs, "casimir": ks, "phi": phi },
                "x0": run.x0, "h": h, "radius": run.radius, "t_max": run.t_max,
                "gain": system.gain, "equilibria": list, "missed": missed, "points": points,
                "certified": certified,
            });
            serde_json::to_writer(&mut *out, &doc).map_err(std::io::Error::other)?;
            writeln!(out)
        }
    })
}

/// Theorem 3.4's certified neighbourhoods of the level's asymptotically
/// stable equilibria ([`casimir_core::typed_neighbourhood`], on a mesh of
/// the level in the view cube), one stderr line each, with the share of the
/// starts that end there and the check that every start inside does: the
/// JSON for `--format json` and the lines.
fn certify(
    run: &TypedFate<'_>,
    h: f64,
    view: f64,
    equilibria: &[casimir_core::custom::Equilibrium],
    outcomes: &[CustomOutcome],
) -> (Vec<serde_json::Value>, Vec<String>) {
    let system = &*run.system;
    let Some((level, hoods)) =
        casimir_core::typed_neighbourhood::typed_neighbourhoods(system, h, view, equilibria)
    else {
        return (Vec::new(), Vec::new());
    };
    let mut lines = Vec::new();
    let json = hoods
        .iter()
        .map(|(k, n)| {
            let ending = outcomes
                .iter()
                .filter(|o| o.fate == CustomFate::Equilibrium(*k))
                .count();
            let basin = ending as f64 / outcomes.len().max(1) as f64;
            let (mut inside, mut elsewhere) = (0, 0);
            for o in outcomes {
                if level.contains(n, system, &o.start) {
                    inside += 1;
                    elsewhere += usize::from(o.fate != CustomFate::Equilibrium(*k));
                }
            }
            let checked = if elsewhere == 0 {
                format!("{inside} starts inside, all end there")
            } else {
                format!("warning: {elsewhere} of the {inside} starts inside end elsewhere")
            };
            lines.push(format!(
                "casimir: Theorem 3.4 {} in |xi| <= {view:.3}; {:.1} % of the starts end there; {checked}",
                crate::cloud::certified::describe(n, None),
                100.0 * basin
            ));
            serde_json::json!({
                "fate": n.label, "equilibrium": equilibria[*k].x,
                "lyapunov_bound": n.lyapunov_bound, "casimir_bound": n.casimir_bound,
                "through": n.through, "fraction": n.fraction, "basin_of_starts": basin,
                "starts_inside": inside, "ending_elsewhere": elsewhere,
            })
        })
        .collect();
    (json, lines)
}
