//! One rigid-body run: a validated setting, its integrator, and the live state.
//!
//! This is what every front door (the CLI, the viewer, the web page) drives. The
//! caller passes simulated time; the core never reads a clock. The state is
//! `(x, q)` in ℝ⁷ ([`crate::WithAttitude`]). A failed step leaves the state at
//! the last good value and returns the error, so the caller can show it and
//! pause.

use crate::attitude::{WithAttitude, join, split};
use crate::case::Case;
use crate::error::{ParameterError, StepError};
use crate::integrators::{AnyIntegrator, Integrator, Method, Work};
use crate::rigid_body::{Prediction, RigidBody};
use crate::system::VectorField as _;
use crate::trajectory::{ENERGY_DRIFT_BOUND, EnergyWatch, Guard, advance_guarded};
use crate::vector::{Vector, is_finite};

/// The paper's inertias (§4, Figure 1): `I = (4, 1.5, 1)`. The one place the
/// paper's setting is written; [`Setting::paper`], [`RigidBody::paper`], the
/// checks and the front doors' defaults all read it from here.
pub const PAPER_INERTIA: [f64; 3] = [4.0, 1.5, 1.0];
/// The paper's initial state (§4, Figure 1).
pub const PAPER_X0: Vector<3> = [-0.1, 0.2, 0.175];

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
                || crate::exact::FreeBody::new(self.inertia, &self.x0).is_err())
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

/// A run in progress.
#[derive(Clone, Debug)]
pub struct Simulation {
    setting: Setting,
    body: RigidBody,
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

    fn with_body(setting: Setting, body: RigidBody) -> Self {
        Self {
            setting,
            body,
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
        let body = self.body;
        let energy = move |s: &Vector<7>| body.energy(&split(s).0);
        let mut watched = Guard::new(budget).with_energy(EnergyWatch {
            energy: &energy,
            h0: self.h0,
            bound: ENERGY_DRIFT_BOUND,
        });
        let field = WithAttitude(&self.body);
        advance_guarded(
            &field,
            &mut self.integrator,
            &mut self.t,
            &mut self.state,
            t_end,
            max_steps,
            &mut watched,
            |t, s| on_step(t, &split(s).0),
        )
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
        let drift = (self.body.energy(&self.momentum()) - self.h0).abs();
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
        observe(&self.body, self.h0, self.t, &self.state)
    }

    /// The paper's predicted limit for the current state (it sharpens from
    /// [`Prediction::EitherEnd`] once the separatrix is crossed).
    #[must_use]
    pub fn prediction(&self) -> Prediction {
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
