//! Any Hamilton–Poisson system on ℝ³, typed as formulas.
//!
//! Every pair of smooth functions `H`, `K` on ℝ³ gives a Hamilton–Poisson
//! system `ẋ = ∇K × ∇H`, with Poisson matrix `Π(x)v = ∇K(x) × v` and Casimir
//! `K` (`Π∇K = ∇K × ∇K = 0`). The rigid body is `K = C₀ = ½|x|²`, since
//! `x × ∇H = ∇C₀ × ∇H`. The paper's dissipation with `C = φ(K)` gives
//!
//! ```text
//! ẋ = ∇K × ∇H + k·∇H × (∇H × ∇C),     ∇C = φ'(K)∇K
//! ```
//!
//! and Lemma 2.2 holds for any `H`, `K`, `φ`: `H` is constant and `C`
//! decreases. [`CustomSystem`] compiles the three formulas
//! ([`crate::base::expr`]) and evaluates the field with exact gradients, computing
//! `∇K` once per call. [`CustomSystem::equilibria`] finds the equilibria on an
//! energy level by Newton's method and classifies each with Theorem 3.4:
//! with `ψ = H + C`, the second variation of `L` restricted to the tangent plane
//! of `H = h` is `(∇²C − λ∇²H)|_{∇H^⊥}` where `∇C = λ∇H` (the Lagrange
//! multiplier of the constraint); positive definite means a strict minimum of
//! `C` on the level, asymptotically stable there. [`PRESETS`] are systems from
//! the literature, each with its source.

use crate::base::expr::{Dual, Formula, FormulaError, Hyper, Names, gradient_pair};
use crate::base::vector::{Vector, cross, dot, norm, norm_squared};
use crate::dissipation::subject::Subject;
use crate::dissipation::system::{
    HamiltonPoisson, PaperParts, VectorField, dissipation_matrix_apply,
};

/// Which of the three formulas a problem is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// The Hamiltonian `H(x, y, z)`.
    Hamiltonian,
    /// The Casimir `K(x, y, z)` of the Poisson structure.
    Casimir,
    /// `φ(c)` in `C = φ(K)`.
    Phi,
    /// A named parameter.
    Parameter,
}

impl Part {
    /// How the part is named to a person.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Part::Hamiltonian => "H",
            Part::Casimir => "K",
            Part::Phi => "φ",
            Part::Parameter => "parameter",
        }
    }
}

/// A formula that did not compile, and which one it was.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{} = {source_text:?}: {error}", part.label())]
pub struct SystemError {
    /// Which formula.
    pub part: Part,
    /// Its text.
    pub source_text: String,
    /// The problem.
    pub error: FormulaError,
}

/// The text of a custom system: three formulas and the parameters they use.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SystemSpec {
    /// `H(x, y, z)`.
    pub hamiltonian: String,
    /// `K(x, y, z)`.
    pub casimir: String,
    /// `φ(c)`, with `C = φ(K)`; `"c"` is `C = K`.
    pub phi: String,
    /// Named parameters, in the order shown.
    pub parameters: Vec<(String, f64)>,
}

impl SystemSpec {
    /// Compiles the three formulas.
    ///
    /// # Errors
    /// The first formula that does not compile.
    pub fn compile(&self, gain: f64) -> Result<CustomSystem, SystemError> {
        self.check_parameters()?;
        let space = Names::space(&self.parameters);
        let wrap = |part, text: &str, r: Result<Formula, FormulaError>| {
            r.map_err(|error| SystemError {
                part,
                source_text: text.to_owned(),
                error,
            })
        };
        let h = wrap(
            Part::Hamiltonian,
            &self.hamiltonian,
            Formula::parse(&self.hamiltonian, &space),
        )?;
        let k = wrap(
            Part::Casimir,
            &self.casimir,
            Formula::parse(&self.casimir, &space),
        )?;
        let phi_text = if self.phi.trim().is_empty() {
            "c"
        } else {
            self.phi.as_str()
        };
        let phi = wrap(
            Part::Phi,
            phi_text,
            Formula::parse(phi_text, &Names::casimir_argument(&self.parameters)),
        )?;
        self.check_parameters_used()?;
        let identity = phi_text.trim() == "c";
        Ok(CustomSystem {
            h,
            k,
            phi: (!identity).then_some(phi),
            gain,
        })
    }
}

/// Names a parameter may not take: the variables, `c`, the constants and the functions.
pub const RESERVED: [&str; 19] = [
    "x", "y", "z", "x1", "x2", "x3", "c", "pi", "e", "sqrt", "exp", "ln", "sin", "cos", "tan",
    "sinh", "cosh", "tanh", "abs",
];

impl SystemSpec {
    /// Refuses a parameter none of the formulas uses (checked once they
    /// compile, so that a formula's own error is said first).
    fn check_parameters_used(&self) -> Result<(), SystemError> {
        let sources = [self.hamiltonian.as_str(), &self.casimir, &self.phi];
        let (unused, used) = crate::base::expr::unused_parameters(&self.parameters, &sources);
        if let Some(name) = unused.first() {
            let value = self
                .parameters
                .iter()
                .find(|(n, _)| n == name)
                .map_or(0.0, |p| p.1);
            return Err(SystemError {
                part: Part::Parameter,
                source_text: format!("{name}={value}"),
                error: FormulaError {
                    column: 0,
                    message: format!(
                        "'{name}' is not in the formulas H, K or φ ({})",
                        uses(&used)
                    ),
                },
            });
        }
        Ok(())
    }

    fn check_parameters(&self) -> Result<(), SystemError> {
        for (i, (name, value)) in self.parameters.iter().enumerate() {
            let problem = if name.is_empty()
                || !name
                    .chars()
                    .next()
                    .is_some_and(|c| c.is_alphabetic() || c == '_')
                || !name.chars().all(|c| c.is_alphanumeric() || c == '_')
            {
                Some("a parameter's name is a letter followed by letters, digits or _".to_owned())
            } else if RESERVED.contains(&name.as_str()) {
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
                return Err(SystemError {
                    part: Part::Parameter,
                    source_text: format!("{name}={value}"),
                    error: FormulaError { column: 0, message },
                });
            }
        }
        Ok(())
    }
}

/// "they use a, b" or "they use no parameter", for the unused-parameter refusal.
pub(crate) fn uses(used: &[&str]) -> String {
    if used.is_empty() {
        "they use no parameter".to_owned()
    } else {
        format!("they use {}", used.join(", "))
    }
}

/// A compiled custom system with dissipation gain `k`.
#[derive(Clone, Debug, PartialEq)]
pub struct CustomSystem {
    h: Formula,
    k: Formula,
    /// `None` is `C = K`.
    phi: Option<Formula>,
    /// The dissipation gain `k ≥ 0`.
    pub gain: f64,
}

/// How an equilibrium behaves on its energy level (Theorem 3.4 with ψ = H + C).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stability {
    /// `δ²L` on the level's tangent plane is positive definite: a strict
    /// minimum of `C` on the level, asymptotically stable there.
    Asymptotic,
    /// Negative definite: a strict maximum of `C`; nearby starts leave.
    Repelling,
    /// Indefinite: a saddle of `C` on the level (unstable).
    Saddle,
    /// An eigenvalue vanishes (to rounding): the test decides nothing.
    Undecided,
}

impl Stability {
    /// A short word for panels and the CLI.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Stability::Asymptotic => "asymptotically stable",
            Stability::Repelling => "repelling",
            Stability::Saddle => "saddle",
            Stability::Undecided => "undecided",
        }
    }
}

/// An equilibrium on an energy level and its classification.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Equilibrium {
    /// Where it is.
    pub x: Vector<3>,
    /// The two eigenvalues of `δ²L` restricted to the tangent plane of the level, ascending.
    pub eigenvalues: [f64; 2],
    /// The verdict of Theorem 3.4.
    pub stability: Stability,
}

impl CustomSystem {
    /// `H(x)`.
    #[must_use]
    pub fn energy(&self, x: &Vector<3>) -> f64 {
        self.h.value(x)
    }

    /// `K(x)`.
    #[must_use]
    pub fn poisson_casimir(&self, x: &Vector<3>) -> f64 {
        self.k.value(x)
    }

    /// `∇K(x)`.
    #[must_use]
    pub fn poisson_casimir_gradient(&self, x: &Vector<3>) -> Vector<3> {
        self.k.gradient(x).g
    }

    /// `C(x) = φ(K(x))`.
    #[must_use]
    pub fn dissipated_casimir(&self, x: &Vector<3>) -> f64 {
        let k = self.k.value(x);
        self.phi.as_ref().map_or(k, |phi| phi.value(&[k, 0.0, 0.0]))
    }

    /// `φ'(K)` at the value `k`.
    #[inline]
    fn phi_slope(&self, k: f64) -> f64 {
        self.phi
            .as_ref()
            .map_or(1.0, |phi| phi.eval::<Dual>(&[k]).g[0])
    }

    /// The compiled formulas `H`, `K` and `φ` (`None` where `C = K`), for
    /// code generators (the GPU cloud compiles their tapes to WGSL).
    #[must_use]
    pub fn formulas(&self) -> (&Formula, &Formula, Option<&Formula>) {
        (&self.h, &self.k, self.phi.as_ref())
    }

    /// The formulas, as typed.
    #[must_use]
    pub fn sources(&self) -> [&str; 3] {
        [
            self.h.source(),
            self.k.source(),
            self.phi.as_ref().map_or("c", Formula::source),
        ]
    }

    /// `(H, ∇H, ∇²H)`.
    #[must_use]
    pub fn hamiltonian_jet(&self, x: &Vector<3>) -> Hyper {
        self.h.hessian(x)
    }

    /// `(K, φ′(K), φ″(K))` at `x` (`φ′ = 1`, `φ″ = 0` where `C = K`).
    #[must_use]
    pub fn phi_jet(&self, x: &Vector<3>) -> [f64; 3] {
        let k = self.k.gradient(x).v;
        match &self.phi {
            Some(phi) => {
                let p = phi.hessian(&[k, 0.0, 0.0]);
                [k, p.g[0], p.h[0][0]]
            }
            None => [k, 1.0, 0.0],
        }
    }

    /// `(C, ∇C, ∇²C)`, through `∇C = φ'∇K`, `∇²C = φ''∇K∇Kᵀ + φ'∇²K`.
    #[must_use]
    pub fn casimir_jet(&self, x: &Vector<3>) -> Hyper {
        let k = self.k.hessian(x);
        let Some(phi) = &self.phi else { return k };
        let p = phi.hessian(&[k.v, 0.0, 0.0]);
        let (d1, d2) = (p.g[0], p.h[0][0]);
        Hyper {
            v: p.v,
            g: k.g.map(|g| d1 * g),
            h: std::array::from_fn(|i| {
                std::array::from_fn(|j| d2 * k.g[i] * k.g[j] + d1 * k.h[i][j])
            }),
        }
    }

    /// The equilibria on the level `H = h` inside the cube `|xᵢ| ≤ radius`:
    /// Newton (Gauss–Newton with a small damping) on `(∇K × ∇H, H − h) = 0`
    /// from each of [`seeds`], duplicates merged, each classified. They
    /// include the points of the level where `∇K = 0` (so `∇C = 0`), which
    /// are equilibria of the dissipated flow as much as those where
    /// `∇C ∥ ∇H ≠ 0`.
    #[must_use]
    pub fn equilibria(&self, h: f64, radius: f64) -> Vec<Equilibrium> {
        let mut found: Vec<Equilibrium> = Vec::new();
        for seed in seeds(radius) {
            if let Some(x) = self.equilibrium_from(seed, h, radius) {
                self.insert_equilibrium(&mut found, x, radius);
            }
        }
        found
    }

    /// Adds the equilibrium at `x`, classified, unless `list` has it already;
    /// keeps `list` sorted.
    pub fn insert_equilibrium(&self, list: &mut Vec<Equilibrium>, x: Vector<3>, radius: f64) {
        if list
            .iter()
            .any(|e| norm(&crate::base::vector::sub(&e.x, &x)) < 1e-6 * radius)
        {
            return;
        }
        list.push(self.classify(x));
        list.sort_by(|a, b| a.x.partial_cmp(&b.x).unwrap_or(std::cmp::Ordering::Equal));
    }

    /// Newton's method from `seed` towards an equilibrium on `H = h` inside
    /// the cube `|xᵢ| ≤ radius`; `None` if it does not converge there.
    #[must_use]
    pub fn equilibrium_from(&self, seed: Vector<3>, h: f64, radius: f64) -> Option<Vector<3>> {
        self.newton(seed, h, radius)
    }

    fn residual(&self, x: &Vector<3>, h: f64) -> ([f64; 4], [[f64; 3]; 4]) {
        let hj = self.h.hessian(x);
        let kj = self.k.hessian(x);
        let f = cross(&kj.g, &hj.g);
        // d(∇K × ∇H) = ∇²K dx × ∇H + ∇K × ∇²H dx.
        let mut jac = [[0.0; 3]; 4];
        for c in 0..3 {
            let dk: Vector<3> = std::array::from_fn(|r| kj.h[r][c]);
            let dh: Vector<3> = std::array::from_fn(|r| hj.h[r][c]);
            let col = crate::base::vector::add_scaled(&cross(&dk, &hj.g), 1.0, &cross(&kj.g, &dh));
            for r in 0..3 {
                jac[r][c] = col[r];
            }
            jac[3][c] = hj.g[c];
        }
        ([f[0], f[1], f[2], hj.v - h], jac)
    }

    fn newton(&self, mut x: Vector<3>, h: f64, radius: f64) -> Option<Vector<3>> {
        // The size of ∇K × ∇H's terms: |∇H| times that of ∇K near x, which
        // is |∇K| where it is not zero and |∇²K|·(1 + |x|) where it is (the
        // points where ∇K = 0 are equilibria too: Prop. 2.3 with ∇C = 0,
        // Maxwell–Bloch's (±√(2h), 0, 0)).
        let scale = |x: &Vector<3>| {
            let (gh, kj) = (self.h.gradient(x).g, self.k.hessian(x));
            let curvature = kj.h.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max);
            (norm(&gh) * (norm(&kj.g) + curvature * (1.0 + norm(x)))).max(1e-300)
        };
        for _ in 0..60 {
            let (f, jac) = self.residual(&x, h);
            // Normal equations (JᵀJ + μI) dx = −Jᵀf.
            let mut a = [[0.0; 3]; 3];
            let mut b = [0.0; 3];
            for r in 0..3 {
                for c in 0..3 {
                    a[r][c] = (0..4).map(|m| jac[m][r] * jac[m][c]).sum();
                }
                b[r] = -(0..4).map(|m| jac[m][r] * f[m]).sum::<f64>();
            }
            let trace = a[0][0] + a[1][1] + a[2][2];
            for d in 0..3 {
                a[d][d] += 1e-12 * trace + 1e-300;
            }
            let dx = solve3(&a, &b)?;
            let step = norm(&dx);
            let limit = 0.25 * radius;
            let s = if step > limit { limit / step } else { 1.0 };
            x = std::array::from_fn(|i| x[i] + s * dx[i]);
            if !x.iter().all(|v| v.is_finite()) || x.iter().any(|v| v.abs() > 4.0 * radius) {
                return None;
            }
            if step <= 1e-14 * (1.0 + norm(&x)) {
                break;
            }
        }
        let (f, _) = self.residual(&x, h);
        let cross_ok = norm(&[f[0], f[1], f[2]]) <= 1e-9 * scale(&x);
        let level_ok = f[3].abs() <= 1e-9 * h.abs().max(1e-12);
        (cross_ok && level_ok && x.iter().all(|v| v.abs() <= radius)).then_some(x)
    }

    /// Theorem 3.4 with `ψ = H + C` at an equilibrium `x` (where `∇C ∥ ∇H`).
    #[must_use]
    pub fn classify(&self, x: Vector<3>) -> Equilibrium {
        let hj = self.h.hessian(&x);
        let cj = self.casimir_jet(&x);
        let gh2 = norm_squared(&hj.g);
        let lambda = if gh2 > 0.0 {
            dot(&cj.g, &hj.g) / gh2
        } else {
            0.0
        };
        let m: [[f64; 3]; 3] =
            std::array::from_fn(|i| std::array::from_fn(|j| cj.h[i][j] - lambda * hj.h[i][j]));
        let (u, v) = tangent_basis(&hj.g);
        let quad = |a: &Vector<3>, b: &Vector<3>| {
            (0..3)
                .map(|i| (0..3).map(|j| a[i] * m[i][j] * b[j]).sum::<f64>())
                .sum::<f64>()
        };
        let (p, q, r) = (quad(&u, &u), quad(&u, &v), quad(&v, &v));
        let mean = 0.5 * (p + r);
        let radius = (0.25 * (p - r) * (p - r) + q * q).sqrt();
        let eigenvalues = [mean - radius, mean + radius];
        let size = m.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max);
        let tol = 1e-9 * size.max(1e-300);
        let stability = if eigenvalues[0] > tol {
            Stability::Asymptotic
        } else if eigenvalues[1] < -tol {
            Stability::Repelling
        } else if eigenvalues[0] < -tol && eigenvalues[1] > tol {
            Stability::Saddle
        } else {
            Stability::Undecided
        };
        Equilibrium {
            x,
            eigenvalues,
            stability,
        }
    }
}

/// The seeds of [`CustomSystem::equilibria`]: the centres of a 7×7×7 grid
/// of the cube `|xᵢ| ≤ radius`.
#[must_use]
pub fn seeds(radius: f64) -> Vec<Vector<3>> {
    let n = 7;
    let at = |m: usize| radius * (2.0 * (m as f64 + 0.5) / n as f64 - 1.0);
    (0..n * n * n)
        .map(|i| [at(i % n), at((i / n) % n), at(i / (n * n))])
        .collect()
}

/// Half the side of the box a custom system is shown (and its equilibria
/// searched) in: 2 |x₀|, at least 0.1.
#[must_use]
pub fn view_radius(x0: &Vector<3>) -> f64 {
    (2.0 * norm(x0)).max(0.1)
}

/// An orthonormal basis of the plane orthogonal to `n`.
fn tangent_basis(n: &Vector<3>) -> (Vector<3>, Vector<3>) {
    let len = norm(n);
    if len == 0.0 {
        return ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
    }
    let n = n.map(|v| v / len);
    let helper = if n[0].abs() < 0.6 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let u = cross(&n, &helper);
    let u = u.map(|v| v / norm(&u));
    (u, cross(&n, &u))
}

/// Solves a 3×3 system by Cramer's rule; `None` if singular.
fn solve3(a: &[[f64; 3]; 3], b: &[f64; 3]) -> Option<[f64; 3]> {
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(a);
    if d == 0.0 || !d.is_finite() {
        return None;
    }
    Some(std::array::from_fn(|c| {
        let mut m = *a;
        for r in 0..3 {
            m[r][c] = b[r];
        }
        det(&m) / d
    }))
}

impl VectorField<3> for CustomSystem {
    /// Quadratic `H` and `K` with `C = K` and a gain (most systems on ℝ³)
    /// take the inlined fast path: two gradients of nine multiply-adds at most, no
    /// values. Everything else goes through `CustomSystem::eval_general`,
    /// kept out of line so that its stack frame does not weigh on the fast
    /// path.
    #[inline(always)]
    fn eval(&self, x: &Vector<3>) -> Vector<3> {
        if self.phi.is_none()
            && self.gain != 0.0
            && let (Some(gh), Some(gk)) =
                (self.h.quadratic_gradient(x), self.k.quadratic_gradient(x))
        {
            return block::quadratic_field(&gh, &gk, self.gain);
        }
        self.eval_general(x)
    }

    fn paper_parts(&self) -> Option<&dyn PaperParts<3>> {
        Some(self)
    }
}

impl PaperParts<3> for CustomSystem {
    fn variables(&self) -> usize {
        3
    }
    fn dissipation_gain(&self) -> f64 {
        self.gain
    }
    fn h_value(&self, x: &Vector<3>) -> f64 {
        self.energy(x)
    }
    fn h_gradient(&self, x: &Vector<3>) -> Vector<3> {
        self.h.gradient(x).g
    }
    fn c_value(&self, x: &Vector<3>) -> f64 {
        self.dissipated_casimir(x)
    }
    fn c_gradient(&self, x: &Vector<3>) -> Vector<3> {
        HamiltonPoisson::casimir_gradient(self, x)
    }
    fn k0_value(&self, x: &Vector<3>) -> Option<f64> {
        Some(self.k.value(x))
    }
    fn k0_gradient(&self, x: &Vector<3>) -> Vector<3> {
        self.k.gradient(x).g
    }
    fn phi_value(&self, k: f64) -> f64 {
        self.phi.as_ref().map_or(k, |phi| phi.value(&[k, 0.0, 0.0]))
    }
    fn phi_derivative(&self, k: f64) -> f64 {
        self.phi_slope(k)
    }
    fn poisson_apply(&self, x: &Vector<3>, v: &Vector<3>) -> Vector<3> {
        cross(&self.k.gradient(x).g, v)
    }
}

impl CustomSystem {
    /// The vector field through the general paths (module docs).
    #[inline(never)]
    fn eval_general(&self, x: &Vector<3>) -> Vector<3> {
        let (h, k) = gradient_pair(&self.h, &self.k, x);
        let gh = h.g;
        let free = cross(&k.g, &gh);
        if self.gain == 0.0 {
            return free;
        }
        let d = self.gain * self.phi_slope(k.v);
        let torque = dissipation_matrix_apply(&gh, &k.g);
        std::array::from_fn(|i| free[i] + d * torque[i])
    }
}

impl HamiltonPoisson<3> for CustomSystem {
    fn hamiltonian(&self, x: &Vector<3>) -> f64 {
        self.energy(x)
    }
    fn hamiltonian_gradient(&self, x: &Vector<3>) -> Vector<3> {
        self.h.gradient(x).g
    }
    fn poisson(&self, x: &Vector<3>, v: &Vector<3>) -> Vector<3> {
        cross(&self.k.gradient(x).g, v)
    }
    fn casimir(&self, x: &Vector<3>) -> f64 {
        self.dissipated_casimir(x)
    }
    fn casimir_gradient(&self, x: &Vector<3>) -> Vector<3> {
        let k = self.k.gradient(x);
        let d = self.phi_slope(k.v);
        k.g.map(|g| d * g)
    }
}

impl Subject for CustomSystem {
    fn grad_h(&self, x: &Vector<3>) -> Vector<3> {
        self.hamiltonian_gradient(x)
    }
    fn grad_c(&self, x: &Vector<3>) -> Vector<3> {
        self.casimir_gradient(x)
    }
    fn poisson(&self, x: &Vector<3>, v: &Vector<3>) -> Vector<3> {
        HamiltonPoisson::poisson(self, x, v)
    }
    fn gain(&self) -> f64 {
        self.gain
    }
    fn field(&self, x: &Vector<3>) -> Vector<3> {
        self.eval(x)
    }
    fn apply_g(&self, grad_h: &Vector<3>, v: &Vector<3>) -> Vector<3> {
        dissipation_matrix_apply(grad_h, v)
    }
}

/// A named system from the literature.
#[derive(Clone, Copy, Debug)]
pub struct Preset {
    /// Short key (used in URLs and on the command line).
    pub key: &'static str,
    /// Its name.
    pub name: &'static str,
    /// `H(x, y, z)`.
    pub hamiltonian: &'static str,
    /// `K(x, y, z)`.
    pub casimir: &'static str,
    /// `φ(c)`.
    pub phi: &'static str,
    /// Parameters and their defaults.
    pub parameters: &'static [(&'static str, f64)],
    /// A start that shows the dissipation well.
    pub x0: Vector<3>,
    /// One line on what it is and where it comes from.
    pub source: &'static str,
}

impl Preset {
    /// Its formulas as a [`SystemSpec`].
    #[must_use]
    pub fn spec(&self) -> SystemSpec {
        SystemSpec {
            hamiltonian: self.hamiltonian.to_owned(),
            casimir: self.casimir.to_owned(),
            phi: self.phi.to_owned(),
            parameters: self
                .parameters
                .iter()
                .map(|&(n, v)| (n.to_owned(), v))
                .collect(),
        }
    }

    /// The preset with this key.
    #[must_use]
    pub fn named(key: &str) -> Option<&'static Preset> {
        PRESETS.iter().find(|p| p.key == key)
    }
}

/// The built-in systems. Each is `ẋ = ∇K × ∇H`; the tests check that each
/// reproduces the field its source writes down.
pub const PRESETS: [Preset; 5] = [
    Preset {
        key: "rigid-body",
        name: "Free rigid body (Euler)",
        hamiltonian: "x^2/(2*I1) + y^2/(2*I2) + z^2/(2*I3)",
        casimir: "(x^2 + y^2 + z^2)/2",
        phi: "c",
        parameters: &[("I1", 4.0), ("I2", 1.5), ("I3", 1.0)],
        x0: crate::base::paper::PAPER_X0,
        source: "Euler's equations ẋ = x × I⁻¹x with K = C₀; the paper's §4 (Case I with φ = c)",
    },
    Preset {
        key: "maxwell-bloch",
        name: "Maxwell–Bloch",
        hamiltonian: "x^2/2 + z",
        casimir: "(y^2 + z^2)/2",
        phi: "c",
        parameters: &[],
        x0: [0.5, 0.6, -0.4],
        source: "ẋ = y, ẏ = xz, ż = −xy: the real Maxwell–Bloch equations of the laser–matter interaction (Holm & Kovačič 1992; Puta 1998)",
    },
    Preset {
        key: "rikitake",
        name: "Rikitake dynamo (μ = 0)",
        hamiltonian: "(x^2 + z^2)/2",
        casimir: "(y^2 + z^2)/2 - a*z",
        phi: "c",
        parameters: &[("a", 1.0)],
        x0: [0.6, 0.4, 0.3],
        source: "ẋ = yz, ẏ = x(z − a), ż = −xy: Rikitake's two-disk dynamo without friction (Rikitake 1958); its Hamilton–Poisson form studied by Tudoran, Aron & Nicoară (2009)",
    },
    Preset {
        key: "gyrostat",
        name: "Zhukovsky–Volterra gyrostat",
        hamiltonian: "(x - l1)^2/(2*I1) + (y - l2)^2/(2*I2) + (z - l3)^2/(2*I3)",
        casimir: "(x^2 + y^2 + z^2)/2",
        phi: "c",
        parameters: &[
            ("I1", 4.0),
            ("I2", 1.5),
            ("I3", 1.0),
            ("l1", 0.0),
            ("l2", 0.0),
            ("l3", 0.05),
        ],
        x0: [-0.1, 0.2, 0.175],
        source: "a rigid body carrying a rotor of constant angular momentum l: ẋ = x × ω, ωᵢ = (xᵢ − lᵢ)/Iᵢ (Zhukovsky 1885, Volterra 1899)",
    },
    Preset {
        key: "lotka-volterra",
        name: "Cyclic Lotka–Volterra",
        hamiltonian: "x*y*z",
        casimir: "x + y + z",
        phi: "c",
        parameters: &[],
        x0: [0.5, 1.0, 2.0],
        source: "ẋ = x(y − z), ẏ = y(z − x), ż = z(x − y): three species in cyclic competition, with first integrals x + y + z and xyz (Volterra 1931)",
    },
];

mod block;
pub use block::{FIELD_LANES, FieldLanes};
#[cfg(test)]
mod tests;
