//! Classical fourth-order Runge–Kutta with a fixed step.
//!
//! The update `x + h/6·(k₁ + 2k₂ + 2k₃ + k₄)` uses compensated (Kahan)
//! summation: the rounding of each addition is carried into the next step
//! when the caller passes back the state this method returned.

use super::{Integrator, Step, Work};
use crate::base::error::StepError;
use crate::base::vector::{Vector, add_scaled, is_finite};
use crate::dissipation::system::VectorField;

/// Classical RK4: four evaluations per step, global error `O(dt⁴)`.
#[derive(Clone, Debug)]
pub struct Rk4 {
    dt: f64,
    work: Work,
    /// The last state returned and its update's rounding error, per component.
    carry: Vec<(f64, f64)>,
}

impl Rk4 {
    /// RK4 with step `dt`.
    #[must_use]
    pub fn new(dt: f64) -> Self {
        Self {
            dt,
            work: Work::default(),
            carry: Vec::new(),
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
        let mut carried: Vector<N> = std::array::from_fn(|n| match self.carry.get(n) {
            Some(&(last, c)) if last == x[n] => c,
            _ => 0.0,
        });
        let new: Vector<N> = std::array::from_fn(|i| {
            let y = h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]) - carried[i];
            let sum = x[i] + y;
            carried[i] = (sum - x[i]) - y;
            sum
        });
        if !is_finite(&new) {
            return Err(StepError::NonFinite { t });
        }
        self.work.steps += 1;
        self.carry.clear();
        self.carry
            .extend(new.iter().zip(&carried).map(|(&v, &c)| (v, c)));
        Ok(Step { h, x: new })
    }

    fn work(&self) -> Work {
        self.work
    }
}
