//! The Poisson structure of a system on ℝⁿ: the Lie–Poisson structures
//! casimir knows by name ([`Algebra`]), and the numerical tests every typed
//! structure passes before it runs ([`check`]).
//!
//! The tests run at [`SAMPLES`] fixed pseudo-random points of the cube
//! `[−1.5, 1.5]ⁿ` (a point where some formula is not finite is skipped):
//! `Π + Πᵀ = 0`; the Jacobi identity in coordinates,
//! `Σₗ (Πᵢₗ∂ₗΠⱼₖ + Πⱼₗ∂ₗΠₖᵢ + Πₖₗ∂ₗΠᵢⱼ) = 0` for every `i < j < k`, with the
//! entries' exact gradients; and `Π∇C = 0`, `Π∇Kⱼ = 0`. Each is compared
//! with the size of its own terms (relative tolerance `1e-9`), so a unit
//! change of the variables does not change the verdict. A failure names the
//! entry or index and the point. A kept Casimir whose gradient is parallel
//! to `∇C` (or to an earlier kept one's) at every sample point where both are
//! non-zero is refused: it is `C` (or that one) again up to a function of it,
//! and keeping it would stop the dissipation (or keep nothing new).

use super::{MAX_VARS, PoissonError, PoissonSystem, Where};
use crate::base::error::number;

/// The Lie–Poisson structures casimir knows by name (`â v = a × v`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Algebra {
    /// so(3)* in `x, y, z`: `Π = x̂`, the free rigid body's `Π₋`.
    So3,
    /// se(3)* in `m1, m2, m3, g1, g2, g3`: `Π = [[m̂, ĝ], [ĝ, 0]]` (the heavy top).
    Se3,
    /// so(4)* ≅ so(3)* ⊕ so(3)* in `a1, a2, a3, b1, b2, b3`: `Π = diag(â, b̂)`.
    So4,
}

impl Algebra {
    /// Every algebra, in the order shown.
    pub const ALL: [Algebra; 3] = [Algebra::So3, Algebra::Se3, Algebra::So4];

    /// Its name on the command line and in the page.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Algebra::So3 => "so3",
            Algebra::Se3 => "se3",
            Algebra::So4 => "so4",
        }
    }

    /// The algebra of a name.
    #[must_use]
    pub fn named(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|a| a.name() == name.trim())
    }

    /// Its variables.
    #[must_use]
    pub fn variables(self) -> &'static [&'static str] {
        match self {
            Algebra::So3 => &["x", "y", "z"],
            Algebra::Se3 => &["m1", "m2", "m3", "g1", "g2", "g3"],
            Algebra::So4 => &["a1", "a2", "a3", "b1", "b2", "b3"],
        }
    }

    /// `Π` as formulas, row by row.
    #[must_use]
    pub fn rows(self) -> Vec<Vec<String>> {
        let v = self.variables();
        // â for the three names a[0..3], as 3 × 3 blocks of text.
        let hat = |a: &[&str]| -> [[String; 3]; 3] {
            [
                ["0".into(), format!("-{}", a[2]), a[1].to_owned()],
                [a[2].to_owned(), "0".into(), format!("-{}", a[0])],
                [format!("-{}", a[1]), a[0].to_owned(), "0".into()],
            ]
        };
        let zero =
            || std::array::from_fn::<[String; 3], 3, _>(|_| ["0".into(), "0".into(), "0".into()]);
        let blocks: Vec<Vec<[[String; 3]; 3]>> = match self {
            Algebra::So3 => return hat(v).iter().map(|r| r.to_vec()).collect(),
            Algebra::Se3 => vec![vec![hat(&v[..3]), hat(&v[3..])], vec![hat(&v[3..]), zero()]],
            Algebra::So4 => vec![vec![hat(&v[..3]), zero()], vec![zero(), hat(&v[3..])]],
        };
        blocks
            .iter()
            .flat_map(|block_row| {
                (0..3).map(move |r| {
                    block_row
                        .iter()
                        .flat_map(|b| b[r].iter().cloned())
                        .collect()
                })
            })
            .collect()
    }
}

/// How many sample points the structure tests use.
pub const SAMPLES: usize = 16;

/// The sample points in `[−1.5, 1.5]ⁿ` (a fixed linear congruential sequence).
#[must_use]
pub fn sample_points(n: usize) -> Vec<Vec<f64>> {
    points_in_cube(n, SAMPLES, 0x9E37_79B9_7F4A_7C15)
}

/// `count` points of `[−1.5, 1.5]ⁿ` from a linear congruential sequence
/// started at `seed`: the same points on every machine.
#[must_use]
pub fn points_in_cube(n: usize, count: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut state: u64 = seed;
    let mut next = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 3.0 - 1.5
    };
    (0..count)
        .map(|_| (0..n).map(|_| next()).collect())
        .collect()
}

/// Relative tolerance of every structure test.
const TOLERANCE: f64 = 1e-9;

/// Whether `a` and `b` are both non-zero, finite and not parallel (to 1e-9).
fn independent(a: &[f64], b: &[f64]) -> bool {
    let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(p, q)| p * q).sum::<f64>();
    let (aa, bb, ab) = (dot(a, a), dot(b, b), dot(a, b));
    if !(aa.is_finite() && bb.is_finite() && aa > 0.0 && bb > 0.0) {
        return false;
    }
    (aa * bb - ab * ab) > 1e-9 * aa * bb
}

fn point(x: &[f64]) -> String {
    let parts: Vec<String> = x.iter().map(|v| format!("{v:.3}")).collect();
    format!("({})", parts.join(", "))
}

/// Tests the structure of a compiled system (see the module docs).
///
/// # Errors
/// The first test that fails, with its point.
pub fn check(system: &PoissonSystem) -> Result<(), PoissonError> {
    let n = system.dim();
    let mut tested = 0;
    // For each kept Kⱼ: whether some sample point shows it independent of C,
    // and of each earlier kept one.
    let kept = system.keep.len();
    let mut apart_from_c = vec![false; kept];
    let mut apart_from_kept = vec![vec![false; kept]; kept];
    for x in sample_points(n) {
        let grads: Vec<Vec<f64>> = std::iter::once(&system.c)
            .chain(&system.keep)
            .map(|f| PoissonSystem::gradient(f, &x, n))
            .collect();
        for j in 0..kept {
            apart_from_c[j] |= independent(&grads[j + 1], &grads[0]);
            for i in 0..j {
                apart_from_kept[j][i] |= independent(&grads[j + 1], &grads[i + 1]);
            }
        }
        let pi: Vec<Vec<super::Grad>> = (0..n)
            .map(|i| (0..n).map(|j| system.entry_gradient(&x, i, j)).collect())
            .collect();
        let finite = pi
            .iter()
            .flatten()
            .all(|e| e.v.is_finite() && e.g.iter().all(|g| g.is_finite()));
        if !finite {
            continue;
        }
        tested += 1;
        antisymmetry(&pi, &x)?;
        jacobi(&pi, &x, n)?;
        casimirs(system, &pi, &x)?;
    }
    for j in 0..kept {
        let label = format!("K{} = {:?}", j + 1, system.keep[j].source());
        if !apart_from_c[j] {
            return Err(PoissonError::new(
                Where::Keep(j),
                format!(
                    "{label} is the dissipated C = {:?} again (their gradients are parallel at every sample point): keeping it would stop the dissipation; keep another Casimir or none",
                    system.c.source()
                ),
            ));
        }
        if let Some(i) = (0..j).find(|&i| !apart_from_kept[j][i]) {
            return Err(PoissonError::new(
                Where::Keep(j),
                format!(
                    "{label} repeats K{} = {:?} (their gradients are parallel at every sample point); keep each Casimir once",
                    i + 1,
                    system.keep[i].source()
                ),
            ));
        }
    }
    if tested == 0 {
        return Err(PoissonError::new(
            Where::Poisson,
            format!(
                "Π is not finite at any of the {SAMPLES} sample points in [-1.5, 1.5]^{n}, so it cannot be tested"
            ),
        ));
    }
    Ok(())
}

fn antisymmetry(pi: &[Vec<super::Grad>], x: &[f64]) -> Result<(), PoissonError> {
    let n = pi.len();
    for i in 0..n {
        for j in i..n {
            let (a, b) = (pi[i][j].v, pi[j][i].v);
            if (a + b).abs() > TOLERANCE * (1.0 + a.abs() + b.abs()) {
                return Err(PoissonError::new(
                    Where::Poisson,
                    format!(
                        "Π is not antisymmetric: Π[{}][{}] = {} and Π[{}][{}] = {} at x = {}",
                        i + 1,
                        j + 1,
                        number(a),
                        j + 1,
                        i + 1,
                        number(b),
                        point(x)
                    ),
                ));
            }
        }
    }
    Ok(())
}

fn jacobi(pi: &[Vec<super::Grad>], x: &[f64], n: usize) -> Result<(), PoissonError> {
    debug_assert!(n <= MAX_VARS);
    for i in 0..n {
        for j in (i + 1)..n {
            for k in (j + 1)..n {
                let mut sum = 0.0;
                let mut size = 0.0;
                for l in 0..n {
                    for term in [
                        pi[i][l].v * pi[j][k].g[l],
                        pi[j][l].v * pi[k][i].g[l],
                        pi[k][l].v * pi[i][j].g[l],
                    ] {
                        sum += term;
                        size += term.abs();
                    }
                }
                if sum.abs() > TOLERANCE * (1.0 + size) {
                    return Err(PoissonError::new(
                        Where::Poisson,
                        format!(
                            "Π fails the Jacobi identity: the cyclic sum for (i, j, k) = ({}, {}, {}) is {}, not 0, at x = {}",
                            i + 1,
                            j + 1,
                            k + 1,
                            number(sum),
                            point(x)
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

fn casimirs(
    system: &PoissonSystem,
    pi: &[Vec<super::Grad>],
    x: &[f64],
) -> Result<(), PoissonError> {
    let n = pi.len();
    let candidates = std::iter::once((Where::Casimir, "C".to_owned(), &system.c)).chain(
        system
            .keep
            .iter()
            .enumerate()
            .map(|(j, k)| (Where::Keep(j), format!("K{}", j + 1), k)),
    );
    for (part, label, formula) in candidates {
        let grad = formula.eval::<super::Grad>(x);
        if !grad.v.is_finite() || grad.g.iter().any(|g| !g.is_finite()) {
            continue;
        }
        for i in 0..n {
            let terms = (0..n).map(|j| pi[i][j].v * grad.g[j]);
            let sum: f64 = terms.clone().sum();
            let size: f64 = terms.map(f64::abs).sum();
            if sum.abs() > TOLERANCE * (1.0 + size) {
                return Err(PoissonError::new(
                    part,
                    format!(
                        "{label} = {:?} is not a Casimir of Π: (Π∇{label})_{} = {}, not 0, at x = {}",
                        formula.source(),
                        i + 1,
                        number(sum),
                        point(x)
                    ),
                ));
            }
        }
    }
    Ok(())
}
