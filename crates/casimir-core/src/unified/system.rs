//! [`System`]: the rigid body, a typed system on ℝ³ or a Poisson system on
//! ℝⁿ behind one interface: its dimension and variable names, the field
//! `Π∇H + k·G∇C`, `H`, the dissipated `C`, the kept Casimirs, the critical
//! points of `C` on a level with Theorem 3.4's verdicts, and the paper's §2
//! checks.
//!
//! Each method matches on the kind once and calls the kind's own code, so a
//! result here is the result the CLI prints for the same setting.

use std::sync::Arc;

use crate::base::error::ParameterError;
use crate::base::paper::PAPER_X0;
use crate::base::vector::Vector;
use crate::dissipation::system::VectorField;
use crate::systems::case::{AxisKind, Case};
use crate::systems::custom::{CustomSystem, Preset, SystemSpec, view_radius};
use crate::systems::poisson::presets::{POISSON_PRESETS, PoissonPreset};
use crate::systems::poisson::{PoissonSpec, PoissonSystem, structure};
use crate::systems::rigid_body::RigidBody;
use crate::verify::checks::Check;
use crate::verify::{poisson_checks, system_checks};

/// Which of the three kinds a [`System`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// The free rigid body with one of the paper's Casimir cases.
    RigidBody,
    /// A system on ℝ³ typed as formulas: `ẋ = ∇K × ∇H + k·G∇C`.
    Typed,
    /// A Poisson system on ℝⁿ with kept Casimirs.
    Poisson,
}

impl Kind {
    /// Its name, as the CLI and the page write it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::RigidBody => "rigid-body",
            Self::Typed => "typed",
            Self::Poisson => "poisson",
        }
    }
}

/// A system of any kind, with the start it comes with (a preset's, or the
/// paper's for the rigid body).
#[derive(Clone, Debug, PartialEq)]
pub enum System {
    /// The rigid body.
    RigidBody(RigidBody),
    /// A typed system on ℝ³ and its text.
    Typed(Arc<CustomSystem>, SystemSpec),
    /// A system on ℝⁿ and its text.
    Poisson(Arc<PoissonSystem>, PoissonSpec),
}

/// A critical point of `C` on the level, with Theorem 3.4's verdict.
#[derive(Clone, Debug, PartialEq)]
pub struct Critical {
    /// Where it is.
    pub x: Vec<f64>,
    /// `C` there.
    pub casimir: f64,
    /// `"stable"`, `"unstable"`, `"degenerate"`…: the verdict in words.
    pub stability: String,
    /// The eigenvalues behind the verdict (the Hessian of `ψ` on the level's
    /// tangent space; empty where the verdict is exact, as on the rigid body).
    pub eigenvalues: Vec<f64>,
}

impl From<&crate::systems::poisson::equilibria::Critical> for Critical {
    fn from(c: &crate::systems::poisson::equilibria::Critical) -> Self {
        Self {
            x: c.x.clone(),
            casimir: c.casimir,
            stability: c.stability.label().to_owned(),
            eigenvalues: c.eigenvalues.clone(),
        }
    }
}

impl System {
    /// The rigid body with inertias `inertia`, `case` and gain `k`.
    ///
    /// # Errors
    /// Inertias that are not positive and finite, or a gain that is not.
    pub fn rigid_body(inertia: [f64; 3], case: Case, gain: f64) -> Result<Self, ParameterError> {
        RigidBody::new(inertia, case, gain).map(Self::RigidBody)
    }

    /// A typed system from its text, with gain `k`.
    ///
    /// # Errors
    /// The formula that does not compile, as the CLI words it.
    pub fn typed(spec: SystemSpec, gain: f64) -> Result<Self, String> {
        let system = spec.compile(gain).map_err(|e| e.to_string())?;
        Ok(Self::Typed(Arc::new(system), spec))
    }

    /// A system on ℝⁿ from its text, with gain `k`; `Π` must pass the
    /// structure tests (skew, Jacobi, `C` and each kept `K` Casimirs).
    ///
    /// # Errors
    /// The formula or the structure test that fails, as the CLI words it.
    pub fn poisson(spec: PoissonSpec, gain: f64) -> Result<Self, String> {
        let system = spec.compile(gain).map_err(|e| e.to_string())?;
        structure::check(&system).map_err(|e| e.to_string())?;
        Ok(Self::Poisson(Arc::new(system), spec))
    }

    /// A preset of either the typed or the ℝⁿ list, and its start.
    ///
    /// # Errors
    /// A key neither list has (the message lists both).
    pub fn preset(key: &str, gain: f64) -> Result<(Self, Vec<f64>), String> {
        if let Some(p) = Preset::named(key) {
            return Ok((Self::typed(p.spec(), gain)?, p.x0.to_vec()));
        }
        if let Some(p) = PoissonPreset::named(key) {
            return Ok((Self::poisson(p.spec(), gain)?, p.x0.to_vec()));
        }
        let typed: Vec<&str> = crate::systems::custom::PRESETS
            .iter()
            .map(|p| p.key)
            .collect();
        let rn: Vec<&str> = POISSON_PRESETS.iter().map(|p| p.key).collect();
        Err(format!(
            "no preset {key:?}: typed presets are {}; presets on R^n are {}",
            typed.join(", "),
            rn.join(", ")
        ))
    }

    /// Its kind.
    #[must_use]
    pub fn kind(&self) -> Kind {
        match self {
            Self::RigidBody(_) => Kind::RigidBody,
            Self::Typed(..) => Kind::Typed,
            Self::Poisson(..) => Kind::Poisson,
        }
    }

    /// The system in a few words, for titles: `rigid body, case I`,
    /// `typed: H = …, K = …`, `H = … on x1, …, xn` (a door that knows a
    /// preset's name says that instead, as the app's `heavy-top on R^6`).
    #[must_use]
    pub fn title(&self) -> String {
        match self {
            Self::RigidBody(b) => format!("rigid body, case {}", b.case().name()),
            Self::Typed(_, spec) => {
                format!("typed: H = {}, K = {}", spec.hamiltonian, spec.casimir)
            }
            Self::Poisson(s, spec) => {
                format!("H = {} on {}", spec.hamiltonian, s.names().join(", "))
            }
        }
    }

    /// The system as a part of a file's name: `case-I`, `custom` (a typed
    /// system), `rn` (a door that knows a preset's name uses that instead).
    #[must_use]
    pub fn file_part(&self) -> String {
        match self {
            Self::RigidBody(b) => format!("case-{}", b.case().name()),
            Self::Typed(..) => "custom".to_owned(),
            Self::Poisson(..) => "rn".to_owned(),
        }
    }

    /// The rigid body, where the system is one (its case and inertias;
    /// what has a Case III Hessian).
    #[must_use]
    pub fn as_rigid_body(&self) -> Option<&RigidBody> {
        match self {
            Self::RigidBody(b) => Some(b),
            _ => None,
        }
    }

    /// The dissipation gain `k`.
    #[must_use]
    pub fn gain(&self) -> f64 {
        match self {
            Self::RigidBody(b) => b.gain(),
            Self::Typed(s, _) => s.gain,
            Self::Poisson(s, _) => s.gain,
        }
    }

    /// The number of variables.
    #[must_use]
    pub fn dim(&self) -> usize {
        match self {
            Self::Poisson(s, _) => s.dim(),
            _ => 3,
        }
    }

    /// The variables' names, as the CSV's columns name them.
    #[must_use]
    pub fn names(&self) -> Vec<String> {
        match self {
            Self::Poisson(s, _) => s.names().to_vec(),
            _ => ["x1", "x2", "x3"].map(str::to_owned).to_vec(),
        }
    }

    /// The names of the kept Casimirs' columns (`C0` for the rigid body,
    /// `K` for a typed system, `K1 … Km` on ℝⁿ).
    #[must_use]
    pub fn kept_names(&self) -> Vec<String> {
        match self {
            Self::RigidBody(_) => vec!["C0".to_owned()],
            Self::Typed(..) => vec!["K".to_owned()],
            Self::Poisson(s, _) => (1..=s.kept()).map(|j| format!("K{j}")).collect(),
        }
    }

    /// The formulas' parameters and their values (none for the rigid body
    /// built in: its inertias and case are not formulas).
    #[must_use]
    pub fn parameters(&self) -> &[(String, f64)] {
        match self {
            Self::RigidBody(_) => &[],
            Self::Typed(_, spec) => &spec.parameters,
            Self::Poisson(_, spec) => &spec.parameters,
        }
    }

    /// The start it comes with where the caller gives none: the paper's
    /// for the rigid body and a typed system (the CLI's default `--x0`).
    #[must_use]
    pub fn default_start(&self) -> Option<Vec<f64>> {
        match self {
            Self::Poisson(..) => None,
            _ => Some(PAPER_X0.to_vec()),
        }
    }

    /// `x` as a point of this system's space.
    ///
    /// # Errors
    /// The wrong length, or a number that is not finite.
    pub fn point(&self, x: &[f64]) -> Result<Vec<f64>, String> {
        if x.len() != self.dim() {
            return Err(format!(
                "{} numbers where the system has {} variables ({})",
                x.len(),
                self.dim(),
                self.names().join(", ")
            ));
        }
        if let Some(v) = x.iter().find(|v| !v.is_finite()) {
            return Err(format!("{v} is not a finite number"));
        }
        Ok(x.to_vec())
    }

    /// The field `ẋ = Π∇H + k·G∇C` (with the kept Casimirs on ℝⁿ).
    #[must_use]
    pub fn field(&self, x: &[f64]) -> Vec<f64> {
        match self {
            Self::RigidBody(b) => b.eval(&three(x)).to_vec(),
            Self::Typed(s, _) => s.eval(&three(x)).to_vec(),
            Self::Poisson(s, _) => s.field(x),
        }
    }

    /// `H(x)`.
    #[must_use]
    pub fn energy(&self, x: &[f64]) -> f64 {
        match self {
            Self::RigidBody(b) => b.energy(&three(x)),
            Self::Typed(s, _) => s.energy(&three(x)),
            Self::Poisson(s, _) => s.energy(x),
        }
    }

    /// The dissipated Casimir `C(x)`.
    #[must_use]
    pub fn casimir(&self, x: &[f64]) -> f64 {
        match self {
            Self::RigidBody(b) => b.case_casimir(&three(x)),
            Self::Typed(s, _) => s.dissipated_casimir(&three(x)),
            Self::Poisson(s, _) => s.casimir(x),
        }
    }

    /// The kept Casimirs at `x`, in the order of [`Self::kept_names`].
    #[must_use]
    pub fn kept(&self, x: &[f64]) -> Vec<f64> {
        match self {
            Self::RigidBody(_) => vec![RigidBody::standard_casimir(&three(x))],
            Self::Typed(s, _) => vec![s.poisson_casimir(&three(x))],
            Self::Poisson(s, _) => s.kept_values(x),
        }
    }

    /// The critical points of `C` on the level of `x0`, with Theorem 3.4's
    /// verdicts: the six axis ends of the rigid body (exact), a typed
    /// system's equilibria in the view cube of `x0`, the critical points on
    /// ℝⁿ found from `x0` and around it (as `casimir check` lists them).
    #[must_use]
    pub fn criticals(&self, x0: &[f64]) -> Vec<Critical> {
        match self {
            Self::RigidBody(b) => {
                let h = b.energy(&three(x0));
                b.equilibria(h)
                    .iter()
                    .map(|e| {
                        let x = e.point.to_vec();
                        Critical {
                            casimir: b.case_casimir(&e.point),
                            stability: axis_verdict(b, e.axis, h).to_owned(),
                            eigenvalues: Vec::new(),
                            x,
                        }
                    })
                    .collect()
            }
            Self::Typed(s, _) => {
                let x0 = three(x0);
                s.equilibria(s.energy(&x0), view_radius(&x0))
                    .iter()
                    .map(|e| Critical {
                        x: e.x.to_vec(),
                        casimir: s.dissipated_casimir(&e.x),
                        stability: e.stability.label().to_owned(),
                        eigenvalues: e.eigenvalues.to_vec(),
                    })
                    .collect()
            }
            Self::Poisson(s, _) => poisson_level(s, x0).iter().map(Critical::from).collect(),
        }
    }

    /// The paper's §2 claims measured on this system, at the critical points
    /// of the level of `x0` (as `casimir check` does for a typed system and
    /// on ℝⁿ; for the rigid body, on this body's six axis ends).
    #[must_use]
    pub fn checks(&self, x0: &[f64]) -> Vec<Check> {
        match self {
            Self::RigidBody(b) => {
                let h = b.energy(&three(x0));
                let points: Vec<Vector<3>> = b.equilibria(h).iter().map(|e| e.point).collect();
                system_checks::system_checks(b, &points)
            }
            Self::Typed(s, _) => {
                let x0 = three(x0);
                let points: Vec<Vector<3>> = s
                    .equilibria(s.energy(&x0), view_radius(&x0))
                    .iter()
                    .map(|e| e.x)
                    .collect();
                system_checks::system_checks(&**s, &points)
            }
            Self::Poisson(s, _) => {
                let points: Vec<Vec<f64>> = poisson_level(s, x0).into_iter().map(|c| c.x).collect();
                poisson_checks::poisson_checks(s, &points)
            }
        }
    }
}

/// The critical points on ℝⁿ as `casimir check` finds them: from the start,
/// from where the run from it ends (DOP853 at rtol 1e-11 to t = 400), and
/// from a cube around it.
#[must_use]
pub fn poisson_level(
    s: &PoissonSystem,
    x0: &[f64],
) -> Vec<crate::systems::poisson::equilibria::Critical> {
    let method = crate::integrators::Method::Dop853 {
        rtol: 1e-11,
        atol: 1e-13,
    };
    let run = crate::runs::poisson_run::sample_poisson(s, x0, method, &[0.0, 400.0], 50_000_000);
    let seeds: Vec<Vec<f64>> = match (&run.error, run.rows.last()) {
        (None, Some(end)) => vec![end.x.clone()],
        _ => Vec::new(),
    };
    s.critical_points(x0, &seeds)
}

/// Theorem 3.4 on the rigid body, exactly: on the level, `C₀` runs from
/// `I_min·h` (the minor axis) to `I_max·h` (the major axis) and
/// `dC₀/dt = k·φ′(C₀)·(x·Gx)` with `x·Gx ≤ 0`; an axis end attracts where
/// `φ′` there drives `C₀` to it, the middle axis is a saddle of `C` on the
/// level, and without dissipation nothing attracts.
fn axis_verdict(b: &RigidBody, axis: AxisKind, h: f64) -> &'static str {
    use crate::systems::custom::Stability;
    if axis == AxisKind::Middle {
        return Stability::Saddle.label();
    }
    if !b.case().is_dissipative() || h <= 0.0 {
        return Stability::Undecided.label();
    }
    let index = b.axis_index(axis);
    let slope = b.case().phi_prime(b.inertia()[index] * h, b.major_moment());
    let towards = match axis {
        AxisKind::Minor => slope > 0.0,
        _ => slope < 0.0,
    };
    if slope == 0.0 {
        Stability::Undecided.label()
    } else if towards {
        Stability::Asymptotic.label()
    } else {
        Stability::Repelling.label()
    }
}

pub(crate) fn three(x: &[f64]) -> Vector<3> {
    [x[0], x[1], x[2]]
}
