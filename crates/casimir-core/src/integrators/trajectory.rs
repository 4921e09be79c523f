//! Driving an integrator: advancing to a time, and sampling a trajectory.
//!
//! [`advance`] steps until `t_end` exactly (the last step is shortened).
//! [`sample`] emits the state at given output times: with a dense-output method
//! ([`crate::Dp54`]) it steps freely and interpolates inside each step; with a
//! fixed-step method it shortens the steps that would overshoot a sample time.
//! After every accepted step the field's [`VectorField::project`] is applied.
//!
//! Every accepted step passes a [`Guard`], so no run can hang or print garbage:
//! a step that no longer moves `t` (`t + h == t`) is an error, as is spending
//! the step budget, a step size so collapsed that the budget cannot reach the
//! end time (estimated from the mean step over the last [`COLLAPSE_WINDOW`]
//! steps), a non-finite energy, and an energy drift past a bound (the dissipation
//! conserves `H` exactly, so a drift measures the integration error).

use crate::base::error::StepError;
use crate::base::vector::Vector;
use crate::dissipation::system::VectorField;
use crate::integrators::Integrator;

/// The relative energy drift `|H − H₀|/H₀` past which a run is stopped as
/// inaccurate: the dissipation conserves `H` exactly, so a larger drift is
/// integration error, not physics.
pub const ENERGY_DRIFT_BOUND: f64 = 1e-2;

/// Steps between two estimates of the steps still needed (see [`Guard`]).
pub const COLLAPSE_WINDOW: u64 = 4096;

/// How much more than the remaining budget an estimate may ask for before the
/// run is stopped as collapsed (room for a stiff transient that passes).
const COLLAPSE_MARGIN: f64 = 10.0;

/// The energy a [`Guard`] watches: `H` of a state, its value at the start, and
/// the largest relative drift `|H − H₀|/|H₀|` allowed.
pub struct EnergyWatch<'a, const N: usize> {
    /// `H` of a state.
    pub energy: &'a dyn Fn(&Vector<N>) -> f64,
    /// `H` at the start.
    pub h0: f64,
    /// The largest relative drift allowed (`f64::INFINITY` checks finiteness only).
    pub bound: f64,
}

/// The checks made after every accepted step (see the module docs).
pub struct Guard<'a, const N: usize> {
    max_steps: u64,
    energy: Option<EnergyWatch<'a, N>>,
    steps: u64,
    window: (u64, f64),
}

impl<'a, const N: usize> Guard<'a, N> {
    /// A guard with a budget of `max_steps` steps.
    #[must_use]
    pub fn new(max_steps: u64) -> Self {
        Self {
            max_steps,
            energy: None,
            steps: 0,
            window: (0, f64::NAN),
        }
    }

    /// No step budget; stalls are still detected.
    #[must_use]
    pub fn unlimited() -> Self {
        Self::new(u64::MAX)
    }

    /// Also watches the energy.
    #[must_use]
    pub fn with_energy(mut self, watch: EnergyWatch<'a, N>) -> Self {
        self.energy = Some(watch);
        self
    }

    /// Steps accepted so far.
    #[must_use]
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Checks one accepted step from `t` (size `h`) to `t_new` with state `x`,
    /// on the way to `t_end`.
    ///
    /// # Errors
    /// [`StepError::Stalled`], [`StepError::Budget`], [`StepError::Collapsed`],
    /// [`StepError::NonFinite`] (energy) or [`StepError::EnergyDrift`].
    pub fn check(
        &mut self,
        t: f64,
        h: f64,
        t_new: f64,
        x: &Vector<N>,
        t_end: f64,
    ) -> Result<(), StepError> {
        if t_new <= t {
            return Err(StepError::Stalled { t, h });
        }
        self.steps += 1;
        if let Some(watch) = &self.energy {
            let e = (watch.energy)(x);
            if !e.is_finite() {
                return Err(StepError::NonFinite { t });
            }
            let drift = if watch.h0 == 0.0 {
                e.abs()
            } else {
                ((e - watch.h0) / watch.h0).abs()
            };
            if drift > watch.bound {
                return Err(StepError::EnergyDrift {
                    t: t_new,
                    drift,
                    bound: watch.bound,
                });
            }
        }
        if t_new >= t_end || self.max_steps == u64::MAX {
            return Ok(());
        }
        if self.steps >= self.max_steps {
            return Err(StepError::Budget {
                t: t_new,
                t_end,
                steps: self.max_steps,
            });
        }
        if self.steps.is_multiple_of(COLLAPSE_WINDOW) {
            let (steps0, t0) = self.window;
            self.window = (self.steps, t_new);
            if t0.is_finite() {
                let mean_h = (t_new - t0) / (self.steps - steps0) as f64;
                let needed = (t_end - t_new) / mean_h;
                let left = (self.max_steps - self.steps) as f64;
                if needed > COLLAPSE_MARGIN * left {
                    return Err(StepError::Collapsed {
                        t: t_new,
                        t_end,
                        h: mean_h,
                        needed,
                        steps: self.max_steps,
                    });
                }
            }
        }
        Ok(())
    }
}

/// Steps `(t, x)` forward to `t_end`. On error `(t, x)` hold the last good state.
///
/// # Errors
/// The first step that fails.
pub fn advance<const N: usize, F: VectorField<N>, I: Integrator<N>>(
    f: &F,
    integrator: &mut I,
    t: &mut f64,
    x: &mut Vector<N>,
    t_end: f64,
) -> Result<(), StepError> {
    advance_guarded(
        f,
        integrator,
        t,
        x,
        t_end,
        u64::MAX,
        &mut Guard::unlimited(),
        |_, _| {},
    )
    .map(|_| ())
}

/// Steps `(t, x)` towards `t_end`, taking at most `max_steps` steps in this call,
/// checking each with `guard` and calling `on_step(t, x)` after it. Returns
/// whether `t_end` was reached.
///
/// # Errors
/// The first step that fails or that the guard refuses; `(t, x)` hold the last
/// good state.
#[expect(
    clippy::too_many_arguments,
    reason = "the state, its target and the limits are all the caller's"
)]
pub fn advance_guarded<const N: usize, F: VectorField<N>, I: Integrator<N>>(
    f: &F,
    integrator: &mut I,
    t: &mut f64,
    x: &mut Vector<N>,
    t_end: f64,
    max_steps: u64,
    guard: &mut Guard<'_, N>,
    mut on_step: impl FnMut(f64, &Vector<N>),
) -> Result<bool, StepError> {
    for _ in 0..max_steps {
        if *t >= t_end {
            return Ok(true);
        }
        let remaining = t_end - *t;
        let step = integrator.step(f, *t, x, remaining)?;
        let mut next = step.x;
        f.project(&mut next);
        // Land exactly on t_end when the step was clipped to it.
        let t_new = if step.h >= remaining {
            t_end
        } else {
            *t + step.h
        };
        guard.check(*t, step.h, t_new, &next, t_end)?;
        *x = next;
        *t = t_new;
        on_step(*t, x);
    }
    Ok(*t >= t_end)
}

/// Integrates from `x0` at `t = 0` and calls `out(t, x)` at each of `times`
/// (non-decreasing, non-negative).
///
/// # Errors
/// The first step that fails; samples before it have been emitted.
pub fn sample<const N: usize, F: VectorField<N>, I: Integrator<N>>(
    f: &F,
    integrator: &mut I,
    x0: &Vector<N>,
    times: &[f64],
    out: impl FnMut(f64, &Vector<N>),
) -> Result<(), StepError> {
    sample_guarded(f, integrator, x0, times, &mut Guard::unlimited(), out)
}

/// [`sample`], with every step checked by `guard`.
///
/// # Errors
/// The first step that fails or that the guard refuses; samples before it have
/// been emitted.
pub fn sample_guarded<const N: usize, F: VectorField<N>, I: Integrator<N>>(
    f: &F,
    integrator: &mut I,
    x0: &Vector<N>,
    times: &[f64],
    guard: &mut Guard<'_, N>,
    mut out: impl FnMut(f64, &Vector<N>),
) -> Result<(), StepError> {
    let mut t = 0.0;
    let mut x = *x0;
    let mut next = 0;
    while next < times.len() && times[next] <= t {
        out(times[next], &x);
        next += 1;
    }
    let Some(&t_last) = times.last() else {
        return Ok(());
    };
    let dense = integrator.has_dense_output();
    while next < times.len() {
        let h_max = if dense { t_last - t } else { times[next] - t };
        let step = integrator.step(f, t, &x, h_max)?;
        let t_new = if step.h >= h_max {
            t + h_max
        } else {
            t + step.h
        };
        let mut x_new = step.x;
        f.project(&mut x_new);
        guard.check(t, step.h, t_new, &x_new, t_last)?;
        while next < times.len() && times[next] <= t_new {
            let ts = times[next];
            let mut value = match integrator.dense_with(f, (ts - t) / step.h) {
                Some(v) if ts < t_new => v,
                _ => step.x,
            };
            f.project(&mut value);
            out(ts, &value);
            next += 1;
        }
        x = x_new;
        t = t_new;
    }
    Ok(())
}
