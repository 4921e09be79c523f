//! `casimir precision`: every integrator at a ladder of tolerances against
//! a reference run, as a table and (with `--out`) the log–log diagram.

use clap::Args;

use crate::native::flags::{DEFAULT_MAX_STEPS, image_path};
use crate::native::output::{CliError, write_stdout};
use crate::native::setting_flags::{Format, SettingFlags, parse_size, setting_with_warnings};
use crate::setting::params;
use casimir_core::unified::System;

/// Arguments of `casimir precision`.
#[derive(Args, Debug)]
pub struct PrecisionArgs {
    /// The setting (its integrator flags are ignored: every method runs).
    #[command(flatten)]
    pub(crate) setting: SettingFlags,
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
    #[arg(long, value_enum, default_value_t = crate::native::headless::Backend::Any)]
    backend: crate::native::headless::Backend,
}

/// One row of `casimir precision`: a point of the diagram and its wall time.
struct TimedPoint {
    point: casimir_core::precision::Point,
    wall_ms: f64,
}

pub(crate) fn precision(args: &PrecisionArgs) -> Result<(), CliError> {
    use casimir_core::unified::precision::{STEPS, measure, reference};
    let setting = setting_with_warnings(&args.setting)?;
    let (system, x0) = args.setting.system()?;
    if let Some(path) = &args.out {
        image_path("--out", path).map_err(CliError::Usage)?;
    }
    let budget = args.t_end / STEPS[STEPS.len() - 1];
    if budget > DEFAULT_MAX_STEPS as f64 {
        return Err(CliError::Usage(format!(
            "--t-end: {} needs {budget:.2e} steps at the smallest dt, over the budget of {DEFAULT_MAX_STEPS}",
            args.t_end
        )));
    }
    let x_ref = reference(&system, &x0, args.t_end)
        .map_err(|e| CliError::Failed(anyhow::anyhow!("the reference run failed: {e}")))?;
    let rows = timed_rows(|method| measure(&system, &x0, args.t_end, method, &x_ref));
    let against = x_ref.against();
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
            let mut doc = serde_json::json!({
                "case": setting.case.name(), "inertia": setting.inertia, "x0": x0,
                "m0": setting.case.m0(), "gain": setting.gain, "t_end": args.t_end,
                "reference": against, "runs": runs,
            });
            system_fields(&mut doc, &system);
            serde_json::to_writer(&mut *out, &doc).map_err(std::io::Error::other)?;
            writeln!(out)
        }
    })?;
    if let Some(path) = &args.out {
        let points: Vec<_> = rows.iter().map(|r| r.point).collect();
        let title = format!(
            "work–precision, {} to t = {}: error against {against}",
            system.title(),
            args.t_end
        );
        draw_diagram(args, path, &points, &title)?;
    }
    eprintln!("casimir: {} runs against {against}", rows.len());
    Ok(())
}

/// Every method of the diagram run by `run`, each timed by repetition; a
/// failure is reported on stderr and left out.
fn timed_rows(
    run: impl Fn(
        casimir_core::Method,
    ) -> Result<casimir_core::precision::Point, casimir_core::StepError>,
) -> Vec<TimedPoint> {
    let mut rows = Vec::new();
    for method in casimir_core::precision::methods() {
        // Time by repetition until 20 ms have passed (at most 50 runs), so the
        // fast runs are not lost in the clock's resolution.
        let start = std::time::Instant::now();
        let mut reps = 0u32;
        let point = loop {
            let p = run(method);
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
    rows
}

/// A typed system's JSON names its formulas instead of a case and inertias;
/// a system on ℝⁿ its variables, `H`, `C` and kept Casimirs.
fn system_fields(doc: &mut serde_json::Value, system: &System) {
    doc["system"] = match system {
        System::RigidBody(_) => return,
        System::Typed(f, _) => {
            let [h, k, phi] = f.sources();
            serde_json::json!({ "hamiltonian": h, "casimir": k, "phi": phi })
        }
        System::Poisson(s, _) => {
            let sources = s.sources();
            serde_json::json!({
                "variables": s.names(), "hamiltonian": sources[0],
                "casimir": sources[1], "keep": sources[2..],
            })
        }
    };
    doc["case"] = serde_json::Value::Null;
    doc["inertia"] = serde_json::Value::Null;
    doc["m0"] = serde_json::Value::Null;
}

fn method_parameters(method: &casimir_core::Method) -> (Option<f64>, Option<f64>) {
    match *method {
        casimir_core::Method::Rk4 { dt }
        | casimir_core::Method::Midpoint { dt }
        | casimir_core::Method::Gauss4 { dt }
        | casimir_core::Method::DiscreteGradient { dt } => (Some(dt), None),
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

/// Draws the log–log diagram of `points` to the PNG `path` (`--out`).
fn draw_diagram(
    args: &PrecisionArgs,
    path: &std::path::Path,
    points: &[casimir_core::precision::Point],
    title: &str,
) -> Result<(), CliError> {
    super::draw_png(args.backend, args.size, path, |ui, size| {
        crate::ui::precision::show(ui, points, size, title);
    })
}
