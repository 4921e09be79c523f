//! The systems on ℝⁿ: the §2 identities with kept Casimirs, the structure
//! tests (each shown to refuse a broken structure), the presets' first
//! integrals over long runs, the so3 structure against the built-in rigid
//! body, and the equilibria's verdicts.

use super::presets::{POISSON_PRESETS, PoissonPreset};
use super::*;
use crate::integrators::Method;
use crate::runs::poisson_run::sample_poisson;
use crate::systems::custom::Stability;

fn compiled(p: &PoissonPreset) -> PoissonSystem {
    p.spec().compile(1.0).expect("the presets compile")
}

fn spec_with_rows(rows: &str, casimir: &str, keep: &[&str]) -> PoissonSpec {
    PoissonSpec {
        variables: ["x", "y", "z"].map(str::to_owned).to_vec(),
        rows: parse_rows(rows),
        hamiltonian: "x^2/8 + y^2/3 + z^2/2".to_owned(),
        casimir: casimir.to_owned(),
        keep: keep.iter().map(|&k| k.to_owned()).collect(),
        parameters: Vec::new(),
    }
}

#[test]
fn every_preset_compiles_and_its_algebra_passes_the_structure_tests() {
    for p in &POISSON_PRESETS {
        let s = compiled(p);
        assert_eq!(s.dim(), p.x0.len(), "{}", p.key);
        assert!(s.energy(p.x0).is_finite(), "{}", p.key);
    }
}

#[test]
fn hamiltonian_and_kept_casimirs_are_constant_and_c_decreases_pointwise() {
    for p in &POISSON_PRESETS {
        let s = compiled(p);
        for x in structure::sample_points(s.dim()) {
            let r = s.rates(&x);
            let p_ = s.pieces(&x);
            let size =
                1.0 + linalg::dot(&p_.grad_h, &p_.grad_h) * linalg::dot(&p_.grad_c, &p_.grad_c);
            assert!(r.h.abs() <= 1e-12 * size, "{}: dH/dt = {}", p.key, r.h);
            for k in &r.k {
                assert!(k.abs() <= 1e-12 * size, "{}: dK/dt = {k}", p.key);
            }
            assert!(r.c <= 1e-12 * size, "{}: dC/dt = {} > 0", p.key, r.c);
            assert!((r.c - r.c_predicted).abs() <= 1e-12 * size, "{}", p.key);
        }
    }
}

#[test]
fn with_no_kept_casimir_g_is_the_papers_matrix() {
    let s = spec_with_rows("0,-z,y; z,0,-x; -y,x,0", "(x^2+y^2+z^2)/2", &[])
        .compile(1.0)
        .expect("so3");
    for x in structure::sample_points(3) {
        let p = s.pieces(&x);
        let along = linalg::dot(&p.grad_h, &p.grad_c);
        let n2 = linalg::dot(&p.grad_h, &p.grad_h);
        for i in 0..3 {
            let paper = p.grad_h[i] * along - n2 * p.grad_c[i];
            assert!(
                (p.dissipation[i] - paper).abs() < 1e-13,
                "{i}: {} vs {paper}",
                p.dissipation[i]
            );
        }
    }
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
    let (a, ea) = sample_poisson(&kept, heavy.x0, method, &times, 1_000_000);
    // Without it the paper's G soon makes the run stiff: its rows up to
    // then are enough.
    let (b, _) = sample_poisson(&free, heavy.x0, method, &times, 1_000_000);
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
        let (rows, error) = sample_poisson(&s, p.x0, method, &times, 10_000_000);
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
    use crate::{Case, RigidBody, VectorField};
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
    let (rows, error) = sample_poisson(&typed, &x0, method, &times, 10_000_000);
    assert!(error.is_none());
    let mut integrator = method.build::<3>();
    let mut built_in = Vec::new();
    crate::trajectory::sample(&body, &mut integrator, &x0, &times, |_, x| {
        built_in.push(*x)
    })
    .expect("runs");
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
    for x in structure::sample_points(3) {
        let x3 = [x[0], x[1], x[2]];
        let (a, b) = (typed.field(&x), body.eval(&x3));
        for i in 0..3 {
            assert!((a[i] - b[i]).abs() < 1e-13 * (1.0 + b[i].abs()), "{x:?}");
        }
    }
}

#[test]
fn bad_structures_are_refused_with_where_they_fail() {
    let refuse = |spec: PoissonSpec, part: Where, words: &str| {
        let e = spec.compile(1.0).expect_err(words);
        assert_eq!(e.part, part, "{e}");
        assert!(e.message.contains(words), "{e}");
    };
    let so3 = "0,-z,y; z,0,-x; -y,x,0";
    let c0 = "(x^2+y^2+z^2)/2";
    // The good structure passes: each refusal below is the broken entry's.
    assert!(spec_with_rows(so3, c0, &[]).compile(1.0).is_ok());
    refuse(
        spec_with_rows("0,-z,y; z,0,-x; y,x,0", c0, &[]),
        Where::Poisson,
        "not antisymmetric",
    );
    // so3 with one sign flipped in a pair: antisymmetric, not Poisson.
    // ŵ for w = (y, 0, 1): antisymmetric, but w·curl w = −1 ≠ 0, so not Poisson.
    refuse(
        spec_with_rows("0,-1,0; 1,0,-y; 0,y,0", c0, &[]),
        Where::Poisson,
        "Jacobi",
    );
    refuse(
        spec_with_rows("0,-z,y; z,0; -y,x,0", c0, &[]),
        Where::Poisson,
        "row 2 has 2 entries",
    );
    refuse(
        spec_with_rows("0,-z,y; z,0,-x", c0, &[]),
        Where::Poisson,
        "2 rows",
    );
    refuse(
        spec_with_rows(so3, "x^2/2", &[]),
        Where::Casimir,
        "not a Casimir",
    );
    refuse(
        spec_with_rows(so3, c0, &["x + y"]),
        Where::Keep(0),
        "not a Casimir",
    );
    refuse(
        spec_with_rows(so3, c0, &["q"]),
        Where::Keep(0),
        "unknown name",
    );
    refuse(
        spec_with_rows("0,-z,y; z,0,-w; -y,x,0", c0, &[]),
        Where::Poisson,
        "Π[2][3]",
    );
    let mut one = spec_with_rows("0", "x", &[]);
    one.variables = vec!["x".to_owned()];
    refuse(one, Where::Variables, "1 variables; casimir takes 2 to 9");
    let mut ten = spec_with_rows(so3, c0, &[]);
    ten.variables = (1..=10).map(|i| format!("v{i}")).collect();
    refuse(ten, Where::Variables, "10 variables");
    let mut twice = spec_with_rows(so3, c0, &[]);
    twice.variables[2] = "x".to_owned();
    refuse(twice, Where::Variables, "named twice");
}

#[test]
fn the_jacobi_test_accepts_a_nonlinear_poisson_structure() {
    // ∇K × v for K = x²/2 + y⁴/4 + z: a Poisson structure that is no Lie
    // algebra's (the Nambu form of any K satisfies Jacobi), with Casimir K.
    let rows = "0,-1,y^3; 1,0,-x; -y^3,x,0";
    let s = spec_with_rows(rows, "x^2/2 + y^4/4 + z", &[]).compile(1.0);
    assert!(s.is_ok(), "{s:?}");
    let x = [0.3, -0.7, 0.2];
    let sys = s.expect("compiles");
    assert!((sys.entry(&x, 0, 2) - (-0.343)).abs() < 1e-12);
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
    let (rows, error) = sample_poisson(&s, heavy.x0, method, &times, 10_000_000);
    assert!(error.is_none());
    let end = &rows[1].x;
    // Ω = ∂H/∂Π ∥ Γ at the end: a permanent rotation about the vertical.
    let omega = [end[0] / 2.0, end[1] / 1.6, end[2] / 1.0];
    let gamma = [end[3], end[4], end[5]];
    let cross = crate::base::vector::cross(&omega, &gamma);
    let size = crate::base::vector::norm(&omega);
    assert!(
        crate::base::vector::norm(&cross) < 1e-4 * size,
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

#[test]
fn the_rotor_stabilises_the_middle_axis_only_above_its_threshold() {
    let rotor = PoissonPreset::named("rotor").expect("preset");
    let verdict_at_y = |k: f64| {
        let mut spec = rotor.spec();
        spec.parameters
            .iter_mut()
            .find(|(n, _)| n == "k")
            .expect("k")
            .1 = k;
        let s = spec.compile(1.0).expect("compiles");
        let critical = s.critical_points(rotor.x0, &[]);
        critical
            .iter()
            .find(|c| c.x[0].abs() < 1e-9 && c.x[2].abs() < 1e-9 && c.x[1] > 0.0)
            .map(|c| c.stability)
    };
    // The threshold is 1 − I3/l2 = 1/3.
    assert_eq!(verdict_at_y(0.6), Some(Stability::Asymptotic));
    assert_eq!(verdict_at_y(0.2), Some(Stability::Saddle));
}
