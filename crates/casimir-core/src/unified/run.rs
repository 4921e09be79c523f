//! One run of any [`System`], sampled at given times: [`simulate`] returns a
//! [`Trajectory`] of columns (`t`, the state, `H`, `C`, the kept Casimirs,
//! the rigid body's `L` and attitude), the integrator's work, and what
//! stopped the run early.
//!
//! Each kind runs on the driver the CLI has always used for it, so the rows
//! are the CLI's to the last bit: the rigid body in ℝ⁷ with its attitude
//! through [`sample_guarded`] (the energy watch on), a typed system through
//! [`Simulation::custom`] advanced to each sample time, a system on ℝⁿ
//! through [`sample_poisson`] (padded to ℝ⁹). A state that overflows double
//! precision ends the rows before it, with the time it happened.

use crate::base::error::{ParameterError, StepError};
use crate::integrators::trajectory::{ENERGY_DRIFT_BOUND, EnergyWatch, Guard, sample_guarded};
use crate::integrators::{Integrator, Method, Work};
use crate::runs::attitude::{WithAttitude, join};
use crate::runs::poisson_run::{PoissonSample, sample_poisson};
use crate::runs::simulation::{Sample, Setting, Simulation, observe};
use crate::unified::system::{Kind, System, three};

/// A run's samples, column by column (rows × columns, row-major where a
/// column has several numbers a row).
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// The kind of system that ran.
    pub kind: Kind,
    /// The variables' names.
    pub names: Vec<String>,
    /// The kept Casimirs' names.
    pub kept_names: Vec<String>,
    /// The sample times.
    pub t: Vec<f64>,
    /// The states, `t.len() × names.len()`, row-major.
    pub x: Vec<f64>,
    /// `H` at each sample.
    pub h: Vec<f64>,
    /// The dissipated `C` at each sample.
    pub c: Vec<f64>,
    /// The kept Casimirs, `t.len() × kept_names.len()`, row-major.
    pub k: Vec<f64>,
    /// The rigid body's Lyapunov function `L` (against the predicted
    /// limit; `None` for the other kinds, whose `L` needs a chosen
    /// equilibrium).
    pub l: Option<Vec<f64>>,
    /// The rigid body's attitude quaternion `(w, x, y, z)`, `t.len() × 4`.
    pub q: Option<Vec<f64>>,
    /// The integrator's work.
    pub work: Work,
    /// The step that could not be taken, if the run stopped on one.
    pub error: Option<StepError>,
    /// The first sample time at which an observable overflowed, if one did.
    pub overflow: Option<f64>,
}

impl Trajectory {
    /// The number of samples.
    #[must_use]
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Why the run stopped before its last sample time, in the CLI's words
    /// (`None` when it did not).
    #[must_use]
    pub fn failure(&self, method: &Method) -> Option<String> {
        if let Some(e) = &self.error {
            return Some(format!("integration stopped: {e}; {}", advice(e, method)));
        }
        let observables = match self.kind {
            Kind::RigidBody => "H, C0, C or L",
            Kind::Typed => "H, K or C",
            Kind::Poisson => {
                return self.overflow.map(|_| {
                    "integration stopped: H, C or a kept Casimir is no longer finite; the state overflows double precision".to_owned()
                });
            }
        };
        self.overflow.map(|t| {
            format!(
                "integration stopped: an observable ({observables}) is not finite at t = {t}; the state overflows double precision"
            )
        })
    }

    /// The samples of a run in ℝ³ (the rigid body's or a typed system's) as
    /// the CLI's rows: `c0` holds the kept Casimir (`C₀`, or `K`), `l` and
    /// `q` are the rigid body's (0 and the identity otherwise).
    #[must_use]
    pub fn samples(&self) -> Vec<Sample> {
        (0..self.len())
            .map(|i| Sample {
                t: self.t[i],
                x: [self.x[3 * i], self.x[3 * i + 1], self.x[3 * i + 2]],
                h: self.h[i],
                c0: self.k.get(i).copied().unwrap_or(f64::NAN),
                c: self.c[i],
                l: self.l.as_ref().map_or(0.0, |l| l[i]),
                q: self.q.as_ref().map_or([1.0, 0.0, 0.0, 0.0], |q| {
                    [q[4 * i], q[4 * i + 1], q[4 * i + 2], q[4 * i + 3]]
                }),
            })
            .collect()
    }

    /// The samples of a run on ℝⁿ as the CLI's rows.
    #[must_use]
    pub fn poisson_samples(&self) -> Vec<PoissonSample> {
        let (n, m) = (self.names.len(), self.kept_names.len());
        (0..self.len())
            .map(|i| PoissonSample {
                t: self.t[i],
                x: self.x[n * i..n * (i + 1)].to_vec(),
                h: self.h[i],
                c: self.c[i],
                k: self.k[m * i..m * (i + 1)].to_vec(),
            })
            .collect()
    }

    fn push(&mut self, t: f64, x: &[f64], h: f64, c: f64, k: &[f64]) {
        self.t.push(t);
        self.x.extend_from_slice(x);
        self.h.push(h);
        self.c.push(c);
        self.k.extend_from_slice(k);
    }

    fn push_sample(&mut self, s: &Sample, rigid: bool) {
        self.push(s.t, &s.x, s.h, s.c, &[s.c0]);
        if rigid {
            self.l.get_or_insert_with(Vec::new).push(s.l);
            self.q.get_or_insert_with(Vec::new).extend_from_slice(&s.q);
        }
    }
}

/// What to do about a failed step, naming the setting to change as the CLI's
/// flags (and the Python package's arguments) name it.
#[must_use]
pub fn advice(e: &StepError, method: &Method) -> &'static str {
    let adaptive = method.fixed_step().is_none();
    match e {
        StepError::Budget { .. } | StepError::Collapsed { .. } => {
            "raise --max-steps or shorten the run (--t-end / --t); where the step is tiny the problem is stiff, and a smaller --gain or |--x0| helps"
        }
        StepError::Stalled { .. } => "increase --dt",
        StepError::EnergyDrift { .. } | StepError::NonFinite { .. } if adaptive => {
            "tighten --rtol / --atol"
        }
        StepError::EnergyDrift { .. } | StepError::NonFinite { .. } => "reduce --dt",
        StepError::StepUnderflow { .. } => "loosen --rtol / --atol, or reduce --gain",
        StepError::NoConvergence { .. } => "reduce --dt",
        StepError::NoExactSolution { .. } => "use --case free, or another --integrator",
        StepError::NoPaperParts { .. } => "choose another --integrator",
    }
}

/// Integrates `system` from `x0` with `method`, sampled at `times`
/// (ascending, from 0), at most `max_steps` integrator steps.
///
/// # Errors
/// A setting the run cannot start from (a start of the wrong length or not
/// finite, an invalid method, the exact flow for anything but the free
/// body, a start where `H`, `C` or the field is not finite).
pub fn simulate(
    system: &System,
    x0: &[f64],
    method: Method,
    times: &[f64],
    max_steps: u64,
) -> Result<Trajectory, ParameterError> {
    let start = system
        .point(x0)
        .map_err(|_| ParameterError::State(x0.to_vec()))?;
    let mut out = Trajectory {
        kind: system.kind(),
        names: system.names(),
        kept_names: system.kept_names(),
        t: Vec::new(),
        x: Vec::new(),
        h: Vec::new(),
        c: Vec::new(),
        k: Vec::new(),
        l: None,
        q: None,
        work: Work::default(),
        error: None,
        overflow: None,
    };
    match system {
        System::RigidBody(b) => {
            let setting = Setting {
                inertia: b.inertia(),
                case: b.case(),
                gain: b.gain(),
                x0: three(&start),
                method,
            };
            rigid_body(&setting, times, max_steps, &mut out)?;
        }
        System::Typed(s, _) => {
            let setting = Setting {
                x0: three(&start),
                method,
                ..Setting::paper()
            };
            let mut sim = Simulation::custom(setting, s.clone())?;
            for &t in times {
                let budget = max_steps.saturating_sub(sim.work().steps);
                if let Err(e) = sim.advance_with(t, u64::MAX, budget, |_, _| {}) {
                    out.error = Some(e);
                    break;
                }
                let row = sim.sample();
                if ![row.h, row.c0, row.c]
                    .iter()
                    .chain(&row.x)
                    .all(|v| v.is_finite())
                {
                    out.overflow = Some(t);
                    break;
                }
                out.push_sample(&row, false);
            }
            out.work = sim.work();
        }
        System::Poisson(s, _) => {
            method.validate()?;
            if method == Method::Exact {
                return Err(ParameterError::ExactNeedsFreeBody);
            }
            let run = sample_poisson(s, &start, method, times, max_steps);
            for r in &run.rows {
                if !r.is_finite() {
                    out.overflow = Some(r.t);
                    break;
                }
                out.push(r.t, &r.x, r.h, r.c, &r.k);
            }
            out.error = run.error;
            out.work = run.work;
        }
    }
    Ok(out)
}

/// The rigid body's run as `casimir simulate` has always driven it.
fn rigid_body(
    setting: &Setting,
    times: &[f64],
    max_steps: u64,
    out: &mut Trajectory,
) -> Result<(), ParameterError> {
    let body = setting.body()?;
    let h0 = body.energy(&setting.x0);
    let field = WithAttitude(&body);
    let mut integrator = setting.method.build::<7>();
    let x0 = join(&setting.x0, &[1.0, 0.0, 0.0, 0.0]);
    let energy = |s: &crate::base::vector::Vector<7>| body.energy(&[s[0], s[1], s[2]]);
    let mut guard = Guard::new(max_steps).with_energy(EnergyWatch {
        energy: &energy,
        h0,
        bound: ENERGY_DRIFT_BOUND,
    });
    let mut overflow = None;
    let outcome = sample_guarded(
        &field,
        &mut integrator,
        &x0,
        times,
        &mut guard,
        |t, state| {
            let row = observe(&body, h0, t, state);
            if overflow.is_none() && !finite(&row) {
                overflow = Some(t);
            }
            if overflow.is_none() {
                out.push_sample(&row, true);
            }
        },
    );
    out.error = outcome.err();
    out.overflow = overflow;
    out.work = integrator.work();
    Ok(())
}

fn finite(s: &Sample) -> bool {
    s.x.iter()
        .chain(&s.q)
        .chain(&[s.t, s.h, s.c0, s.c, s.l])
        .all(|v| v.is_finite())
}
