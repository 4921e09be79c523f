//! Work against precision: every integrator on one setting, over a range of
//! step sizes or tolerances, measured by its RHS evaluations and its error at
//! `t_end`.
//!
//! The error is `|x(t_end) − x_ref(t_end)|` for the momentum `x`, against the
//! exact solution ([`crate::systems::exact::FreeBody`]) for the free body and against
//! DOP853 at rtol 1e-14 otherwise; `max_drift` is the largest `|H − H₀|/|H₀|` at
//! 51 evenly spaced times. Any vector field on ℝ³ with an energy can be
//! measured ([`reference_of`], [`measure_of`]: a typed system); the rigid
//! body's [`reference()`] and [`measure()`] are those with its exact
//! solution. The core reads no clock: callers time [`measure()`] themselves
//! (the CLI's `casimir precision` does, and prints the wall time).

use crate::base::error::{ParameterError, StepError};
use crate::base::vector::{Vector, norm, sub};
use crate::dissipation::system::VectorField;
use crate::integrators::trajectory::sample;
use crate::integrators::{Dop853, Integrator, Method};
use crate::systems::case::Case;
use crate::systems::exact::FreeBody;
use crate::systems::rigid_body::RigidBody;

/// The fixed steps tried for rk4, midpoint, gauss4 and discrete-gradient.
pub const STEPS: [f64; 7] = [0.4, 0.2, 0.1, 0.05, 0.025, 0.0125, 0.00625];
/// The relative tolerances tried for dp54 and dop853 (`atol = rtol/100`).
pub const TOLERANCES: [f64; 10] = [
    1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13,
];

/// Every method of the diagram, in order: each fixed-step method over
/// [`STEPS`], each adaptive one over [`TOLERANCES`].
#[must_use]
pub fn methods() -> Vec<Method> {
    let mut all = Vec::new();
    for make in [
        |dt| Method::Rk4 { dt },
        |dt| Method::Midpoint { dt },
        |dt| Method::Gauss4 { dt },
        |dt| Method::DiscreteGradient { dt },
    ] {
        all.extend(STEPS.iter().map(|&dt| make(dt)));
    }
    for make in [
        |rtol: f64| Method::Dp54 {
            rtol,
            atol: rtol * 1e-2,
        },
        |rtol: f64| Method::Dop853 {
            rtol,
            atol: rtol * 1e-2,
        },
    ] {
        all.extend(TOLERANCES.iter().map(|&r| make(r)));
    }
    all
}

/// One point of the diagram.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    /// The method and its setting.
    pub method: Method,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Accepted steps.
    pub steps: u64,
    /// `|x(t_end) − x_ref(t_end)|`.
    pub error: f64,
    /// Largest `|H − H₀|/H₀` at the sample times.
    pub max_drift: f64,
}

/// The reference end state: exact for the free body, else DOP853 at rtol 1e-14.
///
/// # Errors
/// Equal inertias for the free body, or a failed reference run.
pub fn reference(body: &RigidBody, x0: &Vector<3>, t_end: f64) -> Result<Vector<3>, String> {
    if body.case() == Case::Free {
        return FreeBody::new(body.inertia(), x0)
            .map(|f| f.at(t_end))
            .map_err(|e: ParameterError| e.to_string());
    }
    reference_of(body, x0, t_end)
}

/// The reference end state of any field on ℝᴺ: DOP853 at rtol 1e-14.
///
/// # Errors
/// A failed reference run.
pub fn reference_of<F: VectorField<N>, const N: usize>(
    field: &F,
    x0: &Vector<N>,
    t_end: f64,
) -> Result<Vector<N>, String> {
    let mut end = *x0;
    sample(
        field,
        &mut Dop853::new(1e-14, 1e-16),
        x0,
        &[t_end],
        |_, x| end = *x,
    )
    .map_err(|e| e.to_string())?;
    Ok(end)
}

/// Whether the reference is the exact solution.
#[must_use]
pub fn reference_is_exact(body: &RigidBody) -> bool {
    body.case() == Case::Free
}

/// Runs `method` from `x0` to `t_end` and measures it against `reference`.
///
/// # Errors
/// The integration failed.
pub fn measure(
    body: &RigidBody,
    x0: &Vector<3>,
    t_end: f64,
    method: Method,
    reference: &Vector<3>,
) -> Result<Point, StepError> {
    measure_of(body, |x| body.energy(x), x0, t_end, method, reference)
}

/// [`measure`] for any field with the energy `energy` (a typed system's `H`;
/// a system on ℝⁿ padded into ℝ⁹, whose padding stays 0 and adds nothing to
/// the error).
///
/// # Errors
/// The integration failed.
pub fn measure_of<F: VectorField<N>, const N: usize>(
    field: &F,
    energy: impl Fn(&Vector<N>) -> f64,
    x0: &Vector<N>,
    t_end: f64,
    method: Method,
    reference: &Vector<N>,
) -> Result<Point, StepError> {
    let h0 = energy(x0);
    let scale = h0.abs().max(f64::MIN_POSITIVE);
    let times: Vec<f64> = (0..=50).map(|i| t_end * f64::from(i) / 50.0).collect();
    let mut integrator = method.build::<N>();
    let mut end = *x0;
    let mut max_drift = 0.0_f64;
    sample(field, &mut integrator, x0, &times, |_, x| {
        max_drift = max_drift.max(((energy(x) - h0) / scale).abs());
        end = *x;
    })?;
    let work = integrator.work();
    Ok(Point {
        method,
        rhs_evals: work.rhs_evals,
        steps: work.steps,
        error: norm(&sub(&end, reference)),
        max_drift,
    })
}
