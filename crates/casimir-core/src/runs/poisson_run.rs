//! A run of a system on ℝⁿ ([`crate::systems::poisson`]) sampled at given
//! times, with the rigid body's driver ([`crate::trajectory::sample_guarded`],
//! with the energy watch).
//!
//! The dimension is known only at run time and the integrators are generic
//! over it, so every system runs in ℝ⁹ ([`MAX_VARS`]): its `n` numbers, then
//! zeros whose derivatives are zero (one instance of each integrator where
//! one per `n` cost the page 0.02 MB of its gzipped module). That is the same
//! run as in ℝⁿ: the padded components add nothing to the adaptive
//! methods' error sums, and their root-mean-square norms divide by the
//! dimension, so `rtol` and `atol` are scaled by `√(n/9)` to divide by `n`
//! again (the initial-step estimate of DOP853 likewise); the Gauss methods'
//! iterations use the largest component, which the zeros never are; RK4
//! has no norm.

use crate::base::error::StepError;
use crate::base::vector::Vector;
use crate::dissipation::system::{PaperParts, VectorField};
use crate::integrators::trajectory::{ENERGY_DRIFT_BOUND, EnergyWatch, Guard, sample_guarded};
use crate::integrators::{Integrator, Method, Work};
use crate::systems::poisson::{MAX_VARS, PoissonSystem};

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
    if x0.len() != system.dim() {
        return PoissonRun {
            rows: Vec::new(),
            error: Some(StepError::NonFinite { t: 0.0 }),
            work: Work::default(),
        };
    }
    run(system, x0, padded(method, x0.len()), times, max_steps)
}

/// How long [`scan_level`] follows the start before seeding Newton's method
/// from where it ends.
pub const LEVEL_SCAN_T: f64 = 400.0;

/// The critical points of `C` on a start's level, and the run that seeded
/// them.
#[derive(Clone, Debug)]
pub struct LevelScan {
    /// The critical points, sorted by `C` (the list `casimir check` prints
    /// and numbers, the app's).
    pub critical: Vec<crate::systems::poisson::equilibria::Critical>,
    /// Where the run from the start is at [`LEVEL_SCAN_T`] (none if it
    /// failed).
    pub end: Option<PoissonSample>,
    /// Why the run stopped early, if it did.
    pub error: Option<StepError>,
}

/// The critical points of `C` on the level of `x0`, found from `x0`, from a
/// cube around it and from where the run from it ends (DOP853 at rtol 1e-11
/// to [`LEVEL_SCAN_T`]): the point a start comes to rest at is listed even
/// where the cube's seeds miss it (the heavy top's second Staude rotation).
/// The command line and the app both take this list, so an `eq<k>` names
/// the same point in both.
#[must_use]
pub fn scan_level(system: &PoissonSystem, x0: &[f64]) -> LevelScan {
    let method = Method::Dop853 {
        rtol: 1e-11,
        atol: 1e-13,
    };
    let run = sample_poisson(system, x0, method, &[0.0, LEVEL_SCAN_T], 50_000_000);
    let end = run.rows.last().filter(|_| run.error.is_none()).cloned();
    let seeds: Vec<Vec<f64>> = end.iter().map(|r| r.x.clone()).collect();
    LevelScan {
        critical: system.critical_points(x0, &seeds),
        end,
        error: run.error,
    }
}

/// A system of `n ≤ 9` variables as a field on ℝ⁹: its field in the first
/// `n` components, 0 in the rest (what every integrator advances).
#[derive(Clone, Copy, Debug)]
pub struct Padded<'a> {
    system: &'a PoissonSystem,
    n: usize,
}

impl<'a> Padded<'a> {
    /// `system` in ℝ⁹.
    #[must_use]
    pub fn new(system: &'a PoissonSystem) -> Self {
        Self {
            system,
            n: system.dim(),
        }
    }
}

impl VectorField<MAX_VARS> for Padded<'_> {
    fn eval(&self, x: &Vector<MAX_VARS>) -> Vector<MAX_VARS> {
        let f = self.system.field(&x[..self.n]);
        std::array::from_fn(|i| if i < self.n { f[i] } else { 0.0 })
    }

    fn paper_parts(&self) -> Option<&dyn PaperParts<MAX_VARS>> {
        Some(self)
    }
}

/// A gradient of ℝⁿ padded with zeros into ℝ⁹.
fn pad(v: &[f64]) -> Vector<MAX_VARS> {
    std::array::from_fn(|i| v.get(i).copied().unwrap_or(0.0))
}

impl PaperParts<MAX_VARS> for Padded<'_> {
    fn variables(&self) -> usize {
        self.n
    }
    fn dissipation_gain(&self) -> f64 {
        self.system.gain
    }
    fn h_value(&self, x: &Vector<MAX_VARS>) -> f64 {
        self.system.energy(&x[..self.n])
    }
    fn h_gradient(&self, x: &Vector<MAX_VARS>) -> Vector<MAX_VARS> {
        pad(&self.system.grad_energy(&x[..self.n]))
    }
    fn c_value(&self, x: &Vector<MAX_VARS>) -> f64 {
        self.system.casimir(&x[..self.n])
    }
    fn c_gradient(&self, x: &Vector<MAX_VARS>) -> Vector<MAX_VARS> {
        pad(&self.system.grad_casimir(&x[..self.n]))
    }
    fn kept(&self) -> usize {
        self.system.kept()
    }
    fn k_value(&self, j: usize, x: &Vector<MAX_VARS>) -> f64 {
        self.system.kept_value(j, &x[..self.n])
    }
    fn k_gradient(&self, j: usize, x: &Vector<MAX_VARS>) -> Vector<MAX_VARS> {
        pad(&self.system.grad_kept(j, &x[..self.n]))
    }
    fn poisson_apply(&self, x: &Vector<MAX_VARS>, v: &Vector<MAX_VARS>) -> Vector<MAX_VARS> {
        pad(&self.system.poisson(&x[..self.n], &v[..self.n]))
    }
}

/// `method` with its tolerances scaled for a run of `n` variables in ℝ⁹
/// (module docs).
pub fn padded(method: Method, n: usize) -> Method {
    let c = (n as f64 / MAX_VARS as f64).sqrt();
    match method {
        Method::Dp54 { rtol, atol } => Method::Dp54 {
            rtol: rtol * c,
            atol: atol * c,
        },
        Method::Dop853 { rtol, atol } => Method::Dop853 {
            rtol: rtol * c,
            atol: atol * c,
        },
        other => other,
    }
}

fn run(
    system: &PoissonSystem,
    x0: &[f64],
    method: Method,
    times: &[f64],
    max_steps: u64,
) -> PoissonRun {
    let n = x0.len();
    let start: Vector<MAX_VARS> = std::array::from_fn(|i| x0.get(i).copied().unwrap_or(0.0));
    let field = Padded::new(system);
    let mut integrator = method.build::<MAX_VARS>();
    let energy = |x: &Vector<MAX_VARS>| system.energy(&x[..n]);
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
            rows.push(PoissonSample::of(system, t, &x[..n]));
        },
    );
    PoissonRun {
        rows,
        error: outcome.err(),
        work: integrator.work(),
    }
}
