//! Lemma 2.1 and Lemma 2.2 pointwise, the torque formulas, and the general system.

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

mod common;

use casimir_core::system::ConstantPoisson;
use casimir_core::vector::{cross, norm, norm_squared};
use casimir_core::{Case, Dissipated, HamiltonPoisson, VectorField, dissipation_matrix_apply};
use common::{any_inertia, body, case, state};
use proptest::prelude::*;

proptest! {
    /// Lemma 2.1 (i): `G∇H = 0`, to round-off relative to `|∇H|³`.
    #[test]
    fn g_annihilates_grad_h(inertia in any_inertia(), x in state(), case in case()) {
        let system = Dissipated::new(body(inertia, case), 1.0);
        let grad_h = system.system.hamiltonian_gradient(&x);
        let g = system.dissipation_of_hamiltonian(&x);
        prop_assert!(norm(&g) <= 4.0 * f64::EPSILON * norm_squared(&grad_h) * norm(&grad_h) + 1e-300);
    }

    /// Lemma 2.1 (ii): `∇C·G∇C ≤ 0` exactly (computed as −|∇C∧∇H|²), and it agrees
    /// with the dot-product form `∇C·(G∇C)` to round-off.
    #[test]
    fn casimir_dissipation_non_positive(inertia in any_inertia(), x in state(), case in case()) {
        let system = Dissipated::new(body(inertia, case), 1.0);
        let q = system.casimir_dissipation(&x);
        prop_assert!(q <= 0.0);
        let grad_h = system.system.hamiltonian_gradient(&x);
        let grad_c = system.system.casimir_gradient(&x);
        let direct: f64 = grad_c.iter().zip(dissipation_matrix_apply(&grad_h, &grad_c)).map(|(a, b)| a * b).sum();
        let scale = norm_squared(&grad_h) * norm_squared(&grad_c);
        prop_assert!((q - direct).abs() <= 16.0 * f64::EPSILON * scale + 1e-300);
    }

    /// Lemma 2.2 (i): `dH/dt = ∇H·ẋ = 0` up to round-off. The round-off is
    /// relative to the size of the terms that cancel, `|∇H|(|Π∇H| + |G∇C|)` with
    /// `|Π∇H| ≤ |x||∇H|` and `|G∇C| ≤ 2|∇H|²|∇C|`; 1e-14 of that is ~45 ulp.
    #[test]
    fn energy_rate_vanishes(inertia in any_inertia(), x in state(), case in case()) {
        let system = Dissipated::new(body(inertia, case), 1.0);
        let grad_h = system.system.hamiltonian_gradient(&x);
        let grad_c = system.system.casimir_gradient(&x);
        let terms = norm(&grad_h) * (norm(&x) * norm(&grad_h) + 2.0 * norm_squared(&grad_h) * norm(&grad_c));
        prop_assert!(system.hamiltonian_rate(&x).abs() <= 1e-14 * terms + 1e-300);
        // Lemma 2.2 (ii): dC/dt = ∇C·G∇C ≤ 0 up to the same kind of round-off.
        let c_terms = norm(&grad_c) * (norm(&x) * norm(&grad_h) + 2.0 * norm_squared(&grad_h) * norm(&grad_c));
        prop_assert!(system.casimir_rate(&x) <= 1e-14 * c_terms + 1e-300);
    }

    /// In ℝ³, `Gv = ∇H × (∇H × v)`.
    #[test]
    fn g_is_double_cross(a in state(), v in state()) {
        let g = dissipation_matrix_apply(&a, &v);
        let c = cross(&a, &cross(&a, &v));
        for i in 0..3 {
            prop_assert!((g[i] - c[i]).abs() <= 8.0 * f64::EPSILON * norm_squared(&a) * norm(&v));
        }
    }

    /// The fast rigid-body field equals the general `Π∇H + G∇C` built from the
    /// `HamiltonPoisson` pieces.
    #[test]
    fn fast_field_matches_general(inertia in any_inertia(), x in state(), case in case(), k in 0.1_f64..3.0) {
        let rb = casimir_core::RigidBody::new(inertia, case, k).unwrap();
        let general = Dissipated::new(rb, k).eval(&x);
        let fast = rb.eval(&x);
        for i in 0..3 {
            prop_assert!((general[i] - fast[i]).abs() <= 1e-14 * (1.0 + norm(&fast)));
        }
    }

    /// The torque of Case I equals the paper's `u⁰`, and Case II's equals `u² = −u⁰`.
    #[test]
    fn torque_matches_paper_components(inertia in any_inertia(), x in state()) {
        let [i1, i2, i3] = inertia;
        let [x1, x2, x3] = x;
        let u0 = [
            x1 * ((1.0 / i1 - 1.0 / i2) * x2 * x2 / i2 + (1.0 / i1 - 1.0 / i3) * x3 * x3 / i3),
            x2 * ((1.0 / i2 - 1.0 / i1) * x1 * x1 / i1 + (1.0 / i2 - 1.0 / i3) * x3 * x3 / i3),
            x3 * ((1.0 / i3 - 1.0 / i1) * x1 * x1 / i1 + (1.0 / i3 - 1.0 / i2) * x2 * x2 / i2),
        ];
        let t1 = body(inertia, Case::I).torque(&x);
        let t2 = body(inertia, Case::II).torque(&x);
        let scale = norm(&x).powi(3) * inertia.iter().map(|i| 1.0 / (i * i)).sum::<f64>();
        for i in 0..3 {
            prop_assert!((t1[i] - u0[i]).abs() <= 1e-14 * scale);
            prop_assert!((t2[i] + u0[i]).abs() <= 1e-14 * scale);
        }
    }
}

/// The general system in ℝ⁴ (not a rigid body): `H` conserved, `C` decreasing.
#[test]
fn general_system_in_four_dimensions() {
    let system = Dissipated::new(
        ConstantPoisson::<4> {
            poisson: [
                [0.0, 1.0, 0.0, 0.0],
                [-1.0, 0.0, 0.0, 0.0],
                [0.0, 0.0, 0.0, 0.0],
                [0.0, 0.0, 0.0, 0.0],
            ],
            quadratic: [
                [2.0, 0.3, 0.1, 0.0],
                [0.3, 1.0, 0.0, 0.2],
                [0.1, 0.0, 1.5, 0.0],
                [0.0, 0.2, 0.0, 0.7],
            ],
            casimir: [0.0, 0.0, 1.0, -0.5],
        },
        1.0,
    );
    let c = system.system.casimir;
    assert_eq!(system.system.poisson(&[0.0; 4], &c), [0.0; 4], "Π∇C = 0");
    let x = [0.3, -0.2, 0.5, 0.1];
    assert!(system.hamiltonian_rate(&x).abs() < 1e-15);
    assert!(system.casimir_rate(&x) < 0.0);
    let mut integrator = casimir_core::Gauss::gauss4(0.1);
    let (mut t, mut y) = (0.0, x);
    casimir_core::trajectory::advance(&system, &mut integrator, &mut t, &mut y, 20.0).unwrap();
    let h0 = system.system.hamiltonian(&x);
    assert!((system.system.hamiltonian(&y) - h0).abs() / h0 < 1e-14);
    assert!(system.system.casimir(&y) < system.system.casimir(&x));
}

/// The rates measure `∇H·ẋ` and `∇C·ẋ`; they do not assume the lemmas. With
/// a matrix that is *not* antisymmetric (so not a Poisson structure) `H` is
/// not conserved, and both rates equal the dot products computed by hand.
#[test]
fn rates_measure_and_do_not_assume() {
    let broken = Dissipated::new(
        ConstantPoisson::<3> {
            poisson: [[0.0, 1.0, 0.0], [0.5, 0.0, 0.0], [0.0, 0.0, 0.0]],
            quadratic: [[2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.5]],
            casimir: [0.0, 0.0, 1.0],
        },
        0.7,
    );
    let x = [0.3, -0.2, 0.5];
    let f = broken.eval(&x);
    let grad_h = broken.system.hamiltonian_gradient(&x);
    let grad_c = broken.system.casimir_gradient(&x);
    let by_hand = |g: &[f64; 3]| g[0] * f[0] + g[1] * f[1] + g[2] * f[2];
    assert!(by_hand(&grad_h).abs() > 1e-3, "H is not conserved here");
    // H = ½ xᵀQx, by hand.
    let h = 0.5 * (2.0 * 0.09 + 1.0 * 0.04 + 1.5 * 0.25);
    assert!((broken.system.hamiltonian(&x) - h).abs() < 1e-16);
    assert_eq!(broken.hamiltonian_rate(&x), by_hand(&grad_h));
    assert_eq!(broken.casimir_rate(&x), by_hand(&grad_c));
    // And ∇C·G∇C is the closed form (∇C·∇H)² − |∇C|²|∇H|², not a constant.
    let closed =
        by_hand_dot(&grad_c, &grad_h).powi(2) - norm_squared(&grad_c) * norm_squared(&grad_h);
    assert!((broken.casimir_dissipation(&x) - closed).abs() < 1e-15);
    assert!(closed < -1e-3);
}

fn by_hand_dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
