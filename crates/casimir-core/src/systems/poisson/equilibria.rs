//! The equilibria of a system on ℝⁿ on the level of a start, and Theorem
//! 3.4's verdict on each.
//!
//! The dissipated flow keeps `H` and every kept `Kⱼ`, so it lives on the
//! level `M = {H = h, Kⱼ = kⱼ}`, and `C` is a Lyapunov function there:
//! `Ċ = −k‖∇H‖²‖P∇C‖²`. Its equilibria on `M` are the critical points of
//! `C` on `M`, `∇C = λ∇H + Σ μⱼ∇Kⱼ` (then `P∇C = 0`, and `Π∇H = 0` follows
//! from `Π∇C = Π∇Kⱼ = 0` where `λ ≠ 0`; a critical point with `Π∇H ≠ 0` is
//! not at rest, and is reported as moving). They are found by Newton's
//! method on the Lagrange system `(∇C − λ∇H − Σμⱼ∇Kⱼ, H − h, Kⱼ − kⱼ) = 0`
//! from the caller's seeds and pseudo-random points of a cube around the
//! start. Each is classified by the Hessian of `C − λH − Σμⱼ Kⱼ` on the
//! tangent space of `M` (the complement of `∇H, ∇Kⱼ`): positive definite is
//! a strict minimum of `C` on `M`, asymptotically stable there (ψ = C, as in
//! Theorem 3.4); negative definite a maximum, repelling; mixed a saddle; an
//! eigenvalue at rounding level decides nothing.

use super::{MAX_VARS, PoissonSystem};
use crate::base::expr::HyperOf;
use crate::base::linalg;
use crate::systems::custom::Stability;

type Jet2 = HyperOf<MAX_VARS>;

/// A critical point of `C` on the level of a start.
#[derive(Clone, Debug, PartialEq)]
pub struct Critical {
    /// Where it is.
    pub x: Vec<f64>,
    /// `λ` then `μ₁ … μ_m`: `∇C = λ∇H + Σ μⱼ∇Kⱼ` there.
    pub multipliers: Vec<f64>,
    /// The eigenvalues of the Hessian of `C − λH − Σμⱼ Kⱼ` on the level's
    /// tangent space, ascending.
    pub eigenvalues: Vec<f64>,
    /// Theorem 3.4's verdict.
    pub stability: Stability,
    /// `|Π∇H|` there: 0 (to rounding) at an equilibrium.
    pub speed: f64,
    /// `C` there.
    pub casimir: f64,
}

impl Critical {
    /// Whether the flow is at rest here (`Π∇H = 0` to rounding).
    #[must_use]
    pub fn at_rest(&self) -> bool {
        self.speed <= 1e-8 * (1.0 + self.x.iter().map(|v| v.abs()).fold(0.0, f64::max))
    }

    /// Whether starts come to rest here: asymptotically stable (Theorem
    /// 3.4) and at rest (what a cloud settles on, what a neighbourhood is
    /// certified around).
    #[must_use]
    pub fn is_attractor(&self) -> bool {
        self.stability == Stability::Asymptotic && self.at_rest()
    }
}

/// Seeds in the cube around the start (a fixed pseudo-random sequence).
const RANDOM_SEEDS: usize = 96;

impl PoissonSystem {
    fn jets(&self, x: &[f64]) -> (Jet2, Jet2, Vec<Jet2>) {
        (
            self.h.eval::<Jet2>(x),
            self.c.eval::<Jet2>(x),
            self.keep.iter().map(|k| k.eval::<Jet2>(x)).collect(),
        )
    }

    /// The critical points of `C` on the level of `x0` found from `seeds`
    /// and from points of the cube `|xᵢ − x0ᵢ| ≤ 1.5·|x0|∞`, each
    /// classified, sorted by `C`.
    #[must_use]
    pub fn critical_points(&self, x0: &[f64], seeds: &[Vec<f64>]) -> Vec<Critical> {
        let n = self.dim();
        let radius = 1.5 * x0.iter().map(|v| v.abs()).fold(0.0, f64::max).max(1e-3);
        let cube = super::structure::sample_points(n)
            .into_iter()
            .cycle()
            .take(RANDOM_SEEDS)
            .enumerate()
            .map(|(s, p)| {
                // The structure's points rescaled, each pass a different scale.
                let scale =
                    radius / 1.5 * (1.0 - 0.3 * (s / super::structure::SAMPLES) as f64 / 6.0);
                p.iter()
                    .zip(x0)
                    .map(|(u, c)| c + u * scale)
                    .collect::<Vec<f64>>()
            });
        let mut found: Vec<Critical> = Vec::new();
        let all: Vec<Vec<f64>> = seeds
            .iter()
            .cloned()
            .chain(std::iter::once(x0.to_vec()))
            .chain(cube)
            .collect();
        self.extend_critical(&mut found, x0, &all);
        found.sort_by(|a, b| a.casimir.total_cmp(&b.casimir));
        found
    }

    /// Adds to `list` the critical points on the level of `x0` that Newton's
    /// method finds from `seeds` and `list` lacks, in the order found
    /// (the points already listed keep their places and numbers).
    pub fn extend_critical(&self, list: &mut Vec<Critical>, x0: &[f64], seeds: &[Vec<f64>]) {
        let h = self.energy(x0);
        let k = self.kept_values(x0);
        for seed in seeds {
            let Some((x, multipliers)) = self.newton(seed.clone(), h, &k) else {
                continue;
            };
            let scale = 1.0 + x.iter().map(|v| v.abs()).fold(0.0, f64::max);
            if list.iter().any(|c| {
                c.x.iter()
                    .zip(&x)
                    .all(|(a, b)| (a - b).abs() <= 1e-6 * scale)
            }) {
                continue;
            }
            list.push(self.classify(x, multipliers));
        }
    }

    /// `(residual, Jacobian)` of the Lagrange system at `(x, λ, μ)`.
    fn lagrange(&self, z: &[f64], h: f64, k: &[f64]) -> (Vec<f64>, Vec<Vec<f64>>) {
        let n = self.dim();
        let m = self.kept();
        let x = &z[..n];
        let (hj, cj, kj) = self.jets(x);
        let lambda = z[n];
        let mu = &z[n + 1..];
        let size = n + 1 + m;
        let mut f = vec![0.0; size];
        let mut jac = vec![vec![0.0; size]; size];
        for i in 0..n {
            f[i] = cj.g[i] - lambda * hj.g[i] - (0..m).map(|j| mu[j] * kj[j].g[i]).sum::<f64>();
            for l in 0..n {
                jac[i][l] = cj.h[i][l]
                    - lambda * hj.h[i][l]
                    - (0..m).map(|j| mu[j] * kj[j].h[i][l]).sum::<f64>();
            }
            jac[i][n] = -hj.g[i];
            for j in 0..m {
                jac[i][n + 1 + j] = -kj[j].g[i];
            }
        }
        f[n] = hj.v - h;
        jac[n][..n].copy_from_slice(&hj.g[..n]);
        for j in 0..m {
            f[n + 1 + j] = kj[j].v - k[j];
            jac[n + 1 + j][..n].copy_from_slice(&kj[j].g[..n]);
        }
        (f, jac)
    }

    /// Newton's method with backtracking from `seed`, the multipliers
    /// started by least squares; `None` if it does not converge.
    fn newton(&self, seed: Vec<f64>, h: f64, k: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
        let n = self.dim();
        let mut z = seed;
        z.extend(self.least_squares_multipliers(&z));
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let scale = 1.0 + h.abs() + k.iter().map(|v| v.abs()).sum::<f64>();
        for _ in 0..80 {
            let (f, jac) = self.lagrange(&z, h, k);
            let r = norm(&f);
            if !r.is_finite() {
                return None;
            }
            if r <= 1e-12 * scale {
                let x = z[..n].to_vec();
                return Some((x, z[n..].to_vec()));
            }
            let step = linalg::solve(jac, f.iter().map(|v| -v).collect())?;
            let mut t = 1.0;
            loop {
                let trial: Vec<f64> = z.iter().zip(&step).map(|(a, d)| a + t * d).collect();
                let (ft, _) = self.lagrange(&trial, h, k);
                if norm(&ft) < r || t < 1e-4 {
                    z = trial;
                    break;
                }
                t *= 0.5;
            }
        }
        None
    }

    /// `(λ, μ)` minimising `|∇C − λ∇H − Σμⱼ∇Kⱼ|` at `x` (normal equations).
    fn least_squares_multipliers(&self, x: &[f64]) -> Vec<f64> {
        let p = self.pieces(x);
        let columns: Vec<&Vec<f64>> = std::iter::once(&p.grad_h).chain(&p.grad_k).collect();
        let gram: Vec<Vec<f64>> = columns
            .iter()
            .map(|a| columns.iter().map(|b| linalg::dot(a, b)).collect())
            .collect();
        let rhs: Vec<f64> = columns.iter().map(|a| linalg::dot(a, &p.grad_c)).collect();
        linalg::solve(gram, rhs).unwrap_or_else(|| vec![0.0; columns.len()])
    }

    fn classify(&self, x: Vec<f64>, multipliers: Vec<f64>) -> Critical {
        let n = self.dim();
        let (hj, cj, kj) = self.jets(&x);
        let hessian: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|l| {
                        cj.h[i][l]
                            - multipliers[0] * hj.h[i][l]
                            - kj.iter()
                                .zip(&multipliers[1..])
                                .map(|(kk, mu)| mu * kk.h[i][l])
                                .sum::<f64>()
                    })
                    .collect()
            })
            .collect();
        let normals: Vec<Vec<f64>> = std::iter::once(hj.g[..n].to_vec())
            .chain(kj.iter().map(|kk| kk.g[..n].to_vec()))
            .collect();
        let tangent = linalg::complement(&linalg::orthonormal(&normals), n);
        let restricted: Vec<Vec<f64>> = tangent
            .iter()
            .map(|u| {
                let hu: Vec<f64> = (0..n).map(|i| linalg::dot(&hessian[i], u)).collect();
                tangent.iter().map(|v| linalg::dot(v, &hu)).collect()
            })
            .collect();
        let eigenvalues = linalg::symmetric_eigenvalues(restricted);
        let size = eigenvalues.iter().map(|e| e.abs()).fold(0.0, f64::max);
        let tol = 1e-7 * size.max(1e-300);
        let stability = if eigenvalues.iter().any(|e| e.abs() <= tol) {
            Stability::Undecided
        } else if eigenvalues.iter().all(|&e| e > 0.0) {
            Stability::Asymptotic
        } else if eigenvalues.iter().all(|&e| e < 0.0) {
            Stability::Repelling
        } else {
            Stability::Saddle
        };
        let speed =
            linalg::dot(&self.poisson(&x, &hj.g[..n]), &self.poisson(&x, &hj.g[..n])).sqrt();
        Critical {
            casimir: cj.v,
            x,
            multipliers,
            eigenvalues,
            stability,
            speed,
        }
    }
}
