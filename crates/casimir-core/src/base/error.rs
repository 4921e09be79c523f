//! The core's error types, each with a message a person can act on.

use thiserror::Error;

/// A parameter of the rigid body or its dissipation that cannot be used.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ParameterError {
    /// A moment of inertia that is not a positive finite number.
    #[error("moment of inertia I{index} = {value} must be a positive finite number")]
    Inertia {
        /// 1-based axis index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A dissipation gain that is not a positive finite number.
    #[error("dissipation gain k = {0} must be a positive finite number")]
    Gain(f64),
    /// A Casimir parameter `M₀` that is not finite.
    #[error("Casimir parameter M0 = {0} must be a finite number")]
    M0(f64),
    /// A state with a non-finite component.
    #[error("state {0:?} has a non-finite component")]
    State(Vec<f64>),
    /// A case name that is not one of `free`, `I`, `I-C1`, `II`, `III`.
    #[error("unknown case '{0}': expected one of free, I, I-C1, II, III")]
    Case(String),
    /// An integrator name that is not one of [`crate::Method::NAMES`] (or `dg`).
    #[error(
        "unknown integrator '{0}': expected one of rk4, dp54, dop853, midpoint, gauss4, discrete-gradient (dg), exact"
    )]
    Integrator(String),
    /// An integrator setting (step or tolerance) that cannot be used.
    #[error("{name} = {value} must be a positive finite number")]
    Setting {
        /// The setting's name (`dt`, `rtol`, `atol`).
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The exact solution asked for where there is none.
    #[error(
        "integrator 'exact' needs case free and three distinct inertias (the closed-form solution is the free body's)"
    )]
    ExactNeedsFreeBody,
    /// A tolerance outside the range the adaptive method can honour.
    #[error("{name} = {value:e} is outside [{min:e}, {max:e}]")]
    Tolerance {
        /// `rtol` or `atol`.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The smallest accepted value.
        min: f64,
        /// The largest accepted value.
        max: f64,
    },
    /// A moment of inertia so small that `1/Iᵢ` overflows.
    #[error("moment of inertia I{index} = {value:e} is too small: 1/I{index} overflows a double")]
    InertiaRange {
        /// 1-based axis index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// An `M₀` so large that `M₀²` overflows.
    #[error("Casimir parameter M0 = {0:e} is too large: M0² overflows a double")]
    M0Range(f64),
    /// An initial state whose energy, Casimirs, Lyapunov function or velocity
    /// are not finite (the state is too large for these inertias).
    #[error(
        "the initial state gives {quantity} = {value}, which is not finite: the state is too large for these inertias"
    )]
    StateRange {
        /// Which derived quantity overflowed (`H`, `C0`, `C`, `L`, `dx/dt`).
        quantity: &'static str,
        /// Its value.
        value: f64,
    },
    /// A typed system's `H`, `K`, `C` or field not finite at the initial
    /// state (its formulas are undefined there, or overflow).
    #[error(
        "the initial state gives {quantity} = {value}, which is not finite: the system's formulas are undefined or overflow at x0; choose an x0 where they are finite"
    )]
    SystemStateRange {
        /// Which derived quantity is not finite (`H`, `K`, `C`, `dx/dt`).
        quantity: &'static str,
        /// Its value.
        value: f64,
    },
}

impl ParameterError {
    /// The setting this error is about, by its flag / URL key name:
    /// `inertia`, `gain`, `m0`, `x0`, `case`, `integrator`, `dt`, `rtol` or `atol`.
    #[must_use]
    pub fn key(&self) -> &'static str {
        match self {
            Self::Inertia { .. } | Self::InertiaRange { .. } => "inertia",
            Self::Gain(_) => "gain",
            Self::M0(_) | Self::M0Range(_) => "m0",
            Self::State(_) | Self::StateRange { .. } | Self::SystemStateRange { .. } => "x0",
            Self::Case(_) => "case",
            Self::Integrator(_) | Self::ExactNeedsFreeBody => "integrator",
            Self::Setting { name, .. } | Self::Tolerance { name, .. } => name,
        }
    }
}

/// Why a step could not be taken. The state is left unchanged.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum StepError {
    /// The step produced a non-finite value (the solution blew up or the step is far too large).
    #[error(
        "the step from t = {} produced a non-finite state; reduce the step size or check the initial state", time(*t)
    )]
    NonFinite {
        /// Time at the start of the failed step.
        t: f64,
    },
    /// The adaptive controller shrank the step below what a double can resolve.
    #[error(
        "step size underflow at t = {} (h = {h:.1e}): the problem is too stiff or the tolerance too tight", time(*t)
    )]
    StepUnderflow {
        /// Time at the start of the failed step.
        t: f64,
        /// The step size that was too small.
        h: f64,
    },
    /// The energy, which the dissipation conserves exactly, drifted past the bound:
    /// the integration is no longer accurate (usually a fixed step far too large).
    #[error(
        "the energy drifted by |H − H₀|/H₀ = {drift:.1e} (bound {bound:.0e}) by t = {}: the step is too large for this method", time(*t)
    )]
    EnergyDrift {
        /// Time at the end of the step that crossed the bound.
        t: f64,
        /// The relative energy error reached.
        drift: f64,
        /// The bound.
        bound: f64,
    },
    /// `t + h == t`: the step is below the resolution of the time variable.
    #[error("time no longer advances at t = {} (h = {h:.1e} is below the resolution of t): increase the step", time(*t))]
    Stalled {
        /// The time that does not move.
        t: f64,
        /// The step size tried.
        h: f64,
    },
    /// The step budget was spent before the end time.
    #[error("the step budget of {steps} steps was spent at t = {} before the end time {}", time(*t), time(*t_end))]
    Budget {
        /// Time reached.
        t: f64,
        /// End time asked for.
        t_end: f64,
        /// The budget.
        steps: u64,
    },
    /// The step size collapsed: at the current rate the end time needs far more
    /// steps than the budget allows (a stiff problem, e.g. a huge gain or state).
    #[error(
        "at the recent mean step h = {h:.1e} (t = {}), reaching t = {} would take about {needed:.1e} more steps, far over the budget of {steps}", time(*t), time(*t_end)
    )]
    Collapsed {
        /// Time reached.
        t: f64,
        /// End time asked for.
        t_end: f64,
        /// The recent mean step size.
        h: f64,
        /// Estimated steps still needed.
        needed: f64,
        /// The budget.
        steps: u64,
    },
    /// The exact flow was asked of a field with no closed-form solution.
    #[error("there is no closed-form solution here (t = {}): the exact flow exists for the free body with distinct inertias only", time(*t))]
    NoExactSolution {
        /// Time of the step.
        t: f64,
    },
    /// The discrete-gradient method was given a field without the paper's
    /// pieces (`H`, `C`, `Π`).
    #[error("the discrete-gradient integrator needs the system's H, C and Π, and this field (t = {}) has none: choose another integrator", time(*t))]
    NoPaperParts {
        /// Time of the step.
        t: f64,
    },
    /// The implicit stage equations did not converge.
    #[error("the implicit stage equations did not converge at t = {} with h = {h:.1e}; reduce dt", time(*t))]
    NoConvergence {
        /// Time at the start of the failed step.
        t: f64,
        /// The step size tried.
        h: f64,
    },
}

/// A number for a message, in the one format every message uses: plain where
/// it reads plainly (`0.25`, `120000`), `1.1e26` style past 10⁶ or under
/// 10⁻⁴, the shortest digits that give the number back (never more than 17).
#[must_use]
pub fn number(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v != 0.0 && !(1e-4..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// A time for a message: plain decimals in the everyday range, scientific
/// notation outside it (so `1e300` is not written out in 301 digits).
fn time(t: f64) -> String {
    if t == 0.0 || (1e-3..1e6).contains(&t.abs()) {
        format!("{}", (t * 1e4).round() / 1e4)
    } else {
        format!("{t:.3e}")
    }
}
