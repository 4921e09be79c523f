//! A typed formula as a WGSL function: its tape
//! ([`casimir_core::expr::Formula::tape`], postfix code with constants
//! folded) read once with the stack simulated at compile time, so that each
//! instruction becomes one `let` of straight-line code (no stack, no loop),
//! on the jets of `shaders/jets.wgsl`:
//!
//! - [`gradient_fn`]: `fn NAME(x: vec3<f32>) -> vec4<f32>`, the value and
//!   the gradient in ℝ³ (`H` and `K` of a typed system);
//! - [`second_fn`]: `fn NAME(c: f32) -> vec3<f32>`, the value and the first
//!   two derivatives in the one variable `c` (`φ` of `C = φ(K)`);
//! - [`rn_fn`]: `fn NAME(x: mat3x3<f32>) -> R`, the value and the gradient
//!   in ℝⁿ, `n ≤ 9`, the coordinates `x₁ … x₉` the columns of `x` in order
//!   (`shaders/rn_jets.wgsl`: a system on ℝⁿ's `H`, `C`, `Kⱼ` and `Π`).
//!
//! The derivatives are those of the core's interpreter, rule for rule, in
//! f32. A tape WGSL cannot hold is refused with a reason, and the caller
//! keeps the CPU path: a constant that is not a finite f32 (`1e39`, or a
//! folded `ln(-1)`), a variable the function does not have, or a tape longer
//! than [`MAX_TAPE`] instructions.

use casimir_core::expr::{Formula, Func, Op};

/// The longest tape compiled (a shader of that many `let`s still builds in
/// well under a second on lavapipe; the formula grammar allows 20 000
/// characters).
pub const MAX_TAPE: usize = 2048;

/// Which jet a function computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    /// `vec4(value, gradient)` in ℝ³.
    Gradient,
    /// `vec3(value, d/dc, d²/dc²)` in one variable.
    Second,
    /// `R(value, gradient)` in ℝ⁹, the gradient a `mat3x3`.
    Rn,
}

impl Kind {
    fn prefix(self) -> &'static str {
        match self {
            Kind::Gradient => "j",
            Kind::Second => "s",
            Kind::Rn => "r",
        }
    }

    /// The jet's value, as the `d_*` functions take it.
    fn value(self, a: &str) -> String {
        match self {
            Kind::Rn => format!("{a}.v"),
            _ => format!("{a}.x"),
        }
    }

    /// `a + b`, `a − b`, `−a` and `a·c` (linear in every lane: written inline
    /// on vectors, as calls on the ℝⁿ jet's struct).
    fn linear(self, op: &str, a: &str, b: &str) -> String {
        match (self, op) {
            (Kind::Rn, "+") => format!("r_add({a}, {b})"),
            (Kind::Rn, "-") => format!("r_sub({a}, {b})"),
            (Kind::Rn, "neg") => format!("r_scale({a}, -1.0)"),
            (Kind::Rn, _) => format!("r_scale({a}, {b})"),
            (_, "neg") => format!("-{a}"),
            (_, "*") => format!("{a} * {b}"),
            _ => format!("{a} {op} {b}"),
        }
    }

    fn constant(self, c: &str) -> String {
        match self {
            Kind::Gradient => format!("vec4<f32>({c}, 0.0, 0.0, 0.0)"),
            Kind::Second => format!("vec3<f32>({c}, 0.0, 0.0)"),
            Kind::Rn => format!("R({c}, mat3x3<f32>())"),
        }
    }

    fn variable(self, i: u8) -> Result<String, String> {
        match (self, i) {
            (Kind::Gradient, 0) => Ok("vec4<f32>(x.x, 1.0, 0.0, 0.0)".to_owned()),
            (Kind::Gradient, 1) => Ok("vec4<f32>(x.y, 0.0, 1.0, 0.0)".to_owned()),
            (Kind::Gradient, 2) => Ok("vec4<f32>(x.z, 0.0, 0.0, 1.0)".to_owned()),
            (Kind::Second, 0) => Ok("vec3<f32>(c, 1.0, 0.0)".to_owned()),
            (Kind::Rn, i) if i < 9 => {
                let (col, row) = (i / 3, i % 3);
                let unit: Vec<&str> = (0..9).map(|k| if k == i { "1.0" } else { "0.0" }).collect();
                Ok(format!(
                    "R(x[{col}][{row}], mat3x3<f32>({}))",
                    unit.join(", ")
                ))
            }
            _ => Err(format!("variable {} is not one of this function's", i + 1)),
        }
    }

    /// `a / c` with the derivatives scaled by `inverse` (= 1/c).
    fn div_const(self, a: &str, c: &str, inverse: &str) -> String {
        match self {
            Kind::Gradient => format!("vec4<f32>({a}.x / {c}, {a}.yzw * {inverse})"),
            Kind::Second => format!("vec3<f32>({a}.x / {c}, {a}.yz * {inverse})"),
            Kind::Rn => format!("R({a}.v / {c}, {a}.g * {inverse})"),
        }
    }
}

/// `c` as a WGSL literal, parenthesised (so that a sign binds), or why not.
pub(super) fn literal(c: f64) -> Result<String, String> {
    let f = c as f32;
    if !f.is_finite() {
        return Err(format!("the constant {c} is not a finite f32 number"));
    }
    // Subnormal f32 literals are flushed by some drivers and refused by none;
    // writing them as 0 makes every backend agree.
    let f = if f.abs() < f32::MIN_POSITIVE { 0.0 } else { f };
    Ok(format!("({f:e})"))
}

fn func_name(f: Func) -> &'static str {
    match f {
        Func::Sqrt => "sqrt",
        Func::Exp => "exp",
        Func::Ln => "ln",
        Func::Sin => "sin",
        Func::Cos => "cos",
        Func::Tan => "tan",
        Func::Sinh => "sinh",
        Func::Cosh => "cosh",
        Func::Tanh => "tanh",
        Func::Abs => "abs",
    }
}

/// The body of the function: one `let` per instruction, then the return.
fn body(formula: &Formula, kind: Kind) -> Result<String, String> {
    let tape = formula.tape();
    if tape.len() > MAX_TAPE {
        return Err(format!(
            "the formula compiles to {} instructions; the GPU kernel takes at most {MAX_TAPE}",
            tape.len()
        ));
    }
    let p = kind.prefix();
    let mut out = String::new();
    let mut stack: Vec<String> = Vec::new();
    let underflow = || "the formula's code is malformed (stack underflow)".to_owned();
    for (n, op) in tape.iter().enumerate() {
        let expr = match *op {
            Op::Const(c) => kind.constant(&literal(c)?),
            Op::Var(i) => kind.variable(i)?,
            Op::VarPowi(i, m) => format!("{p}_powi({}, {m})", kind.variable(i)?),
            Op::Add | Op::Sub | Op::Mul | Op::Div | Op::Pow => {
                let b = stack.pop().ok_or_else(underflow)?;
                let a = stack.pop().ok_or_else(underflow)?;
                match *op {
                    Op::Add => kind.linear("+", &a, &b),
                    Op::Sub => kind.linear("-", &a, &b),
                    Op::Mul => format!("{p}_mul({a}, {b})"),
                    Op::Div => format!("{p}_div({a}, {b})"),
                    _ => format!("{p}_pow({a}, {b})"),
                }
            }
            _ => {
                let a = stack.pop().ok_or_else(underflow)?;
                match *op {
                    Op::Neg => kind.linear("neg", &a, ""),
                    Op::Scale(c) => kind.linear("*", &a, &literal(c)?),
                    Op::DivConst(c, inverse) => {
                        kind.div_const(&a, &literal(c)?, &literal(inverse)?)
                    }
                    Op::Powi(m) => format!("{p}_powi({a}, {m})"),
                    Op::Powf(q) => format!("{p}_powf({a}, {})", literal(q)?),
                    Op::Apply(f) => {
                        format!("{p}_chain({a}, d_{}({}))", func_name(f), kind.value(&a))
                    }
                    _ => unreachable!("every binary operation and push is matched above"),
                }
            }
        };
        let name = format!("t{n}");
        out.push_str(&format!("    let {name} = {expr};\n"));
        stack.push(name);
    }
    let top = stack.pop().ok_or_else(underflow)?;
    if !stack.is_empty() {
        return Err("the formula's code is malformed (values left on the stack)".to_owned());
    }
    out.push_str(&format!("    return {top};\n"));
    Ok(out)
}

/// `fn NAME(x: vec3<f32>) -> vec4<f32>`: the formula's value and gradient at
/// `x` (module docs).
///
/// # Errors
/// Why the formula has no WGSL form (module docs).
pub fn gradient_fn(name: &str, formula: &Formula) -> Result<String, String> {
    Ok(format!(
        "fn {name}(x: vec3<f32>) -> vec4<f32> {{\n{}}}\n",
        body(formula, Kind::Gradient)?
    ))
}

/// `fn NAME(c: f32) -> vec3<f32>`: the value and first two derivatives of a
/// formula in one variable; `None` is the identity `φ(c) = c`.
///
/// # Errors
/// Why the formula has no WGSL form (module docs).
pub fn second_fn(name: &str, formula: Option<&Formula>) -> Result<String, String> {
    let body = match formula {
        Some(f) => body(f, Kind::Second)?,
        None => "    return vec3<f32>(c, 1.0, 0.0);\n".to_owned(),
    };
    Ok(format!("fn {name}(c: f32) -> vec3<f32> {{\n{body}}}\n"))
}

/// `fn NAME(x: mat3x3<f32>) -> R`: the formula's value and gradient at the
/// point of ℝⁿ whose coordinates are the columns of `x` in order (module
/// docs).
///
/// # Errors
/// Why the formula has no WGSL form (module docs).
pub fn rn_fn(name: &str, formula: &Formula) -> Result<String, String> {
    Ok(format!(
        "fn {name}(x: mat3x3<f32>) -> R {{\n{}}}\n",
        body(formula, Kind::Rn)?
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use casimir_core::expr::Names;

    fn space(src: &str) -> Formula {
        Formula::parse(src, &Names::space(&[])).expect(src)
    }

    #[test]
    fn each_instruction_is_one_let_and_the_top_is_returned() {
        let f = gradient_fn("h_jet", &space("x*y + sin(z)/2")).expect("compiles");
        assert!(
            f.starts_with("fn h_jet(x: vec3<f32>) -> vec4<f32> {"),
            "{f}"
        );
        assert!(f.contains("j_mul("), "{f}");
        assert!(f.contains("j_chain(t"), "{f}");
        assert!(f.contains("d_sin("), "{f}");
        let lets = f.matches("    let t").count();
        assert_eq!(lets, space("x*y + sin(z)/2").tape().len(), "{f}");
        assert!(f.contains(&format!("return t{};", lets - 1)), "{f}");
    }

    #[test]
    fn what_wgsl_cannot_hold_is_refused_with_a_reason() {
        let big = gradient_fn("f", &space("x*1e39")).expect_err("not an f32");
        assert!(big.contains("not a finite f32"), "{big}");
        let nan = gradient_fn("f", &space("x + ln(-1)")).expect_err("NaN folded");
        assert!(nan.contains("not a finite f32"), "{nan}");
        let long = (0..1200)
            .map(|i| format!("x*{i}"))
            .collect::<Vec<_>>()
            .join("+");
        let long = gradient_fn("f", &space(&long)).expect_err("too long");
        assert!(long.contains("at most"), "{long}");
        // φ is a function of c alone.
        let phi = Formula::parse("c^2/2", &Names::casimir_argument(&[])).expect("phi");
        assert!(second_fn("phi", Some(&phi)).is_ok());
        assert!(
            second_fn("phi", None)
                .expect("identity")
                .contains("vec3<f32>(c, 1.0, 0.0)")
        );
    }

    #[test]
    fn literals_keep_their_sign_and_flush_subnormals() {
        assert_eq!(literal(-1.5).expect("finite"), "(-1.5e0)");
        assert_eq!(literal(1e-40).expect("finite"), "(0e0)");
        assert!(literal(f64::INFINITY).is_err());
    }
}
