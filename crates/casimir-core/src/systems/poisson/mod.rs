//! Any Hamilton–Poisson system on ℝⁿ (2 ≤ n ≤ 9), typed as formulas: a
//! Poisson matrix `Π(x)` entry by entry (or one of the Lie–Poisson
//! structures of [`Algebra`]), a Hamiltonian `H`, the Casimir `C` to
//! dissipate and the Casimirs `K₁ … K_m` to keep.
//!
//! # The dissipation with kept Casimirs
//! ```text
//! ẋ = Π∇H + k·G∇C,    G = −‖∇H‖²·P,
//! P = the orthogonal projector onto span{∇H, ∇K₁, …, ∇K_m}^⊥
//! ```
//! With `m = 0`, `−‖∇H‖²P v = ∇H(∇H·v) − ‖∇H‖²v`: the paper's `G`. `P` is
//! symmetric, idempotent and kills `∇H` and every `∇Kⱼ`, so
//! `Ḣ = ∇H·Π∇H − k‖∇H‖²(P∇H)·∇C = 0`, `K̇ⱼ = −(Π∇Kⱼ)·∇H − k‖∇H‖²(P∇Kⱼ)·∇C = 0`
//! and `Ċ = −k‖∇H‖²‖P∇C‖² ≤ 0` (using `∇C·Π∇H = −(Π∇C)·∇H = 0`). `P` is
//! built by Gram–Schmidt on `∇H, ∇K₁, …` at each point ([`crate::base::linalg`]).
//!
//! # Compiling
//! [`PoissonSpec::compile`] parses every formula in the named variables and
//! then tests the structure numerically at sample points
//! ([`structure`]): `Π` antisymmetric, the Jacobi identity, `Π∇C = 0` and
//! `Π∇Kⱼ = 0`; the first failure is refused with the point where it fails.
//! Gradients are exact (forward mode, [`DualOf`]); the field takes the
//! state as a slice of its `n` numbers ([`crate::poisson_run`] lends it to
//! the integrators in ℝ⁹).

mod block;
pub mod equilibria;
pub mod presets;
pub mod structure;
#[cfg(test)]
mod tests;

pub use block::FieldScratch;
pub use structure::Algebra;

use crate::base::expr::{DualOf, Formula, FormulaError, Names, QuadraticN};
use crate::base::linalg;

/// The fewest variables a system on ℝⁿ may have.
pub const MIN_VARS: usize = 2;
/// The most variables a system on ℝⁿ may have.
pub const MAX_VARS: usize = 9;

/// A formula's value and exact gradient in up to [`MAX_VARS`] variables.
pub type Grad = DualOf<MAX_VARS>;

/// Which part of a [`PoissonSpec`] a problem is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Where {
    /// The list of variables.
    Variables,
    /// The Poisson matrix (an entry, a row, or the structure).
    Poisson,
    /// The Hamiltonian.
    Hamiltonian,
    /// The dissipated Casimir.
    Casimir,
    /// The `j`-th kept Casimir (0-based).
    Keep(usize),
    /// A parameter.
    Parameter,
}

/// Why a system on ℝⁿ was refused: where, and a sentence a person can act on.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct PoissonError {
    /// Which part.
    pub part: Where,
    /// What is wrong.
    pub message: String,
}

impl PoissonError {
    fn new(part: Where, message: impl Into<String>) -> Self {
        Self {
            part,
            message: message.into(),
        }
    }
}

/// The text of a system on ℝⁿ.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PoissonSpec {
    /// The variables' names, in order.
    pub variables: Vec<String>,
    /// `Π(x)`, row by row: each entry a formula in the variables.
    pub rows: Vec<Vec<String>>,
    /// `H`.
    pub hamiltonian: String,
    /// The Casimir `C` the dissipation is built from.
    pub casimir: String,
    /// The Casimirs `K₁ … K_m` the dissipation keeps.
    pub keep: Vec<String>,
    /// Named parameters of the formulas.
    pub parameters: Vec<(String, f64)>,
}

/// Splits `"ROW1; ROW2; …"` with entries separated by `,` (each trimmed).
#[must_use]
pub fn parse_rows(text: &str) -> Vec<Vec<String>> {
    text.split(';')
        .map(|row| row.split(',').map(|e| e.trim().to_owned()).collect())
        .collect()
}

/// Names a variable or parameter may not take: the constants and the functions.
const RESERVED: [&str; 12] = [
    "pi", "e", "sqrt", "exp", "ln", "sin", "cos", "tan", "sinh", "cosh", "tanh", "abs",
];

fn is_name(name: &str) -> bool {
    name.chars()
        .next()
        .is_some_and(|c| c.is_alphabetic() || c == '_')
        && name.chars().all(|c| c.is_alphanumeric() || c == '_')
}

impl PoissonSpec {
    /// The system with one of the Lie–Poisson structures of [`Algebra`]
    /// (its own variables).
    #[must_use]
    pub fn with_algebra(
        algebra: Algebra,
        hamiltonian: &str,
        casimir: &str,
        keep: &[&str],
        parameters: &[(String, f64)],
    ) -> Self {
        Self {
            variables: algebra.variables().iter().map(|&v| v.to_owned()).collect(),
            rows: algebra.rows(),
            hamiltonian: hamiltonian.to_owned(),
            casimir: casimir.to_owned(),
            keep: keep.iter().map(|&k| k.to_owned()).collect(),
            parameters: parameters.to_vec(),
        }
    }

    fn check_names(&self) -> Result<(), PoissonError> {
        let n = self.variables.len();
        if !(MIN_VARS..=MAX_VARS).contains(&n) {
            return Err(PoissonError::new(
                Where::Variables,
                format!("{n} variables; casimir takes {MIN_VARS} to {MAX_VARS}"),
            ));
        }
        for (i, v) in self.variables.iter().enumerate() {
            let problem = if !is_name(v) {
                Some(format!(
                    "'{v}' is not a name (a letter followed by letters, digits or _)"
                ))
            } else if RESERVED.contains(&v.as_str()) {
                Some(format!("'{v}' is a constant or a function, not a variable"))
            } else if self.variables[..i].contains(v) {
                Some(format!("'{v}' is named twice"))
            } else {
                None
            };
            if let Some(message) = problem {
                return Err(PoissonError::new(Where::Variables, message));
            }
        }
        for (i, (name, value)) in self.parameters.iter().enumerate() {
            let problem = if !is_name(name) {
                Some(format!("'{name}' is not a parameter name"))
            } else if RESERVED.contains(&name.as_str()) || self.variables.contains(name) {
                Some(format!(
                    "'{name}' is a variable, constant or function, not a parameter name"
                ))
            } else if self.parameters[..i].iter().any(|(n, _)| n == name) {
                Some(format!("'{name}' is given twice"))
            } else if !value.is_finite() {
                Some(format!("{name} = {value} is not a finite number"))
            } else {
                None
            };
            if let Some(message) = problem {
                return Err(PoissonError::new(Where::Parameter, message));
            }
        }
        Ok(())
    }

    /// Refuses a parameter none of the formulas uses (checked once they
    /// compile, so that a formula's own error is said first).
    fn check_parameters_used(&self) -> Result<(), PoissonError> {
        let mut sources: Vec<&str> = vec![&self.hamiltonian, &self.casimir];
        sources.extend(self.keep.iter().map(String::as_str));
        sources.extend(self.rows.iter().flatten().map(String::as_str));
        let (unused, used) = crate::base::expr::unused_parameters(&self.parameters, &sources);
        match unused.first() {
            Some(name) => Err(PoissonError::new(
                Where::Parameter,
                format!(
                    "'{name}' is not in the formulas (Π, H, C or a kept Casimir; {})",
                    crate::systems::custom::uses(&used)
                ),
            )),
            None => Ok(()),
        }
    }

    /// Compiles the formulas and tests the structure (see the module docs).
    ///
    /// # Errors
    /// The first problem: a bad name, a matrix of the wrong shape, a formula
    /// that does not compile, or a structure test that fails at a sample point.
    pub fn compile(&self, gain: f64) -> Result<PoissonSystem, PoissonError> {
        self.check_names()?;
        let n = self.variables.len();
        if self.rows.len() != n {
            return Err(PoissonError::new(
                Where::Poisson,
                format!(
                    "{} rows; Π must be {n} × {n}, a row per variable ({})",
                    self.rows.len(),
                    self.variables.join(", ")
                ),
            ));
        }
        if let Some((i, row)) = self.rows.iter().enumerate().find(|(_, r)| r.len() != n) {
            return Err(PoissonError::new(
                Where::Poisson,
                format!(
                    "row {} of Π has {} entries; every row needs {n}, one per variable ({})",
                    i + 1,
                    row.len(),
                    self.variables.join(", ")
                ),
            ));
        }
        let names = Names::list(&self.variables, &self.parameters);
        let parse = |part: Where, label: &str, text: &str| {
            Formula::parse(text, &names).map_err(|e: FormulaError| {
                PoissonError::new(part, format!("{label} = {text:?}: {e}"))
            })
        };
        let mut entries = Vec::with_capacity(n * n);
        for (i, row) in self.rows.iter().enumerate() {
            for (j, text) in row.iter().enumerate() {
                let f = parse(Where::Poisson, &format!("Π[{}][{}]", i + 1, j + 1), text)?;
                entries.push(Entry::of(f));
            }
        }
        let plan = block::plan(&entries, n);
        let h = parse(Where::Hamiltonian, "H", &self.hamiltonian)?;
        let c = parse(Where::Casimir, "C", &self.casimir)?;
        let keep: Vec<Formula> = self
            .keep
            .iter()
            .enumerate()
            .map(|(j, k)| parse(Where::Keep(j), &format!("K{}", j + 1), k))
            .collect::<Result<_, _>>()?;
        let quadratics = [&h, &c]
            .into_iter()
            .chain(&keep)
            .map(QuadraticN::of)
            .collect();
        let system = PoissonSystem {
            names: self.variables.clone(),
            entries,
            plan,
            quadratics,
            h,
            c,
            keep,
            gain,
        };
        self.check_parameters_used()?;
        structure::check(&system)?;
        Ok(system)
    }
}

/// One entry of `Π`: most are `0` or a constant, and cost nothing.
#[derive(Clone, Debug, PartialEq)]
enum Entry {
    Constant(f64),
    Formula(Box<Formula>),
}

impl Entry {
    fn of(f: Formula) -> Self {
        if f.is_constant() {
            Entry::Constant(f.eval::<f64>(&[]))
        } else {
            Entry::Formula(Box::new(f))
        }
    }

    fn value(&self, x: &[f64]) -> f64 {
        match self {
            Entry::Constant(c) => *c,
            Entry::Formula(f) => f.eval::<f64>(x),
        }
    }

    fn gradient(&self, x: &[f64]) -> Grad {
        match self {
            Entry::Constant(c) => Grad {
                v: *c,
                g: [0.0; MAX_VARS],
            },
            Entry::Formula(f) => f.eval::<Grad>(x),
        }
    }
}

/// An entry of `Π` as compiled ([`PoissonSystem::entry_form`]).
#[derive(Clone, Copy, Debug)]
pub enum EntryForm<'a> {
    /// A constant (most entries: `0`).
    Constant(f64),
    /// A formula in the variables.
    Formula(&'a Formula),
}

/// A compiled system on ℝⁿ with dissipation gain `k`.
#[derive(Clone, Debug, PartialEq)]
pub struct PoissonSystem {
    names: Vec<String>,
    /// `Π`, row-major.
    entries: Vec<Entry>,
    /// `Π`'s nonzero entries as the block field takes them, row-major
    /// (made once, from `entries`).
    plan: Vec<block::Term>,
    /// `H`, `C` and each kept `Kⱼ` as quadratic forms where they are of
    /// degree ≤ 2 (made once; the block field's fast path).
    quadratics: Vec<Option<QuadraticN>>,
    h: Formula,
    c: Formula,
    keep: Vec<Formula>,
    /// The dissipation gain `k ≥ 0`.
    pub gain: f64,
}

/// The pieces of the field at one point, for the §2 checks.
#[derive(Clone, Debug, PartialEq)]
pub struct Pieces {
    /// `∇H`.
    pub grad_h: Vec<f64>,
    /// `∇C`.
    pub grad_c: Vec<f64>,
    /// `∇Kⱼ`.
    pub grad_k: Vec<Vec<f64>>,
    /// `Π∇H`.
    pub hamiltonian_part: Vec<f64>,
    /// `G∇C = −‖∇H‖²P∇C`.
    pub dissipation: Vec<f64>,
}

impl PoissonSystem {
    /// `n`.
    #[must_use]
    pub fn dim(&self) -> usize {
        self.names.len()
    }

    /// The variables' names.
    #[must_use]
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// How many Casimirs are kept.
    #[must_use]
    pub fn kept(&self) -> usize {
        self.keep.len()
    }

    /// The formulas as typed: `H`, `C`, then the kept `Kⱼ`.
    #[must_use]
    pub fn sources(&self) -> Vec<&str> {
        [self.h.source(), self.c.source()]
            .into_iter()
            .chain(self.keep.iter().map(Formula::source))
            .collect()
    }

    /// `H(x)`.
    #[must_use]
    pub fn energy(&self, x: &[f64]) -> f64 {
        self.h.eval::<f64>(x)
    }

    /// `C(x)`.
    #[must_use]
    pub fn casimir(&self, x: &[f64]) -> f64 {
        self.c.eval::<f64>(x)
    }

    /// `K₁(x) … K_m(x)`.
    #[must_use]
    pub fn kept_values(&self, x: &[f64]) -> Vec<f64> {
        self.keep.iter().map(|k| k.eval::<f64>(x)).collect()
    }

    /// `Π(x)` entry `(i, j)`.
    #[must_use]
    pub fn entry(&self, x: &[f64], i: usize, j: usize) -> f64 {
        self.entries[i * self.dim() + j].value(x)
    }

    fn entry_gradient(&self, x: &[f64], i: usize, j: usize) -> Grad {
        self.entries[i * self.dim() + j].gradient(x)
    }

    /// The compiled formulas `H`, `C` and the kept `Kⱼ`, for a compiler to
    /// another language (the GPU's WGSL).
    #[must_use]
    pub fn formulas(&self) -> (&Formula, &Formula, &[Formula]) {
        (&self.h, &self.c, &self.keep)
    }

    /// Entry `(i, j)` of `Π` as compiled.
    #[must_use]
    pub fn entry_form(&self, i: usize, j: usize) -> EntryForm<'_> {
        match &self.entries[i * self.dim() + j] {
            Entry::Constant(c) => EntryForm::Constant(*c),
            Entry::Formula(f) => EntryForm::Formula(f),
        }
    }

    /// `Π(x)v`.
    #[must_use]
    pub fn poisson(&self, x: &[f64], v: &[f64]) -> Vec<f64> {
        let n = self.dim();
        (0..n)
            .map(|i| (0..n).map(|j| self.entry(x, i, j) * v[j]).sum())
            .collect()
    }

    /// `∇H(x)` alone (what a top's angular velocity `Ω = ∂H/∂Π` needs).
    #[must_use]
    pub fn grad_energy(&self, x: &[f64]) -> Vec<f64> {
        Self::gradient(&self.h, x, self.dim())
    }

    /// `∇C(x)`.
    #[must_use]
    pub fn grad_casimir(&self, x: &[f64]) -> Vec<f64> {
        Self::gradient(&self.c, x, self.dim())
    }

    /// `Kⱼ(x)`.
    #[must_use]
    pub fn kept_value(&self, j: usize, x: &[f64]) -> f64 {
        self.keep[j].eval::<f64>(x)
    }

    /// `∇Kⱼ(x)`.
    #[must_use]
    pub fn grad_kept(&self, j: usize, x: &[f64]) -> Vec<f64> {
        Self::gradient(&self.keep[j], x, self.dim())
    }

    pub(crate) fn gradient(f: &Formula, x: &[f64], n: usize) -> Vec<f64> {
        f.eval::<Grad>(x).g[..n].to_vec()
    }

    /// Every piece of the field at `x`.
    #[must_use]
    pub fn pieces(&self, x: &[f64]) -> Pieces {
        let n = self.dim();
        let grad_h = Self::gradient(&self.h, x, n);
        let grad_c = Self::gradient(&self.c, x, n);
        let grad_k: Vec<Vec<f64>> = self.keep.iter().map(|k| Self::gradient(k, x, n)).collect();
        let hamiltonian_part = self.poisson(x, &grad_h);
        let dissipation = self.apply_g(&grad_h, &grad_k, &grad_c);
        Pieces {
            grad_h,
            grad_c,
            grad_k,
            hamiltonian_part,
            dissipation,
        }
    }

    /// `G v = −‖∇H‖²·P v`, `P` the projector onto span{∇H, ∇K…}^⊥.
    #[must_use]
    pub fn apply_g(&self, grad_h: &[f64], grad_k: &[Vec<f64>], v: &[f64]) -> Vec<f64> {
        let spanning: Vec<Vec<f64>> = std::iter::once(grad_h.to_vec())
            .chain(grad_k.iter().cloned())
            .collect();
        let basis = linalg::orthonormal(&spanning);
        let norm2 = linalg::dot(grad_h, grad_h);
        linalg::project_out(&basis, v)
            .into_iter()
            .map(|p| -norm2 * p)
            .collect()
    }

    /// `ẋ = Π∇H + k·G∇C` at `x`.
    #[must_use]
    pub fn field(&self, x: &[f64]) -> Vec<f64> {
        let p = self.pieces(x);
        p.hamiltonian_part
            .iter()
            .zip(&p.dissipation)
            .map(|(a, b)| a + self.gain * b)
            .collect()
    }

    /// `(dH/dt, dC/dt, dKⱼ/dt)` along the field at `x`, each `∇F·ẋ`, and the
    /// rate the module docs predict for `C`, `−k‖∇H‖²‖P∇C‖²`.
    #[must_use]
    pub fn rates(&self, x: &[f64]) -> Rates {
        let p = self.pieces(x);
        let f = self.field(x);
        let predicted = self.gain * linalg::dot(&p.grad_c, &p.dissipation);
        Rates {
            h: linalg::dot(&p.grad_h, &f),
            c: linalg::dot(&p.grad_c, &f),
            k: p.grad_k.iter().map(|g| linalg::dot(g, &f)).collect(),
            c_predicted: predicted,
        }
    }
}

/// The rates of the first integrals along the field at one point.
#[derive(Clone, Debug, PartialEq)]
pub struct Rates {
    /// `dH/dt` (zero).
    pub h: f64,
    /// `dC/dt` (≤ 0).
    pub c: f64,
    /// `dKⱼ/dt` (zero).
    pub k: Vec<f64>,
    /// `k·∇C·G∇C = −k‖∇H‖²‖P∇C‖²`.
    pub c_predicted: f64,
}
