//! Integrator properties: exact conservation by the Gauss methods, agreement of
//! DP5(4) and Gauss-4, the free-body period, and safe failure.

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

mod common;

use casimir_core::ensemble::Kernel;
use casimir_core::integrators::{Integrator, Method};
use casimir_core::period::free_body_period;
use casimir_core::trajectory::{advance, sample};
use casimir_core::vector::{norm, sub};
use casimir_core::{Case, Dp54, Gauss, RigidBody, Rk4, StepError, VectorField};
use common::{body, case, ordered_inertia, state};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Along Gauss trajectories `|H − H₀|/H₀ ≤ 1e-13` for any step.
    ///
    /// `C` never rises by more than round-off (1e-14 relative: consecutive values
    /// of `C` come from states each carrying ~1 ulp of error) when `C` is quadratic
    /// (Cases I, II). The reason is exact: for a quadratic `C` and a Gauss method,
    /// `C(x₁) − C(x₀) = h Σ bᵢ ∇C(Yᵢ)·f(Yᵢ)` with `bᵢ > 0`, and each term is
    /// `k ∇C·G∇C ≤ 0` (Lemma 2.1). For the quartic `C₁`, `C₃` no such identity
    /// holds and a step may raise `C` by its truncation error, so only `H` is
    /// asserted there.
    #[test]
    fn gauss_conserves_energy_and_decreases_casimir(
        inertia in ordered_inertia(), x0 in state(), case in case(),
        dt in 0.01_f64..0.5, stages in 1_usize..=2,
    ) {
        let rb = body(inertia, case);
        let mut integrator = if stages == 1 { Gauss::midpoint(dt) } else { Gauss::gauss4(dt) };
        let h0 = rb.energy(&x0);
        prop_assume!(h0 > 1e-6);
        let (mut t, mut x) = (0.0, x0);
        let mut c_prev = rb.case_casimir(&x0);
        for _ in 0..200 {
            let step = integrator.step(&rb, t, &x, dt).unwrap();
            t += step.h;
            x = step.x;
            prop_assert!((rb.energy(&x) - h0).abs() / h0 <= 1e-13, "H drift {}", (rb.energy(&x) - h0).abs() / h0);
            let c = rb.case_casimir(&x);
            if matches!(case, Case::I | Case::II) {
                prop_assert!(c <= c_prev + 1e-14 * c_prev.abs().max(1e-3), "C rose from {c_prev} to {c}");
            }
            c_prev = c;
        }
    }
}

fn dp54_vs_gauss4(case: Case, x0: [f64; 3]) -> f64 {
    let rb = body([4.0, 1.5, 1.0], case);
    let mut dp = Dp54::new(1e-12, 1e-15);
    let mut a = [0.0; 3];
    sample(&rb, &mut dp, &x0, &[200.0], |_, x| a = *x).unwrap();
    let mut gauss = Gauss::gauss4(0.005);
    let (mut t, mut b) = (0.0, x0);
    advance(&rb, &mut gauss, &mut t, &mut b, 200.0).unwrap();
    norm(&sub(&a, &b))
}

/// DP5(4) at rtol 1e-12 agrees with Gauss-4 at dt = 0.005 to 1e-9 at t = 200.
#[test]
fn dp54_agrees_with_gauss4_for_every_case() {
    for case in Case::PAPER {
        let diff = dp54_vs_gauss4(case, [-0.1, 0.2, 0.175]);
        assert!(diff <= 1e-9, "{case}: |dp54 − gauss4| = {diff:e}");
    }
}

/// The free body returns to `x₀` after the period from the elliptic integral.
#[test]
fn free_body_returns_after_one_period() {
    for x0 in [[-0.1, 0.2, 0.175], [0.5, 0.1, -0.08], [0.3, 0.25, 0.2]] {
        let inertia = [4.0, 1.5, 1.0];
        let rb = body(inertia, Case::Free);
        let period = free_body_period(inertia, &x0).unwrap();
        let mut dp = Dp54::new(1e-13, 1e-16);
        let mut back = [0.0; 3];
        sample(&rb, &mut dp, &x0, &[period], |_, x| back = *x).unwrap();
        let err = norm(&sub(&back, &x0)) / norm(&x0);
        assert!(
            err <= 1e-9,
            "x0 = {x0:?}, T = {period}: relative return error {err:e}"
        );
        // And not earlier: at half the period the state is elsewhere.
        let mut half = [0.0; 3];
        let mut dp = Dp54::new(1e-13, 1e-16);
        sample(&rb, &mut dp, &x0, &[0.5 * period], |_, x| half = *x).unwrap();
        assert!(norm(&sub(&half, &x0)) > 1e-2 * norm(&x0));
    }
}

/// Dense output of DP5(4) is as accurate as its steps: evenly spaced samples match
/// a Gauss-4 reference to 1e-9.
#[test]
fn dense_output_matches_reference() {
    let rb = body([4.0, 1.5, 1.0], Case::I);
    let x0 = [-0.1, 0.2, 0.175];
    let times: Vec<f64> = (0..=100).map(|i| 0.37 * f64::from(i)).collect();
    let mut dense = Vec::new();
    let mut dp = Dp54::new(1e-11, 1e-14);
    sample(&rb, &mut dp, &x0, &times, |_, x| dense.push(*x)).unwrap();
    let mut reference = Vec::new();
    let mut gauss = Gauss::gauss4(0.37 / 40.0);
    sample(&rb, &mut gauss, &x0, &times, |_, x| reference.push(*x)).unwrap();
    let mut unsampled = Dp54::new(1e-11, 1e-14);
    sample(&rb, &mut unsampled, &x0, &[37.0], |_, _| {}).unwrap();
    assert_eq!(
        dp.work().steps,
        unsampled.work().steps,
        "samples must not shorten steps"
    );
    for (a, b) in dense.iter().zip(&reference) {
        assert!(norm(&sub(a, b)) <= 1e-9, "{a:?} vs {b:?}");
    }
}

/// Orders: halving the step divides the RK4 and Gauss-4 errors by ≈16, midpoint by ≈4.
#[test]
fn convergence_orders() {
    let rb = body([4.0, 1.5, 1.0], Case::I);
    let x0 = [0.4, -0.3, 0.5];
    let mut reference = Dp54::new(1e-13, 1e-16);
    let mut exact = [0.0; 3];
    sample(&rb, &mut reference, &x0, &[10.0], |_, x| exact = *x).unwrap();
    let error = |method: Method| {
        let mut integrator = method.build::<3>();
        let (mut t, mut x) = (0.0, x0);
        advance(&rb, &mut integrator, &mut t, &mut x, 10.0).unwrap();
        norm(&sub(&x, &exact))
    };
    for (name, order, make) in [
        ("rk4", 4.0, (|dt| Method::Rk4 { dt }) as fn(f64) -> Method),
        ("gauss4", 4.0, |dt| Method::Gauss4 { dt }),
        ("midpoint", 2.0, |dt| Method::Midpoint { dt }),
    ] {
        let ratio = error(make(0.1)) / error(make(0.05));
        let observed = ratio.log2();
        assert!(
            (observed - order).abs() < 0.3,
            "{name}: observed order {observed}"
        );
    }
}

/// A field that blows up: the step fails with an error and the state is untouched.
struct BlowUp;
impl VectorField<3> for BlowUp {
    fn eval(&self, x: &[f64; 3]) -> [f64; 3] {
        x.map(|v| v * v * 1e300)
    }
}

#[test]
fn blown_up_step_is_an_error_and_leaves_state() {
    let x0 = [1e10, 1.0, 1.0];
    let (mut t, mut x) = (0.0, x0);
    let err = advance(&BlowUp, &mut Rk4::new(1.0), &mut t, &mut x, 1.0).unwrap_err();
    assert!(matches!(err, StepError::NonFinite { .. }), "{err}");
    assert_eq!(x, x0);
    assert_eq!(t, 0.0);
    let (mut t, mut x) = (0.0, x0);
    assert!(advance(&BlowUp, &mut Dp54::new(1e-8, 1e-10), &mut t, &mut x, 1.0).is_err());
    assert_eq!(x, x0);
    let (mut t, mut x) = (0.0, x0);
    assert!(advance(&BlowUp, &mut Gauss::gauss4(1.0), &mut t, &mut x, 1.0).is_err());
    assert_eq!(x, x0);
}

/// Large steps still conserve `H` exactly with Gauss-4 (Newton takes over the stage solve).
#[test]
fn gauss_large_step_conserves_energy() {
    let rb = RigidBody::new([4.0, 1.5, 1.0], Case::I, 1.0).unwrap();
    let x0 = [2.0, -3.0, 2.5];
    let h0 = rb.energy(&x0);
    let (mut t, mut x) = (0.0, x0);
    let mut integrator = Gauss::gauss4(0.5);
    advance(&rb, &mut integrator, &mut t, &mut x, 20.0).unwrap();
    assert!((rb.energy(&x) - h0).abs() / h0 < 1e-13);
}

/// The vectorised ensemble agrees with the scalar RK4 particle by particle
/// (to a few ulp: FMA and the cross-product form change the rounding) for
/// every case: 601 particles are two whole blocks, a shorter block and a
/// partial chunk.
#[test]
fn ensemble_matches_scalar_rk4() {
    const {
        assert!(601 > 2 * casimir_core::ensemble::BLOCK && 601 % casimir_core::ensemble::LANES != 0)
    };
    // The paper's inertias, and a set with no inertia 1 (where x/I = x·I).
    for (case, inertia) in Case::PAPER
        .into_iter()
        .flat_map(|c| [(c, [4.0, 1.5, 1.0]), (c, [3.0, 2.0, 0.5])])
    {
        let rb = body(inertia, case);
        let states: Vec<[f64; 3]> = (0..601)
            .map(|i| {
                let s = f64::from(i) / 601.0;
                [0.3 - 0.4 * s, 0.1 + 0.3 * (7.0 * s).sin(), -0.2 + 0.5 * s]
            })
            .collect();
        for kernel in Kernel::available() {
            let mut ens = casimir_core::ensemble::Ensemble::from_states(&states);
            ens.rk4_with(kernel, &rb, 0.05, 40, 2);
            assert_eq!(ens.count_non_finite(), 0);
            for (i, x0) in states.iter().enumerate() {
                let (mut t, mut x) = (0.0, *x0);
                advance(&rb, &mut Rk4::new(0.05), &mut t, &mut x, 2.0).unwrap();
                let err = norm(&sub(&ens.state(i), &x));
                assert!(
                    err <= 1e-13 * norm(&x),
                    "{case} {kernel:?} particle {i}: {err:e}"
                );
            }
        }
    }
}

/// Every kernel this CPU has is tested above; on x86-64 with AVX2 that is at
/// least two, so the SIMD path is never left untested where it runs.
#[test]
fn the_simd_kernels_are_among_those_tested() {
    let kernels = Kernel::available();
    assert_eq!(kernels[0], Kernel::Portable);
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        assert!(kernels.contains(&Kernel::Avx2));
        assert_eq!(Kernel::best(), *kernels.last().unwrap());
    }
}

/// A reference end state of the paper's Case I run at t = 200: DP5(4) at
/// rtol 1e-14 (DOP853 at 1e-14 agrees with it to 7e-16).
fn case_i_reference() -> [f64; 3] {
    let rb = body([4.0, 1.5, 1.0], Case::I);
    let mut end = [0.0; 3];
    sample(
        &rb,
        &mut Dp54::new(1e-14, 1e-16),
        &[-0.1, 0.2, 0.175],
        &[200.0],
        |_, x| end = *x,
    )
    .unwrap();
    end
}

/// DOP853 on the paper's Case I at rtol 1e-10, atol 1e-12: no more RHS
/// evaluations than SciPy's DOP853 (974) + 10 %, and an error at SciPy's level.
#[test]
fn dop853_costs_what_scipy_does_on_the_paper_setting() {
    let rb = body([4.0, 1.5, 1.0], Case::I);
    let mut d = casimir_core::Dop853::new(1e-10, 1e-12);
    let mut end = [0.0; 3];
    sample(&rb, &mut d, &[-0.1, 0.2, 0.175], &[200.0], |_, x| end = *x).unwrap();
    let evals = d.work().rhs_evals;
    assert!(evals <= 1071, "{evals} RHS evaluations");
    let err = norm(&sub(&end, &case_i_reference()));
    assert!(err < 5e-12, "error {err:e}");
}

/// Order 8: as rtol falls, the error falls like (RHS evaluations)^−8.
#[test]
fn dop853_converges_at_order_eight() {
    let rb = body([4.0, 1.5, 1.0], Case::I);
    let reference = case_i_reference();
    let run = |rtol: f64| {
        let mut d = casimir_core::Dop853::new(rtol, rtol * 1e-2);
        let mut end = [0.0; 3];
        sample(&rb, &mut d, &[-0.1, 0.2, 0.175], &[200.0], |_, x| end = *x).unwrap();
        (d.work().rhs_evals as f64, norm(&sub(&end, &reference)))
    };
    let points: Vec<(f64, f64)> = [1e-6, 1e-8, 1e-10].into_iter().map(run).collect();
    for w in points.windows(2) {
        let ((e0, r0), (e1, r1)) = (w[0], w[1]);
        assert!(r1 < r0 / 30.0, "error falls with rtol: {r0:e} → {r1:e}");
        let order = (r0 / r1).ln() / (e1 / e0).ln();
        assert!((6.5..=11.0).contains(&order), "observed order {order:.2}");
    }
}

/// DOP853 against tight DP5(4) runs for every dissipative case, and its dense
/// output at samples inside steps.
#[test]
fn dop853_agrees_on_every_case_and_between_steps() {
    for (case, x0) in [
        (Case::I, [-0.1, 0.2, 0.175]),
        (Case::IC1 { m0: 0.25 }, [-0.1, 0.2, 0.175]),
        (Case::II, [0.5, 0.1, -0.08]),
        (Case::III { m0: 0.6 }, [0.5, 0.1, -0.08]),
    ] {
        let rb = body([4.0, 1.5, 1.0], case);
        let times: Vec<f64> = (0..=100).map(|i| 0.7 * f64::from(i)).collect();
        let (mut got, mut want) = (Vec::new(), Vec::new());
        let mut d = casimir_core::Dop853::new(1e-11, 1e-13);
        sample(&rb, &mut d, &x0, &times, |_, x| got.push(*x)).unwrap();
        sample(&rb, &mut Dp54::new(1e-14, 1e-16), &x0, &times, |_, x| {
            want.push(*x)
        })
        .unwrap();
        let worst = got
            .iter()
            .zip(&want)
            .map(|(a, b)| norm(&sub(a, b)))
            .fold(0.0, f64::max);
        assert!(worst < 1e-10, "{case}: {worst:e}");
        // Dense output, not shortened steps: fewer steps than samples.
        assert!(
            d.work().steps < times.len() as u64,
            "{case}: {:?}",
            d.work()
        );
    }
}

/// Compensated summation keeps H to the last bits: gauss4 and the midpoint rule
/// hold |H − H₀|/H₀ ≤ 1e-15 over t = 1000 on the paper's setting (measured
/// 3.5e-16 with it at dt = 0.01–0.1; without it gauss4 gave 4.99e-14, 9.75e-15
/// and 9.75e-15, the midpoint rule 5.62e-14, 1.04e-14 and 8.24e-15).
#[test]
fn conserving_methods_keep_the_energy_to_the_last_bits() {
    let rb = body([4.0, 1.5, 1.0], Case::I);
    let x0 = [-0.1, 0.2, 0.175];
    let h0 = rb.energy(&x0);
    let times: Vec<f64> = (0..=2000).map(|i| 0.5 * f64::from(i)).collect();
    for dt in [0.01, 0.05] {
        for mut g in [Gauss::gauss4(dt), Gauss::midpoint(dt)] {
            let mut worst = 0.0_f64;
            sample(&rb, &mut g, &x0, &times, |_, x| {
                worst = worst.max(((rb.energy(x) - h0) / h0).abs());
            })
            .unwrap();
            assert!(worst <= 1e-15, "dt = {dt}: {worst:e}");
        }
    }
}
