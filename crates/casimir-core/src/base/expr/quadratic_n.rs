//! The quadratic path in any number of variables: a formula whose tape
//! expands to a polynomial of degree at most 2 in `x₁ … xₙ` (the heavy
//! top's `H`, `C = −Π·Γ` and `|Γ|²`, so(4)'s, most Hamiltonians and
//! Casimirs of a Lie–Poisson system) is also kept as
//! `c + Σ bᵢxᵢ + Σ_{i≤j} aᵢⱼxᵢxⱼ` with its nonzero terms listed
//! ([`QuadraticN::of`]), and the block field on ℝⁿ
//! (`systems/poisson/block.rs`, before the block machine) evaluates it lane
//! by lane as that sum ([`QuadraticN::gradient_block`]): the gradient `∂ₖ = bₖ + Σ aₖⱼxⱼ (+ 2aₖₖxₖ)` is a handful of
//! multiply-adds a lane, where the stack machine pushes every slope row of
//! every instruction.
//!
//! The expansion runs the tape symbolically on dense coefficient arrays
//! (`MAX_VARS` variables); an operation that leaves degree 2 (a product of
//! two linear factors is the most it takes), a function, a power that is
//! not 0, 1 or 2, or a division by a non-constant gives `None` and the
//! formula keeps the stack machine alone. The sum rounds differently from
//! the tape (the coefficients are folded: `m1^2/(2*I1)` is one multiply by
//! `1/(2·I1)`, not a division): a few units in the last place, which the
//! tests of the block field allow.
//!
//! The system on ℝⁿ keeps these forms beside its formulas rather than each
//! [`Formula`] keeping one: a larger `Formula` slowed the typed field on ℝ³
//! that never uses it (the formula benchmark's (c), 0.676 → 0.64 of its
//! twin, with the form boxed; 0.51 unboxed).

use super::{Formula, LANES, Lanes, Op};

/// The most variables the expansion follows (a system on ℝⁿ has at most
/// nine).
const MAX_VARS: usize = 9;

/// A polynomial of degree ≤ 2 in dense form, while the tape is expanded.
#[derive(Clone, Copy)]
struct Dense {
    c: f64,
    b: [f64; MAX_VARS],
    /// `a[i][j]` for `i ≤ j`: the coefficient of `xᵢxⱼ`.
    a: [[f64; MAX_VARS]; MAX_VARS],
    degree: u8,
}

impl Dense {
    fn constant(c: f64) -> Self {
        Self {
            c,
            b: [0.0; MAX_VARS],
            a: [[0.0; MAX_VARS]; MAX_VARS],
            degree: 0,
        }
    }

    fn variable(i: usize) -> Option<Self> {
        let mut v = Self::constant(0.0);
        *v.b.get_mut(i)? = 1.0;
        v.degree = 1;
        Some(v)
    }

    fn scaled(mut self, k: f64) -> Self {
        self.c *= k;
        for v in &mut self.b {
            *v *= k;
        }
        for row in &mut self.a {
            for v in row {
                *v *= k;
            }
        }
        self
    }

    fn added(mut self, other: &Self, sign: f64) -> Self {
        self.c += sign * other.c;
        for (v, w) in self.b.iter_mut().zip(&other.b) {
            *v += sign * w;
        }
        for (row, other) in self.a.iter_mut().zip(&other.a) {
            for (v, w) in row.iter_mut().zip(other) {
                *v += sign * w;
            }
        }
        self.degree = self.degree.max(other.degree);
        self
    }

    fn times(&self, other: &Self) -> Option<Self> {
        if self.degree + other.degree > 2 {
            return None;
        }
        // One factor is constant, or both are linear.
        if self.degree == 0 {
            return Some(other.scaled(self.c));
        }
        if other.degree == 0 {
            return Some(self.scaled(other.c));
        }
        let mut r = Self::constant(self.c * other.c);
        r.degree = 2;
        for i in 0..MAX_VARS {
            r.b[i] = self.c * other.b[i] + other.c * self.b[i];
            for j in 0..MAX_VARS {
                let p = self.b[i] * other.b[j];
                if p != 0.0 {
                    let (lo, hi) = (i.min(j), i.max(j));
                    r.a[lo][hi] += p;
                }
            }
        }
        Some(r)
    }
}

/// A formula of degree ≤ 2 as the sum of its nonzero terms (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct QuadraticN {
    c: f64,
    /// `(i, bᵢ)`.
    linear: Vec<(usize, f64)>,
    /// `(i, j, aᵢⱼ)`, `i ≤ j`.
    square: Vec<(usize, usize, f64)>,
}

impl QuadraticN {
    /// The formula's quadratic form, or `None` (module docs).
    #[must_use]
    pub fn of(formula: &Formula) -> Option<Self> {
        let mut stack: Vec<Dense> = Vec::new();
        for op in formula.tape() {
            let next = match *op {
                Op::Const(c) => Dense::constant(c),
                Op::Var(i) => Dense::variable(usize::from(i))?,
                Op::VarPowi(i, p) => {
                    let v = Dense::variable(usize::from(i))?;
                    power(&v, p)?
                }
                Op::Add | Op::Sub | Op::Mul | Op::Div => {
                    let b = stack.pop()?;
                    let a = stack.pop()?;
                    match *op {
                        Op::Add => a.added(&b, 1.0),
                        Op::Sub => a.added(&b, -1.0),
                        Op::Mul => a.times(&b)?,
                        _ if b.degree == 0 && b.c != 0.0 => a.scaled(1.0 / b.c),
                        _ => return None,
                    }
                }
                Op::Neg => stack.pop()?.scaled(-1.0),
                Op::Scale(k) => stack.pop()?.scaled(k),
                Op::DivConst(_, inverse) => stack.pop()?.scaled(inverse),
                Op::Powi(p) => power(&stack.pop()?, p)?,
                _ => return None,
            };
            stack.push(next);
        }
        let d = stack.pop()?;
        if !stack.is_empty() {
            return None;
        }
        let finite = d.c.is_finite()
            && d.b.iter().all(|v| v.is_finite())
            && d.a.iter().flatten().all(|v| v.is_finite());
        if !finite {
            return None;
        }
        let linear = (0..MAX_VARS)
            .filter(|&i| d.b[i] != 0.0)
            .map(|i| (i, d.b[i]))
            .collect();
        let square = (0..MAX_VARS)
            .flat_map(|i| (i..MAX_VARS).map(move |j| (i, j)))
            .filter(|&(i, j)| d.a[i][j] != 0.0)
            .map(|(i, j)| (i, j, d.a[i][j]))
            .collect();
        Some(Self {
            c: d.c,
            linear,
            square,
        })
    }

    /// The value and the `gradient.len()` gradient rows at the block's
    /// points `x` (rows past `x` read as NaN, as the stack machine's).
    #[inline(always)]
    pub fn gradient_block(&self, x: &[Lanes], value: &mut Lanes, gradient: &mut [Lanes]) {
        let nan = [f64::NAN; LANES];
        let at = |i: usize| x.get(i).unwrap_or(&nan);
        let mut v = [self.c; LANES];
        for row in gradient.iter_mut() {
            *row = [0.0; LANES];
        }
        for &(i, b) in &self.linear {
            let xi = at(i);
            for l in 0..LANES {
                v[l] += b * xi[l];
            }
            if let Some(g) = gradient.get_mut(i) {
                for gl in g.iter_mut() {
                    *gl += b;
                }
            }
        }
        for &(i, j, a) in &self.square {
            let (xi, xj) = (*at(i), *at(j));
            for l in 0..LANES {
                v[l] += a * xi[l] * xj[l];
            }
            if i == j {
                if let Some(g) = gradient.get_mut(i) {
                    for l in 0..LANES {
                        g[l] += 2.0 * a * xi[l];
                    }
                }
            } else {
                if let Some(g) = gradient.get_mut(i) {
                    for l in 0..LANES {
                        g[l] += a * xj[l];
                    }
                }
                if let Some(g) = gradient.get_mut(j) {
                    for l in 0..LANES {
                        g[l] += a * xi[l];
                    }
                }
            }
        }
        *value = v;
    }
}

/// `v^p` for `p ∈ {0, 1, 2}`, or `None`.
fn power(v: &Dense, p: i32) -> Option<Dense> {
    match p {
        0 => Some(Dense::constant(1.0)),
        1 => Some(*v),
        2 => v.times(v),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::super::{DualOf, Formula, Names};
    use super::*;

    fn formula(src: &str) -> Formula {
        let names: Vec<String> = (1..=6).map(|i| format!("x{i}")).collect();
        let parameters = vec![("a".to_owned(), 1.7), ("b".to_owned(), -0.4)];
        Formula::parse(src, &Names::list(&names, &parameters)).expect(src)
    }

    /// Formulas of degree ≤ 2 take the quadratic path and give the
    /// interpreter's value and gradient at every lane to rounding; those of
    /// higher degree, with a function or a division by a variable do not
    /// take it.
    #[test]
    fn quadratics_in_six_variables_are_the_interpreter_s() {
        let quadratic = [
            "x1^2/(2*a) + x2^2/1.6 + x3^2 + b*x6",
            "-(x1*x4 + x2*x5 + x3*x6)",
            "(x4 - 1)^2 + 3*(x5 + x1)*(x2 - b) - x6/a + 7",
            "((x1 + x2)^2 - x3*x3)/4 - (-x5)",
            "x1^1 * x2^0 + 2",
        ];
        let other = [
            "x1^3",
            "sin(x1)",
            "x1/x2",
            "x1*x2*x3",
            "exp(x4)*x1",
            "abs(x2)",
        ];
        for src in other {
            assert!(
                QuadraticN::of(&formula(src)).is_none(),
                "{src} is not quadratic"
            );
        }
        let x: Vec<Lanes> = (0..6)
            .map(|i| std::array::from_fn(|l| 0.3 * i as f64 - 0.7 + 0.11 * l as f64))
            .collect();
        for src in quadratic {
            let f = formula(src);
            let q = QuadraticN::of(&f).unwrap_or_else(|| panic!("{src} is quadratic"));
            let (mut value, mut gradient) = ([0.0; LANES], vec![[0.0; LANES]; 6]);
            q.gradient_block(&x, &mut value, &mut gradient);
            for l in 0..LANES {
                let point: Vec<f64> = x.iter().map(|r| r[l]).collect();
                let want = f.eval::<DualOf<6>>(&point);
                let scale = 1.0 + want.v.abs() + want.g.iter().map(|g| g.abs()).sum::<f64>();
                assert!((value[l] - want.v).abs() <= 1e-14 * scale, "{src}: value");
                for i in 0..6 {
                    assert!(
                        (gradient[i][l] - want.g[i]).abs() <= 1e-14 * scale,
                        "{src}: ∂{i} at lane {l}: {} vs {}",
                        gradient[i][l],
                        want.g[i]
                    );
                }
            }
        }
    }
}
