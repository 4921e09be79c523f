//! The work–precision diagram of any [`System`]: every integrator of
//! [`methods`] from one start to `t_end`, each measured by its right-hand-side
//! evaluations, its error at `t_end` against a reference and its largest
//! energy drift ([`crate::verify::precision`] does the measuring).
//!
//! The reference is the exact solution for the free rigid body and DOP853
//! at rtol 1e-14 otherwise. Each kind is measured on the field its runs use:
//! the rigid body and a typed system on ℝ³, a system on ℝⁿ padded into ℝ⁹
//! (the padding stays 0, so the error and the drift are those of its `n`
//! variables; adaptive tolerances are scaled as [`sample_poisson`] scales
//! them, so a point here is the run `casimir simulate` makes).
//!
//! [`sample_poisson`]: crate::runs::poisson_run::sample_poisson

use crate::base::error::StepError;
use crate::integrators::Method;
use crate::runs::poisson_run::{Padded, padded};
use crate::systems::poisson::MAX_VARS;
use crate::unified::system::{System, three};
use crate::verify::precision::{self, Point, measure_of, reference_of};

pub use crate::verify::precision::{STEPS, TOLERANCES, methods};

/// The end state every point is measured against.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    /// The end state, on the system's variables.
    pub x: Vec<f64>,
    /// Whether it is the exact solution (the free body) rather than DOP853.
    pub exact: bool,
}

impl Reference {
    /// What the error is measured against, in words.
    #[must_use]
    pub fn against(&self) -> &'static str {
        if self.exact {
            "the exact solution"
        } else {
            "DOP853 at rtol 1e-14"
        }
    }
}

/// The reference end state of `system` from `x0` at `t_end`.
///
/// # Errors
/// A start that is not a point of the system, equal inertias for the free
/// body, or a failed reference run.
pub fn reference(system: &System, x0: &[f64], t_end: f64) -> Result<Reference, String> {
    let x0 = system.point(x0)?;
    match system {
        System::RigidBody(b) => Ok(Reference {
            x: precision::reference(b, &three(&x0), t_end)?.to_vec(),
            exact: precision::reference_is_exact(b),
        }),
        System::Typed(s, _) => Ok(Reference {
            x: reference_of(&**s, &three(&x0), t_end)?.to_vec(),
            exact: false,
        }),
        System::Poisson(s, _) => {
            let end = reference_of(&Padded::new(s), &pad(&x0), t_end)?;
            Ok(Reference {
                x: end[..s.dim()].to_vec(),
                exact: false,
            })
        }
    }
}

/// Runs `method` on `system` from `x0` to `t_end` and measures it against
/// `reference`.
///
/// # Errors
/// The integration failed (a start that is not a point of the system is
/// reported as a non-finite state at t = 0).
pub fn measure(
    system: &System,
    x0: &[f64],
    t_end: f64,
    method: Method,
    reference: &Reference,
) -> Result<Point, StepError> {
    let x0 = system
        .point(x0)
        .map_err(|_| StepError::NonFinite { t: 0.0 })?;
    if reference.x.len() != x0.len() {
        return Err(StepError::NonFinite { t: 0.0 });
    }
    match system {
        System::RigidBody(b) => {
            precision::measure(b, &three(&x0), t_end, method, &three(&reference.x))
        }
        System::Typed(s, _) => measure_of(
            &**s,
            |x| s.energy(x),
            &three(&x0),
            t_end,
            method,
            &three(&reference.x),
        ),
        System::Poisson(s, _) => {
            let n = s.dim();
            let mut point = measure_of(
                &Padded::new(s),
                |x| s.energy(&x[..n]),
                &pad(&x0),
                t_end,
                padded(method, n),
                &pad(&reference.x),
            )?;
            // The point names the method as it was asked for.
            point.method = method;
            Ok(point)
        }
    }
}

fn pad(x: &[f64]) -> [f64; MAX_VARS] {
    std::array::from_fn(|i| x.get(i).copied().unwrap_or(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_heavy_top_converges_at_each_methods_order() {
        let (system, x0) = System::preset("heavy-top", 1.0).expect("preset");
        let r = reference(&system, &x0, 5.0).expect("reference");
        assert!(!r.exact);
        let err = |dt| {
            measure(&system, &x0, 5.0, Method::Rk4 { dt }, &r)
                .expect("rk4")
                .error
        };
        // RK4 is fourth order: halving dt divides the error by about 16.
        let ratio = err(0.02) / err(0.01);
        assert!((12.0..20.0).contains(&ratio), "ratio {ratio}");
        let p = measure(&system, &x0, 5.0, Method::Rk4 { dt: 0.01 }, &r).expect("rk4");
        // 500 steps, and at most one short step more at each of the 50
        // sample times where rounding leaves a sliver.
        assert!((500..=550).contains(&p.steps), "{}", p.steps);
        assert_eq!(p.rhs_evals, 4 * p.steps);
        assert!(p.max_drift > 0.0 && p.max_drift < 1e-8, "{}", p.max_drift);
    }

    #[test]
    fn each_kind_is_measured_on_its_own_field() {
        // The rigid body's free case against its exact solution; a typed
        // system and so(4) against DOP853: a tight DOP853 run lands within
        // 1e-9 of each reference, RK4 at a coarse step does not.
        let free = System::rigid_body([4.0, 1.5, 1.0], crate::Case::Free, 1.0).expect("body");
        let typed = System::preset("maxwell-bloch", 1.0).expect("typed");
        let so4 = System::preset("so4", 1.0).expect("so4");
        let x0 = crate::base::paper::PAPER_X0.to_vec();
        for (system, x0) in [(free, x0), typed, so4] {
            let r = reference(&system, &x0, 4.0).expect("reference");
            assert_eq!(r.exact, system.kind() == crate::unified::Kind::RigidBody);
            let tight = Method::Dop853 {
                rtol: 1e-12,
                atol: 1e-14,
            };
            let good = measure(&system, &x0, 4.0, tight, &r).expect("dop853");
            let coarse = measure(&system, &x0, 4.0, Method::Rk4 { dt: 0.4 }, &r).expect("rk4");
            assert!(good.error < 1e-9, "{:?}: {}", system.kind(), good.error);
            assert!(
                coarse.error > 100.0 * good.error,
                "{:?}: {} vs {}",
                system.kind(),
                coarse.error,
                good.error
            );
        }
    }

    #[test]
    fn a_start_off_the_system_is_refused() {
        let (system, _) = System::preset("heavy-top", 1.0).expect("preset");
        assert!(reference(&system, &[1.0, 2.0], 1.0).is_err());
        let r = Reference {
            x: vec![0.0; 6],
            exact: false,
        };
        assert!(measure(&system, &[f64::NAN; 6], 1.0, Method::Rk4 { dt: 0.1 }, &r).is_err());
    }
}
