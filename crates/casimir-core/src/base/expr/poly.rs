//! The polynomial path: a formula that is a small polynomial in `x, y, z`
//! is also kept expanded, with its first derivatives' coefficients, and
//! evaluated from one table of powers. A polynomial of degree at most 2 (the
//! rigid body's `H` and `K`, most Hamiltonians and Casimirs on ℝ³) is kept
//! once more as `c + b·x + ½xᵀAx` ([`Quadratic`]): its gradient `b + Ax` is
//! nine multiply-adds, with no table.

use super::*;

/// A polynomial in three variables, `Σ c·x^a y^b z^d`, with the
/// coefficients of its first derivatives precomputed.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Polynomial {
    pub(super) terms: Vec<Monomial>,
    /// The highest power of each variable.
    pub(super) degree: [usize; 3],
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Monomial {
    /// The powers, as table indices (each ≤ [`MAX_POWER`]).
    pub(super) index: [usize; 3],
    pub(super) coefficient: f64,
    /// `coefficient · powers[i]`.
    pub(super) slopes: [f64; 3],
}

/// The largest polynomial kept in expanded form, in terms.
pub(super) const MAX_TERMS: usize = 64;
/// The highest power of one variable kept in expanded form.
pub(super) const MAX_POWER: usize = 12;

impl Polynomial {
    pub(super) fn constant(c: f64) -> Vec<([u8; 3], f64)> {
        vec![([0; 3], c)]
    }

    pub(super) fn add(
        mut a: Vec<([u8; 3], f64)>,
        b: &[([u8; 3], f64)],
        sign: f64,
    ) -> Vec<([u8; 3], f64)> {
        for &(p, c) in b {
            match a.iter_mut().find(|(q, _)| *q == p) {
                Some((_, d)) => *d += sign * c,
                None => a.push((p, sign * c)),
            }
        }
        a
    }

    pub(super) fn mul(a: &[([u8; 3], f64)], b: &[([u8; 3], f64)]) -> Option<Vec<([u8; 3], f64)>> {
        let mut out: Vec<([u8; 3], f64)> = Vec::new();
        for &(p, c) in a {
            for &(q, d) in b {
                let mut r = [0u8; 3];
                for i in 0..3 {
                    let sum = usize::from(p[i]) + usize::from(q[i]);
                    if sum > MAX_POWER {
                        return None;
                    }
                    r[i] = u8::try_from(sum).ok()?;
                }
                out = Self::add(out, &[(r, c * d)], 1.0);
                if out.len() > MAX_TERMS {
                    return None;
                }
            }
        }
        Some(out)
    }

    /// Expands postfix code, or `None` where it is not a small polynomial.
    pub(super) fn expand(code: &[Op]) -> Option<Self> {
        let mut stack: Vec<Vec<([u8; 3], f64)>> = Vec::new();
        let var = |i: u8, n: i32| -> Option<Vec<([u8; 3], f64)>> {
            let n = u8::try_from(n)
                .ok()
                .filter(|&n| usize::from(n) <= MAX_POWER)?;
            let mut p = [0u8; 3];
            p[usize::from(i) % 3] = n;
            Some(vec![(p, 1.0)])
        };
        for op in code {
            let next = match *op {
                Op::Const(c) => Self::constant(c),
                Op::Var(i) => var(i, 1)?,
                Op::VarPowi(i, n) => var(i, n)?,
                Op::Add | Op::Sub | Op::Mul => {
                    let b = stack.pop()?;
                    let a = stack.pop()?;
                    match *op {
                        Op::Add => Self::add(a, &b, 1.0),
                        Op::Sub => Self::add(a, &b, -1.0),
                        _ => Self::mul(&a, &b)?,
                    }
                }
                Op::Neg | Op::Scale(_) | Op::DivConst(..) => {
                    let mut a = stack.pop()?;
                    for (_, c) in &mut a {
                        *c = match *op {
                            Op::Neg => -*c,
                            Op::Scale(k) => *c * k,
                            Op::DivConst(k, _) => *c / k,
                            _ => unreachable!("a scaling"),
                        };
                    }
                    a
                }
                Op::Powi(n) if (0..=MAX_POWER as i32).contains(&n) => {
                    let a = stack.pop()?;
                    let mut r = Self::constant(1.0);
                    for _ in 0..n {
                        r = Self::mul(&r, &a)?;
                    }
                    r
                }
                _ => return None,
            };
            stack.push(next);
        }
        let terms = stack.pop()?;
        let mut degree = [0usize; 3];
        let terms: Vec<Monomial> = terms
            .into_iter()
            .filter(|(_, c)| *c != 0.0)
            .map(|(powers, coefficient)| {
                for i in 0..3 {
                    degree[i] = degree[i].max(usize::from(powers[i]));
                }
                Monomial {
                    index: powers.map(|p| usize::from(p).min(MAX_POWER)),
                    coefficient,
                    slopes: powers.map(|p| coefficient * f64::from(p)),
                }
            })
            .collect();
        Some(Self { terms, degree })
    }

    pub(super) fn small(&self) -> bool {
        // Most systems on ℝ³ in the literature are quadratic or cubic: a
        // table that small is set up in registers, not by a memset.
        self.degree.iter().all(|&d| d <= 3)
    }

    #[inline]
    pub(super) fn gradient(&self, x: &[f64; 3]) -> Dual {
        if self.small() {
            self.gradient_with(&power_table::<5>(x))
        } else {
            self.gradient_with(&power_table::<{ MAX_POWER + 2 }>(x))
        }
    }

    #[inline(always)]
    pub(super) fn gradient_with<const W: usize>(&self, p: &[[f64; W]; 3]) -> Dual {
        let (mut v, mut g0, mut g1, mut g2) = (0.0, 0.0, 0.0, 0.0);
        for m in &self.terms {
            let [a, b, d] = m.index;
            let (pa, pb, pd) = (p[0][a + 1], p[1][b + 1], p[2][d + 1]);
            v += m.coefficient * (pa * pb * pd);
            g0 += m.slopes[0] * (p[0][a] * pb * pd);
            g1 += m.slopes[1] * (pa * p[1][b] * pd);
            g2 += m.slopes[2] * (pa * pb * p[2][d]);
        }
        Dual { v, g: [g0, g1, g2] }
    }
}

/// `c + b·x + ½xᵀAx`, `A` symmetric: a polynomial of degree ≤ 2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Quadratic {
    pub(super) a: [[f64; 3]; 3],
    pub(super) b: [f64; 3],
    pub(super) c: f64,
    /// Whether `A` is diagonal (no cross terms: the rigid body's `H` and
    /// `K`): the gradient is then three multiply-adds.
    pub(super) diagonal: bool,
    /// Whether `A` is diagonal and `b = 0` (`Σ aᵢxᵢ²/2 + c`, the rigid
    /// body's `H` and `K`): the gradient is then three products, `aᵢᵢxᵢ`
    /// (which is `0 + aᵢᵢxᵢ` up to the sign of a zero).
    pub(super) scaling: bool,
}

impl Quadratic {
    /// The polynomial's quadratic form, or `None` above degree 2.
    pub(super) fn of(p: &Polynomial) -> Option<Self> {
        let mut q = Self {
            a: [[0.0; 3]; 3],
            b: [0.0; 3],
            c: 0.0,
            diagonal: false,
            scaling: false,
        };
        for m in &p.terms {
            let [i, j, k] = m.index;
            match i + j + k {
                0 => q.c += m.coefficient,
                1 => {
                    q.b[if i == 1 {
                        0
                    } else if j == 1 {
                        1
                    } else {
                        2
                    }] += m.coefficient
                }
                2 => {
                    // x_r x_s: ∂² = coefficient (r ≠ s) on both sides, 2·coefficient for r = s.
                    let mut axes = [0usize; 2];
                    let mut n = 0;
                    for (axis, power) in m.index.iter().enumerate() {
                        for _ in 0..*power {
                            axes[n] = axis;
                            n += 1;
                        }
                    }
                    let (r, s) = (axes[0], axes[1]);
                    if r == s {
                        q.a[r][r] += 2.0 * m.coefficient;
                    } else {
                        q.a[r][s] += m.coefficient;
                        q.a[s][r] += m.coefficient;
                    }
                }
                _ => return None,
            }
        }
        q.diagonal = (0..3).all(|r| (0..3).all(|s| r == s || q.a[r][s] == 0.0));
        q.scaling = q.diagonal && q.b == [0.0; 3];
        Some(q)
    }

    /// The gradient `b + Ax` alone.
    #[inline(always)]
    pub(super) fn slope(&self, x: &[f64; 3]) -> [f64; 3] {
        let a = &self.a;
        if self.scaling {
            return std::array::from_fn(|r| a[r][r] * x[r]);
        }
        if self.diagonal {
            return std::array::from_fn(|r| self.b[r] + a[r][r] * x[r]);
        }
        // Summed as a tree: two additions deep, not three.
        std::array::from_fn(|r| (self.b[r] + a[r][0] * x[0]) + (a[r][1] * x[1] + a[r][2] * x[2]))
    }

    /// `aᵢᵢ` where the form is a scaling (`A` diagonal, `b = 0`).
    #[inline(always)]
    pub(super) fn scales(&self) -> Option<[f64; 3]> {
        self.scaling.then(|| std::array::from_fn(|r| self.a[r][r]))
    }

    /// The value and gradient at `x`.
    #[inline(always)]
    pub(super) fn gradient(&self, x: &[f64; 3]) -> Dual {
        let g = self.slope(x);
        // c + b·x + ½xᵀAx = c + ½x·(b + g).
        let v = self.c
            + 0.5
                * (x[0] * (self.b[0] + g[0])
                    + x[1] * (self.b[1] + g[1])
                    + x[2] * (self.b[2] + g[2]));
        Dual { v, g }
    }
}

/// `p[i][k] = xᵢ^(k−1)`, with `p[i][0] = 0` standing for "x^−1" so that a
/// zero power's derivative term needs no branch (its slope is 0 too).
#[inline(always)]
pub(super) fn power_table<const W: usize>(x: &[f64; 3]) -> [[f64; W]; 3] {
    let mut p = [[0.0_f64; W]; 3];
    for i in 0..3 {
        p[i][1] = 1.0;
        // The whole row, whatever the degree: a fixed count unrolls.
        for k in 2..W {
            p[i][k] = p[i][k - 1] * x[i];
        }
    }
    p
}
