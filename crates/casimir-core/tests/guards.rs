//! The hard edges of the core: every setting whose derived quantities overflow
//! is refused, and every run that would hang, print garbage or spin forever is
//! stopped with a typed error.

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

use casimir_core::trajectory::{ENERGY_DRIFT_BOUND, EnergyWatch, Guard, sample, sample_guarded};
use casimir_core::{Case, Dp54, Method, ParameterError, RigidBody, Rk4, Setting, StepError};

fn setting(f: impl FnOnce(&mut Setting)) -> Setting {
    let mut s = Setting::paper();
    f(&mut s);
    s
}

#[test]
fn overflowing_derived_quantities_are_refused_naming_the_setting() {
    let cases: [(Setting, &str); 6] = [
        (setting(|s| s.inertia = [4.0, 1.5, 1e-310]), "inertia"),
        (setting(|s| s.x0 = [1e200, 0.0, 0.0]), "x0"),
        (setting(|s| s.x0 = [1e155, 0.0, 0.0]), "x0"),
        (setting(|s| s.x0 = [1e100, 0.0, 0.0]), "x0"),
        (setting(|s| s.case = Case::IC1 { m0: 1e200 }), "m0"),
        (setting(|s| s.case = Case::III { m0: 1e200 }), "m0"),
    ];
    for (s, key) in cases {
        let err = s.body().expect_err("must be refused");
        assert_eq!(err.key(), key, "{err}");
    }
    assert!(Setting::paper().body().is_ok());
    // A large but representable state is fine.
    assert!(setting(|s| s.x0 = [1e50, 0.0, 0.0]).body().is_ok());
}

#[test]
fn tolerances_have_sane_bounds() {
    for (rtol, atol, ok) in [
        (1e-12, 1e-14, true),
        (1e-15, 1e-16, true),
        (0.1, 1.0, true),
        (1e300, 1e-14, false),
        (1e-12, 1e300, false),
        (1e-17, 1e-14, false),
        (0.5, 1e-14, false),
    ] {
        let m = Method::Dp54 { rtol, atol };
        assert_eq!(m.validate().is_ok(), ok, "rtol {rtol} atol {atol}");
        if let Err(e) = m.validate() {
            assert!(matches!(e, ParameterError::Tolerance { .. }), "{e}");
        }
    }
}

#[test]
fn a_step_below_the_resolution_of_t_is_a_stall_not_a_hang() {
    let rb = RigidBody::paper();
    let x0 = Setting::paper().x0;
    // At t = 1 adding 1e-17 (under half an ulp, 1.1e-16) no longer moves t.
    let mut t = 1.0;
    let mut x = x0;
    let mut guard = Guard::unlimited();
    let result = casimir_core::trajectory::advance_guarded(
        &rb,
        &mut Rk4::new(1e-17),
        &mut t,
        &mut x,
        2.0,
        u64::MAX,
        &mut guard,
        |_, _| {},
    );
    assert!(
        matches!(result, Err(StepError::Stalled { .. })),
        "{result:?}"
    );
    assert_eq!(t, 1.0);
}

#[test]
fn the_budget_stops_a_run_and_a_hopeless_one_is_stopped_early() {
    let rb = RigidBody::paper();
    let x0 = Setting::paper().x0;
    let mut guard = Guard::new(1000);
    let result = sample_guarded(
        &rb,
        &mut Rk4::new(0.01),
        &x0,
        &[100.0],
        &mut guard,
        |_, _| {},
    );
    assert!(
        matches!(result, Err(StepError::Budget { steps: 1000, .. })),
        "{result:?}"
    );
    // dp54 to t = 1e300: stopped after one estimate window, not after the budget.
    let mut guard = Guard::new(5_000_000);
    let result = sample_guarded(
        &rb,
        &mut Dp54::new(1e-12, 1e-14),
        &x0,
        &[1e300],
        &mut guard,
        |_, _| {},
    );
    assert!(
        matches!(result, Err(StepError::Collapsed { .. })),
        "{result:?}"
    );
    assert!(guard.steps() <= 2 * casimir_core::trajectory::COLLAPSE_WINDOW);
    // A run that fits is untouched.
    let mut guard = Guard::new(100_000);
    sample_guarded(
        &rb,
        &mut Rk4::new(0.01),
        &x0,
        &[100.0],
        &mut guard,
        |_, _| {},
    )
    .unwrap();
    assert_eq!(guard.steps(), 10_000);
}

#[test]
fn a_stiff_gain_collapses_the_step_and_is_stopped_within_the_budget() {
    let rb = RigidBody::new([4.0, 1.5, 1.0], Case::I, 1e10).unwrap();
    let mut guard = Guard::new(5_000_000);
    let result = sample_guarded(
        &rb,
        &mut Dp54::new(1e-12, 1e-14),
        &Setting::paper().x0,
        &[5.0],
        &mut guard,
        |_, _| {},
    );
    assert!(
        matches!(result, Err(StepError::Collapsed { .. })),
        "{result:?}"
    );
    assert!(guard.steps() < 100_000, "{} steps", guard.steps());
}

#[test]
fn an_explicit_method_that_blows_up_the_energy_is_stopped() {
    // rk4 --dt 200 --t-end 200: without the watch this "succeeds" with H ≈ 1e47.
    let rb = RigidBody::paper();
    let x0 = Setting::paper().x0;
    let mut end = x0;
    sample(&rb, &mut Rk4::new(200.0), &x0, &[200.0], |_, x| end = *x).unwrap();
    assert!(rb.energy(&end) > 1e10, "the unguarded run is garbage");
    let energy = |x: &[f64; 3]| rb.energy(x);
    let h0 = rb.energy(&x0);
    let mut guard = Guard::new(1000).with_energy(EnergyWatch {
        energy: &energy,
        h0,
        bound: ENERGY_DRIFT_BOUND,
    });
    let result = sample_guarded(
        &rb,
        &mut Rk4::new(200.0),
        &x0,
        &[200.0],
        &mut guard,
        |_, _| {},
    );
    assert!(
        matches!(result, Err(StepError::EnergyDrift { .. })),
        "{result:?}"
    );
    // The same watch lets an accurate run through.
    let mut guard = Guard::new(100_000).with_energy(EnergyWatch {
        energy: &energy,
        h0,
        bound: ENERGY_DRIFT_BOUND,
    });
    sample_guarded(
        &rb,
        &mut Rk4::new(0.05),
        &x0,
        &[200.0],
        &mut guard,
        |_, _| {},
    )
    .unwrap();
}

#[test]
fn tiny_sample_times_are_valid() {
    // --t-end 10 --samples 5e-16 used to fail with "step size underflow at t = 0".
    let rb = RigidBody::paper();
    let x0 = Setting::paper().x0;
    for times in [
        vec![5e-16],
        vec![1e-300, 1e-20, 1.0],
        vec![1.0, 1.0 + 1e-15, 2.0],
    ] {
        let mut got = Vec::new();
        sample(&rb, &mut Dp54::new(1e-12, 1e-14), &x0, &times, |t, _| {
            got.push(t)
        })
        .unwrap_or_else(|e| panic!("{times:?}: {e}"));
        assert_eq!(got, times);
    }
}

#[test]
fn the_viewer_simulation_pauses_on_energy_blow_up_and_stall() {
    let mut sim =
        casimir_core::Simulation::new(setting(|s| s.method = Method::Rk4 { dt: 200.0 })).unwrap();
    let err = sim.advance(400.0, 100, |_, _| {}).unwrap_err();
    assert!(matches!(err, StepError::EnergyDrift { .. }), "{err}");
    let mut sim =
        casimir_core::Simulation::new(setting(|s| s.method = Method::Rk4 { dt: 1e-300 })).unwrap();
    // From t = 0, 1e-300 steps move t; the run is slow, not stalled, and stays bounded.
    assert_eq!(sim.advance(1.0, 10, |_, _| {}), Ok(false));
}

#[test]
fn method_kinds_name_parse_and_build_their_methods() {
    use casimir_core::MethodKind;
    assert_eq!(MethodKind::ALL.map(MethodKind::name), Method::NAMES);
    for kind in MethodKind::ALL {
        assert_eq!(MethodKind::parse(kind.name()), Ok(kind));
        let method = kind.with(0.05, 1e-9, 1e-11);
        assert_eq!(method.kind(), kind);
        assert_eq!(method.fixed_step().is_some(), kind.has_fixed_step());
        assert_eq!(
            matches!(method, Method::Dp54 { .. } | Method::Dop853 { .. }),
            kind.is_adaptive()
        );
    }
    assert!(MethodKind::parse("euler").is_err());
}
