//! Exports of a run: its trajectory as CSV or JSON (the columns of `casimir
//! simulate`, written by the same functions), with a file name that says what
//! it is. The command line, the desktop viewer and the page all call these.
//!
//! The app's trail keeps the momentum only, so the viewer's export
//! integrates the run again from `t = 0` to its current time with the same
//! setting and integrator, sampled as the user asked ([`Sampling`]: N rows
//! per time unit, or every accepted step) — the rows `casimir simulate
//! --t-end T --rate N|steps` prints for that setting. Every CSV starts with
//! its header, as every reader's defaults expect; the file name
//! (`…-20-per-unit.csv`) and the JSON's `sampling` say how it was sampled.
//! A run on ℝⁿ is exported the same way ([`rn_trajectory`]): integrated
//! again to the time shown with its integrator, at the rate asked, in the
//! columns of `casimir simulate` on ℝⁿ (every accepted step is refused there:
//! its driver samples at given times only).

use std::io::Write;

use casimir_core::custom::{CustomSystem, SystemSpec};
use casimir_core::poisson::PoissonSystem;
use casimir_core::poisson_run::PoissonSample;
use casimir_core::{Sample, Setting, Simulation};

use crate::live::LiveRun;
use crate::live::rn_run::RnRun;
use crate::live::run::Run;
use crate::setting::sampling::Sampling;

/// The largest PNG scale offered (the panel's menu, the page's
/// `exportFile("png", scale)`).
pub const MAX_PNG_SCALE: u32 = 4;

/// The CSV header of the rigid body's rows.
pub const CSV_HEADER: &str = "t,x1,x2,x3,H,C0,C,L,q0,q1,q2,q3";
/// The CSV header of a custom system's rows (`K` in place of `C0`; no `L`,
/// which needs a chosen equilibrium, and no attitude).
pub const CUSTOM_CSV_HEADER: &str = "t,x1,x2,x3,H,K,C";
/// The most steps the viewer's export may take.
pub const EXPORT_MAX_STEPS: u64 = 20_000_000;
/// The most rows an export holds (about 100 MB of CSV).
pub const EXPORT_MAX_ROWS: usize = 1_000_000;

/// The rows, as CSV.
///
/// # Errors
/// A failed write.
pub fn write_csv(out: &mut dyn Write, rows: &[Sample], custom: bool) -> std::io::Result<()> {
    if custom {
        writeln!(out, "{CUSTOM_CSV_HEADER}")?;
        for s in rows {
            writeln!(
                out,
                "{},{},{},{},{},{},{}",
                s.t, s.x[0], s.x[1], s.x[2], s.h, s.c0, s.c
            )?;
        }
        return Ok(());
    }
    writeln!(out, "{CSV_HEADER}")?;
    for s in rows {
        writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            s.t, s.x[0], s.x[1], s.x[2], s.h, s.c0, s.c, s.l, s.q[0], s.q[1], s.q[2], s.q[3]
        )?;
    }
    Ok(())
}

/// The rows and their setting, as one JSON document (with `error` when the
/// run stopped early).
#[must_use]
pub fn json(
    setting: &Setting,
    system: Option<&CustomSystem>,
    rows: &[Sample],
    error: Option<&str>,
) -> serde_json::Value {
    let mut doc = match system {
        Some(system) => {
            let [h, k, phi] = system.sources();
            let samples: Vec<serde_json::Value> = rows
                .iter()
                .map(|s| serde_json::json!({ "t": s.t, "x": s.x, "H": s.h, "K": s.c0, "C": s.c }))
                .collect();
            serde_json::json!({
                "system": { "hamiltonian": h, "casimir": k, "phi": phi },
                "x0": setting.x0,
                "gain": system.gain,
                "integrator": setting.method.name(),
                "samples": samples,
            })
        }
        None => {
            let samples: Vec<serde_json::Value> = rows
                .iter()
                .map(|s| {
                    serde_json::json!({
                        "t": s.t, "x": s.x, "H": s.h, "C0": s.c0, "C": s.c, "L": s.l, "q": s.q,
                    })
                })
                .collect();
            serde_json::json!({
                "case": setting.case.name(),
                "inertia": setting.inertia,
                "x0": setting.x0,
                "m0": setting.case.m0(),
                "gain": setting.gain,
                "integrator": setting.method.name(),
                "samples": samples,
            })
        }
    };
    if let Some(e) = error {
        doc["error"] = serde_json::Value::from(e);
    }
    doc
}

/// The fate of each start as CSV, the columns of `casimir fate`:
/// `i,x1,x2,x3,fate,t_settle`.
///
/// # Errors
/// A failed write.
pub fn write_fates_csv(
    out: &mut dyn Write,
    outcomes: &[casimir_core::fate::Outcome],
) -> std::io::Result<()> {
    write_points(out, None, outcomes)
}

/// The fate of each start of a (θ, φ) grid with `cols` columns, row by
/// row, as CSV: `i,j,x1,x2,x3,fate,t_settle` (`i` the row, `j` the column;
/// the columns of `casimir fate --grid`).
///
/// # Errors
/// A failed write.
pub fn write_grid_csv(
    out: &mut dyn Write,
    cols: usize,
    outcomes: &[casimir_core::fate::Outcome],
) -> std::io::Result<()> {
    write_points(out, Some(cols.max(1)), outcomes)
}

/// The rows of either: with `cols`, the index split into row and column.
fn write_points(
    out: &mut dyn Write,
    cols: Option<usize>,
    outcomes: &[casimir_core::fate::Outcome],
) -> std::io::Result<()> {
    let index = match cols {
        Some(_) => "i,j",
        None => "i",
    };
    writeln!(out, "{index},x1,x2,x3,fate,t_settle")?;
    for (n, o) in outcomes.iter().enumerate() {
        match cols {
            Some(c) => write!(out, "{},{},", n / c, n % c)?,
            None => write!(out, "{n},")?,
        }
        writeln!(
            out,
            "{},{},{},{},{}",
            o.start[0],
            o.start[1],
            o.start[2],
            o.fate.label(),
            o.t_settle
        )?;
    }
    Ok(())
}

/// What an export holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// The trajectory as CSV.
    Csv,
    /// The trajectory as JSON.
    Json,
    /// A PNG of the 3D view.
    Png,
    /// The fate map's starts and fates as CSV (once computed).
    Fates,
}

impl Kind {
    /// Parses `csv`, `json` or `png`.
    ///
    /// # Errors
    /// Any other text.
    pub fn parse(text: &str) -> Result<Self, String> {
        match text.trim() {
            "csv" => Ok(Self::Csv),
            "json" => Ok(Self::Json),
            "png" => Ok(Self::Png),
            "fates" => Ok(Self::Fates),
            other => Err(format!(
                "unknown export '{}' (csv, json, png or fates)",
                crate::setting::params::shown(other)
            )),
        }
    }

    /// The file extension.
    #[must_use]
    pub fn extension(self) -> &'static str {
        match self {
            Self::Csv | Self::Fates => "csv",
            Self::Json => "json",
            Self::Png => "png",
        }
    }

    /// The MIME type.
    #[must_use]
    pub fn mime(self) -> &'static str {
        match self {
            Self::Csv | Self::Fates => "text/csv",
            Self::Json => "application/json",
            Self::Png => "image/png",
        }
    }
}

/// A file name that says what the export is, named after the run's system
/// and time: `casimir-case-I-t80.csv`, `casimir-custom-t12.json`,
/// `casimir-heavy-top-t40.png`.
#[must_use]
pub fn file_name(run: &dyn LiveRun, kind: Kind) -> String {
    let what = run.file_part();
    if kind == Kind::Fates {
        return format!("casimir-{what}-fates.csv");
    }
    format!(
        "casimir-{what}-t{:.0}.{}",
        run.time().floor(),
        kind.extension()
    )
}

/// The CSV header of a run on ℝⁿ: `t`, the variables, `H`, `C`, `K1`…
#[must_use]
pub fn rn_csv_header(system: &PoissonSystem) -> String {
    let mut columns = vec!["t".to_owned()];
    columns.extend(system.names().iter().cloned());
    columns.extend(["H".to_owned(), "C".to_owned()]);
    columns.extend((1..=system.kept()).map(|j| format!("K{j}")));
    columns.join(",")
}

/// One sample of a run on ℝⁿ as a CSV row of [`rn_csv_header`]'s columns.
#[must_use]
pub fn rn_csv_row(r: &PoissonSample) -> String {
    let mut values = vec![r.t];
    values.extend(&r.x);
    values.extend([r.h, r.c]);
    values.extend(&r.k);
    let text: Vec<String> = values.iter().map(f64::to_string).collect();
    text.join(",")
}

/// A run on ℝⁿ as JSON: the system (its formulas and `Π` at the start),
/// the start, the integrator, the samples and the error that ended it.
#[must_use]
pub fn rn_json(
    system: &PoissonSystem,
    structure: &str,
    x0: &[f64],
    method: &str,
    rows: &[PoissonSample],
    error: Option<&str>,
) -> serde_json::Value {
    let sources = system.sources();
    let n = system.dim();
    let matrix: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| system.entry(x0, i, j)).collect())
        .collect();
    serde_json::json!({
        "system": {
            "variables": system.names(),
            "structure": structure,
            "hamiltonian": sources[0],
            "casimir": sources[1],
            "keep": &sources[2..],
            "gain": system.gain,
            "poisson_at_x0": matrix,
        },
        "x0": x0,
        "integrator": method,
        "samples": rows.iter().map(|r| serde_json::json!({
            "t": r.t, "x": r.x, "H": r.h, "C": r.c, "K": r.k,
        })).collect::<Vec<_>>(),
        "error": error,
    })
}

/// The sample times of a run on ℝⁿ to `t_end` at `sampling`'s rate (and
/// at `t_end`).
///
/// # Errors
/// Every accepted step (a run on ℝⁿ is sampled at a rate), or more rows
/// than an export holds.
pub fn rn_times(t_end: f64, sampling: Sampling) -> Result<Vec<f64>, String> {
    match sampling.times(t_end) {
        None => Err(
            "every accepted step: a run on R^n is sampled at a rate of rows per time unit (1 to 1000); choose one"
                .to_owned(),
        ),
        Some(times) if times.len() > EXPORT_MAX_ROWS => Err(format!(
            "{} rows up to t = {} is more than the {EXPORT_MAX_ROWS} an export holds; choose fewer rows per time unit",
            times.len(),
            casimir_core::error::number(t_end)
        )),
        Some(times) => Ok(times),
    }
}

/// The run on ℝⁿ from `t = 0` to the time shown, integrated again with its
/// integrator and sampled at `sampling`'s rate (the rows `casimir simulate
/// --rate N --t-end T` prints for it), as CSV or JSON, and its file name
/// (`casimir-heavy-top-t40-20-per-unit.csv`).
///
/// # Errors
/// A kind that is not a trajectory, or a sampling [`rn_times`] refuses.
pub fn rn_trajectory(
    run: &RnRun,
    kind: Kind,
    sampling: Sampling,
) -> Result<(String, Vec<u8>), String> {
    if !matches!(kind, Kind::Csv | Kind::Json) {
        return Err(format!("{} is not a trajectory export", kind.extension()));
    }
    let t_end = run.current().t;
    let times = rn_times(t_end, sampling)?;
    let system =
        casimir_core::unified::System::Poisson(run.system.clone(), run.setting.spec.clone());
    let done = casimir_core::unified::simulate(
        &system,
        &run.setting.x0,
        run.method,
        &times,
        EXPORT_MAX_STEPS,
    )
    .map_err(|e| e.to_string())?;
    let failure = done.failure(&run.method);
    let rows = done.poisson_samples();
    let bytes = if kind == Kind::Csv {
        let mut text = rn_csv_header(&run.system);
        text.push('\n');
        for r in &rows {
            text.push_str(&rn_csv_row(r));
            text.push('\n');
        }
        text.into_bytes()
    } else {
        let mut doc = rn_json(
            &run.system,
            &run.setting.structure,
            &run.setting.x0,
            run.method.name(),
            &rows,
            failure.as_deref(),
        );
        doc["sampling"] = sampling_json(sampling, rows.len());
        let mut text = doc.to_string();
        text.push('\n');
        text.into_bytes()
    };
    let what = run.setting.preset.unwrap_or(run.setting.structure.as_str());
    let name = tagged(
        format!("casimir-{what}-t{:.0}.{}", t_end.floor(), kind.extension()),
        kind,
        sampling,
    );
    Ok((name, bytes))
}

/// The trajectory of `setting` (with the custom system `spec`, if any) from
/// `t = 0` to `t_end`, sampled as `sampling` says (and at `t_end`), in at
/// most `max_steps` integrator steps; the rows computed and the reason, if
/// a step failed on the way or the rows would be more than
/// [`EXPORT_MAX_ROWS`].
#[must_use]
pub fn rows(
    setting: Setting,
    spec: Option<&SystemSpec>,
    t_end: f64,
    sampling: Sampling,
    max_steps: u64,
) -> (Vec<Sample>, Option<String>) {
    let mut rows = Vec::new();
    let mut sim: Simulation = match Run::with_system(setting, spec, 16) {
        Ok(run) => run.sim().clone(),
        Err(e) => return (rows, Some(e)),
    };
    let failed = |sim: &Simulation, e: &dyn std::fmt::Display| {
        Some(format!("the export stopped at t = {:.3}: {e}", sim.time()))
    };
    if let Some(count) = sampling.rows(t_end)
        && count > EXPORT_MAX_ROWS as f64
    {
        let e = format!(
            "{} rows up to t = {} is more than the {EXPORT_MAX_ROWS} an export holds; choose fewer rows per time unit",
            casimir_core::error::number(count),
            casimir_core::error::number(t_end)
        );
        return (rows, Some(e));
    }
    let Some(times) = sampling.times(t_end) else {
        // Every accepted step: one step per call.
        rows.push(sim.sample());
        while sim.time() < t_end {
            if rows.len() >= EXPORT_MAX_ROWS {
                let e = format!(
                    "every step would be more than {EXPORT_MAX_ROWS} rows; choose a number of rows per time unit"
                );
                return (rows, failed(&sim, &e));
            }
            let budget = max_steps.saturating_sub(sim.work().steps);
            if let Err(e) = sim.advance_with(t_end, 1, budget, |_, _| {}) {
                return (rows, failed(&sim, &e));
            }
            rows.push(sim.sample());
        }
        return (rows, None);
    };
    if times.len() > EXPORT_MAX_ROWS {
        let e = format!(
            "{} rows up to t = {t_end} is more than the {EXPORT_MAX_ROWS} an export holds; choose fewer rows per time unit",
            times.len()
        );
        return (rows, Some(e));
    }
    for t in times {
        let budget = max_steps.saturating_sub(sim.work().steps);
        if let Err(e) = sim.advance_with(t, u64::MAX, budget, |_, _| {}) {
            return (rows, failed(&sim, &e));
        }
        rows.push(sim.sample());
    }
    (rows, None)
}

/// The file name of a trajectory export sampled as `sampling`: the CSV's
/// header is its first line (what every reader's defaults expect), so how it
/// was sampled goes into the name, `casimir-case-I-t12-20-per-unit.csv`
/// (and into the JSON's `sampling`).
#[must_use]
pub fn sampled_file_name(run: &dyn LiveRun, kind: Kind, sampling: Sampling) -> String {
    tagged(file_name(run, kind), kind, sampling)
}

/// A trajectory's file name with how it was sampled before its extension.
fn tagged(name: String, kind: Kind, sampling: Sampling) -> String {
    match kind {
        Kind::Csv | Kind::Json => {
            let tag = match sampling {
                Sampling::PerUnit(n) => format!("{n}-per-unit"),
                Sampling::Steps => "every-step".to_owned(),
            };
            let ext = format!(".{}", kind.extension());
            format!("{}-{tag}{ext}", name.trim_end_matches(&ext))
        }
        _ => name,
    }
}

/// The JSON's `sampling`: `{ rule: "per time unit" | "steps", rate, rows,
/// description }`.
#[must_use]
pub fn sampling_json(sampling: Sampling, rows: usize) -> serde_json::Value {
    let (rule, rate) = match sampling {
        Sampling::PerUnit(n) => ("per time unit", Some(n)),
        Sampling::Steps => ("steps", None),
    };
    serde_json::json!({
        "rule": rule,
        "rate": rate,
        "rows": rows,
        "description": sampling.describe(),
    })
}

/// The run's trajectory as the bytes of `kind` (CSV or JSON), sampled as
/// `sampling` says.
///
/// # Errors
/// `kind` is a PNG (which the renderer makes), or a step failed on the way
/// (the message says where).
pub fn trajectory(run: &Run, kind: Kind, sampling: Sampling) -> Result<Vec<u8>, String> {
    let setting = *run.setting();
    let (rows, error) = rows(
        setting,
        run.spec(),
        run.sim().time(),
        sampling,
        EXPORT_MAX_STEPS,
    );
    let system = run.sim().custom_system().map(|s| &**s);
    let mut out = Vec::new();
    match kind {
        Kind::Csv => {
            if let Some(e) = error {
                return Err(e);
            }
            write_csv(&mut out, &rows, system.is_some()).map_err(|e| e.to_string())?;
        }
        Kind::Json => {
            let mut doc = json(&setting, system, &rows, error.as_deref());
            doc["sampling"] = sampling_json(sampling, rows.len());
            out = doc.to_string().into_bytes();
            out.push(b'\n');
        }
        Kind::Png => return Err("a PNG comes from the renderer".to_owned()),
        Kind::Fates => return Err("the fates come from the fate map".to_owned()),
    }
    Ok(out)
}

/// The part of a screenshot inside `rect` (in points, `ppp` pixels each), as
/// PNG bytes.
///
/// # Errors
/// An empty crop, or the encoder failed.
pub fn png_of(image: &egui::ColorImage, rect: egui::Rect, ppp: f32) -> Result<Vec<u8>, String> {
    let [w, h] = image.size;
    let clamp = |v: f32, max: usize| ((v * ppp).round().max(0.0) as usize).min(max);
    let (x0, y0) = (clamp(rect.left(), w), clamp(rect.top(), h));
    let (x1, y1) = (clamp(rect.right(), w), clamp(rect.bottom(), h));
    let (cw, ch) = (x1.saturating_sub(x0), y1.saturating_sub(y0));
    if cw == 0 || ch == 0 {
        return Err("the 3D view is not on screen".to_owned());
    }
    let mut pixels = Vec::with_capacity(cw * ch * 4);
    for y in y0..y1 {
        for p in &image.pixels[y * w + x0..y * w + x1] {
            pixels.extend_from_slice(&p.to_srgba_unmultiplied());
        }
    }
    encode_png(cw as u32, ch as u32, &pixels)
}

/// RGBA8 pixels (rows top to bottom) as PNG bytes.
///
/// # Errors
/// The pixels do not fill `w`×`h`, or the encoder failed.
pub fn encode_png(w: u32, h: u32, pixels: &[u8]) -> Result<Vec<u8>, String> {
    if pixels.len() != (w as usize) * (h as usize) * 4 {
        return Err(format!(
            "{} bytes are not a {w}×{h} RGBA image",
            pixels.len()
        ));
    }
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, w, h);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(pixels).map_err(|e| e.to_string())?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const ONE: Sampling = Sampling::PerUnit(1);

    #[test]
    fn the_export_is_the_simulate_output_of_the_run_so_far() {
        let mut run = Run::new(Setting::paper(), 1000).expect("valid");
        run.advance_to(12.5, 1_000_000).expect("runs");
        let run = crate::live::r3::RigidRun(run);
        let csv = String::from_utf8(trajectory(&run, Kind::Csv, ONE).expect("csv")).expect("utf8");
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], CSV_HEADER, "the header is the first line");
        assert_eq!(lines.len(), 1 + 13 + 1, "t = 0…12 and 12.5");
        assert_eq!(
            sampled_file_name(&run, Kind::Csv, ONE),
            "casimir-case-I-t12-1-per-unit.csv"
        );
        assert_eq!(
            sampled_file_name(&run, Kind::Json, Sampling::Steps),
            "casimir-case-I-t12-every-step.json"
        );
        let last: Vec<f64> = lines[14]
            .split(',')
            .map(|v| v.parse().expect("number"))
            .collect();
        assert_eq!(last[0], 12.5);
        let x = run.sim().momentum();
        for i in 0..3 {
            assert!((last[1 + i] - x[i]).abs() < 1e-9, "{last:?} vs {x:?}");
        }
        let doc: serde_json::Value =
            serde_json::from_slice(&trajectory(&run, Kind::Json, ONE).expect("json"))
                .expect("valid");
        assert_eq!(doc["samples"].as_array().map(Vec::len), Some(14));
        assert_eq!(doc["sampling"]["rate"], 1);
        assert_eq!(doc["case"], "I");
        assert_eq!(file_name(&run, Kind::Csv), "casimir-case-I-t12.csv");
        assert!(trajectory(&run, Kind::Png, ONE).is_err());
    }

    #[test]
    fn an_export_holds_as_many_rows_as_asked() {
        let mut run = Run::new(Setting::paper(), 1000).expect("valid");
        run.advance_to(3.0, 1_000_000).expect("runs");
        let count = |sampling| {
            let csv = trajectory(&run, Kind::Csv, sampling).expect("csv");
            String::from_utf8(csv).expect("utf8").lines().count() - 1
        };
        assert_eq!(count(ONE), 4, "t = 0, 1, 2, 3");
        assert_eq!(count(Sampling::PerUnit(100)), 301);
        // Every accepted step: the steps an independent run takes to t = 3.
        let mut sim = run.sim().clone();
        sim.reset();
        let mut steps = 0;
        sim.advance(3.0, usize::MAX, |_, _| steps += 1)
            .expect("runs");
        assert!(steps > 4, "the paper's run takes {steps} steps to t = 3");
        assert_eq!(count(Sampling::Steps), steps + 1, "t = 0 and each step");
        let doc: serde_json::Value =
            serde_json::from_slice(&trajectory(&run, Kind::Json, Sampling::Steps).expect("json"))
                .expect("valid");
        assert_eq!(doc["sampling"]["rule"], "steps");
        assert_eq!(doc["sampling"]["rows"], steps + 1);
        let times: Vec<f64> = doc["samples"]
            .as_array()
            .expect("samples")
            .iter()
            .map(|s| s["t"].as_f64().expect("t"))
            .collect();
        assert!(times.windows(2).all(|w| w[1] > w[0]), "{times:?}");
        assert_eq!(times.last().copied(), Some(3.0));
        // Too many rows: a message that says what to do, no file.
        let mut long = Run::new(Setting::paper(), 1000).expect("valid");
        long.advance_to(1001.0, u64::MAX).expect("runs");
        let e = trajectory(&long, Kind::Csv, Sampling::PerUnit(1000)).expect_err("too many");
        assert!(e.contains("fewer rows per time unit"), "{e}");
    }

    #[test]
    fn a_custom_run_exports_its_own_columns() {
        let p = casimir_core::custom::Preset::named("maxwell-bloch").expect("preset");
        let setting = Setting {
            x0: p.x0,
            ..Setting::paper()
        };
        let mut run = Run::with_system(setting, Some(&p.spec()), 100).expect("valid");
        run.advance_to(3.0, 1_000_000).expect("runs");
        let run = crate::live::r3::TypedRun(run);
        let csv = String::from_utf8(trajectory(&run, Kind::Csv, ONE).expect("csv")).expect("utf8");
        assert_eq!(csv.lines().next(), Some(CUSTOM_CSV_HEADER));
        assert_eq!(csv.lines().count(), 1 + 4);
        let fine = trajectory(&run, Kind::Csv, Sampling::PerUnit(20)).expect("csv");
        assert_eq!(
            String::from_utf8(fine).expect("utf8").lines().count(),
            1 + 61
        );
        assert_eq!(file_name(&run, Kind::Json), "casimir-custom-t3.json");
        assert!(Kind::parse("svg").is_err());
        assert_eq!(Kind::parse("fates"), Ok(Kind::Fates));
        assert_eq!(file_name(&run, Kind::Fates), "casimir-custom-fates.csv");
        assert!(trajectory(&run, Kind::Fates, ONE).is_err());
    }

    #[test]
    fn fates_are_written_as_casimir_fate_writes_them() {
        let body = casimir_core::RigidBody::paper();
        let h = body.energy(&casimir_core::simulation::PAPER_X0);
        let outcomes: Vec<_> = casimir_core::fate::lattice(&body, h, 3)
            .iter()
            .map(|x| casimir_core::fate::classify(&body, x, 3000.0))
            .collect();
        let mut out = Vec::new();
        write_fates_csv(&mut out, &outcomes).expect("writes");
        let text = String::from_utf8(out).expect("utf8");
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "i,x1,x2,x3,fate,t_settle");
        assert_eq!(lines.len(), 4);
        let row: Vec<&str> = lines[1].split(',').collect();
        assert_eq!(row[0], "0");
        assert_eq!(row[4], outcomes[0].fate.label());
    }

    #[test]
    fn a_png_is_the_view_cropped_from_the_screenshot() {
        let mut image = egui::ColorImage::filled([40, 30], egui::Color32::WHITE);
        image.pixels[10 * 40 + 20] = egui::Color32::RED;
        let rect = egui::Rect::from_min_max(egui::pos2(5.0, 2.5), egui::pos2(15.0, 12.5));
        let bytes = png_of(&image, rect, 2.0).expect("encodes");
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder.read_info().expect("a PNG");
        let mut buf = vec![0; reader.output_buffer_size().expect("size")];
        let info = reader.next_frame(&mut buf).expect("a frame");
        assert_eq!((info.width, info.height), (20, 20));
        // (20, 10) in the screenshot is (10, 5) in the crop.
        let at = (5 * 20 + 10) * 4;
        assert_eq!(&buf[at..at + 4], &[255, 0, 0, 255]);
        assert!(png_of(&image, egui::Rect::NOTHING, 1.0).is_err());
    }
}
