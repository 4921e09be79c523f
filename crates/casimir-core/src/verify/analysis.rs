//! Numerical derivatives and linearisation: Jacobians, Hessians, decay rates.
//!
//! These are deliberately *independent* of the closed forms in the paper, so the
//! checks compare two different computations. Derivatives are central
//! differences with Richardson extrapolation (error `O(h⁴)`); for the
//! polynomials of the rigid body that is accurate to ~1e-10.
//!
//! The linearised decay rate at an axis equilibrium `x_e` comes from the Jacobian
//! restricted to the tangent plane of the energy level set. Since `f(x_e) = 0`
//! and `∇H·f ≡ 0`, `∇H(x_e)ᵀ J = 0`, and since the whole axis consists of
//! equilibria, `J x_e = 0`: in axis coordinates `J` is block-diagonal, and its
//! 2×2 block on the two other axes has eigenvalues `σ ± iν`. The distance to the
//! limit then decays like `e^{σt}`.

use crate::base::vector::Vector;
use crate::dissipation::system::VectorField;
use crate::systems::rigid_body::RigidBody;

/// The Jacobian `∂fᵢ/∂xⱼ` by Richardson-extrapolated central differences.
#[must_use]
pub fn jacobian<const N: usize, F: VectorField<N>>(f: &F, x: &Vector<N>) -> [[f64; N]; N] {
    let mut jac = [[0.0; N]; N];
    for c in 0..N {
        let h = 1e-3 * x[c].abs().max(1e-2);
        let diff = |h: f64| {
            let mut plus = *x;
            plus[c] += h;
            let mut minus = *x;
            minus[c] -= h;
            let fp = f.eval(&plus);
            let fm = f.eval(&minus);
            std::array::from_fn::<f64, N, _>(|r| (fp[r] - fm[r]) / (2.0 * h))
        };
        let coarse = diff(h);
        let fine = diff(0.5 * h);
        for r in 0..N {
            jac[r][c] = (4.0 * fine[r] - coarse[r]) / 3.0;
        }
    }
    jac
}

/// The Hessian of a scalar function by Richardson-extrapolated central differences.
#[must_use]
pub fn hessian<const N: usize>(g: impl Fn(&Vector<N>) -> f64, x: &Vector<N>) -> [[f64; N]; N] {
    let mut hess = [[0.0; N]; N];
    let at = |di: usize, si: f64, dj: usize, sj: f64| {
        let mut p = *x;
        p[di] += si;
        p[dj] += sj;
        g(&p)
    };
    for i in 0..N {
        for j in 0..N {
            let hi = 1e-3 * x[i].abs().max(1e-1);
            let hj = 1e-3 * x[j].abs().max(1e-1);
            let second = |s: f64| {
                let (a, b) = (hi * s, hj * s);
                (at(i, a, j, b) - at(i, a, j, -b) - at(i, -a, j, b) + at(i, -a, j, -b))
                    / (4.0 * a * b)
            };
            hess[i][j] = (4.0 * second(0.5) - second(1.0)) / 3.0;
        }
    }
    hess
}

/// Whether a symmetric 3×3 matrix is positive definite (Sylvester's criterion).
#[must_use]
pub fn positive_definite(m: &[[f64; 3]; 3]) -> bool {
    let d1 = m[0][0];
    let d2 = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let d3 = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    d1 > 0.0 && d2 > 0.0 && d3 > 0.0
}

/// Linearised behaviour at an equilibrium on the level set: eigenvalues `σ ± iν`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearRate {
    /// The largest real part `σ` (negative: the distance decays like `e^{σt}`).
    pub sigma: f64,
    /// The imaginary part `ν ≥ 0` (angular frequency of the spiral), 0 if real.
    pub nu: f64,
    /// The other real part when the eigenvalues are real (equal to `sigma` otherwise).
    pub sigma_other: f64,
}

/// The linearised rate at an axis equilibrium `point` of `body` (on the level set).
/// `None` if `point` is not on a coordinate axis.
#[must_use]
pub fn linear_rate(body: &RigidBody, point: &Vector<3>) -> Option<LinearRate> {
    let axis = (0..3).max_by(|&p, &q| point[p].abs().total_cmp(&point[q].abs()))?;
    let others: Vec<usize> = (0..3).filter(|&i| i != axis).collect();
    if others.iter().any(|&i| point[i] != 0.0) || point[axis] == 0.0 {
        return None;
    }
    let jac = jacobian(body, point);
    let (p, q) = (others[0], others[1]);
    let (a, b, c, d) = (jac[p][p], jac[p][q], jac[q][p], jac[q][q]);
    let half_trace = 0.5 * (a + d);
    let det = a * d - b * c;
    let disc = half_trace * half_trace - det;
    Some(if disc < 0.0 {
        LinearRate {
            sigma: half_trace,
            nu: (-disc).sqrt(),
            sigma_other: half_trace,
        }
    } else {
        let root = disc.sqrt();
        LinearRate {
            sigma: half_trace + root,
            nu: 0.0,
            sigma_other: half_trace - root,
        }
    })
}

/// Least-squares slope of `ln d` against `t`: the fitted exponential rate of a
/// distance that decays like `e^{σt}`. `None` with fewer than 3 positive samples.
#[must_use]
pub fn fit_exponential_rate(samples: impl IntoIterator<Item = (f64, f64)>) -> Option<f64> {
    let (mut n, mut st, mut sy, mut stt, mut sty) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (t, d) in samples {
        if d > 0.0 && d.is_finite() && t.is_finite() {
            let y = d.ln();
            n += 1.0;
            st += t;
            sy += y;
            stt += t * t;
            sty += t * y;
        }
    }
    let denom = n * stt - st * st;
    if n < 3.0 || denom <= 0.0 {
        return None;
    }
    Some((n * sty - st * sy) / denom)
}
