//! The stack machine run over a block of [`LANES`] points at once: the value
//! and gradient of a formula at every point of the block, for the paths
//! that integrate many starts together (the typed cloud's RK4 ensemble).
//!
//! # How it works
//! The scalar interpreter ([`Formula::interpreted_gradient`]) decodes every
//! instruction once per point: for a formula with a function in it (no
//! polynomial fast path) the `match` on the instruction, the stack traffic
//! and the branch mispredictions cost 20–40× the arithmetic. Here the points
//! are laid out in structure-of-arrays form (`x[i][l]` is variable `i` of
//! point `l`), every stack slot holds a whole block of values and of each
//! gradient component, and every instruction is one loop over the lanes,
//! which the compiler vectorises (`[f64; LANES]`, fixed length, no bounds
//! checks inside). The decoding is paid once per instruction per block.
//! Functions (`sin`, `exp`, …) are called lane by lane, as hand-written code
//! would call them.
//!
//! Each lane computes exactly what [`Formula::interpreted_gradient`]
//! computes for that point, operation for operation and in the same order,
//! so a block's values are bit-for-bit the scalar interpreter's (a test
//! holds it to that on every function of the grammar).

use super::{Formula, Func, Op};

/// Points in a block. 16 lanes of `f64` are four 256-bit vectors (two
/// 512-bit ones): enough to hide the decoding, few enough that a formula's
/// whole stack stays in the L1 cache.
pub const LANES: usize = 16;

/// One number for each point of a block.
pub type Lanes = [f64; LANES];

/// The stack a block is evaluated on, kept between calls so that the hot
/// loop allocates nothing.
#[derive(Clone, Debug, Default)]
pub struct BlockScratch {
    values: Vec<Lanes>,
    slopes: Vec<Lanes>,
}

const ZERO: Lanes = [0.0; LANES];

impl Formula {
    /// The value and gradient at the [`LANES`] points of `x` (variable `i`
    /// of point `l` is `x[i][l]`): the value into `value`, `∂/∂xᵢ` into
    /// `gradient[i]` for the `gradient.len()` first variables. A variable the
    /// formula names beyond `x` reads as NaN, as in [`Formula::eval`].
    #[inline(always)]
    pub fn gradient_block(
        &self,
        x: &[Lanes],
        scratch: &mut BlockScratch,
        value: &mut Lanes,
        gradient: &mut [Lanes],
    ) {
        let n = gradient.len();
        let depth = self.max_stack + 1;
        if scratch.values.len() < depth {
            scratch.values.resize(depth, ZERO);
        }
        if scratch.slopes.len() < depth * n {
            scratch.slopes.resize(depth * n, ZERO);
        }
        let (sv, sg) = (&mut scratch.values[..], &mut scratch.slopes[..]);
        let variable =
            |i: u8| -> Lanes { x.get(usize::from(i)).copied().unwrap_or([f64::NAN; LANES]) };
        let mut top = 0usize;
        for op in &self.code {
            match *op {
                Op::Const(c) => {
                    sv[top] = [c; LANES];
                    sg[top * n..(top + 1) * n].fill(ZERO);
                    top += 1;
                }
                Op::Var(i) => {
                    sv[top] = variable(i);
                    let g = &mut sg[top * n..(top + 1) * n];
                    g.fill(ZERO);
                    if let Some(row) = g.get_mut(usize::from(i)) {
                        *row = [1.0; LANES];
                    }
                    top += 1;
                }
                Op::VarPowi(i, p) => {
                    let xi = variable(i);
                    let (v, s) = powi_lanes(&xi, p);
                    sv[top] = v;
                    let g = &mut sg[top * n..(top + 1) * n];
                    g.fill(ZERO);
                    if let Some(row) = g.get_mut(usize::from(i)) {
                        *row = s;
                    }
                    top += 1;
                }
                Op::Add | Op::Sub | Op::Mul | Op::Div | Op::Pow => {
                    top -= 1;
                    let (lo, hi) = sv.split_at_mut(top);
                    let (a, b) = (&mut lo[top - 1], &hi[0]);
                    let (glo, ghi) = sg.split_at_mut(top * n);
                    let (ga, gb) = (&mut glo[(top - 1) * n..], &ghi[..n]);
                    binary(*op, a, b, ga, gb);
                }
                _ => {
                    let v = &mut sv[top - 1];
                    let slope = unary(*op, v);
                    for row in &mut sg[(top - 1) * n..top * n] {
                        for l in 0..LANES {
                            row[l] *= slope[l];
                        }
                    }
                }
            }
        }
        *value = sv[0];
        gradient.copy_from_slice(&sg[..n]);
    }
}

impl Formula {
    /// The gradient alone at the block's points where the formula is a
    /// polynomial of degree ≤ 2 (the rigid body's `H` and `K`), lane by lane
    /// as [`Formula::quadratic_gradient`] computes it at each point; `false`
    /// (and `out` untouched) otherwise.
    #[inline(always)]
    pub fn quadratic_slope_block(&self, x: &[Lanes; 3], out: &mut [Lanes; 3]) -> bool {
        let Some(q) = &self.quadratic else {
            return false;
        };
        let (a, b) = (&q.a, &q.b);
        for r in 0..3 {
            if q.diagonal {
                for l in 0..LANES {
                    out[r][l] = b[r] + a[r][r] * x[r][l];
                }
            } else {
                for l in 0..LANES {
                    out[r][l] =
                        (b[r] + a[r][0] * x[0][l]) + (a[r][1] * x[1][l] + a[r][2] * x[2][l]);
                }
            }
        }
        true
    }

    /// The gradient `x ↦ ∇f(x)` as a plain function where the formula is a
    /// polynomial of degree ≤ 2 (it rounds as [`Formula::quadratic_gradient`]):
    /// for loops over a block that the compiler vectorises whole, the
    /// coefficients held by value rather than looked up at every point.
    #[must_use]
    #[inline(always)]
    pub fn quadratic_slope_fn(&self) -> Option<impl Fn(&[f64; 3]) -> [f64; 3] + Copy> {
        let q = *self.quadratic.as_ref()?;
        Some(move |x: &[f64; 3]| q.slope(x))
    }

    /// The value and gradient at the block's points where the formula is a
    /// polynomial of degree ≤ 2, as [`Formula::gradient`] computes them at
    /// each point; `false` (and nothing written) otherwise.
    #[inline(always)]
    pub fn quadratic_gradient_block(
        &self,
        x: &[Lanes; 3],
        value: &mut Lanes,
        gradient: &mut [Lanes; 3],
    ) -> bool {
        if !self.quadratic_slope_block(x, gradient) {
            return false;
        }
        let Some(q) = &self.quadratic else {
            return false;
        };
        let (b, g) = (&q.b, &*gradient);
        for l in 0..LANES {
            value[l] = q.c
                + 0.5
                    * (x[0][l] * (b[0] + g[0][l])
                        + x[1][l] * (b[1] + g[1][l])
                        + x[2][l] * (b[2] + g[2][l]));
        }
        true
    }
}

/// `(aⁿ, n·aⁿ⁻¹)` lane by lane, as the scalar interpreter rounds them.
#[inline(always)]
fn powi_lanes(a: &Lanes, n: i32) -> (Lanes, Lanes) {
    let mut v = ZERO;
    let mut s = ZERO;
    match n {
        0 => v = [1.0; LANES],
        2 => {
            for l in 0..LANES {
                v[l] = a[l] * a[l];
                s[l] = 2.0 * a[l];
            }
        }
        _ => {
            for l in 0..LANES {
                let p = a[l].powi(n - 1);
                v[l] = p * a[l];
                s[l] = f64::from(n) * p;
            }
        }
    }
    (v, s)
}

/// `a ∘ b` into `a` (value and gradient rows), lane by lane.
#[inline(always)]
fn binary(op: Op, a: &mut Lanes, b: &Lanes, ga: &mut [Lanes], gb: &[Lanes]) {
    match op {
        Op::Add => {
            for l in 0..LANES {
                a[l] += b[l];
            }
            for (ra, rb) in ga.iter_mut().zip(gb) {
                for l in 0..LANES {
                    ra[l] += rb[l];
                }
            }
        }
        Op::Sub => {
            for l in 0..LANES {
                a[l] -= b[l];
            }
            for (ra, rb) in ga.iter_mut().zip(gb) {
                for l in 0..LANES {
                    ra[l] -= rb[l];
                }
            }
        }
        Op::Mul => {
            for (ra, rb) in ga.iter_mut().zip(gb) {
                for l in 0..LANES {
                    ra[l] = ra[l] * b[l] + a[l] * rb[l];
                }
            }
            for l in 0..LANES {
                a[l] *= b[l];
            }
        }
        Op::Div => {
            let mut q = ZERO;
            let mut inv = ZERO;
            for l in 0..LANES {
                q[l] = a[l] / b[l];
                inv[l] = 1.0 / b[l];
            }
            for (ra, rb) in ga.iter_mut().zip(gb) {
                for l in 0..LANES {
                    ra[l] = (ra[l] - q[l] * rb[l]) * inv[l];
                }
            }
            *a = q;
        }
        _ => {
            // a^b = exp(b·ln a), as `Jet::pow` on `Dual`: ln a carries the
            // slope 1/a, b·ln a the product rule, and the result the
            // slope a^b.
            for l in 0..LANES {
                let (ln_a, inv_a, _) = Func::Ln.with_derivatives(a[l]);
                let v = a[l].powf(b[l]);
                for (ra, rb) in ga.iter_mut().zip(gb) {
                    let slope_ln = ra[l] * inv_a;
                    let m = rb[l] * ln_a + b[l] * slope_ln;
                    ra[l] = m * v;
                }
                a[l] = v;
            }
        }
    }
}

/// A unary operation on the top's values, in place; returns each lane's
/// slope `f′(a)` (by which the gradient rows are then multiplied).
#[inline(always)]
fn unary(op: Op, v: &mut Lanes) -> Lanes {
    let mut slope = ZERO;
    match op {
        Op::Neg => {
            for l in 0..LANES {
                v[l] = -v[l];
            }
            slope = [-1.0; LANES];
        }
        Op::Scale(c) => {
            for l in 0..LANES {
                v[l] *= c;
            }
            slope = [c; LANES];
        }
        Op::DivConst(c, inverse) => {
            for l in 0..LANES {
                v[l] /= c;
            }
            slope = [inverse; LANES];
        }
        Op::Powi(n) => {
            let (value, s) = powi_lanes(v, n);
            *v = value;
            slope = s;
        }
        Op::Powf(p) => {
            for l in 0..LANES {
                let a = v[l];
                v[l] = a.powf(p);
                slope[l] = p * a.powf(p - 1.0);
            }
        }
        Op::Apply(Func::Abs) => {
            for l in 0..LANES {
                let a = v[l];
                v[l] = a.abs();
                slope[l] = if a < 0.0 { -1.0 } else { 1.0 };
            }
        }
        Op::Apply(f) => {
            for l in 0..LANES {
                let (f0, f1, _) = f.with_derivatives(v[l]);
                v[l] = f0;
                slope[l] = f1;
            }
        }
        _ => unreachable!("a unary operation"),
    }
    slope
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::expr::{Dual, Names};

    /// Every operation and function of the grammar, and a deep stack.
    const FORMULAS: [&str; 12] = [
        "sin(x)*y + cos(z)^3",
        "exp(-x^2) - ln(1 + y^2)/z",
        "sqrt(1 + x^2 + y^4) * tan(z/4)",
        "sinh(x/2) + cosh(y/3)*tanh(z)",
        "abs(x - y) + abs(z)^2/8",
        "(x + 1.5)^(y/4) + x^2.5",
        "x/3 - 2*y + z^5 - z^7/9",
        "-(x*y*z)^2 + (x + y*(z + x*(y - z*(x + 1))))",
        "1/(x^2 + y^2 + 1) + 2^z",
        "exp(sin(x)*cos(y)) * abs(tanh(z))",
        "x^0 + y^1 + (z)^0",
        "((((x + y) * (y + z)) * ((z + x) * (x - y))) - (((y - z) * (z - x)) * ((x * y) + (y * z))))",
    ];

    fn points() -> [[f64; 3]; LANES] {
        std::array::from_fn(|l| {
            let t = l as f64;
            [
                0.3 + 0.11 * t - 0.8 * (t * 0.7).sin(),
                0.9 - 0.05 * t,
                0.4 + 0.2 * (t * 1.3).cos(),
            ]
        })
    }

    #[test]
    fn a_block_is_bit_for_bit_the_scalar_interpreter() {
        let names = Names::space(&[]);
        let pts = points();
        let x: [Lanes; 3] = std::array::from_fn(|i| std::array::from_fn(|l| pts[l][i]));
        let mut scratch = BlockScratch::default();
        for source in FORMULAS {
            let f = Formula::parse(source, &names).expect(source);
            let mut value = ZERO;
            let mut gradient = [ZERO; 3];
            f.gradient_block(&x, &mut scratch, &mut value, &mut gradient);
            for (l, p) in pts.iter().enumerate() {
                let want: Dual = f.interpreted_gradient(p);
                let got = [value[l], gradient[0][l], gradient[1][l], gradient[2][l]];
                let want = [want.v, want.g[0], want.g[1], want.g[2]];
                for (g, w) in got.iter().zip(want) {
                    assert!(
                        g.to_bits() == w.to_bits() || (g.is_nan() && w.is_nan()),
                        "{source} at {p:?}: block {got:?}, scalar {want:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn more_variables_than_three_and_a_missing_one() {
        let vars: Vec<String> = (1..=6).map(|i| format!("m{i}")).collect();
        let names = Names::list(&vars, &[]);
        let f = Formula::parse("m1*m6 + sin(m4)*m2^2 - m5/m3", &names).expect("parses");
        let x: Vec<Lanes> = (0..6)
            .map(|i| std::array::from_fn(|l| 0.2 + 0.1 * i as f64 + 0.01 * l as f64))
            .collect();
        let mut scratch = BlockScratch::default();
        let mut value = ZERO;
        let mut gradient = vec![ZERO; 6];
        f.gradient_block(&x, &mut scratch, &mut value, &mut gradient);
        for l in 0..LANES {
            let p: Vec<f64> = x.iter().map(|r| r[l]).collect();
            let want = f.eval::<crate::base::expr::DualOf<6>>(&p);
            assert!((value[l] - want.v).abs() <= 1e-15 * want.v.abs().max(1.0));
            for i in 0..6 {
                assert!(
                    (gradient[i][l] - want.g[i]).abs() <= 1e-15 * want.g[i].abs().max(1.0),
                    "∂{i} at lane {l}: {} vs {}",
                    gradient[i][l],
                    want.g[i]
                );
            }
        }
        // Only five of the six variables given: m6 reads as NaN.
        f.gradient_block(&x[..5], &mut scratch, &mut value, &mut gradient[..5]);
        assert!(value.iter().all(|v| v.is_nan()));
    }
}
