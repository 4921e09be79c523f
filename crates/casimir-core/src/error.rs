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
    /// An integrator name that is not one of `rk4`, `dp54`, `midpoint`, `gauss4`.
    #[error("unknown integrator '{0}': expected one of rk4, dp54, midpoint, gauss4")]
    Integrator(String),
    /// An integrator setting (step or tolerance) that cannot be used.
    #[error("{name} = {value} must be a positive finite number")]
    Setting {
        /// The setting's name (`dt`, `rtol`, `atol`).
        name: &'static str,
        /// The offending value.
        value: f64,
    },
}

/// Why a step could not be taken. The state is left unchanged.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum StepError {
    /// The step produced a non-finite value (the solution blew up or the step is far too large).
    #[error(
        "the step from t = {t} produced a non-finite state; reduce the step size or check the initial state"
    )]
    NonFinite {
        /// Time at the start of the failed step.
        t: f64,
    },
    /// The adaptive controller shrank the step below what a double can resolve.
    #[error(
        "step size underflow at t = {t} (h = {h:e}): the problem is too stiff or the tolerance too tight"
    )]
    StepUnderflow {
        /// Time at the start of the failed step.
        t: f64,
        /// The step size that was too small.
        h: f64,
    },
    /// The implicit stage equations did not converge.
    #[error("the implicit stage equations did not converge at t = {t} with h = {h}; reduce dt")]
    NoConvergence {
        /// Time at the start of the failed step.
        t: f64,
        /// The step size tried.
        h: f64,
    },
}
