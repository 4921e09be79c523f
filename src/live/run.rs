//! A live run: the simulation plus what the viewer remembers of it.
//!
//! [`Run`] owns a [`casimir_core::Simulation`], the trail of past states drawn
//! as the trajectory, and the series plotted in the panel. Both are bounded:
//! when the trail is full its older half is thinned by two (recent detail is
//! kept, old history gets sparser), and when the plot series are full they are
//! all thinned by two and the sampling interval doubles. So a run can go on for
//! hours in constant memory. A failed step pauses the run with its message and
//! keeps the last good state. The core never reads a clock: the caller passes
//! how much simulated time to advance.

use casimir_core::analysis::{LinearRate, fit_exponential_rate, linear_rate};
use casimir_core::vector::{norm, sub};
use std::sync::Arc;

use casimir_core::custom::{CustomSystem, Stability, SystemSpec};
use casimir_core::{Prediction, Setting, Simulation, StepError};

/// The most steps taken in one call to [`Run::advance`], so a frame never freezes.
pub const MAX_STEPS_PER_ADVANCE: usize = 20_000;
/// The most right-hand-side evaluations spent in one call to [`Run::advance`]:
/// an implicit step costs ten or more, so a step count alone would let a
/// `gauss4` frame take ten times as long as an `rk4` one.
pub const MAX_RHS_PER_ADVANCE: u64 = 120_000;
/// Steps per chunk between two looks at the work done.
const CHUNK: usize = 250;

/// A bounded, decimating record of `(t, x)`.
#[derive(Clone, Debug)]
pub struct Trail {
    capacity: usize,
    /// Times.
    pub t: Vec<f64>,
    /// States.
    pub x: Vec<[f64; 3]>,
}

impl Trail {
    /// An empty trail holding at most `capacity` (≥ 16) points.
    #[must_use]
    pub fn new(capacity: usize) -> Self {
        let capacity = capacity.max(16);
        Self {
            capacity,
            t: Vec::with_capacity(capacity),
            x: Vec::with_capacity(capacity),
        }
    }

    /// Appends a point, thinning the older half first if full.
    pub fn push(&mut self, t: f64, x: [f64; 3]) {
        if self.t.len() >= self.capacity {
            let half = self.t.len() / 2;
            let mut keep = 0;
            for i in (0..half).step_by(2) {
                self.t[keep] = self.t[i];
                self.x[keep] = self.x[i];
                keep += 1;
            }
            for i in half..self.t.len() {
                self.t[keep] = self.t[i];
                self.x[keep] = self.x[i];
                keep += 1;
            }
            self.t.truncate(keep);
            self.x.truncate(keep);
        }
        self.t.push(t);
        self.x.push(x);
    }

    /// Number of points.
    #[must_use]
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no points.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The capacity.
    #[must_use]
    pub fn capacity(&self) -> usize {
        self.capacity
    }
}

/// The plotted series, sampled every `interval` of simulated time.
#[derive(Clone, Debug, Default)]
pub struct History {
    /// Times.
    pub t: Vec<f64>,
    /// The case's Casimir `C`.
    pub c: Vec<f64>,
    /// The Lyapunov function `L`.
    pub l: Vec<f64>,
    /// `|H − H₀|/H₀`.
    pub drift: Vec<f64>,
    /// `x₁, x₂, x₃`.
    pub x: Vec<[f64; 3]>,
    /// Distance to the predicted limit point (NaN where there is none).
    pub distance: Vec<f64>,
    interval: f64,
    next: f64,
}

const HISTORY_CAPACITY: usize = 4096;

impl History {
    fn new() -> Self {
        Self {
            interval: 0.05,
            ..Self::default()
        }
    }

    /// Records the state `x` at time `t` if the sampling interval has passed.
    fn record(&mut self, t: f64, x: &[f64; 3], sim: &Simulation, limit: Option<[f64; 3]>) {
        if t < self.next {
            return;
        }
        let h0 = sim.initial_energy();
        if self.t.len() >= HISTORY_CAPACITY {
            thin(&mut self.t);
            thin(&mut self.c);
            thin(&mut self.l);
            thin(&mut self.drift);
            thin(&mut self.x);
            thin(&mut self.distance);
            self.interval *= 2.0;
        }
        let sample = sim.observe(t, &casimir_core::attitude::join(x, &[1.0, 0.0, 0.0, 0.0]));
        let drift = (sample.h - h0).abs();
        self.t.push(t);
        self.c.push(sample.c);
        self.l.push(match sim.custom_system() {
            Some(system) => limit.map_or(f64::NAN, |e| typed_lyapunov(system, x, &e)),
            None => sample.l,
        });
        self.drift.push(if h0.abs() > 0.0 {
            drift / h0.abs()
        } else {
            drift
        });
        self.x.push(*x);
        self.distance
            .push(limit.map_or(f64::NAN, |p| norm(&sub(x, &p))));
        self.next = t + self.interval;
    }
}

/// A typed system's Lyapunov function against the equilibrium `e`:
/// `L = ψ(H, C)(x) − ψ(H, C)(e)` with `ψ = H + C`, the function whose second
/// variation Theorem 3.4's test reads (on the level `H` is constant, so
/// `L = C(x) − C(e)`, which the dissipation drives down to 0).
#[must_use]
pub fn typed_lyapunov(system: &CustomSystem, x: &[f64; 3], e: &[f64; 3]) -> f64 {
    let psi = |p: &[f64; 3]| system.energy(p) + system.dissipated_casimir(p);
    psi(x) - psi(e)
}

/// The viewer's message for a failed step: what happened and what to do.
fn paused_message(e: &StepError, t: f64) -> String {
    format!("{e}. The run is paused at t = {t:.3}; change the setting or reset.")
}

fn thin<T: Copy>(v: &mut Vec<T>) {
    let kept: Vec<T> = v.iter().copied().step_by(2).collect();
    *v = kept;
}

/// A simulation with its trail, plots and error state.
#[derive(Clone, Debug)]
pub struct Run {
    sim: Simulation,
    /// The custom system's formulas, for a run that is not the rigid body.
    spec: Option<SystemSpec>,
    /// A typed system's asymptotically stable equilibria on the run's energy
    /// level (Theorem 3.4's verdict): what its `L` and `|x − x_e|` are
    /// measured against. Empty for the rigid body.
    stable: Vec<[f64; 3]>,
    /// The trajectory drawn in the momentum view.
    pub trail: Trail,
    /// The plotted series.
    pub history: History,
    /// Why the run stopped, if a step failed.
    pub error: Option<String>,
    /// Whether the last advance hit [`MAX_STEPS_PER_ADVANCE`] before its end time
    /// (the integrator cannot keep up with the requested time scale).
    pub lagging: bool,
    /// Simulated time gained by the last [`Run::advance`] (with
    /// [`Run::lagging`], what a frame's work budget reaches at this step size).
    pub last_progress: f64,
}

impl Run {
    /// Starts a run with a trail of at most `trail_capacity` points.
    ///
    /// # Errors
    /// An invalid setting, with a message a person can act on.
    pub fn new(setting: Setting, trail_capacity: usize) -> Result<Self, String> {
        let sim = Simulation::new(setting).map_err(|e| e.to_string())?;
        Ok(Self::start(sim, trail_capacity))
    }

    /// Starts a run of a custom system (its gain is `setting.gain`), or of
    /// the rigid body when `spec` is `None`.
    ///
    /// # Errors
    /// A formula that does not compile or an invalid start, with a message.
    pub fn with_system(
        setting: Setting,
        spec: Option<&SystemSpec>,
        trail_capacity: usize,
    ) -> Result<Self, String> {
        let Some(spec) = spec else {
            return Self::new(setting, trail_capacity);
        };
        let system = spec.compile(setting.gain).map_err(|e| e.to_string())?;
        let h = system.energy(&setting.x0);
        let radius = casimir_core::custom::view_radius(&setting.x0);
        let stable = system
            .equilibria(h, radius)
            .into_iter()
            .filter(|e| e.stability == Stability::Asymptotic)
            .map(|e| e.x)
            .collect();
        let sim = Simulation::custom(setting, Arc::new(system)).map_err(|e| e.to_string())?;
        Ok(Self::start_with(
            sim,
            trail_capacity,
            Some(spec.clone()),
            stable,
        ))
    }

    /// The paper's run ([`Simulation::paper`]), which cannot fail.
    #[must_use]
    pub fn paper(trail_capacity: usize) -> Self {
        Self::start(Simulation::paper(), trail_capacity)
    }

    /// The custom system's formulas, or `None` for the rigid body.
    #[must_use]
    pub fn spec(&self) -> Option<&SystemSpec> {
        self.spec.as_ref()
    }

    /// Restarts the same run from `t = 0`.
    #[must_use]
    pub fn restarted(&self) -> Self {
        let mut sim = self.sim.clone();
        sim.reset();
        Self::start_with(
            sim,
            self.trail.capacity(),
            self.spec.clone(),
            self.stable.clone(),
        )
    }

    fn start(sim: Simulation, trail_capacity: usize) -> Self {
        Self::start_with(sim, trail_capacity, None, Vec::new())
    }

    fn start_with(
        sim: Simulation,
        trail_capacity: usize,
        spec: Option<SystemSpec>,
        stable: Vec<[f64; 3]>,
    ) -> Self {
        let mut run = Self {
            sim,
            spec,
            stable,
            trail: Trail::new(trail_capacity),
            history: History::new(),
            error: None,
            lagging: false,
            last_progress: 0.0,
        };
        run.trail.push(0.0, run.sim.momentum());
        let limit = run.limit();
        let x = run.sim.momentum();
        run.history.record(0.0, &x, &run.sim, limit);
        run
    }

    /// The simulation.
    #[must_use]
    pub fn sim(&self) -> &Simulation {
        &self.sim
    }

    /// The setting.
    #[must_use]
    pub fn setting(&self) -> &Setting {
        self.sim.setting()
    }

    /// Advances by `dt` of simulated time (at most [`MAX_STEPS_PER_ADVANCE`] steps
    /// and about [`MAX_RHS_PER_ADVANCE`] evaluations).
    /// Does nothing once a step has failed.
    pub fn advance(&mut self, dt: f64) {
        if self.error.is_some() || dt <= 0.0 {
            return;
        }
        let t_start = self.sim.time();
        let t_end = t_start + dt;
        let work0 = self.sim.work().rhs_evals;
        let mut result = Ok(false);
        for _ in 0..MAX_STEPS_PER_ADVANCE / CHUNK {
            result = self.advance_recorded(t_end, CHUNK as u64, u64::MAX);
            if !matches!(result, Ok(false))
                || self.sim.work().rhs_evals - work0 >= MAX_RHS_PER_ADVANCE
            {
                break;
            }
        }
        self.last_progress = self.sim.time() - t_start;
        match result {
            Ok(reached) => self.lagging = !reached,
            Err(e) => self.error = Some(paused_message(&e, self.sim.time())),
        }
    }

    /// Advances to `t_end` in one go with a budget of `max_steps` steps (for
    /// screenshots and tests, which need the state at `t_end` or a reason why
    /// not). The trail and plots are recorded as in [`Run::advance`].
    ///
    /// # Errors
    /// The failed step, the spent budget or the collapsed step size; the run
    /// keeps the last good state.
    pub fn advance_to(&mut self, t_end: f64, max_steps: u64) -> Result<(), StepError> {
        self.advance_recorded(t_end, max_steps, max_steps)
            .map(|_| ())
    }

    /// At most `max_steps` steps towards `t_end` within `budget` (see
    /// [`Simulation::advance_with`]), each recorded in the trail and the
    /// plots; whether `t_end` was reached.
    fn advance_recorded(
        &mut self,
        t_end: f64,
        max_steps: u64,
        budget: u64,
    ) -> Result<bool, StepError> {
        let limit = self.limit();
        let Self {
            sim,
            trail,
            history,
            ..
        } = self;
        let mut steps: Vec<(f64, [f64; 3])> = Vec::new();
        let result = sim.advance_with(t_end, max_steps, budget, |t, x| steps.push((t, *x)));
        for (t, x) in &steps {
            trail.push(*t, *x);
            history.record(*t, x, sim, limit);
        }
        result
    }

    /// Takes exactly one integrator step (at most `h_max`).
    pub fn step_once(&mut self, h_max: f64) {
        if self.error.is_some() {
            return;
        }
        match self.sim.step(h_max) {
            Ok(()) => {
                let (t, x) = (self.sim.time(), self.sim.momentum());
                self.trail.push(t, x);
                let limit = self.limit();
                self.history.record(t, &x, &self.sim, limit);
            }
            Err(e) => self.error = Some(paused_message(&e, self.sim.time())),
        }
    }

    /// The limit predicted from the initial state (Corollary 3.5), sharpened by
    /// the current state once it has crossed the separatrix.
    #[must_use]
    pub fn prediction(&self) -> Prediction {
        match self.sim.prediction() {
            p @ (Prediction::Equilibrium { .. } | Prediction::NotRigidBody) => p,
            _ => self.sim.body().predicted_limit(&self.setting().x0),
        }
    }

    /// The linearised rate at the predicted limit.
    #[must_use]
    pub fn predicted_rate(&self) -> Option<LinearRate> {
        if self.spec.is_some() {
            return None;
        }
        let point = self.prediction().point()?;
        linear_rate(self.sim.body(), &point)
    }

    /// Distance of the current state to the predicted limit.
    #[must_use]
    pub fn distance_to_limit(&self) -> Option<f64> {
        let point = self.limit()?;
        Some(norm(&sub(&self.sim.momentum(), &point)))
    }

    /// The point the run is measured against: the rigid body's predicted
    /// limit (Corollary 3.5) or, for a typed system, the asymptotically
    /// stable equilibrium of its level nearest the current state (the one it
    /// approaches); `None` where there is none.
    #[must_use]
    pub fn limit(&self) -> Option<[f64; 3]> {
        if self.spec.is_none() {
            return self.prediction().point();
        }
        let x = self.sim.momentum();
        self.stable
            .iter()
            .min_by(|a, b| norm(&sub(&x, a)).total_cmp(&norm(&sub(&x, b))))
            .copied()
    }

    /// The typed system's stable equilibria on the level (empty for the
    /// rigid body).
    #[must_use]
    pub fn stable_equilibria(&self) -> &[[f64; 3]] {
        &self.stable
    }

    /// The Lyapunov function at the current state: the case's `L` for the
    /// rigid body; for a typed system [`typed_lyapunov`] against
    /// [`Run::limit`], `None` where the level holds no stable equilibrium.
    #[must_use]
    pub fn lyapunov(&self) -> Option<f64> {
        match self.sim.custom_system() {
            None => Some(self.sim.sample().l),
            Some(system) => {
                let e = self.limit()?;
                Some(typed_lyapunov(system, &self.sim.momentum(), &e))
            }
        }
    }

    /// The exponential rate fitted to the recorded distances in the linear regime
    /// (between 1e-10 and 1e-2 of the limit's length).
    #[must_use]
    pub fn fitted_rate(&self) -> Option<f64> {
        let scale = norm(&self.prediction().point()?);
        let samples = self
            .history
            .t
            .iter()
            .zip(&self.history.distance)
            .filter(|(_, d)| (1e-10 * scale..=1e-2 * scale).contains(*d))
            .map(|(t, d)| (*t, *d));
        fit_exponential_rate(samples)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every preset's run (each has an asymptotically stable equilibrium on
    /// its level) reports a finite `L` and `|x − x_e|`, now and in every
    /// plotted sample, and `L ≥ 0`; Maxwell–Bloch from the gallery's start
    /// is measured against (0, 0, −0.275), the equilibrium it approaches.
    /// (Before, a typed system's `L` was NaN and its distance empty.)
    #[test]
    fn typed_systems_measure_l_and_the_distance_against_their_stable_equilibrium() {
        for preset in &casimir_core::custom::PRESETS {
            let setting = Setting {
                x0: preset.x0,
                ..Setting::paper()
            };
            let mut run = Run::with_system(setting, Some(&preset.spec()), 1000).unwrap();
            assert!(!run.stable_equilibria().is_empty(), "{}", preset.key);
            run.advance_to(30.0, 5_000_000).unwrap();
            let h = &run.history;
            assert!(h.l.len() > 100, "{}", preset.key);
            for (name, series) in [("L", &h.l), ("distance", &h.distance)] {
                let bad = series.iter().filter(|v| !v.is_finite()).count();
                assert_eq!(bad, 0, "{}: {bad} non-finite {name} samples", preset.key);
            }
            // C falls along the flow and H stays, so against the equilibrium
            // being approached L stays >= 0 (the nearest one may change on
            // the way, and L with it).
            let l = run.lyapunov().unwrap();
            assert!(l.is_finite() && l >= -1e-9, "{}: L = {l}", preset.key);
            assert!(
                run.distance_to_limit().is_some_and(f64::is_finite),
                "{}",
                preset.key
            );
        }
        let mb = casimir_core::custom::PRESETS
            .iter()
            .find(|p| p.key == "maxwell-bloch")
            .unwrap();
        let setting = Setting {
            x0: [0.5, 0.6, -0.4],
            ..Setting::paper()
        };
        let mut run = Run::with_system(setting, Some(&mb.spec()), 1000).unwrap();
        run.advance_to(60.0, 5_000_000).unwrap();
        let e = run.limit().unwrap();
        assert!(norm(&sub(&e, &[0.0, 0.0, -0.275])) < 1e-6, "{e:?}");
        assert!(run.distance_to_limit().unwrap() < 0.05);
    }

    /// The rigid body keeps its own `L` (the case's Lyapunov function).
    #[test]
    fn the_rigid_body_keeps_its_case_lyapunov_function() {
        let run = Run::paper(100);
        assert_eq!(run.lyapunov(), Some(run.sim().sample().l));
        assert!(run.stable_equilibria().is_empty());
    }

    #[test]
    fn trail_stays_bounded_and_keeps_both_ends() {
        let mut trail = Trail::new(1000);
        for i in 0..1_000_000 {
            trail.push(f64::from(i), [0.0; 3]);
        }
        assert!(trail.len() <= 1000);
        assert_eq!(trail.t[0], 0.0, "the oldest point survives thinning");
        assert_eq!(trail.t[trail.len() - 1], 999_999.0);
        assert!(trail.t.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn long_run_has_bounded_history() {
        let mut run = Run::new(Setting::paper(), 2_000).unwrap();
        for _ in 0..3000 {
            run.advance(1.0);
        }
        assert!(run.error.is_none());
        assert!(run.trail.len() <= 2_000);
        assert!(run.history.t.len() <= HISTORY_CAPACITY);
        assert!(run.sim().time() >= 2999.0);
        // Converged: the fitted rate agrees with the linearised one.
        let predicted = run.predicted_rate().unwrap().sigma;
        let fitted = run.fitted_rate().unwrap();
        assert!(
            ((fitted - predicted) / predicted).abs() < 0.05,
            "{fitted} vs {predicted}"
        );
    }

    #[test]
    fn tiny_steps_report_lagging() {
        let mut setting = Setting::paper();
        setting.method = casimir_core::Method::Rk4 { dt: 1e-6 };
        let mut run = Run::new(setting, 100).unwrap();
        run.advance(1.0);
        assert!(run.lagging);
        assert!(run.sim().time() < 1.0);
    }
}
