//! The app's work–precision diagram, computed in the background of the frames:
//! one run of [`casimir_core::precision`] per frame (a few milliseconds each at
//! the app's `t_end`), so the view fills in while the simulation keeps running,
//! natively and in the single-threaded page alike. A change of setting starts
//! the diagram over.

use casimir_core::precision::{Point, measure, methods, reference, reference_is_exact};
use casimir_core::{Method, Setting, Vector};

/// The end time of the app's diagram (the CLI's default is 200; 50 keeps each
/// run inside a frame's budget in the browser too).
pub const APP_T_END: f64 = 50.0;

/// The diagram being computed for one setting.
#[derive(Clone, Debug, Default)]
pub struct PrecisionJob {
    /// Whether the view is open (and so computing).
    pub open: bool,
    setting: Option<Setting>,
    reference: Option<Vector<3>>,
    pending: Vec<Method>,
    /// The points computed so far.
    pub points: Vec<Point>,
    /// Why the reference or a run failed, if one did.
    pub error: Option<String>,
    total: usize,
}

impl PrecisionJob {
    /// Advances the job by one run for `setting` (restarting it if the
    /// setting changed). Does nothing while the view is closed.
    pub fn step(&mut self, setting: &Setting) {
        if !self.open {
            return;
        }
        if self.setting != Some(*setting) {
            let mut pending = methods();
            pending.reverse();
            *self = Self {
                open: true,
                setting: Some(*setting),
                total: pending.len(),
                pending,
                ..Self::default()
            };
        }
        let Ok(body) = setting.body() else {
            self.error = Some("the setting is not valid".to_owned());
            return;
        };
        let reference = match self.reference {
            Some(r) => r,
            None => match reference(&body, &setting.x0, APP_T_END) {
                Ok(r) => *self.reference.insert(r),
                Err(e) => {
                    self.error = Some(format!("reference: {e}"));
                    self.pending.clear();
                    return;
                }
            },
        };
        if let Some(method) = self.pending.pop() {
            match measure(&body, &setting.x0, APP_T_END, method, &reference) {
                Ok(p) => self.points.push(p),
                Err(e) => self.error = Some(format!("{}: {e}", method.name())),
            }
        }
    }

    /// `(done, total)` runs.
    #[must_use]
    pub fn progress(&self) -> (usize, usize) {
        (self.total - self.pending.len(), self.total)
    }

    /// What the error is measured against, for the title.
    #[must_use]
    pub fn reference_name(&self) -> &'static str {
        match self.setting.as_ref().and_then(|s| s.body().ok()) {
            Some(b) if reference_is_exact(&b) => "the exact solution",
            _ => "DOP853 at rtol 1e-14",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fills_in_one_run_per_step_and_restarts_on_a_new_setting() {
        let mut job = PrecisionJob::default();
        job.step(&Setting::paper());
        assert!(job.points.is_empty(), "closed: no work");
        job.open = true;
        for _ in 0..3 {
            job.step(&Setting::paper());
        }
        assert_eq!(job.points.len(), 3);
        assert_eq!(job.progress(), (3, methods().len()));
        let mut other = Setting::paper();
        other.gain = 2.0;
        job.step(&other);
        assert_eq!(job.points.len(), 1, "started over");
    }
}
