//! The work–precision measurements: monotone where they should be, and the
//! reference exact where it can be.

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

use casimir_core::precision::{measure, methods, reference, reference_is_exact};
use casimir_core::{Case, RigidBody};

fn points(case: Case, x0: [f64; 3], t_end: f64) -> Vec<casimir_core::precision::Point> {
    let body = RigidBody::new([4.0, 1.5, 1.0], case, 1.0).unwrap();
    let x_ref = reference(&body, &x0, t_end).unwrap();
    methods()
        .into_iter()
        .map(|m| measure(&body, &x0, t_end, m, &x_ref).unwrap())
        .collect()
}

/// For each method, as the step or tolerance shrinks the work rises and the
/// error falls — until the error reaches the round-off floor (1e-13 here).
#[test]
fn error_falls_as_work_rises_for_every_method() {
    for (case, x0) in [
        (Case::I, [-0.1, 0.2, 0.175]),
        (Case::Free, [0.5, 0.1, -0.08]),
    ] {
        let all = points(case, x0, 100.0);
        for name in casimir_core::Method::INTEGRATORS {
            let line: Vec<_> = all.iter().filter(|p| p.method.name() == name).collect();
            assert!(line.len() >= 7, "{name}");
            for w in line.windows(2) {
                assert!(
                    w[1].rhs_evals > w[0].rhs_evals,
                    "{case} {name}: work must rise"
                );
                if w[0].error > 1e-13 {
                    assert!(
                        w[1].error < w[0].error,
                        "{case} {name}: {:e} → {:e}",
                        w[0].error,
                        w[1].error
                    );
                }
            }
            // The conserving methods keep H to round-off at every step size.
            if matches!(name, "midpoint" | "gauss4") {
                assert!(line.iter().all(|p| p.max_drift < 1e-14), "{name}");
            }
        }
    }
}

#[test]
fn the_free_body_is_measured_against_the_exact_solution() {
    let free = RigidBody::new([4.0, 1.5, 1.0], Case::Free, 1.0).unwrap();
    assert!(reference_is_exact(&free));
    assert!(!reference_is_exact(&RigidBody::paper()));
    // The tightest DOP853 run is within 1e-12 of the exact end state.
    let all = points(Case::Free, [0.5, 0.1, -0.08], 100.0);
    let best = all.iter().rfind(|p| p.method.name() == "dop853").unwrap();
    assert!(best.error < 1e-12, "{:e}", best.error);
}
