//! The app's "Across a parameter" window, computed in the background of the
//! frames: the sweep of [`casimir_core::sweep`] on a small grid, its starts
//! classified a few milliseconds' worth per frame (one value after another,
//! each value's rows added when its last start is classified), so the curves
//! fill in while the simulation runs, natively and in the single-threaded
//! page alike. The same rows as `casimir sweep` for the same arguments.

use casimir_core::Setting;
use casimir_core::fate::Outcome;
use casimir_core::sweep::{Parameter, Row, Starts, Sweep, Value};

/// The grid of each value in the app (the CLI's `--grid` is the user's).
pub const APP_GRID: (usize, usize) = (16, 32);
/// How long a start may take to settle in the app.
pub const APP_T_MAX: f64 = 3000.0;
/// The time a frame gives the sweep.
const FRAME_BUDGET_S: f64 = 0.012;

/// A sweep being computed.
#[derive(Clone, Debug)]
pub struct SweepJob {
    /// Whether the window is open.
    pub open: bool,
    /// The parameter the window moves.
    pub parameter: Parameter,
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
        }
    }
}

impl SweepJob {
    /// Starts the sweep of the window's range from `base` (its x₀ fixes the
    /// level), dropping what was computed.
    pub fn begin(&mut self, base: &Setting) {
        self.rows.clear();
        self.current = None;
        self.next_index = 0;
        self.sweep = None;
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

    /// `(values done, values in all)`.
    #[must_use]
    pub fn progress(&self) -> (usize, usize) {
        let total = self.sweep.as_ref().map_or(0, |s| s.range.count);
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

    /// Classifies starts for about `budget_s` seconds (a frame's share).
    pub fn step(&mut self, budget_s: Option<f64>) {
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
