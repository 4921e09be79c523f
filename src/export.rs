//! Exports of a run: its trajectory as CSV or JSON (the columns of `casimir
//! simulate`, written by the same functions), with a file name that says what
//! it is. The command line, the desktop viewer and the page all call these.
//!
//! The app's trail keeps the momentum only, so the viewer's export
//! integrates the run again from `t = 0` to its current time with the same
//! setting and integrator, sampled every [`EXPORT_EVERY`] — exactly the rows
//! `casimir simulate --t-end T` prints for that setting.

use std::io::Write;

use casimir_core::custom::{CustomSystem, SystemSpec};
use casimir_core::{Sample, Setting, Simulation};

use crate::live::run::Run;

/// The largest PNG scale offered (the panel's menu, the page's
/// `exportFile("png", scale)`).
pub const MAX_PNG_SCALE: u32 = 4;

/// The CSV header of the rigid body's rows.
pub const CSV_HEADER: &str = "t,x1,x2,x3,H,C0,C,L,q0,q1,q2,q3";
/// The CSV header of a custom system's rows (`K` in place of `C0`; no `L`,
/// which needs a chosen equilibrium, and no attitude).
pub const CUSTOM_CSV_HEADER: &str = "t,x1,x2,x3,H,K,C";
/// The sampling interval of the viewer's exports (that of `casimir simulate`).
pub const EXPORT_EVERY: f64 = 1.0;
/// The most steps the viewer's export may take.
pub const EXPORT_MAX_STEPS: u64 = 20_000_000;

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
    writeln!(out, "i,x1,x2,x3,fate,t_settle")?;
    for (i, o) in outcomes.iter().enumerate() {
        writeln!(
            out,
            "{i},{},{},{},{},{}",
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

/// A file name that says what the export is: `casimir-case-I-t80.csv`,
/// `casimir-custom-t12.json`.
#[must_use]
pub fn file_name(run: &Run, kind: Kind) -> String {
    let what = match run.spec() {
        Some(_) => "custom".to_owned(),
        None => format!("case-{}", run.setting().case.name()),
    };
    if kind == Kind::Fates {
        return format!("casimir-{what}-fates.csv");
    }
    format!(
        "casimir-{what}-t{:.0}.{}",
        run.sim().time().floor(),
        kind.extension()
    )
}

/// The file name of a recording of the run (`casimir-case-I-t80.webm`).
#[must_use]
pub fn recording_name(run: &Run) -> String {
    file_name(run, Kind::Png).replace(".png", ".webm")
}

/// The trajectory of `setting` (with the custom system `spec`, if any) from
/// `t = 0` to `t_end`, sampled every [`EXPORT_EVERY`] and at `t_end`; the
/// rows computed and the reason, if a step failed on the way.
#[must_use]
pub fn rows(
    setting: Setting,
    spec: Option<&SystemSpec>,
    t_end: f64,
) -> (Vec<Sample>, Option<String>) {
    let mut rows = Vec::new();
    let mut sim: Simulation = match Run::with_system(setting, spec, 16) {
        Ok(run) => run.sim().clone(),
        Err(e) => return (rows, Some(e)),
    };
    let n = (t_end / EXPORT_EVERY).floor().max(0.0) as u64;
    let mut times: Vec<f64> = (0..=n).map(|i| i as f64 * EXPORT_EVERY).collect();
    if times.last().is_some_and(|&t| t < t_end) {
        times.push(t_end);
    }
    for t in times {
        let budget = EXPORT_MAX_STEPS.saturating_sub(sim.work().steps);
        if let Err(e) = sim.advance_with(t, u64::MAX, budget, |_, _| {}) {
            return (
                rows,
                Some(format!("the export stopped at t = {:.3}: {e}", sim.time())),
            );
        }
        rows.push(sim.sample());
    }
    (rows, None)
}

/// The run's trajectory as the bytes of `kind` (CSV or JSON).
///
/// # Errors
/// `kind` is a PNG (which the renderer makes), or a step failed on the way
/// (the message says where).
pub fn trajectory(run: &Run, kind: Kind) -> Result<Vec<u8>, String> {
    let setting = *run.setting();
    let (rows, error) = rows(setting, run.spec(), run.sim().time());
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
            let doc = json(&setting, system, &rows, error.as_deref());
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

    #[test]
    fn the_export_is_the_simulate_output_of_the_run_so_far() {
        let mut run = Run::new(Setting::paper(), 1000).expect("valid");
        run.advance_to(12.5, 1_000_000).expect("runs");
        let csv = String::from_utf8(trajectory(&run, Kind::Csv).expect("csv")).expect("utf8");
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], CSV_HEADER);
        assert_eq!(lines.len(), 1 + 13 + 1, "t = 0…12 and 12.5");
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
            serde_json::from_slice(&trajectory(&run, Kind::Json).expect("json")).expect("valid");
        assert_eq!(doc["samples"].as_array().map(Vec::len), Some(14));
        assert_eq!(doc["case"], "I");
        assert_eq!(file_name(&run, Kind::Csv), "casimir-case-I-t12.csv");
        assert!(trajectory(&run, Kind::Png).is_err());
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
        let csv = String::from_utf8(trajectory(&run, Kind::Csv).expect("csv")).expect("utf8");
        assert!(csv.starts_with(CUSTOM_CSV_HEADER));
        assert_eq!(csv.lines().count(), 1 + 4);
        assert_eq!(file_name(&run, Kind::Json), "casimir-custom-t3.json");
        assert!(Kind::parse("svg").is_err());
        assert_eq!(Kind::parse("fates"), Ok(Kind::Fates));
        assert_eq!(file_name(&run, Kind::Fates), "casimir-custom-fates.csv");
        assert!(trajectory(&run, Kind::Fates).is_err());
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
