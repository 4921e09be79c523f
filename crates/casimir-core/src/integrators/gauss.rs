//! Implicit Gauss–Legendre collocation: the midpoint rule and the 2-stage method.
//!
//! An `s`-stage Gauss method solves `Kᵢ = f(x + h Σⱼ aᵢⱼ Kⱼ)` and sets
//! `x₁ = x + h Σᵢ bᵢ Kᵢ`. Its coefficients satisfy `bᵢaᵢⱼ + bⱼaⱼᵢ = bᵢbⱼ`, so it
//! conserves every quadratic first integral of the ODE exactly — provided the
//! stage equations are solved exactly. They are solved here to round-off:
//! fixed-point iteration until the increment stops shrinking (the round-off
//! floor), and if that fails to contract (large `h·‖J‖`), Newton's method on the
//! full `sN × sN` stage system with a finite-difference Jacobian. Only if Newton
//! also fails is the step split into equal Gauss substeps (still conserving).
//!
//! For a quadratic Casimir (Cases I and II) the same algebra gives
//! `C(x₁) − C(x₀) = h Σ bᵢ ∇C(Yᵢ)·f(Yᵢ) ≤ 0`: the discrete `C` decreases
//! monotonically, exactly as Lemma 2.2 says of the flow.

use super::{Integrator, Step, Work};
use crate::base::error::StepError;
use crate::base::vector::{Vector, is_finite};
use crate::dissipation::system::VectorField;

const SQRT3: f64 = 1.732_050_807_568_877_2;
const MAX_FIXED_POINT: usize = 60;
const MAX_NEWTON: usize = 30;
const MAX_SPLIT: u32 = 8;

/// A Gauss–Legendre method with one or two stages and a fixed step.
#[derive(Clone, Debug)]
pub struct Gauss {
    dt: f64,
    stages: usize,
    a: [[f64; 2]; 2],
    b: [f64; 2],
    work: Work,
    /// Stage derivatives of the last step, a warm start for the next.
    warm: Vec<f64>,
    /// The last state returned and the rounding error its update left behind
    /// (compensated summation), component by component.
    carry: Vec<(f64, f64)>,
}

impl Gauss {
    /// The implicit midpoint rule (1-stage Gauss, order 2).
    #[must_use]
    pub fn midpoint(dt: f64) -> Self {
        Self {
            dt,
            stages: 1,
            a: [[0.5, 0.0], [0.0, 0.0]],
            b: [1.0, 0.0],
            work: Work::default(),
            warm: Vec::new(),
            carry: Vec::new(),
        }
    }

    /// The 2-stage Gauss–Legendre method (order 4).
    #[must_use]
    pub fn gauss4(dt: f64) -> Self {
        Self {
            dt,
            stages: 2,
            a: [[0.25, 0.25 - SQRT3 / 6.0], [0.25 + SQRT3 / 6.0, 0.25]],
            b: [0.5, 0.5],
            work: Work::default(),
            warm: Vec::new(),
            carry: Vec::new(),
        }
    }

    /// The number of stages.
    #[must_use]
    pub fn stages(&self) -> usize {
        self.stages
    }

    /// Stage argument `x + h Σⱼ aᵢⱼ Kⱼ`.
    fn stage_point<const N: usize>(
        &self,
        x: &Vector<N>,
        h: f64,
        k: &[Vector<N>; 2],
        i: usize,
    ) -> Vector<N> {
        std::array::from_fn(|n| {
            let mut incr = 0.0;
            for (j, kj) in k.iter().enumerate().take(self.stages) {
                incr += self.a[i][j] * kj[n];
            }
            x[n] + h * incr
        })
    }

    /// Fixed-point iteration to the round-off floor. `None` if it does not contract.
    fn fixed_point<const N: usize, F: VectorField<N>>(
        &mut self,
        f: &F,
        x: &Vector<N>,
        h: f64,
        k: &mut [Vector<N>; 2],
    ) -> Option<()> {
        let mut previous = f64::INFINITY;
        for iteration in 0..MAX_FIXED_POINT {
            let mut next = *k;
            for (i, slot) in next.iter_mut().enumerate().take(self.stages) {
                *slot = f.eval(&self.stage_point(x, h, k, i));
            }
            self.work.rhs_evals += self.stages as u64;
            let mut delta = 0.0_f64;
            let mut size = 0.0_f64;
            for i in 0..self.stages {
                for n in 0..N {
                    delta = delta.max((next[i][n] - k[i][n]).abs());
                    size = size.max(next[i][n].abs());
                }
            }
            if !delta.is_finite() {
                return None;
            }
            *k = next;
            // Converged to round-off: the increment is at the last bits, or it has
            // stopped shrinking after having become tiny.
            if delta <= 2.0 * f64::EPSILON * size
                || (delta >= previous && delta <= 1e-10 * size.max(f64::MIN_POSITIVE))
            {
                return Some(());
            }
            if iteration > 3 && delta > 0.5 * previous && delta > 1e-8 * size {
                // Contracting too slowly (or diverging): let Newton take over.
                return None;
            }
            previous = delta;
        }
        None
    }

    /// Newton's method on `Zᵢ − h Σⱼ aᵢⱼ f(x + Zⱼ) = 0` with a finite-difference Jacobian.
    fn newton<const N: usize, F: VectorField<N>>(
        &mut self,
        f: &F,
        x: &Vector<N>,
        h: f64,
        k: &mut [Vector<N>; 2],
    ) -> Option<()> {
        let s = self.stages;
        let m = s * N;
        // Unknowns Z = h·A·K (stage increments), started from the current K.
        let mut z = vec![0.0; m];
        for i in 0..s {
            let p = self.stage_point(x, h, k, i);
            for n in 0..N {
                z[i * N + n] = p[n] - x[n];
            }
        }
        let mut previous = f64::INFINITY;
        let mut converged = false;
        for _ in 0..MAX_NEWTON {
            let mut fz = [[0.0; N]; 2];
            let mut jac = vec![vec![[0.0; N]; N]; s];
            for j in 0..s {
                let point: Vector<N> = std::array::from_fn(|n| x[n] + z[j * N + n]);
                fz[j] = f.eval(&point);
                for c in 0..N {
                    let step = 1e-7 * point[c].abs().max(1e-7);
                    let mut plus = point;
                    plus[c] += step;
                    let mut minus = point;
                    minus[c] -= step;
                    let fp = f.eval(&plus);
                    let fm = f.eval(&minus);
                    for r in 0..N {
                        jac[j][r][c] = (fp[r] - fm[r]) / (2.0 * step);
                    }
                }
            }
            self.work.rhs_evals += (s * (2 * N + 1)) as u64;
            // Residual and Jacobian of the stage system.
            let mut residual = vec![0.0; m];
            let mut matrix = vec![vec![0.0; m]; m];
            for i in 0..s {
                for r in 0..N {
                    let mut sum = 0.0;
                    for j in 0..s {
                        sum += self.a[i][j] * fz[j][r];
                    }
                    residual[i * N + r] = z[i * N + r] - h * sum;
                    for j in 0..s {
                        for c in 0..N {
                            matrix[i * N + r][j * N + c] = -h * self.a[i][j] * jac[j][r][c];
                        }
                    }
                    matrix[i * N + r][i * N + r] += 1.0;
                }
            }
            let delta = crate::base::linalg::solve(matrix, residual)?;
            let mut size = 0.0_f64;
            let mut change = 0.0_f64;
            for (zi, di) in z.iter_mut().zip(&delta) {
                *zi -= di;
                size = size.max(zi.abs());
                change = change.max(di.abs());
            }
            if !change.is_finite() {
                return None;
            }
            if change <= 4.0 * f64::EPSILON * size.max(f64::MIN_POSITIVE) {
                converged = true;
                break;
            }
            if change >= previous && change <= 1e-10 * size.max(f64::MIN_POSITIVE) {
                // Stopped shrinking at the round-off floor.
                converged = true;
                break;
            }
            previous = change;
        }
        if !converged {
            return None;
        }
        // Recover K = f(x + Z).
        for (j, slot) in k.iter_mut().enumerate().take(s) {
            let point: Vector<N> = std::array::from_fn(|n| x[n] + z[j * N + n]);
            *slot = f.eval(&point);
        }
        self.work.rhs_evals += s as u64;
        Some(())
    }
}

impl Gauss {
    /// One Gauss step of size `h` from `x`, or `None` if the stage equations
    /// cannot be solved.
    fn try_step<const N: usize, F: VectorField<N>>(
        &mut self,
        f: &F,
        x: &Vector<N>,
        h: f64,
        compensation: &mut Vector<N>,
    ) -> Option<Vector<N>> {
        // Warm start from the last step's stage derivatives, else from f(x).
        let mut k = if self.warm.len() == 2 * N {
            [
                std::array::from_fn(|n| self.warm[n]),
                std::array::from_fn(|n| self.warm[N + n]),
            ]
        } else {
            self.work.rhs_evals += 1;
            [f.eval(x); 2]
        };
        let converged = self.fixed_point(f, x, h, &mut k).is_some() || {
            self.work.rhs_evals += 1;
            k = [f.eval(x); 2];
            self.newton(f, x, h, &mut k).is_some()
        };
        self.warm.clear();
        if !converged {
            return None;
        }
        // x₁ = x + h Σ bᵢKᵢ with compensated (Kahan) summation: the rounding of
        // each addition is carried into the next step instead of accumulating
        // in x, which keeps H to a few ulp over long runs.
        let mut carried = *compensation;
        let new: Vector<N> = std::array::from_fn(|n| {
            let mut incr = 0.0;
            for (i, ki) in k.iter().enumerate().take(self.stages) {
                incr += self.b[i] * ki[n];
            }
            let y = h * incr - carried[n];
            let sum = x[n] + y;
            carried[n] = (sum - x[n]) - y;
            sum
        });
        if !is_finite(&new) {
            return None;
        }
        for ki in &k {
            self.warm.extend_from_slice(ki);
        }
        *compensation = carried;
        Some(new)
    }
}

impl<const N: usize> Integrator<N> for Gauss {
    /// A step of `min(dt, h_max)`. If the stage equations cannot be solved for the
    /// whole step, it is taken as 2, 4, …, 256 equal Gauss substeps: a composition
    /// of Gauss steps conserves the same quadratic invariants, so the promise of
    /// exact conservation holds for any requested step size.
    fn step<F: VectorField<N>>(
        &mut self,
        f: &F,
        t: f64,
        x: &Vector<N>,
        h_max: f64,
    ) -> Result<Step<N>, StepError> {
        let h = self.dt.min(h_max);
        // The compensation carries over only where the caller passes back the
        // state this method returned (a projection, e.g. of the quaternion,
        // resets it for the components it changed).
        let start: Vector<N> = std::array::from_fn(|n| match self.carry.get(n) {
            Some(&(last, c)) if last == x[n] => c,
            _ => 0.0,
        });
        'split: for depth in 0..=MAX_SPLIT {
            let pieces = 1_u32 << depth;
            let sub = h / f64::from(pieces);
            let mut y = *x;
            let mut compensation = start;
            for _ in 0..pieces {
                match self.try_step(f, &y, sub, &mut compensation) {
                    Some(next) => y = next,
                    None => {
                        if depth > 0 || pieces > 1 {
                            self.work.rejected += 1;
                        }
                        continue 'split;
                    }
                }
            }
            self.work.steps += 1;
            self.carry.clear();
            self.carry
                .extend(y.iter().zip(&compensation).map(|(&v, &c)| (v, c)));
            return Ok(Step { h, x: y });
        }
        let blown_up = !is_finite(&f.eval(x));
        if blown_up {
            return Err(StepError::NonFinite { t });
        }
        Err(StepError::NoConvergence { t, h })
    }

    fn work(&self) -> Work {
        self.work
    }
}
