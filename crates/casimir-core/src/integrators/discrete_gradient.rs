//! The discrete-gradient method: `H` and every kept Casimir `Kⱼ` constant to
//! round-off and the dissipated `C` non-increasing at every step, at any step
//! size (Gonzalez 1996; McLachlan, Quispel & Robidoux 1999).
//!
//! A discrete gradient of `F` is a vector `∇̄F(x, x′)` with
//! `∇̄F·(x′ − x) = F(x′) − F(x)` exactly and `∇̄F(x, x) = ∇F(x)`. Here it is
//! Gonzalez's construction on the average-vector-field gradient:
//!
//! ```text
//! g   = ∫₀¹ ∇F(x + s·Δx) ds          (3-point Gauss–Legendre: exact for polynomials of degree ≤ 6)
//! ∇̄F = g + [(F(x′) − F(x) − g·Δx) / |Δx|²] Δx
//! ```
//!
//! The bracket is zero for every polynomial `F` of degree ≤ 6 (the quadratic
//! `H`, the quartic Casimirs, the tops' and so(4)'s formulas); it is dropped
//! where it is below the rounding of `F` (there it would be noise divided by
//! `|Δx|²`), which changes `∇̄F·Δx` by that rounding only. The step solves
//!
//! ```text
//! x′ − x = h [ Q Π(x̄) Q ∇̄H − k |∇̄H|² P ∇̄C ],    x̄ = (x + x′)/2,
//! ```
//!
//! `Q` the projector off `span{∇̄C, ∇̄Kⱼ}`, `P` off `span{∇̄H, ∇̄Kⱼ}`. Then
//! `ΔH = ∇̄H·Δx = 0` (the first term by antisymmetry of `Π`, the second as
//! `P∇̄C ⟂ ∇̄H`), `ΔKⱼ = 0` likewise, and `ΔC = −hk|∇̄H|²|P∇̄C|² ≤ 0`. The map
//! is symmetric in `(x, x′)`, hence of order 2; `QΠQ = Π + O(h²)` since
//! `Π∇C = Π∇Kⱼ = 0`. Carried components (an attitude) take the implicit
//! midpoint rule `x′ − x = h f(x̄)`, which keeps `|q|` of a quaternion.
//!
//! The equation is solved by damped Newton with a finite-difference Jacobian
//! of the whole residual (the projections depend on `x′` too), from an
//! explicit predictor and, failing that, from `x′ = x`, to the round-off
//! floor. A step whose solve does not converge is rejected and retried at
//! half the step ([`Work::rejected`] counts them); after
//! [`MAX_HALVINGS`] halvings it is an error. Nothing unconverged is accepted.

use super::{Integrator, Step, Work};
use crate::base::error::StepError;
use crate::base::vector::{Vector, dot, is_finite};
use crate::dissipation::system::{PaperParts, VectorField};

/// How many times a step is halved before the method gives up.
pub const MAX_HALVINGS: u32 = 12;
const MAX_NEWTON: usize = 40;
const EPS: f64 = f64::EPSILON;

/// Deliberate faults, for the tests that show the method's own tests fail
/// without each piece of the construction.
#[doc(hidden)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Faults {
    /// Leave out `Q` (take `Π(x̄)∇̄H`).
    pub drop_q: bool,
    /// Leave out `P` (take `−k|∇̄H|²∇̄C`).
    pub drop_p: bool,
    /// The midpoint gradient `∇F(x̄)` instead of the discrete gradient.
    pub midpoint_gradient: bool,
    /// Accept the first Newton iterate, converged or not.
    pub accept_unconverged: bool,
}

/// The discrete-gradient method with a fixed step `dt` (module docs).
#[derive(Clone, Debug)]
pub struct DiscreteGradient {
    dt: f64,
    work: Work,
    faults: Faults,
}

impl DiscreteGradient {
    /// The method with step `dt`.
    #[must_use]
    pub fn new(dt: f64) -> Self {
        Self {
            dt,
            work: Work::default(),
            faults: Faults::default(),
        }
    }

    /// The method with deliberate faults (tests only).
    #[doc(hidden)]
    #[must_use]
    pub fn with_faults(dt: f64, faults: Faults) -> Self {
        Self {
            faults,
            ..Self::new(dt)
        }
    }
}

/// The step's equation at one `x`, `h`: the residual of a candidate `x′`.
struct Equation<'a, const N: usize, F> {
    field: &'a F,
    parts: &'a dyn PaperParts<N>,
    x: Vector<N>,
    h: f64,
    faults: Faults,
    /// The components solved for: the variables and the carried ones that move.
    active: usize,
}

/// Which function a discrete gradient is taken of.
#[derive(Clone, Copy)]
enum Of {
    H,
    C,
    K0,
    K(usize),
}

/// Gauss–Legendre nodes on [0, 1] and their weights.
const NODES: [(f64, f64); 3] = [
    (0.112_701_665_379_258_31, 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.887_298_334_620_741_7, 5.0 / 18.0),
];

impl<const N: usize, F: VectorField<N>> Equation<'_, N, F> {
    fn value(&self, of: Of, x: &Vector<N>) -> f64 {
        match of {
            Of::H => self.parts.h_value(x),
            Of::C => self.parts.c_value(x),
            Of::K0 => self.parts.k0_value(x).unwrap_or(0.0),
            Of::K(j) => self.parts.k_value(j, x),
        }
    }

    fn gradient(&self, of: Of, x: &Vector<N>) -> Vector<N> {
        match of {
            Of::H => self.parts.h_gradient(x),
            Of::C => self.parts.c_gradient(x),
            Of::K0 => self.parts.k0_gradient(x),
            Of::K(j) => self.parts.k_gradient(j, x),
        }
    }

    /// `∇̄F(x, y)` (module docs).
    fn discrete_gradient(&self, of: Of, y: &Vector<N>) -> Vector<N> {
        let x = &self.x;
        let n = self.parts.variables();
        let dx: Vector<N> = std::array::from_fn(|i| if i < n { y[i] - x[i] } else { 0.0 });
        if self.faults.midpoint_gradient {
            let mid: Vector<N> = std::array::from_fn(|i| 0.5 * (x[i] + y[i]));
            return self.gradient(of, &mid);
        }
        let mut g = [0.0; N];
        for (s, w) in NODES {
            let point: Vector<N> = std::array::from_fn(|i| x[i] + s * (y[i] - x[i]));
            let gs = self.gradient(of, &point);
            for i in 0..n {
                g[i] += w * gs[i];
            }
        }
        let dd = dot(&dx, &dx);
        if dd == 0.0 {
            return g;
        }
        let (fx, fy) = (self.value(of, x), self.value(of, y));
        let along = dot(&g, &dx);
        let missing = (fy - fx) - along;
        if missing.abs() <= 4.0 * EPS * (fx.abs() + fy.abs() + along.abs()) {
            return g;
        }
        let c = missing / dd;
        std::array::from_fn(|i| g[i] + c * dx[i])
    }

    /// `∇̄C`, and the vector `Q` projects off for it. Where `C = φ(K₀)` for a
    /// Casimir `K₀` of `Π`, `∇̄C = φ̄′ ∇̄K₀` with `φ̄′` the discrete derivative
    /// of `φ` between `K₀(x)` and `K₀(x′)` (again `∇̄C·Δx = ΔC`), and `Q`
    /// projects off `∇̄K₀`: `Π(x̄)∇̄K₀` is small wherever `∇K₀ ≠ 0`, even on a
    /// critical sphere `φ′ = 0` where `∇̄C` vanishes and its direction means
    /// nothing. Otherwise `∇̄C` itself.
    fn casimir_gradient(&self, y: &Vector<N>) -> (Vector<N>, Vector<N>) {
        let (Some(k), Some(k1)) = (self.parts.k0_value(&self.x), self.parts.k0_value(y)) else {
            let gc = self.discrete_gradient(Of::C, y);
            return (gc, gc);
        };
        if self.faults.midpoint_gradient {
            let mid: Vector<N> = std::array::from_fn(|i| 0.5 * (self.x[i] + y[i]));
            let gc = self.parts.c_gradient(&mid);
            return (gc, self.parts.k0_gradient(&mid));
        }
        let gk0 = self.discrete_gradient(Of::K0, y);
        let slope = discrete_derivative(
            |c| self.parts.phi_value(c),
            |c| self.parts.phi_derivative(c),
            k,
            k1,
        );
        (gk0.map(|g| slope * g), gk0)
    }

    /// The right-hand side `QΠ(x̄)Q∇̄H − k|∇̄H|²P∇̄C` at the candidate `y`, the
    /// carried components' `f(x̄)` after it.
    fn velocity(&self, y: &Vector<N>) -> Vector<N> {
        let n = self.parts.variables();
        let mid: Vector<N> = std::array::from_fn(|i| 0.5 * (self.x[i] + y[i]));
        let gh = self.discrete_gradient(Of::H, y);
        let (gc, gk0) = self.casimir_gradient(y);
        let gk: Vec<Vector<N>> = (0..self.parts.kept())
            .map(|j| self.discrete_gradient(Of::K(j), y))
            .collect();
        let q_basis = if self.faults.drop_q {
            Vec::new()
        } else {
            orthonormal(std::iter::once(&gk0).chain(&gk))
        };
        let p_basis = if self.faults.drop_p {
            Vec::new()
        } else {
            orthonormal(std::iter::once(&gh).chain(&gk))
        };
        let free = project_out(
            &q_basis,
            &self.parts.poisson_apply(&mid, &project_out(&q_basis, &gh)),
        );
        let k = self.parts.dissipation_gain();
        let mut v = free;
        if k != 0.0 {
            let pc = project_out(&p_basis, &gc);
            let s = k * dot(&gh, &gh);
            for i in 0..n {
                v[i] -= s * pc[i];
            }
        }
        if self.active > n {
            let carried = self.field.eval(&mid);
            v[n..self.active].copy_from_slice(&carried[n..self.active]);
        }
        v
    }

    fn residual(&self, y: &Vector<N>) -> Vector<N> {
        let v = self.velocity(y);
        std::array::from_fn(|i| {
            if i < self.active {
                y[i] - self.x[i] - self.h * v[i]
            } else {
                0.0
            }
        })
    }

    /// `x + h·v(y)` for the converged `y`: one more fixed-point sweep, which
    /// takes the residual from Newton's floor to the rounding of the sum.
    fn polish(&self, y: &Vector<N>, work: &mut Work) -> Vector<N> {
        let v = self.velocity(y);
        work.rhs_evals += 1;
        std::array::from_fn(|i| {
            if i < self.active {
                self.x[i] + self.h * v[i]
            } else {
                y[i]
            }
        })
    }

    /// Damped Newton from `start`; `None` when it does not reach the floor.
    fn solve(&self, start: Vector<N>, work: &mut Work) -> Option<Vector<N>> {
        let m = self.active;
        let mut y = start;
        let mut r = self.residual(&y);
        work.rhs_evals += 1;
        let mut previous = f64::INFINITY;
        for _ in 0..MAX_NEWTON {
            let rn = max_abs(&r[..m]);
            if !rn.is_finite() {
                return None;
            }
            let scale = max_abs(&y[..m]).max(f64::MIN_POSITIVE);
            let mut jac = vec![vec![0.0; m]; m];
            for c in 0..m {
                let e = EPS.sqrt() * y[c].abs().max(1e-3 * scale).max(1e-150);
                let mut plus = y;
                plus[c] += e;
                let rp = self.residual(&plus);
                for row in 0..m {
                    jac[row][c] = (rp[row] - r[row]) / e;
                }
            }
            work.rhs_evals += m as u64;
            let delta = crate::base::linalg::solve(jac, r[..m].to_vec())?;
            let dn = max_abs(&delta);
            if !dn.is_finite() {
                return None;
            }
            let full: Vector<N> =
                std::array::from_fn(|i| if i < m { y[i] - delta[i] } else { y[i] });
            if self.faults.accept_unconverged {
                return Some(full);
            }
            // At the floor: the correction is at the last bits of y, or has
            // stopped shrinking within a few dozen ulps of them.
            if dn <= 4.0 * EPS * scale || (dn >= previous && dn <= 64.0 * EPS * scale) {
                return Some(self.polish(&full, work));
            }
            // Damping: halve the Newton step until the residual falls.
            let mut lambda = 1.0;
            loop {
                let candidate: Vector<N> = std::array::from_fn(|i| {
                    if i < m {
                        y[i] - lambda * delta[i]
                    } else {
                        y[i]
                    }
                });
                let rc = self.residual(&candidate);
                work.rhs_evals += 1;
                let rcn = max_abs(&rc[..m]);
                if rcn < rn || (lambda == 1.0 && dn <= 1e-8 * scale) {
                    y = candidate;
                    r = rc;
                    break;
                }
                lambda *= 0.5;
                if lambda < 1e-4 {
                    return None;
                }
            }
            previous = dn * lambda;
        }
        None
    }
}

/// `φ̄′(a, b)`: the 1-D discrete gradient of `φ` (module docs), `φ̄′·(b − a)
/// = φ(b) − φ(a)` up to the rounding of `φ`.
fn discrete_derivative(
    phi: impl Fn(f64) -> f64,
    slope: impl Fn(f64) -> f64,
    a: f64,
    b: f64,
) -> f64 {
    let d = b - a;
    let g: f64 = NODES.iter().map(|&(s, w)| w * slope(a + s * d)).sum();
    if d == 0.0 {
        return g;
    }
    let (fa, fb) = (phi(a), phi(b));
    let missing = (fb - fa) - g * d;
    if missing.abs() <= 4.0 * EPS * (fa.abs() + fb.abs() + (g * d).abs()) {
        g
    } else {
        g + missing / d
    }
}

/// An orthonormal basis of the span of `vectors` (Gram–Schmidt twice; a
/// vector whose remainder is below `1e-12` of its length adds nothing).
fn orthonormal<'v, const N: usize>(vectors: impl Iterator<Item = &'v Vector<N>>) -> Vec<Vector<N>> {
    let mut basis: Vec<Vector<N>> = Vec::new();
    for v in vectors {
        let length = dot(v, v).sqrt();
        if !(length.is_finite() && length > 0.0) {
            continue;
        }
        let mut r = *v;
        r = project_out(&basis, &r);
        let rest = dot(&r, &r).sqrt();
        if rest > 1e-12 * length {
            basis.push(r.map(|c| c / rest));
        }
    }
    basis
}

/// `v` less its components along the orthonormal `basis`, twice over (the
/// second pass removes what rounding left of them).
fn project_out<const N: usize>(basis: &[Vector<N>], v: &Vector<N>) -> Vector<N> {
    let mut r = *v;
    for _ in 0..2 {
        for q in basis {
            let along = dot(q, &r);
            for (ri, qi) in r.iter_mut().zip(q) {
                *ri -= along * qi;
            }
        }
    }
    r
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

impl<const N: usize> Integrator<N> for DiscreteGradient {
    fn step<F: VectorField<N>>(
        &mut self,
        f: &F,
        t: f64,
        x: &Vector<N>,
        h_max: f64,
    ) -> Result<Step<N>, StepError> {
        let parts = f.paper_parts().ok_or(StepError::NoPaperParts { t })?;
        let active = (parts.variables() + parts.carried()).min(N);
        let v0 = f.eval(x);
        self.work.rhs_evals += 1;
        if !is_finite(&v0) {
            return Err(StepError::NonFinite { t });
        }
        let mut h = self.dt.min(h_max);
        for _ in 0..=MAX_HALVINGS {
            let equation = Equation {
                field: f,
                parts,
                x: *x,
                h,
                faults: self.faults,
                active,
            };
            // Predictor: the explicit midpoint rule; then the start itself.
            let half: Vector<N> = std::array::from_fn(|i| x[i] + 0.5 * h * v0[i]);
            let vh = f.eval(&half);
            self.work.rhs_evals += 1;
            let predicted: Vector<N> = std::array::from_fn(|i| x[i] + h * vh[i]);
            let solved = [predicted, *x]
                .into_iter()
                .filter(is_finite)
                .find_map(|s| equation.solve(s, &mut self.work));
            if let Some(next) = solved.filter(is_finite) {
                self.work.steps += 1;
                return Ok(Step { h, x: next });
            }
            self.work.rejected += 1;
            h *= 0.5;
        }
        Err(StepError::NoConvergence { t, h: 2.0 * h })
    }

    fn work(&self) -> Work {
        self.work
    }
}
