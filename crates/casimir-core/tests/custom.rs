//! Custom Hamilton–Poisson systems typed as formulas: the rigid body written
//! out reproduces the built-in one, the dissipated Maxwell–Bloch system keeps
//! `H` and lowers `K`, and Lemma 2.2 holds on random polynomial systems.

use casimir_core::checks::{Status, lemma_2_2};
use casimir_core::custom::{CustomSystem, Preset, SystemSpec};
use casimir_core::system_checks::system_checks;
use casimir_core::vector::{dot, norm};
use casimir_core::{Case, Method, Setting, Simulation, VectorField};
use proptest::prelude::*;
use std::sync::Arc;

fn spec(h: &str, k: &str, phi: &str) -> SystemSpec {
    SystemSpec {
        hamiltonian: h.to_owned(),
        casimir: k.to_owned(),
        phi: phi.to_owned(),
        parameters: vec![],
    }
}

fn run_to(mut sim: Simulation, t: f64) -> Simulation {
    sim.advance_with(t, u64::MAX, 10_000_000, |_, _| {})
        .expect("the run reaches t");
    sim
}

#[test]
fn rigid_body_as_formulas_matches_the_built_in_case_i_at_t_200() {
    let body = spec("x^2/8 + y^2/3 + z^2/2", "(x^2 + y^2 + z^2)/2", "c")
        .compile(1.0)
        .expect("compiles");
    for method in [Method::Rk4 { dt: 0.01 }, Method::default()] {
        let setting = Setting {
            inertia: [4.0, 1.5, 1.0],
            case: Case::I,
            method,
            ..Setting::paper()
        };
        let built_in = run_to(Simulation::new(setting).expect("valid"), 200.0);
        let typed = run_to(
            Simulation::custom(setting, Arc::new(body.clone())).expect("valid"),
            200.0,
        );
        let (a, b) = (built_in.momentum(), typed.momentum());
        let diff = (0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max);
        assert!(
            diff <= 1e-12,
            "{}: {a:?} vs {b:?} ({diff:.1e})",
            method.name()
        );
        let (sa, sb) = (built_in.sample(), typed.sample());
        assert!(
            (sa.h - sb.h).abs() <= 1e-12 && (sa.c0 - sb.c0).abs() <= 1e-12,
            "{sa:?} vs {sb:?}"
        );
    }
}

#[test]
fn dissipated_maxwell_bloch_keeps_h_with_gauss4_and_lowers_k() {
    let preset = Preset::named("maxwell-bloch").expect("preset");
    let system = Arc::new(preset.spec().compile(1.0).expect("compiles"));
    let setting = Setting {
        x0: preset.x0,
        method: Method::Gauss4 { dt: 0.01 },
        ..Setting::paper()
    };
    let mut sim = Simulation::custom(setting, system.clone()).expect("valid");
    let h0 = sim.initial_energy();
    let (mut worst, mut k_prev, mut rises) = (0.0_f64, system.poisson_casimir(&preset.x0), 0);
    let k0 = k_prev;
    for step in 1..=400 {
        sim.advance_with(0.5 * f64::from(step), u64::MAX, u64::MAX, |_, _| {})
            .expect("steps");
        let x = sim.momentum();
        worst = worst.max((system.energy(&x) - h0).abs() / h0.abs());
        let k = system.poisson_casimir(&x);
        if k > k_prev + 1e-15 {
            rises += 1;
        }
        k_prev = k;
    }
    assert!(worst <= 1e-12, "|H − H₀|/|H₀| = {worst:.1e}");
    assert_eq!(rises, 0, "K rose");
    assert!(k_prev < k0 - 1e-3, "K fell from {k0} to {k_prev}");
}

#[test]
fn the_generic_lemma_checks_pass_on_every_preset() {
    for preset in &casimir_core::custom::PRESETS {
        let system = preset.spec().compile(1.0).expect("compiles");
        let h = system.energy(&preset.x0);
        let equilibria: Vec<_> = system
            .equilibria(h, casimir_core::custom::view_radius(&preset.x0))
            .iter()
            .map(|e| e.x)
            .collect();
        assert!(!equilibria.is_empty(), "{}", preset.key);
        for check in system_checks(&system, &equilibria) {
            assert_eq!(check.status, Status::Pass, "{}: {check:?}", preset.key);
        }
    }
}

#[test]
fn the_checks_fail_on_a_system_whose_field_is_wrong() {
    // Dissipation of the wrong sign: C must rise, and Lemma 2.2 must say so.
    let system = spec("x^2/8 + y^2/3 + z^2/2", "(x^2 + y^2 + z^2)/2", "c")
        .compile(-1.0)
        .expect("compiles");
    assert_eq!(lemma_2_2(&[&system]).status, Status::Fail);
}

/// A random cubic polynomial in x, y, z, as a formula and as coefficients.
fn polynomial() -> impl Strategy<Value = Vec<(f64, [i32; 3])>> {
    prop::collection::vec(
        (-2.0..2.0_f64, (0..=3_i32, 0..=3_i32, 0..=2_i32))
            .prop_map(|(c, (a, b, d))| (c, [a, b, d])),
        1..6,
    )
}

fn formula(terms: &[(f64, [i32; 3])]) -> String {
    terms
        .iter()
        .map(|(c, [a, b, d])| format!("({c:e})*x^{a}*y^{b}*z^{d}"))
        .collect::<Vec<_>>()
        .join(" + ")
}

fn gradient(terms: &[(f64, [i32; 3])], x: &[f64; 3]) -> [f64; 3] {
    let mut g = [0.0; 3];
    for (c, e) in terms {
        for v in 0..3 {
            if e[v] == 0 {
                continue;
            }
            let mut term = c * f64::from(e[v]);
            for w in 0..3 {
                term *= x[w].powi(if w == v { e[w] - 1 } else { e[w] });
            }
            g[v] += term;
        }
    }
    g
}

proptest! {
    #[test]
    fn lemma_2_2_holds_on_random_polynomial_systems(
        h in polynomial(),
        k in polynomial(),
        x in prop::array::uniform3(-1.5..1.5_f64),
    ) {
        let system: CustomSystem = spec(&formula(&h), &formula(&k), "c^3/3 + c")
            .compile(1.0)
            .expect("a polynomial compiles");
        let f = system.eval(&x);
        let gh = casimir_core::HamiltonPoisson::hamiltonian_gradient(&system, &x);
        let gc = casimir_core::HamiltonPoisson::casimir_gradient(&system, &x);
        // The formula's gradient is the polynomial's, exactly up to rounding.
        let want = gradient(&h, &x);
        let scale = 1.0 + norm(&want) + h.iter().map(|t| t.0.abs()).sum::<f64>() * 30.0;
        for i in 0..3 {
            prop_assert!((gh[i] - want[i]).abs() <= 1e-13 * scale, "{gh:?} vs {want:?}");
        }
        // The size of the terms that cancel in ∇H·ẋ and in ∇C·ẋ: the free
        // part |∇K||∇H| and the torque k|∇H|²|∇C|.
        let gk = system.poisson_casimir_gradient(&x);
        let terms = norm(&gk) * norm(&gh) + norm(&gh).powi(2) * norm(&gc);
        prop_assert!(dot(&gh, &f).abs() <= 1e-13 * norm(&gh) * terms + 1e-300, "dH/dt = {}", dot(&gh, &f));
        prop_assert!(dot(&gc, &f) <= 1e-13 * norm(&gc) * terms + 1e-300, "dC/dt = {}", dot(&gc, &f));
    }
}

/// A generated set of typed systems whose flows end where `∇C = 0`:
/// `H = a x²/2 + b z + c y²/2`, `K = (y² + d z²)/2` (so `∇K = 0` on the
/// x-axis, where `C = K` takes its minimum 0 on the level). From random starts
/// an independent run (DOP853, rtol 1e-12) ends at `(±√(2h/a), 0, 0)`, and
/// `equilibria` lists that point as asymptotically stable.
#[test]
fn generated_systems_end_where_grad_c_vanishes_and_the_point_is_listed() {
    let mut seed = 0x9e37_79b9_u64;
    let mut uniform = |lo: f64, hi: f64| {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    let mut checked = 0;
    for _ in 0..6 {
        let (a, b, c, d) = (
            uniform(0.5, 2.0),
            uniform(0.3, 1.5),
            uniform(0.2, 1.0),
            uniform(0.5, 2.0),
        );
        let system = spec(
            &format!("{a}*x^2/2 + {b}*z + {c}*y^2/2"),
            &format!("(y^2 + {d}*z^2)/2"),
            "c",
        )
        .compile(1.0)
        .unwrap();
        let x0 = [uniform(0.4, 0.9), uniform(-0.4, 0.4), uniform(0.05, 0.3)];
        let h = system.energy(&x0);
        if h <= 0.0 {
            continue;
        }
        let mut end = x0;
        casimir_core::trajectory::sample(
            &system,
            &mut casimir_core::Dop853::new(1e-12, 1e-14),
            &x0,
            &[3000.0],
            |_, x| end = *x,
        )
        .unwrap();
        let axis = (2.0 * h / a).sqrt();
        let listed = system.equilibria(h, casimir_core::custom::view_radius(&x0));
        let target = listed
            .iter()
            .find(|e| norm(&casimir_core::vector::sub(&e.x, &end)) < 1e-4)
            .unwrap_or_else(|| panic!("a={a} b={b} c={c} d={d}: the run ends at {end:?}, not at a listed equilibrium {listed:?}"));
        assert!(
            (target.x[0].abs() - axis).abs() < 1e-9
                && target.x[1].abs() < 1e-9
                && target.x[2].abs() < 1e-9,
            "{target:?}"
        );
        assert_eq!(
            target.stability,
            casimir_core::custom::Stability::Asymptotic,
            "{target:?}"
        );
        checked += 1;
    }
    assert!(
        checked >= 5,
        "only {checked} of the generated systems had a level to test"
    );
}
