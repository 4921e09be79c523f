//! Adaptive Dormand–Prince 5(4) with dense output.
//!
//! The embedded pair of Dormand & Prince (1980): seven stages, the seventh being
//! the first of the next step (FSAL), a fifth-order solution and a fourth-order
//! error estimate. Step sizes follow Hairer, Nørsett & Wanner's DOPRI5 controller
//! (`fac = 0.9·err^(−1/5)`, clamped to `[0.2, 10]`, with the PI correction
//! `β = 0.04`), and the initial step uses their `hinit` heuristic. The continuous
//! extension of order 4 (the `d` coefficients of DOPRI5's `contd5`) gives the
//! state anywhere inside the last step, so samples at evenly spaced times cost no
//! extra evaluations and do not shorten steps.

use super::{Integrator, Step, Work};
use crate::base::error::StepError;
use crate::base::vector::{Vector, is_finite};
use crate::dissipation::system::VectorField;

const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;
const BETA: f64 = 0.04;
const MAX_REJECTS: u32 = 100;

/// Dormand–Prince 5(4) with step-size control and dense output.
#[derive(Clone, Debug)]
pub struct Dp54<const N: usize> {
    rtol: f64,
    atol: f64,
    /// The next step size to try (0 until the first step).
    h: f64,
    facold: f64,
    /// `(x, f(x))` at the end of the last accepted step (first-same-as-last).
    fsal: Option<(Vector<N>, Vector<N>)>,
    /// DOPRI5's interpolation coefficients over the last accepted step.
    cont: Option<[Vector<N>; 5]>,
    work: Work,
}

impl<const N: usize> Dp54<N> {
    /// Dormand–Prince with relative and absolute tolerances.
    #[must_use]
    pub fn new(rtol: f64, atol: f64) -> Self {
        Self {
            rtol,
            atol,
            h: 0.0,
            facold: 1e-4,
            fsal: None,
            cont: None,
            work: Work::default(),
        }
    }

    /// The step size the controller will try next.
    #[must_use]
    pub fn next_step_size(&self) -> f64 {
        self.h
    }

    fn scaled_norm(&self, e: &Vector<N>, x: &Vector<N>, y: &Vector<N>) -> f64 {
        let sum: f64 = (0..N)
            .map(|i| {
                let sk = self.atol + self.rtol * x[i].abs().max(y[i].abs());
                (e[i] / sk).powi(2)
            })
            .sum();
        (sum / N as f64).sqrt()
    }

    /// Hairer's initial step heuristic (DOPRI5 `hinit`, order 5).
    fn initial_step<F: VectorField<N>>(&mut self, f: &F, x: &Vector<N>, k1: &Vector<N>) -> f64 {
        let (h, x1) = self.initial_probe(x, k1);
        let k2 = f.eval(&x1);
        self.initial_finish(x, k1, h, &k2)
    }

    /// The first half of [`Self::initial_step`]: the trial step `h` and the
    /// point `x + h·k1` whose field it needs.
    pub(crate) fn initial_probe(&self, x: &Vector<N>, k1: &Vector<N>) -> (f64, Vector<N>) {
        // Norms scaled by atol + rtol·|x|, as in the error test.
        let dnf = self.scaled_norm(k1, x, x);
        let dny = self.scaled_norm(x, x, x);
        let h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            0.01 * dny / dnf
        };
        (h, std::array::from_fn(|i| x[i] + h * k1[i]))
    }

    /// The second half of [`Self::initial_step`], given `k2 = f(x + h·k1)`.
    pub(crate) fn initial_finish(
        &mut self,
        x: &Vector<N>,
        k1: &Vector<N>,
        h: f64,
        k2: &Vector<N>,
    ) -> f64 {
        self.work.rhs_evals += 1;
        let dnf = self.scaled_norm(k1, x, x);
        let diff: Vector<N> = std::array::from_fn(|i| k2[i] - k1[i]);
        let der2 = self.scaled_norm(&diff, x, x) / h;
        let der12 = der2.max(dnf);
        let h1 = if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(1.0 / 5.0)
        };
        let h = (100.0 * h).min(h1);
        if h.is_finite() && h > 0.0 { h } else { 1e-6 }
    }

    /// `k1` at `x` from the last step's FSAL stage, if that step ended at `x`.
    pub(crate) fn cached_first_stage(&self, x: &Vector<N>) -> Option<Vector<N>> {
        match &self.fsal {
            Some((xs, ks)) if xs == x => Some(*ks),
            _ => None,
        }
    }

    /// Whether the controller has no step size yet (the first step).
    pub(crate) fn needs_initial_step(&self) -> bool {
        self.h <= 0.0
    }

    /// Sets the controller's first step size (from [`Self::initial_finish`]).
    pub(crate) fn set_initial_step(&mut self, h: f64) {
        self.h = h;
    }

    /// The controller's size for the next attempt from `t` (the caller
    /// clips it to its `h_max`).
    pub(crate) fn attempt(&self, t: f64) -> Result<f64, StepError> {
        // Only the controller's own step can underflow: a tiny `h_max` (a
        // sample time just after `t`) is a valid request and is taken as is.
        if self.h <= f64::EPSILON * t.abs().max(1.0) * 4.0 {
            return Err(StepError::StepUnderflow { t, h: self.h });
        }
        Ok(self.h)
    }

    /// The verdict on an attempt of size `h` from `(t, x)` whose seven
    /// stages are `k` (`k[6]` the field at the new point `y`): accepted
    /// (the controller, the dense output and FSAL updated), to be retried
    /// with the controller's smaller step, or failed.
    #[inline(always)]
    pub(crate) fn conclude(
        &mut self,
        t: f64,
        x: &Vector<N>,
        y: &Vector<N>,
        k: &[Vector<N>; 7],
        h: f64,
        tries: &mut Tries,
    ) -> Attempt<N> {
        let [k1, _, k3, k4, k5, k6, k7] = k;
        self.work.rhs_evals += 6;
        let err_vec: Vector<N> = std::array::from_fn(|i| {
            h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i])
        });
        let err = self.scaled_norm(&err_vec, x, y);
        if !err.is_finite() || !is_finite(y) {
            // Treat as a failed step: shrink hard and retry a few times.
            tries.rejects += 1;
            self.work.rejected += 1;
            self.h = h * FAC_MIN;
            if tries.rejects > MAX_REJECTS {
                return Attempt::Failed(StepError::NonFinite { t });
            }
            tries.last_rejected = true;
            return Attempt::Retry;
        }
        let fac11 = err.powf(0.2 - BETA * 0.75);
        let fac = (fac11 / self.facold.powf(BETA) / SAFETY).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
        let h_new = h / fac;
        if err <= 1.0 {
            self.facold = err.max(1e-4);
            self.work.steps += 1;
            // Continuous extension (DOPRI5 contd5).
            let r1 = *x;
            let r2: Vector<N> = std::array::from_fn(|i| y[i] - x[i]);
            let r3: Vector<N> = std::array::from_fn(|i| h * k1[i] - r2[i]);
            let r4: Vector<N> = std::array::from_fn(|i| r2[i] - h * k7[i] - r3[i]);
            let r5: Vector<N> = std::array::from_fn(|i| {
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i])
            });
            self.cont = Some([r1, r2, r3, r4, r5]);
            self.fsal = Some((*y, *k7));
            // A step clipped to `h_max` says nothing against the controller's
            // own proposal, which is kept (so a tiny sample interval never
            // drags the step size down with it).
            let clipped = h < self.h;
            if !clipped {
                self.h = if tries.last_rejected {
                    h_new.min(h)
                } else {
                    h_new
                };
            }
            return Attempt::Accepted(Step { h, x: *y });
        }
        tries.rejects += 1;
        self.work.rejected += 1;
        if tries.rejects > MAX_REJECTS {
            return Attempt::Failed(StepError::StepUnderflow { t, h });
        }
        self.h = h / (fac11 / SAFETY).min(1.0 / FAC_MIN);
        tries.last_rejected = true;
        Attempt::Retry
    }
}

/// Rejections so far within one step.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Tries {
    rejects: u32,
    last_rejected: bool,
}

/// What [`Dp54::conclude`] decided.
#[derive(Clone, Debug)]
pub(crate) enum Attempt<const N: usize> {
    /// The step is taken.
    Accepted(Step<N>),
    /// Try again with the controller's new, smaller step.
    Retry,
    /// Give up.
    Failed(StepError),
}

/// The point of stage `s` (1 ≤ s ≤ 6: the inputs of `k2 … k6`, then the
/// new point `y`) of a step of size `h` from `x` with stages `k[..s]`.
#[inline(always)]
pub(crate) fn stage_point<const N: usize>(
    s: usize,
    x: &Vector<N>,
    h: f64,
    k: &[Vector<N>; 7],
) -> Vector<N> {
    let stage = |coef: &[(f64, &Vector<N>)]| -> Vector<N> {
        std::array::from_fn(|i| x[i] + h * coef.iter().map(|(a, k)| a * k[i]).sum::<f64>())
    };
    match s {
        1 => stage(&[(A21, &k[0])]),
        2 => stage(&[(A31, &k[0]), (A32, &k[1])]),
        3 => stage(&[(A41, &k[0]), (A42, &k[1]), (A43, &k[2])]),
        4 => stage(&[(A51, &k[0]), (A52, &k[1]), (A53, &k[2]), (A54, &k[3])]),
        5 => stage(&[
            (A61, &k[0]),
            (A62, &k[1]),
            (A63, &k[2]),
            (A64, &k[3]),
            (A65, &k[4]),
        ]),
        _ => stage(&[
            (A71, &k[0]),
            (A73, &k[2]),
            (A74, &k[3]),
            (A75, &k[4]),
            (A76, &k[5]),
        ]),
    }
}

impl<const N: usize> Integrator<N> for Dp54<N> {
    fn step<F: VectorField<N>>(
        &mut self,
        f: &F,
        t: f64,
        x: &Vector<N>,
        h_max: f64,
    ) -> Result<Step<N>, StepError> {
        let k1 = super::first_stage(&self.fsal, f, t, x, &mut self.work)?;
        if self.needs_initial_step() {
            self.h = self.initial_step(f, x, &k1);
        }
        let mut tries = Tries::default();
        loop {
            let h = self.attempt(t)?.min(h_max);
            // Unrolled, so that each stage's coefficients are constants.
            let mut k = [k1; 7];
            k[1] = f.eval(&stage_point(1, x, h, &k));
            k[2] = f.eval(&stage_point(2, x, h, &k));
            k[3] = f.eval(&stage_point(3, x, h, &k));
            k[4] = f.eval(&stage_point(4, x, h, &k));
            k[5] = f.eval(&stage_point(5, x, h, &k));
            let y = stage_point(6, x, h, &k);
            k[6] = f.eval(&y);
            match self.conclude(t, x, &y, &k, h, &mut tries) {
                Attempt::Accepted(step) => return Ok(step),
                Attempt::Retry => {}
                Attempt::Failed(e) => return Err(e),
            }
        }
    }

    fn dense(&self, theta: f64) -> Option<Vector<N>> {
        let [r1, r2, r3, r4, r5] = self.cont.as_ref()?;
        let t1 = 1.0 - theta;
        Some(std::array::from_fn(|i| {
            r1[i] + theta * (r2[i] + t1 * (r3[i] + theta * (r4[i] + t1 * r5[i])))
        }))
    }

    fn has_dense_output(&self) -> bool {
        true
    }

    fn work(&self) -> Work {
        self.work
    }
}
