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
//! A slot keeps gradient rows only for the variables its value depends on
//! (a bit mask a slot, from the tape: `x·sin(y)` carries two rows, not
//! `n`); the others are zero and cost nothing. Each lane computes what
//! [`Formula::interpreted_gradient`] computes for that point, operation for
//! operation and in the same order with those zeros put in, so a block's
//! values are the scalar interpreter's bit for bit, up to the sign of a
//! zero derivative (a test holds it to that on every function of the
//! grammar).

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
    /// Which gradient rows each slot keeps (bit `i`: variable `i`).
    masks: Vec<u64>,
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
            scratch.masks.resize(depth, 0);
        }
        if scratch.slopes.len() < depth * n {
            scratch.slopes.resize(depth * n, ZERO);
        }
        let (sv, sg, sm) = (
            &mut scratch.values[..],
            &mut scratch.slopes[..],
            &mut scratch.masks[..],
        );
        let all: u64 = if n >= 64 { !0 } else { (1 << n) - 1 };
        let bit = |i: u8| if i < 64 { (1u64 << i) & all } else { 0 };
        let variable =
            |i: u8| -> Lanes { x.get(usize::from(i)).copied().unwrap_or([f64::NAN; LANES]) };
        let mut top = 0usize;
        for op in &self.code {
            match *op {
                Op::Const(c) => {
                    sv[top] = [c; LANES];
                    sm[top] = 0;
                    top += 1;
                }
                Op::Var(i) => {
                    sv[top] = variable(i);
                    sm[top] = bit(i);
                    if sm[top] != 0 {
                        sg[top * n + usize::from(i)] = [1.0; LANES];
                    }
                    top += 1;
                }
                Op::VarPowi(i, p) => {
                    let xi = variable(i);
                    let (v, s) = powi_lanes(&xi, p);
                    sv[top] = v;
                    sm[top] = bit(i);
                    if sm[top] != 0 {
                        sg[top * n + usize::from(i)] = s;
                    }
                    top += 1;
                }
                Op::Add | Op::Sub | Op::Mul | Op::Div | Op::Pow => {
                    top -= 1;
                    let (lo, hi) = sv.split_at_mut(top);
                    let (a, b) = (&mut lo[top - 1], &hi[0]);
                    let (glo, ghi) = sg.split_at_mut(top * n);
                    let (ga, gb) = (&mut glo[(top - 1) * n..], &mut ghi[..n]);
                    let masks = (sm[top - 1], sm[top]);
                    binary(*op, a, b, ga, gb, masks);
                    sm[top - 1] = masks.0 | masks.1;
                }
                _ => {
                    let v = &mut sv[top - 1];
                    let slope = unary(*op, v);
                    let g = &mut sg[(top - 1) * n..top * n];
                    for d in rows(sm[top - 1]) {
                        for l in 0..LANES {
                            g[d][l] *= slope[l];
                        }
                    }
                }
            }
        }
        *value = sv[0];
        for (d, row) in gradient.iter_mut().enumerate() {
            *row = if sm[0] >> d & 1 == 1 { sg[d] } else { ZERO };
        }
    }
}

/// The rows (variables) set in `mask`, lowest first.
#[inline(always)]
fn rows(mut mask: u64) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        (mask != 0).then(|| {
            let d = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            d
        })
    })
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
            if q.scaling {
                for l in 0..LANES {
                    out[r][l] = a[r][r] * x[r][l];
                }
            } else if q.diagonal {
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

    /// `(a₁, a₂, a₃)` where the formula is `Σ aᵢxᵢ²/2 + c` (its gradient the
    /// products `aᵢxᵢ`, as [`Formula::quadratic_gradient`] computes it).
    #[must_use]
    #[inline(always)]
    pub fn quadratic_scales(&self) -> Option<[f64; 3]> {
        self.quadratic.as_ref()?.scales()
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

/// `a ∘ b` into `a` (value and gradient rows), lane by lane. A slot's
/// gradient rows are kept only for the variables its value depends on
/// (`masks`: `a`'s and `b`'s, known from the tape); a row one side lacks is
/// zero there, and each formula below is the dense one with that zero put
/// in (`ra·b + a·0` is `ra·b`, `0 − q·rb` stays as written), so a lane
/// rounds as the scalar interpreter does (up to the sign of a zero).
#[inline(always)]
fn binary(op: Op, a: &mut Lanes, b: &Lanes, ga: &mut [Lanes], gb: &mut [Lanes], masks: (u64, u64)) {
    let (ma, mb) = masks;
    let (both, only_a, only_b) = (ma & mb, ma & !mb, mb & !ma);
    match op {
        Op::Add => {
            for l in 0..LANES {
                a[l] += b[l];
            }
            for d in rows(both) {
                for l in 0..LANES {
                    ga[d][l] += gb[d][l];
                }
            }
            for d in rows(only_b) {
                ga[d] = gb[d];
            }
        }
        Op::Sub => {
            for l in 0..LANES {
                a[l] -= b[l];
            }
            for d in rows(both) {
                for l in 0..LANES {
                    ga[d][l] -= gb[d][l];
                }
            }
            for d in rows(only_b) {
                for l in 0..LANES {
                    ga[d][l] = 0.0 - gb[d][l];
                }
            }
        }
        Op::Mul => {
            for d in rows(both) {
                for l in 0..LANES {
                    ga[d][l] = ga[d][l] * b[l] + a[l] * gb[d][l];
                }
            }
            for d in rows(only_a) {
                for l in 0..LANES {
                    ga[d][l] *= b[l];
                }
            }
            for d in rows(only_b) {
                for l in 0..LANES {
                    ga[d][l] = a[l] * gb[d][l];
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
            for d in rows(both) {
                for l in 0..LANES {
                    ga[d][l] = (ga[d][l] - q[l] * gb[d][l]) * inv[l];
                }
            }
            for d in rows(only_a) {
                for l in 0..LANES {
                    ga[d][l] *= inv[l];
                }
            }
            for d in rows(only_b) {
                for l in 0..LANES {
                    ga[d][l] = (0.0 - q[l] * gb[d][l]) * inv[l];
                }
            }
            *a = q;
        }
        _ => {
            // a^b = exp(b·ln a), as `Jet::pow` on `Dual`: ln a carries the
            // slope 1/a, b·ln a the product rule, and the result the
            // slope a^b. The rows made whole first (it is rare).
            for d in rows(only_b) {
                ga[d] = ZERO;
            }
            for d in rows(only_a) {
                gb[d] = ZERO;
            }
            for l in 0..LANES {
                let (ln_a, inv_a, _) = Func::Ln.with_derivatives(a[l]);
                let v = a[l].powf(b[l]);
                for d in rows(ma | mb) {
                    let slope_ln = ga[d][l] * inv_a;
                    let m = gb[d][l] * ln_a + b[l] * slope_ln;
                    ga[d][l] = m * v;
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
    fn a_block_rounds_as_the_scalar_interpreter() {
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
                if want.iter().any(|w| w.is_nan()) {
                    // A NaN slope spreads to every row of the scalar
                    // machine (0·NaN); a row the value does not depend on
                    // stays 0 here. Either way the point is not finite.
                    assert!(
                        got.iter().any(|g| g.is_nan()),
                        "{source} at {p:?}: block {got:?}, scalar {want:?}"
                    );
                    continue;
                }
                for (g, w) in got.iter().zip(want) {
                    // Equal, a zero's sign aside.
                    assert!(g == &w, "{source} at {p:?}: block {got:?}, scalar {want:?}");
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
