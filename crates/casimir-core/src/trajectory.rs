//! Driving an integrator: advancing to a time, and sampling a trajectory.
//!
//! [`advance`] steps until `t_end` exactly (the last step is shortened).
//! [`sample`] emits the state at given output times: with a dense-output method
//! ([`crate::Dp54`]) it steps freely and interpolates inside each step; with a
//! fixed-step method it shortens the steps that would overshoot a sample time.
//! After every accepted step the field's [`VectorField::project`] is applied.

use crate::error::StepError;
use crate::integrators::Integrator;
use crate::system::VectorField;
use crate::vector::Vector;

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
    while *t < t_end {
        let remaining = t_end - *t;
        let step = integrator.step(f, *t, x, remaining)?;
        let mut next = step.x;
        f.project(&mut next);
        *x = next;
        // Land exactly on t_end when the step was clipped to it.
        *t = if step.h >= remaining {
            t_end
        } else {
            *t + step.h
        };
    }
    Ok(())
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
        while next < times.len() && times[next] <= t_new {
            let ts = times[next];
            let mut value = match integrator.dense((ts - t) / step.h) {
                Some(v) if ts < t_new => v,
                _ => step.x,
            };
            f.project(&mut value);
            out(ts, &value);
            next += 1;
        }
        x = step.x;
        f.project(&mut x);
        t = t_new;
    }
    Ok(())
}
