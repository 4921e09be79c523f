//! The app's "Across a parameter" window, computed in the background of the
//! frames: the sweep of [`casimir_core::sweep`] on a small grid, its starts
//! classified a few milliseconds' worth per frame (one value after another,
//! each value's rows added when its last start is classified), so the curves
//! fill in while the simulation runs, natively and in the single-threaded
//! page alike. The same rows as `casimir sweep` for the same arguments.
//!
//! A typed system or one on ℝⁿ is swept over one of its formula parameters
//! (or the gain) by [`casimir_core::studies::formula_sweep`]: the chain of
//! attractors once, then each value's table of fates, on a thread of its
//! own (a value's table is one call, too long for a frame), its rows sent to
//! the window as each value is done. The thread goes on while the window is
//! closed; Run again (or a sweep of another system) stops it before its next
//! value. They are `casimir sweep --preset`'s
//! rows for the same arguments (200 starts within 0.3·|x0| of x0). The page
//! has one thread, so there the window says so and points to the CLI.

use casimir_core::Setting;
use casimir_core::fate::Outcome;
use casimir_core::studies::formula_sweep::{FormulaSweep, Text};
use casimir_core::sweep::{Parameter, Row, Starts, Sweep, Value, parse_named};
use casimir_core::unified::System;
use casimir_core::unified::fates::Starts as FormulaStarts;

use crate::setting::params::RawSetting;

/// The grid of each value in the app (the CLI's `--grid` is the user's).
pub const APP_GRID: (usize, usize) = (16, 32);
/// How long a start may take to settle in the app.
pub const APP_T_MAX: f64 = 3000.0;
/// The time a frame gives the sweep.
const FRAME_BUDGET_S: f64 = 0.012;
/// The starts of each value of a typed or ℝⁿ sweep, and their radius
/// (relative to |x0|): `casimir sweep --preset`'s defaults.
pub const FORMULA_STARTS: usize = 200;
/// See [`FORMULA_STARTS`].
pub const FORMULA_RADIUS: f64 = 0.3;

/// A typed or ℝⁿ sweep under way (module docs). Dropping it (Run again,
/// or another system's sweep) tells its thread to stop before its next
/// value; closing the window does not (the rows are there when it opens).
#[derive(Debug)]
struct FormulaJob {
    sweep: FormulaSweep,
    /// The shown system's setting at Run: a clicked value is loaded from it.
    base: RawSetting,
    /// Set when the job is dropped; the thread looks before each value.
    cancel: std::sync::Arc<std::sync::atomic::AtomicBool>,
    /// Each value's rows, as its thread finishes them.
    #[cfg(not(target_arch = "wasm32"))]
    rows: std::sync::Mutex<std::sync::mpsc::Receiver<Vec<Row>>>,
}

impl Drop for FormulaJob {
    fn drop(&mut self) {
        self.cancel
            .store(true, std::sync::atomic::Ordering::Relaxed);
    }
}

/// A sweep being computed.
#[derive(Clone, Debug)]
pub struct SweepJob {
    /// Whether the window is open.
    pub open: bool,
    /// The parameter the window moves.
    pub parameter: Parameter,
    /// The formula parameter (or `gain`) it moves for a typed or ℝⁿ system.
    pub formula_parameter: String,
    /// Its first value.
    pub start: f64,
    /// Its last value.
    pub end: f64,
    /// How many values.
    pub count: usize,
    /// The rows computed so far.
    pub rows: Vec<Row>,
    /// Why the sweep cannot run, if it cannot.
    pub error: Option<String>,
    sweep: Option<Sweep>,
    /// The value being classified and its outcomes so far.
    current: Option<(Value, Vec<Outcome>)>,
    next_index: usize,
    formula: Option<std::sync::Arc<FormulaJob>>,
}

impl Default for SweepJob {
    fn default() -> Self {
        Self {
            open: false,
            parameter: Parameter::M0,
            start: 0.1,
            end: 0.9,
            count: 17,
            rows: Vec::new(),
            error: None,
            sweep: None,
            current: None,
            next_index: 0,
            formula_parameter: "gain".to_owned(),
            formula: None,
        }
    }
}

impl SweepJob {
    /// Starts the sweep of the window's range from `base` (its x₀ fixes the
    /// level), dropping what was computed.
    pub fn begin(&mut self, base: &Setting) {
        self.clear();
        let text = format!(
            "{}={}:{}:{}",
            self.parameter.name(),
            self.start,
            self.end,
            self.count
        );
        match casimir_core::sweep::parse_param(&text) {
            Ok((parameter, range)) => {
                self.error = None;
                self.sweep = Some(Sweep {
                    base: *base,
                    parameter,
                    range,
                    starts: Starts::Grid(APP_GRID.0, APP_GRID.1),
                    t_max: APP_T_MAX,
                });
            }
            Err(e) => self.error = Some(e),
        }
    }

    /// Drops what was computed (a formula sweep's thread stops after its
    /// value, when it finds no one listening).
    fn clear(&mut self) {
        self.rows.clear();
        self.current = None;
        self.next_index = 0;
        self.sweep = None;
        self.formula = None;
    }

    /// Starts the sweep of `system` (typed or on ℝⁿ, shown with setting
    /// `raw`) from `x0` over the window's formula parameter and range
    /// (module docs); the rigid body goes to [`SweepJob::begin`].
    pub fn begin_formula(&mut self, system: &System, x0: &[f64], raw: &RawSetting, base: &Setting) {
        let Some(text) = Text::of(system) else {
            self.begin(base);
            return;
        };
        self.clear();
        let range = format!(
            "{}={}:{}:{}",
            self.formula_parameter, self.start, self.end, self.count
        );
        let sweep = parse_named(&range).and_then(|(parameter, range)| {
            let sweep = FormulaSweep {
                text,
                gain: system.gain(),
                x0: x0.to_vec(),
                parameter,
                range,
                starts: FormulaStarts::Count(FORMULA_STARTS),
                radius: FORMULA_RADIUS,
                axes: (0, 1),
                t_max: APP_T_MAX,
            };
            sweep.check().map(|()| sweep)
        });
        match sweep {
            Ok(sweep) => {
                self.error = None;
                self.formula = spawn(sweep, raw.clone())
                    .map_err(|e| self.error = Some(e))
                    .ok();
            }
            Err(e) => self.error = Some(e),
        }
    }

    /// The formula parameters the window offers for `system` (its formula
    /// parameters, then `gain`); empty for the rigid body.
    #[must_use]
    pub fn formula_parameters(system: &System) -> Vec<String> {
        if Text::of(system).is_none() {
            return Vec::new();
        }
        let names = system.parameters().iter().map(|p| p.0.clone());
        names.chain(["gain".to_owned()]).collect()
    }

    /// The setting to load for the value `index` of a formula sweep: the
    /// swept system's (as it was at Run) with the parameter at that value
    /// and the fate map on.
    #[must_use]
    pub fn formula_setting_at(&self, index: usize) -> Option<RawSetting> {
        let job = self.formula.as_ref()?;
        let sweep = &job.sweep;
        (index < sweep.range.count).then_some(())?;
        let value = sweep.range.value(index);
        let mut raw = job.base.clone();
        raw.fate_map = true;
        if sweep.parameter == "gain" {
            raw.gain = value;
            return Some(raw);
        }
        let set = |params: &mut Vec<(String, f64)>| {
            for p in params.iter_mut().filter(|p| p.0 == sweep.parameter) {
                p.1 = value;
            }
        };
        match (&mut raw.rn, &mut raw.system) {
            (Some(rn), _) => set(&mut rn.spec.parameters),
            (None, Some(spec)) => set(&mut spec.parameters),
            (None, None) => return None,
        }
        Some(raw)
    }

    /// The formula parameter being swept, for a typed or ℝⁿ system.
    #[must_use]
    pub fn formula_swept(&self) -> Option<&str> {
        self.formula.as_ref().map(|j| j.sweep.parameter.as_str())
    }

    /// `(values done, values in all)`.
    #[must_use]
    pub fn progress(&self) -> (usize, usize) {
        let total = match &self.formula {
            Some(job) => job.sweep.range.count,
            None => self.sweep.as_ref().map_or(0, |s| s.range.count),
        };
        let mut done: Vec<usize> = self.rows.iter().map(|r| r.index).collect();
        done.dedup();
        (done.len(), total)
    }

    /// The setting of the value with `index`, to load when it is clicked.
    #[must_use]
    pub fn setting_at(&self, index: usize) -> Option<Setting> {
        let s = self.sweep.as_ref()?;
        (index < s.range.count).then(|| s.parameter.apply(&s.base, s.range.value(index)))
    }

    /// Classifies starts for about `budget_s` seconds (a frame's share); a
    /// formula sweep takes the rows its thread has finished.
    pub fn step(&mut self, budget_s: Option<f64>) {
        #[cfg(not(target_arch = "wasm32"))]
        if let Some(job) = &self.formula {
            let mut stopped = false;
            if let Ok(receiver) = job.rows.lock() {
                loop {
                    match receiver.try_recv() {
                        Ok(rows) => self.rows.extend(rows),
                        Err(std::sync::mpsc::TryRecvError::Empty) => break,
                        Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                            stopped = true;
                            break;
                        }
                    }
                }
            }
            if stopped && !self.finished() && self.error.is_none() {
                self.error = Some("the sweep's thread stopped before the last value".to_owned());
            }
            return;
        }
        let Some(sweep) = self.sweep.clone() else {
            return;
        };
        let clock = web_time::Instant::now();
        let budget = budget_s.unwrap_or(FRAME_BUDGET_S);
        while clock.elapsed().as_secs_f64() < budget {
            if self.current.is_none() {
                if self.next_index >= sweep.range.count {
                    return;
                }
                let index = self.next_index;
                self.next_index += 1;
                match sweep.value_at(index) {
                    Ok(value) => self.current = Some((value, Vec::new())),
                    Err(row) => self.rows.push(row),
                }
                continue;
            }
            let Some((value, outcomes)) = self.current.as_mut() else {
                return;
            };
            if outcomes.len() < value.starts.len() {
                let x = value.starts[outcomes.len()];
                outcomes.push(casimir_core::fate::classify(&value.body, &x, sweep.t_max));
            } else {
                let rows = value.rows(outcomes);
                self.rows.extend(rows);
                self.current = None;
            }
        }
    }

    /// Whether every value is done.
    #[must_use]
    pub fn finished(&self) -> bool {
        let (done, total) = self.progress();
        total > 0 && done == total
    }
}

/// Runs `sweep` value by value on a thread of its own (module docs).
#[cfg(not(target_arch = "wasm32"))]
fn spawn(sweep: FormulaSweep, base: RawSetting) -> Result<std::sync::Arc<FormulaJob>, String> {
    let (tx, rx) = std::sync::mpsc::channel();
    let worker = sweep.clone();
    let cancel = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let cancelled = std::sync::Arc::clone(&cancel);
    let stop = move || cancelled.load(std::sync::atomic::Ordering::Relaxed);
    std::thread::Builder::new()
        .name("casimir-sweep".to_owned())
        .spawn(move || {
            let last = worker.range.count.saturating_sub(1);
            let chain = worker.chain(last);
            for index in 0..=last {
                // The job was dropped: nobody listens.
                if stop() {
                    return;
                }
                let here = chain.get(index).map_or(&[][..], Vec::as_slice);
                if tx.send(worker.rows_named(index, here, 1)).is_err() {
                    return;
                }
            }
        })
        .map_err(|e| format!("the sweep could not start a thread: {e}"))?;
    Ok(std::sync::Arc::new(FormulaJob {
        sweep,
        base,
        cancel,
        rows: std::sync::Mutex::new(rx),
    }))
}

/// The page has one thread (module docs).
#[cfg(target_arch = "wasm32")]
fn spawn(_: FormulaSweep, _: RawSetting) -> Result<std::sync::Arc<FormulaJob>, String> {
    Err(
        "on the page a typed or R^n sweep would stop the frames (one thread): \
         run it in the desktop viewer, or with `casimir sweep --preset KEY --param NAME=A:B:N`"
            .to_owned(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use casimir_core::sweep::Range;

    #[test]
    fn the_window_s_rows_are_the_command_line_s() {
        let mut base = Setting::paper();
        base.case = casimir_core::Case::III { m0: 0.6 };
        base.x0 = [0.5, 0.1, -0.08];
        let mut job = SweepJob {
            start: 0.3,
            end: 0.9,
            count: 3,
            ..SweepJob::default()
        };
        job.begin(&base);
        let mut frames = 0;
        while !job.finished() {
            job.step(Some(0.002));
            frames += 1;
            assert!(frames < 100_000, "the sweep does not finish");
        }
        assert!(
            frames > 3,
            "done in {frames} frames: not spread over frames"
        );
        let whole = Sweep {
            base,
            parameter: Parameter::M0,
            range: Range {
                start: 0.3,
                end: 0.9,
                count: 3,
            },
            starts: Starts::Grid(APP_GRID.0, APP_GRID.1),
            t_max: APP_T_MAX,
        };
        assert_eq!(job.rows, whole.rows(&[0, 1, 2], 1));
        assert_eq!(
            job.setting_at(1).map(|s| s.case),
            Some(casimir_core::Case::III { m0: 0.6 })
        );
        // A range of one value is refused with the CLI's message.
        job.count = 1;
        job.begin(&base);
        assert!(
            job.error
                .as_deref()
                .is_some_and(|e| e.contains("at least 2"))
        );
    }
}
