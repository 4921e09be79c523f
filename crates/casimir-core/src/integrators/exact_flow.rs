//! "Integration" by the closed-form solution: each step is the field's exact
//! flow ([`VectorField::exact_flow_from`]), for the free rigid body the Jacobi
//! elliptic solution of [`crate::systems::exact`]. Steps are at most [`MAX_STEP`] long
//! so a drawn trajectory has points to draw; their length does not affect the
//! accuracy. A field with no closed form is an error, never a silent fallback.

use super::{Integrator, Step, Work};
use crate::base::error::StepError;
use crate::base::vector::{Vector, is_finite};
use crate::dissipation::system::VectorField;

/// The longest step taken.
pub const MAX_STEP: f64 = 0.05;

/// The exact flow as an integrator.
#[derive(Clone, Debug, Default)]
pub struct ExactFlow {
    work: Work,
    /// The state the current solution started from, the time since, and the
    /// last state returned (a caller that passes it back continues the same
    /// solution; any other state starts a new one).
    anchor: Option<(Vec<f64>, f64, Vec<f64>)>,
}

impl ExactFlow {
    /// A fresh one.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }
}

impl<const N: usize> Integrator<N> for ExactFlow {
    fn step<F: VectorField<N>>(
        &mut self,
        f: &F,
        t: f64,
        x: &Vector<N>,
        h_max: f64,
    ) -> Result<Step<N>, StepError> {
        let h = h_max.min(MAX_STEP);
        let (anchor, elapsed) = match &self.anchor {
            // Within rounding of the last state returned (a projection may
            // have renormalised it): the same solution continues.
            Some((a, e, last))
                if last
                    .iter()
                    .zip(x)
                    .all(|(l, v)| (l - v).abs() <= 4.0 * f64::EPSILON * l.abs()) =>
            {
                (std::array::from_fn(|i| a[i]), *e)
            }
            _ => (*x, 0.0),
        };
        let y = f
            .exact_flow_from(&anchor, elapsed, x, h)
            .ok_or(StepError::NoExactSolution { t })?;
        if !is_finite(&y) {
            return Err(StepError::NonFinite { t });
        }
        self.work.steps += 1;
        self.anchor = Some((anchor.to_vec(), elapsed + h, y.to_vec()));
        Ok(Step { h, x: y })
    }

    fn work(&self) -> Work {
        self.work
    }
}
