//! Corollary 3.5 and §4: convergence to the predicted limit, and the paper checks.

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

mod common;

use casimir_core::analysis::linear_rate;
use casimir_core::checks::{Status, paper_checks};
use casimir_core::trajectory::sample;
use casimir_core::vector::{norm, sub};
use casimir_core::{AxisKind, Case, Dp54, Prediction, RigidBody, Setting, Simulation};
use common::{body, ordered_inertia};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Starting near a stable equilibrium of the target axis (within 15 % of its
    /// length), the trajectory converges to the predicted limit.
    #[test]
    fn converges_to_predicted_limit(
        inertia in ordered_inertia(),
        target_major in any::<bool>(),
        sign in prop_oneof![Just(1.0), Just(-1.0)],
        offset in [-0.15_f64..0.15, -0.15_f64..0.15],
        m in 0.3_f64..1.0,
    ) {
        let (index, case) = if target_major { (0, Case::II) } else { (2, Case::I) };
        let rb = body(inertia, case);
        let mut x0 = [0.0; 3];
        x0[index] = sign * m;
        let others: Vec<usize> = (0..3).filter(|&i| i != index).collect();
        x0[others[0]] = offset[0] * m;
        x0[others[1]] = offset[1] * m;
        let prediction = rb.predicted_limit(&x0);
        let Prediction::Equilibrium { point, axis } = prediction else {
            return Err(TestCaseError::fail(format!("no point prediction: {prediction:?}")));
        };
        prop_assert_eq!(axis, if target_major { AxisKind::Major } else { AxisKind::Minor });
        prop_assert!(point[index].signum() == sign);
        let rate = linear_rate(&rb, &point).unwrap();
        prop_assert!(rate.sigma < 0.0);
        // Long enough for the linear decay from 15 % to 1e-6 of |x|.
        let t_end = (0.15_f64 / 1e-6).ln() / -rate.sigma * 1.5 + 50.0;
        let mut dp = Dp54::new(1e-10, 1e-13);
        let mut end = x0;
        sample(&rb, &mut dp, &x0, &[t_end], |_, x| end = *x).unwrap();
        prop_assert!(norm(&sub(&end, &point)) <= 1e-5 * norm(&point), "distance {}", norm(&sub(&end, &point)));
    }
}

#[test]
fn paper_setting_prediction() {
    let rb = body([4.0, 1.5, 1.0], Case::I);
    let x0 = [-0.1, 0.2, 0.175];
    let Prediction::Equilibrium { point, .. } = rb.predicted_limit(&x0) else {
        panic!("expected a point");
    };
    // h = H(x₀) = 287/9600 exactly, so the limit is (0, 0, √(2·I₃·h)) =
    // (0, 0, √(287/4800)) = (0, 0, 0.244523345852020…), computed by hand in
    // exact arithmetic, not with the code's formula.
    assert_eq!(point[..2], [0.0, 0.0]);
    assert!(
        (point[2] - 0.244_523_345_852_020_16).abs() < 1e-15,
        "{point:?}"
    );
}

#[test]
fn beyond_separatrix_the_end_is_undecided() {
    let rb = body([4.0, 1.5, 1.0], Case::I);
    // Near the major axis, C₀ > I₂h: the minor axis is the target but the end is open.
    assert!(matches!(
        rb.predicted_limit(&[0.5, 0.1, -0.08]),
        Prediction::EitherEnd {
            axis: AxisKind::Minor,
            ..
        }
    ));
    assert_eq!(
        body([4.0, 1.5, 1.0], Case::Free).predicted_limit(&[0.1, 0.2, 0.3]),
        Prediction::NoDissipation
    );
    assert_eq!(
        RigidBody::new([2.0, 2.0, 1.0], Case::I, 1.0)
            .unwrap()
            .predicted_limit(&[0.1, 0.2, 0.3]),
        Prediction::Degenerate
    );
}

/// Case III with `M₀` too small stops on the critical sphere `φ′(C₀) = 0`, and
/// the simulation shows it.
#[test]
fn critical_sphere_is_predicted_and_reached() {
    let rb = body([4.0, 1.5, 1.0], Case::III { m0: 0.1 });
    let x0 = [0.5, 0.1, -0.08];
    let Prediction::CriticalSphere { c0 } = rb.predicted_limit(&x0) else {
        panic!(
            "expected the critical sphere, got {:?}",
            rb.predicted_limit(&x0)
        );
    };
    let mut dp = Dp54::new(1e-10, 1e-13);
    let mut end = x0;
    sample(&rb, &mut dp, &x0, &[3000.0], |_, x| end = *x).unwrap();
    assert!((RigidBody::standard_casimir(&end) - c0).abs() < 1e-6);
}

#[test]
fn every_paper_check_passes_or_is_a_documented_erratum() {
    let checks = paper_checks();
    assert_eq!(checks.len(), 15, "the README promises 15 checks");
    for check in &checks {
        assert_ne!(
            check.status,
            Status::Fail,
            "{}: {}",
            check.claim,
            check.figure
        );
    }
    let errata: Vec<_> = checks
        .iter()
        .filter(|c| c.status == Status::Erratum)
        .collect();
    assert_eq!(
        errata.len(),
        1,
        "only the Case III Hessian entry is known to be misprinted"
    );
}

#[test]
fn simulation_rejects_bad_settings_and_keeps_state_on_failure() {
    let mut setting = Setting::paper();
    setting.inertia = [4.0, -1.0, 1.0];
    assert!(Simulation::new(setting).is_err());
    setting.inertia = [4.0, f64::NAN, 1.0];
    assert!(Simulation::new(setting).is_err());
    setting = Setting::paper();
    setting.x0 = [f64::INFINITY, 0.0, 0.0];
    assert!(Simulation::new(setting).is_err());
    // A wildly large step with RK4 blows up: error, and the state is the last
    // good one (the one the last successful step reported).
    setting = Setting::paper();
    setting.x0 = [30.0, 40.0, 50.0];
    setting.method = casimir_core::Method::Rk4 { dt: 50.0 };
    let mut sim = Simulation::new(setting).unwrap();
    let mut last_good = sim.state();
    let result = sim.advance(1e4, 1000, |_, _| {});
    assert!(result.is_err());
    assert!(sim.time() < 1e4);
    // Replay: the state after the error equals the state before the failing step.
    let mut replay = Simulation::new(setting).unwrap();
    while replay.time() < sim.time() {
        replay.step(50.0).unwrap();
        last_good = replay.state();
    }
    assert_eq!(sim.state(), last_good);
    let before = sim.state();
    let t_before = sim.time();
    assert!(sim.step(50.0).is_err(), "the next step fails again");
    assert_eq!(
        sim.state(),
        before,
        "a failed step leaves the state unchanged"
    );
    assert_eq!(sim.time(), t_before);
}

/// The attitude each integrator computes, against a reference: DP5(4) at
/// rtol 1e-13 on the same `(x, q)` system. `|q| = 1` alone would only restate
/// the projection; this measures the integration error of `q` itself.
#[test]
fn attitude_error_of_every_integrator() {
    let reference = |method| {
        let mut sim = Simulation::new(Setting {
            method,
            ..Setting::paper()
        })
        .unwrap();
        sim.advance(100.0, usize::MAX, |_, _| {}).unwrap();
        sim.attitude()
    };
    let exact = reference(casimir_core::Method::Dp54 {
        rtol: 1e-13,
        atol: 1e-15,
    });
    for (method, bound) in [
        // Measured: rk4 7.9e-11, dp54 2.1e-13, midpoint 3.4e-5, gauss4 2.4e-11.
        (casimir_core::Method::Rk4 { dt: 0.05 }, 1e-9),
        (casimir_core::Method::default(), 3e-12),
        (casimir_core::Method::Midpoint { dt: 0.05 }, 3e-4),
        (casimir_core::Method::Gauss4 { dt: 0.05 }, 3e-10),
    ] {
        let q = reference(method);
        let err = (0..4).map(|i| (q[i] - exact[i]).abs()).fold(0.0, f64::max);
        assert!(err < bound, "{}: |q − q_ref| = {err:e}", method.name());
        assert!(err > 0.0 || method == casimir_core::Method::default());
    }
}
