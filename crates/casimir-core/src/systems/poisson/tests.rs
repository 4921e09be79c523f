//! The systems on ℝⁿ: the §2 identities with kept Casimirs, the structure
//! tests (each shown to refuse a broken structure) and the equilibria's
//! verdicts. The runs are tested in `tests/poisson.rs`, above the layers.

use super::presets::{POISSON_PRESETS, PoissonPreset};
use super::*;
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
        "row 2 of Π has 2 entries",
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
