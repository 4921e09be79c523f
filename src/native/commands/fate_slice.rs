//! `casimir fate --grid` on ℝⁿ: the basins on a 2-D slice of the level
//! through x0 ([`casimir_core::poisson_fate::Slice`]): the plane spanned by
//! two variables' directions projected onto the level's tangent space at
//! x0, a `rows × cols` grid of cells over a square of half-width
//! `--half-width·|x0|`, each cell's point taken onto the level `{H = h,
//! Kⱼ = kⱼ}` along the gradients and followed to rest
//! ([`casimir_core::unified::fates_sliced`]). The grid as CSV or JSON on
//! stdout, `--equirect` the grid as an image (a pixel a cell), `--out` the
//! starts as dots in the structure's views.

use std::io::Write;

use casimir_core::unified::fates::{FateTable, Starts};
use casimir_core::unified::fates_followed;

use crate::native::output::{CliError, write_stdout};
use crate::native::poisson_cli::Chosen;
use crate::native::setting_flags::Device;

/// One `fate --grid` on ℝⁿ, its flags read.
pub(crate) struct SliceRun<'a> {
    pub chosen: &'a Chosen,
    pub grid: (usize, usize),
    pub slice: Option<&'a str>,
    pub half_width: f64,
    pub t_max: f64,
    pub json: bool,
    pub equirect: Option<&'a std::path::Path>,
    pub out: Option<&'a std::path::Path>,
    pub size: (u32, u32),
    pub backend: crate::native::headless::Backend,
    pub device: crate::native::setting_flags::Device,
}

/// The variables `--slice VAR,VAR` names, as 0-based indices.
fn axes(names: &[String], text: Option<&str>) -> Result<(usize, usize), CliError> {
    let Some(text) = text else {
        return Ok((0, 1));
    };
    let index = |name: &str| {
        names.iter().position(|v| v == name.trim()).ok_or_else(|| {
            CliError::Usage(format!(
                "--slice: {name:?} is not a variable ({})",
                names.join(", ")
            ))
        })
    };
    match text.split(',').collect::<Vec<_>>()[..] {
        [a, b] => {
            let (a, b) = (index(a)?, index(b)?);
            if a == b {
                return Err(CliError::Usage(format!(
                    "--slice {text}: give two different variables"
                )));
            }
            Ok((a, b))
        }
        _ => Err(CliError::Usage(format!(
            "--slice {text}: give two variables, VAR,VAR"
        ))),
    }
}

/// The slice's table, its cells followed on the CPU's `threads` or, with
/// `--device gpu`, on the GPU ([`crate::native::headless::gpu_rn_fates`]),
/// and the engine in words.
fn followed(
    run: &SliceRun<'_>,
    system: &casimir_core::unified::System,
    axes: (usize, usize),
    threads: usize,
) -> Result<(FateTable, String), CliError> {
    let gpu = match run.device {
        Device::Gpu => Some(crate::native::gpu::Gpu::on(run.backend)?),
        Device::Cpu => None,
    };
    // The GPU's engine, and what it did (or why it failed), for the summary.
    let advanced = std::cell::RefCell::new(None);
    let failed = std::cell::RefCell::new(None);
    let on_gpu = |s: &casimir_core::poisson::PoissonSystem,
                  x0: &[f64],
                  points: &[Vec<f64>],
                  critical: &mut Vec<casimir_core::poisson::equilibria::Critical>,
                  t_max: f64| {
        let gpu = gpu.as_ref().ok_or("no GPU")?;
        match crate::native::headless::gpu_rn_fates(gpu, s, x0, points, critical, t_max) {
            Ok((fates, a)) => {
                *advanced.borrow_mut() = Some(a);
                Ok(fates)
            }
            Err(e) => {
                let text = e.to_string();
                *failed.borrow_mut() = Some(e);
                Err(text)
            }
        }
    };
    let follow: Option<casimir_core::unified::RnFollower<'_>> = gpu.as_ref().map(|_| &on_gpu as _);
    let table = fates_followed(
        system,
        &run.chosen.x0,
        Starts::Grid(run.grid.0, run.grid.1),
        run.half_width,
        axes,
        run.t_max,
        threads,
        follow,
    );
    if let Some(e) = failed.borrow_mut().take() {
        return Err(CliError::from(e));
    }
    let table = table.map_err(|e| {
        let (flag, rest) = e.split_once(": ").unwrap_or(("grid", &e));
        let flag = if flag == "radius" { "half-width" } else { flag };
        CliError::Usage(format!("--{flag}: {rest}"))
    })?;
    let engine = match (&gpu, advanced.borrow().as_ref()) {
        (Some(gpu), Some(a)) => a.describe(gpu, run.t_max),
        _ => format!("{threads} CPU threads"),
    };
    Ok((table, engine))
}

pub(crate) fn fate_slice(run: &SliceRun<'_>) -> Result<(), CliError> {
    for (flag, path) in [("--equirect", run.equirect), ("--out", run.out)] {
        if let Some(path) = path {
            crate::native::flags::image_path(flag, path).map_err(CliError::Usage)?;
        }
    }
    let s = &run.chosen.system;
    let axes = axes(s.names(), run.slice)?;
    let (rows, cols) = run.grid;
    let system = casimir_core::unified::System::Poisson(
        std::sync::Arc::new(s.clone()),
        run.chosen.spec.clone(),
    );
    let threads = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    let start = std::time::Instant::now();
    let (table, engine) = followed(run, &system, axes, threads)?;
    let seconds = start.elapsed().as_secs_f64();
    let (lines, certified): (Vec<String>, Vec<serde_json::Value>) =
        certify(run, &table, axes).into_iter().unzip();
    write_stdout(|out| {
        if run.json {
            write_json(out, &table, axes, &certified)
        } else {
            crate::rn::fate_map::write_csv(out, &table)
        }
    })?;
    let names = s.names();
    for (k, c) in table.criticals.iter().enumerate() {
        let x: Vec<String> = c.x.iter().map(|v| format!("{v:.6}")).collect();
        eprintln!("casimir: eq{} = ({}), {}", k + 1, x.join(", "), c.stability);
    }
    let shares: Vec<String> = table
        .fractions()
        .iter()
        .map(|(l, f)| format!("{l} {:.1} %", 100.0 * f))
        .collect();
    eprintln!(
        "casimir: {rows}x{cols} cells of the slice through x0 along {} and {} (half-width {}·|x0|): {}; {seconds:.2} s on {engine}",
        names[axes.0],
        names[axes.1],
        run.half_width,
        shares.join(", ")
    );
    for line in lines {
        eprintln!("{line}");
    }
    if let Some(path) = run.equirect {
        write_equirect(path, run.grid, &table)?;
    }
    if let Some(out) = run.out {
        let n = names.len();
        let starts: Vec<(Vec<f64>, Option<usize>)> = table
            .labels
            .iter()
            .enumerate()
            .filter(|(_, l)| *l != "off")
            .map(|(i, l)| {
                let fate = l
                    .strip_prefix("eq")
                    .and_then(|k| k.parse::<usize>().ok())
                    .map(|k| k - 1);
                (table.starts[i * n..(i + 1) * n].to_vec(), fate)
            })
            .collect();
        let critical: Vec<Vec<f64>> = table.criticals.iter().map(|c| c.x.clone()).collect();
        crate::native::poisson_pictures::draw_fates(
            run.chosen,
            &starts,
            &critical,
            &crate::native::poisson_pictures::FatePicture {
                out,
                size: run.size,
                backend: run.backend,
            },
        )?;
    }
    Ok(())
}

/// The most certified cells whose starts are followed to check the claim.
const CHECKED_CELLS: usize = 200;

/// Theorem 3.4's certified neighbourhood of each asymptotically stable
/// point of the table's list ([`casimir_core::rn_neighbourhood`]), on the
/// slice through it along the same variables, grid and half-width, one
/// line each (and its JSON): its bound, its cells, and the check that the
/// starts of (up to [`CHECKED_CELLS`] of) those cells end there.
fn certify(
    run: &SliceRun<'_>,
    table: &FateTable,
    axes: (usize, usize),
) -> Vec<(String, serde_json::Value)> {
    let s = &run.chosen.system;
    let x0 = &run.chosen.x0;
    let reach = run.half_width * x0.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-3);
    let names = s.names();
    // The table's list as the core's points (its verdicts and multipliers),
    // each found again by Newton's method from where the table has it.
    let seeds: Vec<Vec<f64>> = table.criticals.iter().map(|c| c.x.clone()).collect();
    let mut critical = Vec::new();
    s.extend_critical(&mut critical, x0, &seeds);
    let same = critical.len() == seeds.len()
        && critical.iter().zip(&seeds).all(|(c, x)| {
            c.x.iter()
                .zip(x)
                .all(|(a, b)| (a - b).abs() <= 1e-8 * (1.0 + b.abs()))
        });
    if !same {
        return vec![(
            "casimir: Theorem 3.4: not certified here (the critical points could not be found again by Newton's method)".to_owned(),
            serde_json::Value::Null,
        )];
    }
    let hoods =
        casimir_core::rn_neighbourhood::rn_neighbourhoods(s, &critical, axes, reach, run.grid);
    let threads = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    hoods
        .iter()
        .map(|n| {
            let points = n.certified_points();
            let step = points.len().div_ceil(CHECKED_CELLS).max(1);
            let checked: Vec<Vec<f64>> = points.iter().step_by(step).cloned().collect();
            let fates = casimir_core::poisson_fate::poisson_fates(
                s,
                x0,
                &checked,
                &mut critical,
                run.t_max,
                threads,
            );
            let elsewhere = fates.iter().filter(|f| f.fate != Some(n.index)).count();
            let verdict = if elsewhere == 0 {
                format!("the {} followed all end there", checked.len())
            } else {
                format!("warning: {elsewhere} of the {} followed end elsewhere", checked.len())
            };
            let bound = match &n.through {
                Some(t) => format!("C < {:.6}, the value at {t}", n.casimir_bound),
                None => "no critical value above: bounded by the slice".to_owned(),
            };
            let cut = if n.cut { "; cut off by the slice's square" } else { "" };
            let json = serde_json::json!({
                "fate": n.label, "equilibrium": critical[n.index].x,
                "casimir_at": n.casimir_at,
                "casimir_bound": n.casimir_bound.is_finite().then_some(n.casimir_bound),
                "through": n.through, "cells": n.count(), "cells_on_level": n.on_level(),
                "cut_by_slice": n.cut, "followed": checked.len(), "ending_elsewhere": elsewhere,
                "slice": { "origin": n.slice.origin, "a": n.slice.a, "b": n.slice.b, "half_width": n.slice.half_width },
                "certified": n.cells.iter().enumerate().filter(|(_, c)| **c).map(|(c, _)| [c / n.grid.1, c % n.grid.1]).collect::<Vec<_>>(),
            });
            let line = format!(
                "casimir: Theorem 3.4 {}: certified {bound} (C = {:.6} there); on the slice through it along {} and {}: {} of {} cells on the level{cut}; {verdict}",
                n.label,
                n.casimir_at,
                names[axes.0],
                names[axes.1],
                n.count(),
                n.on_level(),
            );
            (line, json)
        })
        .collect()
}

fn write_json(
    out: &mut dyn Write,
    table: &FateTable,
    axes: (usize, usize),
    certified: &[serde_json::Value],
) -> std::io::Result<()> {
    let n = table.names.len();
    let (rows, cols) = table.grid.unwrap_or_default();
    let doc = serde_json::json!({
        "variables": table.names,
        "grid": [rows, cols],
        "slice": table.slice.as_ref().map(|s| serde_json::json!({
            "along": [table.names[axes.0], table.names[axes.1]],
            "origin": s.origin, "a": s.a, "b": s.b, "half_width": s.half_width,
        })),
        "critical": table.criticals.iter().map(|c| serde_json::json!({
            "x": c.x, "C": c.casimir, "stability": c.stability, "eigenvalues": c.eigenvalues,
        })).collect::<Vec<_>>(),
        "cells": table.labels.iter().enumerate().map(|(c, label)| serde_json::json!({
            "i": c / cols.max(1), "j": c % cols.max(1),
            "x": (label != "off").then(|| table.starts[c * n..(c + 1) * n].to_vec()),
            "fate": label,
            "t_settle": (!table.t_settle[c].is_nan()).then_some(table.t_settle[c]),
        })).collect::<Vec<_>>(),
        "certified": certified,
    });
    serde_json::to_writer(&mut *out, &doc).map_err(std::io::Error::other)?;
    writeln!(out)
}

/// `--equirect`: the grid as an image, row 0 at the top (`+b`), a pixel a
/// cell in its fate's colour (eq1…eq6 as on a typed level, `none` grey),
/// darker the later it settled, a cell off the level transparent.
fn write_equirect(
    path: &std::path::Path,
    (rows, cols): (usize, usize),
    table: &FateTable,
) -> Result<(), CliError> {
    let mut image = image::RgbaImage::new(cols as u32, rows as u32);
    for (c, rgba) in crate::rn::fate_map::pixels(table).into_iter().enumerate() {
        image.put_pixel((c % cols) as u32, (c / cols) as u32, image::Rgba(rgba));
    }
    image
        .save(path)
        .map_err(|e| CliError::Failed(anyhow::anyhow!("writing {}: {e}", path.display())))?;
    eprintln!(
        "casimir: wrote {} ({cols}x{rows}, a pixel a cell of the slice; off the level transparent)",
        path.display()
    );
    Ok(())
}
