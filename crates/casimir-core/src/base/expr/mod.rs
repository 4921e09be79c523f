//! Formulas typed by a person: parsed once, compiled to a flat tape, and
//! evaluated with exact derivatives (forward-mode automatic differentiation).
//!
//! # Grammar
//! ```text
//! sum     := product (('+' | '-') product)*
//! product := unary (('*' | '/') unary)*
//! unary   := ('-' | '+') unary | power
//! power   := atom (('^' | '**') unary)?        right-associative: 2^3^2 = 2^9
//! atom    := number | name | name '(' sum ')' | '(' sum ')'
//! number  := 12 | 1.5 | .5 | 1. | 1e-3 | 2.5E+4
//! name    := variable | parameter | pi | e
//! ```
//! `-x^2` is `-(x^2)`, as in mathematics. The functions are `sqrt exp ln sin
//! cos tan sinh cosh tanh abs`. Which variables a formula may use is the
//! caller's [`Names`]: `x y z` and `x1 x2 x3` for a system on ℝ³, `c` for the
//! function φ of `C = φ(K)`. Parameters are named constants (`a`, `I1`, …),
//! substituted when the formula is compiled, so changing one recompiles.
//! A formula is at most [`MAX_LEN`] characters and [`MAX_DEPTH`] levels deep
//! (parentheses, unary signs and powers all count), so neither a long input nor
//! 5 000 nested parentheses can exhaust the stack: the parser stops with an
//! error at the limit.
//!
//! # Evaluation
//! The parse is compiled to postfix code for a small stack machine, with
//! constant sub-expressions folded and integer powers kept as `powi`. One
//! generic interpreter ([`Formula::eval`]) runs it on any [`Jet`]: plain `f64`
//! values, [`Dual`] numbers (value and gradient, for the vector field) and
//! [`Hyper`] numbers (value, gradient and Hessian, for Newton's method and the
//! stability test). Every derivative is exact up to rounding; there are no
//! finite differences.

use std::fmt;

mod block;
mod compile;
mod jet;
mod parse;
mod poly;
mod quadratic_n;
#[cfg(test)]
mod tests;

pub use block::{BlockScratch, LANES, Lanes};
use compile::*;
pub use jet::{Dual, DualOf, Hyper, HyperOf, Jet};
pub use parse::Op;
use parse::*;
use poly::*;
pub use quadratic_n::QuadraticN;

/// The longest formula accepted, in characters.
pub const MAX_LEN: usize = 20_000;
/// The deepest nesting accepted: every parenthesis, function call, sign and
/// power goes one level deeper.
pub const MAX_DEPTH: usize = 64;

/// Why a formula was refused: where (1-based character column) and what.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FormulaError {
    /// 1-based character column of the problem (0 for the whole formula).
    pub column: usize,
    /// What was wrong and what was expected.
    pub message: String,
}

impl fmt::Display for FormulaError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.column == 0 {
            write!(f, "{}", self.message)
        } else {
            write!(f, "at column {}: {}", self.column, self.message)
        }
    }
}

impl std::error::Error for FormulaError {}

/// Whether the formula text `source` names `name` (as a whole identifier, not
/// inside a longer one): how a parameter the formulas never use is found.
#[must_use]
pub fn mentions(source: &str, name: &str) -> bool {
    source
        .split(|c: char| !(c.is_alphanumeric() || c == '_'))
        .any(|word| word == name)
}

/// The parameters of `given` that none of `sources` uses, and those it uses.
#[must_use]
pub fn unused_parameters<'a>(
    given: &'a [(String, f64)],
    sources: &[&str],
) -> (Vec<&'a str>, Vec<&'a str>) {
    given
        .iter()
        .map(|(n, _)| n.as_str())
        .partition(|n| !sources.iter().any(|s| mentions(s, n)))
}

/// The names a formula may use: variables (by index) and parameters (by value).
#[derive(Clone, Debug, Default)]
pub struct Names {
    variables: Vec<(String, u8)>,
    parameters: Vec<(String, f64)>,
}

impl Names {
    /// `x y z` and `x1 x2 x3`, the coordinates of ℝ³, with these parameters.
    #[must_use]
    pub fn space(parameters: &[(String, f64)]) -> Self {
        let variables = [
            ("x", 0),
            ("y", 1),
            ("z", 2),
            ("x1", 0),
            ("x2", 1),
            ("x3", 2),
        ]
        .map(|(n, i)| (n.to_owned(), i))
        .to_vec();
        Self {
            variables,
            parameters: parameters.to_vec(),
        }
    }

    /// The single variable `c` (the argument of φ in `C = φ(K)`), with these parameters.
    #[must_use]
    pub fn casimir_argument(parameters: &[(String, f64)]) -> Self {
        Self {
            variables: vec![("c".to_owned(), 0)],
            parameters: parameters.to_vec(),
        }
    }

    /// Variables named by the caller, in order (the coordinates of ℝⁿ: the
    /// `i`-th name is variable `i`), with these parameters.
    #[must_use]
    pub fn list(variables: &[String], parameters: &[(String, f64)]) -> Self {
        Self {
            variables: variables
                .iter()
                .zip(0u8..)
                .map(|(n, i)| (n.clone(), i))
                .collect(),
            parameters: parameters.to_vec(),
        }
    }

    fn describe(&self) -> String {
        let mut vars: Vec<&str> = self.variables.iter().map(|(n, _)| n.as_str()).collect();
        vars.dedup();
        let mut out = format!("variables: {}", vars.join(", "));
        if !self.parameters.is_empty() {
            let params: Vec<&str> = self.parameters.iter().map(|(n, _)| n.as_str()).collect();
            out.push_str(&format!("; parameters: {}", params.join(", ")));
        }
        out.push_str("; constants: pi, e");
        out
    }
}

/// A one-argument function of the grammar.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Func {
    /// `sqrt`
    Sqrt,
    /// `exp`
    Exp,
    /// `ln`
    Ln,
    /// `sin`
    Sin,
    /// `cos`
    Cos,
    /// `tan`
    Tan,
    /// `sinh`
    Sinh,
    /// `cosh`
    Cosh,
    /// `tanh`
    Tanh,
    /// `abs`
    Abs,
}

impl Func {
    const ALL: [(&'static str, Func); 10] = [
        ("sqrt", Func::Sqrt),
        ("exp", Func::Exp),
        ("ln", Func::Ln),
        ("sin", Func::Sin),
        ("cos", Func::Cos),
        ("tan", Func::Tan),
        ("sinh", Func::Sinh),
        ("cosh", Func::Cosh),
        ("tanh", Func::Tanh),
        ("abs", Func::Abs),
    ];

    fn named(name: &str) -> Option<Self> {
        Self::ALL.iter().find(|(n, _)| *n == name).map(|&(_, f)| f)
    }

    /// `(f(a), f'(a), f''(a))`.
    #[must_use]
    pub fn with_derivatives(self, a: f64) -> (f64, f64, f64) {
        match self {
            Func::Sqrt => {
                let s = a.sqrt();
                (s, 0.5 / s, -0.25 / (s * a))
            }
            Func::Exp => {
                let e = a.exp();
                (e, e, e)
            }
            Func::Ln => (a.ln(), 1.0 / a, -1.0 / (a * a)),
            Func::Sin => {
                let (s, c) = a.sin_cos();
                (s, c, -s)
            }
            Func::Cos => {
                let (s, c) = a.sin_cos();
                (c, -s, -c)
            }
            Func::Tan => {
                let t = a.tan();
                let sec2 = 1.0 + t * t;
                (t, sec2, 2.0 * t * sec2)
            }
            Func::Sinh => (a.sinh(), a.cosh(), a.sinh()),
            Func::Cosh => (a.cosh(), a.sinh(), a.cosh()),
            Func::Tanh => {
                let t = a.tanh();
                let sech2 = 1.0 - t * t;
                (t, sech2, -2.0 * t * sech2)
            }
            Func::Abs => (a.abs(), if a < 0.0 { -1.0 } else { 1.0 }, 0.0),
        }
    }

    /// `f(a)` alone.
    #[must_use]
    pub fn value(self, a: f64) -> f64 {
        match self {
            Func::Sqrt => a.sqrt(),
            Func::Exp => a.exp(),
            Func::Ln => a.ln(),
            Func::Sin => a.sin(),
            Func::Cos => a.cos(),
            Func::Tan => a.tan(),
            Func::Sinh => a.sinh(),
            Func::Cosh => a.cosh(),
            Func::Tanh => a.tanh(),
            Func::Abs => a.abs(),
        }
    }
}

/// A compiled formula: its source, and postfix code for the stack machine.
#[derive(Clone, Debug, PartialEq)]
pub struct Formula {
    source: String,
    code: Vec<Op>,
    max_stack: usize,
    /// The same function as a sum of monomials, where it is a polynomial of
    /// modest size: the gradient's fast path.
    polynomial: Option<Polynomial>,
    /// The same polynomial as a quadratic form, where its degree is ≤ 2.
    quadratic: Option<Quadratic>,
}

/// The values and gradients of two formulas at one point, sharing the table
/// of powers where both are small polynomials (`H` and `K` of a system).
#[must_use]
#[inline(always)]
pub fn gradient_pair(a: &Formula, b: &Formula, x: &[f64; 3]) -> (Dual, Dual) {
    if let (Some(qa), Some(qb)) = (&a.quadratic, &b.quadratic) {
        return (qa.gradient(x), qb.gradient(x));
    }
    match (&a.polynomial, &b.polynomial) {
        (Some(pa), Some(pb)) if pa.small() && pb.small() => {
            let table = power_table::<5>(x);
            (pa.gradient_with(&table), pb.gradient_with(&table))
        }
        _ => (a.gradient(x), b.gradient(x)),
    }
}

/// Stack slots kept on the machine stack; deeper formulas use the heap.
const INLINE_STACK: usize = 8;

impl Formula {
    /// Parses and compiles `source` with the given names.
    ///
    /// # Errors
    /// The first problem found, with its column.
    pub fn parse(source: &str, names: &Names) -> Result<Self, FormulaError> {
        let length = source.chars().count();
        if length > MAX_LEN {
            return Err(FormulaError {
                column: 0,
                message: format!("the formula is {length} characters long; the limit is {MAX_LEN}"),
            });
        }
        if source.trim().is_empty() {
            return Err(FormulaError {
                column: 0,
                message: "the formula is empty".to_owned(),
            });
        }
        let mut parser = Parser {
            chars: source.chars().collect(),
            pos: 0,
            names,
            nodes: Vec::new(),
            depth: 0,
        };
        let root = parser.sum()?;
        if let Some(c) = parser.peek() {
            let hint = if c == ')' {
                "; there is no '(' to close"
            } else {
                "; expected an operator (+ - * / ^)"
            };
            return parser.error(parser.pos + 1, format!("unexpected '{c}'{hint}"));
        }
        let mut code = Vec::new();
        compile(&parser.nodes, root, &mut code);
        let max_stack = stack_depth(&code);
        // Expanded, a polynomial is evaluated term by term; it is kept only
        // where that is no longer than the code it replaces.
        // (The expanded forms are in x, y, z: a formula in more variables
        // has none, and is evaluated by the interpreter alone.)
        let in_space = names.variables.iter().all(|&(_, i)| i < 3);
        let polynomial = Polynomial::expand(&code)
            .filter(|p| in_space && names.variables.len() > 1 && p.terms.len() <= code.len() + 2);
        let quadratic = polynomial.as_ref().and_then(Quadratic::of);
        Ok(Self {
            source: source.to_owned(),
            code,
            max_stack,
            polynomial,
            quadratic,
        })
    }

    /// The text it was parsed from.
    #[must_use]
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The compiled instructions, in postfix order (constants folded).
    #[must_use]
    pub fn tape(&self) -> &[Op] {
        &self.code
    }

    /// Number of instructions (after constant folding).
    #[must_use]
    pub fn len(&self) -> usize {
        self.code.len()
    }

    /// Whether the code is empty (never, for a parsed formula).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.code.is_empty()
    }

    /// Whether the formula is a constant (uses no variable).
    #[must_use]
    pub fn is_constant(&self) -> bool {
        !self
            .code
            .iter()
            .any(|op| matches!(op, Op::Var(_) | Op::VarPowi(..)))
    }

    /// Runs the formula on jets: `vars[i]` is the value of variable `i`.
    #[must_use]
    #[inline]
    pub fn eval<T: Jet>(&self, vars: &[f64]) -> T {
        if self.max_stack <= INLINE_STACK {
            let mut stack = [T::constant(0.0); INLINE_STACK];
            self.run(vars, &mut stack)
        } else {
            let mut stack = vec![T::constant(0.0); self.max_stack];
            self.run(vars, &mut stack)
        }
    }

    /// The interpreter. The top of the stack is cached in `acc` (it lives in
    /// registers); a push spills it, so `stack` holds only pending left
    /// operands (slot 0 receives a dummy from the first push).
    #[inline]
    fn run<T: Jet>(&self, vars: &[f64], stack: &mut [T]) -> T {
        let var = |i: u8| {
            let i = usize::from(i);
            T::variable(i, vars.get(i).copied().unwrap_or(f64::NAN))
        };
        let mut acc = T::constant(0.0);
        let mut top = 0usize;
        for op in &self.code {
            acc = match *op {
                Op::Const(c) => {
                    stack[top] = acc;
                    top += 1;
                    T::constant(c)
                }
                Op::Var(i) => {
                    stack[top] = acc;
                    top += 1;
                    var(i)
                }
                Op::VarPowi(i, n) => {
                    stack[top] = acc;
                    top += 1;
                    var(i).powi(n)
                }
                Op::Add => {
                    top -= 1;
                    stack[top].add(acc)
                }
                Op::Sub => {
                    top -= 1;
                    stack[top].sub(acc)
                }
                Op::Mul => {
                    top -= 1;
                    stack[top].mul(acc)
                }
                Op::Div => {
                    top -= 1;
                    stack[top].div(acc)
                }
                Op::Pow => {
                    top -= 1;
                    stack[top].pow(acc)
                }
                Op::Neg => acc.neg(),
                Op::Scale(c) => acc.scale(c),
                Op::DivConst(c, inverse) => acc.div_const(c, inverse),
                Op::Powi(n) => acc.powi(n),
                Op::Powf(p) => acc.powf(p),
                Op::Apply(f) => acc.apply(f),
            };
        }
        acc
    }

    /// The value at `x` in ℝ³.
    #[must_use]
    pub fn value(&self, x: &[f64; 3]) -> f64 {
        self.eval::<f64>(x)
    }

    /// The value and gradient at `x`: the vector field's hot path.
    #[inline]
    ///
    /// The same machine as [`Formula::eval`] with [`Dual`] numbers, written
    /// out on four scalar stacks and four scalar accumulators: a `Dual`
    /// accumulator is kept in memory by the compiler and stored lane by lane,
    /// and reloading it whole stalls store-to-load forwarding (3× slower).
    #[must_use]
    pub fn gradient(&self, x: &[f64; 3]) -> Dual {
        if let Some(q) = &self.quadratic {
            return q.gradient(x);
        }
        if let Some(p) = &self.polynomial {
            return p.gradient(x);
        }
        self.interpreted_gradient(x)
    }

    /// The gradient alone where the formula is a polynomial of degree ≤ 2
    /// (nine multiply-adds), `None` otherwise: the vector field's fastest
    /// path, which needs no value.
    #[must_use]
    #[inline(always)]
    pub fn quadratic_gradient(&self, x: &[f64; 3]) -> Option<[f64; 3]> {
        self.quadratic.as_ref().map(|q| q.slope(x))
    }

    /// [`Formula::gradient`] through the stack machine, also for polynomials.
    #[must_use]
    pub fn interpreted_gradient(&self, x: &[f64; 3]) -> Dual {
        if self.max_stack <= INLINE_STACK {
            let mut s = [[0.0; INLINE_STACK]; 4];
            let [a, b, c, d] = &mut s;
            self.run_dual(x, [a, b, c, d])
        } else {
            let mut s = vec![vec![0.0; self.max_stack]; 4];
            let [a, b, c, d] = s.as_mut_slice() else {
                unreachable!("four stacks")
            };
            self.run_dual(x, [a, b, c, d])
        }
    }

    #[inline]
    fn run_dual(&self, x: &[f64; 3], stack: [&mut [f64]; 4]) -> Dual {
        let [sv, s0, s1, s2] = stack;
        let (mut v, mut g0, mut g1, mut g2) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
        let mut top = 0usize;
        for op in &self.code {
            match *op {
                Op::Const(_) | Op::Var(_) | Op::VarPowi(..) => {
                    sv[top] = v;
                    s0[top] = g0;
                    s1[top] = g1;
                    s2[top] = g2;
                    top += 1;
                    let (value, slope, lane) = match *op {
                        Op::Const(c) => (c, 0.0, 3),
                        Op::Var(i) => (x[usize::from(i) % 3], 1.0, i),
                        Op::VarPowi(i, n) => {
                            let xi = x[usize::from(i) % 3];
                            match n {
                                0 => (1.0, 0.0, i),
                                2 => (xi * xi, 2.0 * xi, i),
                                _ => {
                                    let p = xi.powi(n - 1);
                                    (p * xi, f64::from(n) * p, i)
                                }
                            }
                        }
                        _ => unreachable!("a push"),
                    };
                    v = value;
                    g0 = if lane == 0 { slope } else { 0.0 };
                    g1 = if lane == 1 { slope } else { 0.0 };
                    g2 = if lane == 2 { slope } else { 0.0 };
                }
                Op::Add | Op::Sub | Op::Mul | Op::Div | Op::Pow => {
                    top -= 1;
                    let (av, a0, a1, a2) = (sv[top], s0[top], s1[top], s2[top]);
                    match *op {
                        Op::Add => {
                            v += av;
                            g0 += a0;
                            g1 += a1;
                            g2 += a2;
                        }
                        Op::Sub => {
                            v = av - v;
                            g0 = a0 - g0;
                            g1 = a1 - g1;
                            g2 = a2 - g2;
                        }
                        Op::Mul => {
                            g0 = a0 * v + av * g0;
                            g1 = a1 * v + av * g1;
                            g2 = a2 * v + av * g2;
                            v *= av;
                        }
                        Op::Div => {
                            let q = av / v;
                            let inv = 1.0 / v;
                            g0 = (a0 - q * g0) * inv;
                            g1 = (a1 - q * g1) * inv;
                            g2 = (a2 - q * g2) * inv;
                            v = q;
                        }
                        _ => {
                            let r = Dual {
                                v: av,
                                g: [a0, a1, a2],
                            }
                            .pow(Dual { v, g: [g0, g1, g2] });
                            (v, g0, g1, g2) = (r.v, r.g[0], r.g[1], r.g[2]);
                        }
                    }
                }
                _ => {
                    let (value, slope) = match *op {
                        Op::Neg => (-v, -1.0),
                        Op::Scale(c) => (v * c, c),
                        Op::DivConst(c, inverse) => (v / c, inverse),
                        Op::Powi(n) => match n {
                            0 => (1.0, 0.0),
                            2 => (v * v, 2.0 * v),
                            _ => {
                                let p = v.powi(n - 1);
                                (p * v, f64::from(n) * p)
                            }
                        },
                        Op::Powf(p) => (v.powf(p), p * v.powf(p - 1.0)),
                        Op::Apply(f) => {
                            let (f0, f1, _) = f.with_derivatives(v);
                            (f0, f1)
                        }
                        _ => unreachable!("a unary operation"),
                    };
                    v = value;
                    g0 *= slope;
                    g1 *= slope;
                    g2 *= slope;
                }
            }
        }
        Dual { v, g: [g0, g1, g2] }
    }

    /// Whether [`Formula::gradient`] takes a fast path (the formula is a
    /// polynomial of modest size in `x y z`) rather than the stack machine.
    #[must_use]
    pub fn has_fast_gradient(&self) -> bool {
        self.quadratic.is_some() || self.polynomial.is_some()
    }

    /// The value, gradient and Hessian at `x`.
    #[must_use]
    pub fn hessian(&self, x: &[f64; 3]) -> Hyper {
        self.eval::<Hyper>(x)
    }
}

impl fmt::Display for Formula {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.source)
    }
}
