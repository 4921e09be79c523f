//! One rigid-body run: a validated setting, its integrator, and the live state.
//!
//! This is what every front door (the CLI, the viewer, the web page) drives. The
//! caller passes simulated time; the core never reads a clock. The state is
//! `(x, q)` in ℝ⁷ ([`crate::WithAttitude`]). A failed step leaves the state at
//! the last good value and returns the error, so the caller can show it and
//! pause.

use crate::base::error::{ParameterError, StepError};
use crate::base::vector::{Vector, is_finite};
use crate::dissipation::system::{PaperParts, VectorField};
use crate::integrators::trajectory::{ENERGY_DRIFT_BOUND, EnergyWatch, Guard, advance_guarded};
use crate::integrators::{AnyIntegrator, Integrator, Method, Work};
use crate::runs::attitude::{InSevenState, WithAttitude, join, split};
use crate::systems::case::Case;
use crate::systems::custom::CustomSystem;
use crate::systems::rigid_body::{Prediction, RigidBody};
use std::sync::Arc;

pub use crate::base::paper::{PAPER_INERTIA, PAPER_X0};

/// Everything that defines a run.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Setting {
    /// Moments of inertia `(I₁, I₂, I₃)`.
    pub inertia: [f64; 3],
    /// Dissipation case.
    pub case: Case,
    /// Dissipation gain `k`.
    pub gain: f64,
    /// Initial body angular momentum.
    pub x0: Vector<3>,
    /// Integrator and its settings.
    pub method: Method,
}

impl Setting {
    /// The paper's simulation setting (§4, Figure 1): Case I, `I = (4, 1.5, 1)`,
    /// `x₀ = (−0.1, 0.2, 0.175)`, `k = 1`, Dormand–Prince at `rtol = 1e-12`.
    #[must_use]
    pub fn paper() -> Self {
        Self {
            inertia: PAPER_INERTIA,
            case: Case::I,
            gain: 1.0,
            x0: PAPER_X0,
            method: Method::default(),
        }
    }

    /// Validates the setting and builds its rigid body.
    ///
    /// # Errors
    /// The first parameter that cannot be used.
    pub fn body(&self) -> Result<RigidBody, ParameterError> {
        if !is_finite(&self.x0) {
            return Err(ParameterError::State(self.x0.to_vec()));
        }
        self.method.validate()?;
        let body = RigidBody::new(self.inertia, self.case, self.gain)?;
        if self.method == Method::Exact
            && (self.case.is_dissipative()
                || crate::systems::exact::FreeBody::new(self.inertia, &self.x0).is_err())
        {
            return Err(ParameterError::ExactNeedsFreeBody);
        }
        // Every quantity derived from x₀ must be finite too, or the run would
        // print NaN/inf as data from its first row.
        let x = &self.x0;
        let h = body.energy(x);
        let velocity = body.eval(x);
        let derived = [
            ("H", h),
            ("C0", RigidBody::standard_casimir(x)),
            ("C", body.case_casimir(x)),
            ("L", body.lyapunov(x, h)),
            ("dx/dt", velocity.iter().map(|v| v.abs()).sum()),
        ];
        if let Some(&(quantity, value)) = derived.iter().find(|(_, v)| !v.is_finite()) {
            return Err(ParameterError::StateRange { quantity, value });
        }
        Ok(body)
    }
}

impl Default for Setting {
    fn default() -> Self {
        Self::paper()
    }
}

/// The observables of one state, as printed by `casimir simulate`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Sample {
    /// Time.
    pub t: f64,
    /// Body angular momentum.
    pub x: Vector<3>,
    /// Energy `H`.
    pub h: f64,
    /// Standard Casimir `C₀`.
    pub c0: f64,
    /// The case's Casimir `C`.
    pub c: f64,
    /// The case's Lyapunov function `L`.
    pub l: f64,
    /// Attitude quaternion `(w, x, y, z)`.
    pub q: [f64; 4],
}

/// A custom system integrated in the 7-state of a run: its momentum-like state
/// `x` moves, the attitude part stays at the identity (attitude belongs to the
/// rigid body).
struct Frozen<'a>(&'a CustomSystem);

impl VectorField<7> for Frozen<'_> {
    fn eval(&self, state: &Vector<7>) -> Vector<7> {
        let dx = self.0.eval(&split(state).0);
        [dx[0], dx[1], dx[2], 0.0, 0.0, 0.0, 0.0]
    }

    fn paper_parts(&self) -> Option<&dyn PaperParts<7>> {
        Some(self)
    }
}

impl InSevenState for Frozen<'_> {
    fn inner(&self) -> &dyn PaperParts<3> {
        self.0
    }
    fn carried_attitude(&self) -> usize {
        0
    }
}

/// A run in progress.
#[derive(Clone, Debug)]
pub struct Simulation {
    setting: Setting,
    body: RigidBody,
    /// `Some` for a custom system: then `body` is unused, and `setting` only
    /// lends its `x0`, `gain` and `method`.
    custom: Option<Arc<CustomSystem>>,
    integrator: AnyIntegrator<7>,
    t: f64,
    state: Vector<7>,
    h0: f64,
}

impl Simulation {
    /// Starts a run at `t = 0` with identity attitude.
    ///
    /// # Errors
    /// An invalid setting.
    pub fn new(setting: Setting) -> Result<Self, ParameterError> {
        Ok(Self::with_body(setting, setting.body()?))
    }

    /// The paper's run ([`Setting::paper`]), which cannot fail.
    #[must_use]
    pub fn paper() -> Self {
        Self::with_body(Setting::paper(), RigidBody::paper())
    }

    /// Starts a run of a custom system from `setting.x0` with `setting.method`
    /// (the setting's inertia, case and gain are not used: the gain is the
    /// system's).
    ///
    /// # Errors
    /// A non-finite start, an invalid method, the exact flow (which exists only
    /// for the free rigid body), or a start where `H`, `K`, `C` or the field is
    /// not finite.
    pub fn custom(setting: Setting, system: Arc<CustomSystem>) -> Result<Self, ParameterError> {
        if !is_finite(&setting.x0) {
            return Err(ParameterError::State(setting.x0.to_vec()));
        }
        setting.method.validate()?;
        if setting.method == Method::Exact {
            return Err(ParameterError::ExactNeedsFreeBody);
        }
        let x = &setting.x0;
        let velocity = system.eval(x);
        let derived = [
            ("H", system.energy(x)),
            ("K", system.poisson_casimir(x)),
            ("C", system.dissipated_casimir(x)),
            ("dx/dt", velocity.iter().map(|v| v.abs()).sum()),
        ];
        if let Some(&(quantity, value)) = derived.iter().find(|(_, v)| !v.is_finite()) {
            return Err(ParameterError::SystemStateRange { quantity, value });
        }
        let mut sim = Self::with_body(setting, RigidBody::paper());
        sim.h0 = system.energy(x);
        sim.custom = Some(system);
        Ok(sim)
    }

    /// The custom system this run integrates, if it is not the rigid body.
    #[must_use]
    pub fn custom_system(&self) -> Option<&Arc<CustomSystem>> {
        self.custom.as_ref()
    }

    /// `H(x)` of the system this run integrates.
    #[must_use]
    pub fn energy_of(&self, x: &Vector<3>) -> f64 {
        match &self.custom {
            Some(c) => c.energy(x),
            None => self.body.energy(x),
        }
    }

    fn with_body(setting: Setting, body: RigidBody) -> Self {
        Self {
            setting,
            body,
            custom: None,
            integrator: setting.method.build(),
            t: 0.0,
            state: join(&setting.x0, &[1.0, 0.0, 0.0, 0.0]),
            h0: body.energy(&setting.x0),
        }
    }

    /// Restarts from the initial state.
    pub fn reset(&mut self) {
        *self = Self {
            integrator: self.setting.method.build(),
            t: 0.0,
            state: join(&self.setting.x0, &[1.0, 0.0, 0.0, 0.0]),
            ..self.clone()
        };
    }

    /// Advances towards `t_end`, taking at most `max_steps` steps, and calls
    /// `on_step(t, x)` after each. Returns `Ok(true)` when `t_end` was reached.
    ///
    /// # Errors
    /// The failing step; the state stays at the last good step.
    pub fn advance(
        &mut self,
        t_end: f64,
        max_steps: usize,
        on_step: impl FnMut(f64, &Vector<3>),
    ) -> Result<bool, StepError> {
        self.advance_with(t_end, max_steps as u64, u64::MAX, on_step)
    }

    /// [`Simulation::advance`] (at most `max_steps` steps in this call) with a
    /// total budget: `budget` below `u64::MAX` also stops the run, with an
    /// error, when the budget is spent or the step size collapses.
    ///
    /// # Errors
    /// The failing step or the guard's verdict; the state stays at the last good
    /// step.
    pub fn advance_with(
        &mut self,
        t_end: f64,
        max_steps: u64,
        budget: u64,
        mut on_step: impl FnMut(f64, &Vector<3>),
    ) -> Result<bool, StepError> {
        let (body, custom) = (self.body, self.custom.clone());
        let energy = |s: &Vector<7>| {
            let x = split(s).0;
            custom
                .as_ref()
                .map_or_else(|| body.energy(&x), |c| c.energy(&x))
        };
        let mut watched = Guard::new(budget).with_energy(EnergyWatch {
            energy: &energy,
            h0: self.h0,
            bound: ENERGY_DRIFT_BOUND,
        });
        let (integrator, t, state) = (&mut self.integrator, &mut self.t, &mut self.state);
        let on_step = |t: f64, s: &Vector<7>| on_step(t, &split(s).0);
        match &custom {
            Some(system) => advance_guarded(
                &Frozen(system),
                integrator,
                t,
                state,
                t_end,
                max_steps,
                &mut watched,
                on_step,
            ),
            None => advance_guarded(
                &WithAttitude(&body),
                integrator,
                t,
                state,
                t_end,
                max_steps,
                &mut watched,
                on_step,
            ),
        }
    }

    /// Takes exactly one step of the integrator (at most `h_max`).
    ///
    /// # Errors
    /// The failing step; the state is unchanged.
    pub fn step(&mut self, h_max: f64) -> Result<(), StepError> {
        self.advance(self.t + h_max, 1, |_, _| {}).map(|_| ())
    }

    /// The setting of this run.
    #[must_use]
    pub fn setting(&self) -> &Setting {
        &self.setting
    }

    /// The rigid body.
    #[must_use]
    pub fn body(&self) -> &RigidBody {
        &self.body
    }

    /// Current time.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Current body angular momentum `x`.
    #[must_use]
    pub fn momentum(&self) -> Vector<3> {
        split(&self.state).0
    }

    /// Current attitude quaternion `(w, x, y, z)`.
    #[must_use]
    pub fn attitude(&self) -> [f64; 4] {
        split(&self.state).1
    }

    /// The full 7-state `(x, q)`.
    #[must_use]
    pub fn state(&self) -> Vector<7> {
        self.state
    }

    /// The energy at `t = 0`.
    #[must_use]
    pub fn initial_energy(&self) -> f64 {
        self.h0
    }

    /// `|H − H₀| / H₀` (or the absolute drift when `H₀ = 0`).
    #[must_use]
    pub fn energy_drift(&self) -> f64 {
        let drift = (self.energy_of(&self.momentum()) - self.h0).abs();
        if self.h0 > 0.0 {
            drift / self.h0
        } else {
            drift
        }
    }

    /// Work done by the integrator.
    #[must_use]
    pub fn work(&self) -> Work {
        self.integrator.work()
    }

    /// The observables now.
    #[must_use]
    pub fn sample(&self) -> Sample {
        self.observe(self.t, &self.state)
    }

    /// The observables of a 7-state of this run at time `t`. For a custom
    /// system `c0` holds `K`, `c` holds `C = φ(K)` and `l` is NaN (no
    /// Lyapunov function is known without a chosen equilibrium).
    #[must_use]
    pub fn observe(&self, t: f64, state: &Vector<7>) -> Sample {
        let Some(system) = &self.custom else {
            return observe(&self.body, self.h0, t, state);
        };
        let (x, q) = split(state);
        Sample {
            t,
            x,
            h: system.energy(&x),
            c0: system.poisson_casimir(&x),
            c: system.dissipated_casimir(&x),
            l: f64::NAN,
            q,
        }
    }

    /// The paper's predicted limit for the current state (it sharpens from
    /// [`Prediction::EitherEnd`] once the separatrix is crossed).
    #[must_use]
    pub fn prediction(&self) -> Prediction {
        if self.custom.is_some() {
            return Prediction::NotRigidBody;
        }
        self.body.predicted_limit(&self.momentum())
    }
}

/// The observables of a 7-state of `body`, with `L` referred to the level `h0`.
#[must_use]
pub fn observe(body: &RigidBody, h0: f64, t: f64, state: &Vector<7>) -> Sample {
    let (x, q) = split(state);
    Sample {
        t,
        x,
        h: body.energy(&x),
        c0: RigidBody::standard_casimir(&x),
        c: body.case_casimir(&x),
        l: body.lyapunov(&x, h0),
        q,
    }
}
