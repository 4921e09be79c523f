//! Compiling a parse tree to postfix code: constant sub-expressions folded,
//! integer powers kept as `powi`, and the stack depth the code needs.

use super::*;

/// Emits postfix code for `node`, folding constants. Iterative over the left
/// spine of sums and products would be possible, but the parser's depth limit
/// already bounds this recursion by [`MAX_DEPTH`] for nesting, and left-leaning
/// chains (`x + x + …`) recurse on their left operand, so it follows an explicit
/// stack of pending nodes instead.
pub(super) fn compile(nodes: &[Node], root: usize, code: &mut Vec<Op>) {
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

pub(super) fn fold_unary(code: &mut Vec<Op>, constants: &mut [Option<f64>], v: f64) {
    code.pop();
    code.push(Op::Const(v));
    if let Some(last) = constants.last_mut() {
        *last = Some(v);
    }
}

pub(super) fn emit_binary(op: char, code: &mut Vec<Op>, constants: &mut Vec<Option<f64>>) {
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

pub(super) fn power_op(p: f64) -> Op {
    if p.fract() == 0.0 && p.abs() <= 64.0 {
        #[allow(clippy::cast_possible_truncation, reason = "|p| ≤ 64 and integral")]
        Op::Powi(p as i32)
    } else if p == 0.5 {
        Op::Apply(Func::Sqrt)
    } else {
        Op::Powf(p)
    }
}

pub(super) fn stack_depth(code: &[Op]) -> usize {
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
