//! The app's work–precision diagram, computed in the background of the frames:
//! one run of [`casimir_core::precision`] per frame (a few milliseconds each at
//! the app's `t_end`), so the view fills in while the simulation keeps running,
//! natively and in the single-threaded page alike. A change of setting (or
//! of the typed system, whose field is then measured against DOP853 at rtol
//! 1e-14) starts the diagram over.

use std::sync::Arc;

use casimir_core::custom::CustomSystem;
use casimir_core::precision::{
    Point, measure, measure_of, methods, reference, reference_is_exact, reference_of,
};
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
    /// The typed system measured, if it is one.
    system: Option<Arc<CustomSystem>>,
    reference: Option<Vector<3>>,
    pending: Vec<Method>,
    /// The points computed so far.
    pub points: Vec<Point>,
    /// Why the reference or a run failed, if one did.
    pub error: Option<String>,
    total: usize,
}

impl PrecisionJob {
    /// Advances the job by one run for `setting` and, if the run is one,
    /// the typed `system` (restarting it if either changed). Does nothing
    /// while the view is closed.
    pub fn step(&mut self, setting: &Setting, system: Option<&Arc<CustomSystem>>) {
        if !self.open {
            return;
        }
        let same_system = match (&self.system, system) {
            (None, None) => true,
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            _ => false,
        };
        if self.setting != Some(*setting) || !same_system {
            let mut pending = methods();
            pending.reverse();
            *self = Self {
                open: true,
                setting: Some(*setting),
                system: system.cloned(),
                total: pending.len(),
                pending,
                ..Self::default()
            };
        }
        let Ok(body) = setting.body() else {
            self.error = Some("the setting is not valid".to_owned());
            return;
        };
        let typed = self.system.clone();
        let reference = match self.reference {
            Some(r) => r,
            None => match match &typed {
                Some(f) => reference_of(&**f, &setting.x0, APP_T_END),
                None => reference(&body, &setting.x0, APP_T_END),
            } {
                Ok(r) => *self.reference.insert(r),
                Err(e) => {
                    self.error = Some(format!("reference: {e}"));
                    self.pending.clear();
                    return;
                }
            },
        };
        if let Some(method) = self.pending.pop() {
            let point = match &typed {
                Some(f) => measure_of(
                    &**f,
                    |x| f.energy(x),
                    &setting.x0,
                    APP_T_END,
                    method,
                    &reference,
                ),
                None => measure(&body, &setting.x0, APP_T_END, method, &reference),
            };
            match point {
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
            Some(b) if self.system.is_none() && reference_is_exact(&b) => "the exact solution",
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
        job.step(&Setting::paper(), None);
        assert!(job.points.is_empty(), "closed: no work");
        job.open = true;
        for _ in 0..3 {
            job.step(&Setting::paper(), None);
        }
        assert_eq!(job.points.len(), 3);
        assert_eq!(job.progress(), (3, methods().len()));
        let mut other = Setting::paper();
        other.gain = 2.0;
        job.step(&other, None);
        assert_eq!(job.points.len(), 1, "started over");
    }

    #[test]
    fn a_typed_system_is_measured_on_its_own_field() {
        // The rigid body typed as formulas gives the built-in body's points;
        // a typed system that is another field does not.
        let typed = |h: &str| {
            let spec = casimir_core::custom::SystemSpec {
                hamiltonian: h.to_owned(),
                casimir: "(x^2 + y^2 + z^2)/2".to_owned(),
                phi: "c".to_owned(),
                parameters: vec![],
            };
            Arc::new(spec.compile(1.0).unwrap())
        };
        let points = |system: Option<&Arc<CustomSystem>>| {
            let mut job = PrecisionJob {
                open: true,
                ..PrecisionJob::default()
            };
            for _ in 0..3 {
                job.step(&Setting::paper(), system);
            }
            assert_eq!(job.points.len(), 3, "{:?}", job.error);
            job.points
        };
        let built = points(None);
        let same = points(Some(&typed("x^2/8 + y^2/3 + z^2/2")));
        let other = points(Some(&typed("x^2/8 + y^2/3 + z^2/3")));
        for ((a, b), c) in built.iter().zip(&same).zip(&other) {
            assert!((a.error - b.error).abs() <= 1e-6 * a.error, "{a:?} {b:?}");
            assert!((a.error - c.error).abs() > 1e-3 * a.error, "{a:?} {c:?}");
        }
    }
}
