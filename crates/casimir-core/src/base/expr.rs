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

/// A number the interpreter can run on: a value and whatever derivatives it carries.
pub trait Jet: Copy {
    /// A constant.
    fn constant(c: f64) -> Self;
    /// The variable with index `i` at value `x`.
    fn variable(i: usize, x: f64) -> Self;
    /// The value.
    fn value(&self) -> f64;
    /// `a + b`.
    #[must_use]
    fn add(self, b: Self) -> Self;
    /// `a − b`.
    #[must_use]
    fn sub(self, b: Self) -> Self;
    /// `a · b`.
    #[must_use]
    fn mul(self, b: Self) -> Self;
    /// `a / b`.
    #[must_use]
    fn div(self, b: Self) -> Self;
    /// `−a`.
    #[must_use]
    fn neg(self) -> Self;
    /// `a · c` for a constant `c`.
    #[must_use]
    fn scale(self, c: f64) -> Self;
    /// `a / c` for a constant `c` with `inverse = 1/c`: the value divided,
    /// the derivatives scaled.
    #[must_use]
    fn div_const(self, c: f64, inverse: f64) -> Self;
    /// `f(a)` given `f(a), f'(a), f''(a)` (the chain rule).
    #[must_use]
    fn chain(self, f: (f64, f64, f64)) -> Self;
    /// `aⁿ`.
    #[must_use]
    fn powi(self, n: i32) -> Self {
        // a⁰ = 1 and a¹ = a, also at a = 0 (where n·a^(n−1) would be 0·∞).
        match n {
            0 => return Self::constant(1.0),
            1 => return self,
            _ => {}
        }
        let a = self.value();
        let n_f = f64::from(n);
        let f = (
            a.powi(n),
            n_f * a.powi(n - 1),
            n_f * (n_f - 1.0) * a.powi(n - 2),
        );
        self.chain(f)
    }
    /// `a^p` for a constant, non-integer `p`.
    #[must_use]
    fn powf(self, p: f64) -> Self {
        let a = self.value();
        self.chain((
            a.powf(p),
            p * a.powf(p - 1.0),
            p * (p - 1.0) * a.powf(p - 2.0),
        ))
    }
    /// `a^b = exp(b ln a)`.
    #[must_use]
    fn pow(self, b: Self) -> Self {
        let ln_a = self.chain(Func::Ln.with_derivatives(self.value()));
        let v = self.value().powf(b.value());
        b.mul(ln_a).chain((v, v, v))
    }
    /// `f(a)` for one of the grammar's functions.
    #[must_use]
    fn apply(self, f: Func) -> Self {
        self.chain(f.with_derivatives(self.value()))
    }
}

impl Jet for f64 {
    fn constant(c: f64) -> Self {
        c
    }
    fn variable(_: usize, x: f64) -> Self {
        x
    }
    fn value(&self) -> f64 {
        *self
    }
    fn add(self, b: Self) -> Self {
        self + b
    }
    fn sub(self, b: Self) -> Self {
        self - b
    }
    fn mul(self, b: Self) -> Self {
        self * b
    }
    fn div(self, b: Self) -> Self {
        self / b
    }
    fn neg(self) -> Self {
        -self
    }
    fn scale(self, c: f64) -> Self {
        self * c
    }
    fn div_const(self, c: f64, _: f64) -> Self {
        self / c
    }
    fn chain(self, f: (f64, f64, f64)) -> Self {
        f.0
    }
    fn powi(self, n: i32) -> Self {
        f64::powi(self, n)
    }
    fn powf(self, p: f64) -> Self {
        f64::powf(self, p)
    }
    fn pow(self, b: Self) -> Self {
        f64::powf(self, b)
    }
    fn apply(self, f: Func) -> Self {
        f.value(self)
    }
}

/// A value with its gradient in ℝ³ (first-order forward mode).
///
/// Every operation works on all four lanes `(v, ∂₁, ∂₂, ∂₃)` at once and the
/// type is 32-byte aligned, so the interpreter's accumulator is stored and
/// loaded whole (a lane-by-lane store followed by a whole load stalls the
/// store-to-load forwarding of x86 cores, which cost 3× here).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub struct Dual {
    /// The value.
    pub v: f64,
    /// The gradient.
    pub g: [f64; 3],
}

impl Dual {
    #[inline]
    fn lanes(self) -> [f64; 4] {
        [self.v, self.g[0], self.g[1], self.g[2]]
    }
    #[inline]
    fn from_lanes(l: [f64; 4]) -> Self {
        Self {
            v: l[0],
            g: [l[1], l[2], l[3]],
        }
    }
    #[inline]
    fn zip(self, b: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let (a, b) = (self.lanes(), b.lanes());
        Self::from_lanes(std::array::from_fn(|i| f(a[i], b[i])))
    }
    #[inline]
    fn times(self, m: [f64; 4]) -> Self {
        let a = self.lanes();
        Self::from_lanes(std::array::from_fn(|i| a[i] * m[i]))
    }
}

impl Jet for Dual {
    fn constant(c: f64) -> Self {
        Self { v: c, g: [0.0; 3] }
    }
    fn variable(i: usize, x: f64) -> Self {
        // Built without an indexed store, which would go through memory.
        let g = [0, 1, 2].map(|j| if i == j { 1.0 } else { 0.0 });
        Self { v: x, g }
    }
    fn value(&self) -> f64 {
        self.v
    }
    fn add(self, b: Self) -> Self {
        self.zip(b, |a, b| a + b)
    }
    fn sub(self, b: Self) -> Self {
        self.zip(b, |a, b| a - b)
    }
    fn mul(self, b: Self) -> Self {
        // (a b)' = a' b + a b': lanes of a times b.v, plus a.v times lanes of b
        // (lane 0 corrected to the plain product).
        let (a, bl) = (self.lanes(), b.lanes());
        let mut l: [f64; 4] = std::array::from_fn(|i| a[i] * b.v + self.v * bl[i]);
        l[0] = self.v * b.v;
        Self::from_lanes(l)
    }
    fn div(self, b: Self) -> Self {
        let v = self.v / b.v;
        let inv = 1.0 / b.v;
        let (a, bl) = (self.lanes(), b.lanes());
        let mut l: [f64; 4] = std::array::from_fn(|i| (a[i] - v * bl[i]) * inv);
        l[0] = v;
        Self::from_lanes(l)
    }
    fn neg(self) -> Self {
        self.times([-1.0; 4])
    }
    fn scale(self, c: f64) -> Self {
        self.times([c; 4])
    }
    fn div_const(self, c: f64, inverse: f64) -> Self {
        let mut d = self.times([inverse; 4]);
        d.v = self.v / c;
        d
    }
    fn chain(self, f: (f64, f64, f64)) -> Self {
        let mut d = self.times([f.1; 4]);
        d.v = f.0;
        d
    }
    fn powi(self, n: i32) -> Self {
        if n == 0 {
            return Self::constant(1.0);
        }
        if n == 2 {
            let mut d = self.times([2.0 * self.v; 4]);
            d.v = self.v * self.v;
            return d;
        }
        let p = self.v.powi(n - 1);
        let mut d = self.times([f64::from(n) * p; 4]);
        d.v = p * self.v;
        d
    }
}

/// A value with its gradient and Hessian in ℝ³ (second-order forward mode).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hyper {
    /// The value.
    pub v: f64,
    /// The gradient.
    pub g: [f64; 3],
    /// The Hessian (symmetric).
    pub h: [[f64; 3]; 3],
}

impl Jet for Hyper {
    fn constant(c: f64) -> Self {
        Self {
            v: c,
            g: [0.0; 3],
            h: [[0.0; 3]; 3],
        }
    }
    fn variable(i: usize, x: f64) -> Self {
        let mut g = [0.0; 3];
        g[i] = 1.0;
        Self {
            v: x,
            g,
            h: [[0.0; 3]; 3],
        }
    }
    fn value(&self) -> f64 {
        self.v
    }
    fn add(self, b: Self) -> Self {
        Self {
            v: self.v + b.v,
            g: std::array::from_fn(|i| self.g[i] + b.g[i]),
            h: std::array::from_fn(|i| std::array::from_fn(|j| self.h[i][j] + b.h[i][j])),
        }
    }
    fn sub(self, b: Self) -> Self {
        self.add(b.neg())
    }
    fn mul(self, b: Self) -> Self {
        Self {
            v: self.v * b.v,
            g: std::array::from_fn(|i| self.g[i] * b.v + self.v * b.g[i]),
            h: std::array::from_fn(|i| {
                std::array::from_fn(|j| {
                    self.h[i][j] * b.v
                        + self.v * b.h[i][j]
                        + self.g[i] * b.g[j]
                        + self.g[j] * b.g[i]
                })
            }),
        }
    }
    fn div(self, b: Self) -> Self {
        let r = b.chain((1.0 / b.v, -1.0 / (b.v * b.v), 2.0 / (b.v * b.v * b.v)));
        let mut q = self.mul(r);
        q.v = self.v / b.v;
        q
    }
    fn neg(self) -> Self {
        self.scale(-1.0)
    }
    fn scale(self, c: f64) -> Self {
        Self {
            v: self.v * c,
            g: self.g.map(|g| g * c),
            h: self.h.map(|row| row.map(|h| h * c)),
        }
    }
    fn div_const(self, c: f64, inverse: f64) -> Self {
        let mut q = self.scale(inverse);
        q.v = self.v / c;
        q
    }
    fn chain(self, f: (f64, f64, f64)) -> Self {
        Self {
            v: f.0,
            g: self.g.map(|g| g * f.1),
            h: std::array::from_fn(|i| {
                std::array::from_fn(|j| f.1 * self.h[i][j] + f.2 * self.g[i] * self.g[j])
            }),
        }
    }
}

/// One instruction of the stack machine.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Op {
    Const(f64),
    Var(u8),
    Add,
    Sub,
    Mul,
    Div,
    Neg,
    /// Multiply the top by a constant.
    Scale(f64),
    /// Divide the top by a constant `c` (kept apart from `Scale` so that the
    /// value of `x/3` rounds as typed); derivatives are scaled by `1/c`.
    DivConst(f64, f64),
    /// A variable raised to an integer power (`x^2`), fused.
    VarPowi(u8, i32),
    Powi(i32),
    Powf(f64),
    Pow,
    Apply(Func),
}

/// The parse tree, built in an arena and dropped after compiling.
#[derive(Clone, Debug)]
enum Node {
    Number(f64),
    Var(u8),
    Neg(usize),
    Binary(char, usize, usize),
    Call(Func, usize),
}

struct Parser<'a> {
    chars: Vec<char>,
    pos: usize,
    names: &'a Names,
    nodes: Vec<Node>,
    depth: usize,
}

type Parsed<T> = Result<T, FormulaError>;

impl Parser<'_> {
    fn error<T>(&self, column: usize, message: impl Into<String>) -> Parsed<T> {
        Err(FormulaError {
            column,
            message: message.into(),
        })
    }

    fn skip_space(&mut self) {
        while self.chars.get(self.pos).is_some_and(|c| c.is_whitespace()) {
            self.pos += 1;
        }
    }

    fn peek(&mut self) -> Option<char> {
        self.skip_space();
        self.chars.get(self.pos).copied()
    }

    fn push(&mut self, node: Node) -> usize {
        self.nodes.push(node);
        self.nodes.len() - 1
    }

    fn enter(&mut self) -> Parsed<()> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return self.error(
                self.pos + 1,
                format!("nested more than {MAX_DEPTH} levels deep; simplify the formula"),
            );
        }
        Ok(())
    }

    fn sum(&mut self) -> Parsed<usize> {
        let mut left = self.product()?;
        while let Some(op @ ('+' | '-')) = self.peek() {
            self.pos += 1;
            let right = self.product()?;
            left = self.push(Node::Binary(op, left, right));
        }
        Ok(left)
    }

    fn product(&mut self) -> Parsed<usize> {
        let mut left = self.unary()?;
        loop {
            match self.peek() {
                Some('*') if self.chars.get(self.pos + 1) != Some(&'*') => {}
                Some('/') => {}
                _ => return Ok(left),
            }
            let op = self.chars[self.pos];
            self.pos += 1;
            let right = self.unary()?;
            left = self.push(Node::Binary(op, left, right));
        }
    }

    fn unary(&mut self) -> Parsed<usize> {
        self.enter()?;
        let node = match self.peek() {
            Some('-') => {
                self.pos += 1;
                let inner = self.unary()?;
                self.push(Node::Neg(inner))
            }
            Some('+') => {
                self.pos += 1;
                self.unary()?
            }
            _ => self.power()?,
        };
        self.depth -= 1;
        Ok(node)
    }

    fn power(&mut self) -> Parsed<usize> {
        let base = self.atom()?;
        let is_pow = match self.peek() {
            Some('^') => {
                self.pos += 1;
                true
            }
            Some('*') if self.chars.get(self.pos + 1) == Some(&'*') => {
                self.pos += 2;
                true
            }
            _ => false,
        };
        if !is_pow {
            return Ok(base);
        }
        let exponent = self.unary()?;
        Ok(self.push(Node::Binary('^', base, exponent)))
    }

    fn atom(&mut self) -> Parsed<usize> {
        let start = self.pos;
        match self.peek() {
            None => self.error(
                self.chars.len() + 1,
                "the formula ends here; expected a number, a name or '('",
            ),
            Some('(') => {
                let open = self.pos;
                self.pos += 1;
                let inner = self.sum()?;
                if self.peek() != Some(')') {
                    return self.error(
                        self.pos + 1,
                        format!("expected ')' to close the '(' at column {}", open + 1),
                    );
                }
                self.pos += 1;
                Ok(inner)
            }
            Some(c) if c.is_ascii_digit() || c == '.' => self.number(),
            Some(c) if c.is_alphabetic() || c == '_' => self.name(),
            Some(c) => {
                let _ = start;
                self.error(
                    self.pos + 1,
                    format!("unexpected '{c}'; expected a number, a name or '('"),
                )
            }
        }
    }

    fn number(&mut self) -> Parsed<usize> {
        let start = self.pos;
        let digits = |p: &mut Self| {
            while p.chars.get(p.pos).is_some_and(char::is_ascii_digit) {
                p.pos += 1;
            }
        };
        digits(self);
        if self.chars.get(self.pos) == Some(&'.') {
            self.pos += 1;
            digits(self);
        }
        if matches!(self.chars.get(self.pos), Some('e' | 'E')) {
            let mark = self.pos;
            self.pos += 1;
            if matches!(self.chars.get(self.pos), Some('+' | '-')) {
                self.pos += 1;
            }
            if self.chars.get(self.pos).is_some_and(char::is_ascii_digit) {
                digits(self);
            } else {
                // `2e` or `2ex`: not an exponent; leave the `e` for the caller.
                self.pos = mark;
            }
        }
        let text: String = self.chars[start..self.pos].iter().collect();
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(self.push(Node::Number(v))),
            Ok(_) => self.error(start + 1, format!("the number {text} is too large")),
            Err(_) => self.error(start + 1, format!("'{text}' is not a number")),
        }
    }

    fn name(&mut self) -> Parsed<usize> {
        let start = self.pos;
        while self
            .chars
            .get(self.pos)
            .is_some_and(|c| c.is_alphanumeric() || *c == '_')
        {
            self.pos += 1;
        }
        let name: String = self.chars[start..self.pos].iter().collect();
        if let Some(f) = Func::named(&name) {
            if self.peek() != Some('(') {
                return self.error(
                    self.pos + 1,
                    format!("expected '(' after the function {name}"),
                );
            }
            let open = self.pos;
            self.pos += 1;
            let arg = self.sum()?;
            if self.peek() != Some(')') {
                return self.error(
                    self.pos + 1,
                    format!("expected ')' to close {name}( at column {}", open + 1),
                );
            }
            self.pos += 1;
            return Ok(self.push(Node::Call(f, arg)));
        }
        if self.peek() == Some('(') {
            let hint = if name == "log" {
                "; use ln for the natural logarithm"
            } else {
                ""
            };
            return self.error(
                start + 1,
                format!(
                    "unknown function '{name}'{hint} (functions: sqrt, exp, ln, sin, cos, tan, sinh, cosh, tanh, abs)"
                ),
            );
        }
        if let Some(&(_, i)) = self.names.variables.iter().find(|(n, _)| *n == name) {
            return Ok(self.push(Node::Var(i)));
        }
        if let Some(&(_, v)) = self.names.parameters.iter().find(|(n, _)| *n == name) {
            return Ok(self.push(Node::Number(v)));
        }
        match name.as_str() {
            "pi" => Ok(self.push(Node::Number(std::f64::consts::PI))),
            "e" => Ok(self.push(Node::Number(std::f64::consts::E))),
            _ => self.error(
                start + 1,
                format!("unknown name '{name}' ({})", self.names.describe()),
            ),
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
}

/// A polynomial in three variables, `Σ c·x^a y^b z^d`, with the
/// coefficients of its first derivatives precomputed.
#[derive(Clone, Debug, PartialEq)]
struct Polynomial {
    terms: Vec<Monomial>,
    /// The highest power of each variable.
    degree: [usize; 3],
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Monomial {
    /// The powers, as table indices (each ≤ [`MAX_POWER`]).
    index: [usize; 3],
    coefficient: f64,
    /// `coefficient · powers[i]`.
    slopes: [f64; 3],
}

/// The largest polynomial kept in expanded form, in terms.
const MAX_TERMS: usize = 64;
/// The highest power of one variable kept in expanded form.
const MAX_POWER: usize = 12;

impl Polynomial {
    fn constant(c: f64) -> Vec<([u8; 3], f64)> {
        vec![([0; 3], c)]
    }

    fn add(mut a: Vec<([u8; 3], f64)>, b: &[([u8; 3], f64)], sign: f64) -> Vec<([u8; 3], f64)> {
        for &(p, c) in b {
            match a.iter_mut().find(|(q, _)| *q == p) {
                Some((_, d)) => *d += sign * c,
                None => a.push((p, sign * c)),
            }
        }
        a
    }

    fn mul(a: &[([u8; 3], f64)], b: &[([u8; 3], f64)]) -> Option<Vec<([u8; 3], f64)>> {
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
    fn expand(code: &[Op]) -> Option<Self> {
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

    fn small(&self) -> bool {
        // Most systems on ℝ³ in the literature are quadratic or cubic: a
        // table that small is set up in registers, not by a memset.
        self.degree.iter().all(|&d| d <= 3)
    }

    #[inline]
    fn gradient(&self, x: &[f64; 3]) -> Dual {
        if self.small() {
            self.gradient_with(&power_table::<5>(x))
        } else {
            self.gradient_with(&power_table::<{ MAX_POWER + 2 }>(x))
        }
    }

    #[inline(always)]
    fn gradient_with<const W: usize>(&self, p: &[[f64; W]; 3]) -> Dual {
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

/// `p[i][k] = xᵢ^(k−1)`, with `p[i][0] = 0` standing for "x^−1" so that a
/// zero power's derivative term needs no branch (its slope is 0 too).
#[inline(always)]
fn power_table<const W: usize>(x: &[f64; 3]) -> [[f64; W]; 3] {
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

/// The values and gradients of two formulas at one point, sharing the table
/// of powers where both are small polynomials (`H` and `K` of a system).
#[must_use]
#[inline(always)]
pub fn gradient_pair(a: &Formula, b: &Formula, x: &[f64; 3]) -> (Dual, Dual) {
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
        let polynomial = Polynomial::expand(&code)
            .filter(|p| names.variables.len() > 1 && p.terms.len() <= code.len() + 2);
        Ok(Self {
            source: source.to_owned(),
            code,
            max_stack,
            polynomial,
        })
    }

    /// The text it was parsed from.
    #[must_use]
    pub fn source(&self) -> &str {
        &self.source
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
        !self.code.iter().any(|op| matches!(op, Op::Var(_)))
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
        if let Some(p) = &self.polynomial {
            return p.gradient(x);
        }
        self.interpreted_gradient(x)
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

/// Emits postfix code for `node`, folding constants. Iterative over the left
/// spine of sums and products would be possible, but the parser's depth limit
/// already bounds this recursion by [`MAX_DEPTH`] for nesting, and left-leaning
/// chains (`x + x + …`) recurse on their left operand, so it follows an explicit
/// stack of pending nodes instead.
fn compile(nodes: &[Node], root: usize, code: &mut Vec<Op>) {
    // Work items: visit a node, or emit the operator of a node whose operands are done.
    enum Work {
        Visit(usize),
        Emit(usize),
    }
    let mut work = vec![Work::Visit(root)];
    // The constant value of each emitted operand, if it is one, mirrors the stack.
    let mut constants: Vec<Option<f64>> = Vec::new();
    while let Some(item) = work.pop() {
        match item {
            Work::Visit(i) => match nodes[i] {
                Node::Number(v) => {
                    code.push(Op::Const(v));
                    constants.push(Some(v));
                }
                Node::Var(v) => {
                    code.push(Op::Var(v));
                    constants.push(None);
                }
                Node::Neg(a) | Node::Call(_, a) => {
                    work.push(Work::Emit(i));
                    work.push(Work::Visit(a));
                }
                Node::Binary(_, a, b) => {
                    work.push(Work::Emit(i));
                    work.push(Work::Visit(b));
                    work.push(Work::Visit(a));
                }
            },
            Work::Emit(i) => match nodes[i] {
                Node::Neg(_) => {
                    if let Some(Some(v)) = constants.last().copied() {
                        fold_unary(code, &mut constants, -v);
                    } else {
                        code.push(Op::Neg);
                    }
                }
                Node::Call(f, _) => {
                    if let Some(Some(v)) = constants.last().copied() {
                        fold_unary(code, &mut constants, f.value(v));
                    } else {
                        code.push(Op::Apply(f));
                    }
                }
                Node::Binary(op, _, _) => emit_binary(op, code, &mut constants),
                Node::Number(_) | Node::Var(_) => {}
            },
        }
    }
}

fn fold_unary(code: &mut Vec<Op>, constants: &mut [Option<f64>], v: f64) {
    code.pop();
    code.push(Op::Const(v));
    if let Some(last) = constants.last_mut() {
        *last = Some(v);
    }
}

fn emit_binary(op: char, code: &mut Vec<Op>, constants: &mut Vec<Option<f64>>) {
    let b = constants.pop().flatten();
    let a = constants.pop().flatten();
    let result = match (a, b) {
        (Some(a), Some(b)) => {
            let v = match op {
                '+' => a + b,
                '-' => a - b,
                '*' => a * b,
                '/' => a / b,
                _ => a.powf(b),
            };
            code.pop();
            code.pop();
            code.push(Op::Const(v));
            Some(v)
        }
        (_, Some(b)) => {
            let fused = match op {
                '+' => None,
                '-' => None,
                '*' => Some(Op::Scale(b)),
                '/' => Some(Op::DivConst(b, 1.0 / b)),
                _ => Some(power_op(b)),
            };
            if let Some(fused) = fused {
                code.pop();
                match (fused, code.last().copied()) {
                    (Op::Powi(n), Some(Op::Var(i))) => {
                        code.pop();
                        code.push(Op::VarPowi(i, n));
                    }
                    _ => code.push(fused),
                }
            } else {
                code.push(if op == '+' { Op::Add } else { Op::Sub });
            }
            None
        }
        _ => {
            code.push(match op {
                '+' => Op::Add,
                '-' => Op::Sub,
                '*' => Op::Mul,
                '/' => Op::Div,
                _ => Op::Pow,
            });
            None
        }
    };
    constants.push(result);
}

fn power_op(p: f64) -> Op {
    if p.fract() == 0.0 && p.abs() <= 64.0 {
        #[allow(clippy::cast_possible_truncation, reason = "|p| ≤ 64 and integral")]
        Op::Powi(p as i32)
    } else if p == 0.5 {
        Op::Apply(Func::Sqrt)
    } else {
        Op::Powf(p)
    }
}

fn stack_depth(code: &[Op]) -> usize {
    let (mut depth, mut max) = (0usize, 0usize);
    for op in code {
        match op {
            Op::Const(_) | Op::Var(_) | Op::VarPowi(..) => depth += 1,
            Op::Add | Op::Sub | Op::Mul | Op::Div | Op::Pow => depth -= 1,
            _ => {}
        }
        max = max.max(depth);
    }
    max
}

#[cfg(test)]
mod tests {
    use super::*;

    fn space(src: &str) -> Result<Formula, FormulaError> {
        Formula::parse(src, &Names::space(&[("a".to_owned(), 1.5)]))
    }

    #[test]
    fn precedence_and_associativity() {
        let x = [2.0, 3.0, 5.0];
        let cases = [
            ("1 + 2 * 3", 7.0),
            ("-x^2", -4.0),
            ("2^3^2", 512.0),
            ("2**3", 8.0),
            ("x - y - z", -6.0),
            ("x / y / z", 2.0 / 3.0 / 5.0),
            ("2^-1", 0.5),
            ("(x + y) * z", 25.0),
            ("x1 * x2 * x3", 30.0),
            ("a * x", 3.0),
            (".5e1 + 1. + 2E-1", 6.2),
            ("--x", 2.0),
            ("pi - 4*(pi/4)", 0.0),
            ("ln(e)", 1.0),
            ("sqrt(x^2 + 5)", 3.0),
            ("abs(-y)", 3.0),
            ("x^y", 8.0),
            ("z^0.5", 5f64.sqrt()),
        ];
        for (src, want) in cases {
            let got = space(src).expect(src).value(&x);
            assert!((got - want).abs() < 1e-14, "{src}: {got} != {want}");
        }
    }

    #[test]
    fn gradients_and_hessians_are_exact() {
        // f = x² y + sin(z)·y / x + exp(x z)
        let f = space("x^2*y + sin(z)*y/x + exp(x*z)").expect("parses");
        let x: [f64; 3] = [0.7, -1.3, 0.4];
        let (a, b, c) = (x[0], x[1], x[2]);
        let g = [
            2.0 * a * b - c.sin() * b / (a * a) + c * (a * c).exp(),
            a * a + c.sin() / a,
            c.cos() * b / a + a * (a * c).exp(),
        ];
        let d = f.gradient(&x);
        let hy = f.hessian(&x);
        for i in 0..3 {
            assert!((d.g[i] - g[i]).abs() < 1e-14, "{i}: {} {}", d.g[i], g[i]);
            assert!((hy.g[i] - g[i]).abs() < 1e-14);
        }
        let hxz = -c.cos() * b / (a * a) + (a * c).exp() * (1.0 + a * c);
        let hzz = -c.sin() * b / a + a * a * (a * c).exp();
        let hxx = 2.0 * b + 2.0 * c.sin() * b / (a * a * a) + c * c * (a * c).exp();
        assert!((hy.h[0][2] - hxz).abs() < 1e-13 && (hy.h[2][0] - hxz).abs() < 1e-13);
        assert!((hy.h[2][2] - hzz).abs() < 1e-13);
        assert!((hy.h[0][0] - hxx).abs() < 1e-13);
    }

    #[test]
    fn the_fast_gradient_is_the_generic_dual_path() {
        let sources = [
            "x^2*y + sin(z)*y/x + exp(x*z)",
            "x - y - z*x^3 + 2^x + x^y - sqrt(abs(y)) / (1 + z^2)",
            "(x1 + 2)^0 * x3 + tan(x2)^2 - -y + x^1.5",
        ];
        let x = [0.7, -1.3, 0.4];
        for src in sources {
            let f = space(src).expect(src);
            let (fast, generic) = (f.gradient(&x), f.eval::<Dual>(&x));
            assert_eq!(fast.v.to_bits(), generic.v.to_bits(), "{src}");
            for i in 0..3 {
                assert!(
                    (fast.g[i] - generic.g[i]).abs() <= 1e-15 * (1.0 + generic.g[i].abs()),
                    "{src} {i}"
                );
            }
        }
        // Polynomials take the expanded path; it agrees with the machine.
        let poly = space("x^2/8 - (y + 2*z)^3*x + 3*(x - y)*(y - z)*z + a").expect("polynomial");
        assert!(poly.polynomial.is_some());
        let (fast, slow) = (poly.gradient(&x), poly.interpreted_gradient(&x));
        assert!((fast.v - slow.v).abs() <= 1e-14, "{fast:?} {slow:?}");
        for i in 0..3 {
            assert!((fast.g[i] - slow.g[i]).abs() <= 1e-14, "{fast:?} {slow:?}");
        }
        assert!(space("x^2 + sin(y)").expect("ok").polynomial.is_none());
        assert!(
            space("(x + y + z)^12").expect("ok").polynomial.is_none(),
            "91 terms"
        );
        // A deep formula takes the heap stacks.
        let deep =
            (0..20).map(|i| format!("(x + {i})*(")).collect::<String>() + "y" + &")".repeat(20);
        let f = space(&deep).expect("deep");
        assert!(f.max_stack > INLINE_STACK);
        assert_eq!(f.gradient(&x), f.eval::<Dual>(&x));
    }

    #[test]
    fn constants_fold_and_powers_stay_integral() {
        let f = space("x^2/8 + (1 + 2)*y").expect("parses");
        // x² fused, /8 fused, (1 + 2) folded to 3.
        assert_eq!(
            f.code,
            [
                Op::VarPowi(0, 2),
                Op::DivConst(8.0, 0.125),
                Op::Const(3.0),
                Op::Var(1),
                Op::Mul,
                Op::Add
            ]
        );
        // (−2)² through powi, where exp(2 ln(−2)) would be NaN.
        let d = f.gradient(&[-2.0, 0.0, 0.0]);
        assert_eq!(d.v, 0.5);
        assert_eq!(d.g, [-0.5, 3.0, 0.0]);
        // x⁰ and x¹ at x = 0 have finite derivatives in every jet.
        let g = space("x^0 * y + x^1 + x^3").expect("parses");
        let at0 = [0.0, 2.0, 0.0];
        assert_eq!(g.gradient(&at0).g, [1.0, 1.0, 0.0]);
        let hy = g.hessian(&at0);
        assert_eq!(hy.g, [1.0, 1.0, 0.0]);
        assert!(hy.h.iter().flatten().all(|v| *v == 0.0), "{hy:?}");
    }

    #[test]
    fn errors_name_the_column_and_the_problem() {
        let cases = [
            ("", 0, "empty"),
            ("   ", 0, "empty"),
            ("x +", 4, "ends here"),
            ("(x + y", 7, "close the '(' at column 1"),
            ("x + q", 5, "unknown name 'q'"),
            ("log(x)", 1, "use ln"),
            ("sin x", 5, "expected '('"),
            ("x y", 3, "expected an operator"),
            ("x)", 2, "no '(' to close"),
            ("2 # 3", 3, "unexpected '#'"),
            ("1e999", 1, "too large"),
        ];
        for (src, column, needle) in cases {
            let e = space(src).expect_err(src);
            assert_eq!(e.column, column, "{src}: {e}");
            assert!(e.message.contains(needle), "{src}: {e}");
        }
        assert!(Formula::parse("x", &Names::casimir_argument(&[])).is_err());
        assert!(Formula::parse("c^2", &Names::casimir_argument(&[])).is_ok());
    }

    #[test]
    fn deep_and_long_inputs_are_refused_without_overflow() {
        let deep = format!("{}x{}", "(".repeat(5000), ")".repeat(5000));
        assert!(space(&deep).expect_err("deep").message.contains("nested"));
        let signs = format!("{}x", "-".repeat(5000));
        assert!(space(&signs).expect_err("signs").message.contains("nested"));
        let towers = vec!["x"; 5000].join("^");
        assert!(
            space(&towers)
                .expect_err("towers")
                .message
                .contains("nested")
        );
        let long = "x+".repeat(50_000) + "x"; // 100 kB
        assert!(space(&long).expect_err("long").message.contains("limit"));
        // A long flat sum inside the limit compiles (the compiler does not recurse).
        let sum = "x+".repeat(4000) + "x";
        assert_eq!(space(&sum).expect("flat").value(&[1.0, 0.0, 0.0]), 4001.0);
        let nested = format!("{}x{}", "(".repeat(60), ")".repeat(60));
        assert!(space(&nested).is_ok());
    }
}
