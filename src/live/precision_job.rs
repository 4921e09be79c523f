//! The app's work–precision diagram, computed in the background of the frames:
//! one run of [`casimir_core::precision`] per frame (a few milliseconds each at
//! the app's `t_end`), so the view fills in while the simulation keeps running,
//! natively and in the single-threaded page alike. A change of setting (or
//! of the typed system, whose field is then measured against DOP853 at rtol
//! 1e-14) starts the diagram over. It measures the system shown, of any
//! kind ([`casimir_core::unified::precision`]): with a system on ℝⁿ loaded,
//! that system.

use casimir_core::Method;
use casimir_core::precision::Point;
use casimir_core::unified::System;
use casimir_core::unified::precision::{Reference, measure, methods, reference};

/// The end time of the app's diagram (the CLI's default is 200; 50 keeps each
/// run inside a frame's budget in the browser too).
pub const APP_T_END: f64 = 50.0;

/// The diagram being computed for one system and start.
#[derive(Clone, Debug, Default)]
pub struct PrecisionJob {
    /// Whether the view is open (and so computing).
    pub open: bool,
    /// The system measured and its start.
    key: Option<(System, Vec<f64>)>,
    reference: Option<Reference>,
    pending: Vec<Method>,
    /// The points computed so far.
    pub points: Vec<Point>,
    /// Why the reference or a run failed, if one did.
    pub error: Option<String>,
    total: usize,
}

impl PrecisionJob {
    /// Advances the job by one run of `system` from `x0` (restarting it if
    /// either changed). Does nothing while the view is closed.
    pub fn step(&mut self, system: &System, x0: &[f64]) {
        if !self.open {
            return;
        }
        if self
            .key
            .as_ref()
            .is_none_or(|(s, x)| s != system || x != x0)
        {
            let mut pending = methods();
            pending.reverse();
            *self = Self {
                open: true,
                key: Some((system.clone(), x0.to_vec())),
                total: pending.len(),
                pending,
                ..Self::default()
            };
        }
        let reference = match &self.reference {
            Some(r) => r.clone(),
            None => match reference(system, x0, APP_T_END) {
                Ok(r) => self.reference.insert(r).clone(),
                Err(e) => {
                    self.error = Some(format!("reference: {e}"));
                    self.pending.clear();
                    return;
                }
            },
        };
        if let Some(method) = self.pending.pop() {
            match measure(system, x0, APP_T_END, method, &reference) {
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

    /// The system the diagram measures, once it has started.
    #[must_use]
    pub fn measured(&self) -> Option<&System> {
        self.key.as_ref().map(|(s, _)| s)
    }

    /// What the error is measured against, for the title.
    #[must_use]
    pub fn reference_name(&self) -> &'static str {
        self.reference
            .as_ref()
            .map_or("DOP853 at rtol 1e-14", Reference::against)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use casimir_core::Setting;
    use std::sync::Arc;

    fn body(setting: &Setting) -> System {
        System::RigidBody(setting.body().expect("body"))
    }

    #[test]
    fn fills_in_one_run_per_step_and_restarts_on_a_new_setting() {
        let paper = Setting::paper();
        let mut job = PrecisionJob::default();
        job.step(&body(&paper), &paper.x0);
        assert!(job.points.is_empty(), "closed: no work");
        job.open = true;
        for _ in 0..3 {
            job.step(&body(&paper), &paper.x0);
        }
        assert_eq!(job.points.len(), 3);
        assert_eq!(job.progress(), (3, methods().len()));
        let mut other = Setting::paper();
        other.gain = 2.0;
        job.step(&body(&other), &other.x0);
        assert_eq!(job.points.len(), 1, "started over");
        job.step(&body(&other), &[0.1, 0.2, 0.3]);
        assert_eq!(job.points.len(), 1, "a new start starts over");
    }

    #[test]
    fn a_system_on_rn_is_measured_on_its_own_field() {
        // The heavy top's diagram: its points are its own (RK4 at a coarse
        // step errs more than DOP853), against DOP853, and unlike the
        // rigid body's at the same methods.
        let (top, x0) = System::preset("heavy-top", 1.0).expect("preset");
        let mut job = PrecisionJob {
            open: true,
            ..PrecisionJob::default()
        };
        // RK4 at dt = 0.4 blows up on the top by t = 50: that point is
        // missing, named in the error, and the rest go on.
        for _ in 0..4 {
            job.step(&top, &x0);
        }
        assert_eq!(job.points.len(), 3, "{:?}", job.error);
        assert!(job.error.as_deref().is_some_and(|e| e.starts_with("rk4")));
        assert_eq!(job.measured(), Some(&top));
        assert_eq!(job.reference_name(), "DOP853 at rtol 1e-14");
        let paper = Setting::paper();
        let mut rigid = PrecisionJob {
            open: true,
            ..PrecisionJob::default()
        };
        for _ in 0..4 {
            rigid.step(&body(&paper), &paper.x0);
        }
        for a in &job.points {
            let b = rigid
                .points
                .iter()
                .find(|b| b.method == a.method)
                .expect("same method");
            assert!((a.error - b.error).abs() > 1e-3 * a.error, "{a:?} {b:?}");
        }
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
            Some((spec, 1.0))
        };
        let points = |system: Option<(casimir_core::custom::SystemSpec, f64)>| {
            let paper = Setting::paper();
            let system = match system {
                None => body(&paper),
                Some((spec, gain)) => System::Typed(Arc::new(spec.compile(gain).unwrap()), spec),
            };
            let mut job = PrecisionJob {
                open: true,
                ..PrecisionJob::default()
            };
            for _ in 0..3 {
                job.step(&system, &paper.x0);
            }
            assert_eq!(job.points.len(), 3, "{:?}", job.error);
            job.points
        };
        let built = points(None);
        let same = points(typed("x^2/8 + y^2/3 + z^2/2"));
        let other = points(typed("x^2/8 + y^2/3 + z^2/3"));
        for ((a, b), c) in built.iter().zip(&same).zip(&other) {
            assert!((a.error - b.error).abs() <= 1e-6 * a.error, "{a:?} {b:?}");
            assert!((a.error - c.error).abs() > 1e-3 * a.error, "{a:?} {c:?}");
        }
    }
}
