//! The formula tests: parsing, the grammar's limits, evaluation against
//! closed forms, exact derivatives, the polynomial path and the tape.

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
    assert!(poly.quadratic.is_none(), "degree 4");
    // Degree ≤ 2 takes the quadratic form, every kind of term in it.
    for src in [
        "x^2/8 + y^2/3 + z^2/2",
        "(x^2 + y^2 + z^2)/2",
        "x^2/2 + z",
        "(x - 0.3)*(y + 2*z) - 3*x*z + 7 + a*y^2",
        "x*y + y*z + z*x - 1.5*x",
        "4",
    ] {
        let f = space(src).expect("quadratic");
        assert!(f.quadratic.is_some(), "{src}");
        for p in [[0.3, -0.7, 1.9], [-2.0, 0.5, 0.25], [0.0, 0.0, 0.0]] {
            let (fast, slow) = (f.gradient(&p), f.interpreted_gradient(&p));
            assert!(
                (fast.v - slow.v).abs() <= 1e-13 * (1.0 + slow.v.abs()),
                "{src} {fast:?} {slow:?}"
            );
            for i in 0..3 {
                assert!(
                    (fast.g[i] - slow.g[i]).abs() <= 1e-13 * (1.0 + slow.g[i].abs()),
                    "{src} {fast:?} {slow:?}"
                );
            }
        }
    }
    assert!(space("x^2 + sin(y)").expect("ok").polynomial.is_none());
    assert!(
        space("(x + y + z)^12").expect("ok").polynomial.is_none(),
        "91 terms"
    );
    // A deep formula takes the heap stacks.
    let deep = (0..20).map(|i| format!("(x + {i})*(")).collect::<String>() + "y" + &")".repeat(20);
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

#[test]
fn a_power_of_a_variable_is_not_a_constant() {
    // `y^3` compiles to one VarPowi instruction, with no plain Var.
    let names = Names::list(&["x".to_owned(), "y".to_owned()], &[]);
    for (text, constant) in [("y^3", false), ("-x^2", false), ("2^3", true), ("pi", true)] {
        let f = Formula::parse(text, &names).expect("parses");
        assert_eq!(f.is_constant(), constant, "{text}");
    }
}

#[test]
fn formulas_in_named_variables_have_gradients_in_all_of_them() {
    let names = Names::list(
        &["m1", "m2", "m3", "g1", "g2", "g3"].map(str::to_owned),
        &[("Mgl".to_owned(), 2.0)],
    );
    let f = Formula::parse("m1*g1 + m3^2/2 + Mgl*g3", &names).expect("parses");
    let x = [0.5, 0.0, 3.0, -2.0, 0.0, 0.25];
    let d = f.eval::<DualOf<9>>(&x);
    assert!((d.v - (0.5 * -2.0 + 4.5 + 0.5)).abs() < 1e-15);
    assert_eq!(&d.g[..6], &[-2.0, 0.0, 3.0, 0.5, 0.0, 2.0]);
    let h = f.eval::<HyperOf<6>>(&x);
    assert_eq!(h.h[0][3], 1.0);
    assert_eq!(h.h[2][2], 1.0);
    assert_eq!(h.h[1][1], 0.0);
}
