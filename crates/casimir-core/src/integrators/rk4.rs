//! Classical fourth-order Runge–Kutta with a fixed step.

use super::{Integrator, Step, Work};
use crate::error::StepError;
use crate::system::VectorField;
use crate::vector::{Vector, add_scaled, is_finite};

/// Classical RK4: four evaluations per step, global error `O(dt⁴)`.
#[derive(Clone, Debug)]
pub struct Rk4 {
    dt: f64,
    work: Work,
}

impl Rk4 {
    /// RK4 with step `dt`.
    #[must_use]
    pub fn new(dt: f64) -> Self {
        Self {
            dt,
            work: Work::default(),
        }
    }
}

impl<const N: usize> Integrator<N> for Rk4 {
    fn step<F: VectorField<N>>(
        &mut self,
        f: &F,
        t: f64,
        x: &Vector<N>,
        h_max: f64,
    ) -> Result<Step<N>, StepError> {
        let h = self.dt.min(h_max);
        let k1 = f.eval(x);
        let k2 = f.eval(&add_scaled(x, 0.5 * h, &k1));
        let k3 = f.eval(&add_scaled(x, 0.5 * h, &k2));
        let k4 = f.eval(&add_scaled(x, h, &k3));
        self.work.rhs_evals += 4;
        let new: Vector<N> =
            std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]));
        if !is_finite(&new) {
            return Err(StepError::NonFinite { t });
        }
        self.work.steps += 1;
        Ok(Step { h, x: new })
    }

    fn work(&self) -> Work {
        self.work
    }
}
