//! Runs of the systems on ℝⁿ: the presets keep `H` and every kept Casimir
//! over long runs, a kept Casimir is kept and an unkept one moves, the so3
//! structure reproduces the built-in rigid body, and the heavy top settles
//! into the Staude rotation that the Theorem 3.4 test calls stable.

#![allow(clippy::unwrap_used, reason = "tests")]

use casimir_core::Method;
use casimir_core::custom::Stability;
use casimir_core::poisson::presets::{POISSON_PRESETS, PoissonPreset};
use casimir_core::poisson::{Algebra, PoissonSpec, PoissonSystem};
use casimir_core::poisson_run::sample_poisson;

fn compiled(p: &PoissonPreset) -> PoissonSystem {
    p.spec().compile(1.0).expect("the presets compile")
}

#[test]
fn a_kept_casimir_is_kept_and_an_unkept_one_is_not() {
    // The heavy top with |Γ|² kept holds it; without, the paper's G moves it.
    let heavy = PoissonPreset::named("heavy-top").expect("preset");
    let times: Vec<f64> = (0..=20).map(f64::from).collect();
    let method = Method::Dop853 {
        rtol: 1e-12,
        atol: 1e-14,
    };
    let kept = compiled(heavy);
    let mut spec = heavy.spec();
    spec.keep.clear();
    let free = spec.compile(1.0).expect("compiles");
    let gamma = |x: &[f64]| x[3] * x[3] + x[4] * x[4] + x[5] * x[5];
    let run = sample_poisson(&kept, heavy.x0, method, &times, 1_000_000);
    let (a, ea) = (run.rows, run.error);
    // Without it the paper's G soon makes the run stiff: its rows up to
    // then are enough.
    let b = sample_poisson(&free, heavy.x0, method, &times, 1_000_000).rows;
    assert!(ea.is_none(), "{ea:?}");
    let g0 = gamma(heavy.x0);
    let drift_kept = a
        .iter()
        .map(|r| (gamma(&r.x) - g0).abs())
        .fold(0.0, f64::max);
    let drift_free = b
        .iter()
        .map(|r| (gamma(&r.x) - g0).abs())
        .fold(0.0, f64::max);
    assert!(drift_kept < 1e-10, "kept: |Γ|² moved by {drift_kept}");
    assert!(
        drift_free > 1e-3,
        "not kept: |Γ|² moved by only {drift_free}"
    );
}

#[test]
fn over_t_100_at_rtol_1e_12_h_and_every_kept_casimir_hold_to_1e_9() {
    let times: Vec<f64> = (0..=100).map(f64::from).collect();
    let method = Method::Dop853 {
        rtol: 1e-12,
        atol: 1e-14,
    };
    for p in &POISSON_PRESETS {
        let s = compiled(p);
        let run = sample_poisson(&s, p.x0, method, &times, 10_000_000);
        let (rows, error) = (run.rows, run.error);
        assert!(error.is_none(), "{}: {error:?}", p.key);
        assert_eq!(rows.len(), times.len());
        let first = &rows[0];
        for r in &rows {
            let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-300);
            assert!(
                rel(r.h, first.h) < 1e-9,
                "{} t={}: H {} vs {}",
                p.key,
                r.t,
                r.h,
                first.h
            );
            for (k, k0) in r.k.iter().zip(&first.k) {
                assert!(rel(*k, *k0) < 1e-9, "{} t={}: K {k} vs {k0}", p.key, r.t);
            }
        }
        let c: Vec<f64> = rows.iter().map(|r| r.c).collect();
        assert!(
            c.windows(2).all(|w| w[1] <= w[0] + 1e-12),
            "{}: C rises",
            p.key
        );
        assert!(
            c[100] < c[0] - 1e-3,
            "{}: C barely moves ({} → {})",
            p.key,
            c[0],
            c[100]
        );
    }
}

#[test]
fn the_so3_structure_reproduces_the_built_in_rigid_body() {
    use casimir_core::{Case, RigidBody, VectorField};
    let inertia = [4.0, 1.5, 1.0];
    let body = RigidBody::new(inertia, Case::I, 1.0).expect("body");
    let typed = PoissonSpec::with_algebra(
        Algebra::So3,
        "x^2/(2*4) + y^2/(2*1.5) + z^2/2",
        "(x^2 + y^2 + z^2)/2",
        &[],
        &[],
    )
    .compile(1.0)
    .expect("compiles");
    let x0 = [-0.1, 0.2, 0.175];
    let times: Vec<f64> = (0..=100).map(f64::from).collect();
    let method = Method::Dop853 {
        rtol: 1e-12,
        atol: 1e-14,
    };
    let run = sample_poisson(&typed, &x0, method, &times, 10_000_000);
    let (rows, error) = (run.rows, run.error);
    assert!(error.is_none());
    let mut integrator = method.build::<3>();
    let mut built_in = Vec::new();
    casimir_core::trajectory::sample(&body, &mut integrator, &x0, &times, |_, x| {
        built_in.push(*x)
    })
    .expect("runs");
    // Run in R^9 with its tolerances scaled, the typed system takes the
    // built-in body's steps (unscaled, the padded norm would take fewer).
    use casimir_core::Integrator as _;
    let (typed_work, body_work) = (run.work, integrator.work());
    eprintln!("steps: typed {typed_work:?}, built-in {body_work:?}");
    assert_eq!(typed_work.steps, body_work.steps);
    let worst = rows
        .iter()
        .zip(&built_in)
        .flat_map(|(r, b)| r.x.iter().zip(b).map(|(u, v)| (u - v).abs()))
        .fold(0.0, f64::max);
    assert!(
        worst <= 1e-10,
        "typed so3 differs from the built-in body by {worst:e}"
    );
    // The fields agree pointwise to rounding.
    for x in casimir_core::poisson::structure::sample_points(3) {
        let x3 = [x[0], x[1], x[2]];
        let (a, b) = (typed.field(&x), body.eval(&x3));
        for i in 0..3 {
            assert!((a[i] - b[i]).abs() < 1e-13 * (1.0 + b[i].abs()), "{x:?}");
        }
    }
}

#[test]
fn the_heavy_top_settles_into_a_staude_rotation_that_check_calls_stable() {
    let heavy = PoissonPreset::named("heavy-top").expect("preset");
    let s = compiled(heavy);
    let times = [0.0, 400.0];
    let method = Method::Dop853 {
        rtol: 1e-11,
        atol: 1e-13,
    };
    let run = sample_poisson(&s, heavy.x0, method, &times, 10_000_000);
    let (rows, error) = (run.rows, run.error);
    assert!(error.is_none());
    let end = &rows[1].x;
    // Ω = ∂H/∂Π ∥ Γ at the end: a permanent rotation about the vertical.
    let omega = [end[0] / 2.0, end[1] / 1.6, end[2] / 1.0];
    let gamma = [end[3], end[4], end[5]];
    let cross = casimir_core::vector::cross(&omega, &gamma);
    let size = casimir_core::vector::norm(&omega);
    assert!(
        casimir_core::vector::norm(&cross) < 1e-4 * size,
        "Ω × Γ = {cross:?}"
    );
    let critical = s.critical_points(heavy.x0, std::slice::from_ref(end));
    let reached = critical
        .iter()
        .find(|c| c.x.iter().zip(end).all(|(a, b)| (a - b).abs() < 1e-3))
        .expect("the end point is one of the critical points");
    assert!(reached.at_rest(), "{reached:?}");
    assert_eq!(reached.stability, Stability::Asymptotic, "{reached:?}");
    // and it is the minimum of C among them.
    assert!(critical.iter().all(|c| c.casimir >= reached.casimir - 1e-9));
}

/// The attitude reconstructed from Ω = ∂H/∂Π agrees with Γ on the free
/// heavy top (no dissipation: Γ̇ = Γ × Ω exactly): each sample step's
/// correction is at the level of the stepping error, and shrinks as the
/// spacing does (second order); a sign error in Ω is 10⁴ times larger.
#[test]
fn the_tops_attitude_from_omega_matches_gamma() {
    use casimir_core::top_attitude::top_attitudes;
    let heavy = PoissonPreset::named("heavy-top").expect("preset");
    let free = heavy.spec().compile(0.0).expect("compiles");
    let method = Method::Dop853 {
        rtol: 1e-12,
        atol: 1e-14,
    };
    let correction = |dt: f64, sign: f64| {
        let times: Vec<f64> = (0..=(10.0 / dt) as usize).map(|i| i as f64 * dt).collect();
        let run = sample_poisson(&free, heavy.x0, method, &times, 1_000_000);
        if sign > 0.0 {
            // What the app and the screenshot call.
            return casimir_core::top_attitude::of_samples(&free, &run.rows, None)
                .largest_correction;
        }
        let omega: Vec<[f64; 3]> = run
            .rows
            .iter()
            .map(|r| {
                let g = free.pieces(&r.x).grad_h;
                [sign * g[0], sign * g[1], sign * g[2]]
            })
            .collect();
        let gamma: Vec<[f64; 3]> = run.rows.iter().map(|r| [r.x[3], r.x[4], r.x[5]]).collect();
        top_attitudes(None, &times, &omega, &gamma).largest_correction
    };
    let (coarse, fine) = (correction(0.05, 1.0), correction(0.025, 1.0));
    assert!(coarse < 1e-3, "at spacing 0.05: {coarse}");
    assert!(fine < coarse / 3.0, "second order: {coarse} → {fine}");
    let wrong = correction(0.05, -1.0);
    eprintln!(
        "largest correction: {coarse:.2e} (spacing 0.05), {fine:.2e} (0.025), {wrong:.2e} (Ω reversed)"
    );
    assert!(wrong > 1e4 * coarse, "a reversed Ω: {wrong} vs {coarse}");
}
