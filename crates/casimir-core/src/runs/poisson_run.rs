//! A run of a system on ℝⁿ ([`crate::systems::poisson`]) sampled at given
//! times: the dimension is known only at run time, the integrators are
//! generic over it, so [`sample_poisson`] picks the instance for `n` (2 to
//! 9) once and the rest is the rigid body's driver
//! ([`crate::trajectory::sample_guarded`], with the energy watch).

use crate::base::error::StepError;
use crate::integrators::trajectory::{ENERGY_DRIFT_BOUND, EnergyWatch, Guard, sample_guarded};
use crate::integrators::{Integrator, Method, Work};
use crate::systems::poisson::{FieldOf, PoissonSystem};

/// One sample of a run on ℝⁿ.
#[derive(Clone, Debug, PartialEq)]
pub struct PoissonSample {
    /// The time.
    pub t: f64,
    /// The state.
    pub x: Vec<f64>,
    /// `H`.
    pub h: f64,
    /// `C`.
    pub c: f64,
    /// The kept Casimirs.
    pub k: Vec<f64>,
}

impl PoissonSample {
    fn of(system: &PoissonSystem, t: f64, x: &[f64]) -> Self {
        Self {
            t,
            x: x.to_vec(),
            h: system.energy(x),
            c: system.casimir(x),
            k: system.kept_values(x),
        }
    }

    /// Whether every number in it is finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.x
            .iter()
            .chain(&self.k)
            .chain(&[self.t, self.h, self.c])
            .all(|v| v.is_finite())
    }
}

/// A finished (or stopped) run on ℝⁿ.
#[derive(Clone, Debug, PartialEq)]
pub struct PoissonRun {
    /// The samples written.
    pub rows: Vec<PoissonSample>,
    /// The step error that ended the run early, if any.
    pub error: Option<StepError>,
    /// The integrator's work.
    pub work: Work,
}

/// Integrates `system` from `x0` with `method` and samples it at `times`
/// (ascending), at most `max_steps` steps. `x0` has `system.dim()` numbers
/// (the caller checks; a start of another length gives no rows and a
/// non-finite-state error at t = 0).
#[must_use]
pub fn sample_poisson(
    system: &PoissonSystem,
    x0: &[f64],
    method: Method,
    times: &[f64],
    max_steps: u64,
) -> PoissonRun {
    macro_rules! dispatch {
        ($($n:literal)*) => {
            match x0.len() {
                $($n => run::<$n>(system, x0, method, times, max_steps),)*
                _ => PoissonRun {
                    rows: Vec::new(),
                    error: Some(StepError::NonFinite { t: 0.0 }),
                    work: Work::default(),
                },
            }
        };
    }
    if x0.len() != system.dim() {
        return PoissonRun {
            rows: Vec::new(),
            error: Some(StepError::NonFinite { t: 0.0 }),
            work: Work::default(),
        };
    }
    dispatch!(2 3 4 5 6 7 8 9)
}

fn run<const N: usize>(
    system: &PoissonSystem,
    x0: &[f64],
    method: Method,
    times: &[f64],
    max_steps: u64,
) -> PoissonRun {
    let start: [f64; N] = std::array::from_fn(|i| x0[i]);
    let field = FieldOf::<N>(system);
    let mut integrator = method.build::<N>();
    let energy = |x: &[f64; N]| system.energy(x);
    let h0 = system.energy(x0);
    let mut guard = Guard::new(max_steps).with_energy(EnergyWatch {
        energy: &energy,
        h0,
        bound: ENERGY_DRIFT_BOUND,
    });
    let mut rows = Vec::with_capacity(times.len());
    let outcome = sample_guarded(
        &field,
        &mut integrator,
        &start,
        times,
        &mut guard,
        |t, x| {
            rows.push(PoissonSample::of(system, t, x));
        },
    );
    PoissonRun {
        rows,
        error: outcome.err(),
        work: integrator.work(),
    }
}
