//! The parser: the grammar of [`super`] read by recursive descent into a
//! parse tree in an arena, with the length and depth limits, and the
//! stack machine's instructions the tree compiles to.

use super::*;

/// One instruction of the stack machine: the formula's tape, in postfix
/// order (each instruction pops its operands and pushes its result), read by
/// the interpreters here and by code generators elsewhere (the GPU cloud
/// compiles a tape to WGSL).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Op {
    /// Push a constant.
    Const(f64),
    /// Push the variable with this index.
    Var(u8),
    /// Pop `b`, pop `a`, push `a + b`.
    Add,
    /// Pop `b`, pop `a`, push `a − b`.
    Sub,
    /// Pop `b`, pop `a`, push `a·b`.
    Mul,
    /// Pop `b`, pop `a`, push `a / b`.
    Div,
    /// Negate the top.
    Neg,
    /// Multiply the top by a constant.
    Scale(f64),
    /// Divide the top by a constant `c` (kept apart from `Scale` so that the
    /// value of `x/3` rounds as typed); derivatives are scaled by the second
    /// number, `1/c`.
    DivConst(f64, f64),
    /// Push a variable raised to an integer power (`x^2`), fused.
    VarPowi(u8, i32),
    /// Raise the top to an integer power.
    Powi(i32),
    /// Raise the top to a constant real power.
    Powf(f64),
    /// Pop `b`, pop `a`, push `a^b` (`exp(b·ln a)`).
    Pow,
    /// Apply a function of the grammar to the top.
    Apply(Func),
}

/// The parse tree, built in an arena and dropped after compiling.
#[derive(Clone, Debug)]
pub(super) enum Node {
    Number(f64),
    Var(u8),
    Neg(usize),
    Binary(char, usize, usize),
    Call(Func, usize),
}

pub(super) struct Parser<'a> {
    pub(super) chars: Vec<char>,
    pub(super) pos: usize,
    pub(super) names: &'a Names,
    pub(super) nodes: Vec<Node>,
    pub(super) depth: usize,
}

type Parsed<T> = Result<T, FormulaError>;

impl Parser<'_> {
    pub(super) fn error<T>(&self, column: usize, message: impl Into<String>) -> Parsed<T> {
        Err(FormulaError {
            column,
            message: message.into(),
        })
    }

    pub(super) fn skip_space(&mut self) {
        while self.chars.get(self.pos).is_some_and(|c| c.is_whitespace()) {
            self.pos += 1;
        }
    }

    pub(super) fn peek(&mut self) -> Option<char> {
        self.skip_space();
        self.chars.get(self.pos).copied()
    }

    pub(super) fn push(&mut self, node: Node) -> usize {
        self.nodes.push(node);
        self.nodes.len() - 1
    }

    pub(super) fn enter(&mut self) -> Parsed<()> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return self.error(
                self.pos + 1,
                format!("nested more than {MAX_DEPTH} levels deep; simplify the formula"),
            );
        }
        Ok(())
    }

    pub(super) fn sum(&mut self) -> Parsed<usize> {
        let mut left = self.product()?;
        while let Some(op @ ('+' | '-')) = self.peek() {
            self.pos += 1;
            let right = self.product()?;
            left = self.push(Node::Binary(op, left, right));
        }
        Ok(left)
    }

    pub(super) fn product(&mut self) -> Parsed<usize> {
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

    pub(super) fn unary(&mut self) -> Parsed<usize> {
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

    pub(super) fn power(&mut self) -> Parsed<usize> {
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

    pub(super) fn atom(&mut self) -> Parsed<usize> {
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

    pub(super) fn number(&mut self) -> Parsed<usize> {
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

    pub(super) fn name(&mut self) -> Parsed<usize> {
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
