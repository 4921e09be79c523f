//! The general dissipated Hamilton–Poisson system of the paper's §2.
//!
//! A Hamilton–Poisson system `ẋ = Π(x)∇H(x)` on ℝⁿ is given by an antisymmetric
//! Poisson matrix `Π`, a Hamiltonian `H` and a Casimir `C` (`Π∇C = 0`). The paper
//! adds the torque `G∇C` with the *dissipation matrix*
//! `G = ∇H⊗∇H − ‖∇H‖² I` (§2), giving the dissipated system `ξ` of eq. (1.1):
//!
//! ```text
//! ẋ = Π∇H + k·G∇C          (k = 1 in the paper)
//! ```
//!
//! `G` is never formed: `Gv = ∇H (∇H·v) − ‖∇H‖² v`, which in ℝ³ is
//! `∇H × (∇H × v)`. Lemma 2.1 gives `G∇H = 0` and `∇C·G∇C ≤ 0`, so `H` is a first
//! integral and `C` decreases (Lemma 2.2). [`Dissipated`] evaluates the field and
//! exposes each of these pieces so they can be checked numerically.

use crate::base::vector::{Vector, add_scaled, dot, norm_squared, scale, wedge_norm_squared};

/// An autonomous vector field `ẋ = f(x)` on ℝⁿ: what every integrator advances.
pub trait VectorField<const N: usize> {
    /// The velocity `f(x)`.
    fn eval(&self, x: &Vector<N>) -> Vector<N>;

    /// Maps a state back onto the manifold it should stay on (e.g. renormalises a
    /// unit quaternion) after an accepted step; the default does nothing.
    fn project(&self, _x: &mut Vector<N>) {}

    /// The state a time `h` after `x`, where `x` lies a time `elapsed` after
    /// `anchor` on the same solution: a closed form evaluates the solution
    /// through `anchor` at `elapsed + h`, so that a long run of steps does
    /// not accumulate the rounding of each restart. `None` without a closed form.
    fn exact_flow_from(
        &self,
        _anchor: &Vector<N>,
        _elapsed: f64,
        _x: &Vector<N>,
        _h: f64,
    ) -> Option<Vector<N>> {
        None
    }

    /// The paper's pieces of this field (`H`, `C`, the kept `Kⱼ`, `Π`, the
    /// gain), for the integrators that keep them step by step (the
    /// discrete-gradient method); `None` for a field that is not a dissipated
    /// Hamilton–Poisson system.
    fn paper_parts(&self) -> Option<&dyn PaperParts<N>> {
        None
    }
}

/// A dissipated Hamilton–Poisson system `ẋ = Π∇H − k‖∇H‖²P∇C` on the first
/// [`PaperParts::variables`] components of a state of ℝᴺ, `P` the projector
/// off `span{∇H, ∇Kⱼ}` (for no kept Casimir, `−‖∇H‖²P∇C = G∇C`). The other
/// components (an attitude, the zeros that pad ℝⁿ into ℝ⁹) are carried: they
/// move by the field's own velocity, which may depend on the variables.
///
/// Gradients are vectors of ℝᴺ with zeros past the variables.
pub trait PaperParts<const N: usize> {
    /// How many leading components are the system's variables.
    fn variables(&self) -> usize;
    /// How many components after the variables move (by the field's own
    /// velocity, an attitude's four); the rest stay as they are.
    fn carried(&self) -> usize {
        0
    }
    /// The dissipation gain `k` (0 for a system without dissipation).
    fn dissipation_gain(&self) -> f64;
    /// `H(x)`.
    fn h_value(&self, x: &Vector<N>) -> f64;
    /// `∇H(x)`.
    fn h_gradient(&self, x: &Vector<N>) -> Vector<N>;
    /// The dissipated Casimir `C(x)`.
    fn c_value(&self, x: &Vector<N>) -> f64;
    /// `∇C(x)`.
    fn c_gradient(&self, x: &Vector<N>) -> Vector<N>;
    /// `K₀(x)` where the dissipated Casimir is `C = φ(K₀)` for a Casimir `K₀`
    /// of `Π` (the rigid body's `C₀`, a typed system's `K`); `None` where `C`
    /// is given as it is (a system on ℝⁿ).
    fn k0_value(&self, _x: &Vector<N>) -> Option<f64> {
        None
    }
    /// `∇K₀(x)`.
    fn k0_gradient(&self, _x: &Vector<N>) -> Vector<N> {
        [0.0; N]
    }
    /// `φ(k)`.
    fn phi_value(&self, k: f64) -> f64 {
        k
    }
    /// `φ′(k)`.
    fn phi_derivative(&self, _k: f64) -> f64 {
        1.0
    }
    /// How many Casimirs are kept (constant under the dissipation too).
    fn kept(&self) -> usize {
        0
    }
    /// The kept Casimir `Kⱼ(x)`, `j < kept()`.
    fn k_value(&self, _j: usize, _x: &Vector<N>) -> f64 {
        0.0
    }
    /// `∇Kⱼ(x)`.
    fn k_gradient(&self, _j: usize, _x: &Vector<N>) -> Vector<N> {
        [0.0; N]
    }
    /// `Π(x)·v` on the variables (zeros past them).
    fn poisson_apply(&self, x: &Vector<N>, v: &Vector<N>) -> Vector<N>;
}

/// A Hamilton–Poisson system `(ℝⁿ, Π, H)` together with one chosen Casimir `C`.
pub trait HamiltonPoisson<const N: usize> {
    /// The Hamiltonian `H(x)`.
    fn hamiltonian(&self, x: &Vector<N>) -> f64;
    /// Its gradient `∇H(x)`.
    fn hamiltonian_gradient(&self, x: &Vector<N>) -> Vector<N>;
    /// The Poisson matrix applied to a vector, `Π(x)·v` (`Π` antisymmetric).
    fn poisson(&self, x: &Vector<N>, v: &Vector<N>) -> Vector<N>;
    /// The Casimir `C(x)` used to build the dissipation.
    fn casimir(&self, x: &Vector<N>) -> f64;
    /// Its gradient `∇C(x)`; `Π(x)∇C(x) = 0`.
    fn casimir_gradient(&self, x: &Vector<N>) -> Vector<N>;
}

/// `G v` for `G = ∇H⊗∇H − ‖∇H‖² I` (paper §2), without forming `G`.
#[must_use]
#[inline]
pub fn dissipation_matrix_apply<const N: usize>(grad_h: &Vector<N>, v: &Vector<N>) -> Vector<N> {
    let along = dot(grad_h, v);
    let norm2 = norm_squared(grad_h);
    std::array::from_fn(|i| grad_h[i] * along - norm2 * v[i])
}

/// The dissipated system `ξ`: `ẋ = Π∇H + k·G∇C` (paper eq. (1.1) with gain `k`).
#[derive(Clone, Debug)]
pub struct Dissipated<S> {
    /// The underlying Hamilton–Poisson system and its Casimir.
    pub system: S,
    /// The dissipation gain `k ≥ 0` (`k = 1` is the paper, `k = 0` the free system `ξ_Π`).
    pub gain: f64,
}

impl<S> Dissipated<S> {
    /// Wraps a Hamilton–Poisson system with dissipation gain `k`.
    #[must_use]
    pub fn new(system: S, gain: f64) -> Self {
        Self { system, gain }
    }
}

impl<const N: usize, S: HamiltonPoisson<N>> VectorField<N> for Dissipated<S> {
    fn eval(&self, x: &Vector<N>) -> Vector<N> {
        let grad_h = self.system.hamiltonian_gradient(x);
        let grad_c = self.system.casimir_gradient(x);
        let hamiltonian_part = self.system.poisson(x, &grad_h);
        add_scaled(
            &hamiltonian_part,
            self.gain,
            &dissipation_matrix_apply(&grad_h, &grad_c),
        )
    }
}

impl<S> Dissipated<S> {
    /// `G(x)∇H(x)`, zero by Lemma 2.1 (i).
    #[must_use]
    pub fn dissipation_of_hamiltonian<const N: usize>(&self, x: &Vector<N>) -> Vector<N>
    where
        S: HamiltonPoisson<N>,
    {
        let grad_h = self.system.hamiltonian_gradient(x);
        dissipation_matrix_apply(&grad_h, &grad_h)
    }

    /// `∇C·G∇C = (∇C·∇H)² − ‖∇C‖²‖∇H‖²` (Lemma 2.1 (ii)), evaluated as
    /// `−‖∇C ∧ ∇H‖²` so that it is `≤ 0` exactly, not only up to round-off.
    #[must_use]
    pub fn casimir_dissipation<const N: usize>(&self, x: &Vector<N>) -> f64
    where
        S: HamiltonPoisson<N>,
    {
        let grad_h = self.system.hamiltonian_gradient(x);
        let grad_c = self.system.casimir_gradient(x);
        -wedge_norm_squared(&grad_c, &grad_h)
    }

    /// `dH/dt = ∇H·ẋ`, zero along solutions by Lemma 2.2 (i).
    #[must_use]
    pub fn hamiltonian_rate<const N: usize>(&self, x: &Vector<N>) -> f64
    where
        S: HamiltonPoisson<N>,
    {
        dot(&self.system.hamiltonian_gradient(x), &self.eval(x))
    }

    /// `dC/dt = ∇C·ẋ = k·∇C·G∇C ≤ 0` by Lemma 2.2 (ii).
    #[must_use]
    pub fn casimir_rate<const N: usize>(&self, x: &Vector<N>) -> f64
    where
        S: HamiltonPoisson<N>,
    {
        dot(&self.system.casimir_gradient(x), &self.eval(x))
    }
}

/// A Hamilton–Poisson system with a *constant* Poisson matrix and quadratic
/// Hamiltonian `H = ½ xᵀ Q x`, with a linear Casimir `C = c·x` (`Π c = 0`).
///
/// It exists to exercise the general machinery in a dimension other than three:
/// nothing in [`Dissipated`] assumes the rigid body.
#[derive(Clone, Debug)]
pub struct ConstantPoisson<const N: usize> {
    /// The antisymmetric Poisson matrix, row-major.
    pub poisson: [[f64; N]; N],
    /// The symmetric matrix `Q` of `H = ½ xᵀ Q x`.
    pub quadratic: [[f64; N]; N],
    /// The Casimir covector `c`, with `Π c = 0`.
    pub casimir: Vector<N>,
}

fn mat_vec<const N: usize>(m: &[[f64; N]; N], v: &Vector<N>) -> Vector<N> {
    std::array::from_fn(|i| dot(&m[i], v))
}

impl<const N: usize> HamiltonPoisson<N> for ConstantPoisson<N> {
    fn hamiltonian(&self, x: &Vector<N>) -> f64 {
        0.5 * dot(x, &mat_vec(&self.quadratic, x))
    }
    fn hamiltonian_gradient(&self, x: &Vector<N>) -> Vector<N> {
        mat_vec(&self.quadratic, x)
    }
    fn poisson(&self, _x: &Vector<N>, v: &Vector<N>) -> Vector<N> {
        mat_vec(&self.poisson, v)
    }
    fn casimir(&self, x: &Vector<N>) -> f64 {
        dot(&self.casimir, x)
    }
    fn casimir_gradient(&self, _x: &Vector<N>) -> Vector<N> {
        scale(1.0, &self.casimir)
    }
}
