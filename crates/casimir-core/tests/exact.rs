//! The exact free-body solution (Jacobi elliptic functions) as an oracle: it
//! agrees with a Taylor expansion at small t and with DOP853 at rtol 1e-14 at
//! long t, keeps H and C₀ to round-off, has the period `period.rs` computes, and
//! measures every integrator's error on the free body over t = 1000.

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

use casimir_core::analysis::jacobian;
use casimir_core::exact::FreeBody;
use casimir_core::integrators::Method;
use casimir_core::period::free_body_period;
use casimir_core::trajectory::sample;
use casimir_core::vector::{norm, sub};
use casimir_core::{Case, Dop853, RigidBody, VectorField};

const INERTIA: [f64; 3] = [4.0, 1.5, 1.0];

fn free() -> RigidBody {
    RigidBody::new(INERTIA, Case::Free, 1.0).unwrap()
}

/// Starts in both regimes, close to the separatrix on each side, and with
/// unordered inertias' analogue covered by the proptest in integrators.rs.
const STARTS: [[f64; 3]; 5] = [
    [-0.1, 0.2, 0.175], // C₀ < I₂h: about the minor axis
    [0.5, 0.1, -0.08],  // C₀ > I₂h: about the major axis
    [0.3, 0.4, 0.05],   // about the major axis, wide
    [0.05, 0.4, 0.2],   // about the minor axis, wide
    [0.2, 0.01, -0.3],
];

fn max_diff(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

#[test]
fn small_t_matches_the_taylor_expansion() {
    let rb = free();
    for x0 in STARTS {
        let exact = FreeBody::new(INERTIA, &x0).unwrap();
        let f0 = rb.eval(&x0);
        let j = jacobian(&rb, &x0);
        let second: [f64; 3] = std::array::from_fn(|i| (0..3).map(|k| j[i][k] * f0[k]).sum());
        for t in [1e-3, 1e-2] {
            let taylor: [f64; 3] =
                std::array::from_fn(|i| x0[i] + t * f0[i] + 0.5 * t * t * second[i]);
            let err = max_diff(&exact.at(t), &taylor);
            // The remainder is O(t³); the first-order term alone is ~1e-4·t.
            assert!(err < 10.0 * t * t * t, "{x0:?} t = {t}: {err:e}");
        }
        assert!(max_diff(&exact.at(0.0), &x0) < 1e-15, "x(0) = x₀");
    }
}

#[test]
fn long_t_matches_dop853_at_rtol_1e_14_and_conserves() {
    let rb = free();
    for x0 in STARTS {
        let exact = FreeBody::new(INERTIA, &x0).unwrap();
        let times: Vec<f64> = (0..=40).map(|i| 25.0 * f64::from(i)).collect();
        let mut worst = 0.0_f64;
        sample(&rb, &mut Dop853::new(1e-14, 1e-16), &x0, &times, |t, x| {
            worst = worst.max(max_diff(&exact.at(t), x));
        })
        .unwrap();
        assert!(worst < 1e-10, "{x0:?}: max |exact − DOP853| = {worst:e}");
        let (h0, c0) = (rb.energy(&x0), RigidBody::standard_casimir(&x0));
        for t in [1.0, 100.0, 1000.0, 1e5] {
            let x = exact.at(t);
            assert!(((rb.energy(&x) - h0) / h0).abs() < 1e-14, "H at t = {t}");
            assert!(
                ((RigidBody::standard_casimir(&x) - c0) / c0).abs() < 1e-14,
                "C₀ at t = {t}"
            );
        }
    }
}

#[test]
fn the_period_agrees_with_period_rs_and_closes_the_orbit() {
    for x0 in STARTS {
        let exact = FreeBody::new(INERTIA, &x0).unwrap();
        let period = exact.period();
        let other = free_body_period(INERTIA, &x0).unwrap();
        assert!(
            ((period - other) / other).abs() < 1e-13,
            "{period} vs {other}"
        );
        assert!(max_diff(&exact.at(period), &x0) < 1e-12);
        assert!(
            max_diff(&exact.at(0.5 * period), &x0) > 1e-3,
            "not a shorter period"
        );
    }
}

#[test]
fn equilibria_and_the_separatrix() {
    let on_axis = FreeBody::new(INERTIA, &[0.0, 0.0, 0.3]).unwrap();
    assert_eq!(on_axis.at(123.0), [0.0, 0.0, 0.3]);
    assert!(
        FreeBody::new([2.0, 2.0, 1.0], &[0.1, 0.2, 0.3]).is_err(),
        "equal inertias"
    );
    // Exactly on the separatrix of I = (4, 1.5, 1): x₂ = 0.3 on the middle
    // axis's level, with x₁, x₃ chosen so that C₀ = I₂h.
    let (i1, i2, i3) = (4.0_f64, 1.5_f64, 1.0_f64);
    let x1 = 0.2_f64;
    // C₀ = I₂h ⇔ x₁²(1 − I₂/I₁) = x₃²(I₂/I₃ − 1).
    let x3 = (x1 * x1 * (1.0 - i2 / i1) / (i2 / i3 - 1.0)).sqrt();
    let x0 = [x1, 0.0, x3];
    let sep = FreeBody::new(INERTIA, &x0).unwrap();
    assert!(
        (sep.parameter() - 1.0).abs() < 1e-12,
        "m = {}",
        sep.parameter()
    );
    // It tends to the middle axis: |x₂| → √(2C₀).
    let x = sep.at(200.0);
    let radius = (2.0 * RigidBody::standard_casimir(&x0)).sqrt();
    assert!((x[1].abs() - radius).abs() < 1e-6, "{x:?}");
}

/// Every integrator's error on the free body over t = 1000, against the exact
/// solution. The bounds are about ten times what was measured here: rk4
/// 1.5e-11, dp54 4.3e-11, dop853 1.2e-11, midpoint 1.2e-6, gauss4 1.6e-11.
#[test]
fn every_integrator_against_the_exact_solution_over_t_1000() {
    let rb = free();
    let x0 = STARTS[0];
    let exact = FreeBody::new(INERTIA, &x0).unwrap().at(1000.0);
    for (method, bound) in [
        (Method::Rk4 { dt: 0.01 }, 1.5e-10),
        (
            Method::Dp54 {
                rtol: 1e-12,
                atol: 1e-14,
            },
            5e-10,
        ),
        (
            Method::Dop853 {
                rtol: 1e-12,
                atol: 1e-14,
            },
            1.5e-10,
        ),
        (Method::Midpoint { dt: 0.01 }, 1.2e-5),
        (Method::Gauss4 { dt: 0.05 }, 2e-10),
    ] {
        let mut integrator = method.build::<3>();
        let mut end = x0;
        sample(&rb, &mut integrator, &x0, &[1000.0], |_, x| end = *x).unwrap();
        let err = norm(&sub(&end, &exact));
        eprintln!("{}: |x − x_exact| at t = 1000 = {err:e}", method.name());
        assert!(err < bound, "{}: {err:e}", method.name());
        assert!(err > 0.0, "{}: suspiciously exact", method.name());
    }
}

/// `--integrator exact`: the momentum is the closed form at every step (no
/// accumulation over 20 000 steps), H is kept to round-off, the attitude
/// agrees with a tight DOP853 run, and any dissipative case is refused.
#[test]
fn the_exact_integrator_follows_the_closed_form() {
    use casimir_core::{Setting, Simulation};
    let setting = Setting {
        case: Case::Free,
        method: Method::Exact,
        ..Setting::paper()
    };
    let mut sim = Simulation::new(setting).unwrap();
    let mut worst_h = 0.0_f64;
    let h0 = sim.initial_energy();
    sim.advance(1000.0, usize::MAX, |_, x| {
        worst_h = worst_h.max(((free().energy(x) - h0) / h0).abs());
    })
    .unwrap();
    assert_eq!(sim.work().rhs_evals, 0);
    let exact = FreeBody::new(INERTIA, &setting.x0).unwrap().at(1000.0);
    assert!(
        max_diff(&sim.momentum(), &exact) < 1e-12,
        "{:?}",
        sim.momentum()
    );
    assert!(worst_h < 1e-15, "{worst_h:e}");
    let mut reference = Simulation::new(Setting {
        method: Method::Dop853 {
            rtol: 1e-13,
            atol: 1e-15,
        },
        ..setting
    })
    .unwrap();
    reference.advance(1000.0, usize::MAX, |_, _| {}).unwrap();
    let (q, q_ref) = (sim.attitude(), reference.attitude());
    let dq = (0..4).map(|i| (q[i] - q_ref[i]).abs()).fold(0.0, f64::max);
    assert!(dq < 1e-9, "attitude {dq:e}");
    for case in [Case::I, Case::II] {
        let err = Setting { case, ..setting }.body().unwrap_err();
        assert_eq!(err.key(), "integrator", "{err}");
    }
    let degenerate = Setting {
        inertia: [2.0, 2.0, 1.0],
        ..setting
    };
    assert!(degenerate.body().is_err());
}
