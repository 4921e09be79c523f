//! Time integrators behind one trait, usable on any [`VectorField`].
//!
//! - [`Rk4`]: classical fixed-step Runge–Kutta of order 4;
//! - [`Dp54`]: adaptive Dormand–Prince 5(4) with error control and dense output;
//! - [`Dop853`]: Hairer's adaptive Dormand–Prince 8(5,3) with 7th-order dense output;
//! - [`Gauss`]: the implicit Gauss–Legendre collocation methods, 1 stage (the
//!   implicit midpoint rule, order 2) and 2 stages (order 4). Their stage
//!   equations are solved to round-off, so they conserve every quadratic first
//!   integral exactly: `H`, which the paper's dissipation conserves (Lemma 2.2),
//!   stays constant to ~1e-15 for any step size.
//! - [`DiscreteGradient`]: Gonzalez's discrete gradients on the paper's
//!   structure (order 2): `H` and every kept Casimir constant to round-off
//!   and `C` non-increasing at every step, for any `H` and any step size.
//!
//! A step is computed into a new state and checked before it is returned: a
//! non-finite result is an error and the caller's state is left unchanged.
//! [`Method`] is the plain, serialisable choice a user makes; [`AnyIntegrator`]
//! dispatches to the chosen one at run time. [`trajectory`] drives one
//! integrator over a run, behind the run guards.

mod discrete_gradient;
mod dop853;
mod dopri;
mod exact_flow;
mod gauss;
mod rk4;
pub mod trajectory;

pub use discrete_gradient::{DiscreteGradient, Faults, MAX_HALVINGS};
pub use dop853::Dop853;
pub(crate) use dop853::{Judged, stage_point853};
pub use dopri::Dp54;
pub(crate) use dopri::{Attempt, Tries, stage_point};
pub use exact_flow::ExactFlow;
pub use gauss::Gauss;
pub use rk4::Rk4;

use crate::base::error::{ParameterError, StepError};
use crate::base::vector::Vector;
use crate::dissipation::system::VectorField;

/// `f(x)` for the first stage of an embedded pair: the last step's final stage
/// when `x` is that step's end (first-same-as-last), else a new evaluation.
///
/// # Errors
/// A non-finite `f(x)`.
fn first_stage<const N: usize, F: VectorField<N>>(
    fsal: &Option<(Vector<N>, Vector<N>)>,
    f: &F,
    t: f64,
    x: &Vector<N>,
    work: &mut Work,
) -> Result<Vector<N>, StepError> {
    let k1 = match fsal {
        Some((xs, ks)) if xs == x => *ks,
        _ => {
            work.rhs_evals += 1;
            f.eval(x)
        }
    };
    if crate::base::vector::is_finite(&k1) {
        Ok(k1)
    } else {
        Err(StepError::NonFinite { t })
    }
}

/// Work done by an integrator so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Work {
    /// Evaluations of the right-hand side.
    pub rhs_evals: u64,
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (adaptive methods only).
    pub rejected: u64,
}

/// One accepted step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step<const N: usize> {
    /// The step size taken (`≤ h_max`).
    pub h: f64,
    /// The state at `t + h`.
    pub x: Vector<N>,
}

/// A one-step method.
pub trait Integrator<const N: usize> {
    /// Takes one step from `(t, x)` of size at most `h_max > 0`.
    ///
    /// # Errors
    /// A non-finite result, step-size underflow or a stage solve that does not
    /// converge; `x` is the caller's and is never modified.
    fn step<F: VectorField<N>>(
        &mut self,
        f: &F,
        t: f64,
        x: &Vector<N>,
        h_max: f64,
    ) -> Result<Step<N>, StepError>;

    /// The state at fraction `theta ∈ [0, 1]` of the last accepted step, for
    /// methods with dense output.
    fn dense(&self, _theta: f64) -> Option<Vector<N>> {
        None
    }

    /// The state at fraction `theta` of the last accepted step, evaluating `f`
    /// if the method builds its dense output lazily (DOP853's needs three more
    /// stages, computed only for a step that holds a sample).
    fn dense_with<F: VectorField<N>>(&mut self, _f: &F, theta: f64) -> Option<Vector<N>> {
        self.dense(theta)
    }

    /// Whether [`Integrator::dense`] answers after a step.
    fn has_dense_output(&self) -> bool {
        false
    }

    /// Work done so far.
    fn work(&self) -> Work;
}

/// The integrator a user chose, with its settings.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Method {
    /// Classical RK4 with fixed step `dt`.
    Rk4 {
        /// Step size.
        dt: f64,
    },
    /// Adaptive Dormand–Prince 5(4).
    Dp54 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
    /// Adaptive Dormand–Prince 8(5,3), Hairer's DOP853.
    Dop853 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
    /// Implicit midpoint rule (1-stage Gauss) with fixed step `dt`.
    Midpoint {
        /// Step size.
        dt: f64,
    },
    /// 2-stage Gauss–Legendre (order 4) with fixed step `dt`.
    Gauss4 {
        /// Step size.
        dt: f64,
    },
    /// The discrete-gradient method (order 2) with fixed step `dt`, see
    /// [`DiscreteGradient`].
    DiscreteGradient {
        /// Step size.
        dt: f64,
    },
    /// The closed-form solution (the free body only), see [`ExactFlow`].
    Exact,
}

impl Method {
    /// The names accepted by [`Method::parse`].
    pub const NAMES: [&'static str; 7] = [
        "rk4",
        "dp54",
        "dop853",
        "midpoint",
        "gauss4",
        "discrete-gradient",
        "exact",
    ];

    /// The names of the methods that integrate (every name but `exact`).
    pub const INTEGRATORS: [&'static str; 6] = [
        "rk4",
        "dp54",
        "dop853",
        "midpoint",
        "gauss4",
        "discrete-gradient",
    ];

    /// Builds a method from its name and settings.
    ///
    /// # Errors
    /// An unknown name or a setting that is not positive and finite.
    pub fn parse(name: &str, dt: f64, rtol: f64, atol: f64) -> Result<Self, ParameterError> {
        let method = MethodKind::parse(name)?.with(dt, rtol, atol);
        method.validate()?;
        Ok(method)
    }

    /// The method without its settings.
    #[must_use]
    pub fn kind(&self) -> MethodKind {
        match self {
            Self::Rk4 { .. } => MethodKind::Rk4,
            Self::Dp54 { .. } => MethodKind::Dp54,
            Self::Dop853 { .. } => MethodKind::Dop853,
            Self::Midpoint { .. } => MethodKind::Midpoint,
            Self::Gauss4 { .. } => MethodKind::Gauss4,
            Self::DiscreteGradient { .. } => MethodKind::DiscreteGradient,
            Self::Exact => MethodKind::Exact,
        }
    }

    /// The accepted range of `rtol`: below `1e-16` no double-precision step can
    /// meet it, above `0.1` the "solution" is not one.
    pub const RTOL_RANGE: (f64, f64) = (1e-16, 0.1);
    /// The accepted range of `atol` (in units of the state).
    pub const ATOL_RANGE: (f64, f64) = (1e-300, 1.0);

    /// Checks the settings.
    ///
    /// # Errors
    /// A step that is not positive and finite, or a tolerance outside
    /// [`Method::RTOL_RANGE`] / [`Method::ATOL_RANGE`].
    pub fn validate(&self) -> Result<(), ParameterError> {
        let check = |name: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(ParameterError::Setting { name, value })
            }
        };
        let range = |name: &'static str, value: f64, (min, max): (f64, f64)| {
            check(name, value)?;
            if (min..=max).contains(&value) {
                Ok(())
            } else {
                Err(ParameterError::Tolerance {
                    name,
                    value,
                    min,
                    max,
                })
            }
        };
        match *self {
            Self::Rk4 { dt }
            | Self::Midpoint { dt }
            | Self::Gauss4 { dt }
            | Self::DiscreteGradient { dt } => check("dt", dt),
            Self::Dp54 { rtol, atol } | Self::Dop853 { rtol, atol } => {
                range("rtol", rtol, Self::RTOL_RANGE)
                    .and_then(|()| range("atol", atol, Self::ATOL_RANGE))
            }
            Self::Exact => Ok(()),
        }
    }

    /// The number of steps a fixed-step method needs to reach `t_end` (`None`
    /// for the adaptive method, whose count is not known in advance).
    #[must_use]
    pub fn steps_needed(&self, t_end: f64) -> Option<f64> {
        self.fixed_step().map(|dt| (t_end / dt).ceil())
    }

    /// The short name.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::Rk4 { .. } => "rk4",
            Self::Dp54 { .. } => "dp54",
            Self::Dop853 { .. } => "dop853",
            Self::Midpoint { .. } => "midpoint",
            Self::Gauss4 { .. } => "gauss4",
            Self::DiscreteGradient { .. } => "discrete-gradient",
            Self::Exact => "exact",
        }
    }

    /// The fixed step, for fixed-step methods.
    #[must_use]
    pub fn fixed_step(&self) -> Option<f64> {
        match *self {
            Self::Rk4 { dt }
            | Self::Midpoint { dt }
            | Self::Gauss4 { dt }
            | Self::DiscreteGradient { dt } => Some(dt),
            Self::Dp54 { .. } | Self::Dop853 { .. } | Self::Exact => None,
        }
    }

    /// Whether the method conserves quadratic first integrals exactly.
    #[must_use]
    pub fn conserves_quadratics(&self) -> bool {
        matches!(
            self,
            Self::Midpoint { .. }
                | Self::Gauss4 { .. }
                | Self::DiscreteGradient { .. }
                | Self::Exact
        )
    }

    /// A fresh integrator for states of dimension `N`.
    #[must_use]
    pub fn build<const N: usize>(&self) -> AnyIntegrator<N> {
        match *self {
            Self::Rk4 { dt } => AnyIntegrator::Rk4(Rk4::new(dt)),
            Self::Dp54 { rtol, atol } => AnyIntegrator::Dp54(Dp54::new(rtol, atol)),
            Self::Dop853 { rtol, atol } => AnyIntegrator::Dop853(Dop853::new(rtol, atol)),
            Self::Midpoint { dt } => AnyIntegrator::Gauss(Gauss::midpoint(dt)),
            Self::Gauss4 { dt } => AnyIntegrator::Gauss(Gauss::gauss4(dt)),
            Self::DiscreteGradient { dt } => {
                AnyIntegrator::DiscreteGradient(DiscreteGradient::new(dt))
            }
            Self::Exact => AnyIntegrator::Exact(ExactFlow::new()),
        }
    }
}

impl Default for Method {
    /// The paper-checking default: Dormand–Prince at `rtol = 1e-12`.
    fn default() -> Self {
        Self::Dp54 {
            rtol: 1e-12,
            atol: 1e-14,
        }
    }
}

/// A method without its settings: what a user picks from a list.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MethodKind {
    /// See [`Method::Rk4`].
    Rk4,
    /// See [`Method::Dp54`].
    Dp54,
    /// See [`Method::Dop853`].
    Dop853,
    /// See [`Method::Midpoint`].
    Midpoint,
    /// See [`Method::Gauss4`].
    Gauss4,
    /// See [`Method::DiscreteGradient`].
    DiscreteGradient,
    /// See [`Method::Exact`].
    Exact,
}

impl MethodKind {
    /// Every kind, in the order of [`Method::NAMES`].
    pub const ALL: [Self; 7] = [
        Self::Rk4,
        Self::Dp54,
        Self::Dop853,
        Self::Midpoint,
        Self::Gauss4,
        Self::DiscreteGradient,
        Self::Exact,
    ];

    /// Parses an integrator name (`dg` is `discrete-gradient`).
    ///
    /// # Errors
    /// An unknown name.
    pub fn parse(name: &str) -> Result<Self, ParameterError> {
        if name == "dg" {
            return Ok(Self::DiscreteGradient);
        }
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| ParameterError::Integrator(name.to_owned()))
    }

    /// The short name.
    #[must_use]
    pub fn name(self) -> &'static str {
        self.with(0.0, 0.0, 0.0).name()
    }

    /// The method with its settings (each kind uses the ones it has).
    #[must_use]
    pub fn with(self, dt: f64, rtol: f64, atol: f64) -> Method {
        match self {
            Self::Rk4 => Method::Rk4 { dt },
            Self::Dp54 => Method::Dp54 { rtol, atol },
            Self::Dop853 => Method::Dop853 { rtol, atol },
            Self::Midpoint => Method::Midpoint { dt },
            Self::Gauss4 => Method::Gauss4 { dt },
            Self::DiscreteGradient => Method::DiscreteGradient { dt },
            Self::Exact => Method::Exact,
        }
    }

    /// Whether the method adapts its step to `rtol`/`atol`.
    #[must_use]
    pub fn is_adaptive(self) -> bool {
        matches!(self, Self::Dp54 | Self::Dop853)
    }

    /// Whether the method takes a fixed step `dt`.
    #[must_use]
    pub fn has_fixed_step(self) -> bool {
        matches!(
            self,
            Self::Rk4 | Self::Midpoint | Self::Gauss4 | Self::DiscreteGradient
        )
    }
}

/// Any of the integrators, chosen at run time.
#[derive(Clone, Debug)]
pub enum AnyIntegrator<const N: usize> {
    /// See [`Rk4`].
    Rk4(Rk4),
    /// See [`Dp54`].
    Dp54(Dp54<N>),
    /// See [`Dop853`].
    Dop853(Dop853<N>),
    /// See [`Gauss`].
    Gauss(Gauss),
    /// See [`DiscreteGradient`].
    DiscreteGradient(DiscreteGradient),
    /// See [`ExactFlow`].
    Exact(ExactFlow),
}

impl<const N: usize> Integrator<N> for AnyIntegrator<N> {
    fn step<F: VectorField<N>>(
        &mut self,
        f: &F,
        t: f64,
        x: &Vector<N>,
        h_max: f64,
    ) -> Result<Step<N>, StepError> {
        match self {
            Self::Rk4(i) => i.step(f, t, x, h_max),
            Self::Dp54(i) => i.step(f, t, x, h_max),
            Self::Dop853(i) => i.step(f, t, x, h_max),
            Self::Gauss(i) => Integrator::<N>::step(i, f, t, x, h_max),
            Self::DiscreteGradient(i) => Integrator::<N>::step(i, f, t, x, h_max),
            Self::Exact(i) => Integrator::<N>::step(i, f, t, x, h_max),
        }
    }

    fn dense(&self, theta: f64) -> Option<Vector<N>> {
        match self {
            Self::Dp54(i) => i.dense(theta),
            _ => None,
        }
    }

    fn dense_with<F: VectorField<N>>(&mut self, f: &F, theta: f64) -> Option<Vector<N>> {
        match self {
            Self::Dp54(i) => i.dense(theta),
            Self::Dop853(i) => i.dense_with(f, theta),
            _ => None,
        }
    }

    fn has_dense_output(&self) -> bool {
        matches!(self, Self::Dp54(_) | Self::Dop853(_))
    }

    fn work(&self) -> Work {
        match self {
            Self::Rk4(i) => Integrator::<N>::work(i),
            Self::Dp54(i) => i.work(),
            Self::Dop853(i) => i.work(),
            Self::Gauss(i) => Integrator::<N>::work(i),
            Self::DiscreteGradient(i) => Integrator::<N>::work(i),
            Self::Exact(i) => Integrator::<N>::work(i),
        }
    }
}
